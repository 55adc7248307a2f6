//! Polynomial motion law `x(t) = Σ_k a_k t^k`, evaluated with its derivatives by the
//! derivative-carrying Horner scheme (Press et al., *Numerical Recipes*, 3rd ed.,
//! 2007, §5.1).

use super::{Motion, MotionSample};
use crate::errors::{check_all_finite, check_finite, ProfileError, Result};

/// `x(t) = Σ_k a_k t^k` with `a_k` in m/s^k, any order.
#[derive(Clone, Debug, PartialEq)]
pub struct PolynomialMotion {
    coeffs: Vec<f64>,
}

impl PolynomialMotion {
    /// Coefficients in increasing power order (`coeffs[k]` multiplies `t^k`, unit
    /// m/s^k); at least one, all finite.
    pub fn new(coeffs: Vec<f64>) -> Result<Self> {
        if coeffs.is_empty() {
            return Err(ProfileError::TooFewPoints {
                what: "motion coefficients",
                got: 0,
                min: 1,
            });
        }
        check_all_finite("motion coefficients", &coeffs)?;
        Ok(PolynomialMotion { coeffs })
    }

    /// `x = x0 + v t`: start at `x0` \[m\], constant speed `v` \[m/s\].
    pub fn constant_speed(x0: f64, v: f64) -> Result<Self> {
        check_finite("x0", x0)?;
        check_finite("v", v)?;
        Self::new(vec![x0, v])
    }

    /// `x = x0 + v0 t + a t²/2`: start at `x0` \[m\] with speed `v0` \[m/s\], constant
    /// acceleration `a` \[m/s²\] (negative for braking; the law does not stop at v = 0).
    pub fn constant_acceleration(x0: f64, v0: f64, a: f64) -> Result<Self> {
        check_finite("x0", x0)?;
        check_finite("v0", v0)?;
        check_finite("a", a)?;
        Self::new(vec![x0, v0, 0.5 * a])
    }

    /// Coefficients in increasing power order.
    pub fn coeffs(&self) -> &[f64] {
        &self.coeffs
    }
}

impl Motion for PolynomialMotion {
    fn sample(&self, t: f64) -> MotionSample {
        let (x, v, a) = crate::poly::horner2(&self.coeffs, t);
        MotionSample { x, v, a }
    }
    fn polynomial_coefficients(&self) -> Option<&[f64]> {
        Some(&self.coeffs)
    }
}
