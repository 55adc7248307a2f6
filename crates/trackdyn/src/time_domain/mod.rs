//! Time histories: the model as a first-order system for the integrators,
//! the output evaluation, and the run driver for every solver kind.
//!
//! - `system`: the ODE system `y' = f(t, y)` and the channel evaluation
//!   ([`Dynamics`]);
//! - `start`: the output grid and the starting state ([`output_grid`],
//!   [`initial_state`]);
//! - `result`: what a run returns ([`RunResult`], [`SolverStats`]);
//! - `run`: the driver for `dopri54`, `trbdf2`, `exact`, `periodic` and
//!   `modal` ([`run()`]), and the automatic choice between them
//!   ([`choose_solver`]).
//!
//! The items are used from here, `trackdyn::time_domain::…`; the files only
//! divide the code.

pub(crate) mod result;
pub(crate) mod run;
pub(crate) mod start;
pub(crate) mod system;

pub use self::result::{RunResult, SolverStats};
pub use self::run::{choose_solver, constant_speed, run, SolverChoice};
pub use self::start::{initial_state, output_grid};
pub use self::system::Dynamics;
pub use crate::model::inputs_at;
