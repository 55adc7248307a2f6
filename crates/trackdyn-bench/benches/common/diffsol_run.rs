//! diffsol's stiff solvers (BDF; SDIRK with the TR-BDF2 and ESDIRK34
//! tableaus) on a [`StiffCase`], with the model's analytic Jacobian.
//!
//! Shared by `benches/stiff.rs` and `tests/diffsol_accuracy.rs` (diffsol is
//! a dev-dependency only, so this file is included by path, not part of the
//! library). diffsol: <https://github.com/martinjrobins/diffsol>; its
//! variable-order BDF, and SDIRK with the TR-BDF2 tableau (Bank et al.,
//! IEEE Trans. CAD 4 (1985) 436–451) and the third-order ESDIRK34 tableau
//! (Jørgensen, Kristensen & Thomsen, arXiv:1803.01613, 2018).

use diffsol::{
    NalgebraContext, NalgebraLU, NalgebraMat, NalgebraVec, OdeBuilder, OdeEquations,
    OdeSolverMethod, OdeSolverStopReason, Vector, VectorCommon,
};
use std::cell::{Cell, RefCell};
use trackdyn_bench::stiff::StiffCase;

type M = NalgebraMat<f64>;
type Ls = NalgebraLU<f64>;

/// Which diffsol method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DiffsolMethod {
    /// Variable-order BDF (orders 1–5).
    Bdf,
    /// SDIRK with the TR-BDF2 tableau (order 2).
    TrBdf2,
    /// SDIRK with the ESDIRK34 tableau (order 3).
    Esdirk34,
}

impl DiffsolMethod {
    /// All three, in table order (the test runs them all).
    #[allow(dead_code)]
    pub const ALL: [DiffsolMethod; 3] = [
        DiffsolMethod::Bdf,
        DiffsolMethod::TrBdf2,
        DiffsolMethod::Esdirk34,
    ];

    /// The name used in the bench ids and the docs.
    pub fn name(self) -> &'static str {
        match self {
            DiffsolMethod::Bdf => "diffsol_bdf",
            DiffsolMethod::TrBdf2 => "diffsol_tr_bdf2",
            DiffsolMethod::Esdirk34 => "diffsol_esdirk34",
        }
    }
}

/// One diffsol run: the states at the output times (`grid × dim`, row after
/// row) and its work.
#[derive(Clone, Debug, Default)]
pub struct DiffsolRun {
    /// States at the output times.
    pub states: Vec<f64>,
    /// Accepted steps.
    pub steps: usize,
    /// Steps rejected by the error test.
    pub error_test_failures: usize,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Jacobian matrices formed (each from `dim` Jacobian-vector products
    /// with the analytic Jacobian).
    pub jacobian_evals: u64,
    /// Jacobian/LU setups (CVODE's `nsetups`).
    pub lu_setups: usize,
    /// Newton iterations.
    pub newton_iterations: usize,
    /// Newton convergence failures.
    pub newton_failures: usize,
}

/// Integrate `case` with diffsol's `method` at `(rtol, atol)` over the
/// case's output grid, reading the outputs from the solver's dense output
/// between steps (the stop time is the grid's end, as ours).
pub fn run_diffsol(
    case: &StiffCase,
    method: DiffsolMethod,
    rtol: f64,
    atol: f64,
) -> Result<DiffsolRun, String> {
    let n = case.dim();
    let dynamics = RefCell::new(case.system().map_err(|e| e.to_string())?.dynamics);
    let failure: RefCell<Option<String>> = RefCell::new(None);
    let rhs_calls = Cell::new(0u64);
    let jac_muls = Cell::new(0u64);
    let a = &case.jacobian;
    let y0 = case.y0.clone();
    let rhs = |x: &[f64], _p: &[f64], t: f64, y: &mut [f64]| {
        rhs_calls.set(rhs_calls.get() + 1);
        if let Err(e) = dynamics.borrow_mut().eval(t, x, y) {
            failure.borrow_mut().get_or_insert(e);
            y.fill(f64::NAN);
        }
    };
    // J v with the constant analytic Jacobian, column by column
    let jac = |_x: &[f64], _p: &[f64], _t: f64, v: &[f64], y: &mut [f64]| {
        jac_muls.set(jac_muls.get() + 1);
        y.fill(0.0);
        for (j, &vj) in v.iter().enumerate() {
            if vj != 0.0 {
                for (yi, aij) in y.iter_mut().zip(a.column(j).iter()) {
                    *yi += aij * vj;
                }
            }
        }
    };
    let mut problem = OdeBuilder::<M>::new()
        .t0(case.t0)
        .rtol(rtol)
        .atol([atol])
        .rhs_implicit(rhs, jac)
        .init(
            move |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(&y0),
            n,
        )
        .build()
        .map_err(|e| e.to_string())?;
    problem.ode_options.max_number_timesteps = case.loaded.scenario.simulation.max_steps as usize;
    let out = match method {
        DiffsolMethod::Bdf => drive(problem.bdf::<Ls>().map_err(|e| e.to_string())?, case),
        DiffsolMethod::TrBdf2 => drive(problem.tr_bdf2::<Ls>().map_err(|e| e.to_string())?, case),
        DiffsolMethod::Esdirk34 => {
            drive(problem.esdirk34::<Ls>().map_err(|e| e.to_string())?, case)
        }
    };
    if let Some(e) = failure.borrow_mut().take() {
        return Err(format!("right-hand side failed: {e}"));
    }
    let mut run = out?;
    run.rhs_evals = rhs_calls.get();
    // the matrices are formed from n products each; any others are counted too
    run.jacobian_evals = jac_muls.get().div_ceil(n as u64);
    Ok(run)
}

/// The output loop (as `trackdyn_ode::integrate`'s): serve every output
/// time the last step passed, then step.
fn drive<'a, Eqn, S>(mut s: S, case: &StiffCase) -> Result<DiffsolRun, String>
where
    Eqn: OdeEquations<T = f64, V = NalgebraVec<f64>, C = NalgebraContext> + 'a,
    S: OdeSolverMethod<'a, Eqn>,
{
    let n = case.dim();
    let grid = &case.grid;
    let mut states = Vec::with_capacity(grid.len() * n);
    let Some(&t_end) = grid.last() else {
        return Ok(DiffsolRun::default());
    };
    let mut k = 0;
    // output times at the start are the start state
    while k < grid.len() && grid[k] <= case.t0 {
        states.extend_from_slice(&case.y0);
        k += 1;
    }
    if k < grid.len() {
        s.set_stop_time(t_end).map_err(|e| e.to_string())?;
    }
    let mut buf = NalgebraVec::<f64>::zeros(n, *s.problem().context());
    while k < grid.len() {
        let reason = s
            .step()
            .map_err(|e| format!("at t = {} s: {e}", s.state().t))?;
        let t = s.state().t;
        while k < grid.len()
            && (grid[k] <= t || matches!(reason, OdeSolverStopReason::TstopReached))
        {
            if matches!(reason, OdeSolverStopReason::TstopReached) && grid[k] >= t {
                states.extend_from_slice(s.state().y.inner().as_slice());
            } else {
                s.interpolate_inplace(grid[k], &mut buf)
                    .map_err(|e| e.to_string())?;
                states.extend_from_slice(buf.inner().as_slice());
            }
            k += 1;
        }
    }
    let st = s.get_statistics();
    Ok(DiffsolRun {
        states,
        steps: st.number_of_steps,
        error_test_failures: st.number_of_error_test_failures,
        lu_setups: st.number_of_linear_solver_setups,
        newton_iterations: st.number_of_nonlinear_solver_iterations,
        newton_failures: st.number_of_nonlinear_solver_fails,
        ..Default::default()
    })
}
