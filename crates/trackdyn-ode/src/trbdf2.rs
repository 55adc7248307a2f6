//! TR-BDF2: L-stable, second-order, one-step implicit method for stiff systems.
//!
//! References: Bank, Coughran, Fichtner, Grosse, Rose & Smith, "Transient
//! simulation of silicon devices and circuits", IEEE Trans. CAD 4 (1985)
//! 436–451 (the method); Hosea & Shampine, "Analysis and implementation of
//! TR-BDF2", Appl. Numer. Math. 20 (1996) 21–37 (the embedded error
//! estimate, its filtering, and the implementation choices below); Hairer &
//! Wanner, *Solving ODEs II*, 2nd ed. (HW II), Sec. IV.8 (simplified Newton
//! with convergence-rate monitoring and step reduction on failure).
//!
//! One step `t_n → t_n + h` with `γ = 2 − √2`, `d = γ/2`, `z = h·f`:
//!
//! ```text
//! trapezoidal stage:  y_γ     − d h f(t_n+γh, y_γ)  = y_n + d h f_n
//! BDF2 stage:         y_{n+1} − d h f(t_n+h, y_{n+1}) = (1−ω) y_n + ω y_γ,   ω = (1+√2)/2
//! ```
//!
//! Both stages share the iteration matrix `M = I − d h J`, so one LU
//! factorisation serves the whole step (and later steps while `h` and `J` are
//! unchanged). As a Runge–Kutta method the step has weights `b = (w, w, d)`,
//! `w = √2/4`; the embedded third-order weights are
//! `b̂ = ((1−w)/3, w + 1/3, d/3)` (Hosea & Shampine 1996), so the raw error
//! estimate is `est = (1−4w)/3 z_n + 1/3 z_γ − 2d/3 z_{n+1}`. It is filtered,
//! `err = M⁻¹ est`, which keeps it bounded for very stiff components (the same
//! device as in HW II, Sec. IV.8 for RADAU5). The step-size update uses the
//! error's order 3: `h_new = h · clamp(0.9 err^{-1/3}, 0.2, 5)`; ratios in
//! `[1, 1.2)` keep `h` to save a refactorisation. A new `h` is rounded down
//! to the levels `2^(k/4)` s and the factorisations of the last four levels
//! are kept while `J` is unchanged, so a step size that oscillates between
//! a few levels (as it does on a long, mildly stiff run) costs no
//! refactorisations — the reuse of the iteration matrix of HW II, Sec. IV.8,
//! extended from one step size to a few.
//!
//! Newton (HW II, Sec. IV.8): the stage equations are solved by simplified
//! Newton with `M` fixed; with correction norms `‖Δ_k‖` (weighted RMS, same
//! weights as the error test) the rate `θ = ‖Δ_k‖/‖Δ_{k−1}‖` and
//! `η = θ/(1−θ)` give the convergence test `η ‖Δ_k‖ ≤ κ`,
//! `κ = max(10 ε/rtol, min(0.03, √rtol))`. The iteration is abandoned when
//! `θ ≥ 0.99`, when the predicted final error `θ^{k_max−k}/(1−θ) ‖Δ_k‖`
//! exceeds `κ`, or after 6 iterations. On failure with an old Jacobian, `J`
//! is re-evaluated and the step retried; with a fresh Jacobian the step is
//! halved (quartered if the failure was a NaN/inf in `f`). `J` is kept across
//! steps while the Newton iteration converges quickly (`θ ≤ 0.2` within 3
//! iterations).
//!
//! The slopes at the stage points are taken from the stage equations
//! (`z_γ = (y_γ − y_n − d z_n)/d`, …) rather than re-evaluated: they are
//! consistent with the converged iterates, which matters when `‖hJ‖` is huge.
//!
//! Dense output is the cubic Hermite interpolant of `y` and `f` at both step
//! ends. The step-end estimate alone does not guarantee its accuracy: for a
//! stiff component slaved to a smooth forcing (e.g. `y' = −k(y − g(t)) + g'`
//! with `k = 1e6`) the step-end values are accurate for any `h`, the filtered
//! estimate is tiny, and `h` would grow to where the slopes — whose error for
//! such components is O(h²) whether implied or re-evaluated — make the
//! interpolant useless between steps. So the step is also tested on the
//! interpolant: the weighted RMS difference between the Hermite interpolant
//! at `t_n + γh` and the stage value `y_γ` must not exceed 1 either
//! (`err = max(err_step, err_dense)`). On non-stiff problems this test is
//! weaker than the step test (the trapezoidal stage's local error constant
//! `γ³/12 ≈ 0.017` is below TR-BDF2's `≈ 0.040`) and does not cost steps; at
//! a stiff transient it makes the solver resolve the transient briefly
//! instead of jumping over it, so outputs inside it are meaningful.

use nalgebra::DMatrix;
use std::f64::consts::SQRT_2;

use crate::common::{
    check_dim, check_initial, error_norm, eval_jacobian, eval_rhs, first_non_finite, initial_step,
    scaled_norm, Eval,
};
use crate::lu::LuWorkspace;
use crate::stepper::{check_interp, check_t_end};
use crate::{OdeError, OdeSystem, Options, Stats, Stepper};

/// γ = 2 − √2: fraction of the step covered by the trapezoidal stage.
const GAMMA: f64 = 2.0 - SQRT_2;
/// d = γ/2: diagonal coefficient of both stages.
const D: f64 = GAMMA / 2.0;
/// w = √2/4: Runge–Kutta weight of the first two slopes.
const W: f64 = SQRT_2 / 4.0;
/// ω = (1+√2)/2: weight of y_γ in the BDF2 stage.
const OMEGA: f64 = (1.0 + SQRT_2) / 2.0;
/// Error-estimate weights b̂ − b.
const EE0: f64 = (1.0 - 4.0 * W) / 3.0;
const EE1: f64 = 1.0 / 3.0;
const EE2: f64 = -2.0 * D / 3.0;
/// Predictor for y_{n+1}: cubic Hermite through (y_n, z_n) at s = 0 and
/// (y_γ, z_γ) at s = γ (s = fraction of the step), evaluated at s = 1.
const P_Y0: f64 = 1.5 + 0.5 * SQRT_2;
const P_YG: f64 = -0.5 - 0.5 * SQRT_2;
const P_Z0: f64 = 0.5;
const P_ZG: f64 = 0.5 + 0.5 * SQRT_2;

const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 5.0;
const MAX_NEWTON: u32 = 6;
/// Consecutive singular iteration matrices tolerated (each halves `h`).
const MAX_SINGULAR: u32 = 5;
/// Factorisations of `I − d h J` kept for the current `J`, by step size.
const LU_SLOTS: usize = 4;
/// Step sizes chosen by the controller are rounded down to the levels
/// `2^(k/STEP_LEVELS)` s, so that the step size returns to a few values
/// whose factorisations are kept (`LU_SLOTS`).
const STEP_LEVELS: f64 = 4.0;

/// The largest level `2^(k/STEP_LEVELS)` not above `h` (> 0, finite).
fn step_level(h: f64) -> f64 {
    let k = (h.log2() * STEP_LEVELS).floor();
    let q = (k / STEP_LEVELS).exp2();
    // guard the rounding of log2/exp2 at a level itself
    if q > h {
        ((k - 1.0) / STEP_LEVELS).exp2()
    } else {
        q
    }
}

/// Cubic Hermite basis at θ (may exceed 1 for extrapolation).
fn hermite_basis(th: f64) -> [f64; 4] {
    let th2 = th * th;
    let th3 = th2 * th;
    [
        2.0 * th3 - 3.0 * th2 + 1.0,
        th3 - 2.0 * th2 + th,
        -2.0 * th3 + 3.0 * th2,
        th3 - th2,
    ]
}

/// Result of one simplified-Newton solve.
#[derive(Clone, Copy, Debug)]
enum Newton {
    Converged { iterations: u32, theta_max: f64 },
    Diverged,
    NonFinite { t: f64, component: usize },
}

/// Fixed data of one Newton solve.
struct NewtonCtx<'a> {
    lu: &'a LuWorkspace,
    scale: &'a [f64],
    dh: f64,
    kappa: f64,
}

/// Solves `z − dh·f(t_s, z) = psi` for `z` (initial guess in `z`).
/// `fbuf`, `delta` are scratch; `eta` carries η between solves.
#[allow(clippy::too_many_arguments)]
fn newton<S: OdeSystem + ?Sized>(
    sys: &mut S,
    t_s: f64,
    psi: &[f64],
    z: &mut [f64],
    fbuf: &mut [f64],
    delta: &mut [f64],
    ctx: &NewtonCtx<'_>,
    eta: &mut f64,
    stats: &mut Stats,
) -> Result<Newton, OdeError> {
    // Start from the previous solve's rate (HW II, IV.8): lets a nearly linear
    // problem stop after one correction.
    let mut eta_k = eta.max(f64::EPSILON).powf(0.8);
    let mut dnorm_old = 0.0;
    let mut theta_max: f64 = 0.0;
    for k in 0..MAX_NEWTON {
        stats.newton_iterations += 1;
        if let Eval::NonFinite(c) = eval_rhs(sys, t_s, z, fbuf, stats)? {
            *eta = 1.0;
            return Ok(Newton::NonFinite {
                t: t_s,
                component: c,
            });
        }
        for i in 0..z.len() {
            delta[i] = psi[i] + ctx.dh * fbuf[i] - z[i];
        }
        ctx.lu.solve(delta);
        let dnorm = scaled_norm(delta, ctx.scale);
        if !dnorm.is_finite() {
            *eta = 1.0;
            return Ok(Newton::Diverged);
        }
        for (zi, di) in z.iter_mut().zip(delta.iter()) {
            *zi += di;
        }
        if dnorm == 0.0 {
            *eta = eta_k;
            return Ok(Newton::Converged {
                iterations: k + 1,
                theta_max,
            });
        }
        if k > 0 {
            let theta = dnorm / dnorm_old;
            theta_max = theta_max.max(theta);
            if theta >= 0.99 {
                *eta = 1.0;
                return Ok(Newton::Diverged);
            }
            eta_k = theta / (1.0 - theta);
            let remaining = (MAX_NEWTON - 1 - k) as i32;
            if eta_k * dnorm > ctx.kappa
                && theta.powi(remaining) / (1.0 - theta) * dnorm > ctx.kappa
            {
                *eta = 1.0;
                return Ok(Newton::Diverged);
            }
        }
        if eta_k * dnorm <= ctx.kappa {
            *eta = eta_k;
            return Ok(Newton::Converged {
                iterations: k + 1,
                theta_max,
            });
        }
        dnorm_old = dnorm;
    }
    *eta = 1.0;
    Ok(Newton::Diverged)
}

/// TR-BDF2 stepper for stiff systems. See the module docs.
#[derive(Clone, Debug)]
pub struct TrBdf2 {
    n: usize,
    opts: Options,
    /// Newton tolerance κ (relative to the error-test weights).
    kappa: f64,
    initialized: bool,
    t: f64,
    t_prev: f64,
    t_end: Option<f64>,
    h_next: f64,
    last_rejected: bool,
    /// A previous step exists (for the stage-1 predictor).
    has_prev: bool,
    /// Newton rate memory η.
    eta: f64,
    y: Vec<f64>,
    /// dy/dt at `t` (implied by the stage equation after the first step).
    f: Vec<f64>,
    y_prev: Vec<f64>,
    f_prev: Vec<f64>,
    y_gam: Vec<f64>,
    z_gam: Vec<f64>,
    y_new: Vec<f64>,
    z_new: Vec<f64>,
    psi: Vec<f64>,
    fbuf: Vec<f64>,
    delta: Vec<f64>,
    est: Vec<f64>,
    scale: Vec<f64>,
    ypert: Vec<f64>,
    fpert: Vec<f64>,
    jac: DMatrix<f64>,
    /// `jac` belongs to the current trajectory (else re-evaluate).
    jac_valid: bool,
    /// `jac` was evaluated at the current `(t, y)`.
    jac_fresh: bool,
    /// Factorisations of `I − d h J` for the current `J`.
    lus: Vec<LuWorkspace>,
    /// Step size each slot of `lus` holds, s (NaN: empty).
    lu_h: [f64; LU_SLOTS],
    /// Last use of each slot (for replacing the least recently used).
    lu_used: [u64; LU_SLOTS],
    /// The slot of the current step.
    cur: usize,
    stats: Stats,
}

impl TrBdf2 {
    /// Creates a stepper for systems of dimension `n` (>= 1), allocating all
    /// work buffers including the `n × n` Jacobian and LU storage.
    /// Validates `opts`.
    pub fn new(n: usize, opts: &Options) -> Result<Self, OdeError> {
        check_dim(n)?;
        opts.validate()?;
        let kappa = if opts.rtol > 0.0 {
            (10.0 * f64::EPSILON / opts.rtol).max(0.03f64.min(opts.rtol.sqrt()))
        } else {
            0.03
        };
        let v = || vec![0.0; n];
        Ok(TrBdf2 {
            n,
            opts: opts.clone(),
            kappa,
            initialized: false,
            t: 0.0,
            t_prev: 0.0,
            t_end: None,
            h_next: 0.0,
            last_rejected: false,
            has_prev: false,
            eta: 1.0,
            y: v(),
            f: v(),
            y_prev: v(),
            f_prev: v(),
            y_gam: v(),
            z_gam: v(),
            y_new: v(),
            z_new: v(),
            psi: v(),
            fbuf: v(),
            delta: v(),
            est: v(),
            scale: v(),
            ypert: v(),
            fpert: v(),
            jac: DMatrix::zeros(n, n),
            jac_valid: false,
            jac_fresh: false,
            lus: (0..LU_SLOTS).map(|_| LuWorkspace::new(n)).collect(),
            lu_h: [f64::NAN; LU_SLOTS],
            lu_used: [0; LU_SLOTS],
            cur: 0,
            stats: Stats::default(),
        })
    }

    /// See [`Stepper::init`].
    pub fn init<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
    ) -> Result<(), OdeError> {
        self.initialized = false;
        check_initial(self.n, t0, y0)?;
        if sys.dim() != self.n {
            return Err(OdeError::DimensionMismatch {
                what: "system dimension",
                expected: self.n,
                found: sys.dim(),
            });
        }
        self.stats = Stats::default();
        self.t = t0;
        self.t_prev = t0;
        self.y.copy_from_slice(y0);
        self.y_prev.copy_from_slice(y0);
        if let Eval::NonFinite(c) = eval_rhs(sys, t0, y0, &mut self.f, &mut self.stats)? {
            return Err(OdeError::NonFinite {
                t: t0,
                component: c,
            });
        }
        self.f_prev.copy_from_slice(&self.f);
        let span = self.t_end.filter(|&te| te > t0).map(|te| te - t0);
        self.h_next = match self.opts.h_initial {
            Some(h) => h,
            None => initial_step(
                sys,
                t0,
                y0,
                &self.f,
                2,
                &self.opts,
                span,
                &mut self.ypert,
                &mut self.fpert,
                &mut self.stats,
            )?,
        };
        self.last_rejected = false;
        self.has_prev = false;
        self.eta = 1.0;
        self.jac_valid = false;
        self.jac_fresh = false;
        self.lu_h = [f64::NAN; LU_SLOTS];
        self.initialized = true;
        Ok(())
    }

    /// See [`Stepper::step`].
    pub fn step<S: OdeSystem + ?Sized>(&mut self, sys: &mut S) -> Result<(), OdeError> {
        if !self.initialized {
            return Err(OdeError::NotInitialized);
        }
        if let Some(te) = self.t_end {
            if self.t >= te {
                return Err(OdeError::EndReached { t: self.t });
            }
        }
        let fixed = self.opts.fixed_step;
        let (atol, rtol) = (self.opts.atol, self.opts.rtol);
        // Cause of the most recent Newton failure, reported if h hits its floor.
        let mut failure: Option<Newton> = None;
        let mut singular = 0;
        loop {
            let attempts = self.stats.attempts();
            if attempts >= self.opts.max_steps {
                return Err(OdeError::TooManySteps {
                    t: self.t,
                    steps: attempts,
                });
            }
            let t = self.t;
            let mut h = self.h_next.min(self.opts.h_max);
            if !fixed && h < self.opts.h_floor(t) {
                return Err(match failure {
                    Some(Newton::NonFinite { t, component }) => {
                        OdeError::NonFinite { t, component }
                    }
                    Some(_) => OdeError::NewtonDiverged { t, h },
                    None => OdeError::StepSizeTooSmall { t, h },
                });
            }
            let mut last = false;
            if let Some(te) = self.t_end {
                let stretch = if fixed { 1.0 + 1e-6 } else { 1.01 };
                if t + stretch * h >= te {
                    h = te - t;
                    last = true;
                }
            }

            if !self.jac_valid {
                eval_jacobian(
                    sys,
                    t,
                    &self.y,
                    h,
                    atol,
                    &mut self.jac,
                    &mut self.fbuf,
                    &mut self.ypert,
                    &mut self.fpert,
                    &mut self.stats,
                )?;
                self.jac_valid = true;
                self.jac_fresh = true;
                self.lu_h = [f64::NAN; LU_SLOTS];
            }
            // a kept factorisation for this h, else a new one
            if !self.select_lu(h) && !self.build_and_factor(h) {
                singular += 1;
                if fixed || singular > MAX_SINGULAR {
                    return Err(OdeError::SingularIteration { t });
                }
                self.stats.rejected += 1;
                self.h_next = 0.5 * h;
                continue;
            }

            match self.solve_stages(sys, t, h)? {
                Newton::Converged { .. } => {}
                fail => {
                    self.stats.rejected += 1;
                    failure = Some(fail);
                    if !self.jac_fresh {
                        // Old Jacobian: refresh it and retry the same step.
                        self.jac_valid = false;
                        continue;
                    }
                    if fixed {
                        return Err(match fail {
                            Newton::NonFinite { t, component } => {
                                OdeError::NonFinite { t, component }
                            }
                            _ => OdeError::NewtonDiverged { t, h },
                        });
                    }
                    let fac = if matches!(fail, Newton::NonFinite { .. }) {
                        0.25
                    } else {
                        0.5
                    };
                    self.h_next = fac * h;
                    self.last_rejected = true;
                    continue;
                }
            }

            // Filtered error estimate err = M⁻¹ est (module docs).
            for i in 0..self.n {
                self.est[i] = EE0 * h * self.f[i] + EE1 * self.z_gam[i] + EE2 * self.z_new[i];
            }
            self.lus[self.cur].solve(&mut self.est);
            let err_step = error_norm(&self.est, &self.y, &self.y_new, atol, rtol);
            let err = err_step.max(self.dense_error(h));
            if !err.is_finite() {
                let c = first_non_finite(&self.y_new)
                    .or_else(|| first_non_finite(&self.est))
                    .unwrap_or(0);
                let fail = Newton::NonFinite {
                    t: t + h,
                    component: c,
                };
                if fixed {
                    return Err(OdeError::NonFinite {
                        t: t + h,
                        component: c,
                    });
                }
                failure = Some(fail);
                self.stats.rejected += 1;
                self.last_rejected = true;
                self.h_next = 0.25 * h;
                continue;
            }

            let mut fac = if err > 0.0 {
                (SAFETY * err.powf(-1.0 / 3.0)).clamp(FAC_MIN, FAC_MAX)
            } else {
                FAC_MAX
            };
            if fixed || err <= 1.0 {
                if self.last_rejected {
                    fac = fac.min(1.0);
                }
                if (1.0..1.2).contains(&fac) {
                    fac = 1.0;
                }
                self.accept(t, h, last);
                if !fixed && fac != 1.0 {
                    self.h_next = step_level((h * fac).min(self.opts.h_max));
                }
                self.last_rejected = false;
                return Ok(());
            }
            self.stats.rejected += 1;
            self.last_rejected = true;
            self.h_next = step_level(h * fac.min(1.0));
        }
    }

    /// Makes the slot holding `I − d h J` for this `h` current, if any.
    fn select_lu(&mut self, h: f64) -> bool {
        match self.lu_h.iter().position(|&x| x == h) {
            Some(i) => {
                self.cur = i;
                self.lu_used[i] = self.stats.attempts() + 1;
                true
            }
            None => false,
        }
    }

    /// Forms `M = I − d h J` in the least recently used slot, factors it and
    /// makes it current; `false` if `M` is singular.
    fn build_and_factor(&mut self, h: f64) -> bool {
        let dh = D * h;
        let n = self.n;
        let slot = (0..LU_SLOTS)
            .min_by_key(|&i| {
                if self.lu_h[i].is_nan() {
                    0
                } else {
                    self.lu_used[i] + 1
                }
            })
            .unwrap_or(0);
        self.cur = slot;
        self.lu_used[slot] = self.stats.attempts() + 1;
        {
            let m = self.lus[slot].a.as_mut_slice();
            for (mij, jij) in m.iter_mut().zip(self.jac.as_slice()) {
                *mij = -dh * jij;
            }
            for i in 0..n {
                m[i * n + i] += 1.0;
            }
        }
        self.stats.lu_decompositions += 1;
        let ok = self.lus[slot].factor();
        self.lu_h[slot] = if ok { h } else { f64::NAN };
        ok
    }

    /// Predicts and solves both stages of the step `t → t + h`; on success
    /// `y_gam, z_gam, y_new, z_new` hold the stage values and scaled slopes.
    fn solve_stages<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        h: f64,
    ) -> Result<Newton, OdeError> {
        let n = self.n;
        let dh = D * h;
        for i in 0..n {
            self.scale[i] = self.opts.atol + self.opts.rtol * self.y[i].abs();
        }
        let ctx = NewtonCtx {
            lu: &self.lus[self.cur],
            scale: &self.scale,
            dh,
            kappa: self.kappa,
        };

        // Stage 1 (trapezoidal rule over [t, t + γh]).
        for i in 0..n {
            self.psi[i] = self.y[i] + dh * self.f[i];
        }
        let h_prev = self.t - self.t_prev;
        if self.has_prev && GAMMA * h <= h_prev {
            // Extrapolate the last step's Hermite interpolant (accurate to
            // O(h³)); only over at most one previous step length.
            let b = hermite_basis(1.0 + GAMMA * h / h_prev);
            for i in 0..n {
                self.y_gam[i] = b[0] * self.y_prev[i]
                    + b[1] * h_prev * self.f_prev[i]
                    + b[2] * self.y[i]
                    + b[3] * h_prev * self.f[i];
            }
        } else {
            for i in 0..n {
                self.y_gam[i] = self.y[i] + GAMMA * h * self.f[i];
            }
        }
        let r1 = newton(
            sys,
            t + GAMMA * h,
            &self.psi,
            &mut self.y_gam,
            &mut self.fbuf,
            &mut self.delta,
            &ctx,
            &mut self.eta,
            &mut self.stats,
        )?;
        let (it1, th1) = match r1 {
            Newton::Converged {
                iterations,
                theta_max,
            } => (iterations, theta_max),
            fail => return Ok(fail),
        };
        for i in 0..n {
            self.z_gam[i] = (self.y_gam[i] - self.psi[i]) / D;
        }

        // Stage 2 (BDF2 through y_n, y_γ, y_{n+1}).
        for i in 0..n {
            self.psi[i] = (1.0 - OMEGA) * self.y[i] + OMEGA * self.y_gam[i];
            self.y_new[i] = P_Y0 * self.y[i]
                + P_Z0 * h * self.f[i]
                + P_YG * self.y_gam[i]
                + P_ZG * self.z_gam[i];
        }
        let r2 = newton(
            sys,
            t + h,
            &self.psi,
            &mut self.y_new,
            &mut self.fbuf,
            &mut self.delta,
            &ctx,
            &mut self.eta,
            &mut self.stats,
        )?;
        let (it2, th2) = match r2 {
            Newton::Converged {
                iterations,
                theta_max,
            } => (iterations, theta_max),
            fail => return Ok(fail),
        };
        for i in 0..n {
            self.z_new[i] = (self.y_new[i] - self.psi[i]) / D;
        }
        let (iterations, theta_max) = (it1.max(it2), th1.max(th2));
        // Slow convergence means J no longer describes the dynamics well:
        // refresh it before the next step.
        if iterations > 3 || theta_max > 0.2 {
            self.jac_valid = false;
        }
        Ok(Newton::Converged {
            iterations,
            theta_max,
        })
    }

    /// Weighted RMS difference between the Hermite dense output of the trial
    /// step at `t + γh` and the stage value `y_γ` (module docs, "Dense
    /// output"). Uses `delta` as scratch.
    fn dense_error(&mut self, h: f64) -> f64 {
        let b = hermite_basis(GAMMA);
        for i in 0..self.n {
            self.delta[i] = b[0] * self.y[i]
                + b[1] * h * self.f[i]
                + b[2] * self.y_new[i]
                + b[3] * self.z_new[i]
                - self.y_gam[i];
        }
        error_norm(
            &self.delta,
            &self.y,
            &self.y_new,
            self.opts.atol,
            self.opts.rtol,
        )
    }

    /// Advances to `t + h` with the solved stages.
    fn accept(&mut self, t: f64, h: f64, last: bool) {
        std::mem::swap(&mut self.y_prev, &mut self.y);
        std::mem::swap(&mut self.y, &mut self.y_new);
        std::mem::swap(&mut self.f_prev, &mut self.f);
        for (fi, zi) in self.f.iter_mut().zip(&self.z_new) {
            *fi = zi / h;
        }
        self.t_prev = t;
        self.t = match (last, self.t_end) {
            (true, Some(te)) => te,
            _ => t + h,
        };
        self.has_prev = true;
        self.jac_fresh = false;
        self.stats.record_accepted(h);
    }

    /// See [`Stepper::interpolate`] (cubic Hermite on the last step).
    pub fn interpolate(&self, t: f64, out: &mut [f64]) -> Result<(), OdeError> {
        match check_interp(self.initialized, t, self.t_prev, self.t, self.n, out.len())? {
            Some(true) => out.copy_from_slice(&self.y),
            Some(false) => out.copy_from_slice(&self.y_prev),
            None => {
                let h = self.t - self.t_prev;
                let b = hermite_basis((t - self.t_prev) / h);
                for (i, o) in out.iter_mut().enumerate() {
                    *o = b[0] * self.y_prev[i]
                        + b[1] * h * self.f_prev[i]
                        + b[2] * self.y[i]
                        + b[3] * h * self.f[i];
                }
            }
        }
        Ok(())
    }

    /// See [`Stepper::set_t_end`].
    pub fn set_t_end(&mut self, t_end: Option<f64>) -> Result<(), OdeError> {
        check_t_end(t_end)?;
        self.t_end = t_end;
        Ok(())
    }

    /// Current time, s.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Current state.
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// Start of the last accepted step, s.
    pub fn t_prev(&self) -> f64 {
        self.t_prev
    }

    /// Step size that the next attempt will try, s.
    pub fn h_next(&self) -> f64 {
        self.h_next
    }

    /// Work counters since the last `init`.
    pub fn stats(&self) -> &Stats {
        &self.stats
    }
}

impl Stepper for TrBdf2 {
    fn init<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
    ) -> Result<(), OdeError> {
        TrBdf2::init(self, sys, t0, y0)
    }
    fn step<S: OdeSystem + ?Sized>(&mut self, sys: &mut S) -> Result<(), OdeError> {
        TrBdf2::step(self, sys)
    }
    fn t(&self) -> f64 {
        self.t
    }
    fn y(&self) -> &[f64] {
        &self.y
    }
    fn t_prev(&self) -> f64 {
        self.t_prev
    }
    fn interpolate(&self, t: f64, out: &mut [f64]) -> Result<(), OdeError> {
        TrBdf2::interpolate(self, t, out)
    }
    fn set_t_end(&mut self, t_end: Option<f64>) -> Result<(), OdeError> {
        TrBdf2::set_t_end(self, t_end)
    }
    fn stats(&self) -> &Stats {
        &self.stats
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coefficients_consistent() {
        // BDF2 over the nonuniform grid (0, γ, 1): the weight of f_{n+1}
        // equals (1−γ)/(2−γ) and coincides with d = γ/2 for γ = 2 − √2.
        assert!(((1.0 - GAMMA) / (2.0 - GAMMA) - D).abs() < 1e-15);
        assert!((OMEGA - 1.0 / (GAMMA * (2.0 - GAMMA))).abs() < 1e-14);
        // RK weights of the step: ω d = w.
        assert!((OMEGA * D - W).abs() < 1e-15);
        // Embedded weights b̂ satisfy the order-3 conditions with c = (0, γ, 1).
        let bh = [(1.0 - W) / 3.0, W + 1.0 / 3.0, D / 3.0];
        let c = [0.0, GAMMA, 1.0];
        let s0: f64 = bh.iter().sum();
        let s1: f64 = bh.iter().zip(&c).map(|(b, c)| b * c).sum();
        let s2: f64 = bh.iter().zip(&c).map(|(b, c)| b * c * c).sum();
        // Σ b̂_i Σ_j a_ij c_j with a = [[0,0,0],[d,d,0],[w,w,d]].
        let s3 = bh[1] * (D * GAMMA) + bh[2] * (W * GAMMA + D);
        assert!((s0 - 1.0).abs() < 1e-15);
        assert!((s1 - 0.5).abs() < 1e-15);
        assert!((s2 - 1.0 / 3.0).abs() < 1e-15);
        assert!((s3 - 1.0 / 6.0).abs() < 1e-15);
        // Error weights b̂ − b.
        assert!((EE0 - (bh[0] - W)).abs() < 1e-16);
        assert!((EE1 - (bh[1] - W)).abs() < 1e-16);
        assert!((EE2 - (bh[2] - D)).abs() < 1e-16);
        // Predictor = Hermite basis at s/γ = 1/γ.
        let b = hermite_basis(1.0 / GAMMA);
        assert!((P_Y0 - b[0]).abs() < 1e-14);
        assert!((P_Z0 - GAMMA * b[1]).abs() < 1e-14);
        assert!((P_YG - b[2]).abs() < 1e-14);
        assert!((P_ZG - GAMMA * b[3]).abs() < 1e-14);
    }

    struct Decay;
    impl OdeSystem for Decay {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) -> Result<(), String> {
            d[0] = -y[0];
            Ok(())
        }
    }

    /// For a non-stiff step the (filtered) estimate approximates the true
    /// local error of the second-order solution: est / err → 1 as h → 0.
    #[test]
    fn error_estimate_tracks_local_error() {
        for &h in &[0.02, 0.01] {
            let opts = Options {
                h_initial: Some(h),
                fixed_step: true,
                ..Options::default()
            };
            let mut s = TrBdf2::new(1, &opts).unwrap();
            s.init(&mut Decay, 0.0, &[1.0]).unwrap();
            s.step(&mut Decay).unwrap();
            // est ≈ y_exact − y (embedded minus propagated solution).
            let local = (-h).exp() - s.y[0];
            let ratio = s.est[0] / local;
            // Leading error terms differ by O(h) relative.
            assert!((ratio - 1.0).abs() < 10.0 * h, "h = {h}: ratio {ratio}");
        }
    }
}
