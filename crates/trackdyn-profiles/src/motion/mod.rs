//! Longitudinal motion laws `x_c(t)` of the vehicle along the path.
//!
//! A motion law gives the position `x` \[m\] of the vehicle reference point, its speed
//! `v = dx/dt` \[m/s\] and acceleration `a = d²x/dt²` \[m/s²\] at time `t` \[s\]. Contact
//! point `i` at offset `d_i` then sits at `x_c(t) + d_i` on the profile.
//!
//! * [`PolynomialMotion`]: `x = Σ a_k t^k` (constant speed, constant acceleration, ...).
//! * [`TabulatedSpeed`]: speed tabulated against time, linear between entries.

mod polynomial;
mod tabulated;

pub use polynomial::PolynomialMotion;
pub use tabulated::TabulatedSpeed;

/// Position, speed and acceleration at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MotionSample {
    /// Position along the path \[m\].
    pub x: f64,
    /// Speed `dx/dt` \[m/s\].
    pub v: f64,
    /// Acceleration `d²x/dt²` \[m/s²\].
    pub a: f64,
}

impl MotionSample {
    /// All fields NaN: what every motion law returns for a NaN time.
    pub const NAN: MotionSample = MotionSample {
        x: f64::NAN,
        v: f64::NAN,
        a: f64::NAN,
    };
}

/// A longitudinal motion law. `sample` must be cheap and allocation-free; a NaN time
/// yields NaN in every field.
pub trait Motion: Send + Sync + std::fmt::Debug {
    /// Position \[m\], speed \[m/s\] and acceleration \[m/s²\] at time `t` \[s\].
    fn sample(&self, t: f64) -> MotionSample;

    /// The coefficients `a_k` (m/s^k) when the law is the polynomial
    /// `x = Σ a_k t^k`, else `None`: closed-form (modal) solutions need the
    /// analytic form, not samples.
    fn polynomial_coefficients(&self) -> Option<&[f64]> {
        None
    }
}

impl<M: Motion + ?Sized> Motion for Box<M> {
    fn sample(&self, t: f64) -> MotionSample {
        (**self).sample(t)
    }
    fn polynomial_coefficients(&self) -> Option<&[f64]> {
        (**self).polynomial_coefficients()
    }
}

impl<M: Motion + ?Sized> Motion for std::sync::Arc<M> {
    fn sample(&self, t: f64) -> MotionSample {
        (**self).sample(t)
    }
    fn polynomial_coefficients(&self) -> Option<&[f64]> {
        (**self).polynomial_coefficients()
    }
}

impl<M: Motion + ?Sized> Motion for &M {
    fn sample(&self, t: f64) -> MotionSample {
        (**self).sample(t)
    }
    fn polynomial_coefficients(&self) -> Option<&[f64]> {
        (**self).polynomial_coefficients()
    }
}
