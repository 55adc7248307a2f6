//! Expected and median largest and smallest values over a run of a
//! Gaussian channel from its mean, variance and rate moments: Rice's
//! non-stationary up-crossing rate with Poisson exceedances
//! ([`crate::random::extremes`]).

use crate::random::extremes::{Barrier, Differentiator, ExtremeRun};

/// Extreme levels on one side (channel unit); `None` where the run has too
/// few crossings for the estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExtremeLevels {
    /// Expected extreme.
    pub expected: Option<f64>,
    /// Median extreme.
    pub median: Option<f64>,
    /// The level exceeded with probability 0.01.
    pub exceeded_with_probability_0_01: Option<f64>,
}

/// The largest and the smallest value of a channel; a side is `None` where
/// its crossing statistics cannot be formed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extremes {
    /// Largest value.
    pub maximum: Option<ExtremeLevels>,
    /// Smallest value.
    pub minimum: Option<ExtremeLevels>,
}

/// The extremes of a Gaussian channel with mean `mean`, variance `var`,
/// rate variance `rate_var` and `cov(y, ẏ)` `cov` at `time`; `None` where
/// the mean cannot be differentiated (too few times). The largest and the
/// smallest value are searched in parallel (the same bits on any number of
/// threads).
///
/// ```
/// // a stationary unit-variance channel crossing its mean about 3 times a second, for 20 s
/// let n = 2000;
/// let t: Vec<f64> = (0..n).map(|k| 0.01 * k as f64).collect();
/// let (m, v, rv, c) = (vec![0.0; n], vec![1.0; n], vec![400.0; n], vec![0.0; n]);
/// let e = trackdyn::analysis::stats::extremes::extremes(&t, &m, &v, &rv, &c).unwrap();
/// let (hi, lo) = (e.maximum.unwrap(), e.minimum.unwrap());
/// assert!(hi.expected.unwrap() > 2.0 && lo.expected.unwrap() < -2.0);
/// ```
pub fn extremes(
    time: &[f64],
    mean: &[f64],
    var: &[f64],
    rate_var: &[f64],
    cov: &[f64],
) -> Option<Extremes> {
    let diff = Differentiator::new(time).ok()?;
    let mut mean_rate = vec![0.0; mean.len()];
    diff.apply(mean, &mut mean_rate).ok()?;
    let neg = |v: &[f64]| v.iter().map(|x| -x).collect::<Vec<f64>>();
    let side = |m: &[f64], mr: &[f64]| -> Option<ExtremeLevels> {
        let run =
            ExtremeRun::from_moments(time.to_vec(), m, mr, var, rate_var, cov, Barrier::Upper)
                .ok()?;
        Some(ExtremeLevels {
            expected: run.mean_extreme().ok(),
            median: run.median_extreme().ok(),
            exceeded_with_probability_0_01: run.level_with_exceedance(0.01).ok(),
        })
    };
    // the smallest value is the largest of −y (cov(−y, −ẏ) = cov(y, ẏ));
    // the two sides are independent searches
    let (maximum, minimum) = rayon::join(
        || side(mean, &mean_rate),
        || side(&neg(mean), &neg(&mean_rate)),
    );
    let minimum = minimum.map(|s| ExtremeLevels {
        expected: s.expected.map(|x| -x),
        median: s.median.map(|x| -x),
        exceeded_with_probability_0_01: s.exceeded_with_probability_0_01.map(|x| -x),
    });
    Some(Extremes { maximum, minimum })
}

/// The extremes of `channels` channels, channel `c`'s by `one(c)`, in
/// parallel and in channel order (the same bits on any number of threads),
/// `progress` advanced by the channels done.
pub fn per_channel(
    channels: usize,
    progress: &dyn crate::analysis::Progress,
    one: impl Fn(usize) -> Option<Extremes> + Sync,
) -> Vec<Option<Extremes>> {
    use rayon::prelude::*;
    use std::sync::atomic::{AtomicU64, Ordering};
    let done = AtomicU64::new(0);
    (0..channels)
        .into_par_iter()
        .map(|c| {
            let e = one(c);
            progress.advance(done.fetch_add(1, Ordering::Relaxed) + 1);
            e
        })
        .collect()
}
