//! The pseudo-excitation method: non-stationary variances of the linear
//! response to the paths' random roughness, for a linearised model with a
//! constant state matrix ([`pem_variance`], [`pem_moments`]: the exact
//! discretisation of the state space) and for a linear model whose
//! equations change with time ([`pem_variance_time_varying`]).
//!
//! ## Time-varying models
//!
//! The pseudo-excitation method for linear models whose equations change
//! with time: wheels on a flexible track beam by modes (`modal_beam`),
//! whose contact maps `ψ_k(x_c(t) + l)` move with the vehicle. Such models
//! have no constant state matrix, so [`pem_variance`] (FOH
//! exact discretisation) does not apply; here every frequency line is a
//! time-domain run of the model itself.
//!
//! For a model whose force laws are all linear, the response to the
//! roughness is the difference between the runs with and without it and
//! satisfies the model's own equations with the gravity, the loads ∝ V², the
//! mean profile and the initial velocities removed (superposition). For a
//! spatial frequency Ω the pseudo-excitation `e^{iΩx}` on the group's paths
//! is run as its real and imaginary parts, `cos Ωx` and `sin Ωx` (two
//! harmonic profiles), from rest in static equilibrium on them (as the
//! other methods start), or, with `random.start = "zero_state"`, from rest
//! in equilibrium on the flat profile with the harmonic already under the
//! wheels (zero random state); `σ²(t) = ∫ G(Ω) (y_c² + y_s²) dΩ` by composite
//! 3-point Gauss–Legendre panels in ln Ω (Lin et al., *J. Sound Vib.* 319
//! (2009), the pseudo-excitation method; any linear time-varying system).
//! Cost: two full runs per frequency line, parallel over lines, summed in
//! order (independent of the thread count). Non-homogeneous roughness is
//! refused there (a line's run is over a harmonic profile).
//!
//! ## Non-homogeneous roughness
//!
//! A path whose roughness is `Σ_k a_k(x) h_k(x)`
//! ([`crate::model::Path::modulation`], `trackdyn_spectra::modulation`)
//! gets one quadrature per component, its pseudo-input
//! `a_k(x_c + l) e^{iΩ(x_c + l)}` with the rates of the product — exact for
//! uniformly modulated input (Priestley's oscillatory processes; the
//! response to `∫ a(x) e^{iΩx} dZ(Ω)` is `∫ y_Ω dZ(Ω)`). Modulated lines
//! use the dense propagation. [`pem_evolutionary`] writes the integrand
//! `G(Ω) |y_Ω(t)|²` out on a fixed grid of lines: the response's
//! evolutionary spectrum in wavenumber.

use crate::linear::state_space::LinearModel;
use crate::model::Model;
use crate::random::roughness::{
    integration_band, integration_band_unestimated, max_speed, rough_groups, speeds_of,
};
use crate::scenario::schema::{ElementSpec, ProfileSpec, RandomStart, Scenario, StartKind};
use crate::scenario::Loaded;
use crate::ModelError;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex;
use rayon::prelude::*;

/// Non-stationary variances by the pseudo-excitation method (Lin, *Pseudo
/// excitation method for nonstationary random vibrations*, Comput. Struct.
/// 50 (1994); for moving vehicles e.g. Lu, Kennedy, Williams & Lin, J. Sound
/// Vib. 319 (2009)): for each spatial frequency Ω the wheels of a rough path
/// receive the deterministic complex input `e^{iΩ(x_c(t) + l_i)}` (rates
/// `iΩ v w` and `(iΩ a − Ω² v²) w` from the motion); the linear response
/// `y_Ω(t)` weighted by the one-sided spatial PSD gives
/// `σ²(t) = ∫ G(Ω) |y_Ω(t)|² dΩ`. Exact for linear time-invariant models
/// whatever the speed history. The Ω integral (over the spectrum's band
/// where it is finite, an open band cut by accuracy:
/// [`crate::random::roughness::integration_band`]) is an adaptive 3-point Gauss–Legendre quadrature
/// in ln Ω: 8 initial panels per decade of the band (at least 8, at most
/// `n_freq/3`), each split until its halves agree with it to
/// `1e-2 × (its share of the band)` of every channel's largest variance at
/// every time, within `10 n_freq` frequency lines ([`PemMoments::lines`]
/// reports how many were used). Each line is propagated in modal
/// coordinates ([`PemPropagation::Modal`]): with `A = V Λ V⁻¹` every mode
/// is the scalar recurrence
/// `z_{k+1} = e^{λh} z_k + h e^{iθ_{k+1}} [c_k (φ₁ − φ₂) + c_{k+1} φ₂](μh)`,
/// `μ = λ − iω̄`, exact for the input `c(t) e^{iθ(t)}` with the phase
/// `θ = Ω x_c` linear and the envelope `c` (from `ẇ = iΩv w`,
/// `ẅ = (iΩa − Ω²v²) w`) linear over the step (`φ_k` the
/// exponential-integrator functions, Hochbruck & Ostermann, Acta Numerica
/// 19 (2010)); at constant speed it is exact for any step and the step's
/// coefficients are computed once per line. Under acceleration the steps
/// are split so that the phase leaves its chord by at most 1e-3 rad
/// (`Ω |a| h²/8`). The channels of 64 output times at once are one complex
/// GEMM `(C_y V) Z`. Without a well-conditioned eigenvector basis (or with
/// [`PemPropagation::Dense`]) each line is integrated with the FOH exact
/// discretisation on the output grid (uniform, except possibly a shorter
/// last step), with 2^j substeps so that its input advances at most 0.2 rad
/// per substep (an amplitude error up to 0.5 %); the
/// vehicle starts at rest in static equilibrium on the profile under its
/// wheels (as each Monte Carlo realisation does), or, with `random.start =
/// "zero_state"`, from zero random state (`x_Ω(0) = 0`, the seed's transient
/// frequency response, its eq. 24). Paths must be independent
/// or identical. Parallel over frequencies, summed in frequency order
/// (independent of the thread count). Returns `[channel][time]`.
pub fn pem_variance(
    model: &Model,
    lin: &LinearModel,
    time: &[f64],
    n_freq: usize,
) -> Result<Vec<Vec<f64>>, ModelError> {
    Ok(pem_moments_with(model, lin, time, n_freq, false, &PemOptions::default())?.variance)
}

/// How each frequency line of [`pem_moments_with`] is propagated in time.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PemPropagation {
    /// Modal coordinates (default): the state matrix diagonalised once,
    /// `A = V Λ V⁻¹`, each line a diagonal complex recurrence with the
    /// harmonic input integrated exactly over each step (module docs);
    /// falls back to [`PemPropagation::Dense`] when `A` has no well-conditioned
    /// eigenvector basis.
    #[default]
    Modal,
    /// The reference: the real state stepped by the dense first-order-hold
    /// exact discretisation with 2^j substeps (input phase ≤ 0.2 rad per
    /// substep), the real and imaginary parts as two runs.
    Dense,
}

/// Settings of [`pem_moments_with`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PemOptions {
    /// Time propagation of the frequency lines.
    pub propagation: PemPropagation,
}

/// Second moments of every channel and of its time derivative by the
/// pseudo-excitation method, `[channel][time]` each.
#[derive(Clone, Debug)]
pub struct PemMoments {
    /// Variance `σ²(t) = Σ G ΔΩ |y_Ω|²` (channel unit²).
    pub variance: Vec<Vec<f64>>,
    /// Variance of the channel's rate `σ̇²(t) = Σ G ΔΩ |ẏ_Ω|²`
    /// (channel unit²/s²).
    pub rate_variance: Vec<Vec<f64>>,
    /// Covariance of the channel and its rate at the same time,
    /// `cov(y, ẏ) = Σ G ΔΩ Re(y_Ω ẏ_Ω*)` (channel unit²/s); ½ dσ²/dt.
    pub rate_covariance: Vec<Vec<f64>>,
    /// Frequency lines used, over all path groups.
    pub lines: usize,
    /// False when the adaptive quadrature ran out of its line budget
    /// (`10 × n_freq` per group) before meeting its tolerance: the
    /// variances are then less accurate than 1 % (raise `n_freq`).
    pub converged: bool,
    /// The propagation used (modal, or dense where the modes were refused).
    pub propagation: PemPropagation,
    /// Substeps per output step of the modal propagation (1 at constant
    /// speed; 0 for the dense propagation, whose substeps vary by line).
    pub substeps: usize,
}

/// [`pem_variance`] together with the rate moments needed for level
/// crossings ([`crate::random::extremes`]): the pseudo-responses `y_Ω(t)` are
/// differentiated on the output grid by three-point (second-order)
/// differences, central inside and one-sided at the ends, so `σ̇²` carries
/// the usual `(ωh)²/6`-relative truncation error of each component. The
/// variances are those of [`pem_variance`].
pub fn pem_moments(
    model: &Model,
    lin: &LinearModel,
    time: &[f64],
    n_freq: usize,
) -> Result<PemMoments, ModelError> {
    pem_moments_with(model, lin, time, n_freq, true, &PemOptions::default())
}

/// Buffers of one frequency of the pseudo-excitation sweep, reused across
/// frequencies so the time loop allocates nothing.
struct PemWork {
    x: Vec<f64>,
    x_next: Vec<f64>,
    u: Vec<f64>,
    u_next: Vec<f64>,
    bw: DVector<f64>,
    y: DVector<f64>,
    /// One part's channel histories, `c * nt + k` (rates only).
    history: Vec<f64>,
    rate: Vec<f64>,
    /// This frequency's weighted contributions, `c * nt + k`.
    var: Vec<f64>,
    rate_var: Vec<f64>,
    cov: Vec<f64>,
    /// Buffers of the modal propagation (when it is used).
    modal: Option<ModalWork>,
}

/// Frequencies solved together before their contributions are summed in
/// order; bounds the memory to `PEM_CHUNK × 3 × channels × times` values.
const PEM_CHUNK: usize = 32;

/// Relative accuracy of PEM's adaptive frequency quadrature.
const PEM_RTOL: f64 = 1e-2;

/// 3-point Gauss–Legendre nodes and weights on [−1, 1].
const GL3: [(f64, f64); 3] = [
    (-0.774_596_669_241_483_4, 5.0 / 9.0),
    (0.0, 8.0 / 9.0),
    (0.774_596_669_241_483_4, 5.0 / 9.0),
];

/// Largest phase advance ω·h of a frequency line's input per FOH substep (rad).
const PEM_MAX_PHASE_STEP: f64 = 0.2;

/// At most 2^10 substeps per output step.
const PEM_MAX_SUBSTEP_LEVEL: usize = 10;

/// [`pem_moments`] with a chosen propagation ([`PemOptions`]); with
/// `rates = false` the rate moments are left empty.
pub fn pem_moments_with(
    model: &Model,
    lin: &LinearModel,
    time: &[f64],
    n_freq: usize,
    rates: bool,
    opts: &PemOptions,
) -> Result<PemMoments, ModelError> {
    Ok(pem_observed(model, lin, time, n_freq, rates, opts, None, &|_| {})?.0)
}

/// The evolutionary (time–frequency) spectrum of chosen channels by the
/// pseudo-excitation method, [`pem_evolutionary`].
#[derive(Clone, Debug)]
pub struct EvolutionarySpectrum {
    /// Spatial frequencies Ω of the lines (rad/m), log-spaced over the
    /// union of the groups' integration bands.
    pub omega_rad_per_m: Vec<f64>,
    /// The channels (indices into `model.channels`).
    pub channels: Vec<usize>,
    /// `S_y(Ω, t) = Σ_groups G(Ω) |y_Ω(t)|²`, one-sided per rad/m,
    /// `[channel][line][time]` (channel unit² per rad/m): its integral over
    /// Ω is the variance at every time.
    pub psd_one_sided_per_rad_per_m: Vec<Vec<Vec<f64>>>,
}

impl EvolutionarySpectrum {
    /// The spectrum in the temporal angular frequency, `[channel][freq][time]`,
    /// one-sided per rad/s, on `omega_rad_per_s` (increasing, > 0): at each
    /// time the line Ω reaches the instantaneous frequency `ω = Ω |v(t)|`
    /// (`speeds_m_per_s[k]`), so `S_y(ω, t) = S_y(ω/|v|, t) / |v|`,
    /// interpolated linearly in ln Ω between the lines and zero outside
    /// them (and at rest, when the whole spectrum sits at ω = 0). At
    /// constant speed this is Priestley's evolutionary spectrum of the
    /// response; under a varying speed it is the instantaneous-frequency
    /// reading of the pseudo-excitation lines. Multiply by 2π for per Hz.
    pub fn per_rad_per_s(
        &self,
        speeds_m_per_s: &[f64],
        omega_rad_per_s: &[f64],
    ) -> Vec<Vec<Vec<f64>>> {
        let lnk: Vec<f64> = self.omega_rad_per_m.iter().map(|k| k.ln()).collect();
        let nl = lnk.len();
        self.psd_one_sided_per_rad_per_m
            .iter()
            .map(|lines| {
                omega_rad_per_s
                    .iter()
                    .map(|&om| {
                        speeds_m_per_s
                            .iter()
                            .enumerate()
                            .map(|(t, &v)| {
                                let v = v.abs();
                                if !(v > 0.0) || nl < 2 {
                                    return 0.0;
                                }
                                let u = (om / v).ln();
                                if !(u >= lnk[0] && u <= lnk[nl - 1]) {
                                    return 0.0;
                                }
                                let j = lnk.partition_point(|&x| x <= u).clamp(1, nl - 1);
                                let f = (u - lnk[j - 1]) / (lnk[j] - lnk[j - 1]);
                                ((1.0 - f) * lines[j - 1][t] + f * lines[j][t]) / v
                            })
                            .collect()
                    })
                    .collect()
            })
            .collect()
    }
}

/// [`pem_moments_with`] together with the evolutionary spectrum
/// `S_y(Ω, t)` of `channels` on `lines` log-spaced spatial frequencies
/// (≥ 2) over the union of the groups' integration bands: the lines of the
/// quadrature's integrand `G(Ω) |y_Ω(t)|²`, computed once more on that
/// fixed grid (so `lines` more frequency lines per group).
#[allow(clippy::too_many_arguments)] // pem_moments_with's six and the spectrum's two
pub fn pem_evolutionary(
    model: &Model,
    lin: &LinearModel,
    time: &[f64],
    n_freq: usize,
    rates: bool,
    opts: &PemOptions,
    channels: &[usize],
    lines: usize,
) -> Result<(PemMoments, EvolutionarySpectrum), ModelError> {
    if lines < 2 {
        return Err(ModelError::Unsupported {
            method: "pem",
            reason: format!("an evolutionary spectrum needs at least 2 lines, got {lines}"),
        });
    }
    if let Some(&c) = channels.iter().find(|&&c| c >= model.channels.len()) {
        return Err(ModelError::Unsupported {
            method: "pem",
            reason: format!(
                "channel index {c} of the evolutionary spectrum, the model has {}",
                model.channels.len()
            ),
        });
    }
    let (m, e) = pem_observed(
        model,
        lin,
        time,
        n_freq,
        rates,
        opts,
        Some((channels, lines)),
        &|_| {},
    )?;
    Ok((
        m,
        e.unwrap_or(EvolutionarySpectrum {
            omega_rad_per_m: vec![],
            channels: channels.to_vec(),
            psd_one_sided_per_rad_per_m: vec![],
        }),
    ))
}

/// [`pem_moments_with`], with the evolutionary spectrum of
/// `evolutionary = (channels, lines)` as [`pem_evolutionary`] computes it,
/// reporting its progress to `progress` (the share of the band, in ln Ω,
/// whose panels are finished, over the path groups in turn; from 0 to 1,
/// from any thread).
#[allow(clippy::needless_range_loop)] // index arithmetic over states, inputs and times reads clearer
#[allow(clippy::type_complexity)]
#[allow(clippy::too_many_arguments)] // pem_moments_with's six, the spectrum and the progress
pub fn pem_observed(
    model: &Model,
    lin: &LinearModel,
    time: &[f64],
    n_freq: usize,
    rates: bool,
    opts: &PemOptions,
    evolutionary: Option<(&[usize], usize)>,
    progress: &(dyn Fn(f64) + Sync),
) -> Result<(PemMoments, Option<EvolutionarySpectrum>), ModelError> {
    use rayon::prelude::*;
    let unsupported = |reason: String| ModelError::Unsupported {
        method: "pem",
        reason,
    };
    let lin_w = crate::linear::augment_weighted(model, lin, "pem")?;
    let lin = &*lin_w;
    let groups = rough_groups(model, "pem")?;
    if time.len() < 2 {
        return Err(unsupported("needs at least two output times".into()));
    }
    if n_freq < 2 {
        return Err(unsupported(format!(
            "needs at least two frequencies, got {n_freq}"
        )));
    }
    let nt = time.len();
    let h = time[1] - time[0];
    // the FOH step is built once: the grid must be uniform but for its last
    // step (output grids end exactly on t_end)
    let h_last = time[nt - 1] - time[nt - 2];
    for k in 1..nt {
        let d = time[k] - time[k - 1];
        // samples t₀ + k·h carry rounding of order ε·t; 1e-6·h covers it
        let tol = 1e-6 * h.abs();
        if !d.is_finite() || !(d > 0.0) || (k + 1 < nt && (d - h).abs() > tol) {
            return Err(unsupported(format!(
                "needs a uniform, increasing output grid: step {k} is {d} s, the first {h} s"
            )));
        }
    }
    // The first-order hold interpolates the harmonic input e^{iΩx_c(t)}
    // linearly between steps, an amplitude error of up to (ωh)²/8 at the
    // input's frequency ω = Ω|v|. Each frequency line is therefore stepped
    // with 2^j substeps per output step so that ω h_sub ≤ PEM_MAX_PHASE_STEP
    // (error ≤ 0.5 %); the discretisations for the substep counts are built
    // once. (Before: one FOH step per output step, which under-predicted
    // the aircraft's pilot-station acceleration by a third at 10 ms.)
    let v_max = max_speed(model, time);
    let substep_level = |om: f64| -> usize {
        let need = om * v_max * h.max(h_last) / PEM_MAX_PHASE_STEP;
        if need <= 1.0 {
            0
        } else {
            (need.log2().ceil() as usize).min(PEM_MAX_SUBSTEP_LEVEL)
        }
    };
    // each group's band: explicit bands exactly, open ones cut by accuracy
    let speeds = speeds_of(model, time);
    // one entry per independent component of each group (the group's first
    // path's components: a homogeneous path has one, without envelope)
    let groups: Vec<(Vec<usize>, usize, (f64, f64))> = groups
        .into_iter()
        .filter(|g| !g.is_empty())
        .flat_map(|g| {
            let comps = model.paths[g[0]].roughness_components();
            (0..comps.len())
                .map(|c| {
                    integration_band(model, lin, &g, comps[c].1, &speeds)
                        .map(|b| (g.clone(), c, b.integrated_rad_per_m))
                })
                .collect::<Vec<_>>()
        })
        .collect::<Result<_, _>>()?;
    let modulated = groups
        .iter()
        .any(|(g, c, _)| model.paths[g[0]].roughness_components()[*c].0.is_some());
    let mut levels_needed = 0;
    for (_, _, band) in &groups {
        levels_needed = levels_needed.max(substep_level(band.1));
    }
    let mut disc_levels = Vec::with_capacity(levels_needed + 1);
    let mut disc_last_levels = Vec::with_capacity(levels_needed + 1);
    for j in 0..=levels_needed {
        let m = (1usize << j) as f64;
        disc_levels.push(trackdyn_linear::discretisation::discretise_foh(
            &lin.a,
            &lin.b,
            h / m,
        )?);
        disc_last_levels.push(if (h_last - h).abs() > 1e-6 * h {
            Some(trackdyn_linear::discretisation::discretise_foh(
                &lin.a,
                &lin.b,
                h_last / m,
            )?)
        } else {
            None
        });
    }
    let diff = if rates {
        Some(
            crate::random::extremes::Differentiator::new(time)
                .map_err(|e| unsupported(e.to_string()))?,
        )
    } else {
        None
    };
    let nx = lin.a.nrows();
    let nw = model.n_inputs();
    let nc = model.channels.len();
    let n = model.n();
    // positions of the initial static response: x0 = −A⁻¹ B_w w0 (state
    // rates zero), or x0 = 0 for the zero-state start
    let zero_state = model.random_start == crate::scenario::schema::RandomStart::ZeroState;
    let a_lu = lin.a.clone().lu();
    let motion: Vec<crate::motion::MotionSample> =
        time.iter().map(|&t| model.motion.sample(t)).collect();
    let hist_len = if rates { nc * nt } else { 0 };
    let omega_max = groups.iter().map(|(_, _, b)| b.1).fold(0.0f64, f64::max);
    let omega_min = groups
        .iter()
        .map(|(_, _, b)| b.0)
        .fold(f64::INFINITY, f64::min);
    // the modal recurrence integrates the input c(t)e^{iθ(t)} with the
    // envelope c of a homogeneous line; a modulated line is stepped densely
    let modal = match opts.propagation {
        PemPropagation::Modal if !modulated => ModalPem::new(model, lin, time, omega_max)?,
        _ => None,
    };
    // the evolutionary spectrum's fixed grid of lines and its sums
    let evo_grid: Vec<f64> = match evolutionary {
        Some((_, nl)) if omega_min > 0.0 && omega_max > omega_min => (0..nl)
            .map(|j| omega_min * (omega_max / omega_min).powf(j as f64 / (nl - 1) as f64))
            .collect(),
        _ => vec![],
    };
    let evo_channels: Vec<usize> = evolutionary.map_or(vec![], |(c, _)| c.to_vec());
    let mut evo_psd = vec![vec![vec![0.0; nt]; evo_grid.len()]; evo_channels.len()];
    let mut work: Vec<PemWork> = (0..PEM_CHUNK)
        .map(|_| PemWork {
            x: vec![0.0; nx],
            x_next: vec![0.0; nx],
            u: vec![0.0; 3 * nw],
            u_next: vec![0.0; 3 * nw],
            bw: DVector::zeros(nx),
            y: DVector::zeros(nc),
            history: vec![0.0; hist_len],
            rate: vec![0.0; if rates { nt } else { 0 }],
            var: vec![0.0; nc * nt],
            rate_var: vec![0.0; hist_len],
            cov: vec![0.0; hist_len],
            modal: modal.as_ref().map(|m| m.work(nc, nt, rates)),
        })
        .collect();
    let mut variance = vec![vec![0.0; nt]; nc];
    let mut rate_variance = vec![vec![0.0; if rates { nt } else { 0 }]; nc];
    let mut rate_covariance = vec![vec![0.0; if rates { nt } else { 0 }]; nc];
    let mut converged = true;
    let mut total_lines = 0usize;
    let n_groups = groups.len().max(1);
    for (gi, (group, component, (lo, hi))) in groups.into_iter().enumerate() {
        let comps = model.paths[group[0]].roughness_components();
        let (envelope, spec) = comps[component];
        let on_group: Vec<bool> = model
            .wheels
            .iter()
            .map(|w| group.contains(&w.path))
            .collect();
        // the profile under the wheels of the group and its two rates
        let input = |om: f64, part: usize, ms: crate::motion::MotionSample, u: &mut [f64]| {
            u.iter_mut().for_each(|x| *x = 0.0);
            for (i, w) in model.wheels.iter().enumerate() {
                if !on_group[i] {
                    continue;
                }
                let x = ms.x + w.offset_m;
                let e = Complex::from_polar(1.0, om * x);
                let io = Complex::new(0.0, om);
                // a(x) e^{iΩx} and its rates: ẇ = v(a′ + iΩa)e,
                // ẅ = [acc (a′ + iΩa) + v² (a″ + 2iΩa′ − Ω²a)] e
                let (a, da, dda) = envelope.map_or((1.0, 0.0, 0.0), |env| env.eval(x));
                let z = a * e;
                let first = da + io * a;
                let zd = ms.v * first * e;
                let zdd = (ms.a * first + ms.v * ms.v * (dda + 2.0 * io * da - om * om * a)) * e;
                let pick = |c: Complex<f64>| if part == 0 { c.re } else { c.im };
                u[i] = pick(z);
                u[nw + i] = pick(zd);
                u[2 * nw + i] = pick(zdd);
            }
        };
        let group_wheels: Vec<(usize, f64)> = model
            .wheels
            .iter()
            .enumerate()
            .filter(|(i, _)| on_group[*i])
            .map(|(i, w)| (i, w.offset_m))
            .collect();
        // one line of the group's wheels by the modal recurrence, added to
        // `[var, rate var, cov]`
        let modal_line = |mp: &ModalPem,
                          om: f64,
                          g: f64,
                          mw: &mut ModalWork,
                          [var, rate_var, cov]: [&mut [f64]; 3]|
         -> Result<(), ModelError> {
            mp.line(
                om,
                g,
                &group_wheels,
                nw,
                &lin.dy,
                diff.as_ref(),
                mw,
                var,
                rate_var,
                cov,
            )
        };
        let one_frequency = |om: f64, g: f64, wk: &mut PemWork| -> Result<(), ModelError> {
            wk.var.iter_mut().for_each(|v| *v = 0.0);
            wk.rate_var.iter_mut().for_each(|v| *v = 0.0);
            wk.cov.iter_mut().for_each(|v| *v = 0.0);
            if let (Some(mp), Some(mw)) = (&modal, wk.modal.as_mut()) {
                return modal_line(mp, om, g, mw, [&mut wk.var, &mut wk.rate_var, &mut wk.cov]);
            }
            // real and imaginary parts are two real runs of the linear
            // system; |y|² and Re(y ẏ*) are sums over the two parts
            let level = substep_level(om);
            let m_sub = 1usize << level;
            for part in 0..2 {
                input(om, part, motion[0], &mut wk.u);
                if zero_state {
                    // the random part starts from zero (`random.start`)
                    wk.x.iter_mut().for_each(|v| *v = 0.0);
                } else {
                    // start at rest in equilibrium on the initial input
                    wk.bw.fill(0.0);
                    for i in 0..nw {
                        for r in 0..nx {
                            wk.bw[r] -= lin.b[(r, i)] * wk.u[i];
                        }
                    }
                    if a_lu.solve_mut(&mut wk.bw) {
                        wk.x.copy_from_slice(wk.bw.as_slice());
                    } else {
                        wk.x.iter_mut().for_each(|v| *v = 0.0);
                    }
                    for j in n..2 * n {
                        wk.x[j] = 0.0;
                    }
                }
                for k in 0..nt {
                    let xv = nalgebra::DVectorView::from_slice(&wk.x, nx);
                    let uv = nalgebra::DVectorView::from_slice(&wk.u, 3 * nw);
                    wk.y.gemv(1.0, &lin.cy, &xv, 0.0);
                    wk.y.gemv(1.0, &lin.dy, &uv, 1.0);
                    for c in 0..nc {
                        let yc = wk.y[c];
                        wk.var[c * nt + k] += g * yc * yc;
                        if rates {
                            wk.history[c * nt + k] = yc;
                        }
                    }
                    if k + 1 < nt {
                        let d = match (&disc_last_levels[level], k + 2 == nt) {
                            (Some(dl), true) => dl,
                            _ => &disc_levels[level],
                        };
                        for j in 1..=m_sub {
                            let ms = if j == m_sub {
                                motion[k + 1]
                            } else {
                                let f = j as f64 / m_sub as f64;
                                model.motion.sample(time[k] + f * (time[k + 1] - time[k]))
                            };
                            input(om, part, ms, &mut wk.u_next);
                            d.step(&wk.x, &wk.u, &wk.u_next, &mut wk.x_next)?;
                            std::mem::swap(&mut wk.x, &mut wk.x_next);
                            std::mem::swap(&mut wk.u, &mut wk.u_next);
                        }
                    }
                }
                if let Some(diff) = &diff {
                    for c in 0..nc {
                        let hist = &wk.history[c * nt..(c + 1) * nt];
                        diff.apply(hist, &mut wk.rate)
                            .map_err(|e| unsupported(e.to_string()))?;
                        for k in 0..nt {
                            let r = wk.rate[k];
                            wk.rate_var[c * nt + k] += g * r * r;
                            wk.cov[c * nt + k] += g * hist[k] * r;
                        }
                    }
                }
            }
            Ok(())
        };
        // Adaptive quadrature in u = ln Ω: 3-point Gauss–Legendre panels,
        // each compared with its two halves and split until the difference
        // is below PEM_RTOL × (panel's share of the band) of the channel's
        // largest variance, at every output time and channel. Lightly
        // damped modes make the integrand a narrow peak that a fixed grid
        // misses (the aircraft's fuselage bending, ζ = 0.13 %).
        let len = if rates { 3 * nc * nt } else { nc * nt };
        let (ulo, uhi) = (lo.ln(), hi.ln());
        let nodes_of = |panels: &[(f64, f64)]| -> Vec<(f64, f64)> {
            panels
                .iter()
                .flat_map(|&(u0, u1)| {
                    GL3.iter().map(move |&(x, w)| {
                        let u = 0.5 * (u0 + u1) + 0.5 * (u1 - u0) * x;
                        let om = u.exp();
                        (om, 0.5 * (u1 - u0) * w * om * spec.one_sided_rad(om))
                    })
                })
                .collect()
        };
        // one weighted line added to a panel's sums `o` ([var | rate var | cov]):
        // the modal recurrence accumulates into them directly
        let accumulate =
            |om: f64, g: f64, wk: &mut PemWork, o: &mut [f64]| -> Result<(), ModelError> {
                if let (Some(mp), Some(mw)) = (&modal, wk.modal.as_mut()) {
                    let (var, rest) = o.split_at_mut(nc * nt);
                    let (rate_var, cov) = rest.split_at_mut(hist_len);
                    return modal_line(mp, om, g, mw, [var, rate_var, cov]);
                }
                one_frequency(om, g, wk)?;
                for (a, b) in o[..nc * nt].iter_mut().zip(&wk.var) {
                    *a += b;
                }
                if rates {
                    for (a, b) in o[nc * nt..2 * nc * nt].iter_mut().zip(&wk.rate_var) {
                        *a += b;
                    }
                    for (a, b) in o[2 * nc * nt..].iter_mut().zip(&wk.cov) {
                        *a += b;
                    }
                }
                Ok(())
            };
        // weighted lines summed per group of `per` consecutive lines (a
        // panel), the panels in parallel, each panel's lines in order
        // (independent of the thread count)
        let eval = |lines: &[(f64, f64)],
                    per: usize,
                    work: &mut Vec<PemWork>|
         -> Result<Vec<Vec<f64>>, ModelError> {
            let units = lines.len().div_ceil(per);
            let mut out = vec![vec![0.0; len]; units];
            let width = work.len();
            for (ci, outs) in out.chunks_mut(width).enumerate() {
                let k = outs.len();
                outs.par_iter_mut()
                    .zip(work[..k].par_iter_mut())
                    .enumerate()
                    .map(|(i, (o, wk))| {
                        let u = ci * width + i;
                        for &(om, g) in &lines[u * per..((u + 1) * per).min(lines.len())] {
                            accumulate(om, g, wk, o)?;
                        }
                        Ok(())
                    })
                    .collect::<Result<Vec<()>, ModelError>>()?;
            }
            Ok(out)
        };
        // scale of each channel's variance from a coarse pass of 8 panels
        // per decade of the band; the tolerance, not the budget, decides
        // how far each is refined
        let decades = (uhi - ulo) / std::f64::consts::LN_10;
        let n0 = ((8.0 * decades).ceil() as usize).clamp(8, (n_freq / 3).max(8));
        let coarse: Vec<(f64, f64)> = (0..n0)
            .map(|i| {
                let f = |j: usize| ulo + (uhi - ulo) * j as f64 / n0 as f64;
                (f(i), f(i + 1))
            })
            .collect();
        let mut lines_used = 0usize;
        let budget = 10 * n_freq.max(9);
        let first = eval(&nodes_of(&coarse), 3, &mut work)?;
        lines_used += 3 * n0;
        let total_scale: Vec<f64> = {
            let mut t = vec![0.0f64; nc];
            let mut sum = vec![0.0f64; nc * nt];
            for pc in &first {
                for (a, b) in sum.iter_mut().zip(pc) {
                    *a += b;
                }
            }
            for c in 0..nc {
                for k in 0..nt {
                    t[c] = t[c].max(sum[c * nt + k].abs());
                }
            }
            t
        };
        // depth-first over the panels (bounded memory), in band order
        let mut stack: Vec<((f64, f64), Vec<f64>)> = coarse.into_iter().zip(first).rev().collect();
        let mut acc = vec![0.0; len];
        let mut finished_u = 0.0f64;
        while !stack.is_empty() {
            let take = stack.len().min(8);
            let batch: Vec<((f64, f64), Vec<f64>)> = stack.split_off(stack.len() - take);
            // (the batch is in reverse band order: the last element is next)
            let halves: Vec<(f64, f64)> = batch
                .iter()
                .rev()
                .flat_map(|&((u0, u1), _)| {
                    let m = 0.5 * (u0 + u1);
                    [(u0, m), (m, u1)]
                })
                .collect();
            let over_budget = lines_used + 3 * halves.len() > budget;
            converged &= !over_budget;
            let kids = if over_budget {
                vec![]
            } else {
                lines_used += 3 * halves.len();
                eval(&nodes_of(&halves), 3, &mut work)?
            };
            let mut keep = Vec::new();
            for (i, ((u0, u1), parent)) in batch.into_iter().rev().enumerate() {
                if over_budget {
                    for (a, b) in acc.iter_mut().zip(&parent) {
                        *a += b;
                    }
                    finished_u += u1 - u0;
                    continue;
                }
                let (a, b) = (&kids[2 * i], &kids[2 * i + 1]);
                let share = (u1 - u0) / (uhi - ulo);
                let mut err = 0.0f64;
                for c in 0..nc {
                    if total_scale[c] > 0.0 {
                        for k in 0..nt {
                            let j = c * nt + k;
                            err = err.max((parent[j] - a[j] - b[j]).abs() / total_scale[c]);
                        }
                    }
                }
                if err <= PEM_RTOL * share || (u1 - u0) < 1e-9 * (uhi - ulo) {
                    for j in 0..len {
                        acc[j] += a[j] + b[j];
                    }
                    finished_u += u1 - u0;
                } else {
                    let m = 0.5 * (u0 + u1);
                    keep.push(((u0, m), a.clone()));
                    keep.push(((m, u1), b.clone()));
                }
            }
            progress((gi as f64 + (finished_u / (uhi - ulo)).min(1.0)) / n_groups as f64);
            // continue with the halves still to refine, lowest first
            for k in keep.into_iter().rev() {
                stack.push(k);
            }
        }
        total_lines += lines_used;
        // the evolutionary spectrum: this component's lines on the fixed grid
        if !evo_grid.is_empty() {
            let inside: Vec<(usize, f64)> = evo_grid
                .iter()
                .enumerate()
                .filter(|&(_, &om)| om >= lo * (1.0 - 1e-12) && om <= hi * (1.0 + 1e-12))
                .map(|(j, &om)| (j, om))
                .collect();
            for chunk in inside.chunks(PEM_CHUNK) {
                work[..chunk.len()]
                    .par_iter_mut()
                    .zip(chunk.par_iter())
                    .map(|(wk, &(_, om))| one_frequency(om, spec.one_sided_rad(om), wk))
                    .collect::<Result<Vec<()>, ModelError>>()?;
                for (wk, &(j, _)) in work.iter().zip(chunk) {
                    for (e, &c) in evo_channels.iter().enumerate() {
                        for k in 0..nt {
                            evo_psd[e][j][k] += wk.var[c * nt + k];
                        }
                    }
                }
            }
            total_lines += inside.len();
        }
        for c in 0..nc {
            for k in 0..nt {
                variance[c][k] += acc[c * nt + k];
                if rates {
                    rate_variance[c][k] += acc[nc * nt + c * nt + k];
                    rate_covariance[c][k] += acc[2 * nc * nt + c * nt + k];
                }
            }
        }
    }
    let evo = evolutionary.map(|_| EvolutionarySpectrum {
        omega_rad_per_m: evo_grid,
        channels: evo_channels,
        psd_one_sided_per_rad_per_m: evo_psd,
    });
    Ok((
        PemMoments {
            variance,
            rate_variance,
            rate_covariance,
            lines: total_lines,
            converged,
            propagation: if modal.is_some() {
                PemPropagation::Modal
            } else {
                PemPropagation::Dense
            },
            substeps: modal.as_ref().map_or(0, |m| m.m_sub),
        },
        evo,
    ))
}

/// Lines run together before they are summed in order (bounds memory).
const CHUNK: usize = 16;

fn unsupported(reason: String) -> ModelError {
    ModelError::Unsupported {
        method: "pem (time-varying)",
        reason,
    }
}

/// The scenario of one pseudo-excitation run: only the roughness's
/// harmonic `sin(Ωx + phase)` on the group's paths, nothing else loads it.
fn line_scenario(base: &Scenario, group: &[String], omega: f64, phase: f64) -> Scenario {
    let mut sc = base.clone();
    sc.settings.gravity_m_per_s2 = 0.0;
    sc.random.realise = false;
    sc.simulation.start = StartKind::Static;
    sc.simulation.initial_velocities.clear();
    for e in &mut sc.elements {
        if let ElementSpec::SpeedSquared {
            coefficient_n_s2_per_m2,
            ..
        } = e
        {
            *coefficient_n_s2_per_m2 = 0.0;
        }
    }
    for p in &mut sc.paths {
        p.roughness = None;
        p.profile = if group.contains(&p.name) {
            vec![ProfileSpec::Harmonic {
                amplitude_m: 1.0,
                wavelength_m: std::f64::consts::TAU / omega,
                phase_rad: phase,
            }]
        } else {
            vec![]
        };
    }
    sc
}

/// Variances `[channel][time]` on the scenario's output grid of a linear
/// (time-varying) model over its paths' roughness, with `n_freq` frequency
/// lines per independent group of paths (rounded up to whole 3-point
/// panels). Refuses models with non-linear force laws.
pub fn pem_variance_time_varying(
    loaded: &Loaded,
    n_freq: usize,
) -> Result<(Vec<f64>, Vec<Vec<f64>>), ModelError> {
    let mut base = loaded.scenario.clone();
    base.random.realise = false;
    let build = |sc: &Scenario| -> Result<Model, ModelError> {
        crate::scenario::build::build(sc, &loaded.base_dir)
            .map_err(|e| unsupported(format!("{}: {e}", loaded.file)))
    };
    // weighted channels: each line's run filters them from rest afterwards
    let model = build(&base)?;
    // loads ∝ V² act on the mean only (removed from the runs below)
    let nonlinear: Vec<String> = model
        .elements
        .iter()
        .filter(|e| !e.law.is_linear() && e.law.reference_force_per_speed_squared().is_none())
        .map(|e| e.name.clone())
        .collect();
    if !nonlinear.is_empty() {
        return Err(unsupported(format!(
            "needs linear force laws (superposition); non-linear: {}; use montecarlo",
            nonlinear.join(", ")
        )));
    }
    if n_freq < 3 {
        return Err(unsupported(format!(
            "needs at least 3 frequency lines, got {n_freq}"
        )));
    }
    let groups = rough_groups(&model, "pem (time-varying)")?;
    // each line is a run over a harmonic profile; a modulated one is not
    crate::random::roughness::refuse_non_homogeneous(&model, "pem (time-varying)")?;
    let zero_state = base.random.start == RandomStart::ZeroState;
    let time = crate::time_domain::start::output_grid(&base.simulation);
    let (nc, nt) = (model.channels.len(), time.len());
    let mut variance = vec![vec![0.0; nt]; nc];
    for group in groups.into_iter().filter(|g| !g.is_empty()) {
        let Some(spec) = model.paths[group[0]].roughness.as_deref() else {
            continue;
        };
        let names: Vec<String> = group.iter().map(|&p| model.paths[p].name.clone()).collect();
        let (lo, hi) = integration_band_unestimated(spec).integrated_rad_per_m;
        let (ulo, uhi) = (lo.ln(), hi.ln());
        let panels = n_freq.div_ceil(3);
        let lines: Vec<(f64, f64)> = (0..panels)
            .flat_map(|i| {
                let u0 = ulo + (uhi - ulo) * i as f64 / panels as f64;
                let u1 = ulo + (uhi - ulo) * (i + 1) as f64 / panels as f64;
                GL3.iter().map(move |&(x, w)| {
                    let u = 0.5 * (u0 + u1) + 0.5 * (u1 - u0) * x;
                    let om = u.exp();
                    (om, 0.5 * (u1 - u0) * w * om * spec.one_sided_rad(om))
                })
            })
            .collect();
        for chunk in lines.chunks(CHUNK) {
            let parts: Vec<Result<Vec<Vec<f64>>, ModelError>> = chunk
                .par_iter()
                .map(|&(om, g)| {
                    let mut acc = vec![vec![0.0; nt]; nc];
                    for phase in [std::f64::consts::FRAC_PI_2, 0.0] {
                        let sc = line_scenario(&base, &names, om, phase);
                        let mut m = build(&sc)?;
                        if zero_state {
                            // zero random state: at rest on the flat profile
                            // while the harmonic is already under the wheels
                            m.start_heights = Some(vec![0.0; m.n_inputs()]);
                        }
                        let r = crate::time_domain::run::run(&m, &sc.simulation, &mut |_| {})?;
                        for (a, y) in acc.iter_mut().zip(&r.values) {
                            for (ak, yk) in a.iter_mut().zip(y) {
                                *ak += g * yk * yk;
                            }
                        }
                    }
                    Ok(acc)
                })
                .collect();
            for p in parts {
                for (v, a) in variance.iter_mut().zip(p?) {
                    for (vk, ak) in v.iter_mut().zip(a) {
                        *vk += ak;
                    }
                }
            }
        }
    }
    Ok((time, variance))
}

// ---------------------------------------------------------------------------
// modal propagation of the frequency lines

type C64 = Complex<f64>;

/// Output times propagated together before their channels are formed by
/// one complex GEMM `Y = (C_y V) Z` (bounds the block to `nx × 64`).
const MODAL_BLOCK: usize = 64;

/// Largest deviation (rad) of the input phase `Ω x_c(t)` from its chord over
/// one modal substep, `Ω |a| h²/8`: the only approximation of the modal
/// propagation (none at constant speed).
const MODAL_PHASE_CURVATURE: f64 = 1e-3;

/// `1/(m+2)!` for `m = 0..6`: the series of `φ₂` below [`PHI_SERIES_RADIUS`].
const INV_FACT_FROM_2: [f64; 6] = {
    let mut t = [0.0; 6];
    let mut f = 1.0;
    let mut m = 0;
    while m < 6 {
        f /= (m + 2) as f64;
        t[m] = f;
        m += 1;
    }
    t
};

/// |z| below which `φ₁, φ₂` come from their series: the six terms leave
/// `|z|⁶/8! < 2e-15` relative there, and above it the quotients lose at most
/// `ε/|z|²` < 6e-13 relative to the cancellation in `e^z − 1 − z`.
const PHI_SERIES_RADIUS: f64 = 0.02;

/// `φ₁(z) = (e^z − 1)/z` and `φ₂(z) = (φ₁(z) − 1)/z` given `e^z`, by the
/// series of `φ₂` below [`PHI_SERIES_RADIUS`], else by the quotients (one
/// complex reciprocal; the per-mode, per-step cost of a varying speed).
#[inline]
fn phi12(z: C64, ez: C64) -> (C64, C64) {
    if z.norm_sqr() < PHI_SERIES_RADIUS * PHI_SERIES_RADIUS {
        let mut p2 = C64::new(0.0, 0.0);
        for c in INV_FACT_FROM_2.iter().rev() {
            p2 = p2 * z + c;
        }
        (C64::new(1.0, 0.0) + z * p2, p2)
    } else {
        let inv = z.inv();
        let p1 = (ez - 1.0) * inv;
        (p1, (p1 - 1.0) * inv)
    }
}

/// The direct terms `(d₀ + q₁ d₁ + q₂ d₂) e^{iΩx}` of every channel into
/// `out[at..at + nc]`, in the complex type's order of operations (the same
/// bits), on split arrays so that the channel loop vectorises.
fn direct_terms(d: &[Soa; 3], q1: C64, q2: C64, eth: C64, out: &mut Soa, at: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU has AVX (checked just above)
            unsafe { direct_terms_avx(d, q1, q2, eth, out, at) };
            return;
        }
    }
    direct_terms_body(d, q1, q2, eth, out, at);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn direct_terms_avx(d: &[Soa; 3], q1: C64, q2: C64, eth: C64, out: &mut Soa, at: usize) {
    direct_terms_body(d, q1, q2, eth, out, at)
}

#[inline(always)]
fn direct_terms_body(d: &[Soa; 3], q1: C64, q2: C64, eth: C64, out: &mut Soa, at: usize) {
    let nc = d[0].re.len();
    let (d0r, d0i) = (&d[0].re[..nc], &d[0].im[..nc]);
    let (d1r, d1i) = (&d[1].re[..nc], &d[1].im[..nc]);
    let (d2r, d2i) = (&d[2].re[..nc], &d[2].im[..nc]);
    let (or, oi) = (&mut out.re[at..at + nc], &mut out.im[at..at + nc]);
    for c in 0..nc {
        let t1r = q1.re * d1r[c] - q1.im * d1i[c];
        let t1i = q1.re * d1i[c] + q1.im * d1r[c];
        let t2r = q2.re * d2r[c] - q2.im * d2i[c];
        let t2i = q2.re * d2i[c] + q2.im * d2r[c];
        let sr = (d0r[c] + t1r) + t2r;
        let si = (d0i[c] + t1i) + t2i;
        or[c] = sr * eth.re - si * eth.im;
        oi[c] = sr * eth.im + si * eth.re;
    }
}

/// `|y + d|²` elementwise for the block's channels `y` (complex, as stored)
/// and direct terms `d` (split), into `out` (its length bounds the loop).
fn block_norms(y: &[C64], d: &Soa, out: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU has AVX (checked just above)
            unsafe { block_norms_avx(y, d, out) };
            return;
        }
    }
    block_norms_body(y, d, out);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn block_norms_avx(y: &[C64], d: &Soa, out: &mut [f64]) {
    block_norms_body(y, d, out)
}

#[inline(always)]
fn block_norms_body(y: &[C64], d: &Soa, out: &mut [f64]) {
    let n = out.len();
    let (y, dr, di) = (&y[..n], &d.re[..n], &d.im[..n]);
    for i in 0..n {
        let (r, m) = (y[i].re + dr[i], y[i].im + di[i]);
        out[i] = r * r + m * m;
    }
}

/// The linearised model in modal coordinates for the pseudo-excitation
/// lines, and the motion on the substep grid.
struct ModalPem {
    lam: Vec<C64>,
    /// `V⁻¹ B` (modes × 3 inputs).
    cb: DMatrix<C64>,
    /// `V⁻¹ x₀` per unit input height (modes × wheels): the static start
    /// `x₀ = −A⁻¹ B_w w` with its velocities zeroed (zero for the zero-state start).
    s0: DMatrix<C64>,
    /// `C_y V` (channels × modes).
    cyv: DMatrix<C64>,
    /// The start in real arithmetic, as the dense propagation forms it:
    /// LU of `A` (`None` for the zero-state start or a singular `A`), `B`,
    /// `C_y`, `D_y` and the number of coordinates.
    start: Option<(nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>, usize)>,
    b: DMatrix<f64>,
    cy: DMatrix<f64>,
    dy: DMatrix<f64>,
    /// Motion on the substep grid (`(nt − 1) m + 1` points).
    fine: Vec<crate::motion::MotionSample>,
    /// Substep lengths (s), one per fine interval.
    fine_h: Vec<f64>,
    /// Substeps per output step.
    m_sub: usize,
    /// The distinct substep lengths (s).
    h_keys: Vec<f64>,
    /// `e^{λ_j h}` for each of them, split into real and imaginary parts.
    e_lam: Vec<Soa>,
    /// `λ` split into real and imaginary parts, for the vectorised
    /// varying-speed substep ([`vary_substep`]).
    lam_soa: Soa,
}

/// Complex numbers as separate real and imaginary arrays, so that a loop
/// over the modes vectorises.
#[derive(Clone, Debug, Default)]
struct Soa {
    re: Vec<f64>,
    im: Vec<f64>,
}

impl Soa {
    fn zeros(n: usize) -> Self {
        Self {
            re: vec![0.0; n],
            im: vec![0.0; n],
        }
    }

    fn from(v: &[C64]) -> Self {
        Self {
            re: v.iter().map(|z| z.re).collect(),
            im: v.iter().map(|z| z.im).collect(),
        }
    }

    fn at(&self, j: usize) -> C64 {
        C64::new(self.re[j], self.im[j])
    }

    fn put(&mut self, j: usize, z: C64) {
        self.re[j] = z.re;
        self.im[j] = z.im;
    }

    /// `self[j] += z`, as the complex type adds.
    fn add(&mut self, j: usize, z: C64) {
        self.re[j] += z.re;
        self.im[j] += z.im;
    }
}

/// The per-substep constants of [`vary_substep`].
#[derive(Clone, Copy)]
struct VaryStep {
    /// `e^{−iω̄h}`.
    w: C64,
    /// Input coefficients of `ẇ`, `ẅ` at the substep's end.
    q1: C64,
    q2: C64,
    /// Mean circular frequency `ω̄` (rad/s) and length `h` (s) of the substep.
    wbar: f64,
    h: f64,
    /// `e^{iΩx₁}` at the substep's end.
    eth: C64,
}

/// The line's modal state in split form and the scratch of one substep.
struct VaryState {
    z: Soa,
    c_prev: Soa,
    alpha: Soa,
    beta: Soa,
    gamma: Soa,
    c_next: Soa,
    zh: Soa,
    p1: Soa,
    p2: Soa,
}

impl VaryState {
    fn new(n: usize) -> Self {
        Self {
            z: Soa::zeros(n),
            c_prev: Soa::zeros(n),
            alpha: Soa::zeros(n),
            beta: Soa::zeros(n),
            gamma: Soa::zeros(n),
            c_next: Soa::zeros(n),
            zh: Soa::zeros(n),
            p1: Soa::zeros(n),
            p2: Soa::zeros(n),
        }
    }
}

/// One varying-speed substep of every mode:
/// `z ← e^{λh} z + e^{iΩx₁} h (c₀ (φ₁ − φ₂) + c₁ φ₂)` with `φ_k((λ − iω̄)h)`
/// ([`phi12`]). The arithmetic is that of the complex type, written out on
/// split arrays in the same order (so the same bits), which lets the mode
/// loops vectorise; on x86-64 with AVX the same code is compiled for AVX
/// (chosen at run time; AVX adds no fused multiply–add, so again the same
/// bits).
fn vary_substep(lam: &Soa, el: &Soa, st: &mut VaryState, k: VaryStep) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU has AVX (checked just above)
            unsafe { vary_substep_avx(lam, el, st, k) };
            return;
        }
    }
    vary_substep_body(lam, el, st, k);
}

/// [`vary_substep_body`] compiled for AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn vary_substep_avx(lam: &Soa, el: &Soa, st: &mut VaryState, k: VaryStep) {
    vary_substep_body(lam, el, st, k)
}

#[inline(always)]
fn vary_substep_body(lam: &Soa, el: &Soa, st: &mut VaryState, k: VaryStep) {
    let n = lam.re.len();
    let (w, q1, q2, wbar, h) = (k.w, k.q1, k.q2, k.wbar, k.h);
    let r2 = PHI_SERIES_RADIUS * PHI_SERIES_RADIUS;
    let mut small = false;
    {
        let (ar, ai) = (&st.alpha.re[..n], &st.alpha.im[..n]);
        let (br, bi) = (&st.beta.re[..n], &st.beta.im[..n]);
        let (gr, gi) = (&st.gamma.re[..n], &st.gamma.im[..n]);
        let (lr, li) = (&lam.re[..n], &lam.im[..n]);
        let (er, ei) = (&el.re[..n], &el.im[..n]);
        let (cr, ci) = (&mut st.c_next.re[..n], &mut st.c_next.im[..n]);
        let (zr, zi) = (&mut st.zh.re[..n], &mut st.zh.im[..n]);
        let (p1r, p1i) = (&mut st.p1.re[..n], &mut st.p1.im[..n]);
        let (p2r, p2i) = (&mut st.p2.re[..n], &mut st.p2.im[..n]);
        for j in 0..n {
            // c₁ = α + q₁ β + q₂ γ
            let t1r = q1.re * br[j] - q1.im * bi[j];
            let t1i = q1.re * bi[j] + q1.im * br[j];
            let t2r = q2.re * gr[j] - q2.im * gi[j];
            let t2i = q2.re * gi[j] + q2.im * gr[j];
            cr[j] = (ar[j] + t1r) + t2r;
            ci[j] = (ai[j] + t1i) + t2i;
            // (λ − iω̄) h and e^{(λ − iω̄)h} = e^{λh} e^{−iω̄h}
            let hr = (lr[j] - 0.0) * h;
            let hi = (li[j] - wbar) * h;
            zr[j] = hr;
            zi[j] = hi;
            let ezr = er[j] * w.re - ei[j] * w.im;
            let ezi = er[j] * w.im + ei[j] * w.re;
            // the quotients (the series replaces them below where small)
            let ns = hr * hr + hi * hi;
            small |= ns < r2;
            let (ir, ii) = (hr / ns, -hi / ns);
            let (ur, ui) = (ezr - 1.0, ezi);
            let (a1r, a1i) = (ur * ir - ui * ii, ur * ii + ui * ir);
            p1r[j] = a1r;
            p1i[j] = a1i;
            let (vr, vi) = (a1r - 1.0, a1i);
            p2r[j] = vr * ir - vi * ii;
            p2i[j] = vr * ii + vi * ir;
        }
    }
    if small {
        for j in 0..n {
            let zh = st.zh.at(j);
            if zh.norm_sqr() < r2 {
                let (p1, p2) = phi12(zh, C64::new(0.0, 0.0));
                st.p1.put(j, p1);
                st.p2.put(j, p2);
            }
        }
    }
    let eh = k.eth * h;
    let (er, ei) = (&el.re[..n], &el.im[..n]);
    let (zr, zi) = (&mut st.z.re[..n], &mut st.z.im[..n]);
    let (cpr, cpi) = (&mut st.c_prev.re[..n], &mut st.c_prev.im[..n]);
    let (cr, ci) = (&st.c_next.re[..n], &st.c_next.im[..n]);
    let (p1r, p1i) = (&st.p1.re[..n], &st.p1.im[..n]);
    let (p2r, p2i) = (&st.p2.re[..n], &st.p2.im[..n]);
    for j in 0..n {
        // e^{λh} z
        let ar = er[j] * zr[j] - ei[j] * zi[j];
        let ai = er[j] * zi[j] + ei[j] * zr[j];
        // c₀ (φ₁ − φ₂) + c₁ φ₂
        let (dr, di) = (p1r[j] - p2r[j], p1i[j] - p2i[j]);
        let ur = cpr[j] * dr - cpi[j] * di;
        let ui = cpr[j] * di + cpi[j] * dr;
        let vr = cr[j] * p2r[j] - ci[j] * p2i[j];
        let vi = cr[j] * p2i[j] + ci[j] * p2r[j];
        let (sr, si) = (ur + vr, ui + vi);
        let br = eh.re * sr - eh.im * si;
        let bi = eh.re * si + eh.im * sr;
        zr[j] = ar + br;
        zi[j] = ai + bi;
        cpr[j] = cr[j];
        cpi[j] = ci[j];
    }
}

/// Buffers of one modal line.
struct ModalWork {
    /// Constant-speed step `h c φ₁(μh)` of the cached `(h, ω̄)`.
    k_const: Vec<C64>,
    /// Outputs at the start in real arithmetic, used when `exact_start`.
    y_start: Vec<C64>,
    exact_start: bool,
    zblock: DMatrix<C64>,
    yblock: DMatrix<C64>,
    /// The direct terms `D_y u` of the block's times, `[col·nc + c]`, split.
    direct: Soa,
    /// The line's direct-term coefficients `d₀, d₁, d₂` (channels; `D_y`'s
    /// height, rate and acceleration columns times the wheel lags), split.
    d_soa: [Soa; 3],
    /// `|y|²` of the block's times, `[col·nc + c]`.
    norms: Vec<f64>,
    /// The modal state `z`, `c₀` and the substep's scratch in split form
    /// (the line's state while it is marched).
    vs: VaryState,
    /// Complex channel histories `c * nt + k` (rates only).
    yhist: Vec<C64>,
    re: Vec<f64>,
    im: Vec<f64>,
    dre: Vec<f64>,
    dim: Vec<f64>,
}

impl ModalPem {
    /// `None` where `A` has no well-conditioned eigenvector basis (the dense
    /// propagation is used then).
    fn new(
        model: &Model,
        lin: &LinearModel,
        time: &[f64],
        omega_max: f64,
    ) -> Result<Option<Self>, ModelError> {
        let basis = match crate::random::modal::diagonalise(
            &lin.a,
            crate::random::modal::MAX_EIGENVECTOR_CONDITION,
        ) {
            Ok(b) => b,
            Err(_) => return Ok(None),
        };
        let nx = lin.a.nrows();
        let nw = model.n_inputs();
        let n = model.n();
        let to_c = |m: &DMatrix<f64>| m.map(|x| C64::new(x, 0.0));
        let cb = &basis.inverse * to_c(&lin.b);
        let zero_state = model.random_start == crate::scenario::schema::RandomStart::ZeroState;
        let mut x0 = DMatrix::<f64>::zeros(nx, nw);
        let mut start = None;
        if !zero_state {
            let lu = lin.a.clone().lu();
            if let Some(mut s) = lu.solve(&lin.b.columns(0, nw).clone_owned()) {
                s.rows_mut(n, n).fill(0.0);
                x0 = -s;
                start = Some((lu, n));
            }
        }
        let s0 = &basis.inverse * to_c(&x0);
        let cyv = to_c(&lin.cy) * &basis.vectors;
        // substeps: the phase's deviation from its chord below MODAL_PHASE_CURVATURE
        let nt = time.len();
        let a_max = time
            .iter()
            .map(|&t| model.motion.sample(t).a.abs())
            .fold(0.0f64, f64::max);
        let h_max = time.windows(2).map(|w| w[1] - w[0]).fold(0.0f64, f64::max);
        let need = (omega_max * a_max * h_max * h_max / (8.0 * MODAL_PHASE_CURVATURE)).sqrt();
        let m_sub = if need <= 1.0 {
            1
        } else {
            (need.ceil() as usize)
                .next_power_of_two()
                .min(1 << PEM_MAX_SUBSTEP_LEVEL)
        };
        let mut fine = Vec::with_capacity((nt - 1) * m_sub + 1);
        let mut fine_h = Vec::with_capacity((nt - 1) * m_sub);
        fine.push(model.motion.sample(time[0]));
        for k in 0..nt - 1 {
            let h = (time[k + 1] - time[k]) / m_sub as f64;
            for j in 1..=m_sub {
                let t = if j == m_sub {
                    time[k + 1]
                } else {
                    time[k] + j as f64 * h
                };
                fine.push(model.motion.sample(t));
                fine_h.push(h);
            }
        }
        let mut h_keys: Vec<f64> = Vec::new();
        for &h in &fine_h {
            if !h_keys.contains(&h) {
                h_keys.push(h);
            }
        }
        let e_lam = h_keys
            .iter()
            .map(|&h| {
                let e: Vec<C64> = basis.eigenvalues.iter().map(|l| (l * h).exp()).collect();
                Soa::from(&e)
            })
            .collect();
        let lam_soa = Soa::from(&basis.eigenvalues);
        Ok(Some(Self {
            lam: basis.eigenvalues,
            cb,
            s0,
            cyv,
            start,
            b: lin.b.clone(),
            cy: lin.cy.clone(),
            dy: lin.dy.clone(),
            fine,
            fine_h,
            m_sub,
            h_keys,
            e_lam,
            lam_soa,
        }))
    }

    fn work(&self, nc: usize, nt: usize, rates: bool) -> ModalWork {
        let nx = self.lam.len();
        let z = || vec![C64::new(0.0, 0.0); nx];
        let zc = || vec![C64::new(0.0, 0.0); nc];
        ModalWork {
            k_const: z(),
            y_start: zc(),
            exact_start: false,
            vs: VaryState::new(nx),
            zblock: DMatrix::zeros(nx, MODAL_BLOCK),
            yblock: DMatrix::zeros(nc, MODAL_BLOCK),
            direct: Soa::zeros(nc * MODAL_BLOCK),
            d_soa: [Soa::zeros(nc), Soa::zeros(nc), Soa::zeros(nc)],
            norms: vec![0.0; nc * MODAL_BLOCK],
            yhist: vec![C64::new(0.0, 0.0); if rates { nc * nt } else { 0 }],
            re: vec![0.0; if rates { nt } else { 0 }],
            im: vec![0.0; if rates { nt } else { 0 }],
            dre: vec![0.0; if rates { nt } else { 0 }],
            dim: vec![0.0; if rates { nt } else { 0 }],
        }
    }

    /// One line `Ω` (rad/m) of weight `g` (m²) on the wheels `(index, offset
    /// m)` of a group: `var[c·nt + k] = g |y_Ω(t_k)|²` and, with `diff`, the
    /// rate moments, as the dense propagation fills them.
    #[allow(clippy::too_many_arguments)] // the line, its wheels, the output maps and the buffers
    #[allow(clippy::needless_range_loop)] // modes j and channels c index several arrays at once
    fn line(
        &self,
        om: f64,
        g: f64,
        wheels: &[(usize, f64)],
        nw: usize,
        dy: &DMatrix<f64>,
        diff: Option<&crate::random::extremes::Differentiator>,
        mw: &mut ModalWork,
        var: &mut [f64],
        rate_var: &mut [f64],
        cov: &mut [f64],
    ) -> Result<(), ModelError> {
        let nx = self.lam.len();
        let nc = self.cyv.nrows();
        let nt = (self.fine.len() - 1) / self.m_sub + 1;
        let io = C64::new(0.0, om);
        let vs = &mut mw.vs;
        for v in [&mut vs.alpha, &mut vs.beta, &mut vs.gamma, &mut vs.z]
            .into_iter()
            .chain(mw.d_soa.iter_mut())
        {
            v.re.fill(0.0);
            v.im.fill(0.0);
        }
        let x0 = self.fine[0].x;
        for &(i, l) in wheels {
            let e = C64::from_polar(1.0, om * l);
            let e0 = C64::from_polar(1.0, om * (x0 + l));
            for j in 0..nx {
                vs.alpha.add(j, self.cb[(j, i)] * e);
                vs.beta.add(j, self.cb[(j, nw + i)] * e);
                vs.gamma.add(j, self.cb[(j, 2 * nw + i)] * e);
                vs.z.add(j, self.s0[(j, i)] * e0);
            }
            for c in 0..nc {
                mw.d_soa[0].add(c, dy[(c, i)] * e);
                mw.d_soa[1].add(c, dy[(c, nw + i)] * e);
                mw.d_soa[2].add(c, dy[(c, 2 * nw + i)] * e);
            }
        }
        // input coefficients of ẇ and ẅ relative to w: iΩv and iΩa − Ω²v²
        let q = |s: &crate::motion::MotionSample| (io * s.v, io * s.a - om * om * s.v * s.v);
        let (q1, q2) = q(&self.fine[0]);
        for j in 0..nx {
            let c = vs.alpha.at(j) + q1 * vs.beta.at(j) + q2 * vs.gamma.at(j);
            vs.c_prev.put(j, c);
        }
        let mut filled = 0usize; // columns in the block
        let mut k0 = 0usize; // output index of the block's first column
        let mut cached: Option<(f64, f64)> = None;
        let mut record = |s: &crate::motion::MotionSample,
                          eth: C64,
                          mw: &mut ModalWork,
                          filled: &mut usize,
                          k0: &mut usize,
                          last: bool| {
            let col = *filled;
            let zcol = &mut mw.zblock.as_mut_slice()[col * nx..(col + 1) * nx];
            for ((z, r), i) in zcol.iter_mut().zip(&mw.vs.z.re).zip(&mw.vs.z.im) {
                *z = C64::new(*r, *i);
            }
            let (q1, q2) = q(s);
            direct_terms(&mw.d_soa, q1, q2, eth, &mut mw.direct, col * nc);
            *filled += 1;
            if *filled == MODAL_BLOCK || last {
                let cols = *filled;
                // Y = (C_y V) Z, one BLAS-3 product for the block's times
                let _ = trackdyn_linear::kernels::gemm_complex(
                    &mut mw.yblock,
                    false,
                    C64::new(1.0, 0.0),
                    &self.cyv,
                    trackdyn_linear::kernels::Op::Plain,
                    &mw.zblock,
                    trackdyn_linear::kernels::Op::Plain,
                );
                // |y|² down the block's columns (contiguous), then into the
                // channel rows; the start's exact outputs replace column 0
                block_norms(mw.yblock.as_slice(), &mw.direct, &mut mw.norms[..cols * nc]);
                let start = *k0 == 0 && mw.exact_start;
                if start {
                    for c in 0..nc {
                        mw.norms[c] = mw.y_start[c].norm_sqr();
                    }
                }
                for c in 0..nc {
                    let row = c * nt + *k0;
                    for cidx in 0..cols {
                        var[row + cidx] += g * mw.norms[cidx * nc + c];
                    }
                }
                if !mw.yhist.is_empty() {
                    // y = Y + D u in place, down the columns, then into the
                    // channel histories
                    let yb = &mut mw.yblock.as_mut_slice()[..cols * nc];
                    for ((y, r), i) in yb.iter_mut().zip(&mw.direct.re).zip(&mw.direct.im) {
                        *y = C64::new(y.re + r, y.im + i);
                    }
                    if start {
                        yb[..nc].copy_from_slice(&mw.y_start);
                    }
                    for c in 0..nc {
                        let row = c * nt + *k0;
                        for (cidx, h) in mw.yhist[row..row + cols].iter_mut().enumerate() {
                            *h = yb[cidx * nc + c];
                        }
                    }
                }
                *k0 += cols;
                *filled = 0;
            }
        };
        let mut eth_prev = C64::from_polar(1.0, om * self.fine[0].x);
        if let Some((lu, n)) = &self.start {
            // the static start's outputs in real arithmetic, as the dense
            // propagation forms them (its exact zeros, e.g. accelerations,
            // stay zero rather than modal round-off)
            let s = self.fine[0];
            let nw3 = self.b.ncols();
            let nxr = self.b.nrows();
            let mut y0 = [DVector::<f64>::zeros(nc), DVector::<f64>::zeros(nc)];
            for (part, y) in y0.iter_mut().enumerate() {
                let mut u = DVector::<f64>::zeros(nw3);
                for &(i, l) in wheels {
                    let z = C64::from_polar(1.0, om * (s.x + l));
                    let zd = io * s.v * z;
                    let zdd = (io * s.a - om * om * s.v * s.v) * z;
                    let pick = |c: C64| if part == 0 { c.re } else { c.im };
                    u[i] = pick(z);
                    u[nw + i] = pick(zd);
                    u[2 * nw + i] = pick(zdd);
                }
                let mut bw = DVector::<f64>::zeros(nxr);
                for i in 0..nw {
                    for r in 0..nxr {
                        bw[r] -= self.b[(r, i)] * u[i];
                    }
                }
                if lu.solve_mut(&mut bw) {
                    for j in *n..2 * *n {
                        bw[j] = 0.0;
                    }
                } else {
                    bw.fill(0.0);
                }
                y.gemv(1.0, &self.cy, &bw, 0.0);
                y.gemv(1.0, &self.dy, &u, 1.0);
            }
            for c in 0..nc {
                let y = C64::new(y0[0][c], y0[1][c]);
                mw.y_start[c] = y;
            }
            mw.exact_start = true;
        } else {
            mw.exact_start = false;
        }
        record(&self.fine[0], eth_prev, mw, &mut filled, &mut k0, nt == 1);
        for p in 0..self.fine.len() - 1 {
            let (s0, s1) = (&self.fine[p], &self.fine[p + 1]);
            let h = self.fine_h[p];
            let hi = self.h_keys.iter().position(|&x| x == h).unwrap_or(0);
            let el = &self.e_lam[hi];
            let eth = C64::from_polar(1.0, om * s1.x);
            let steady = s0.v == s1.v && s0.a == 0.0 && s1.a == 0.0;
            if steady {
                // constant speed: c constant, ω̄ = Ωv exactly; the step's
                // h c φ₁(μh) is reused while (h, v) repeat
                let wbar = om * s0.v;
                if cached != Some((h, wbar)) {
                    let w = C64::from_polar(1.0, -wbar * h);
                    for j in 0..nx {
                        let zh = (self.lam[j] - C64::new(0.0, wbar)) * h;
                        let (p1, _) = phi12(zh, el.at(j) * w);
                        mw.k_const[j] = mw.vs.c_prev.at(j) * p1 * h;
                    }
                    cached = Some((h, wbar));
                }
                for j in 0..nx {
                    let z = el.at(j) * mw.vs.z.at(j) + eth * mw.k_const[j];
                    mw.vs.z.put(j, z);
                }
            } else {
                cached = None;
                let wbar = om * (s1.x - s0.x) / h;
                // e^{−iω̄h} = e^{iΩx₀} / e^{iΩx₁}
                let w = eth_prev * eth.conj();
                let (q1, q2) = q(s1);
                let step = VaryStep {
                    w,
                    q1,
                    q2,
                    wbar,
                    h,
                    eth,
                };
                vary_substep(&self.lam_soa, el, &mut mw.vs, step);
            }
            if (p + 1) % self.m_sub == 0 {
                let k = (p + 1) / self.m_sub;
                record(s1, eth, mw, &mut filled, &mut k0, k + 1 == nt);
            }
            eth_prev = eth;
        }
        if let Some(diff) = diff {
            let unsupported = |e: String| ModelError::Unsupported {
                method: "pem",
                reason: e,
            };
            for c in 0..nc {
                for k in 0..nt {
                    let y = mw.yhist[c * nt + k];
                    mw.re[k] = y.re;
                    mw.im[k] = y.im;
                }
                diff.apply(&mw.re, &mut mw.dre)
                    .map_err(|e| unsupported(e.to_string()))?;
                diff.apply(&mw.im, &mut mw.dim)
                    .map_err(|e| unsupported(e.to_string()))?;
                for k in 0..nt {
                    let (r, i) = (mw.dre[k], mw.dim[k]);
                    rate_var[c * nt + k] += g * (r * r + i * i);
                    cov[c * nt + k] += g * (mw.re[k] * r + mw.im[k] * i);
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The substep as complex arithmetic, mode by mode.
    fn reference(lam: &[C64], el: &[C64], st: &mut VaryState, k: VaryStep) {
        for j in 0..lam.len() {
            let c_next = st.alpha.at(j) + k.q1 * st.beta.at(j) + k.q2 * st.gamma.at(j);
            let zh = (lam[j] - C64::new(0.0, k.wbar)) * k.h;
            let (p1, p2) = phi12(zh, el[j] * k.w);
            let z = el[j] * st.z.at(j) + k.eth * k.h * (st.c_prev.at(j) * (p1 - p2) + c_next * p2);
            st.z.put(j, z);
            st.c_prev.put(j, c_next);
        }
    }

    #[test]
    fn the_split_substep_gives_the_bits_of_complex_arithmetic() {
        // 11 modes (not a multiple of the vector width), two of them with
        // |(λ − iω̄)h| below the series radius
        let n = 11;
        let c = |a: f64, b: f64| C64::new(a, b);
        let lam: Vec<C64> = (0..n)
            .map(|j| match j {
                3 => c(-1e-3, 50.0),
                7 => c(-2e-3, 50.1),
                _ => c(-0.3 - 0.7 * j as f64, 9.0 * j as f64 - 20.0),
            })
            .collect();
        let h = 2e-4;
        let el: Vec<C64> = lam.iter().map(|l| (l * h).exp()).collect();
        let k = VaryStep {
            w: C64::from_polar(1.0, -50.0 * h),
            q1: c(0.1, 3.0),
            q2: c(-2.0, 0.5),
            wbar: 50.0,
            h,
            eth: C64::from_polar(1.0, 0.37),
        };
        let fill = |st: &mut VaryState, seed: f64| {
            for j in 0..n {
                let f = |m: f64| ((j as f64 + 1.0) * m + seed).sin();
                st.alpha.put(j, c(f(1.1), f(1.3)));
                st.beta.put(j, c(f(1.7), f(2.3)));
                st.gamma.put(j, c(f(2.9), f(3.1)));
                st.z.put(j, c(f(3.7), f(4.1)));
                st.c_prev.put(j, c(f(4.3), f(4.7)));
            }
        };
        let (mut a, mut b) = (VaryState::new(n), VaryState::new(n));
        fill(&mut a, 0.2);
        fill(&mut b, 0.2);
        let (lam_soa, el_soa) = (Soa::from(&lam), Soa::from(&el));
        for _ in 0..5 {
            vary_substep(&lam_soa, &el_soa, &mut a, k);
            reference(&lam, &el, &mut b, k);
        }
        for j in 0..n {
            for (x, y) in [(a.z.at(j), b.z.at(j)), (a.c_prev.at(j), b.c_prev.at(j))] {
                assert_eq!(x.re.to_bits(), y.re.to_bits(), "mode {j}");
                assert_eq!(x.im.to_bits(), y.im.to_bits(), "mode {j}");
            }
        }
        // the series modes were taken
        assert!(((lam[3] - C64::new(0.0, k.wbar)) * h).norm() < PHI_SERIES_RADIUS);
    }

    #[test]
    fn the_split_direct_terms_and_norms_give_the_bits_of_complex_arithmetic() {
        let nc = 13;
        let c = |a: f64, b: f64| C64::new(a, b);
        let d: Vec<Vec<C64>> = (0..3)
            .map(|m| {
                (0..nc)
                    .map(|i| {
                        c(
                            (i as f64 * 1.3 + m as f64).sin(),
                            (i as f64 * 0.7 - m as f64).cos(),
                        )
                    })
                    .collect()
            })
            .collect();
        let (q1, q2, eth) = (c(0.2, 7.5), c(-3.1, 0.4), C64::from_polar(1.0, 2.2));
        let soa = [Soa::from(&d[0]), Soa::from(&d[1]), Soa::from(&d[2])];
        let mut out = Soa::zeros(2 * nc);
        direct_terms(&soa, q1, q2, eth, &mut out, nc);
        let y: Vec<C64> = (0..2 * nc)
            .map(|i| c((i as f64).cos(), (i as f64 * 1.9).sin()))
            .collect();
        let mut norms = vec![0.0; 2 * nc];
        block_norms(&y, &out, &mut norms);
        for i in 0..nc {
            let want = (d[0][i] + q1 * d[1][i] + q2 * d[2][i]) * eth;
            let got = out.at(nc + i);
            assert_eq!(
                (got.re.to_bits(), got.im.to_bits()),
                (want.re.to_bits(), want.im.to_bits())
            );
            let n = (y[nc + i] + want).norm_sqr();
            assert_eq!(norms[nc + i].to_bits(), n.to_bits());
        }
    }
}
