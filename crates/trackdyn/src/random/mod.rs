//! Random response: the statistics of the response to the paths' random
//! roughness, one module per method.
//!
//! - [`spectral`]: the stationary response at constant speed (response
//!   PSDs, variances, spectral moments);
//! - [`pem`]: the pseudo-excitation method, non-stationary variances of
//!   linear models, time-invariant or time-varying;
//! - [`lyapunov`]: covariance propagation of the model augmented with
//!   shaping filters;
//! - [`modal`]: the seed's analytic modal solution, the mean response in
//!   closed form and the constant-speed modal variance;
//! - [`montecarlo`]: ensembles over seeded realisations;
//! - [`nufft`]: sums of exponentials at equally spaced times (the modal
//!   variance's transient Fourier integrals);
//! - [`extremes`]: level crossings, exceedance probabilities, extremes and
//!   peak factors from the moments the other methods give.
//!
//! The frequency-domain methods share the grouping of the rough paths and
//! their integration band (`roughness`).

pub mod extremes;
pub mod lyapunov;
pub mod modal;
pub mod montecarlo;
pub mod nufft;
pub mod pem;
pub mod roughness;
pub mod spectral;
