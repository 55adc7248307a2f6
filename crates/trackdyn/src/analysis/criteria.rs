//! A symmetric limit (the rough-runway acceleration criteria, a load
//! limit) against the statistics of a channel over a run: the expected
//! number of exceedances of `±L` and the probability of at least one, from
//! the non-stationary mean, variance and rate moments PEM and Monte Carlo
//! give (Rice's rate for a Gaussian process, Rice 1944 §3.3, with the
//! correlation of the channel with its rate; Poisson exceedances).
//!
//! The rates are those of [`crate::random::extremes`] with
//! [`Barrier::Symmetric`]: up-crossings of `+L` plus down-crossings of
//! `−L`, integrated over the run by the trapezoidal rule. For a stationary
//! channel the probability is the closed form of
//! [`crate::design::criteria::gaussian_exceedance_probability`].

use super::stats::Stats;
use super::AnalysisError;
use crate::random::extremes::{Barrier, Differentiator, ExtremeRun};

/// The moments of one channel over a run, from its first kept output on.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelMoments {
    /// Output times (s).
    pub time: Vec<f64>,
    /// Mean (channel unit).
    pub mean: Vec<f64>,
    /// Variance (unit²).
    pub var: Vec<f64>,
    /// Variance of the rate (unit²/s²).
    pub rate_var: Vec<f64>,
    /// Covariance of the channel with its rate (unit²/s).
    pub cov: Vec<f64>,
}

/// The moments of channel `c` from output index `first` on; an error where
/// the method has no rate moments (only PEM and Monte Carlo give them) or
/// the channel's variance is infinite (white noise fed through).
pub fn channel_moments(s: &Stats, c: usize, first: usize) -> Result<ChannelMoments, AnalysisError> {
    match s {
        Stats::MonteCarlo(m) => {
            let e = &m.ensemble;
            let nt = e.time.len();
            Ok(ChannelMoments {
                time: e.time[first..].to_vec(),
                mean: e.mean[c][first..].to_vec(),
                var: (first..nt).map(|t| e.variance(c, t)).collect(),
                rate_var: (first..nt).map(|t| e.rate_variance(c, t)).collect(),
                cov: (first..nt).map(|t| e.rate_covariance(c, t)).collect(),
            })
        }
        Stats::Linear(l, _) => {
            let name = &l.model.channels[c].name;
            let Some((rv, cv)) = &l.rates else {
                return Err(AnalysisError::invalid(format!(
                    "{name}: the {} method gives no rate moments for crossing rates; use --stats pem or montecarlo",
                    l.method.name()
                )));
            };
            if l.var[c].iter().any(|v| v.is_infinite()) {
                return Err(AnalysisError::invalid(format!(
                    "{name}: infinite variance (white roughness fed straight through), no crossing rate"
                )));
            }
            Ok(ChannelMoments {
                time: l.time[first..].to_vec(),
                mean: l.mean[c][first..].to_vec(),
                var: l.var[c][first..].to_vec(),
                rate_var: rv[c][first..].to_vec(),
                cov: cv[c][first..].to_vec(),
            })
        }
    }
}

/// A channel against `±limit` over a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LimitExceedance {
    /// The limit (channel unit, > 0).
    pub limit: f64,
    /// Largest standard deviation over the run divided by the limit.
    pub std_over_limit: f64,
    /// Largest `|mean|` over the run divided by the limit.
    pub mean_over_limit: f64,
    /// Expected number of exceedances (up-crossings of `+limit` and
    /// down-crossings of `−limit`).
    pub expected_exceedances: f64,
    /// Probability of at least one exceedance, `1 − e^(−expected)`.
    pub probability: f64,
}

/// `m` against `±limit` (channel unit, > 0).
pub fn limit_exceedance(m: &ChannelMoments, limit: f64) -> Result<LimitExceedance, AnalysisError> {
    if !(limit.is_finite() && limit > 0.0) {
        return Err(AnalysisError::invalid(format!(
            "criterion limit {limit}: expected a finite limit > 0"
        )));
    }
    let err = |e: crate::random::extremes::ExtremesError| AnalysisError::invalid(e.to_string());
    let diff = Differentiator::new(&m.time).map_err(err)?;
    let mut mean_rate = vec![0.0; m.mean.len()];
    diff.apply(&m.mean, &mut mean_rate).map_err(err)?;
    let run = ExtremeRun::from_moments(
        m.time.clone(),
        &m.mean,
        &mean_rate,
        &m.var,
        &m.rate_var,
        &m.cov,
        Barrier::Symmetric,
    )
    .map_err(err)?;
    let expected = run.expected_crossings(limit).map_err(err)?;
    let max = |v: &mut dyn Iterator<Item = f64>| v.fold(0.0, f64::max);
    Ok(LimitExceedance {
        limit,
        std_over_limit: max(&mut m.var.iter().map(|v| v.max(0.0).sqrt())) / limit,
        mean_over_limit: max(&mut m.mean.iter().map(|v| v.abs())) / limit,
        expected_exceedances: expected,
        probability: -(-expected).exp_m1(),
    })
}
