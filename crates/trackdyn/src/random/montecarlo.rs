//! Monte Carlo over random roughness: N realisations of a scenario, each
//! with its own ChaCha stream (`random.stream = k`), run in parallel in
//! fixed batches and merged in realisation order, so the ensemble
//! statistics do not depend on the thread count; only running sums are
//! kept (Welford updates), never the histories beyond a batch. The model
//! is built once per thread ([`Realiser`]); a realisation only replaces
//! the rough paths' realised profiles.
//!
//! Each realisation starts as `simulation.start` says: with `random.start =
//! "static_equilibrium"` at rest on its realised profile, with
//! `"zero_state"` at rest on the mean profile (the realisation's own
//! roughness not in the initial state; `Model::start_heights`), so the
//! ensemble's random part starts from zero.
//!
//! Besides each channel's mean and variance the ensemble streams the moments
//! of its time derivative — mean rate, rate variance and the covariance of
//! the channel with its rate, the inputs of the level-crossing statistics
//! in [`crate::random::extremes`] — with each realisation's rate taken by
//! three-point differences on the output grid (as
//! [`crate::random::pem::pem_moments`] does, so the two share their truncation
//! error).
//!
//! References: Welford, *Note on a method for calculating corrected sums of
//! squares and products*, Technometrics 4 (1962) — the running mean, M2 and
//! co-moment; Chan, Golub & LeVeque, *Algorithms for computing the sample
//! variance*, Am. Stat. 37 (1983); Anderson, *An Introduction to
//! Multivariate Statistical Analysis* (1958) §4.2 — the sampling variance
//! `(σ_x²σ_y² + c²)/(N − 1)` of a normal sample covariance.

use crate::model::Model;
use crate::random::extremes::Differentiator;
use crate::scenario::schema::Scenario;
use crate::scenario::Loaded;
use crate::time_domain::result::RunResult;
use crate::ModelError;
use rayon::prelude::*;
use std::sync::Mutex;

/// Running ensemble statistics per channel and output time.
#[derive(Clone, Debug)]
pub struct Ensemble {
    /// Output times (s).
    pub time: Vec<f64>,
    /// Realisations merged.
    pub count: usize,
    /// Ensemble means, `[channel][time]` (channel unit).
    pub mean: Vec<Vec<f64>>,
    /// Sums of squared deviations (M2), `[channel][time]` (channel unit²).
    pub m2: Vec<Vec<f64>>,
    /// Ensemble means of the channels' rates, `[channel][time]`
    /// (channel unit/s).
    pub rate_mean: Vec<Vec<f64>>,
    /// Sums of squared deviations of the rates, `[channel][time]`
    /// (channel unit²/s²).
    pub rate_m2: Vec<Vec<f64>>,
    /// Sums of products of the deviations of each channel and its rate,
    /// `[channel][time]` (channel unit²/s).
    pub cross_m2: Vec<Vec<f64>>,
    diff: Differentiator,
    /// One realisation's rate history per channel, reused.
    rate: Vec<Vec<f64>>,
}

impl Ensemble {
    /// An empty ensemble over the output times `time` (s) for `channels`
    /// channels.
    pub fn new(time: Vec<f64>, channels: usize) -> Result<Self, ModelError> {
        let n = time.len();
        let diff = Differentiator::new(&time).map_err(|e| ModelError::Unsupported {
            method: "montecarlo",
            reason: format!("output grid: {e}"),
        })?;
        let zeros = || vec![vec![0.0; n]; channels];
        Ok(Self {
            count: 0,
            mean: zeros(),
            m2: zeros(),
            rate_mean: zeros(),
            rate_m2: zeros(),
            cross_m2: zeros(),
            diff,
            rate: zeros(),
            time,
        })
    }
    /// Merge one realisation's values `[channel][time]`. Realisations pushed
    /// in the same order give the same bits, however they were computed.
    pub fn push(&mut self, values: &[Vec<f64>]) -> Result<(), ModelError> {
        self.push_batch(&[values])
    }

    /// Merge the realisations of `batch` in their order, as many
    /// [`Self::push`] calls would (the same bits): the channels are
    /// independent, so they are merged in parallel, each realisation's rate
    /// differentiated there.
    pub fn push_batch(&mut self, batch: &[&[Vec<f64>]]) -> Result<(), ModelError> {
        let (nc, nt) = (self.mean.len(), self.time.len());
        for (j, values) in batch.iter().enumerate() {
            let bad = |reason: String| ModelError::Unsupported {
                method: "montecarlo",
                reason: format!("realisation {}: {reason}", self.count + j + 1),
            };
            if values.len() != nc {
                return Err(bad(format!(
                    "{} channels, the ensemble has {nc}",
                    values.len()
                )));
            }
            if let Some(v) = values.iter().find(|v| v.len() != nt) {
                return Err(bad(format!(
                    "{} output times, the ensemble has {nt}",
                    v.len()
                )));
            }
        }
        let first = self.count;
        let diff = &self.diff;
        self.mean
            .par_iter_mut()
            .zip(self.m2.par_iter_mut())
            .zip(self.rate_mean.par_iter_mut())
            .zip(self.rate_m2.par_iter_mut())
            .zip(self.cross_m2.par_iter_mut())
            .zip(self.rate.par_iter_mut())
            .enumerate()
            .try_for_each(
                |(c, (((((mean, m2), rate_mean), rate_m2), cross_m2), rate))| {
                    for (j, values) in batch.iter().enumerate() {
                        let k = (first + j + 1) as f64;
                        diff.apply(&values[c], rate)
                            .map_err(|e| ModelError::Unsupported {
                                method: "montecarlo",
                                reason: format!("realisation {}: {e}", first + j + 1),
                            })?;
                        for t in 0..nt {
                            let (x, r) = (values[c][t], rate[t]);
                            let d = x - mean[t];
                            mean[t] += d / k;
                            m2[t] += d * (x - mean[t]);
                            let dr = r - rate_mean[t];
                            rate_mean[t] += dr / k;
                            let dr_new = r - rate_mean[t];
                            rate_m2[t] += dr * dr_new;
                            // co-moment: old deviation of one times new of the other
                            cross_m2[t] += d * dr_new;
                        }
                    }
                    Ok::<(), ModelError>(())
                },
            )?;
        self.count += batch.len();
        Ok(())
    }
    /// Unbiased ensemble variance of channel `c` at time index `t`
    /// (channel unit²; NaN below two realisations).
    pub fn variance(&self, c: usize, t: usize) -> f64 {
        if self.count < 2 {
            return f64::NAN;
        }
        self.m2[c][t] / (self.count as f64 - 1.0)
    }
    /// Half-width of the confidence interval of the mean at standard-normal
    /// quantile `z` (e.g. 2.576 for 99 %): `z √(var/N)`.
    pub fn mean_half_width(&self, c: usize, t: usize, z: f64) -> f64 {
        z * (self.variance(c, t) / self.count as f64).sqrt()
    }
    /// Confidence interval of the variance at the two-sided level of the
    /// standard-normal quantile `z` (2.576 for 99 %, [`level_of_quantile`]),
    /// from the χ² law of the sample variance ([`chi2_variance_interval`]).
    pub fn variance_interval(&self, c: usize, t: usize, z: f64) -> (f64, f64) {
        chi2_interval(self.variance(c, t), self.count, z)
    }
    /// Confidence interval of the standard deviation at the level of `z`:
    /// the square roots of [`Self::variance_interval`] (channel unit).
    pub fn std_interval(&self, c: usize, t: usize, z: f64) -> (f64, f64) {
        let (lo, hi) = self.variance_interval(c, t, z);
        (lo.sqrt(), hi.sqrt())
    }
    /// Unbiased ensemble variance of the rate of channel `c` at time index
    /// `t` (channel unit²/s²; NaN below two realisations).
    pub fn rate_variance(&self, c: usize, t: usize) -> f64 {
        if self.count < 2 {
            return f64::NAN;
        }
        self.rate_m2[c][t] / (self.count as f64 - 1.0)
    }
    /// Unbiased ensemble covariance of channel `c` and its rate at time
    /// index `t` (channel unit²/s; NaN below two realisations).
    pub fn rate_covariance(&self, c: usize, t: usize) -> f64 {
        if self.count < 2 {
            return f64::NAN;
        }
        self.cross_m2[c][t] / (self.count as f64 - 1.0)
    }
    /// Half-width of the confidence interval of the mean rate at quantile
    /// `z` (channel unit/s).
    pub fn rate_mean_half_width(&self, c: usize, t: usize, z: f64) -> f64 {
        z * (self.rate_variance(c, t) / self.count as f64).sqrt()
    }
    /// Confidence interval of the rate variance at quantile `z`, as
    /// [`Self::variance_interval`].
    pub fn rate_variance_interval(&self, c: usize, t: usize, z: f64) -> (f64, f64) {
        chi2_interval(self.rate_variance(c, t), self.count, z)
    }
    /// Half-width of the confidence interval of `cov(y, ẏ)` at quantile `z`
    /// (channel unit²/s), from the normal-theory sampling variance
    /// `(σ²σ̇² + cov²)/(N − 1)` of a sample covariance.
    pub fn rate_covariance_half_width(&self, c: usize, t: usize, z: f64) -> f64 {
        let cov = self.rate_covariance(c, t);
        let v = self.variance(c, t) * self.rate_variance(c, t) + cov * cov;
        z * (v / (self.count as f64 - 1.0)).sqrt()
    }
    /// The Gaussian description of channel `c` over the run (ensemble mean,
    /// mean rate, variances and `cov(y, ẏ)` at every output time) for the
    /// crossing and extreme statistics of [`crate::random::extremes`]. Needs at
    /// least two realisations.
    pub fn extreme_run(
        &self,
        c: usize,
        barrier: crate::random::extremes::Barrier,
    ) -> Result<crate::random::extremes::ExtremeRun, crate::random::extremes::ExtremesError> {
        use crate::random::extremes::ExtremesError;
        if self.count < 2 {
            return Err(ExtremesError::TooFewSamples {
                needed: 2,
                got: self.count,
            });
        }
        if c >= self.mean.len() {
            return Err(ExtremesError::NoSuchChannel {
                index: c,
                channels: self.mean.len(),
            });
        }
        let nt = self.time.len();
        let var: Vec<f64> = (0..nt).map(|t| self.variance(c, t)).collect();
        let rvar: Vec<f64> = (0..nt).map(|t| self.rate_variance(c, t)).collect();
        let cov: Vec<f64> = (0..nt).map(|t| self.rate_covariance(c, t)).collect();
        crate::random::extremes::ExtremeRun::from_moments(
            self.time.clone(),
            &self.mean[c],
            &self.rate_mean[c],
            &var,
            &rvar,
            &cov,
            barrier,
        )
    }
}

/// The two-sided confidence level of the standard-normal quantile `z`:
/// `P(|Z| ≤ z) = erf(z/√2)` (0.99 for z = 2.576).
pub fn level_of_quantile(z: f64) -> f64 {
    statrs::function::erf::erf(z / std::f64::consts::SQRT_2)
}

/// The exact confidence interval of the variance `σ²` of a normal
/// population from the unbiased sample variance `v` of `count` samples at
/// two-sided level `level` (e.g. 0.99): `(N−1)v / χ²_{N−1}(1 − α/2)` to
/// `(N−1)v / χ²_{N−1}(α/2)` with `α = 1 − level` (the pivot `(N−1)v/σ² ~
/// χ²_{N−1}`; e.g. Johnson, Kotz & Balakrishnan, *Continuous Univariate
/// Distributions* 1, 2nd ed. 1994, ch. 18). The interval of `σ` is its
/// square root. NaN below two samples or outside 0 < level < 1.
pub fn chi2_variance_interval(v: f64, count: usize, level: f64) -> (f64, f64) {
    use statrs::distribution::{ChiSquared, ContinuousCDF};
    let nan = (f64::NAN, f64::NAN);
    if count < 2 || !(level > 0.0 && level < 1.0) {
        return nan;
    }
    let dof = count as f64 - 1.0;
    let Ok(chi2) = ChiSquared::new(dof) else {
        return nan;
    };
    let alpha = 1.0 - level;
    let (q_lo, q_hi) = (
        chi2.inverse_cdf(0.5 * alpha),
        chi2.inverse_cdf(1.0 - 0.5 * alpha),
    );
    (dof * v / q_hi, dof * v / q_lo)
}

/// [`chi2_variance_interval`] at the level of the quantile `z`.
fn chi2_interval(v: f64, count: usize, z: f64) -> (f64, f64) {
    chi2_variance_interval(v, count, level_of_quantile(z))
}

/// Realisation `k` of the ensemble of `loaded`: the scenario run with its
/// roughness realised from ChaCha stream `k` (`random.stream = k`). The
/// ensemble of [`run`] is the realisations `0..n` pushed in order, so
/// batches computed anywhere (threads, processes, machines) and pushed in
/// realisation order give the same ensemble bit for bit. Builds the model;
/// a [`Realiser`] builds it once for many realisations (the same bits).
pub fn realisation(loaded: &Loaded, k: u64) -> Result<RunResult, ModelError> {
    Realiser::new(loaded).realisation(k)
}

/// Realisations of one scenario on models built once: each realisation
/// re-realises the rough paths' profiles of a built model in place
/// ([`crate::scenario::build::realise_roughness`]) and runs it, so beam
/// modes, eliminations and matrices are not assembled again. Models are
/// kept in a pool, one per thread at most, and may serve realisations in
/// any order: a realisation is the same bits on any of them (the one
/// [`realisation`] and a rebuilt scenario with `random.stream = k` give).
pub struct Realiser<'a> {
    loaded: &'a Loaded,
    /// The scenario with `random.realise` on.
    scenario: Scenario,
    models: Mutex<Vec<Model>>,
}

impl<'a> Realiser<'a> {
    /// Realisations of `loaded` (no model is built yet).
    pub fn new(loaded: &'a Loaded) -> Self {
        let mut scenario = loaded.scenario.clone();
        scenario.random.realise = true;
        Self {
            loaded,
            scenario,
            models: Mutex::new(Vec::new()),
        }
    }

    /// Realisation `k` (see [`realisation`]).
    pub fn realisation(&self, k: u64) -> Result<RunResult, ModelError> {
        let pooled = self.pool().pop();
        let mut model = match pooled {
            Some(m) => m,
            None => crate::scenario::build::build(&self.scenario, &self.loaded.base_dir)
                .map_err(|e| self.input_error(e))?,
        };
        let r = crate::scenario::build::realise_roughness(&mut model, &self.scenario, k)
            .map_err(|e| self.input_error(e))
            .and_then(|()| {
                crate::time_domain::run::run(&model, &self.scenario.simulation, &mut |_| {})
            });
        // a failed realisation leaves a model that the next one realises anew
        self.pool().push(model);
        r
    }

    fn pool(&self) -> std::sync::MutexGuard<'_, Vec<Model>> {
        // a panic in another realisation must not hide this one's result
        self.models.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn input_error(&self, e: crate::scenario::validate::InputError) -> ModelError {
        ModelError::Unsupported {
            method: "montecarlo",
            reason: format!("{}: {e}", self.loaded.file),
        }
    }
}

/// Run `n` realisations of `loaded` (which must have a roughness on some
/// path); `progress(done, n)` after each batch.
pub fn run(
    loaded: &Loaded,
    n: usize,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Ensemble, ModelError> {
    run_until(loaded, n, progress, &|| false)
}

/// [`run`], stopping before the next batch once `stop()` is true (an
/// `Unsupported` error "cancelled"). Batches of twice the thread count run
/// in parallel and are merged in realisation order; only one batch's
/// histories are held at a time.
pub fn run_until(
    loaded: &Loaded,
    n: usize,
    progress: &mut dyn FnMut(usize, usize),
    stop: &dyn Fn() -> bool,
) -> Result<Ensemble, ModelError> {
    let realiser = Realiser::new(loaded);
    let batch = (2 * rayon::current_num_threads()).max(2);
    let mut ensemble: Option<Ensemble> = None;
    let mut done = 0;
    while done < n {
        if stop() {
            return Err(ModelError::Unsupported {
                method: "montecarlo",
                reason: "cancelled".into(),
            });
        }
        let upto = (done + batch).min(n);
        let runs: Vec<Result<RunResult, ModelError>> = (done..upto)
            .into_par_iter()
            .map(|k| realiser.realisation(k as u64))
            .collect();
        // the first failure in realisation order, whatever the threads
        let runs = runs
            .into_iter()
            .collect::<Result<Vec<RunResult>, ModelError>>()?;
        let e = match ensemble.as_mut() {
            Some(e) => e,
            None => ensemble.insert(Ensemble::new(runs[0].time.clone(), runs[0].values.len())?),
        };
        let values: Vec<&[Vec<f64>]> = runs.iter().map(|r| r.values.as_slice()).collect();
        e.push_batch(&values)?;
        done = upto;
        progress(done, n);
    }
    ensemble.ok_or(ModelError::Unsupported {
        method: "montecarlo",
        reason: "needs at least one realisation".into(),
    })
}
