//! Level crossings, exceedance probabilities and extremes of Gaussian
//! response processes, stationary or not, from the first two moments of a
//! channel and of its time derivative (as [`crate::random::pem::pem_moments`] and
//! [`crate::random::montecarlo::Ensemble`] provide them).
//!
//! * **Up-crossing rate** (Rice, *Mathematical analysis of random noise*,
//!   Bell Syst. Tech. J. 23 (1944) 282–332 and 24 (1945) 46–156, part III
//!   on crossings; Cramér & Leadbetter, *Stationary and Related Stochastic
//!   Processes* (1967), ch. 10, whose formula holds at each time for
//!   non-stationary processes too):
//!   `ν⁺(b, t) = ∫₀^∞ ẏ p(b, ẏ; t) dẏ = p_y(b) E[ẏ⁺ | y = b]`.
//!   With `y ~ N(m, σ²)`, `ẏ ~ N(ṁ, σ̇²)` and correlation ρ, the conditional
//!   rate is Gaussian with mean `μ = ṁ + ρ σ̇ (b − m)/σ` and standard
//!   deviation `s = σ̇ √(1 − ρ²)`, and `E[max(V, 0)] = μ Φ(μ/s) + s φ(μ/s)`;
//!   for `ṁ = ρ = 0` this is Rice's `ν₀ exp(−(b − m)²/2σ²)`, `ν₀ = σ̇/(2πσ)`.
//! * **First passage, Poisson assumption** (Cramér & Leadbetter ch. 12: the
//!   up-crossings of a high level tend to a Poisson stream): the probability that
//!   `y ≤ b` (or `|y| ≤ b`) throughout `[t₀, t₁]` is `exp(−∫ν dt)`, with ν
//!   the up-crossing rate of `b` (plus the down-crossing rate of `−b`). It
//!   neglects the chance of starting above the level and the clumping of
//!   crossings of narrow-band processes, so it is conservative (too low) at
//!   moderate levels (Vanmarcke, J. Appl. Mech. 42 (1975) 215–220, treats
//!   the clumping; not implemented here).
//! * **Extremes**: the largest value over the run has the distribution
//!   `F(b) = exp(−N(b))`, `N` the expected number of crossings; its
//!   quantiles by bisection, its mean by quadrature of `1 − F`. For a
//!   stationary run Davenport's asymptotic peak factor (Proc. ICE 28 (1964)
//!   187–196, the large-ν₀T expansion of that distribution's mean and
//!   standard deviation): `k = √(2 ln ν₀T) + γ/√(2 ln ν₀T)` with Euler's γ,
//!   standard deviation `π/√6 /√(2 ln ν₀T)`.
//!
//! Units: levels, means and standard deviations are in the channel's unit,
//! rates of the channel in unit/s, times in s, crossing rates in 1/s.

use std::f64::consts::{PI, SQRT_2};

/// Errors of the crossing and extreme statistics (bad inputs; nothing here
/// panics).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExtremesError {
    /// An input was NaN or infinite.
    #[error("`{name}` must be finite, got {value}")]
    NonFinite {
        /// Which input.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// A standard deviation or variance was negative.
    #[error("`{name}` must be >= 0, got {value}")]
    Negative {
        /// Which input.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The correlation between the channel and its rate is outside [−1, 1]
    /// (beyond rounding).
    #[error("correlation of the channel with its rate must lie in [-1, 1], got {rho}")]
    CorrelationOutOfRange {
        /// The correlation coefficient.
        rho: f64,
    },
    /// The channel has no scatter at a time where its mean sits on the level:
    /// the crossing rate is a Dirac impulse, not a rate.
    #[error("zero standard deviation with the mean on the level {level} at t = {t} s")]
    DegenerateAtLevel {
        /// The level (channel unit).
        level: f64,
        /// Time (s), or NaN for a single state.
        t: f64,
    },
    /// Times and states of different lengths.
    #[error("{times} times but {states} states")]
    LengthMismatch {
        /// Number of times.
        times: usize,
        /// Number of states.
        states: usize,
    },
    /// A channel index beyond the channels held.
    #[error("no channel {index}: there are {channels}")]
    NoSuchChannel {
        /// The index asked for.
        index: usize,
        /// Number of channels.
        channels: usize,
    },
    /// Fewer samples than a method needs.
    #[error("needs at least {needed} samples, got {got}")]
    TooFewSamples {
        /// Needed.
        needed: usize,
        /// Given.
        got: usize,
    },
    /// Times are not strictly increasing.
    #[error("times must increase strictly: t[{index}] = {t1} s follows {t0} s")]
    TimesNotIncreasing {
        /// Index of the offending time.
        index: usize,
        /// The previous time (s).
        t0: f64,
        /// The offending time (s).
        t1: f64,
    },
    /// A probability outside (0, 1).
    #[error("probability must lie strictly between 0 and 1, got {p}")]
    ProbabilityOutOfRange {
        /// The probability.
        p: f64,
    },
    /// A symmetric barrier `|y| ≤ b` needs `b > 0`.
    #[error("a symmetric barrier |y| <= b needs b > 0, got {level}")]
    NonPositiveSymmetricLevel {
        /// The level.
        level: f64,
    },
    /// The run has too few expected crossings anywhere for the Poisson
    /// extreme-value distribution to reach the requested probability.
    #[error("the run expects at most {max_expected:.3e} crossings of any level above its mean, fewer than the {needed:.3e} needed")]
    TooFewCrossings {
        /// Largest expected number of crossings found.
        max_expected: f64,
        /// Number needed.
        needed: f64,
    },
    /// A duration or rate that must be positive.
    #[error("`{name}` must be > 0, got {value}")]
    NotPositive {
        /// Which input.
        name: &'static str,
        /// Its value.
        value: f64,
    },
}

/// Shorthand for results of this module.
pub type Result<T> = std::result::Result<T, ExtremesError>;

fn finite(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ExtremesError::NonFinite { name, value })
    }
}

fn non_negative(name: &'static str, value: f64) -> Result<f64> {
    finite(name, value)?;
    if value < 0.0 {
        return Err(ExtremesError::Negative { name, value });
    }
    Ok(value)
}

/// Standard normal density φ(x).
pub fn normal_pdf(x: f64) -> f64 {
    (-0.5 * x * x).exp() / (2.0 * PI).sqrt()
}

/// Standard normal distribution function Φ(x), accurate in both tails.
pub fn normal_cdf(x: f64) -> f64 {
    0.5 * libm::erfc(-x / SQRT_2)
}

/// `E[max(V, 0)]` for `V ~ N(mu, s²)`: `μ Φ(μ/s) + s φ(μ/s)`.
/// For `μ ≪ −s` the two terms nearly cancel, but `Φ` keeps its relative
/// precision through `erfc`, so only about `log10(μ²/s²)` digits are lost.
fn positive_part_mean(mu: f64, s: f64) -> f64 {
    if s == 0.0 {
        return mu.max(0.0);
    }
    let x = mu / s;
    (mu * normal_cdf(x) + s * normal_pdf(x)).max(0.0)
}

/// Gaussian description of a channel at one time: its mean and standard
/// deviation, those of its time derivative, and their correlation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaussianState {
    /// Mean `m` (channel unit).
    pub mean: f64,
    /// Mean rate `ṁ` (channel unit/s).
    pub mean_rate: f64,
    /// Standard deviation `σ` (channel unit).
    pub std: f64,
    /// Standard deviation of the rate `σ̇` (channel unit/s).
    pub rate_std: f64,
    /// Correlation coefficient ρ of the channel and its rate at the same
    /// time (dimensionless, in [−1, 1]); zero for stationary processes.
    pub correlation: f64,
}

impl GaussianState {
    /// Validated state: finite values, `std, rate_std ≥ 0`, `|ρ| ≤ 1`.
    pub fn new(
        mean: f64,
        mean_rate: f64,
        std: f64,
        rate_std: f64,
        correlation: f64,
    ) -> Result<Self> {
        finite("mean", mean)?;
        finite("mean_rate", mean_rate)?;
        non_negative("std", std)?;
        non_negative("rate_std", rate_std)?;
        finite("correlation", correlation)?;
        if correlation.abs() > 1.0 {
            return Err(ExtremesError::CorrelationOutOfRange { rho: correlation });
        }
        Ok(Self {
            mean,
            mean_rate,
            std,
            rate_std,
            correlation,
        })
    }

    /// A stationary state: zero mean rate, zero correlation.
    pub fn stationary(mean: f64, std: f64, rate_std: f64) -> Result<Self> {
        Self::new(mean, 0.0, std, rate_std, 0.0)
    }

    /// From moments: mean (unit), mean rate (unit/s), variance (unit²),
    /// rate variance (unit²/s²) and covariance `cov(y, ẏ)` (unit²/s).
    /// A correlation beyond ±1 by no more than 1e-9 (rounding in the
    /// estimates) is clipped; a zero variance gives ρ = 0.
    pub fn from_moments(
        mean: f64,
        mean_rate: f64,
        variance: f64,
        rate_variance: f64,
        covariance: f64,
    ) -> Result<Self> {
        non_negative("variance", variance)?;
        non_negative("rate_variance", rate_variance)?;
        finite("covariance", covariance)?;
        let (s, sd) = (variance.sqrt(), rate_variance.sqrt());
        let mut rho = if s * sd > 0.0 {
            covariance / (s * sd)
        } else {
            0.0
        };
        if !rho.is_finite() || rho.abs() > 1.0 + 1e-9 {
            return Err(ExtremesError::CorrelationOutOfRange { rho });
        }
        rho = rho.clamp(-1.0, 1.0);
        Self::new(mean, mean_rate, s, sd, rho)
    }

    /// The state of `−y` (mean and rate negated, correlation unchanged).
    pub fn negated(&self) -> Self {
        Self {
            mean: -self.mean,
            mean_rate: -self.mean_rate,
            ..*self
        }
    }

    /// Mean rate of up-crossings of `level` (1/s), Rice's formula in the
    /// conditional form given in the module documentation.
    pub fn upcrossing_rate(&self, level: f64) -> Result<f64> {
        finite("level", level)?;
        self.rate_at(level, f64::NAN)
    }

    /// Mean rate of down-crossings of `level` (1/s): the up-crossings of
    /// `−level` by `−y`.
    pub fn downcrossing_rate(&self, level: f64) -> Result<f64> {
        finite("level", level)?;
        self.negated().rate_at(-level, f64::NAN)
    }

    /// Rice's zero-mean-level rate `σ̇/(2πσ)` (1/s), ignoring ṁ and ρ;
    /// infinite when `σ = 0`.
    pub fn zero_upcrossing_rate(&self) -> f64 {
        self.rate_std / (2.0 * PI * self.std)
    }

    fn rate_at(&self, level: f64, t: f64) -> Result<f64> {
        if self.std == 0.0 {
            // a deterministic value sits off the level almost surely
            return if level == self.mean {
                Err(ExtremesError::DegenerateAtLevel { level, t })
            } else {
                Ok(0.0)
            };
        }
        let u = (level - self.mean) / self.std;
        let rho = self.correlation;
        let mu = self.mean_rate + rho * self.rate_std * u;
        let s = self.rate_std * ((1.0 - rho) * (1.0 + rho)).max(0.0).sqrt();
        Ok(normal_pdf(u) / self.std * positive_part_mean(mu, s))
    }
}

/// Rice's up-crossing rate of `level` by a stationary Gaussian process of
/// mean `mean`, standard deviation `std` and rate standard deviation
/// `rate_std`: `σ̇/(2πσ) exp(−(b − m)²/2σ²)` (1/s). Needs `std > 0`.
pub fn rice_rate(level: f64, mean: f64, std: f64, rate_std: f64) -> Result<f64> {
    finite("level", level)?;
    finite("mean", mean)?;
    non_negative("rate_std", rate_std)?;
    if !(std > 0.0) || !std.is_finite() {
        return Err(ExtremesError::NotPositive {
            name: "std",
            value: std,
        });
    }
    let u = (level - mean) / std;
    Ok(rate_std / (2.0 * PI * std) * (-0.5 * u * u).exp())
}

/// Which excursions count as exceeding the level `b`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Barrier {
    /// `y > b`: up-crossings of `b`.
    Upper,
    /// `|y| > b` (b > 0): up-crossings of `b` and down-crossings of `−b`.
    Symmetric,
}

impl Barrier {
    fn rate(self, s: &GaussianState, level: f64, t: f64) -> Result<f64> {
        match self {
            Barrier::Upper => s.rate_at(level, t),
            Barrier::Symmetric => Ok(s.rate_at(level, t)? + s.negated().rate_at(level, t)?),
        }
    }
}

/// Davenport's peak factor of a stationary Gaussian run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeakFactor {
    /// Mean of the largest value over the run, in standard deviations above
    /// the mean (dimensionless).
    pub mean: f64,
    /// Standard deviation of that factor (dimensionless).
    pub std: f64,
}

/// Davenport's peak factor for a run of `duration` (s) of a stationary
/// Gaussian process with mean up-crossing rate `zero_upcrossing_rate` (1/s,
/// Rice's ν₀): `√(2 ln ν₀T) + γ/√(2 ln ν₀T)`, standard deviation
/// `π/√6 /√(2 ln ν₀T)` (Davenport 1964). Asymptotic in ν₀T; needs `ν₀T > 1`;
/// its mean is about 1 % above the Poisson law's exact mean at ν₀T = 50 and
/// 0.4 % at 10³ (see the tests).
pub fn davenport_peak_factor(zero_upcrossing_rate: f64, duration: f64) -> Result<PeakFactor> {
    for (name, value) in [
        ("zero_upcrossing_rate", zero_upcrossing_rate),
        ("duration", duration),
    ] {
        finite(name, value)?;
        if !(value > 0.0) {
            return Err(ExtremesError::NotPositive { name, value });
        }
    }
    let nt = zero_upcrossing_rate * duration;
    if !(nt > 1.0) {
        return Err(ExtremesError::TooFewCrossings {
            max_expected: nt,
            needed: 1.0,
        });
    }
    const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;
    let a = (2.0 * nt.ln()).sqrt();
    Ok(PeakFactor {
        mean: a + EULER_GAMMA / a,
        std: PI / 6f64.sqrt() / a,
    })
}

/// The Gaussian description of a channel over a run, for crossing counts,
/// first-passage probabilities (Poisson assumption) and the distribution of
/// the run's extreme.
#[derive(Clone, Debug)]
pub struct ExtremeRun {
    time: Vec<f64>,
    states: Vec<GaussianState>,
    barrier: Barrier,
}

impl ExtremeRun {
    /// A run sampled at `time` (s, strictly increasing, at least two
    /// samples) with the channel's state at each time. Rates are integrated
    /// over the whole series by the trapezoidal rule: pass a sub-slice for
    /// `[t₀, t₁]`.
    pub fn new(time: Vec<f64>, states: Vec<GaussianState>, barrier: Barrier) -> Result<Self> {
        if time.len() != states.len() {
            return Err(ExtremesError::LengthMismatch {
                times: time.len(),
                states: states.len(),
            });
        }
        if time.len() < 2 {
            return Err(ExtremesError::TooFewSamples {
                needed: 2,
                got: time.len(),
            });
        }
        for (k, &t) in time.iter().enumerate() {
            finite("time", t)?;
            if k > 0 && !(t > time[k - 1]) {
                return Err(ExtremesError::TimesNotIncreasing {
                    index: k,
                    t0: time[k - 1],
                    t1: t,
                });
            }
        }
        for s in &states {
            // revalidate: the fields are public
            GaussianState::new(s.mean, s.mean_rate, s.std, s.rate_std, s.correlation)?;
        }
        Ok(Self {
            time,
            states,
            barrier,
        })
    }

    /// A stationary run of `duration` (s) in the state `state`.
    pub fn stationary(state: GaussianState, duration: f64, barrier: Barrier) -> Result<Self> {
        finite("duration", duration)?;
        if !(duration > 0.0) {
            return Err(ExtremesError::NotPositive {
                name: "duration",
                value: duration,
            });
        }
        Self::new(vec![0.0, duration], vec![state; 2], barrier)
    }

    /// From per-time moments, as `pem_moments` or the Monte Carlo ensemble
    /// give them: means (unit), mean rates (unit/s), variances (unit²), rate
    /// variances (unit²/s²), covariances `cov(y, ẏ)` (unit²/s).
    pub fn from_moments(
        time: Vec<f64>,
        mean: &[f64],
        mean_rate: &[f64],
        variance: &[f64],
        rate_variance: &[f64],
        covariance: &[f64],
        barrier: Barrier,
    ) -> Result<Self> {
        let n = time.len();
        for len in [
            mean.len(),
            mean_rate.len(),
            variance.len(),
            rate_variance.len(),
            covariance.len(),
        ] {
            if len != n {
                return Err(ExtremesError::LengthMismatch {
                    times: n,
                    states: len,
                });
            }
        }
        let states = (0..n)
            .map(|k| {
                GaussianState::from_moments(
                    mean[k],
                    mean_rate[k],
                    variance[k],
                    rate_variance[k],
                    covariance[k],
                )
            })
            .collect::<Result<Vec<_>>>()?;
        Self::new(time, states, barrier)
    }

    /// Duration of the run (s).
    pub fn duration(&self) -> f64 {
        self.time[self.time.len() - 1] - self.time[0]
    }

    /// Expected number of exceedances (up-crossings of `level`, plus
    /// down-crossings of `−level` for a symmetric barrier) over the run:
    /// `∫ ν dt` by the trapezoidal rule.
    pub fn expected_crossings(&self, level: f64) -> Result<f64> {
        finite("level", level)?;
        if self.barrier == Barrier::Symmetric && !(level > 0.0) {
            return Err(ExtremesError::NonPositiveSymmetricLevel { level });
        }
        let mut total = 0.0;
        let mut prev = self.barrier.rate(&self.states[0], level, self.time[0])?;
        for k in 1..self.time.len() {
            let r = self.barrier.rate(&self.states[k], level, self.time[k])?;
            total += 0.5 * (r + prev) * (self.time[k] - self.time[k - 1]);
            prev = r;
        }
        Ok(total)
    }

    /// Probability that the level is never exceeded over the run, Poisson
    /// assumption: `exp(−∫ν dt)`.
    pub fn non_exceedance_probability(&self, level: f64) -> Result<f64> {
        Ok((-self.expected_crossings(level)?).exp())
    }

    /// Largest mean (for `Upper`) or mean magnitude (`Symmetric`) and the
    /// largest standard deviation over the run, the scales of the search.
    fn scales(&self) -> (f64, f64) {
        let top = self
            .states
            .iter()
            .map(|s| match self.barrier {
                Barrier::Upper => s.mean,
                Barrier::Symmetric => s.mean.abs(),
            })
            .fold(f64::NEG_INFINITY, f64::max);
        let sigma = self.states.iter().map(|s| s.std).fold(0.0, f64::max);
        (top, sigma)
    }

    /// A level `lo` with `N(lo) ≥ target` and one `hi` with `N(hi) < target`,
    /// searched down from the largest mean and up from it in steps of the
    /// largest standard deviation.
    fn bracket(&self, target: f64) -> Result<(f64, f64)> {
        let (top, sigma) = self.scales();
        if !(sigma > 0.0) {
            return Err(ExtremesError::TooFewCrossings {
                max_expected: 0.0,
                needed: target,
            });
        }
        let floor = match self.barrier {
            Barrier::Upper => f64::NEG_INFINITY,
            Barrier::Symmetric => 1e-9 * sigma,
        };
        let mut lo = top.max(floor);
        let mut best = self.expected_crossings(lo)?;
        let mut n_lo = best;
        let mut steps = 0;
        while n_lo < target {
            steps += 1;
            let next = (lo - 0.25 * sigma).max(floor);
            if steps > 200 || next == lo {
                return Err(ExtremesError::TooFewCrossings {
                    max_expected: best,
                    needed: target,
                });
            }
            lo = next;
            n_lo = self.expected_crossings(lo)?;
            if n_lo < 0.5 * best {
                // past the bulk of the process: crossings only get rarer
                return Err(ExtremesError::TooFewCrossings {
                    max_expected: best,
                    needed: target,
                });
            }
            best = best.max(n_lo);
        }
        let mut hi = lo + sigma;
        let mut steps = 0;
        while self.expected_crossings(hi)? >= target {
            steps += 1;
            if steps > 100 {
                return Err(ExtremesError::TooFewCrossings {
                    max_expected: f64::INFINITY,
                    needed: target,
                });
            }
            hi += sigma * f64::from(steps);
        }
        Ok((lo, hi))
    }

    /// The level `b` with `N(b) = target` inside the bracket: the Illinois
    /// variant of regula falsi on `ln N(b) − ln target` (nearly quadratic in
    /// `b` for a Gaussian channel, so a few steps reach rounding; Dowell &
    /// Jarratt, BIT 11 (1971) 168–174), halving where a step would leave the
    /// bracket or `N` underflows; to rounding of the level's scale.
    fn level_for_crossings(&self, target: f64) -> Result<f64> {
        let (mut lo, mut hi) = self.bracket(target)?;
        let (_, sigma) = self.scales();
        let ln_target = target.ln();
        let g = |b: f64| -> Result<f64> { Ok(self.expected_crossings(b)?.ln() - ln_target) };
        // g(lo) ≥ 0 > g(hi) (−∞ where N underflows)
        let (mut g_lo, mut g_hi) = (g(lo)?, g(hi)?);
        let mut last_side = 0i8;
        for _ in 0..200 {
            let tol = 1e-14 * (lo.abs() + hi.abs() + sigma);
            if hi - lo < tol {
                break;
            }
            let mut x = if g_hi.is_finite() && g_lo.is_finite() && g_lo > g_hi {
                (lo * g_hi - hi * g_lo) / (g_hi - g_lo)
            } else {
                f64::NAN
            };
            if !(x > lo && x < hi) {
                x = 0.5 * (lo + hi);
            }
            let gx = g(x)?;
            if gx == 0.0 {
                return Ok(x);
            }
            if gx > 0.0 {
                // the other end stays twice in a row: halve its weight
                if last_side == 1 {
                    g_hi *= 0.5;
                }
                (lo, g_lo, last_side) = (x, gx, 1);
            } else {
                if last_side == -1 {
                    g_lo *= 0.5;
                }
                (hi, g_hi, last_side) = (x, gx, -1);
            }
        }
        Ok(0.5 * (lo + hi))
    }

    /// The level exceeded with probability `p` over the run (Poisson
    /// assumption): `N(b) = −ln(1 − p)` solved by bisection in the upper
    /// tail (levels above the largest mean, or below it as far as the
    /// crossing count keeps growing).
    pub fn level_with_exceedance(&self, p: f64) -> Result<f64> {
        finite("p", p)?;
        if !(p > 0.0 && p < 1.0) {
            return Err(ExtremesError::ProbabilityOutOfRange { p });
        }
        self.level_for_crossings(-(-p).ln_1p())
    }

    /// Median of the run's extreme: the level exceeded with probability ½.
    pub fn median_extreme(&self) -> Result<f64> {
        self.level_with_exceedance(0.5)
    }

    /// Mean of the run's extreme under `F(b) = exp(−N(b))`:
    /// `b₀ + ∫_{b₀}^∞ (1 − F) db` with `F(b₀) = 10⁻⁶` (the mass below `b₀`
    /// counted at `b₀`), by Gauss–Legendre quadrature (8 panels of 16
    /// nodes, [`gauss_legendre`]) up to `N = 10⁻¹²`: the integrand is smooth
    /// (analytic in `b`), so 128 evaluations of `N` reach rounding where
    /// composite Simpson needed thousands (see the tests). Needs runs with
    /// at least 13.8 expected crossings of some level.
    pub fn mean_extreme(&self) -> Result<f64> {
        let b0 = self.level_for_crossings(-(1e-6f64).ln())?;
        let b1 = self.level_for_crossings(1e-12)?;
        let (nodes, weights) = gauss_legendre::<16>();
        let panels = 8;
        let h = (b1 - b0) / panels as f64;
        let mut sum = 0.0;
        for p in 0..panels {
            let mid = b0 + h * (p as f64 + 0.5);
            for (x, w) in nodes.iter().zip(&weights) {
                // 1 − exp(−N) without cancellation for small N
                sum += w * -(-self.expected_crossings(mid + 0.5 * h * x)?).exp_m1();
            }
        }
        Ok(b0 + 0.5 * h * sum)
    }
}

/// Nodes and weights of the `N`-point Gauss–Legendre rule on `[−1, 1]`
/// (exact for polynomials of degree `2N − 1`): the roots of the Legendre
/// polynomial `P_N` by Newton's method from Tricomi's approximation
/// `cos(π(k − ¼)/(N + ½))`, the weights `2/((1 − x²) P_N'(x)²)` (Abramowitz
/// & Stegun 25.4.29; the three-term recurrence of `P_N`, A&S 22.7.10).
pub fn gauss_legendre<const N: usize>() -> ([f64; N], [f64; N]) {
    let (mut x, mut w) = ([0.0; N], [0.0; N]);
    let n = N as f64;
    for k in 0..N {
        let mut z = (PI * (k as f64 + 0.75) / (n + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            // P_N(z) and P_N'(z) by the recurrence
            let (mut p0, mut p1) = (1.0, z);
            for j in 2..=N {
                let j = j as f64;
                let p2 = ((2.0 * j - 1.0) * z * p1 - (j - 1.0) * p0) / j;
                p0 = p1;
                p1 = p2;
            }
            dp = n * (z * p1 - p0) / (z * z - 1.0);
            let dz = p1 / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        x[k] = z;
        w[k] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
    (x, w)
}

/// Second-order finite-difference weights on a (possibly non-uniform) time
/// grid: three-point central differences inside, one-sided three-point
/// formulas at the ends (e.g. Fornberg, Math. Comp. 51 (1988) 699–706, for
/// the weights on arbitrary grids); two points give the first-order slope.
/// Built once, applied without allocating.
#[derive(Clone, Debug)]
pub struct Differentiator {
    /// First index of the three-point stencil at each time.
    start: Vec<usize>,
    /// Stencil weights (1/s).
    weights: Vec<[f64; 3]>,
}

impl Differentiator {
    /// Weights for `time` (s, finite, strictly increasing, ≥ 2 samples).
    pub fn new(time: &[f64]) -> Result<Self> {
        let n = time.len();
        if n < 2 {
            return Err(ExtremesError::TooFewSamples { needed: 2, got: n });
        }
        for (k, &t) in time.iter().enumerate() {
            finite("time", t)?;
            if k > 0 && !(t > time[k - 1]) {
                return Err(ExtremesError::TimesNotIncreasing {
                    index: k,
                    t0: time[k - 1],
                    t1: t,
                });
            }
        }
        let mut start = Vec::with_capacity(n);
        let mut weights = Vec::with_capacity(n);
        if n == 2 {
            let w = 1.0 / (time[1] - time[0]);
            for _ in 0..2 {
                start.push(0);
                weights.push([-w, w, 0.0]);
            }
            return Ok(Self { start, weights });
        }
        for k in 0..n {
            let s = k.saturating_sub(1).min(n - 3);
            // Lagrange derivative weights of the stencil s, s+1, s+2 at t_k
            let x = [time[s], time[s + 1], time[s + 2]];
            let t = time[k];
            // derivative of the Lagrange basis l_j(t) = Π_{m≠j} (t − x_m)/(x_j − x_m)
            let w = [
                ((t - x[1]) + (t - x[2])) / ((x[0] - x[1]) * (x[0] - x[2])),
                ((t - x[0]) + (t - x[2])) / ((x[1] - x[0]) * (x[1] - x[2])),
                ((t - x[0]) + (t - x[1])) / ((x[2] - x[0]) * (x[2] - x[1])),
            ];
            start.push(s);
            weights.push(w);
        }
        Ok(Self { start, weights })
    }

    /// Number of samples the weights were built for.
    pub fn len(&self) -> usize {
        self.start.len()
    }

    /// Whether built for no samples (never: at least two are required).
    pub fn is_empty(&self) -> bool {
        self.start.is_empty()
    }

    /// Write the derivative of `values` (unit) into `out` (unit/s); both
    /// must have the grid's length.
    pub fn apply(&self, values: &[f64], out: &mut [f64]) -> Result<()> {
        let n = self.len();
        if values.len() != n || out.len() != n {
            return Err(ExtremesError::LengthMismatch {
                times: n,
                states: values.len().min(out.len()),
            });
        }
        for (k, o) in out.iter_mut().enumerate() {
            let s = self.start[k];
            let w = &self.weights[k];
            *o = w[0] * values[s]
                + w[1] * values[s + 1]
                + if w[2] != 0.0 {
                    w[2] * values[s + 2]
                } else {
                    0.0
                };
        }
        Ok(())
    }
}
