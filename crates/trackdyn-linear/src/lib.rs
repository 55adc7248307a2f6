//! Matrix-level analysis of linear(ised) mechanical systems for trackdyn.
//!
//! The engine linearises a vehicle/track model into second-order matrices
//! `M q̈ + C q̇ + K q = F u` (n × n, SI units per coordinate) or a first-order
//! state-space model `x' = A x + B u`, `y = Cy x + Dy u`, and hands them to
//! this crate:
//!
//! * [`modes`]: undamped modes (`K φ = ω² M φ`), damped modes from the
//!   eigenvalues of `A`, complex eigenvectors, and the state-space form of a
//!   second-order system.
//! * [`frequency_response`]: transfer matrices `H(ω)` (parallel over ω),
//!   resolvent solves with ω-dependent right-hand sides and second-order
//!   dynamic-stiffness solves.
//! * [`discretisation`]: exact zero-/first-order-hold discretisation for
//!   fixed-step time simulation.
//! * [`periodic`]: multi-harmonic steady-state response.
//! * [`kernels`]: dense kernels — the BLAS-3 product [`kernels::gemm`] (faer)
//!   among them.
//!
//! Frequencies are angular (rad/s) unless a name ends in `_hz`. Every
//! function validates shapes and rejects NaN/inf input with a
//! [`LinearError`] instead of panicking.

#![warn(missing_docs)]

mod check;
pub mod discretisation;
mod error;
pub mod frequency_response;
pub mod kernels;
pub mod modes;
pub mod periodic;

pub use error::LinearError;

/// Complex scalar type used for frequency-domain quantities.
pub use num_complex::Complex;
