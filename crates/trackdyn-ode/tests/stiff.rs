//! Stiff problems: TR-BDF2 efficiency and accuracy, Jacobian handling.

mod common;

use common::*;
use trackdyn_ode::{Method, Stats};

/// y' = −1e6 (y − cos t) − sin t, y(0) = 1: solution cos t, stiffness 1e6 1/s.
#[test]
fn stiff_scalar_trbdf2_far_cheaper_than_dopri5() {
    let t_out = grid(0.0, 2.0, 200);
    let opts = tol(1e-6, 1e-9);
    let run = |method| {
        let (out, stats) =
            solve(method, &mut StiffCos { k: 1e6 }, 0.0, &[1.0], &t_out, &opts).unwrap();
        let emax = out
            .iter()
            .map(|(t, y)| (y[0] - t.cos()).abs())
            .fold(0.0, f64::max);
        (emax, stats)
    };
    let (e_dp, s_dp) = run(Method::DormandPrince54);
    let (e_tr, s_tr) = run(Method::TrBdf2);
    // Both accurate at every output time (TR-BDF2 outputs come from its
    // dense output between long steps).
    assert!(e_dp < 1e-5, "DOPRI5 error {e_dp:e}");
    assert!(e_tr < 1e-5, "TR-BDF2 error {e_tr:e}");
    // DOPRI5 is stability-bound: its real stability interval is about
    // [−3.3, 0], so h <= 3.3e-6 s and >= 2 / 3.3e-6 ≈ 6e5 steps.
    assert!(s_dp.accepted > 500_000, "{s_dp:?}");
    // TR-BDF2 is accuracy-bound.
    assert!(s_tr.accepted < 500, "{s_tr:?}");
    let ratio = (s_dp.accepted + s_dp.rejected) as f64 / (s_tr.accepted + s_tr.rejected) as f64;
    assert!(ratio > 1000.0, "step ratio {ratio}");
    // Linear problem, constant Jacobian: one evaluation is enough.
    assert!(s_tr.jacobian_evals <= 2, "{s_tr:?}");
}

/// Starting off the slow manifold (y(0) = 2): a 1 µs transient. L-stability
/// damps it; the dense-output test makes the solver resolve it briefly.
#[test]
fn stiff_transient_is_damped() {
    let t_out = grid(0.0, 2.0, 200);
    let (out, stats) = solve(
        Method::TrBdf2,
        &mut StiffCos { k: 1e6 },
        0.0,
        &[2.0],
        &t_out,
        &tol(1e-6, 1e-9),
    )
    .unwrap();
    assert_eq!(out[0].1[0], 2.0);
    // After 0.01 s the transient e^{−1e6 t} is gone.
    let emax = out[1..]
        .iter()
        .map(|(t, y)| (y[0] - t.cos()).abs())
        .fold(0.0, f64::max);
    assert!(emax < 1e-5, "error after transient {emax:e}");
    assert!(stats.accepted < 1000, "{stats:?}");
}

fn robertson(rtol: f64, analytic: bool) -> (Vec<f64>, Stats) {
    let (out, stats) = solve(
        Method::TrBdf2,
        &mut Robertson {
            analytic_jacobian: analytic,
        },
        0.0,
        &[1.0, 0.0, 0.0],
        &[40.0],
        &tol(rtol, 1e-4 * rtol),
    )
    .unwrap();
    (out[0].1.clone(), stats)
}

/// Robertson's kinetics (Hairer & Wanner II, Sec. IV.1) at t = 40 against
/// the commonly quoted reference values y = (0.7158, 9.185e-6, 0.2842), and
/// against the same code at a 100x tighter tolerance.
#[test]
fn robertson_matches_literature_and_tight_reference() {
    let (y, stats) = robertson(1e-6, true);
    // Literature values to 4 digits: agree within half a unit of the last one.
    let lit = [(0.7158, 0.5e-4), (9.185e-6, 0.5e-9), (0.2842, 0.5e-4)];
    for (i, (v, half_unit)) in lit.iter().enumerate() {
        assert!(
            (y[i] - v).abs() <= *half_unit,
            "component {i}: {} vs {v}",
            y[i]
        );
    }
    // Mass conservation: the components of f sum to zero, and Runge–Kutta
    // methods preserve linear invariants (up to roundoff and Newton error).
    assert!((y.iter().sum::<f64>() - 1.0).abs() < 1e-10);
    assert!(stats.accepted < 1000, "{stats:?}");
    assert!(
        stats.jacobian_evals < stats.accepted / 5,
        "Jacobian reuse: {stats:?}"
    );
    assert!(stats.lu_decompositions < stats.accepted, "{stats:?}");

    let (y_ref, _) = robertson(1e-8, true);
    for i in 0..3 {
        let rel = (y[i] - y_ref[i]).abs() / y_ref[i];
        // TR-BDF2 global error ~ tol^{2/3} times the step count factor seen
        // in the accuracy tests; 1e-6 gives ~1e-5 relative at most.
        assert!(
            rel < 5e-5,
            "component {i}: {} vs reference {}",
            y[i],
            y_ref[i]
        );
    }
}

/// Finite-difference and analytic Jacobians give the same trajectory
/// (to well within tolerance) and the expected extra rhs cost.
#[test]
fn finite_difference_jacobian_equivalent_to_analytic() {
    let (ya, sa) = robertson(1e-6, true);
    let (yf, sf) = robertson(1e-6, false);
    for i in 0..3 {
        assert!(
            (ya[i] - yf[i]).abs() <= 1e-3 * 1e-6 * ya[i].abs() + 1e-15,
            "component {i}"
        );
    }
    assert_eq!(sa.jacobian_evals, sf.jacobian_evals);
    // Each FD Jacobian costs n = 3 differences + 1 base evaluation.
    assert_eq!(sf.rhs_evals - sa.rhs_evals, 4 * sf.jacobian_evals);
}

/// Van der Pol, μ = 1000: relaxation oscillation whose period follows
/// Dorodnitsyn's asymptotic formula T = (3 − 2 ln 2)μ + 3 a μ^{−1/3} + …
/// (a = 2.338, first zero of Ai(−x); see Grasman, *Asymptotic Methods for
/// Relaxation Oscillations and Applications*, 1987), half period 807.2 s.
#[test]
fn van_der_pol_relaxation_period() {
    let mu: f64 = 1000.0;
    let t_out = grid(0.0, 3000.0, 30_000);
    let (out, stats) = solve(
        Method::TrBdf2,
        &mut VanDerPol { mu },
        0.0,
        &[2.0, 0.0],
        &t_out,
        &tol(1e-6, 1e-6),
    )
    .unwrap();
    let mut crossings = Vec::new();
    for w in out.windows(2) {
        let (y0, y1) = (w[0].1[0], w[1].1[0]);
        if y0.signum() != y1.signum() {
            // Linear interpolation between samples 0.1 s apart (the jump
            // through zero takes far less).
            crossings.push(w[0].0 + (w[1].0 - w[0].0) * y0 / (y0 - y1));
        }
    }
    assert_eq!(crossings.len(), 3, "{crossings:?}");
    let half = mu * (1.5 - 2f64.ln()) + 1.5 * 2.338 * mu.powf(-1.0 / 3.0);
    for w in crossings.windows(2) {
        let d = w[1] - w[0];
        assert!((d / half - 1.0).abs() < 2e-3, "half period {d} vs {half}");
    }
    // Stiff ratio ~1e6 between slow and fast phases: a few thousand steps.
    assert!(stats.accepted < 5000, "{stats:?}");
}

/// A long, mildly stiff linear run — the shape of a vehicle run: a lightly
/// damped 1.5 Hz mode beside a fast state relaxing at 455 1/s onto a slow
/// forcing. Closed forms: `x = e^{−ζωt}(cos ω_d t + ζω/ω_d sin ω_d t)` and
/// `s = sin t + e^{−455 t}` (`s' = −455 (s − sin t) + cos t`, `s(0) = 1`).
struct MildlyStiff;

impl trackdyn_ode::OdeSystem for MildlyStiff {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&mut self, t: f64, y: &[f64], d: &mut [f64]) -> Result<(), String> {
        let (w, z) = (2.0 * std::f64::consts::PI * 1.5, 0.02);
        d[0] = y[1];
        d[1] = -w * w * y[0] - 2.0 * z * w * y[1];
        d[2] = -455.0 * (y[2] - t.sin()) + t.cos();
        Ok(())
    }
}

/// TR-BDF2 keeps the factorisations of the step sizes it returns to: on a
/// long run whose step size wanders, far fewer LU factorisations than
/// steps, and the error against the closed forms stays within the
/// documented TR-BDF2 global error (∝ rtol^(2/3)).
#[test]
fn trbdf2_reuses_factorisations_on_a_long_run() {
    let (w, z): (f64, f64) = (2.0 * std::f64::consts::PI * 1.5, 0.02);
    let wd = w * (1.0 - z * z).sqrt();
    let exact = |t: f64| {
        let e = (-z * w * t).exp();
        [
            e * ((wd * t).cos() + z * w / wd * (wd * t).sin()),
            t.sin() + (-455.0 * t).exp(),
        ]
    };
    let t_out = grid(0.0, 30.0, 3000);
    let err_at = |rtol: f64| {
        let (out, stats) = solve(
            Method::TrBdf2,
            &mut MildlyStiff,
            0.0,
            &[1.0, 0.0, 1.0],
            &t_out,
            &tol(rtol, rtol * 1e-3),
        )
        .unwrap();
        let e = out
            .iter()
            .map(|(t, y)| {
                let x = exact(*t);
                (y[0] - x[0]).abs().max((y[2] - x[1]).abs())
            })
            .fold(0.0, f64::max);
        (e, stats)
    };
    let (e6, s6) = err_at(1e-6);
    let (e8, s8) = err_at(1e-8);
    // the documented global error of TR-BDF2: ∝ rtol^(2/3), here over 45
    // periods of a lightly damped mode
    for (e, rtol) in [(e6, 1e-6f64), (e8, 1e-8)] {
        assert!(
            e < 20.0 * rtol.powf(2.0 / 3.0),
            "rtol {rtol:e}: error {e:e}"
        );
    }
    // second order: 100× tighter rtol → error about 100^(2/3) ≈ 22× smaller
    let ratio = e6 / e8;
    assert!((5.0..100.0).contains(&ratio), "error ratio {ratio}");
    // without the step-size levels a factorisation every 2–3 steps
    for s in [&s6, &s8] {
        assert!(
            s.lu_decompositions * 5 < s.accepted,
            "factorisations not reused: {s:?}"
        );
    }
}
