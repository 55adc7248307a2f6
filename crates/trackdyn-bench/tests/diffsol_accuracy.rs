//! The stiff-solver comparison's checks (`benches/stiff.rs`): the constant
//! analytic Jacobian against finite differences of the right-hand side,
//! and every solver's solution of the take-off against the tight `dopri54`
//! reference (rtol 1e-10, atol 1e-13).
//!
//! Errors are the largest differences at the output times, of the output
//! channels relative to each channel's range and of the state relative to
//! each component's range or atol/rtol, whichever is larger (below
//! atol/rtol the error test holds a component to atol, not to rtol of its
//! size).

#[path = "../benches/common/diffsol_run.rs"]
mod diffsol_run;

use diffsol_run::{run_diffsol, DiffsolMethod};
use trackdyn::solvers::ode::{Method, OdeSystem};
use trackdyn_bench::stiff::{relative_error, StiffCase};

fn takeoff() -> StiffCase {
    StiffCase::preset("aircraft-takeoff-2.0", &[]).expect("take-off")
}

/// Central differences of `f` in every component at a state along the run
/// (t = 15 s, the start state plus a perturbation) match the analytic
/// Jacobian: the model is affine in the state, so they agree to roundoff.
#[test]
fn analytic_jacobian_matches_finite_differences() {
    let case = takeoff();
    let mut sys = case.system().expect("system");
    let n = case.dim();
    let t = 15.0;
    let y: Vec<f64> = case
        .y0
        .iter()
        .enumerate()
        .map(|(i, v)| v + 1e-3 * ((i % 7) as f64 - 3.0))
        .collect();
    let mut jac = nalgebra::DMatrix::zeros(n, n);
    sys.jacobian(t, &y, &mut jac)
        .expect("analytic")
        .expect("ok");
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    let mut worst: f64 = 0.0;
    let scale = jac.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for j in 0..n {
        let h = 1e-4 * y[j].abs().max(1e-2);
        let (mut yp, mut ym) = (y.clone(), y.clone());
        yp[j] += h;
        ym[j] -= h;
        sys.rhs(t, &yp, &mut fp).expect("rhs");
        sys.rhs(t, &ym, &mut fm).expect("rhs");
        for i in 0..n {
            let fd = (fp[i] - fm[i]) / (2.0 * h);
            worst = worst.max((fd - jac[(i, j)]).abs());
        }
    }
    assert!(
        worst <= 1e-6 * scale,
        "largest difference {worst:e} of {scale:e}"
    );
}

/// The error of a solution: (states, channels).
fn errors(case: &StiffCase, reference: &[f64], ref_channels: &[f64], y: &[f64]) -> (f64, f64) {
    let nc = case.model.channels.len();
    let e_state = relative_error(y, reference, case.dim(), case.atol / case.rtol).expect("lengths");
    let ch = case.channels(y).expect("channels");
    let e_channels = relative_error(&ch, ref_channels, nc, f64::MIN_POSITIVE).expect("lengths");
    (e_state, e_channels)
}

/// `dopri54` at the scenario's tolerances (rtol 1e-7, atol 1e-9) is within
/// 100 × rtol of the reference: its global error is of the order of rtol
/// (Hairer, Nørsett & Wanner I, Sec. II.4; `trackdyn_ode`'s docs).
#[test]
fn dopri54_within_100_rtol() {
    let case = takeoff();
    let reference = case.reference().expect("reference");
    let ref_channels = case.channels(&reference).expect("channels");
    let limit = 100.0 * case.rtol;
    let (y, _) = case
        .run_ours(Method::DormandPrince54, case.rtol, case.atol)
        .expect("dopri54");
    let (es, ec) = errors(&case, &reference, &ref_channels, &y);
    assert!(
        es <= limit && ec <= limit,
        "states {es:e}, channels {ec:e} > {limit:e}"
    );
}

/// diffsol's BDF, TR-BDF2 and ESDIRK34 and our TR-BDF2 converge to the
/// reference: within 1e4 × rtol at the scenario's tolerances, and at least
/// ten times closer at tolerances 1000 times tighter. The error test bounds
/// only the local error; these methods propagate the solution whose error
/// they estimate, so the global error of a 30 s run exceeds rtol by orders
/// of magnitude (`trackdyn_ode`'s docs; measured 0.6–1.2e-4 of the channels'
/// ranges at rtol 1e-7, `benches/stiff.rs`). A wrong right-hand side,
/// dense output or output loop misses both bounds by far.
#[test]
fn implicit_solvers_converge_to_the_reference() {
    let case = takeoff();
    let reference = case.reference().expect("reference");
    let ref_channels = case.channels(&reference).expect("channels");
    let limit = 1e4 * case.rtol;
    for scale in [1.0, 1e-3] {
        let (rtol, atol) = (case.rtol * scale, case.atol * scale);
        let (y, _) = case.run_ours(Method::TrBdf2, rtol, atol).expect("trbdf2");
        let mut runs = vec![("trackdyn_trbdf2", y)];
        for m in DiffsolMethod::ALL {
            let r = run_diffsol(&case, m, rtol, atol).expect("diffsol");
            eprintln!(
                "{} rtol {rtol:e}: steps {} (rejected {}), lu {}, newton {} (failed {})",
                m.name(),
                r.steps,
                r.error_test_failures,
                r.lu_setups,
                r.newton_iterations,
                r.newton_failures
            );
            // every step solves at least once, and the matrix is factorised
            assert!(r.steps > 0 && r.lu_setups > 0 && r.newton_iterations >= r.steps);
            runs.push((m.name(), r.states));
        }
        for (name, y) in runs {
            let (es, ec) = errors(&case, &reference, &ref_channels, &y);
            let bound = limit * if scale < 1.0 { 0.1 } else { 1.0 };
            eprintln!("{name} rtol {rtol:e}: states {es:.2e}, channels {ec:.2e}");
            assert!(
                es <= bound && ec <= bound,
                "{name} at rtol {rtol:e}: states {es:e}, channels {ec:e} > {bound:e}"
            );
        }
    }
}
