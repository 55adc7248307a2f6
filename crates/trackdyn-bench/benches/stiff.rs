//! Stiff solvers on the aircraft take-off, side by side in one invocation:
//! our `dopri54` and `trbdf2` (`trackdyn_ode`) and diffsol's BDF and SDIRK
//! (TR-BDF2 and ESDIRK34 tableaus), every implicit one with the model's
//! analytic Jacobian (`trackdyn_bench::stiff`), all on the same right-hand
//! side, start state, output grid and tolerances (the scenario's
//! `simulation.rtol` and `simulation.atol`, and both divided by 1000 —
//! where the implicit methods reach `dopri54`'s accuracy —; `dopri54` also
//! with both times 10 and 100). The
//! engine's own runs (`time_domain::run` with `dopri54` and `trbdf2`, the
//! latter with finite-difference Jacobians, channels evaluated at every
//! output) are timed beside them.
//!
//! Cases: the take-off at 2.0 m/s² (preset `aircraft-takeoff-2.0`, Model 4,
//! 30 s, 6 001 outputs) and the quarter car
//! (`examples/quarter_car_harmonic.toml`, 5 s, 5 001 outputs).
//!
//! Before timing, each solver's work (steps, rejections, right-hand sides,
//! Jacobians, LU factorisations, Newton iterations) and its accuracy are
//! printed at the scenario's tolerances times 100, 10, 1, 0.1, 0.01 and 0.001:
//! the largest difference from our `dopri54` at rtol 1e-10, atol 1e-13
//! (computed once per case) at the output times, of the channels relative
//! to each channel's range, and of the state relative to each component's
//! range or atol/rtol, whichever is larger. `tests/diffsol_accuracy.rs`
//! checks the accuracy so that it can fail.
//!
//! Run: `RAYON_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 cargo bench -p trackdyn-bench --bench stiff`.

#[path = "common/diffsol_run.rs"]
mod diffsol_run;

use criterion::{criterion_group, criterion_main, Criterion};
use diffsol_run::{run_diffsol, DiffsolMethod};
use std::hint::black_box;
use std::time::{Duration, Instant};
use trackdyn::scenario::schema::{SimulationSpec, SolverKind};
use trackdyn::solvers::ode::Method;
use trackdyn_bench::stiff::{relative_error, StiffCase};

#[derive(Clone, Copy)]
enum Solver {
    Ours(Method),
    Diffsol(DiffsolMethod),
}

const SOLVERS: [Solver; 5] = [
    Solver::Ours(Method::DormandPrince54),
    Solver::Ours(Method::TrBdf2),
    Solver::Diffsol(DiffsolMethod::Bdf),
    Solver::Diffsol(DiffsolMethod::TrBdf2),
    Solver::Diffsol(DiffsolMethod::Esdirk34),
];

impl Solver {
    fn name(self) -> &'static str {
        match self {
            Solver::Ours(Method::DormandPrince54) => "trackdyn_dopri54",
            Solver::Ours(Method::TrBdf2) => "trackdyn_trbdf2",
            Solver::Diffsol(m) => m.name(),
        }
    }

    /// The states at the output times and a line of work counters.
    fn run(self, case: &StiffCase, rtol: f64, atol: f64) -> Result<(Vec<f64>, String), String> {
        match self {
            Solver::Ours(m) => {
                let (y, s) = case.run_ours(m, rtol, atol).map_err(|e| e.to_string())?;
                let work = format!(
                    "steps {} rejected {} rhs {} jacobians {} lu {} newton {}",
                    s.accepted,
                    s.rejected,
                    s.rhs_evals,
                    s.jacobian_evals,
                    s.lu_decompositions,
                    s.newton_iterations
                );
                Ok((y, work))
            }
            Solver::Diffsol(m) => {
                let r = run_diffsol(case, m, rtol, atol)?;
                let work = format!(
                    "steps {} rejected {} rhs {} jacobians {} lu {} newton {} (failed {})",
                    r.steps,
                    r.error_test_failures,
                    r.rhs_evals,
                    r.jacobian_evals,
                    r.lu_setups,
                    r.newton_iterations,
                    r.newton_failures
                );
                Ok((r.states, work))
            }
        }
    }
}

fn cases() -> Vec<(&'static str, StiffCase)> {
    vec![
        (
            "aircraft-takeoff-2.0",
            StiffCase::preset("aircraft-takeoff-2.0", &[]).expect("take-off"),
        ),
        (
            "quarter-car",
            StiffCase::example(trackdyn_bench::QUARTER_CAR, &[]).expect("quarter car"),
        ),
    ]
}

fn stiff(c: &mut Criterion) {
    for (name, case) in cases() {
        let t = Instant::now();
        let reference = case.reference().expect("reference");
        let ref_channels = case.channels(&reference).expect("channels");
        let nc = case.model.channels.len();
        eprintln!(
            "stiff {name}: dim {}, {} channels, {} outputs, rtol {:e}, atol {:e}; \
             reference in {:.2} s",
            case.dim(),
            nc,
            case.grid.len(),
            case.rtol,
            case.atol,
            t.elapsed().as_secs_f64()
        );
        let errors = |states: &[f64]| {
            let s = relative_error(states, &reference, case.dim(), case.atol / case.rtol)
                .expect("lengths");
            let ch = case.channels(states).expect("channels");
            let c = relative_error(&ch, &ref_channels, nc, f64::MIN_POSITIVE).expect("lengths");
            (s, c)
        };
        let mut ok = Vec::new();
        for scale in [100.0, 10.0, 1.0, 0.1, 0.01, 0.001] {
            let (rtol, atol) = (case.rtol * scale, case.atol * scale);
            for solver in SOLVERS {
                let t = Instant::now();
                match solver.run(&case, rtol, atol) {
                    Ok((y, work)) => {
                        let wall = t.elapsed().as_secs_f64() * 1e3;
                        let (es, ec) = errors(&y);
                        eprintln!(
                            "stiff {name} {} rtol {rtol:.0e}: {work}; channels {ec:.2e} \
                             states {es:.2e}; one run {wall:.1} ms",
                            solver.name()
                        );
                        ok.push((solver.name(), scale));
                    }
                    Err(e) => {
                        eprintln!(
                            "stiff {name} {} rtol {rtol:.0e}: failed: {e}",
                            solver.name()
                        )
                    }
                }
            }
        }
        let mut g = c.benchmark_group(format!("stiff_{name}"));
        g.sample_size(10).warm_up_time(Duration::from_millis(500));
        for scale in [100.0, 10.0, 1.0, 0.001] {
            let (rtol, atol) = (case.rtol * scale, case.atol * scale);
            for solver in SOLVERS {
                let timed = scale <= 1.0 || matches!(solver, Solver::Ours(Method::DormandPrince54));
                if !timed || !ok.contains(&(solver.name(), scale)) {
                    continue;
                }
                g.bench_function(format!("{}_rtol_{rtol:.0e}_1_thread", solver.name()), |b| {
                    b.iter(|| black_box(solver.run(&case, rtol, atol).expect("run")))
                });
            }
        }
        // the engine's runs as the CLI does them (channels at every output;
        // trbdf2 with finite-difference Jacobians)
        for (solver, kind) in [
            ("dopri54", SolverKind::Dopri54),
            ("trbdf2", SolverKind::Trbdf2),
        ] {
            let sim = SimulationSpec {
                solver: kind,
                ..case.loaded.scenario.simulation.clone()
            };
            g.bench_function(format!("trackdyn_run_{solver}_1_thread"), |b| {
                b.iter(|| {
                    black_box(
                        trackdyn::time_domain::run(&case.model, &sim, &mut |_| {}).expect("run"),
                    )
                })
            });
        }
        g.finish();
    }
}

criterion_group! {
    name = benches;
    // the plotters backend has no font on a bare machine and panics
    config = Criterion::default().without_plots();
    targets = stiff
}
criterion_main!(benches);
