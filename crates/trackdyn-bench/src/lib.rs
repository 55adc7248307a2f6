//! Fixtures for the trackdyn benchmarks (`benches/engine.rs`, criterion).
//!
//! The benchmarks time the engine on the scenario files shipped in the
//! workspace's `examples/` directory, so that the figures in
//! `docs/benchmarks.md` refer to models anyone can inspect and run with the
//! command-line program. This crate only loads and builds those models
//! (and, in [`stiff`], prepares the stiff-solver comparison of
//! `benches/stiff.rs`); the timing and its statistics are criterion.rs's
//! (<https://github.com/bheisler/criterion.rs>).

#![warn(missing_docs)]

pub mod peers;
pub mod stiff;

use std::path::PathBuf;
use trackdyn::model::Model;
use trackdyn::scenario::{Loaded, ScenarioError};
use trackdyn::time_domain;
use trackdyn::ModelError;

/// The 20-coordinate bogie passenger coach on two uneven rails.
pub const BOGIE_20DOF: &str = "bogie_vehicle_20dof.toml";
/// The 2-coordinate quarter car on a harmonic road.
pub const QUARTER_CAR: &str = "quarter_car_harmonic.toml";

/// Why a fixture could not be prepared.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// The scenario file could not be read, parsed or built.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The model has no start state (static equilibrium failed) or cannot
    /// be integrated.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A scipy peer could not be prepared or run (`peers`).
    #[error("peer: {0}")]
    Peer(String),
}

/// The workspace's `examples/` directory.
pub fn examples_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

/// A loaded and built example: what every benchmark starts from.
#[derive(Debug)]
pub struct Fixture {
    /// The scenario, with overrides applied.
    pub loaded: Loaded,
    /// The assembled model.
    pub model: Model,
}

impl Fixture {
    /// Load `examples/NAME` with `--set`-style overrides (`key.path=value`,
    /// e.g. `simulation.t_end_s=0.5`) and build its model.
    pub fn load(name: &str, overrides: &[&str]) -> Result<Self, BenchError> {
        let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        let loaded = Loaded::from_file(&examples_dir().join(name), &overrides)?;
        let model = loaded.build()?;
        Ok(Self { loaded, model })
    }

    /// The start state `y = [q, q̇, s]` of the scenario's simulation (static
    /// equilibrium at `t_start_s` unless the scenario says otherwise; m, rad,
    /// m/s, rad/s).
    pub fn start_state(&self) -> Result<Vec<f64>, BenchError> {
        let (_, y) = time_domain::initial_state(&self.model, &self.loaded.scenario.simulation)?;
        Ok(y)
    }

    /// Run the scenario's simulation once, without progress reporting.
    pub fn run(&self) -> Result<time_domain::RunResult, BenchError> {
        Ok(time_domain::run(
            &self.model,
            &self.loaded.scenario.simulation,
            &mut |_| {},
        )?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixtures_load_with_overrides() {
        let f = Fixture::load(BOGIE_20DOF, &["simulation.t_end_s=0.5"]).expect("coach example");
        assert_eq!(f.model.n(), 20);
        assert_eq!(f.loaded.scenario.simulation.t_end_s, 0.5);
        assert_eq!(f.start_state().expect("start").len(), f.model.state_len());
        let q = Fixture::load(QUARTER_CAR, &["simulation.solver=\"exact\""]).expect("quarter car");
        assert_eq!(
            q.loaded.scenario.simulation.solver,
            trackdyn::scenario::schema::SolverKind::Exact
        );
    }
}
