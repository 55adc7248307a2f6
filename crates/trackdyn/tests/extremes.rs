//! Level crossings, first passage and extremes (`trackdyn::random::extremes`) against
//! closed forms, direct quadrature and simulated Gaussian processes; the
//! rate moments of the pseudo-excitation method and of Monte Carlo against
//! each other and against identities.
//!
//! Simulated processes: (a) a sum of random-phase cosines (the spectral
//! representation, Shinozuka & Deodatis, Appl. Mech. Rev. 44 (1991)) whose
//! variance and rate variance are known exactly from the amplitudes;
//! (b) a linear oscillator driven by white noise, sampled exactly as the
//! Gaussian Markov chain `s_{k+1} = Φ s_k + L ξ_k` with `L Lᵀ = P − Φ P Φᵀ`
//! (P the stationary covariance, `diag(σ², ω_n² σ²)`), so every sample is
//! exactly Gaussian and stationary and Rice's ν₀ is ω_n/2π exactly.

mod common;
use common::*;
use std::f64::consts::TAU;
use trackdyn::random::extremes::{
    davenport_peak_factor, rice_rate, Barrier, Differentiator, ExtremeRun, ExtremesError,
    GaussianState,
};

use common::SplitMix as Rng;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

// ---------------------------------------------------------------- formulas

#[test]
fn general_rate_reduces_to_rice_for_a_stationary_state() {
    let (m, s, sd) = (0.3, 2.0, 5.0);
    let st = GaussianState::stationary(m, s, sd).unwrap();
    for u in [-3.0, -1.0, 0.0, 0.5, 1.0, 2.0, 4.0, 8.0] {
        let b = m + u * s;
        let want = sd / (TAU * s) * (-0.5f64 * u * u).exp();
        let got = st.upcrossing_rate(b).unwrap();
        assert!(rel(got, want) < 1e-13, "u = {u}: {got} vs Rice {want}");
        assert!(rel(rice_rate(b, m, s, sd).unwrap(), want) < 1e-13);
        // a stationary process crosses down as often as up
        assert!(rel(st.downcrossing_rate(b).unwrap(), want) < 1e-13);
    }
    assert!(rel(st.zero_upcrossing_rate(), sd / (TAU * s)) < 1e-15);
}

/// `∫₀^∞ v p(b, v) dv` (up) or `∫_{−∞}^0 |v| p(b, v) dv` (down) of the
/// bivariate normal density written out, by composite Simpson.
fn crossing_integral(st: &GaussianState, b: f64, up: bool) -> f64 {
    let (m, md, s, sd, r) = (st.mean, st.mean_rate, st.std, st.rate_std, st.correlation);
    let q = 1.0 - r * r;
    let density = |y: f64, v: f64| {
        let (a, c) = ((y - m) / s, (v - md) / sd);
        (-(a * a - 2.0 * r * a * c + c * c) / (2.0 * q)).exp() / (TAU * s * sd * q.sqrt())
    };
    let top = md.abs() + 14.0 * sd;
    let n = 40_000;
    let h = top / n as f64;
    let mut sum = 0.0;
    for k in 0..=n {
        let v = if up { k as f64 * h } else { -(k as f64) * h };
        let w = if k == 0 || k == n {
            1.0
        } else if k % 2 == 1 {
            4.0
        } else {
            2.0
        };
        sum += w * v.abs() * density(b, v);
    }
    sum * h / 3.0
}

#[test]
fn general_rate_equals_the_direct_integral_with_correlation_and_mean_rate() {
    for &(m, md, s, sd, r) in &[
        (0.1, -0.7, 0.5, 3.0, 0.6),
        (-2.0, 4.0, 1.5, 2.0, -0.95),
        (0.0, 0.3, 1.0, 1.0, 0.2),
    ] {
        let st = GaussianState::new(m, md, s, sd, r).unwrap();
        for u in [-2.5, -0.5, 0.0, 1.0, 2.5] {
            let b = m + u * s;
            let want = crossing_integral(&st, b, true);
            let got = st.upcrossing_rate(b).unwrap();
            // the quadrature's own error reaches ~2e-9 on the steepest tails
            assert!(
                rel(got, want) < 1e-8,
                "up, {st:?}, u = {u}: {got} vs {want}"
            );
            let want = crossing_integral(&st, b, false);
            let got = st.downcrossing_rate(b).unwrap();
            assert!(
                rel(got, want) < 1e-8,
                "down, {st:?}, u = {u}: {got} vs {want}"
            );
        }
    }
    // a large upward mean rate far above the level: almost every sample
    // path crosses up, at the rate p_y(b)·ṁ
    let st = GaussianState::new(0.0, 50.0, 1.0, 1.0, 0.0).unwrap();
    let nu = st.upcrossing_rate(0.5).unwrap();
    let want = 50.0 * (-0.125f64).exp() / (TAU).sqrt();
    assert!(rel(nu, want) < 1e-12, "{nu} vs {want}");
}

#[test]
fn from_moments_builds_the_correlation() {
    let st = GaussianState::from_moments(1.0, 2.0, 4.0, 9.0, 3.0).unwrap();
    assert!((st.std - 2.0).abs() < 1e-15 && (st.rate_std - 3.0).abs() < 1e-15);
    assert!((st.correlation - 0.5).abs() < 1e-15);
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    assert!(matches!(
        GaussianState::new(f64::NAN, 0.0, 1.0, 1.0, 0.0),
        Err(ExtremesError::NonFinite { .. })
    ));
    assert!(matches!(
        GaussianState::new(0.0, 0.0, -1.0, 1.0, 0.0),
        Err(ExtremesError::Negative { .. })
    ));
    assert!(matches!(
        GaussianState::from_moments(0.0, 0.0, 1.0, 1.0, 1.5),
        Err(ExtremesError::CorrelationOutOfRange { .. })
    ));
    let st = GaussianState::stationary(0.0, 1.0, 1.0).unwrap();
    assert!(st.upcrossing_rate(f64::INFINITY).is_err());
    let zero = GaussianState::stationary(1.0, 0.0, 1.0).unwrap();
    assert_eq!(zero.upcrossing_rate(2.0).unwrap(), 0.0);
    assert!(matches!(
        zero.upcrossing_rate(1.0),
        Err(ExtremesError::DegenerateAtLevel { .. })
    ));
    assert!(matches!(
        ExtremeRun::new(vec![0.0, 0.0], vec![st; 2], Barrier::Upper),
        Err(ExtremesError::TimesNotIncreasing { .. })
    ));
    assert!(matches!(
        ExtremeRun::new(vec![0.0, 1.0], vec![st; 3], Barrier::Upper),
        Err(ExtremesError::LengthMismatch { .. })
    ));
    let run = ExtremeRun::stationary(st, 100.0, Barrier::Symmetric).unwrap();
    assert!(matches!(
        run.expected_crossings(-1.0),
        Err(ExtremesError::NonPositiveSymmetricLevel { .. })
    ));
    for p in [0.0, 1.0, f64::NAN] {
        assert!(run.level_with_exceedance(p).is_err());
    }
    // one expected crossing at most: no mean extreme
    let short = ExtremeRun::stationary(st, 1.0, Barrier::Upper).unwrap();
    assert!(matches!(
        short.mean_extreme(),
        Err(ExtremesError::TooFewCrossings { .. })
    ));
    assert!(davenport_peak_factor(1.0, 0.5).is_err());
    assert!(davenport_peak_factor(f64::NAN, 10.0).is_err());
    assert!(Differentiator::new(&[0.0]).is_err());
}

#[test]
fn extreme_quantiles_match_the_stationary_closed_form() {
    // For a stationary run F(b) = exp(−ν₀T e^{−u²/2}) inverts in closed
    // form: u_p = √(2 ln(ν₀T / −ln(1 − p))); twice the rate for |y|.
    let (m, s, sd, t) = (0.2, 1.5, 6.0, 800.0);
    let st = GaussianState::stationary(m, s, sd).unwrap();
    let nt = st.zero_upcrossing_rate() * t;
    for (barrier, k) in [(Barrier::Upper, 1.0), (Barrier::Symmetric, 2.0)] {
        let run = ExtremeRun::stationary(
            if barrier == Barrier::Symmetric {
                GaussianState::stationary(0.0, s, sd).unwrap()
            } else {
                st
            },
            t,
            barrier,
        )
        .unwrap();
        let mean = if barrier == Barrier::Symmetric {
            0.0
        } else {
            m
        };
        for p in [0.01, 0.1, 0.5, 0.9] {
            let u = (2.0 * (k * nt / -(1.0f64 - p).ln()).ln()).sqrt();
            let want = mean + u * s;
            let got = run.level_with_exceedance(p).unwrap();
            // the symmetric barrier also counts the other tail's e^{−(u+2m/σ)²}
            // terms; with m = 0 the closed form is exact
            assert!(
                (got - want).abs() < 1e-9 * s,
                "{barrier:?}, p = {p}: {got} vs {want}"
            );
            let pn = run.non_exceedance_probability(got).unwrap();
            assert!((pn - (1.0 - p)).abs() < 1e-9);
        }
        let med = run.median_extreme().unwrap();
        let u = (2.0 * (k * nt / 2f64.ln()).ln()).sqrt();
        assert!((med - (mean + u * s)).abs() < 1e-9 * s);
    }
}

/// Mean of the Poisson extreme of a stationary standard process with `n`
/// expected zero up-crossings, by an independent quadrature: with
/// `s = n e^{−u²/2}` the extreme has `F = e^{−s}`, so
/// `E[u] = ∫₀ⁿ √(2 ln(n/s)) e^{−s} ds` (+ the mass e^{−n} below 0); `s = t²`
/// removes the singularity at 0.
fn poisson_mean_extreme(n: f64) -> f64 {
    let top = n.sqrt().min(9.0);
    let k = 200_000;
    let h = top / k as f64;
    let f = |t: f64| {
        if t <= 0.0 {
            0.0
        } else {
            (2.0 * (n / (t * t)).ln()).max(0.0).sqrt() * (-t * t).exp() * 2.0 * t
        }
    };
    let mut sum = f(0.0) + f(top);
    for i in 1..k {
        sum += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    sum * h / 3.0
}

#[test]
fn mean_extreme_and_davenports_peak_factor() {
    let (s, sd) = (2.0, 2.0 * TAU); // ν₀ = 1 Hz
    let st = GaussianState::stationary(0.0, s, sd).unwrap();
    for (t, tol) in [(50.0, 1.5e-2), (1000.0, 6e-3), (100_000.0, 2.5e-3)] {
        let run = ExtremeRun::stationary(st, t, Barrier::Upper).unwrap();
        let got = run.mean_extreme().unwrap() / s;
        let want = poisson_mean_extreme(t);
        assert!(
            (got - want).abs() < 2e-4 * want,
            "T = {t}: mean extreme {got} vs quadrature {want}"
        );
        // Davenport is the asymptotic expansion of the same distribution:
        // 1.2 % high at ν₀T = 50, 0.4 % at 1e3, 0.2 % at 1e5
        let dav = davenport_peak_factor(1.0, t).unwrap();
        assert!(dav.mean > want, "the expansion errs on the high side");
        assert!(
            (dav.mean - want).abs() < tol * want,
            "T = {t}: Davenport {} vs {want}",
            dav.mean
        );
    }
}

// ------------------------------------------------------ simulated processes

/// Up-crossings of `level` in samples `y`.
fn upcrossings(y: &[f64], level: f64) -> usize {
    y.windows(2)
        .filter(|w| w[0] < level && w[1] >= level)
        .count()
}

#[test]
fn upcrossing_counts_of_a_random_phase_process_follow_rice() {
    // 300 equal cosines on 0.3 … 1.5 Hz with random phases: σ² = Σ a²/2,
    // σ̇² = Σ a²ω²/2 exactly; 16 records of one period (250 s) at 0.01 s.
    let nc = 300;
    let (f0, f1) = (0.3, 1.5);
    let dw = TAU * (f1 - f0) / nc as f64;
    let omega: Vec<f64> = (0..nc).map(|k| TAU * f0 + (k as f64 + 0.5) * dw).collect();
    let a = (2.0 / nc as f64).sqrt(); // σ = 1
    let sd = (omega.iter().map(|w| a * a * w * w / 2.0).sum::<f64>()).sqrt();
    let st = GaussianState::stationary(0.0, 1.0, sd).unwrap();
    let (dt, period) = (0.01, TAU / dw);
    let steps = (period / dt).round() as usize;
    let records = 16;
    let mut rng = Rng(7);
    let levels = [0.0, 1.0, 2.0];
    let mut y = vec![0.0; steps];
    let rot: Vec<(f64, f64)> = omega
        .iter()
        .map(|w| ((w * dt).cos(), (w * dt).sin()))
        .collect();
    // counts[level][record]
    let mut counts = vec![Vec::with_capacity(records); levels.len()];
    for _ in 0..records {
        let mut z: Vec<(f64, f64)> = (0..nc)
            .map(|_| {
                let p = TAU * rng.uniform();
                (a * p.cos(), a * p.sin())
            })
            .collect();
        for yk in y.iter_mut() {
            *yk = z.iter().map(|c| c.0).sum();
            for (c, &(cr, si)) in z.iter_mut().zip(&rot) {
                *c = (c.0 * cr - c.1 * si, c.0 * si + c.1 * cr);
            }
        }
        for (i, &b) in levels.iter().enumerate() {
            counts[i].push(upcrossings(&y, b) as f64);
        }
    }
    let t = (steps - 1) as f64 * dt;
    for (i, &b) in levels.iter().enumerate() {
        let c = &counts[i];
        let mean = c.iter().sum::<f64>() / records as f64;
        let var = c.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (records - 1) as f64;
        let se = (var / records as f64).sqrt();
        let want = st.upcrossing_rate(b).unwrap() * t;
        eprintln!("level {b}σ: {mean:.2} per record vs Rice {want:.2} (se {se:.2})");
        // the comparison must be able to fail: its resolution is a few per cent
        assert!(
            se < 0.06 * want,
            "level {b}: standard error {se} too coarse"
        );
        assert!(
            (mean - want).abs() < 4.0 * se,
            "level {b}σ: {mean} up-crossings per record vs Rice {want} (se {se})"
        );
    }
}

/// Exactly sampled stationary oscillator displacement (σ = 1, natural
/// frequency `fn_hz`, damping ratio `zeta`): `records` of `steps` samples.
struct Oscillator {
    phi: [[f64; 2]; 2],
    l: [[f64; 2]; 2],
    wn: f64,
}

impl Oscillator {
    fn new(fn_hz: f64, zeta: f64, dt: f64) -> Self {
        let wn = TAU * fn_hz;
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let (e, c, s) = ((-zeta * wn * dt).exp(), (wd * dt).cos(), (wd * dt).sin());
        let phi = [
            [e * (c + zeta * wn / wd * s), e * s / wd],
            [-e * wn * wn / wd * s, e * (c - zeta * wn / wd * s)],
        ];
        // Q = P − Φ P Φᵀ with P = diag(1, ωn²)
        let p = [1.0, wn * wn];
        let mut q = [[0.0; 2]; 2];
        for i in 0..2 {
            for j in 0..2 {
                let fpf: f64 = (0..2).map(|k| phi[i][k] * p[k] * phi[j][k]).sum();
                q[i][j] = if i == j { p[i] } else { 0.0 } - fpf;
            }
        }
        let l00 = q[0][0].sqrt();
        let l10 = q[1][0] / l00;
        let l11 = (q[1][1] - l10 * l10).sqrt();
        Self {
            phi,
            l: [[l00, 0.0], [l10, l11]],
            wn,
        }
    }
    /// One record into `y`, started from the stationary law.
    fn record(&self, rng: &mut Rng, y: &mut [f64]) {
        let mut s = [rng.normal(), self.wn * rng.normal()];
        for yk in y.iter_mut() {
            *yk = s[0];
            let (n0, n1) = (rng.normal(), rng.normal());
            let x = self.phi[0][0] * s[0] + self.phi[0][1] * s[1] + self.l[0][0] * n0;
            let v = self.phi[1][0] * s[0]
                + self.phi[1][1] * s[1]
                + self.l[1][0] * n0
                + self.l[1][1] * n1;
            s = [x, v];
        }
    }
}

#[test]
fn first_passage_of_three_sigma_follows_the_poisson_law_for_a_broad_band() {
    // Poisson is asymptotic in the level and needs the crossings not to
    // clump: a well-damped oscillator (ζ = 0.5, bandwidth q ≈ 0.8 in
    // Vanmarcke's measure) at 3σ, where a crossing is rarely followed by
    // another within a correlation time. T = 60 s at ν₀ = 1 Hz gives 0.67
    // expected up-crossings, P ≈ 0.51: 2000 records resolve it to ±0.011.
    let dt = 0.005;
    let osc = Oscillator::new(1.0, 0.5, dt);
    let t = 60.0;
    let steps = (t / dt) as usize + 1;
    let records = 2000;
    let mut rng = Rng(2024);
    let mut y = vec![0.0; steps];
    let (mut never_up, mut never_abs) = (0usize, 0usize);
    for _ in 0..records {
        osc.record(&mut rng, &mut y);
        let top = y.iter().fold(f64::NEG_INFINITY, |m, &v| m.max(v));
        let big = y.iter().fold(0.0f64, |m, &v| m.max(v.abs()));
        never_up += usize::from(top <= 3.0);
        never_abs += usize::from(big <= 3.0);
    }
    let st = GaussianState::stationary(0.0, 1.0, osc.wn).unwrap();
    for (barrier, never) in [(Barrier::Upper, never_up), (Barrier::Symmetric, never_abs)] {
        let run = ExtremeRun::stationary(st, t, barrier).unwrap();
        let p = run.non_exceedance_probability(3.0).unwrap();
        let frac = never as f64 / records as f64;
        let se = (p * (1.0 - p) / records as f64).sqrt();
        eprintln!("{barrier:?}: never above 3σ {frac:.4} vs Poisson {p:.4} (se {se:.4})");
        assert!(
            (frac - p).abs() < 3.5 * se,
            "{barrier:?}: simulated {frac} vs Poisson {p} (se {se})"
        );
    }
}

#[test]
fn simulated_maxima_match_the_poisson_extreme_distribution() {
    // 400 records of 200 s of the broad-band oscillator: the mean and median
    // of the simulated maxima equal the Poisson extreme's (and Davenport's)
    // within their standard errors.
    let dt = 0.005;
    let osc = Oscillator::new(1.0, 0.5, dt);
    let t = 200.0;
    let steps = (t / dt) as usize + 1;
    let records = 400;
    let mut rng = Rng(99);
    let mut y = vec![0.0; steps];
    let mut maxima: Vec<f64> = (0..records)
        .map(|_| {
            osc.record(&mut rng, &mut y);
            y.iter().fold(f64::NEG_INFINITY, |m, &v| m.max(v))
        })
        .collect();
    let n = records as f64;
    let mean = maxima.iter().sum::<f64>() / n;
    let sd = (maxima.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    maxima.sort_by(|a, b| a.total_cmp(b));
    let median = 0.5 * (maxima[records / 2 - 1] + maxima[records / 2]);
    let st = GaussianState::stationary(0.0, 1.0, osc.wn).unwrap();
    let run = ExtremeRun::stationary(st, t, Barrier::Upper).unwrap();
    let se = sd / n.sqrt();
    let want = run.mean_extreme().unwrap();
    let dav = davenport_peak_factor(1.0, t).unwrap();
    let med = run.median_extreme().unwrap();
    eprintln!(
        "maxima: mean {mean:.4} (se {se:.4}) vs Poisson {want:.4}, Davenport {:.4}; \
         median {median:.4} vs {med:.4}; sd {sd:.4} vs Davenport {:.4}",
        dav.mean, dav.std
    );
    assert!(
        (mean - want).abs() < 3.5 * se,
        "mean maximum {mean} vs Poisson {want} (se {se})"
    );
    assert!(
        (mean - dav.mean).abs() < 3.5 * se + 0.01 * dav.mean,
        "Davenport {}",
        dav.mean
    );
    // scatter of the maxima: Davenport's π/(√6 √(2 ln ν₀T)), ±15 %
    assert!(rel(sd, dav.std) < 0.15, "sd {sd} vs Davenport {}", dav.std);
    // the median's standard error 1/(2 f(median) √n) is 1.13 times the
    // mean's for a Gumbel law
    assert!(
        (median - med).abs() < 3.5 * 1.3 * se,
        "median maximum {median} vs Poisson {med}"
    );
}

#[test]
fn differentiator_is_second_order_on_a_non_uniform_grid() {
    let t: Vec<f64> = (0..=40)
        .map(|k| k as f64 * 0.05 + 0.01 * (k as f64 * 1.3).sin())
        .collect();
    let d = Differentiator::new(&t).unwrap();
    // exact on quadratics
    let y: Vec<f64> = t.iter().map(|t| 3.0 - 2.0 * t + 0.7 * t * t).collect();
    let mut out = vec![0.0; t.len()];
    d.apply(&y, &mut out).unwrap();
    for (k, &tk) in t.iter().enumerate() {
        assert!((out[k] - (-2.0 + 1.4 * tk)).abs() < 1e-11, "k = {k}");
    }
    // error of sin(t) shrinks 4× per halving of the step
    let err = |n: usize| {
        let t: Vec<f64> = (0..=n).map(|k| k as f64 * 2.0 / n as f64).collect();
        let d = Differentiator::new(&t).unwrap();
        let y: Vec<f64> = t.iter().map(|t| t.sin()).collect();
        let mut out = vec![0.0; t.len()];
        d.apply(&y, &mut out).unwrap();
        t.iter()
            .zip(&out)
            .map(|(t, o)| (o - t.cos()).abs())
            .fold(0.0, f64::max)
    };
    let ratio = err(50) / err(100);
    assert!((3.6..4.4).contains(&ratio), "order ratio {ratio}");
}

// ----------------------------------------------- PEM and Monte Carlo moments

const M: f64 = 100.0;
const K: f64 = 1.0e4;
const C: f64 = 200.0;

/// A mass on a tyre spring with its damper to ground (so the profile's
/// roughness reaches the mass through the spring only and the velocity
/// spectrum falls fast enough for finite differences), accelerating from
/// rest: displacement and velocity channels.
fn oscillator_scenario(extra: &[&str]) -> trackdyn::scenario::Loaded {
    let text = format!(
        r#"
[settings]
gravity_m_per_s2 = 0.0
[motion]
kind = "polynomial"
coefficients = [0.0, 2.0, 1.5]
[simulation]
t_end_s = 4.0
output_step_s = 0.001
solver = "exact"
[random]
seed = 5
[[bodies]]
name = "mass"
mass_kg = {M}
coordinates = ["z"]
[[elements]]
name = "damper"
kind = "damper"
a = "mass.z"
damping_n_s_per_m = {C}
[[paths]]
name = "track"
roughness = {{ model = "exponential", sigma_m = 0.004, corr_length_m = 3.0 }}
[[wheels]]
name = "foot"
path = "track"
port = "mass.z"
contact = "tyre"
stiffness_n_per_m = {K}
damping_n_s_per_m = 0.0
[[channels]]
kind = "port"
port = "mass.z"
[[channels]]
kind = "port"
port = "mass.z"
derivative = 1
"#
    );
    load_with(&text, extra)
}

#[test]
fn pem_rate_variance_is_the_velocity_variance_and_cov_is_half_the_slope() {
    let l = oscillator_scenario(&[]);
    let m = l.build().unwrap();
    let eq = trackdyn::statics::steady_state(&m, &[0.0], 2.0, 3.0).unwrap();
    let lin = trackdyn::linear::linearise(&m, &eq).unwrap();
    let time = trackdyn::time_domain::output_grid(&l.scenario.simulation);
    let pm = trackdyn::random::pem::pem_moments(&m, &lin, &time, 600).unwrap();
    // unchanged variances
    let pv = trackdyn::random::pem::pem_variance(&m, &lin, &time, 600).unwrap();
    assert_eq!(pv, pm.variance);
    let nt = time.len();
    let h = time[1] - time[0];
    let (mut worst_rate, mut worst_cov) = (0.0f64, 0.0f64);
    let scale_cov = (0..nt)
        .map(|k| (pm.variance[0][k] * pm.variance[1][k]).sqrt())
        .fold(0.0, f64::max);
    let big = (0..nt)
        .map(|k| pm.rate_covariance[0][k].abs())
        .fold(0.0, f64::max);
    let vmax = pm.variance[1].iter().fold(0.0f64, |a, &b| a.max(b));
    for k in (1..nt - 1).step_by(7) {
        // σ̇² of the displacement against σ² of the velocity channel: the
        // three-point difference loses about (ωh)²/3 of each component's
        // variance, (10 rad/s · 1 ms)²/3 ≈ 3e-5 at resonance, more in the
        // spring-filtered tail; relative to the local variance once it has
        // built up (the velocity starts at rest: σ² = 0 at t = 0)
        let r =
            (pm.rate_variance[0][k] - pm.variance[1][k]).abs() / pm.variance[1][k].max(0.1 * vmax);
        worst_rate = worst_rate.max(r);
        // cov(y, ẏ) = ½ dσ²/dt, σ² differenced independently in time
        let slope = (pm.variance[0][k + 1] - pm.variance[0][k - 1]) / (2.0 * h);
        worst_cov = worst_cov.max((pm.rate_covariance[0][k] - 0.5 * slope).abs() / big);
    }
    assert!(
        worst_rate < 2e-4,
        "rate variance vs velocity variance: {worst_rate}"
    );
    assert!(worst_cov < 5e-4, "cov vs half the slope: {worst_cov}");
    // non-stationary (accelerating from rest): the covariance is not zero
    assert!(big > 0.02 * scale_cov, "cov(y, ẏ) stays {big:e}");
    // and it feeds the crossing statistics: at every time the rate of the
    // displacement through 2σ(t) is finite and positive
    let states: Vec<GaussianState> = (1..nt)
        .map(|k| {
            GaussianState::from_moments(
                0.0,
                0.0,
                pm.variance[0][k],
                pm.rate_variance[0][k],
                pm.rate_covariance[0][k],
            )
            .unwrap()
        })
        .collect();
    let run = ExtremeRun::new(time[1..].to_vec(), states, Barrier::Symmetric).unwrap();
    let sigma_end = pm.variance[0][nt - 1].sqrt();
    let n = run.expected_crossings(2.0 * sigma_end).unwrap();
    assert!(n.is_finite() && n > 0.0);
}

#[test]
fn monte_carlo_rate_moments_lie_in_their_band_around_pem() {
    // Both methods differentiate on the same output grid, so they share the
    // finite-difference error and must agree within the ensemble's scatter.
    let l = oscillator_scenario(&["simulation.t_end_s=2.5", "simulation.output_step_s=0.002"]);
    let n_real = 500;
    let e = trackdyn::random::montecarlo::run(&l, n_real, &mut |_, _| {}).unwrap();
    let m = l.build().unwrap();
    let eq = trackdyn::statics::steady_state(&m, &[0.0], 2.0, 3.0).unwrap();
    let lin = trackdyn::linear::linearise(&m, &eq).unwrap();
    let pm = trackdyn::random::pem::pem_moments(&m, &lin, &e.time, 800).unwrap();
    // 5 times × 2 channels × 3 quantities: Bonferroni over 30 two-sided
    // tests at 1 % overall, z = 3.6
    let z = 3.6;
    let nf = (e.count - 1) as f64;
    let mut worst = 0.0f64;
    for c in 0..2 {
        for k in (1..=5).map(|j| j * (e.time.len() - 1) / 5) {
            // rate variance: the χ² band, standardised
            let p = pm.rate_variance[c][k];
            let zv = (e.rate_variance(c, k) - p) / (p * (2.0 / nf).sqrt());
            // covariance: normal-theory sampling sd from PEM's moments
            let (v, pc) = (pm.variance[c][k], pm.rate_covariance[c][k]);
            let zc = (e.rate_covariance(c, k) - pc) / ((v * p + pc * pc) / nf).sqrt();
            // zero-mean roughness: the mean rate is that of the mean response (0)
            let zm = e.rate_mean[c][k] / (p / e.count as f64).sqrt();
            for (what, zz) in [("rate variance", zv), ("cov(y, ẏ)", zc), ("mean rate", zm)] {
                assert!(
                    zz.abs() < z,
                    "channel {c}, t = {} s: {what} off by {zz:.2} standard errors",
                    e.time[k]
                );
                worst = worst.max(zz.abs());
            }
            // the ensemble's own band contains PEM as well
            let (lo, hi) = e.rate_variance_interval(c, k, z);
            assert!(lo <= p && p <= hi);
            assert!(
                (e.rate_covariance(c, k) - pc).abs() <= e.rate_covariance_half_width(c, k, z) * 1.1
            );
        }
    }
    // the ensemble's own Gaussian description gives PEM's crossing counts
    // (same means: zero-mean roughness about the mean response), within
    // the scatter of the estimated σ and σ̇ (≈ 4 % each here)
    let mc_run = e.extreme_run(0, Barrier::Symmetric).unwrap();
    let pem_full = ExtremeRun::from_moments(
        e.time.clone(),
        &e.mean[0],
        &vec![0.0; e.time.len()],
        &pm.variance[0],
        &pm.rate_variance[0],
        &pm.rate_covariance[0],
        Barrier::Symmetric,
    )
    .unwrap();
    let b = e.mean[0][e.time.len() - 1].abs() + pm.variance[0][e.time.len() - 1].sqrt();
    let (nm, np) = (
        mc_run.expected_crossings(b).unwrap(),
        pem_full.expected_crossings(b).unwrap(),
    );
    eprintln!("crossings of ±(|m| + σ): MC {nm:.4} vs PEM {np:.4}");
    assert!(rel(nm, np) < 0.1, "crossings of ±σ: MC {nm} vs PEM {np}");
    assert!(e.extreme_run(2, Barrier::Upper).is_err());
    // the test can fail: a 23 % error in the rate variance would be caught
    assert!(z * (2.0 / nf).sqrt() < 0.23);
    eprintln!("largest standardised deviation {worst:.2}");
}

#[test]
fn nonstationary_crossing_counts_match_the_rate_from_pem_moments() {
    // The oscillator accelerating over a harmonic profile with roughness on
    // top: the mean response (the run on the mean profile) has a mean rate,
    // PEM gives σ, σ̇ and ρ(t); the expected number of up-crossings
    // ∫ν⁺dt (exact, no Poisson assumption) equals the mean count over
    // seeded realisations within 4 standard errors, at three levels.
    use rayon::prelude::*;
    let l = oscillator_scenario(&[
        "paths.track.profile=[{kind=\"harmonic\", amplitude_m=0.004, wavelength_m=6.0}]",
        "simulation.output_step_s=0.002",
    ]);
    let m = l.build().unwrap();
    let mean = trackdyn::time_domain::run(&m, &l.scenario.simulation, &mut |_| {}).unwrap();
    let eq = trackdyn::statics::steady_state(&m, &[0.0], 2.0, 3.0).unwrap();
    let lin = trackdyn::linear::linearise(&m, &eq).unwrap();
    let pm = trackdyn::random::pem::pem_moments(&m, &lin, &mean.time, 600).unwrap();
    let d = Differentiator::new(&mean.time).unwrap();
    let mut mean_rate = vec![0.0; mean.time.len()];
    d.apply(&mean.values[0], &mut mean_rate).unwrap();
    assert!(mean_rate.iter().any(|v| v.abs() > 0.01), "a moving mean");
    let k0 = mean.time.iter().position(|&t| t >= 0.5).unwrap();
    let run = ExtremeRun::from_moments(
        mean.time[k0..].to_vec(),
        &mean.values[0][k0..],
        &mean_rate[k0..],
        &pm.variance[0][k0..],
        &pm.rate_variance[0][k0..],
        &pm.rate_covariance[0][k0..],
        Barrier::Upper,
    )
    .unwrap();
    let levels = [0.0, 0.005, 0.01];
    let records = 240;
    let counts: Vec<Vec<f64>> = (0..records)
        .into_par_iter()
        .map(|k| {
            let mut sc = l.scenario.clone();
            sc.random.realise = true;
            sc.random.stream = k as u64;
            let mk = trackdyn::scenario::build::build(&sc, &l.base_dir).unwrap();
            let r = trackdyn::time_domain::run(&mk, &sc.simulation, &mut |_| {}).unwrap();
            levels
                .iter()
                .map(|&b| upcrossings(&r.values[0][k0..], b) as f64)
                .collect()
        })
        .collect();
    for (i, &b) in levels.iter().enumerate() {
        let c: Vec<f64> = counts.iter().map(|r| r[i]).collect();
        let n = records as f64;
        let mc = c.iter().sum::<f64>() / n;
        let se = (c.iter().map(|x| (x - mc).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
        let want = run.expected_crossings(b).unwrap();
        eprintln!("level {b} m: mean count {mc:.3} vs {want:.3} (se {se:.3})");
        assert!(se < 0.08 * want, "level {b}: se {se} vs {want}");
        assert!(
            (mc - want).abs() < 4.0 * se,
            "level {b} m: mean count {mc} vs ∫ν⁺dt = {want} (se {se})"
        );
    }
}

#[test]
fn pem_handles_a_shorter_last_output_step() {
    // output grids end exactly on t_end: 0, 0.01, …, 1.0, 1.005 against a
    // uniform 5 ms grid; the FOH steps agree to O(h²)
    let a = oscillator_scenario(&["simulation.t_end_s=1.005", "simulation.output_step_s=0.01"]);
    let b = oscillator_scenario(&["simulation.t_end_s=1.005", "simulation.output_step_s=0.005"]);
    let m = a.build().unwrap();
    let eq = trackdyn::statics::steady_state(&m, &[0.0], 2.0, 3.0).unwrap();
    let lin = trackdyn::linear::linearise(&m, &eq).unwrap();
    let ta = trackdyn::time_domain::output_grid(&a.scenario.simulation);
    let tb = trackdyn::time_domain::output_grid(&b.scenario.simulation);
    assert!((ta[ta.len() - 1] - ta[ta.len() - 2] - 0.005).abs() < 1e-12);
    let pa = trackdyn::random::pem::pem_moments(&m, &lin, &ta, 300).unwrap();
    let pb = trackdyn::random::pem::pem_moments(&m, &lin, &tb, 300).unwrap();
    let (la, lb) = (ta.len() - 1, tb.len() - 1);
    for c in 0..2 {
        // the grids differ by their O(h²) FOH error everywhere; the last,
        // shorter step must add nothing to it (a 10 ms step over the 5 ms
        // interval more than doubles the difference)
        let before = rel(pa.variance[c][la - 1], pb.variance[c][lb - 1]);
        let last = rel(pa.variance[c][la], pb.variance[c][lb]);
        eprintln!("channel {c}: relative difference {before:e} at 1.0 s, {last:e} at 1.005 s");
        assert!(
            before < 2e-3,
            "channel {c}: grids differ by {before} at 1.0 s"
        );
        assert!(
            last < 1.2 * before + 1e-6,
            "channel {c}: last step adds error: {last:e} vs {before:e}"
        );
    }
    // a grid uniform nowhere is refused
    let bad = [0.0, 0.1, 0.3, 0.35];
    assert!(trackdyn::random::pem::pem_moments(&m, &lin, &bad, 10).is_err());
    assert!(trackdyn::random::pem::pem_moments(&m, &lin, &ta, 1).is_err());
}

#[test]
fn gauss_legendre_rules_are_exact_to_their_degree() {
    use trackdyn::random::extremes::gauss_legendre;
    let (x, w) = gauss_legendre::<16>();
    // ∫₋₁¹ x^k dx = 2/(k+1) for even k, 0 for odd, up to k = 31
    for k in 0..32 {
        let got: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(k)).sum();
        let want = if k % 2 == 0 {
            2.0 / (k as f64 + 1.0)
        } else {
            0.0
        };
        assert!((got - want).abs() < 1e-14, "x^{k}: {got} vs {want}");
    }
    // and not beyond: x^32 is off
    let got: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(32)).sum();
    assert!((got - 2.0 / 33.0).abs() > 1e-12);
    // the 3-point rule's published nodes ±√(3/5), weights 5/9, 8/9
    let (x3, w3) = gauss_legendre::<3>();
    let mut x3s = x3;
    x3s.sort_by(f64::total_cmp);
    assert!((x3s[2] - 0.6f64.sqrt()).abs() < 1e-15 && x3s[1].abs() < 1e-15);
    assert!((w3.iter().sum::<f64>() - 2.0).abs() < 1e-15);
    assert!(w3.iter().any(|w| (w - 8.0 / 9.0).abs() < 1e-15));
}

#[test]
fn mean_extreme_equals_a_dense_simpson_quadrature_of_the_poisson_law() {
    // a non-stationary run (growing variance, drifting mean, correlated
    // rate): E[max] = b₀ + ∫_{b₀}^{b₁} (1 − e^{−N(b)}) db by composite
    // Simpson on 20 000 panels of the expected crossings N(b)
    let n = 400;
    let time: Vec<f64> = (0..n).map(|k| 0.01 * k as f64).collect();
    let states: Vec<GaussianState> = time
        .iter()
        .map(|&t| GaussianState::new(0.3 * t, 0.3, 1.0 + 0.5 * t, 120.0, 0.2).unwrap())
        .collect();
    let run = ExtremeRun::new(time, states, Barrier::Upper).unwrap();
    let b0 = run.level_with_exceedance(1.0 - 1e-6).unwrap();
    let b1 = run.level_with_exceedance(-(-1e-12f64).exp_m1()).unwrap();
    let panels = 20_000;
    let h = (b1 - b0) / panels as f64;
    let f = |b: f64| -(-run.expected_crossings(b).unwrap()).exp_m1();
    let mut sum = f(b0) + f(b1);
    for i in 1..panels {
        sum += f(b0 + h * i as f64) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    let want = b0 + sum * h / 3.0;
    let got = run.mean_extreme().unwrap();
    assert!(
        (got - want).abs() < 1e-10 * (b1 - b0),
        "mean extreme {got} vs dense Simpson {want}"
    );
}

#[test]
fn extreme_levels_solve_the_crossing_count_to_rounding() {
    // the median and the 1 % level of a non-stationary run: N(b) = ln 2 and
    // −ln 0.99 there, to rounding of the level; and a stationary run's
    // median against the closed form m + σ√(2 ln(ν₀T/ln 2))
    let n = 300;
    let time: Vec<f64> = (0..n).map(|k| 0.02 * k as f64).collect();
    let states: Vec<GaussianState> = time
        .iter()
        .map(|&t| GaussianState::new(0.1 * t, 0.1, 0.5 + 0.2 * t, 9.0, -0.3).unwrap())
        .collect();
    let run = ExtremeRun::new(time, states, Barrier::Symmetric).unwrap();
    for p in [0.5, 0.01, 0.999] {
        let b = run.level_with_exceedance(p).unwrap();
        let n_b = run.expected_crossings(b).unwrap();
        let want = -(-p).ln_1p();
        // dN/db ≈ −N b/σ², so a level off by ε·b changes N by ≈ ε b²/σ² N
        assert!(
            ((n_b - want) / want).abs() < 1e-11,
            "p = {p}: N({b}) = {n_b} vs {want}"
        );
    }
    let st = GaussianState::stationary(0.25, 2.0, 2.0 * TAU).unwrap();
    let stat = ExtremeRun::stationary(st, 500.0, Barrier::Upper).unwrap();
    let med = stat.median_extreme().unwrap();
    let want = 0.25 + 2.0 * (2.0 * (500.0 / 2f64.ln()).ln()).sqrt();
    assert!((med - want).abs() < 1e-12 * want, "median {med} vs {want}");
}
