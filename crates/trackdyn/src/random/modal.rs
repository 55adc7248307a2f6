//! The seed's analytic modal solution: mean response in closed form for
//! polynomial motion over polynomial and harmonic profiles, and the
//! transient (non-stationary) variance at constant speed.
//!
//! The model is linearised about the static equilibrium at the start,
//! `ẋ = A x + B u + b_a (a_c − a_c,0) + a₀` with `x = [q, q̇, s]` and
//! `u = [w − w₀, ẇ, ẅ]` (see [`crate::linear`]); this is the seed's assembled
//! `M q̈ + C q̇ + K q = F(t)` (eq. 22) in first-order form. It is decoupled by
//! the eigen-decomposition `A = V Λ V⁻¹` (seed eq. 23: eigenvalues `a_i = −λ_i`,
//! modal matrix `U = V`): `ż_i = λ_i z_i + (V⁻¹ g(t))_i`, integrated in closed
//! form at every output time (no time stepping):
//!
//! `z_i(τ) = e^{λ_i τ} z_i(0) + ∫₀^τ e^{λ_i(τ−σ)} (V⁻¹ g(σ))_i dσ`, `τ = t − t₀`.
//!
//! **Inputs.** The motion is the seed's polynomial `x_c(t) = Σ a_k t^k`
//! (eq. 1); a path profile is a polynomial mean `h_m(x) = Σ h_i x^i` (eq. 3)
//! plus harmonics `Re(Z e^{iκx})` (harmonic, Fourier and joint components).
//! - Polynomial ∘ polynomial is a polynomial in τ; its convolution with the
//!   mode's exponential is `∫₀^τ e^{λ(τ−σ)} σ^k dσ = k! τ^{k+1} φ_{k+1}(λτ)`
//!   with the exponential-integrator functions `φ_k(z) = Σ_m z^m/(m+k)!`
//!   (Hochbruck & Ostermann, *Exponential integrators*, Acta Numerica 19
//!   (2010), eq. 2.10). The textbook closed form
//!   `e^{λτ} k!/λ^{k+1} − Σ_m k!/(k−m)! τ^{k−m}/λ^{m+1}` is a difference of
//!   nearly equal large numbers when `|λτ|` is small (a slow mode, or the
//!   first output times); [`phi_functions`] avoids it by the series for the
//!   orders `k ≥ |z| − 1` (terms then decrease monotonically) followed by the
//!   downward recurrence `φ_k = 1/k! + z φ_{k+1}`, and uses the upward
//!   recurrence `φ_{k+1} = (φ_k − 1/k!)/z` only for `k < |z| − 1`, where it
//!   loses nothing.
//! - A harmonic at constant speed: `∫₀^τ e^{λ(τ−σ)} e^{iβσ} dσ =
//!   e^{iβτ} τ φ₁((λ − iβ)τ)`, the seed's transient frequency response
//!   `H_i(ω, t)` (eq. 24), written without its cancellation at resonance.
//! - A harmonic under constant acceleration has the quadratic phase
//!   `θ(σ) = α + βσ + γσ²`: completing the square turns the convolution into a
//!   difference of complex error functions, evaluated through the Faddeeva
//!   function `w(z) = e^{−z²} erfc(−iz)` in the half plane where it is bounded
//!   (|w| ≤ 1), so no exponentially large factors cancel ([`chirp_convolution`];
//!   `w` by Weideman's rational expansion, [`faddeeva`]). The seed's own route
//!   (the sine as a truncated power series in x) is not used: at κx of a few
//!   tens the terms reach e^{κx} before they cancel. The profile rates `ẇ`,
//!   `ẅ` enter by parts, `∫ e^{λ(τ−σ)} ẇ dσ = w(τ) − e^{λτ} w(0) + λ ∫ e^{λ(τ−σ)} w dσ`,
//!   so only the convolution of `w` itself is needed.
//!
//! Outputs are `y = y₀ + C_y x + D_y u + D_e [a_c − a_c,0, 1]`, exactly as the
//! `exact` solver forms them. The method applies to time-invariant linear
//! models (it refuses wheels on a flexible track beam, whose contact maps
//! move; speed-dependent models under a varying speed; defective state
//! matrices such as a free rigid-body coordinate).
//!
//! **Variance** ([`modal_variance`]): at constant speed a rough path's
//! component `e^{iΩx}` reaches wheel `i` as `e^{iΩ(x₀+l_i)} e^{iωτ}`,
//! `ω = Ωv`; the response of each mode is the seed's `H_i(ω, τ)` (eq. 24) and
//! the variance is `∫ G(Ω) |y_Ω(τ)|² dΩ` over the one-sided spatial PSD (seed
//! eqs. 27–28 for a homogeneous random part), integrated by adaptive
//! Gauss–Legendre bisection in `ln Ω`. At equally spaced output times the
//! final pass expands `|y_Ω|²` into a modal covariance term, a constant and
//! the transient's Fourier integrals over Ω, which the non-uniform FFT
//! ([`crate::random::nufft`]) sums at all times at once ([`final_pass_fourier`]).
//! The start is at rest in static
//! equilibrium on the profile under the wheels, as in
//! [`crate::random::pem::pem_variance`], or, with `random.start = "zero_state"`,
//! zero random state (`z₀ = 0`: the seed's own reading, its eqs. 24 and 27,
//! where the initial conditions enter the mean only).

use crate::linear::scope::{nonlinear_elements, speed_dependent};
use crate::linear::state_space::{self, LinearModel};
use crate::model::Model;
use crate::scenario::schema::SimulationSpec;
use crate::time_domain::result::{RunResult, SolverStats};
use crate::time_domain::start::initial_state;
use crate::ModelError;
use nalgebra::{DMatrix, DVector, DVectorView};
use num_complex::Complex;
use std::sync::OnceLock;

type C64 = Complex<f64>;

const I: C64 = Complex { re: 0.0, im: 1.0 };

/// Largest degree in τ of a composed polynomial input (profile ∘ motion).
pub const MAX_INPUT_DEGREE: usize = 60;

/// Largest condition number of the (column-normalised) eigenvector matrix
/// accepted by [`diagonalise`]: the modal round-off grows with it.
pub const MAX_EIGENVECTOR_CONDITION: f64 = 1e8;

// ---------------------------------------------------------------------------
// special functions

/// The functions `φ_k(z) = Σ_{m≥0} z^m/(m+k)!` for `k = 0..out.len()`
/// (`φ₀ = e^z`, `φ_{k+1}(z) = (φ_k(z) − 1/k!)/z`), accurate to a few ulps
/// for every z: the series and the downward recurrence for the orders
/// `k ≥ |z| − 1`, the upward recurrence below (see the module doc for the
/// cancellation this avoids). Allocation-free.
pub fn phi_functions(z: C64, out: &mut [C64]) {
    let Some(kmax) = out.len().checked_sub(1) else {
        return;
    };
    out[0] = z.exp();
    if kmax == 0 {
        return;
    }
    let r = z.norm();
    if !r.is_finite() {
        out.iter_mut()
            .for_each(|o| *o = C64::new(f64::NAN, f64::NAN));
        return;
    }
    // smallest order whose series terms decrease from the first: r ≤ k + 1
    let k0 = if r <= 2.0 {
        1
    } else {
        ((r - 1.0).ceil() as usize).max(1)
    };
    let mut inv_fact = 1.0; // 1/(k−1)!
    for k in 1..=kmax.min(k0.saturating_sub(1)) {
        out[k] = (out[k - 1] - inv_fact) / z;
        inv_fact /= k as f64;
    }
    if k0 > kmax {
        return;
    }
    // series for the top order
    let mut f_top = 1.0; // 1/kmax!
    for j in 2..=kmax {
        f_top /= j as f64;
    }
    let mut term = C64::new(f_top, 0.0);
    let mut sum = term;
    for m in 0..1000 {
        term *= z / (m + kmax + 1) as f64;
        sum += term;
        if term.norm() <= 1e-17 * sum.norm() {
            break;
        }
    }
    out[kmax] = sum;
    // downward: φ_k = 1/k! + z φ_{k+1}
    let mut f = f_top; // 1/(k+1)!
    for k in (k0..kmax).rev() {
        f *= (k + 1) as f64; // now 1/k!
        out[k] = f + z * out[k + 1];
    }
}

/// `φ₁(z) = (e^z − 1)/z` without cancellation for small z.
pub fn phi1(z: C64) -> C64 {
    if z.norm_sqr() < 0.25 {
        let mut term = C64::new(1.0, 0.0);
        let mut sum = term;
        for m in 2..30 {
            term *= z / m as f64;
            sum += term;
            // |term| ≤ 1e-17 |sum|, without the square roots
            if term.norm_sqr() <= 1e-34 * sum.norm_sqr() {
                break;
            }
        }
        sum
    } else {
        (z.exp() - 1.0) / z
    }
}

/// The seed's transient frequency response `H(ω, τ) = ∫₀^τ e^{λ(τ−σ)} e^{iωσ} dσ`
/// (eq. 24) from `d = λ − iω`, `e^{λτ}`, `e^{iωτ}` and `1/d`: the quotient
/// `(e^{λτ} − e^{iωτ})/d`, or `e^{iωτ} τ φ₁(dτ)` where it would cancel.
#[inline]
fn transient_response(d: C64, tau: f64, e_lam: C64, e_iw: C64, inv_d: C64) -> C64 {
    if (d * tau).norm_sqr() < 0.25 {
        e_iw * tau * phi1(d * tau)
    } else {
        (e_lam - e_iw) * inv_d
    }
}

/// `∫₀^τ e^{λ(τ−σ)} σ^k dσ = k! τ^{k+1} φ_{k+1}(λτ)` for `k = 0..out.len()`
/// (τ in s, λ in 1/s; unit s^{k+1}). `phi` is scratch of length
/// `out.len() + 1`; orders it has no room for are set to NaN.
pub fn power_convolutions(lambda: C64, tau: f64, phi: &mut [C64], out: &mut [C64]) {
    let n = out.len().min(phi.len().saturating_sub(1));
    out[n..]
        .iter_mut()
        .for_each(|o| *o = C64::new(f64::NAN, f64::NAN));
    phi_functions(lambda * tau, &mut phi[..n + 1]);
    let mut f = tau; // k! τ^{k+1}
    for k in 0..n {
        out[k] = phi[k + 1] * f;
        f *= (k + 1) as f64 * tau;
    }
}

/// Terms of Weideman's expansion (N in his paper): 36 give about 1e-14
/// relative accuracy in the closed upper half plane.
const WEIDEMAN_TERMS: usize = 36;

fn weideman_coefficients() -> &'static [f64; WEIDEMAN_TERMS] {
    static C: OnceLock<[f64; WEIDEMAN_TERMS]> = OnceLock::new();
    C.get_or_init(|| {
        // a_n: Fourier coefficients of f(θ) = (L² + t²) e^{−t²}, t = L tan(θ/2),
        // by the trapezoidal rule on 4N points (periodic, smooth: spectrally
        // accurate), f even so the cosine sum suffices.
        let n = WEIDEMAN_TERMS;
        let l = weideman_l();
        let m = 2 * n;
        let mut a = [0.0; WEIDEMAN_TERMS];
        for (j, aj) in a.iter_mut().enumerate() {
            let order = (j + 1) as f64;
            let mut s = 0.0;
            for k in -(m as i64) + 1..m as i64 {
                let th = k as f64 * std::f64::consts::PI / m as f64;
                let t = l * (0.5 * th).tan();
                s += (l * l + t * t) * (-t * t).exp() * (order * th).cos();
            }
            *aj = s / (2 * m) as f64;
        }
        a
    })
}

fn weideman_l() -> f64 {
    // Weideman's choice L = (N/√2)^½
    (WEIDEMAN_TERMS as f64 / std::f64::consts::SQRT_2).sqrt()
}

/// The Faddeeva function `w(z) = e^{−z²} erfc(−iz)` (dimensionless), by
/// Weideman's rational expansion (J. A. C. Weideman, *Computation of the
/// complex error function*, SIAM J. Numer. Anal. 31 (1994) 1497–1518, eq. 38–39):
/// `w(z) = 2 p(Z)/(L − iz)² + 1/(√π (L − iz))`, `Z = (L + iz)/(L − iz)`,
/// `p(Z) = Σ_{n=1}^{N} a_n Z^{n−1}`, valid for `Im z ≥ 0`; the lower half plane
/// by `w(z) = 2e^{−z²} − w(−z)` (Abramowitz & Stegun 7.1.11), where `w`
/// grows like `e^{−z²}` and may overflow. NaN in, NaN out.
pub fn faddeeva(z: C64) -> C64 {
    if !(z.re.is_finite() && z.im.is_finite()) {
        return C64::new(f64::NAN, f64::NAN);
    }
    if z.im < 0.0 {
        return 2.0 * (-z * z).exp() - faddeeva(-z);
    }
    let a = weideman_coefficients();
    let l = weideman_l();
    let den = C64::new(l, 0.0) - I * z;
    let zz = (C64::new(l, 0.0) + I * z) / den;
    let mut p = C64::new(0.0, 0.0);
    for &an in a.iter().rev() {
        p = p * zz + an;
    }
    2.0 * p / (den * den) + 1.0 / (std::f64::consts::PI.sqrt() * den)
}

/// `∫₀^τ e^{λ(τ−σ)} e^{i(βσ + γσ²)} dσ` (s): the response of a mode
/// (λ in 1/s) to a harmonic profile under constant acceleration (phase rate
/// β in rad/s, half phase acceleration γ in rad/s²). With `p = iβ − λ`,
/// `q = iγ`, `r = √(−q)`, `u(σ) = r(σ + p/2q)` the integral is
/// `(√π/2r) e^{λτ − p²/4q} [erf u(τ) − erf u(0)]`; each `erf u` is written
/// `σ_u (1 − e^{−u²} w(iσ_u u))` with `σ_u = sign Re u`, so `w` is only
/// evaluated where it is bounded and the exponentials combine into the
/// bounded integrand values `e^{λτ}` and `e^{iθ(τ)}`. Small arguments
/// (`|p|τ + |q|τ² < 1`) use the Taylor series of the integrand instead,
/// where the error-function difference would cancel.
pub fn chirp_convolution(lambda: C64, beta: f64, gamma: f64, tau: f64) -> C64 {
    chirp_with(&chirp_start(lambda, beta, gamma), lambda, beta, gamma, tau)
}

/// The τ-independent part of [`chirp_convolution`]: `r`, the centre
/// `σ_c = −p/2q` and `σ_u w(iσ_u u(0))`, kept per mode and harmonic so each
/// output time costs one Faddeeva evaluation instead of two.
#[derive(Clone, Copy, Debug)]
struct ChirpStart {
    r: C64,
    sc: C64,
    s0: f64,
    w0: C64,
}

fn chirp_start(lambda: C64, beta: f64, gamma: f64) -> ChirpStart {
    if gamma == 0.0 {
        let z = C64::new(0.0, 0.0);
        return ChirpStart {
            r: z,
            sc: z,
            s0: 1.0,
            w0: z,
        };
    }
    let p = I * beta - lambda;
    let q = I * gamma;
    let r = (-q).sqrt();
    let sc = -p / (2.0 * q);
    let u0 = r * (-sc);
    let s0 = if u0.re >= 0.0 { 1.0 } else { -1.0 };
    ChirpStart {
        r,
        sc,
        s0,
        w0: faddeeva(I * s0 * u0),
    }
}

fn chirp_with(st: &ChirpStart, lambda: C64, beta: f64, gamma: f64, tau: f64) -> C64 {
    if gamma == 0.0 {
        return C64::from_polar(1.0, beta * tau) * tau * phi1((lambda - I * beta) * tau);
    }
    let p = I * beta - lambda;
    let q = I * gamma;
    if p.norm() * tau + q.norm() * tau * tau < 1.0 {
        // f(σ) = e^{pσ + qσ²} = Σ c_m σ^m with (m+1) c_{m+1} = p c_m + 2q c_{m−1}
        let (mut c_prev, mut c) = (C64::new(0.0, 0.0), C64::new(1.0, 0.0));
        let mut tp = tau; // τ^{m+1}
        let mut sum = c * tau;
        for m in 0..200 {
            let next = (p * c + 2.0 * q * c_prev) / (m + 1) as f64;
            c_prev = c;
            c = next;
            tp *= tau;
            let term = c * tp / (m + 2) as f64;
            sum += term;
            if term.norm() <= 1e-17 * sum.norm() && c_prev.norm() * tp <= 1e-17 * sum.norm() {
                break;
            }
        }
        return (lambda * tau).exp() * sum;
    }
    let u1 = st.r * (tau - st.sc);
    let s1 = if u1.re >= 0.0 { 1.0 } else { -1.0 };
    let mut bracket = st.s0 * (lambda * tau).exp() * st.w0
        - s1 * C64::from_polar(1.0, beta * tau + gamma * tau * tau) * faddeeva(I * s1 * u1);
    if st.s0 != s1 {
        bracket += (s1 - st.s0) * (lambda * tau - p * p / (4.0 * q)).exp();
    }
    std::f64::consts::PI.sqrt() / (2.0 * st.r) * bracket
}

// ---------------------------------------------------------------------------
// polynomials (coefficients in increasing powers)

fn poly_eval_real(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &a| acc * x + a)
}

fn poly_mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    if a.is_empty() || b.is_empty() {
        return vec![];
    }
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, &x) in a.iter().enumerate() {
        for (j, &y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

/// `p(x(s))` by Horner's scheme on polynomials.
fn poly_compose(p: &[f64], x: &[f64]) -> Vec<f64> {
    let mut out: Vec<f64> = vec![];
    for &c in p.iter().rev() {
        out = poly_mul(&out, x);
        if out.is_empty() {
            out.push(0.0);
        }
        out[0] += c;
    }
    out
}

fn poly_deriv(p: &[f64]) -> Vec<f64> {
    p.iter()
        .enumerate()
        .skip(1)
        .map(|(k, &c)| k as f64 * c)
        .collect()
}

fn trim(mut p: Vec<f64>) -> Vec<f64> {
    while p.last() == Some(&0.0) {
        p.pop();
    }
    p
}

// ---------------------------------------------------------------------------
// diagonalisation

/// The eigen-decomposition `A = V Λ V⁻¹` of a real state matrix.
#[derive(Clone, Debug)]
pub struct ModalBasis {
    /// Eigenvalues λ_i (1/s); complex pairs appear as exact conjugates.
    pub eigenvalues: Vec<C64>,
    /// Eigenvectors as unit-2-norm columns (state units, normalised).
    pub vectors: DMatrix<C64>,
    /// `V⁻¹`.
    pub inverse: DMatrix<C64>,
    /// 2-norm condition number of `V` (dimensionless).
    pub condition: f64,
    /// `‖A V − V Λ‖_F / ‖A‖_F` (dimensionless).
    pub residual: f64,
}

/// Diagonalise `a` (n × n, 1/s): eigenvalues by the balanced real Schur form
/// ([`trackdyn_linear::modes::eigenvalues`]), eigenvectors by inverse
/// iteration on `A − λI` (a conjugate pair shares conjugate vectors so real
/// states stay real; members of a cluster of equal eigenvalues are
/// orthogonalised against each other so a semisimple multiple root gets a
/// full basis). Refuses `V` with condition number above `max_condition`
/// ([`ModelError::IllConditionedModes`]; reported as ∞ when a multiple root
/// has fewer eigenvectors than its multiplicity): a defective (Jordan) root,
/// e.g. the double zero of a free rigid-body coordinate, has no eigenvector
/// basis. The condition number is that of the physical state scaling, so an
/// oscillator of ω rad/s alone contributes about ω (positions next to
/// velocities).
pub fn diagonalise(a: &DMatrix<f64>, max_condition: f64) -> Result<ModalBasis, ModelError> {
    let n = a.nrows();
    let lambdas = trackdyn_linear::modes::eigenvalues(a)?;
    let a_norm = a.norm().max(f64::MIN_POSITIVE);
    let ac = a.map(|x| C64::new(x, 0.0));
    let mut v = DMatrix::<C64>::zeros(n, n);
    let mut done = vec![false; n];
    let cluster_tol = 1e-8 * lambdas.iter().map(|l| l.norm()).fold(a_norm, f64::max);
    for i in 0..n {
        if done[i] {
            continue;
        }
        let lam = lambdas[i];
        // the conjugate partner takes the conjugate vector
        let partner = if lam.im != 0.0 {
            (i + 1..n).find(|&j| !done[j] && lambdas[j] == lam.conj())
        } else {
            None
        };
        // earlier vectors of the same cluster, to orthogonalise against
        let cluster: Vec<usize> = (0..i)
            .filter(|&j| done[j] && (lambdas[j] - lam).norm() <= cluster_tol)
            .collect();
        let vec = inverse_iteration(&ac, lam, a_norm, &cluster, &v, i)?;
        v.column_mut(i).copy_from(&vec);
        done[i] = true;
        if let Some(j) = partner {
            v.column_mut(j).copy_from(&vec.map(|z| z.conj()));
            done[j] = true;
        }
    }
    // a multiple root with fewer eigenvectors than its multiplicity leaves a
    // cluster member that is not an eigenvector at all: defective
    for (j, l) in lambdas.iter().enumerate() {
        let col = v.column(j);
        let r = (&ac * col - col * *l).norm() / a_norm;
        if !(r <= 1e-8) {
            return Err(ModelError::IllConditionedModes {
                condition: f64::INFINITY,
                limit: max_condition,
            });
        }
    }
    let sv = v.clone().svd(false, false).singular_values;
    let (smax, smin) = sv.iter().fold((0.0f64, f64::INFINITY), |(mx, mn), &s| {
        (mx.max(s), mn.min(s))
    });
    let condition = if smin > 0.0 {
        smax / smin
    } else {
        f64::INFINITY
    };
    if !(condition <= max_condition) {
        return Err(ModelError::IllConditionedModes {
            condition,
            limit: max_condition,
        });
    }
    let inverse = v
        .clone()
        .try_inverse()
        .ok_or(ModelError::IllConditionedModes {
            condition,
            limit: max_condition,
        })?;
    let lam_diag = DMatrix::from_diagonal(&DVector::from_vec(lambdas.clone()));
    let residual = (&ac * &v - &v * &lam_diag).norm() / a_norm;
    Ok(ModalBasis {
        eigenvalues: lambdas,
        vectors: v,
        inverse,
        condition,
        residual,
    })
}

fn inverse_iteration(
    ac: &DMatrix<C64>,
    lam: C64,
    a_norm: f64,
    cluster: &[usize],
    v: &DMatrix<C64>,
    seed: usize,
) -> Result<DVector<C64>, ModelError> {
    let n = ac.nrows();
    let mut shifted = ac.clone();
    for k in 0..n {
        shifted[(k, k)] -= lam;
    }
    let mut lu = shifted.clone().lu();
    if !lu.is_invertible() {
        // an exactly singular shift: move it off by round-off of ‖A‖
        let d = C64::new(1.0, 0.7) * (4.0 * f64::EPSILON * a_norm);
        for k in 0..n {
            shifted[(k, k)] -= d;
        }
        lu = shifted.lu();
    }
    // a start vector with unequal entries, different for every member of a
    // cluster (deterministic)
    let mut x = DVector::from_fn(n, |k, _| {
        let h = ((k * 7919 + seed * 104_729 + 13) % 1009) as f64 / 1009.0;
        C64::new(1.0 + h, 0.5 - h)
    });
    let project = |x: &mut DVector<C64>| {
        for &j in cluster {
            let c = v.column(j);
            let d = c.dotc(x);
            *x -= c * d;
        }
    };
    project(&mut x);
    for _ in 0..4 {
        let Some(y) = lu.solve(&x) else {
            return Err(ModelError::Linear(
                trackdyn_linear::LinearError::NonFiniteResult {
                    operation: "inverse iteration",
                },
            ));
        };
        x = y;
        project(&mut x);
        let nrm = x.norm();
        if !(nrm.is_finite() && nrm > 0.0) {
            return Err(ModelError::Linear(
                trackdyn_linear::LinearError::NonFiniteResult {
                    operation: "inverse iteration",
                },
            ));
        }
        x /= C64::new(nrm, 0.0);
    }
    Ok(x)
}

// ---------------------------------------------------------------------------
// the mean response

/// One (path, harmonic) input in modal form.
#[derive(Clone, Debug)]
struct HarmonicInput {
    /// Phase rate at τ = 0 (rad/s).
    beta: f64,
    /// Half the phase acceleration (rad/s²).
    gamma: f64,
    /// Per mode: coefficient of the convolution of `e^{iθ}`.
    b0: Vec<C64>,
    /// Per mode: coefficient of `e^{iθ(τ)} − e^{λτ}` (by-parts term of ẇ).
    b1: Vec<C64>,
    /// Per mode: coefficient of `iθ'(τ) e^{iθ(τ)} − iβ e^{λτ}` (of ẅ).
    b2: Vec<C64>,
    /// Per mode: the τ-independent part of the chirp convolution.
    start: Vec<ChirpStart>,
}

/// The closed-form modal response of a linearised model to polynomial motion
/// over analytic profiles, prepared once and evaluated at any time.
#[derive(Clone, Debug)]
pub struct ModalMean {
    basis: ModalBasis,
    /// Modal initial state `V⁻¹ x(0)`.
    z0: Vec<C64>,
    /// Per mode, the forcing polynomial in τ (coefficients of τ^k).
    forcing: Vec<Vec<C64>>,
    harmonics: Vec<HarmonicInput>,
    /// Analytic profile under each wheel, to check the model's own profile
    /// against: the polynomial part in τ (m, coefficients of τ^k) and the
    /// harmonics as (index into `harmonics`, phase at τ = 0 in rad,
    /// complex amplitude in m).
    wheel_poly: Vec<Vec<f64>>,
    wheel_harm: Vec<Vec<(usize, f64, C64)>>,
    // workspace
    phi: Vec<C64>,
    conv: Vec<C64>,
    z: DVector<C64>,
}

impl ModalMean {
    /// Prepare the response of `lin` (linearised about its operating point
    /// `lin.op`, the state at `t0`) starting from the deviation `x_init`
    /// from that point (state units) at `t0` (s), under the polynomial
    /// motion `motion` (coefficients of t^k, m/s^k), over the paths'
    /// analytic profiles. Costs one eigen-decomposition.
    pub fn new(
        model: &Model,
        lin: &LinearModel,
        motion: &[f64],
        t0: f64,
        x_init: &[f64],
    ) -> Result<Self, ModelError> {
        let unsupported = |reason: String| ModelError::Unsupported {
            method: "modal",
            reason,
        };
        if motion.iter().any(|c| !c.is_finite()) || !t0.is_finite() {
            let coefficients = motion
                .iter()
                .map(|c| c.to_string())
                .collect::<Vec<_>>()
                .join(", ");
            return Err(unsupported(format!(
                "motion coefficients ({coefficients}) and start time {t0} s must be finite"
            )));
        }
        let nx = lin.a.nrows();
        if x_init.len() != nx || x_init.iter().any(|x| !x.is_finite()) {
            return Err(unsupported(format!(
                "the initial state must have {nx} finite entries"
            )));
        }
        let nw = model.n_inputs();
        let basis = diagonalise(&lin.a, MAX_EIGENVECTOR_CONDITION)?;
        let vinv = &basis.inverse;
        let lam = &basis.eigenvalues;
        let cb = vinv * lin.b.map(|x| C64::new(x, 0.0));
        let f_frame = vinv * lin.b_frame.map(|x| C64::new(x, 0.0));
        let f_speed2 = vinv * lin.b_speed2.map(|x| C64::new(x, 0.0));
        let d0 = vinv * lin.a0.map(|x| C64::new(x, 0.0));
        let z0 = (vinv * DVector::from_iterator(nx, x_init.iter().map(|&x| C64::new(x, 0.0))))
            .iter()
            .copied()
            .collect();
        // motion in τ = t − t0
        let m = trim(poly_compose(motion, &[t0, 1.0]));
        let acc = poly_deriv(&poly_deriv(&m));
        let x_c0 = m.first().copied().unwrap_or(0.0);
        let mut forcing: Vec<Vec<C64>> = vec![vec![]; nx];
        let add = |f: &mut Vec<C64>, p: &[f64], c: C64| {
            if f.len() < p.len() {
                f.resize(p.len(), C64::new(0.0, 0.0));
            }
            for (a, &b) in f.iter_mut().zip(p) {
                *a += c * b;
            }
        };
        let mut wheel_poly = Vec::with_capacity(nw);
        let mut wheel_harm = Vec::with_capacity(nw);
        let mut harmonics = Vec::new();
        let mut harm_index: Vec<Vec<usize>> = vec![vec![]; model.paths.len()];
        for (pi, path) in model.paths.iter().enumerate() {
            let Some(an) = &path.analytic else { continue };
            for h in &an.harmonics {
                let kappa = h.wavenumber_rad_per_m;
                if m.len() > 3 {
                    return Err(unsupported(format!(
                        "path `{}` has a harmonic component and the motion is of degree {} in t: \
                         the sine of a polynomial phase of degree > 2 has no closed-form convolution; \
                         use solver = \"exact\"",
                        path.name,
                        m.len() - 1
                    )));
                }
                harm_index[pi].push(harmonics.len());
                let beta = kappa * m.get(1).copied().unwrap_or(0.0);
                let gamma = kappa * m.get(2).copied().unwrap_or(0.0);
                harmonics.push(HarmonicInput {
                    beta,
                    gamma,
                    b0: vec![C64::new(0.0, 0.0); nx],
                    b1: vec![C64::new(0.0, 0.0); nx],
                    b2: vec![C64::new(0.0, 0.0); nx],
                    start: lam.iter().map(|&l| chirp_start(l, beta, gamma)).collect(),
                });
            }
        }
        for (i, wheel) in model.wheels.iter().enumerate() {
            let path = &model.paths[wheel.path];
            let an = path.analytic.as_ref().ok_or_else(|| {
                unsupported(format!(
                    "path `{}` has a profile component without an analytic form (points or csv); \
                     the modal solution takes polynomial, harmonic, fourier and joints components",
                    path.name
                ))
            })?;
            let mut xi = m.clone();
            if xi.is_empty() {
                xi.push(0.0);
            }
            xi[0] += wheel.offset_m;
            let mut w = trim(poly_compose(&an.polynomial, &xi));
            if w.len() > MAX_INPUT_DEGREE + 1 {
                return Err(unsupported(format!(
                    "the profile of path `{}` composed with the motion has degree {} in t (at most {MAX_INPUT_DEGREE})",
                    path.name,
                    w.len() - 1
                )));
            }
            // deviation from the operating point's input
            if w.is_empty() {
                w.push(0.0);
            }
            w[0] -= lin.op.w[i];
            let wd = poly_deriv(&w);
            let wdd = poly_deriv(&wd);
            for j in 0..nx {
                add(&mut forcing[j], &w, cb[(j, i)]);
                add(&mut forcing[j], &wd, cb[(j, nw + i)]);
                add(&mut forcing[j], &wdd, cb[(j, 2 * nw + i)]);
            }
            let mut hs = Vec::new();
            for (h, &hi) in an.harmonics.iter().zip(&harm_index[wheel.path]) {
                let alpha = h.wavenumber_rad_per_m * (x_c0 + wheel.offset_m);
                let za = h.amplitude * C64::from_polar(1.0, alpha);
                hs.push((hi, alpha, h.amplitude));
                let hin = &mut harmonics[hi];
                for j in 0..nx {
                    let (c0, c1, c2) = (
                        cb[(j, i)] * za,
                        cb[(j, nw + i)] * za,
                        cb[(j, 2 * nw + i)] * za,
                    );
                    if hin.gamma == 0.0 {
                        // constant speed: ẇ = iβ w, ẅ = −β² w
                        let ib = I * hin.beta;
                        hin.b0[j] += c0 + ib * c1 + ib * ib * c2;
                    } else {
                        let l = lam[j];
                        hin.b0[j] += c0 + l * c1 + l * l * c2;
                        hin.b1[j] += c1 + l * c2;
                        hin.b2[j] += c2;
                    }
                }
            }
            wheel_poly.push({
                let mut p = w;
                p[0] += lin.op.w[i];
                p
            });
            wheel_harm.push(hs);
        }
        // reference acceleration and the operating point's own state rate
        let mut extra = acc.clone();
        if extra.is_empty() {
            extra.push(0.0);
        }
        extra[0] -= lin.op.a_ref;
        // loads ∝ V²: v(τ)² − v_op², a polynomial in τ
        let vel = poly_deriv(&m);
        let mut v2 = poly_mul(&vel, &vel);
        if v2.is_empty() {
            v2.push(0.0);
        }
        v2[0] -= lin.op.v_ref * lin.op.v_ref;
        for j in 0..nx {
            add(&mut forcing[j], &extra, f_frame[j]);
            add(&mut forcing[j], &[1.0], d0[j]);
            add(&mut forcing[j], &v2, f_speed2[j]);
        }
        let kmax = forcing.iter().map(|f| f.len()).max().unwrap_or(0).max(1);
        Ok(Self {
            basis,
            z0,
            forcing,
            harmonics,
            wheel_poly,
            wheel_harm,
            phi: vec![C64::new(0.0, 0.0); kmax + 1],
            conv: vec![C64::new(0.0, 0.0); kmax],
            z: DVector::zeros(nx),
        })
    }

    /// The eigen-decomposition used.
    pub fn basis(&self) -> &ModalBasis {
        &self.basis
    }

    /// State deviation `x(t0 + τ)` into `x` (state units); τ ≥ 0 in s.
    /// Allocation-free.
    pub fn state_at(&mut self, tau: f64, x: &mut [f64]) {
        let nx = self.z.len();
        for j in 0..nx {
            let lam = self.basis.eigenvalues[j];
            let e = (lam * tau).exp();
            let mut zj = e * self.z0[j];
            let f = &self.forcing[j];
            power_convolutions(
                lam,
                tau,
                &mut self.phi[..f.len() + 1],
                &mut self.conv[..f.len()],
            );
            for (c, g) in self.conv.iter().zip(f) {
                zj += c * g;
            }
            for h in &self.harmonics {
                if h.gamma == 0.0 {
                    zj += h.b0[j] * chirp_with(&h.start[j], lam, h.beta, 0.0, tau);
                } else {
                    let th = h.beta * tau + h.gamma * tau * tau;
                    let eth = C64::from_polar(1.0, th);
                    let dth = h.beta + 2.0 * h.gamma * tau;
                    zj += h.b0[j] * chirp_with(&h.start[j], lam, h.beta, h.gamma, tau)
                        + h.b1[j] * (eth - e)
                        + h.b2[j] * (I * dth * eth - I * h.beta * e);
                }
            }
            self.z[j] = zj;
        }
        let v = &self.basis.vectors;
        for (r, xr) in x.iter_mut().enumerate() {
            let mut s = 0.0;
            for j in 0..nx {
                s += (v[(r, j)] * self.z[j]).re;
            }
            *xr = s;
        }
    }

    /// The analytic profile height (m) under wheel `i` at `t0 + τ`.
    fn wheel_height(&self, i: usize, tau: f64) -> f64 {
        let p = &self.wheel_poly[i];
        let mut z = poly_eval_real(p, tau);
        for &(hi, alpha, amp) in &self.wheel_harm[i] {
            let h = &self.harmonics[hi];
            z += (amp * C64::from_polar(1.0, alpha + h.beta * tau + h.gamma * tau * tau)).re;
        }
        z
    }
}

/// Run the analytic modal solution (`solver = "modal"`): the model
/// linearised about the start state, every output time evaluated in closed
/// form. Same start (`time_domain::initial_state`, initial velocities
/// included), channels and result layout as `solver = "exact"`.
#[allow(clippy::needless_range_loop)] // wheel i indexes the inputs and the model's wheels alike
pub fn run_modal(
    model: &Model,
    sim: &SimulationSpec,
    time: Vec<f64>,
    progress: &mut dyn FnMut(f64),
) -> Result<RunResult, ModelError> {
    let unsupported = |reason: String| ModelError::Unsupported {
        method: "modal",
        reason,
    };
    let coeffs = model
        .motion
        .polynomial_coefficients()
        .ok_or_else(|| {
            unsupported(
                "needs a polynomial motion x_c(t) = Σ a_k t^k (seed eq. 1); a tabulated speed has no \
                 closed form: use solver = \"exact\""
                    .into(),
            )
        })?
        .to_vec();
    if model.elements.iter().any(|e| e.moving.is_some()) {
        return Err(unsupported(
            "wheels on a flexible track beam make the model time-varying (their contact maps move); \
             use dopri54 or trbdf2"
                .into(),
        ));
    }
    if speed_dependent(model) {
        let a = model.motion.sample(sim.t_start_s).v;
        if time
            .iter()
            .any(|&t| (model.motion.sample(t).v - a).abs() > 1e-9 * (1.0 + a.abs()))
        {
            return Err(unsupported(format!(
                "the model's forces depend on the speed (creep contacts, drive or resistance laws) and the \
                 speed changes from {a} m/s: a linearisation holds at one speed; use dopri54 or trbdf2"
            )));
        }
    }
    for w in &model.wheels {
        let p = &model.paths[w.path];
        if p.analytic.is_none() {
            return Err(unsupported(format!(
                "path `{}` has a profile component without an analytic form (points or csv); \
                 the modal solution takes polynomial, harmonic, fourier and joints components",
                p.name
            )));
        }
    }
    let (eq, y0) = initial_state(model, sim)?;
    let lin = state_space::linearise(model, &eq)?;
    let x_init: Vec<f64> = y0.iter().zip(eq.state()).map(|(a, b)| a - b).collect();
    let t0 = sim.t_start_s;
    let mut mean = ModalMean::new(model, &lin, &coeffs, t0, &x_init)?;
    let nx = lin.a.nrows();
    let nw = model.n_inputs();
    let nc = model.channels.len();
    let mut x = vec![0.0; nx];
    let mut u = vec![0.0; 3 * nw];
    let mut values: Vec<Vec<f64>> = (0..nc).map(|_| Vec::with_capacity(time.len())).collect();
    let mut yv = DVector::zeros(nc);
    let every = (time.len() / 200).max(1);
    for (k, &t) in time.iter().enumerate() {
        let tau = t - t0;
        mean.state_at(tau, &mut x);
        let (w, rest) = u.split_at_mut(nw);
        let (wd, wdd) = rest.split_at_mut(nw);
        let (v_ref, a_ref) = model.inputs(t, w, wd, wdd);
        for i in 0..nw {
            // the closed form integrates the analytic profile: it must be the
            // model's (a random realisation added at build time is not)
            let h = mean.wheel_height(i, tau);
            let scale = 1e-3 + w[i].abs() + h.abs();
            if !((h - w[i]).abs() <= 1e-9 * scale) {
                return Err(unsupported(format!(
                    "the profile under wheel `{}` at t = {t} s is {} m but its analytic form gives {h} m: \
                     the path carries a component without closed form (e.g. a random realisation)",
                    model.wheels[i].name, w[i]
                )));
            }
            w[i] -= eq.w[i];
        }
        yv.copy_from(&lin.y0);
        yv.gemv(1.0, &lin.cy, &DVectorView::from_slice(&x, nx), 1.0);
        yv.gemv(1.0, &lin.dy, &DVectorView::from_slice(&u, 3 * nw), 1.0);
        yv.axpy(a_ref - eq.a_ref, &lin.dy_extra.column(0), 1.0);
        yv.axpy(1.0, &lin.dy_extra.column(1), 1.0);
        yv.axpy(v_ref * v_ref - eq.v_ref * eq.v_ref, &lin.dy_speed2, 1.0);
        if let Some(c) = yv.iter().position(|v| !v.is_finite()) {
            return Err(ModelError::NonFinite {
                t,
                channel: model.channels[c].name.clone(),
            });
        }
        for (v, r) in values.iter_mut().zip(yv.iter()) {
            v.push(*r);
        }
        if k % every == 0 {
            progress(k as f64 / time.len() as f64);
        }
    }
    progress(1.0);
    Ok(RunResult {
        stats: SolverStats {
            method: "modal".into(),
            linearised_elements: nonlinear_elements(model),
            static_iterations: eq.iterations,
            static_residual: eq.residual,
            ..Default::default()
        },
        time,
        values,
        start: eq,
    })
}

// ---------------------------------------------------------------------------
// the transient variance at constant speed

/// Settings of [`modal_variance`].
#[derive(Clone, Copy, Debug)]
pub struct ModalVarianceOptions {
    /// Relative accuracy asked of the frequency integral (dimensionless): the
    /// estimated quadrature error of every channel, over the probe times,
    /// below `rtol` times that channel's largest variance.
    pub rtol: f64,
    /// Most panels the adaptive bisection may create.
    pub max_panels: usize,
    /// Output times (spread evenly, the last included) on which the panel
    /// layout is adapted; all times are then integrated on it.
    pub probe_times: usize,
    /// At equally spaced times, sum the transient's Fourier integrals by the
    /// non-uniform FFT (`VarianceIntegrand::final_pass_fourier`) in place of
    /// evaluating every frequency node at every time; the two agree to
    /// round-off (about 1e-12 of each channel's largest variance).
    pub fourier: bool,
}

impl Default for ModalVarianceOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-5,
            max_panels: 4000,
            probe_times: 16,
            fourier: true,
        }
    }
}

/// Channel variances against time from [`modal_variance`].
#[derive(Clone, Debug)]
pub struct ModalVariance {
    /// Output times (s).
    pub time: Vec<f64>,
    /// Variance of every channel (unit²), `[channel][time]`, about the mean
    /// response (zero-mean roughness).
    pub variance: Vec<Vec<f64>>,
    /// Estimated relative quadrature error of each channel (dimensionless).
    pub error_estimate: Vec<f64>,
    /// Panels of the final layout, summed over the path groups.
    pub panels: usize,
}

/// Gauss–Legendre nodes and weights on [−1, 1] (Newton on `P_n`, e.g. Davis
/// & Rabinowitz, *Methods of Numerical Integration*, 2nd ed. 1984, §2.7).
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

const GL_POINTS: usize = 10;

/// The frequency integrand of one path group at constant speed.
struct VarianceIntegrand<'a> {
    spec: &'a dyn trackdyn_spectra::Spectrum,
    lam: &'a [C64],
    /// `V⁻¹ B` (modes × 3 wheels).
    cb: DMatrix<C64>,
    /// `V⁻¹ A⁻¹ B_w` with the velocity rows of `A⁻¹ B_w` zeroed.
    s0: DMatrix<C64>,
    /// `C_y V`.
    cyv: DMatrix<C64>,
    dy: &'a DMatrix<f64>,
    /// Wheels of the group and their positions at τ = 0 (m).
    wheels: Vec<(usize, f64)>,
    nw: usize,
    speed: f64,
}

/// Scratch of one [`VarianceIntegrand`] caller (so the quadrature loops
/// allocate nothing).
struct VarianceWork {
    beta: Vec<C64>,
    z0: Vec<C64>,
    inv_d: Vec<C64>,
    dyu: Vec<C64>,
    tmp: Vec<f64>,
    /// Modal responses at the times of one frequency (modes × times).
    zt: DMatrix<C64>,
    /// Their channels `C_y V Z` (channels × times).
    yt: DMatrix<C64>,
}

impl VarianceWork {
    fn new(nx: usize, nc: usize, len: usize) -> Self {
        let nt = len / nc.max(1);
        Self {
            beta: vec![C64::new(0.0, 0.0); nx],
            z0: vec![C64::new(0.0, 0.0); nx],
            inv_d: vec![C64::new(0.0, 0.0); nx],
            dyu: vec![C64::new(0.0, 0.0); nc],
            tmp: vec![0.0; len],
            zt: DMatrix::zeros(nx, nt),
            yt: DMatrix::zeros(nc, nt),
        }
    }
}

impl VarianceIntegrand<'_> {
    /// At `Ω = e^u`: the modal forcing `β_j`, start `z0_j`, direct channel
    /// input `dyu_c` and `1/(λ_j − iω)` into the buffers; returns the weight
    /// `G(Ω) Ω` (the Jacobian of `ln Ω` included) and `ω = Ω v` (rad/s).
    #[allow(clippy::needless_range_loop)] // modes j and channels c index several arrays at once
    fn forcing(
        &self,
        u: f64,
        beta: &mut [C64],
        z0: &mut [C64],
        dyu: &mut [C64],
        inv_d: &mut [C64],
    ) -> (f64, f64) {
        let om_s = u.exp();
        let g = self.spec.one_sided_rad(om_s) * om_s;
        let nx = self.lam.len();
        let nc = self.cyv.nrows();
        let om = om_s * self.speed;
        let io = I * om;
        beta.iter_mut()
            .chain(z0.iter_mut())
            .chain(dyu.iter_mut())
            .for_each(|x| *x = C64::new(0.0, 0.0));
        for &(i, x) in &self.wheels {
            let e = C64::from_polar(1.0, om_s * x);
            for j in 0..nx {
                beta[j] += (self.cb[(j, i)]
                    + io * self.cb[(j, self.nw + i)]
                    + io * io * self.cb[(j, 2 * self.nw + i)])
                    * e;
                z0[j] -= self.s0[(j, i)] * e;
            }
            for c in 0..nc {
                dyu[c] += (self.dy[(c, i)]
                    + io * self.dy[(c, self.nw + i)]
                    + io * io * self.dy[(c, 2 * self.nw + i)])
                    * e;
            }
        }
        for j in 0..nx {
            inv_d[j] = (self.lam[j] - io).inv();
        }
        (g, om)
    }

    /// Both halves of the panel `[a, b]` (in ln Ω), Gauss–Legendre, at every
    /// time, into `out[c·nt + k]` (overwritten): the batched form of
    /// [`Self::panel`] for the final pass. With `p_j = β_j/(λ_j − iω)` and
    /// `q_j = z0_j + p_j` the channels are
    /// `y_c(τ) = Σ_j (C_y V)_{cj} q_j e^{λ_j τ} + (dyu_c − Σ_j (C_y V)_{cj} p_j) e^{iωτ}`,
    /// so the nodes' `(C_y V) diag(q)` stacked, folded onto the real and
    /// imaginary parts of the fixed `e^{λ_j τ_k}` of each conjugate pair
    /// ([`ModeGroups`]; `eblocks` holds them per block of times), are two
    /// real GEMMs. Where `|λ_j − iω| τ`
    /// is below [`SMALL_ARGUMENT`] the quotient would cancel: those terms
    /// are replaced by the series `e^{iωτ} τ φ₁((λ_j − iω)τ)`.
    #[allow(clippy::too_many_arguments)] // the panel, the rule, the times and two buffers
    #[allow(clippy::needless_range_loop)] // nodes, modes and channels index several arrays at once
    fn panel_all_times(
        &self,
        a: f64,
        b: f64,
        gl: &[(f64, f64)],
        taus: &[f64],
        groups: &ModeGroups,
        eblocks: &[(DMatrix<f64>, DMatrix<f64>)],
        bw: &mut BatchWork,
        out: &mut [f64],
    ) {
        let nx = self.lam.len();
        let nc = self.cyv.nrows();
        let nt = taus.len();
        let tau_max = taus.last().copied().unwrap_or(0.0);
        out.iter_mut().for_each(|x| *x = 0.0);
        let mid = 0.5 * (a + b);
        let nb = 2 * gl.len();
        bw.nodes.clear();
        bw.pr.fill(0.0);
        bw.qr.fill(0.0);
        for (half, (u0, u1)) in [(a, mid), (mid, b)].into_iter().enumerate() {
            let (m, hw) = (0.5 * (u0 + u1), 0.5 * (u1 - u0));
            for (i, &(x, w)) in gl.iter().enumerate() {
                let nd = half * gl.len() + i;
                let (g, om) = self.forcing(
                    m + hw * x,
                    &mut bw.beta,
                    &mut bw.z0,
                    &mut bw.dyu,
                    &mut bw.inv_d,
                );
                let beta = &bw.beta;
                // q_j, p_j and the direct term r_c = dyu_c − Σ_j cyv_cj p_j
                for c in 0..nc {
                    bw.r[nd * nc + c] = bw.dyu[c];
                }
                for j in 0..nx {
                    let d = self.lam[j] - I * om;
                    let small = d.norm() * tau_max < SMALL_ARGUMENT;
                    let p = if small {
                        C64::new(0.0, 0.0)
                    } else {
                        beta[j] * bw.inv_d[j]
                    };
                    let q = bw.z0[j] + p;
                    let (g, kind) = groups.of_mode[j];
                    for c in 0..nc {
                        let cv = self.cyv[(c, j)];
                        let av = cv * q;
                        let row = 2 * (nd * nc + c);
                        // A E + A' Ē = (A + A') Re E + i (A − A') Im E
                        bw.pr[(row, g)] += av.re;
                        bw.pr[(row + 1, g)] += av.im;
                        if let Some(gi) = groups.imag[g] {
                            let iav = I * av * f64::from(kind);
                            bw.qr[(row, gi)] += iav.re;
                            bw.qr[(row + 1, gi)] += iav.im;
                        }
                        bw.r[nd * nc + c] -= cv * p;
                    }
                    bw.beta_all[nd * nx + j] = beta[j];
                    bw.kstar[nd * nx + j] = if small {
                        nt
                    } else {
                        taus.partition_point(|&t| d.norm() * t < SMALL_ARGUMENT)
                    };
                }
                bw.nodes.push((om, hw * w * g));
            }
        }
        let mut k0 = 0;
        for (er, ei) in eblocks {
            let cols = er.ncols();
            // the full blocks and the shorter last one each keep their buffer
            let slot = if cols == TIME_BLOCK {
                &mut bw.y
            } else {
                &mut bw.y_short
            };
            let mut y = std::mem::replace(slot, DMatrix::zeros(0, 0));
            if y.ncols() != cols {
                y = DMatrix::zeros(2 * nb * nc, cols);
            }
            let _ = trackdyn_linear::kernels::gemm(
                &mut y,
                false,
                1.0,
                &bw.pr,
                trackdyn_linear::kernels::Op::Plain,
                er,
                trackdyn_linear::kernels::Op::Plain,
            );
            if groups.n_imag > 0 {
                let _ = trackdyn_linear::kernels::gemm(
                    &mut y,
                    true,
                    1.0,
                    &bw.qr,
                    trackdyn_linear::kernels::Op::Plain,
                    ei,
                    trackdyn_linear::kernels::Op::Plain,
                );
            }
            let e_of = |j: usize, kk: usize| -> C64 {
                let (g, kind) = groups.of_mode[j];
                let re = er[(g, kk)];
                match groups.imag[g] {
                    Some(gi) => C64::new(re, f64::from(kind) * ei[(gi, kk)]),
                    None => C64::new(re, 0.0),
                }
            };
            for (nd, &(om, wg)) in bw.nodes.iter().enumerate() {
                for kk in 0..cols {
                    bw.eiw[kk] = C64::from_polar(1.0, om * taus[k0 + kk]);
                }
                // the series where the quotient cancels (the first times)
                for j in 0..nx {
                    let ks = bw.kstar[nd * nx + j];
                    if ks <= k0 {
                        continue;
                    }
                    let d = self.lam[j] - I * om;
                    let small = ks == nt && d.norm() * tau_max < SMALL_ARGUMENT;
                    let beta = bw.beta_all[nd * nx + j];
                    for kk in 0..(ks - k0).min(cols) {
                        let tau = taus[k0 + kk];
                        let eiw = bw.eiw[kk];
                        let exact = eiw * tau * phi1(d * tau);
                        let fast = if small {
                            C64::new(0.0, 0.0)
                        } else {
                            (e_of(j, kk) - eiw) * (d.inv())
                        };
                        let delta = beta * (exact - fast);
                        for c in 0..nc {
                            let dc = self.cyv[(c, j)] * delta;
                            let row = 2 * (nd * nc + c);
                            y[(row, kk)] += dc.re;
                            y[(row + 1, kk)] += dc.im;
                        }
                    }
                }
                for c in 0..nc {
                    let r = bw.r[nd * nc + c];
                    let row = c * nt + k0;
                    let yr = 2 * (nd * nc + c);
                    for kk in 0..cols {
                        let y = C64::new(y[(yr, kk)], y[(yr + 1, kk)]) + r * bw.eiw[kk];
                        out[row + kk] += wg * y.norm_sqr();
                    }
                }
            }
            if cols == TIME_BLOCK {
                bw.y = y;
            } else {
                bw.y_short = y;
            }
            k0 += cols;
        }
    }

    #[allow(clippy::needless_range_loop)] // modes j and channels c index several arrays at once
    /// `G(Ω) Ω |y_Ω(τ_k)|²` at `Ω = e^u` into `out[c·nt + k]` (the Jacobian
    /// of the `ln Ω` variable included), with `e^{λ_j τ_k}` in `elt[j·nt + k]`.
    fn eval(&self, u: f64, taus: &[f64], elt: &[C64], ws: &mut VarianceWork, out: &mut [f64]) {
        let (g, om) = self.forcing(u, &mut ws.beta, &mut ws.z0, &mut ws.dyu, &mut ws.inv_d);
        let nt = taus.len();
        let nx = self.lam.len();
        let nc = self.cyv.nrows();
        let io = I * om;
        let (beta, z0, dyu) = (&ws.beta, &ws.z0, &ws.dyu);
        if ws.zt.ncols() != nt {
            ws.zt = DMatrix::zeros(nx, nt);
            ws.yt = DMatrix::zeros(nc, nt);
        }
        // the modal responses at every time, then the channels by one
        // BLAS-3 product Y = (C_y V) Z
        for (k, &tau) in taus.iter().enumerate() {
            let eiw = C64::from_polar(1.0, om * tau);
            let col = &mut ws.zt.as_mut_slice()[k * nx..(k + 1) * nx];
            for j in 0..nx {
                let el = elt[j * nt + k];
                let h = transient_response(self.lam[j] - io, tau, el, eiw, ws.inv_d[j]);
                col[j] = el * z0[j] + beta[j] * h;
            }
        }
        let _ = trackdyn_linear::kernels::gemm_complex(
            &mut ws.yt,
            false,
            C64::new(1.0, 0.0),
            &self.cyv,
            trackdyn_linear::kernels::Op::Plain,
            &ws.zt,
            trackdyn_linear::kernels::Op::Plain,
        );
        for (k, &tau) in taus.iter().enumerate() {
            let eiw = C64::from_polar(1.0, om * tau);
            for c in 0..nc {
                let y = ws.yt[(c, k)] + dyu[c] * eiw;
                out[c * nt + k] = g * y.norm_sqr();
            }
        }
    }

    /// Gauss–Legendre on [a, b] (in ln Ω) into `out`.
    #[allow(clippy::too_many_arguments)] // the panel, the rule, the times and two buffers
    fn panel(
        &self,
        a: f64,
        b: f64,
        gl: &[(f64, f64)],
        taus: &[f64],
        elt: &[C64],
        ws: &mut VarianceWork,
        out: &mut [f64],
    ) {
        out.iter_mut().for_each(|x| *x = 0.0);
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
        let mut tmp = std::mem::take(&mut ws.tmp);
        for &(x, w) in gl {
            self.eval(mid + half * x, taus, elt, ws, &mut tmp[..out.len()]);
            for (o, t) in out.iter_mut().zip(tmp.iter()) {
                *o += half * w * t;
            }
        }
        ws.tmp = tmp;
    }
}

impl VarianceIntegrand<'_> {
    /// The times `taus` (increasing) on the final layout, every node at every
    /// time (two halves per panel, batched by [`Self::panel_all_times`]),
    /// summed in panel order in chunks (bounded memory, independent of the
    /// thread count); `elt[j·nt + k] = e^{λ_j τ_k}`. Returns `[c·nt + k]`.
    fn final_pass_direct(
        &self,
        list: &[Panel],
        gl: &[(f64, f64)],
        taus: &[f64],
        elt: &[C64],
        report: &(dyn Fn(f64) + Sync),
    ) -> Vec<f64> {
        use rayon::prelude::*;
        let nx = self.lam.len();
        let nc = self.cyv.nrows();
        let nt = taus.len();
        let mode_groups = ModeGroups::new(self.lam);
        let eblocks: Vec<(DMatrix<f64>, DMatrix<f64>)> = (0..nt)
            .step_by(TIME_BLOCK)
            .map(|k0| {
                let cols = TIME_BLOCK.min(nt - k0);
                let mg = &mode_groups;
                let er = DMatrix::from_fn(mg.first.len(), cols, |g, kk| {
                    elt[mg.first[g] * nt + k0 + kk].re
                });
                let mut ei = DMatrix::zeros(mg.n_imag, cols);
                for (g, gi) in mg.imag.iter().enumerate() {
                    if let Some(gi) = gi {
                        for kk in 0..cols {
                            ei[(*gi, kk)] = elt[mg.first[g] * nt + k0 + kk].im;
                        }
                    }
                }
                (er, ei)
            })
            .collect();
        let mut total = vec![0.0; nc * nt];
        let chunk = 4 * rayon::current_num_threads().max(1);
        let n_chunks = list.len().div_ceil(chunk).max(1);
        for (ci, group) in list.chunks(chunk).enumerate() {
            let parts: Vec<Vec<f64>> = group
                .par_iter()
                .map_init(
                    || BatchWork::new(nx, nc, 2 * gl.len(), &mode_groups),
                    |bw, p| {
                        let mut a = vec![0.0; nc * nt];
                        self.panel_all_times(
                            p.a,
                            p.b,
                            gl,
                            taus,
                            &mode_groups,
                            &eblocks,
                            bw,
                            &mut a,
                        );
                        a
                    },
                )
                .collect();
            for part in parts {
                for (t, v) in total.iter_mut().zip(part) {
                    *t += v;
                }
            }
            report((ci + 1) as f64 / n_chunks as f64);
        }
        total
    }
}

/// Below this `|λ_j − iω| τ_max` a frequency node is integrated directly in
/// the decomposed final pass: its three terms would each exceed its
/// `|y|²` by up to `1/(|λ_j − iω| τ_max)²` and cancel (at 0.1, two digits of
/// sixteen are lost).
const DIRECT_ARGUMENT: f64 = 0.1;

/// A time of the decomposed final pass is integrated directly when its
/// terms exceed its variance by this factor (about 1e-12 lost of 16 digits).
const CANCELLATION: f64 = 1e4;

/// At most `nt / MAX_DIRECT_FRACTION` leading times are integrated directly.
const MAX_DIRECT_FRACTION: usize = 16;

/// Largest memory of the decomposed final pass (its node table and one
/// channel's grid and products) before the direct pass is used instead.
const FOURIER_MEMORY: usize = 512 << 20;

/// Aimed-at memory of one channel block of the decomposed final pass.
const BLOCK_MEMORY: usize = 32 << 20;

/// The spacing of `taus` (which start at 0) when they are equally spaced to
/// 1e-12 of their span, so that `e^{−iωτ_k} = e^{−i(ωΔ)k}` holds to the
/// phase error `ω · 1e-12 τ_max`.
fn equal_spacing(taus: &[f64]) -> Option<f64> {
    let nt = taus.len();
    if nt < 2 || taus[0] != 0.0 {
        return None;
    }
    let span = taus[nt - 1];
    let dt = span / (nt - 1) as f64;
    if !(dt > 0.0) {
        return None;
    }
    let tol = 1e-12 * span;
    taus.iter()
        .enumerate()
        .all(|(k, &t)| (t - k as f64 * dt).abs() <= tol)
        .then_some(dt)
}

/// What the decomposed final pass keeps of one frequency node.
struct FourierNode {
    /// The path group whose integrand it belongs to.
    group: usize,
    /// Integrated directly (near a lightly damped resonance).
    direct: bool,
    /// `u = ln Ω` and the quadrature weight (without `G(Ω) Ω`).
    u: f64,
    wgl: f64,
    /// Full weight `W = wgl · G(Ω) Ω`.
    w: f64,
    /// `W e^{−i k0 ω Δ}` ([`crate::random::nufft::UniformSums::point`]).
    s: C64,
    first: usize,
    weights: crate::random::nufft::Weights,
}

/// Nodes per parallel task of the direct evaluation at the leading times.
const LEADING_CHUNK: usize = 64;

/// All times on the final layouts of every path group at equally spaced
/// times `τ_k = kΔ`, by expanding `|y_c|²`: with
/// `y_c(τ) = Σ_j (C_y V)_{cj} q_j e^{λ_j τ} + r_c e^{iωτ}`
/// ([`VarianceIntegrand::panel_all_times`]),
///
/// `σ_c²(τ) = Σ_{jl} (C_y V)_{cj} e^{λ_j τ} Q_{jl} conj((C_y V)_{cl} e^{λ_l τ})
///  + Σ_n W_n |r_c|² + 2 Re Σ_j (C_y V)_{cj} e^{λ_j τ} F_{cj}(τ)`,
///
/// `Q = Σ_n W_n q q^H` and `F_{cj}(τ) = Σ_n W_n q_j conj(r_c) e^{−iω_n τ}`
/// over the quadrature nodes `n` of all groups (independent paths add their
/// variances, so one sum serves them all). The first is one product per
/// channel block with the fixed `e^{λτ}`; the last are the transient's
/// Fourier integrals, summed at all times by the non-uniform FFT
/// ([`crate::random::nufft`]) in `2·SPREAD` operations per node in place of
/// one per time. Nodes near a lightly damped resonance
/// ([`DIRECT_ARGUMENT`]) are integrated directly
/// ([`VarianceIntegrand::eval`]), and so are the leading times where the
/// three terms cancel ([`CANCELLATION`]). `None` when the tables would
/// exceed [`FOURIER_MEMORY`]. Returns `[c·nt + k]`.
#[allow(clippy::needless_range_loop)] // nodes, modes and channels index several arrays at once
fn final_pass_fourier(
    groups: &[(VarianceIntegrand<'_>, Vec<Panel>)],
    gl: &[(f64, f64)],
    taus: &[f64],
    dt: f64,
    elt: &[C64],
    report: &(dyn Fn(f64) + Sync),
) -> Option<Vec<f64>> {
    use crate::random::nufft::{UniformSums, SPREAD};
    use rayon::prelude::*;
    let f0 = &groups.first()?.0;
    let (lam, cyv) = (f0.lam, &f0.cyv);
    let nx = lam.len();
    let nc = cyv.nrows();
    let nt = taus.len();
    let tau_max = taus[nt - 1];
    let plan = UniformSums::new(nt);
    let m_r = plan.grid_len();
    let cplx = std::mem::size_of::<C64>();
    let n_nodes: usize = groups.iter().map(|(_, l)| l.len() * 2 * gl.len()).sum();
    let node_bytes = n_nodes * ((nx + nc) * cplx + std::mem::size_of::<FourierNode>());
    let channel_bytes = (m_r + 2 * nt) * nx * cplx;
    if node_bytes + channel_bytes > FOURIER_MEMORY {
        return None;
    }
    let mut layout = Vec::with_capacity(n_nodes);
    for (g, (_, list)) in groups.iter().enumerate() {
        for p in list {
            let mid = 0.5 * (p.a + p.b);
            for (u0, u1) in [(p.a, mid), (mid, p.b)] {
                let (m, hw) = (0.5 * (u0 + u1), 0.5 * (u1 - u0));
                layout.extend(gl.iter().map(|&(x, w)| (g, m + hw * x, hw * w)));
            }
        }
    }
    // per node: q (modes), r (channels) and its kernel weights
    let mut q = vec![C64::new(0.0, 0.0); n_nodes * nx];
    let mut r = vec![C64::new(0.0, 0.0); n_nodes * nc];
    let near_sq = (DIRECT_ARGUMENT / tau_max).powi(2);
    let nodes: Vec<FourierNode> = q
        .par_chunks_mut(nx)
        .zip(r.par_chunks_mut(nc))
        .zip(layout.par_iter())
        .map_init(
            || VarianceWork::new(nx, nc, 0),
            |ws, ((qn, rn), &(group, u, wgl))| {
                let f = &groups[group].0;
                let (g, om) = f.forcing(u, &mut ws.beta, &mut ws.z0, &mut ws.dyu, &mut ws.inv_d);
                let mut node = FourierNode {
                    group,
                    direct: lam.iter().any(|l| (l - I * om).norm_sqr() < near_sq),
                    u,
                    wgl,
                    w: wgl * g,
                    s: C64::new(0.0, 0.0),
                    first: 0,
                    weights: [0.0; 2 * SPREAD],
                };
                if node.direct {
                    return node;
                }
                rn.copy_from_slice(&ws.dyu);
                for j in 0..nx {
                    let p = ws.beta[j] * ws.inv_d[j];
                    qn[j] = ws.z0[j] + p;
                    for c in 0..nc {
                        rn[c] -= cyv[(c, j)] * p;
                    }
                }
                let (ph, first) = plan.point(om * dt, &mut node.weights);
                node.s = ph * node.w;
                node.first = first;
                node
            },
        )
        .collect();
    // the nodes taken directly, at every time
    let mut direct_part = vec![0.0; nc * nt];
    if nodes.iter().any(|n| n.direct) {
        let mut ws = VarianceWork::new(nx, nc, nc * nt);
        let mut tmp = vec![0.0; nc * nt];
        for n in nodes.iter().filter(|n| n.direct) {
            groups[n.group].0.eval(n.u, taus, elt, &mut ws, &mut tmp);
            for (t, v) in direct_part.iter_mut().zip(&tmp) {
                *t += n.wgl * v;
            }
        }
    }
    // Q = Σ W q q^H = Yᵀ conj(Y) with the rows √W q of Y (W ≥ 0: the
    // spectrum times positive quadrature weights), and the constant
    // Σ W |r_c|², in node order
    let live = nodes.iter().filter(|n| !n.direct).count();
    let mut yq = DMatrix::<C64>::zeros(live, nx);
    let mut r2 = vec![0.0; nc];
    for (row, (i, n)) in nodes
        .iter()
        .enumerate()
        .filter(|(_, n)| !n.direct)
        .enumerate()
    {
        let sw = n.w.max(0.0).sqrt();
        for j in 0..nx {
            yq[(row, j)] = q[i * nx + j] * sw;
        }
        for c in 0..nc {
            r2[c] += n.w * r[i * nc + c].norm_sqr();
        }
    }
    let yc = yq.map(|z| z.conj());
    let mut qm = DMatrix::<C64>::zeros(nx, nx);
    let _ = trackdyn_linear::kernels::gemm_complex(
        &mut qm,
        false,
        C64::new(1.0, 0.0),
        &yq,
        trackdyn_linear::kernels::Op::Transposed,
        &yc,
        trackdyn_linear::kernels::Op::Plain,
    );
    drop((yq, yc));
    report(0.1);
    let e = DMatrix::from_column_slice(nt, nx, elt);
    // channel blocks, each with its own grid
    let per_channel = m_r.max(nt) * nx * cplx;
    let nb = (BLOCK_MEMORY / per_channel).clamp(1, nc.max(1));
    let blocks: Vec<(usize, usize)> = (0..nc)
        .step_by(nb)
        .map(|c0| (c0, nb.min(nc - c0)))
        .collect();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let parts: Vec<Vec<(f64, f64)>> = blocks
        .par_iter()
        .map_init(Vec::new, |grid: &mut Vec<C64>, &(c0, cn)| {
            let width = cn * nx;
            // each thread's grid is reused (zeroed) from block to block
            grid.clear();
            grid.resize(m_r * width, C64::new(0.0, 0.0));
            let mut coef = vec![C64::new(0.0, 0.0); width];
            for (i, n) in nodes.iter().enumerate() {
                if n.direct {
                    continue;
                }
                let qn = &q[i * nx..(i + 1) * nx];
                for cl in 0..cn {
                    let t = n.s * r[i * nc + c0 + cl].conj();
                    for (cf, qj) in coef[cl * nx..(cl + 1) * nx].iter_mut().zip(qn) {
                        *cf = qj * t;
                    }
                }
                plan.spread(n.first, &n.weights, &coef, grid);
            }
            let mut fk = vec![C64::new(0.0, 0.0); width * nt];
            plan.finish(grid, width, &mut Vec::new(), &mut fk);
            // E · diag(cyv_c) Q diag(conj cyv_c) for the block's channels
            let qb = DMatrix::from_fn(nx, width, |j, col| {
                let (cl, l) = (col / nx, col % nx);
                let c = c0 + cl;
                cyv[(c, j)] * qm[(j, l)] * cyv[(c, l)].conj()
            });
            let mut b = DMatrix::<C64>::zeros(nt, width);
            let _ = trackdyn_linear::kernels::gemm_complex(
                &mut b,
                false,
                C64::new(1.0, 0.0),
                &e,
                trackdyn_linear::kernels::Op::Plain,
                &qb,
                trackdyn_linear::kernels::Op::Plain,
            );
            // the sum, and the size of its terms (for the cancellation);
            // down the columns, which are contiguous in time
            let mut out = vec![(0.0, 0.0); cn * nt];
            let mut t1 = vec![0.0; nt];
            let mut t2 = vec![C64::new(0.0, 0.0); nt];
            for cl in 0..cn {
                let c = c0 + cl;
                t1.fill(0.0);
                t2.fill(C64::new(0.0, 0.0));
                for j in 0..nx {
                    let col = cl * nx + j;
                    let (ej, bj) = (e.column(j), b.column(col));
                    let fj = &fk[col * nt..(col + 1) * nt];
                    let cj = cyv[(c, j)];
                    for k in 0..nt {
                        let ekj = ej[k];
                        t1[k] += (bj[k] * ekj.conj()).re;
                        t2[k] += cj * ekj * fj[k];
                    }
                }
                for k in 0..nt {
                    out[cl * nt + k] = (
                        t1[k] + r2[c] + 2.0 * t2[k].re,
                        t1[k].abs() + r2[c] + 2.0 * t2[k].norm(),
                    );
                }
            }
            let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            report(0.1 + 0.8 * d as f64 / blocks.len() as f64);
            out
        })
        .collect();
    let mut total = vec![0.0; nc * nt];
    let mut size = vec![0.0; nc * nt];
    for (&(c0, cn), part) in blocks.iter().zip(parts) {
        let range = c0 * nt..(c0 + cn) * nt;
        for ((t, m), (v, mv)) in total[range.clone()]
            .iter_mut()
            .zip(&mut size[range])
            .zip(part)
        {
            *t = v;
            *m = mv;
        }
    }
    // Where the terms cancel to below 1/CANCELLATION of their size (the
    // first times from a start at rest, where the variance is small) the
    // sum has lost digits: those leading times are summed node by node.
    let leading = (0..nc)
        .map(|c| {
            (0..nt)
                .position(|k| !(size[c * nt + k] > CANCELLATION * total[c * nt + k].abs()))
                .unwrap_or(nt)
        })
        .max()
        .unwrap_or(0)
        .min(nt / MAX_DIRECT_FRACTION);
    if leading > 0 {
        let exact = leading_times(groups, &nodes, taus, elt, leading);
        for c in 0..nc {
            total[c * nt..c * nt + leading].copy_from_slice(&exact[c * leading..(c + 1) * leading]);
        }
    }
    for (t, d) in total.iter_mut().zip(&direct_part) {
        *t += d;
    }
    report(1.0);
    Some(total)
}

/// The nodes not taken directly, each `|y_c(τ_k)|²` formed from its modal
/// responses `z_j(τ) = e^{λ_jτ} z0_j + β_j H_j(ω, τ)` (the series of `H`
/// where the quotient would cancel, as [`VarianceIntegrand::eval`]) and
/// summed, at the first `leading` times; the channels of [`LEADING_CHUNK`]
/// nodes by one product `(C_y V) [Z_1 … Z_m]`, the chunks in parallel and
/// summed in node order. Returns `[c·leading + k]`.
fn leading_times(
    groups: &[(VarianceIntegrand<'_>, Vec<Panel>)],
    nodes: &[FourierNode],
    taus: &[f64],
    elt: &[C64],
    leading: usize,
) -> Vec<f64> {
    use rayon::prelude::*;
    let f0 = &groups[0].0;
    let (lam, cyv) = (f0.lam, &f0.cyv);
    let (nx, nc) = (lam.len(), cyv.nrows());
    let nt = taus.len();
    let live: Vec<&FourierNode> = nodes.iter().filter(|n| !n.direct).collect();
    let parts: Vec<Vec<f64>> = live
        .par_chunks(LEADING_CHUNK)
        .map(|chunk| {
            let mut ws = VarianceWork::new(nx, nc, 0);
            let cols = chunk.len() * leading;
            let mut z = DMatrix::<C64>::zeros(nx, cols);
            let mut direct = vec![C64::new(0.0, 0.0); nc * cols];
            let mut weights = Vec::with_capacity(chunk.len());
            for (ni, n) in chunk.iter().enumerate() {
                let (g, om) = groups[n.group].0.forcing(
                    n.u,
                    &mut ws.beta,
                    &mut ws.z0,
                    &mut ws.dyu,
                    &mut ws.inv_d,
                );
                weights.push(n.wgl * g);
                for k in 0..leading {
                    let tau = taus[k];
                    let eiw = C64::from_polar(1.0, om * tau);
                    let col = ni * leading + k;
                    for j in 0..nx {
                        let el = elt[j * nt + k];
                        let h = transient_response(lam[j] - I * om, tau, el, eiw, ws.inv_d[j]);
                        z[(j, col)] = el * ws.z0[j] + ws.beta[j] * h;
                    }
                    for c in 0..nc {
                        direct[col * nc + c] = ws.dyu[c] * eiw;
                    }
                }
            }
            let mut y = DMatrix::<C64>::zeros(nc, cols);
            let _ = trackdyn_linear::kernels::gemm_complex(
                &mut y,
                false,
                C64::new(1.0, 0.0),
                cyv,
                trackdyn_linear::kernels::Op::Plain,
                &z,
                trackdyn_linear::kernels::Op::Plain,
            );
            let mut sum = vec![0.0; nc * leading];
            for (ni, w) in weights.iter().enumerate() {
                for k in 0..leading {
                    let col = ni * leading + k;
                    for c in 0..nc {
                        sum[c * leading + k] += w * (y[(c, col)] + direct[col * nc + c]).norm_sqr();
                    }
                }
            }
            sum
        })
        .collect();
    let mut out = vec![0.0; nc * leading];
    for part in parts {
        for (o, v) in out.iter_mut().zip(part) {
            *o += v;
        }
    }
    out
}

/// Below this `|λ − iω| τ` the quotient form of `H(ω, τ)` cancels and the
/// series of `φ₁` is used (the quotient's relative error is about
/// `ε/(|λ − iω| τ)`: 2e-13 here).
const SMALL_ARGUMENT: f64 = 1e-3;

/// Times per block of the batched final pass (bounds its buffers).
const TIME_BLOCK: usize = 256;

/// Scratch of [`VarianceIntegrand::panel_all_times`].
struct BatchWork {
    beta: Vec<C64>,
    z0: Vec<C64>,
    dyu: Vec<C64>,
    inv_d: Vec<C64>,
    /// Per node: `(ω, weight)`.
    nodes: Vec<(f64, f64)>,
    /// Stacked `(C_y V) diag(q)` of the nodes folded onto the real parts of
    /// `e^{λτ}` (one column per mode group), as real rows (re, im) of
    /// `2·nodes·channels`.
    pr: DMatrix<f64>,
    /// The same folded onto the imaginary parts (one column per complex
    /// group).
    qr: DMatrix<f64>,
    /// Direct terms `r_c` per node.
    r: Vec<C64>,
    beta_all: Vec<C64>,
    /// Per node and mode: the times `k < kstar` that take the series.
    kstar: Vec<usize>,
    /// `P Er + Q Ei`, rows (re, im) interleaved, for a full block of times
    /// and for the shorter last one.
    y: DMatrix<f64>,
    y_short: DMatrix<f64>,
    eiw: Vec<C64>,
}

/// The modes grouped into conjugate pairs: `e^{λ̄τ}` is the conjugate of
/// `e^{λτ}`, so a pair's two columns fold onto the real and imaginary parts
/// of one, and the time-dependent product is real × complex: half the
/// arithmetic of the complex product.
struct ModeGroups {
    /// Per mode: its group, and +1 (first of a complex group), −1 (its
    /// conjugate) or 0 (real eigenvalue).
    of_mode: Vec<(usize, i8)>,
    /// Per group: the mode whose `e^{λτ}` it stores.
    first: Vec<usize>,
    /// Per group: its column of the imaginary parts (complex groups).
    imag: Vec<Option<usize>>,
    /// Number of complex groups.
    n_imag: usize,
}

impl ModeGroups {
    fn new(lam: &[C64]) -> Self {
        let mut of_mode = vec![(0usize, 0i8); lam.len()];
        let mut first = Vec::new();
        let mut imag = Vec::new();
        let mut open: Vec<(usize, usize)> = Vec::new(); // (group, mode) awaiting a conjugate
        let mut n_imag = 0;
        for (j, l) in lam.iter().enumerate() {
            if l.im != 0.0 {
                if let Some(pos) = open.iter().position(|&(_, m)| lam[m] == l.conj()) {
                    let (g, _) = open.swap_remove(pos);
                    of_mode[j] = (g, -1);
                    continue;
                }
                of_mode[j] = (first.len(), 1);
                open.push((first.len(), j));
                imag.push(Some(n_imag));
                n_imag += 1;
            } else {
                of_mode[j] = (first.len(), 0);
                imag.push(None);
            }
            first.push(j);
        }
        Self {
            of_mode,
            first,
            imag,
            n_imag,
        }
    }
}

impl BatchWork {
    fn new(nx: usize, nc: usize, nodes: usize, groups: &ModeGroups) -> Self {
        let z = |n: usize| vec![C64::new(0.0, 0.0); n];
        Self {
            beta: z(nx),
            z0: z(nx),
            dyu: z(nc),
            inv_d: z(nx),
            nodes: Vec::with_capacity(nodes),
            pr: DMatrix::zeros(2 * nodes * nc, groups.first.len()),
            qr: DMatrix::zeros(2 * nodes * nc, groups.n_imag),
            r: z(nodes * nc),
            beta_all: z(nodes * nx),
            kstar: vec![0; nodes * nx],
            y: DMatrix::zeros(2 * nodes * nc, TIME_BLOCK),
            y_short: DMatrix::zeros(0, 0),
            eiw: z(TIME_BLOCK),
        }
    }
}

struct Panel {
    a: f64,
    b: f64,
    /// Its own Gauss–Legendre value and its two halves' (probe vectors).
    halves: (Vec<f64>, Vec<f64>),
    /// Per channel, the largest difference (own − halves) over the probes.
    err: Vec<f64>,
}

/// Non-stationary variances of every channel for a model that starts at rest
/// in static equilibrium on the profile under its wheels at `time[0]` (or
/// from zero random state, `z₀ = 0`, with `random.start = "zero_state"`) and
/// runs at constant speed over the paths' random roughness, in closed modal
/// form: per spatial frequency Ω the modal responses `e^{λτ} z₀ + β H(ω, τ)`
/// with the seed's transient frequency response `H` (eq. 24), wheel lags
/// `e^{iΩ l_i}` included; then `σ²(τ) = ∫ G(Ω) |y_Ω(τ)|² dΩ` (seed eqs.
/// 27–28 for the homogeneous roughness `G`), by adaptive Gauss–Legendre
/// bisection in `ln Ω` over the same band as [`crate::random::pem::pem_variance`]
/// ([`crate::random::roughness::integration_band`]), the panel layout adapted
/// on `opts.probe_times` of the times (resonances and the transient's
/// oscillation in Ω, fastest at the last time) and then used for all: at
/// equally spaced times by the decomposition of [`final_pass_fourier`]
/// (its Fourier integrals by [`crate::random::nufft`]), else node by node. Paths
/// independent or identical (identical paths take the first rough path's
/// spectrum, as `pem_variance` does). `lin` must be linearised about the equilibrium
/// the run starts from; returns `[channel][time]` in channel unit².
pub fn modal_variance(
    model: &Model,
    lin: &LinearModel,
    time: &[f64],
    opts: &ModalVarianceOptions,
) -> Result<ModalVariance, ModelError> {
    modal_variance_observed(model, lin, time, opts, &|_| {})
}

/// [`modal_variance`], reporting its progress to `progress` (0 to 1): a
/// tenth for the panel layouts of the path groups, the rest as the final
/// pass goes through its channel blocks (or its panels, node by node).
pub fn modal_variance_observed(
    model: &Model,
    lin: &LinearModel,
    time: &[f64],
    opts: &ModalVarianceOptions,
    progress: &(dyn Fn(f64) + Sync),
) -> Result<ModalVariance, ModelError> {
    use rayon::prelude::*;
    let unsupported = |reason: String| ModelError::Unsupported {
        method: "modal variance",
        reason,
    };
    let lin_w = crate::linear::augment_weighted(model, lin, "modal variance")?;
    let lin = &*lin_w;
    if time.is_empty() || time.iter().any(|t| !t.is_finite()) || time.iter().any(|&t| t < time[0]) {
        return Err(unsupported(
            "needs finite output times, none before the first".into(),
        ));
    }
    if !(opts.rtol > 0.0 && opts.rtol < 1.0) || opts.max_panels < 2 || opts.probe_times == 0 {
        return Err(unsupported(format!(
            "options: rtol {} must be in (0, 1), max_panels {} ≥ 2, probe_times {} ≥ 1",
            opts.rtol, opts.max_panels, opts.probe_times
        )));
    }
    if model.elements.iter().any(|e| e.moving.is_some()) {
        return Err(unsupported(
            "wheels on a flexible track beam make the model time-varying".into(),
        ));
    }
    // constant speed over the run
    let s0m = model.motion.sample(time[0]);
    let speed = s0m.v;
    for &t in time {
        let s = model.motion.sample(t);
        if !((s.v - speed).abs() <= 1e-12 * (1.0 + speed.abs()) && s.a.abs() <= 1e-12) {
            return Err(unsupported(format!(
                "needs constant speed; the motion has v = {} m/s, a = {} m/s² at t = {t} s (v = {speed} m/s at the start): \
                 use linear::pem_variance",
                s.v, s.a
            )));
        }
    }
    let groups = crate::random::roughness::rough_groups(model, "modal")?;
    crate::random::roughness::refuse_non_homogeneous(model, "modal")?;
    let basis = diagonalise(&lin.a, MAX_EIGENVECTOR_CONDITION)?;
    let n = model.n();
    let nx = lin.a.nrows();
    let nw = model.n_inputs();
    let nc = model.channels.len();
    let vinv = &basis.inverse;
    let cb = vinv * lin.b.map(|x| C64::new(x, 0.0));
    // the static start x₀ = −A⁻¹ B_w w(0), velocities zero (as pem_variance)
    let mut p_static = lin
        .a
        .clone()
        .lu()
        .solve(&lin.b.columns(0, nw).clone_owned())
        .ok_or_else(|| unsupported("the state matrix is singular: no static start state".into()))?;
    p_static.rows_mut(n, n).fill(0.0);
    if model.random_start == crate::scenario::schema::RandomStart::ZeroState {
        // zero random state at the start: the seed's H(ω, τ) alone (eq. 24)
        p_static.fill(0.0);
    }
    let s0 = vinv * p_static.map(|x| C64::new(x, 0.0));
    let cyv = lin.cy.map(|x| C64::new(x, 0.0)) * &basis.vectors;
    let taus: Vec<f64> = time.iter().map(|t| t - time[0]).collect();
    let nt = taus.len();
    let np = opts.probe_times.min(nt);
    let probe: Vec<f64> = (0..np)
        .map(|j| {
            taus[if np == 1 {
                nt - 1
            } else {
                (j * (nt - 1)) / (np - 1)
            }]
        })
        .collect();
    let exps = |ts: &[f64]| -> Vec<C64> {
        let mut e = vec![C64::new(0.0, 0.0); nx * ts.len()];
        for (j, l) in basis.eigenvalues.iter().enumerate() {
            for (k, &t) in ts.iter().enumerate() {
                e[j * ts.len() + k] = (l * t).exp();
            }
        }
        e
    };
    let elt_probe = exps(&probe);
    let elt_all = exps(&taus);
    let gl = gauss_legendre(GL_POINTS);
    let mut total = vec![vec![0.0; nt]; nc];
    let mut err_total = vec![0.0; nc];
    let mut panels = 0;
    let groups: Vec<_> = groups.into_iter().filter(|g| !g.is_empty()).collect();
    let n_groups = groups.len().max(1) as f64;
    let mut layouts = Vec::with_capacity(groups.len());
    for (gi, group) in groups.into_iter().enumerate() {
        let Some(spec) = model.paths[group[0]].roughness.as_deref() else {
            continue;
        };
        let report = |f: f64| progress(0.1 * (gi as f64 + f) / n_groups);
        let (lo, hi) =
            crate::random::roughness::integration_band(model, lin, &group, spec, &[speed.abs()])?
                .integrated_rad_per_m;
        if !(hi > lo) {
            continue;
        }
        let wheels: Vec<(usize, f64)> = model
            .wheels
            .iter()
            .enumerate()
            .filter(|(_, w)| group.contains(&w.path))
            .map(|(i, w)| (i, s0m.x + w.offset_m))
            .collect();
        let f = VarianceIntegrand {
            spec,
            lam: &basis.eigenvalues,
            cb: cb.clone(),
            s0: s0.clone(),
            cyv: cyv.clone(),
            dy: &lin.dy,
            wheels,
            nw,
            speed,
        };
        // initial layout: 8 panels per decade plus the modes' spatial frequencies
        let (ua, ub) = (lo.ln(), hi.ln());
        let n0 = ((ub - ua) / std::f64::consts::LN_10 * 8.0).ceil().max(4.0) as usize;
        let mut cuts: Vec<f64> = (0..=n0)
            .map(|k| ua + (ub - ua) * k as f64 / n0 as f64)
            .collect();
        if speed != 0.0 {
            for l in &basis.eigenvalues {
                let om = l.im.abs() / speed.abs();
                if om > lo && om < hi {
                    cuts.push(om.ln());
                }
            }
        }
        cuts.sort_by(f64::total_cmp);
        cuts.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        let m = nc * np;
        let make = |a: f64, b: f64, own: Option<Vec<f64>>| -> Panel {
            let mut ws = VarianceWork::new(nx, nc, m);
            let mid = 0.5 * (a + b);
            let own = own.unwrap_or_else(|| {
                let mut o = vec![0.0; m];
                f.panel(a, b, &gl, &probe, &elt_probe, &mut ws, &mut o);
                o
            });
            let mut l = vec![0.0; m];
            let mut r = vec![0.0; m];
            f.panel(a, mid, &gl, &probe, &elt_probe, &mut ws, &mut l);
            f.panel(mid, b, &gl, &probe, &elt_probe, &mut ws, &mut r);
            let err = (0..nc)
                .map(|c| {
                    (0..np)
                        .map(|k| (own[c * np + k] - l[c * np + k] - r[c * np + k]).abs())
                        .fold(0.0, f64::max)
                })
                .collect();
            Panel {
                a,
                b,
                halves: (l, r),
                err,
            }
        };
        let mut list: Vec<Panel> = cuts
            .windows(2)
            .collect::<Vec<_>>()
            .par_iter()
            .map(|w| make(w[0], w[1], None))
            .collect();
        // channel scales: largest probe variance
        let scale = |list: &[Panel]| -> Vec<f64> {
            let mut sum = vec![0.0; m];
            for p in list {
                for (s, (l, r)) in sum.iter_mut().zip(p.halves.0.iter().zip(&p.halves.1)) {
                    *s += l + r;
                }
            }
            (0..nc)
                .map(|c| (0..np).map(|k| sum[c * np + k]).fold(0.0, f64::max))
                .collect()
        };
        let mut sc = scale(&list);
        let key = |p: &Panel, sc: &[f64]| -> f64 {
            p.err
                .iter()
                .zip(sc)
                .map(|(e, s)| if *s > 0.0 { e / s } else { 0.0 })
                .fold(0.0, f64::max)
        };
        loop {
            let worst_total = (0..nc)
                .map(|c| {
                    if sc[c] > 0.0 {
                        list.iter().map(|p| p.err[c]).sum::<f64>() / sc[c]
                    } else {
                        0.0
                    }
                })
                .fold(0.0, f64::max);
            if worst_total <= opts.rtol || list.len() >= opts.max_panels {
                break;
            }
            // split the worst eighth of the panels at once (parallel, and
            // fewer passes than one at a time)
            let mut order: Vec<usize> = (0..list.len()).collect();
            order.sort_by(|&i, &j| key(&list[j], &sc).total_cmp(&key(&list[i], &sc)));
            let count = (list.len() / 8).max(1).min(opts.max_panels - list.len());
            let mut chosen: Vec<usize> = order[..count].to_vec();
            chosen.sort_unstable_by(|a, b| b.cmp(a));
            let old: Vec<Panel> = chosen.iter().map(|&i| list.swap_remove(i)).collect();
            let new: Vec<Panel> = old
                .into_par_iter()
                .flat_map_iter(|p| {
                    let mid = 0.5 * (p.a + p.b);
                    let (l, r) = p.halves;
                    [(p.a, mid, l), (mid, p.b, r)]
                })
                .map(|(a, b, own)| make(a, b, Some(own)))
                .collect();
            list.extend(new);
            sc = scale(&list);
        }
        list.sort_by(|p, q| p.a.total_cmp(&q.a));
        for c in 0..nc {
            if sc[c] > 0.0 {
                err_total[c] += list.iter().map(|p| p.err[c]).sum::<f64>() / sc[c];
            }
        }
        panels += list.len();
        report(1.0);
        layouts.push((f, list));
    }
    // all times on the final layouts: by the decomposition at equally spaced
    // times, all groups at once, else node by node
    let late = |x: f64| progress(0.1 + 0.9 * x);
    let fast = match opts.fourier.then(|| equal_spacing(&taus)).flatten() {
        Some(dt) => final_pass_fourier(&layouts, &gl, &taus, dt, &elt_all, &late),
        None => None,
    };
    let part = fast.unwrap_or_else(|| {
        let mut sum = vec![0.0; nc * nt];
        let n_layouts = layouts.len().max(1) as f64;
        for (li, (f, list)) in layouts.iter().enumerate() {
            let part = f.final_pass_direct(list, &gl, &taus, &elt_all, &|x| {
                late((li as f64 + x) / n_layouts)
            });
            for (s, v) in sum.iter_mut().zip(part) {
                *s += v;
            }
        }
        sum
    });
    for c in 0..nc {
        for k in 0..nt {
            total[c][k] = part[c * nt + k];
        }
    }
    Ok(ModalVariance {
        time: time.to_vec(),
        variance: total,
        error_estimate: err_total,
        panels,
    })
}
