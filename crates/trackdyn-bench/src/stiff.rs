//! Fixtures of the stiff-solver comparison (`benches/stiff.rs`): a
//! linear time-invariant model as an ODE system with its analytic
//! Jacobian, our integrators run on it, a tight reference and the accuracy
//! measure every solver is judged by.
//!
//! For a model that is linear time-invariant over its output grid
//! ([`trackdyn::linear::time_invariance`]) the right-hand side
//! `f(t, y) = A y + g(t)` is affine in the state, so its Jacobian is the
//! state matrix `A` of the linearisation about the start state
//! ([`trackdyn::linear::linearise`]; the model's element laws' own
//! derivatives through the port maps) at every `(t, y)`: the analytic
//! Jacobian is exact and constant. [`LtiSystem`] hands it to the implicit
//! methods through [`OdeSystem::jacobian`], so that no solver spends
//! right-hand sides on finite differences.

use crate::BenchError;
use nalgebra::DMatrix;
use std::path::Path;
use trackdyn::model::Model;
use trackdyn::scenario::Loaded;
use trackdyn::solvers::ode::{self, OdeSystem};
use trackdyn::time_domain::{self, Dynamics};
use trackdyn::ModelError;

/// Tolerances of the reference solution: `dopri54` at rtol 1e-10,
/// atol 1e-13 (in the state components' own SI units).
pub const REFERENCE_TOLERANCES: (f64, f64) = (1e-10, 1e-13);

/// A scenario prepared for the comparison: the built model, its start
/// state, output grid, tolerances and constant Jacobian.
#[derive(Debug)]
pub struct StiffCase {
    /// The scenario as loaded (overrides applied).
    pub loaded: Loaded,
    /// The assembled model.
    pub model: Model,
    /// The start state `y = [q, q̇, s]` (m, rad, m/s, rad/s, internal states).
    pub y0: Vec<f64>,
    /// Output times, s (the scenario's grid).
    pub grid: Vec<f64>,
    /// Start time, s.
    pub t0: f64,
    /// The scenario's `simulation.rtol`.
    pub rtol: f64,
    /// The scenario's `simulation.atol` (state units).
    pub atol: f64,
    /// `∂f/∂y`, the state matrix of the linearisation about the start
    /// state (column-major, `dim × dim`, 1/s and its products with the
    /// state units' ratios).
    pub jacobian: DMatrix<f64>,
}

impl StiffCase {
    /// Prepare a loaded scenario; fails with [`ModelError::Unsupported`]
    /// when the model is not linear time-invariant over its grid (its
    /// Jacobian would not be constant).
    pub fn new(loaded: Loaded) -> Result<Self, BenchError> {
        let model = loaded.build()?;
        let sim = &loaded.scenario.simulation;
        let grid = time_domain::output_grid(sim);
        trackdyn::linear::time_invariance(&model, &grid).map_err(|why| {
            ModelError::Unsupported {
                method: "stiff-solver comparison",
                reason: format!("the model is not linear time-invariant ({why})"),
            }
        })?;
        let (eq, y0) = time_domain::initial_state(&model, sim)?;
        let lin = trackdyn::linear::linearise(&model, &eq)?;
        Ok(Self {
            t0: sim.t_start_s,
            rtol: sim.rtol,
            atol: sim.atol,
            jacobian: lin.a,
            y0,
            grid,
            model,
            loaded,
        })
    }

    /// A built-in preset (e.g. `aircraft-takeoff-2.0`) with `--set`-style
    /// overrides.
    pub fn preset(name: &str, overrides: &[&str]) -> Result<Self, BenchError> {
        let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        Self::new(Loaded::built_in(name, &o)?)
    }

    /// `examples/NAME` with `--set`-style overrides.
    pub fn example(name: &str, overrides: &[&str]) -> Result<Self, BenchError> {
        let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        Self::new(Loaded::from_file(
            &crate::examples_dir().join(Path::new(name)),
            &o,
        )?)
    }

    /// Number of state components.
    pub fn dim(&self) -> usize {
        self.y0.len()
    }

    /// The model as an ODE system with the analytic Jacobian.
    pub fn system(&self) -> Result<LtiSystem<'_>, BenchError> {
        Ok(LtiSystem {
            dynamics: Dynamics::new(&self.model)?,
            jacobian: &self.jacobian,
        })
    }

    /// Integrate with one of our methods at `(rtol, atol)`; the states at
    /// the output times, row after row (`grid.len() × dim`), and the work.
    pub fn run_ours(
        &self,
        method: ode::Method,
        rtol: f64,
        atol: f64,
    ) -> Result<(Vec<f64>, ode::Stats), BenchError> {
        let mut sys = self.system()?;
        let opts = ode::Options {
            rtol,
            atol,
            max_steps: self.loaded.scenario.simulation.max_steps,
            ..Default::default()
        };
        let mut states = Vec::with_capacity(self.grid.len() * self.dim());
        let stats = ode::integrate(
            method,
            &mut sys,
            self.t0,
            &self.y0,
            &self.grid,
            &opts,
            |_, y| {
                states.extend_from_slice(y);
                Ok(())
            },
        )
        .map_err(ModelError::from)?;
        Ok((states, stats))
    }

    /// The model's output channels (unweighted, as evaluated during a run)
    /// at the output times from the states there (`grid.len() × dim`, row
    /// after row): `grid.len() × channels`, row after row.
    pub fn channels(&self, states: &[f64]) -> Result<Vec<f64>, BenchError> {
        let n = self.dim();
        let nc = self.model.channels.len();
        let mut dynamics = Dynamics::new(&self.model)?;
        let mut scratch = vec![0.0; n];
        let mut row = vec![0.0; nc];
        let mut out = Vec::with_capacity(self.grid.len() * nc);
        for (t, y) in self.grid.iter().zip(states.chunks_exact(n)) {
            dynamics
                .channels(*t, y, &mut scratch, &mut row)
                .map_err(|reason| ModelError::Unsupported {
                    method: "channels",
                    reason,
                })?;
            out.extend_from_slice(&row);
        }
        Ok(out)
    }

    /// The reference: `dopri54` at [`REFERENCE_TOLERANCES`].
    pub fn reference(&self) -> Result<Vec<f64>, BenchError> {
        let (rtol, atol) = REFERENCE_TOLERANCES;
        Ok(self.run_ours(ode::Method::DormandPrince54, rtol, atol)?.0)
    }
}

/// The model's right-hand side ([`Dynamics`]) with its constant analytic
/// Jacobian.
pub struct LtiSystem<'a> {
    /// The right-hand side (buffers for allocation-free evaluation).
    pub dynamics: Dynamics<'a>,
    /// `∂f/∂y` ([`StiffCase::jacobian`]).
    pub jacobian: &'a DMatrix<f64>,
}

impl OdeSystem for LtiSystem<'_> {
    fn dim(&self) -> usize {
        self.jacobian.nrows()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), String> {
        self.dynamics.eval(t, y, dydt)
    }
    fn jacobian(
        &mut self,
        _t: f64,
        _y: &[f64],
        jac: &mut DMatrix<f64>,
    ) -> Option<Result<(), String>> {
        jac.copy_from(self.jacobian);
        Some(Ok(()))
    }
}

/// Per state component `i`: its range over the reference,
/// `max_k r_ki − min_k r_ki`, and the largest difference
/// `max_k |y_ki − r_ki|` (both in the component's unit; NaN if `states`
/// has a NaN there), for `states` and `reference` of `points × dim`, row
/// after row. `None` when the lengths differ.
pub fn component_errors(states: &[f64], reference: &[f64], dim: usize) -> Option<Vec<(f64, f64)>> {
    if states.len() != reference.len() || dim == 0 || !reference.len().is_multiple_of(dim) {
        return None;
    }
    Some(
        (0..dim)
            .map(|i| {
                let column = reference.iter().skip(i).step_by(dim);
                let (lo, hi) = column.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &r| {
                    (lo.min(r), hi.max(r))
                });
                let diff = states
                    .iter()
                    .skip(i)
                    .step_by(dim)
                    .zip(reference.iter().skip(i).step_by(dim))
                    .map(|(y, r)| (y - r).abs())
                    // NaN must not pass as accurate (f64::max drops it)
                    .fold(0.0, |m: f64, d| {
                        if d.is_nan() || m.is_nan() {
                            f64::NAN
                        } else {
                            m.max(d)
                        }
                    });
                (hi - lo, diff)
            })
            .collect(),
    )
}

/// The largest difference between `states` and `reference` relative to
/// each component's range ([`component_errors`]),
/// `max_i max_k |y_ki − r_ki| / max(range_i, floor)`: components whose range
/// is below `floor` (state units) are measured against `floor`, so that a
/// component at rest does not divide by zero. NaN if a solution has a NaN;
/// `None` when the lengths differ.
pub fn relative_error(states: &[f64], reference: &[f64], dim: usize, floor: f64) -> Option<f64> {
    let per = component_errors(states, reference, dim)?;
    Some(per.iter().fold(0.0, |worst: f64, &(range, diff)| {
        let e = diff / range.max(floor);
        if e.is_nan() || worst.is_nan() {
            f64::NAN
        } else {
            worst.max(e)
        }
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_error_per_component_range() {
        // two components: ranges 2 and 0 (floor 0.5)
        let r = [0.0, 1.0, 2.0, 1.0];
        let y = [0.1, 1.0, 2.0, 1.25];
        let e = relative_error(&y, &r, 2, 0.5).unwrap();
        assert!((e - 0.5).abs() < 1e-15, "{e}");
        assert!(relative_error(&y, &r[..3], 2, 0.5).is_none());
        let nan = [f64::NAN, 1.0, 2.0, 1.0];
        assert!(relative_error(&nan, &r, 2, 0.5).unwrap().is_nan());
    }
}
