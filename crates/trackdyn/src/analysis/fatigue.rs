//! Fatigue of a scenario's channels: rainflow counts, damage-equivalent
//! ranges and Palmgren–Miner damage of one time history, and of an
//! ensemble of roughness realisations (the collective of a fleet rather
//! than of one runway or one line).
//!
//! The counting and the curves are [`crate::design::fatigue`]'s (ASTM
//! E1049-85 §5.4.4 rainflow; `S_eq = (Σ nᵢ Sᵢ^m / N_ref)^(1/m)`; Miner
//! 1945). Over an ensemble of `N` realisations the expected damage is the
//! mean of the realisations' damages, and the damage-equivalent range of
//! the expected collective is `S̄_eq = ((1/N) Σ_k S_eq,k^m)^(1/m)` — the
//! range whose damage is the mean damage, not the mean of the ranges. Its
//! sampling uncertainty is that of a mean: the Student-t interval of the
//! mean of `S_eq,k^m` (Student 1908), taken to the power `1/m`.

use super::{first_index, AnalysisError, Cancel, Progress};
use crate::design::fatigue::rainflow::{self, Cycle};
use crate::design::fatigue::sn::{self, SnCurve};
use crate::scenario::Loaded;
use rayon::prelude::*;

/// What is counted and how damage is weighed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FatigueOptions {
    /// S–N slope, also the exponent of the damage-equivalent range (> 0).
    pub m: f64,
    /// Reference number of cycles of the damage-equivalent range (> 0).
    pub n_ref: f64,
    /// Hysteresis gate: reversals up to this range are dropped (channel
    /// unit, ≥ 0).
    pub gate: f64,
    /// The S–N curve for Miner damage; none: damage-equivalent ranges only.
    pub curve: Option<SnCurve>,
}

impl Default for FatigueOptions {
    /// Slope 5 and 2·10⁶ reference cycles (steel details, EN 1993-1-9's
    /// slope for `N ≤ 5·10⁶` taken through), no gate, no curve.
    fn default() -> Self {
        Self {
            m: 5.0,
            n_ref: 2.0e6,
            gate: 0.0,
            curve: None,
        }
    }
}

impl FatigueOptions {
    /// Checks the options, naming the command-line flags.
    pub fn validate(&self) -> Result<(), AnalysisError> {
        sn::damage_equivalent_range(&[], self.m, self.n_ref)
            .map_err(|e| AnalysisError::invalid(format!("--m, --n-ref: {e}")))?;
        if !(self.gate.is_finite() && self.gate >= 0.0) {
            return Err(AnalysisError::invalid(format!(
                "--gate {}: expected a range ≥ 0 in the channel's unit",
                self.gate
            )));
        }
        Ok(())
    }
}

/// The fatigue of one channel's history.
#[derive(Clone, Debug)]
pub struct ChannelFatigue {
    /// The counted cycles (range, mean, count 1 or ½).
    pub cycles: Vec<Cycle>,
    /// Cycles counted (half cycles count ½).
    pub count: f64,
    /// Largest range (channel unit; 0 without cycles).
    pub max_range: f64,
    /// Damage-equivalent range for [`FatigueOptions::m`] and `n_ref`
    /// (channel unit).
    pub del: f64,
    /// The same for the history repeated over 1000 km (channel unit), when
    /// the distance is known.
    pub del_per_1000_km: Option<f64>,
    /// Miner damage on the curve (–), with a curve.
    pub damage: Option<f64>,
    /// Miner damage per 1000 km (–), with a curve and a distance.
    pub damage_per_1000_km: Option<f64>,
}

/// Counts `x` and weighs its cycles; `distance_m` is the distance the
/// history stands for (m), for the per-1000-km values.
pub fn channel_fatigue(
    x: &[f64],
    distance_m: Option<f64>,
    opts: &FatigueOptions,
) -> Result<ChannelFatigue, AnalysisError> {
    let cycles = rainflow::rainflow(x, opts.gate)?;
    let del = sn::damage_equivalent_range(&cycles, opts.m, opts.n_ref)?;
    let del_per_1000_km = match distance_m {
        Some(d) => Some(sn::scale_equivalent_range(del, opts.m, 1.0e6 / d)?),
        None => None,
    };
    let damage = opts.curve.map(|s| sn::miner_damage(&cycles, &s));
    let damage_per_1000_km = match (damage, distance_m) {
        (Some(dm), Some(d)) => Some(sn::damage_per_1000_km(dm, d)?),
        _ => None,
    };
    Ok(ChannelFatigue {
        count: rainflow::total_count(&cycles),
        max_range: cycles.iter().map(|c| c.range).fold(0.0, f64::max),
        cycles,
        del,
        del_per_1000_km,
        damage,
        damage_per_1000_km,
    })
}

/// The distance the motion covers between `t0` and `t1` (m), when it moves
/// forward.
pub fn distance_m(motion: &dyn crate::motion::Motion, t0: f64, t1: f64) -> Option<f64> {
    let d = motion.sample(t1).x - motion.sample(t0).x;
    (d.is_finite() && d > 0.0).then_some(d)
}

/// One realisation's numbers for one channel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RealisationFatigue {
    /// Cycles counted.
    pub count: f64,
    /// Largest range (channel unit).
    pub max_range: f64,
    /// Damage-equivalent range (channel unit).
    pub del: f64,
    /// Miner damage (–), with a curve.
    pub damage: Option<f64>,
}

/// The fatigue of an ensemble of roughness realisations.
#[derive(Clone, Debug)]
pub struct EnsembleFatigue {
    /// Channel names, in the order of `per_realisation`.
    pub names: Vec<String>,
    /// Their units.
    pub units: Vec<String>,
    /// Distance one realisation covers after the skipped start (m), when
    /// the motion moves forward.
    pub distance_m: Option<f64>,
    /// The options counted with.
    pub options: FatigueOptions,
    /// `[channel][realisation]`, realisations in stream order `0..N`.
    pub per_realisation: Vec<Vec<RealisationFatigue>>,
}

/// A mean with the half width of its two-sided confidence interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeanInterval {
    /// The estimate.
    pub mean: f64,
    /// Lower end of the interval.
    pub low: f64,
    /// Upper end of the interval.
    pub high: f64,
}

/// The Student-t interval of the mean of `x` at `level` (e.g. 0.95); NaN
/// ends below two values.
pub fn mean_interval(x: &[f64], level: f64) -> MeanInterval {
    use statrs::distribution::{ContinuousCDF, StudentsT};
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n.max(1) as f64;
    if n < 2 {
        return MeanInterval {
            mean,
            low: f64::NAN,
            high: f64::NAN,
        };
    }
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let t = StudentsT::new(0.0, 1.0, (n - 1) as f64)
        .map(|d| d.inverse_cdf(0.5 + level / 2.0))
        .unwrap_or(f64::NAN);
    let h = t * (var / n as f64).sqrt();
    MeanInterval {
        mean,
        low: mean - h,
        high: mean + h,
    }
}

impl EnsembleFatigue {
    /// Realisations counted.
    pub fn realisations(&self) -> usize {
        self.per_realisation.first().map_or(0, Vec::len)
    }

    /// The damage-equivalent range of the expected collective of channel
    /// `c`, `((1/N) Σ S_eq,k^m)^(1/m)`, with the `level` interval of the
    /// mean of `S_eq,k^m` mapped through the power `1/m` (a lower end
    /// below zero is reported as 0).
    pub fn fleet_del(&self, c: usize, level: f64) -> MeanInterval {
        let m = self.options.m;
        let p: Vec<f64> = self.per_realisation[c]
            .iter()
            .map(|r| r.del.powf(m))
            .collect();
        let i = mean_interval(&p, level);
        let root = |v: f64| {
            if v.is_nan() {
                v
            } else {
                v.max(0.0).powf(1.0 / m)
            }
        };
        MeanInterval {
            mean: root(i.mean),
            low: root(i.low),
            high: root(i.high),
        }
    }

    /// [`fleet_del`](Self::fleet_del) for the history repeated over
    /// 1000 km, when the distance is known.
    pub fn fleet_del_per_1000_km(&self, c: usize, level: f64) -> Option<MeanInterval> {
        let d = self.distance_m?;
        let f = (1.0e6 / d).powf(1.0 / self.options.m);
        let i = self.fleet_del(c, level);
        Some(MeanInterval {
            mean: i.mean * f,
            low: i.low * f,
            high: i.high * f,
        })
    }

    /// The expected Miner damage of channel `c` with its `level` interval,
    /// with a curve.
    pub fn mean_damage(&self, c: usize, level: f64) -> Option<MeanInterval> {
        let d: Option<Vec<f64>> = self.per_realisation[c].iter().map(|r| r.damage).collect();
        d.map(|d| mean_interval(&d, level))
    }
}

/// Counts the channels `wanted` (all when empty) of `n` realisations of the
/// scenario's roughness (streams `0..n`, as `stats --method montecarlo`),
/// from `skip_s` on; realisations run in parallel and are reduced in stream
/// order, so the result does not depend on the thread count.
pub fn ensemble(
    loaded: &Loaded,
    n: usize,
    wanted: &[String],
    skip_s: f64,
    opts: &FatigueOptions,
    progress: &dyn Progress,
    cancel: Cancel,
) -> Result<EnsembleFatigue, AnalysisError> {
    opts.validate()?;
    super::stats::montecarlo::validate(n)?;
    super::check_skip(skip_s, &loaded.scenario.simulation)?;
    let model = super::build(loaded)?;
    if model.paths.iter().all(|p| p.roughness.is_none()) {
        return Err(AnalysisError::invalid(format!(
            "--realisations: {} has no random roughness on any path to realise",
            loaded.file
        )));
    }
    let channels = super::sweep::channel_indices(&model, wanted).map_err(AnalysisError::Invalid)?;
    let sim = &loaded.scenario.simulation;
    let distance = distance_m(model.motion.as_ref(), sim.t_start_s + skip_s, sim.t_end_s);
    let one = |k: usize| -> Result<Vec<RealisationFatigue>, AnalysisError> {
        cancel.check()?;
        let r = crate::random::montecarlo::realisation(loaded, k as u64)?;
        let first = first_index(&r.time, sim.t_start_s, skip_s);
        channels
            .iter()
            .map(|&c| {
                let f = channel_fatigue(&r.values[c][first..], None, opts)?;
                Ok(RealisationFatigue {
                    count: f.count,
                    max_range: f.max_range,
                    del: f.del,
                    damage: f.damage,
                })
            })
            .collect()
    };
    progress.start("realisations", n as u64);
    let batch = (4 * rayon::current_num_threads()).max(4);
    let mut per_realisation = vec![Vec::with_capacity(n); channels.len()];
    let mut done = 0;
    while done < n {
        let upto = (done + batch).min(n);
        let rows: Vec<Result<Vec<RealisationFatigue>, AnalysisError>> =
            (done..upto).into_par_iter().map(one).collect();
        for row in rows {
            for (c, v) in row?.into_iter().enumerate() {
                per_realisation[c].push(v);
            }
        }
        done = upto;
        progress.advance(done as u64);
    }
    progress.finish();
    Ok(EnsembleFatigue {
        names: channels
            .iter()
            .map(|&c| model.channels[c].name.clone())
            .collect(),
        units: channels
            .iter()
            .map(|&c| model.channels[c].unit.clone())
            .collect(),
        distance_m: distance,
        options: *opts,
        per_realisation,
    })
}
