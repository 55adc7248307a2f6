//! The numbers one sweep point contributes to the results table, per
//! analysis: channel summaries of a run, the loads study's peaks and
//! ratios (absolute values beside the ratios), stationary σ, variance
//! histories' maxima, natural frequencies and damping, FRF peaks.

use super::{Cell, Metric};
use crate::analysis::loads::Loads;
use crate::analysis::modes::ModesResult;
use crate::analysis::run::Run;
use crate::analysis::spectral::Spectral;
use crate::analysis::stats::Stats;
use crate::model::Model;

fn push(out: &mut Vec<Metric>, name: String, unit: &str, description: &str, v: Option<f64>) {
    out.push(Metric {
        name,
        unit: unit.to_string(),
        description: description.to_string(),
        value: match v {
            Some(x) if x.is_finite() => Cell::Float(x),
            _ => Cell::Missing,
        },
    });
}

/// Indices of `wanted` channels (all when empty); unknown names are an error.
pub(crate) fn channel_indices(model: &Model, wanted: &[String]) -> Result<Vec<usize>, String> {
    if wanted.is_empty() {
        return Ok((0..model.channels.len()).collect());
    }
    wanted
        .iter()
        .map(|w| {
            model
                .channels
                .iter()
                .position(|c| &c.name == w)
                .ok_or_else(|| {
                    let have: Vec<&str> = model.channels.iter().map(|c| c.name.as_str()).collect();
                    format!(
                        "--channels: no channel `{w}` (the model has: {})",
                        have.join(", ")
                    )
                })
        })
        .collect()
}

/// A run's summary statistics from its `first` output on.
pub(crate) fn of_run(r: &Run, channels: &[usize]) -> Vec<Metric> {
    let mut out = Vec::new();
    for &c in channels {
        let ch = &r.model.channels[c];
        let s = r.summaries[c].as_ref();
        let n = &ch.name;
        let u = ch.unit.as_str();
        push(
            &mut out,
            format!("{n}.min"),
            u,
            "smallest value",
            s.map(|s| s.min),
        );
        push(
            &mut out,
            format!("{n}.max"),
            u,
            "largest value",
            s.map(|s| s.max),
        );
        push(&mut out, format!("{n}.mean"), u, "mean", s.map(|s| s.mean));
        push(
            &mut out,
            format!("{n}.rms"),
            u,
            "root mean square",
            s.map(|s| s.rms),
        );
        push(
            &mut out,
            format!("{n}.std"),
            u,
            "standard deviation about the mean",
            s.map(|s| s.std),
        );
        push(
            &mut out,
            format!("{n}.peak_abs"),
            u,
            "largest magnitude",
            s.map(|s| s.min.abs().max(s.max.abs())),
        );
    }
    out
}

/// Rainflow fatigue of a run from its `first` output on: cycles, largest
/// range, damage-equivalent range (and per 1000 km over the distance the
/// motion covers) and, with a curve, Miner damage.
pub(crate) fn of_fatigue(
    r: &Run,
    channels: &[usize],
    o: &crate::analysis::fatigue::FatigueOptions,
) -> Result<Vec<Metric>, crate::analysis::AnalysisError> {
    use crate::analysis::fatigue::{channel_fatigue, distance_m};
    let t = &r.result.time;
    let (t0, t1) = (t[r.first.min(t.len() - 1)], t[t.len() - 1]);
    let d = distance_m(r.model.motion.as_ref(), t0, t1);
    let mut out = Vec::new();
    for &c in channels {
        let ch = &r.model.channels[c];
        let (n, u) = (&ch.name, ch.unit.as_str());
        let f = channel_fatigue(&r.result.values[c][r.first..], d, o)?;
        push(
            &mut out,
            format!("{n}.cycles"),
            "",
            "rainflow cycles counted (half cycles count 1/2)",
            Some(f.count),
        );
        push(
            &mut out,
            format!("{n}.max_range"),
            u,
            "largest rainflow range",
            Some(f.max_range),
        );
        push(
            &mut out,
            format!("{n}.del"),
            u,
            "damage-equivalent range for the slope m and N_ref cycles",
            Some(f.del),
        );
        push(
            &mut out,
            format!("{n}.del_per_1000_km"),
            u,
            "damage-equivalent range of the run repeated over 1000 km",
            f.del_per_1000_km,
        );
        if o.curve.is_some() {
            push(
                &mut out,
                format!("{n}.damage"),
                "1",
                "Palmgren-Miner damage on the S-N curve",
                f.damage,
            );
            push(
                &mut out,
                format!("{n}.damage_per_1000_km"),
                "1",
                "Palmgren-Miner damage per 1000 km",
                f.damage_per_1000_km,
            );
        }
    }
    Ok(out)
}

/// The loads study: stationary value, peaks of the non-linear and the
/// linearised run, dynamic peaks, ratios and the non-linear excess.
pub(crate) fn of_loads(l: &Loads, channels: &[usize]) -> Vec<Metric> {
    let mut out = Vec::new();
    for (&c, cl) in channels
        .iter()
        .zip(channels.iter().map(|&c| &l.channels[c]))
    {
        let ch = &l.model.channels[c];
        let (n, u) = (&ch.name, ch.unit.as_str());
        push(
            &mut out,
            format!("{n}.stationary"),
            u,
            "stationary (steady-running) value",
            Some(cl.stationary),
        );
        push(
            &mut out,
            format!("{n}.min"),
            u,
            "smallest value, non-linear run",
            Some(cl.min_nonlinear),
        );
        push(
            &mut out,
            format!("{n}.max"),
            u,
            "largest value, non-linear run",
            Some(cl.max_nonlinear),
        );
        push(
            &mut out,
            format!("{n}.min_linearised"),
            u,
            "smallest value, linearised run",
            Some(cl.min_linearised),
        );
        push(
            &mut out,
            format!("{n}.max_linearised"),
            u,
            "largest value, linearised run",
            Some(cl.max_linearised),
        );
        push(
            &mut out,
            format!("{n}.peak_abs"),
            u,
            "largest magnitude, non-linear run",
            Some(cl.peak_abs),
        );
        push(
            &mut out,
            format!("{n}.peak_abs_linearised"),
            u,
            "largest magnitude, linearised run",
            Some(cl.peak_abs_linearised),
        );
        push(
            &mut out,
            format!("{n}.dynamic_peak"),
            u,
            "largest departure from the stationary value, non-linear run",
            Some(cl.dynamic_peak_nonlinear),
        );
        push(
            &mut out,
            format!("{n}.dynamic_peak_linearised"),
            u,
            "largest departure from the stationary value, linearised run",
            Some(cl.dynamic_peak_linearised),
        );
        push(
            &mut out,
            format!("{n}.peak_to_stationary"),
            "1",
            "peak magnitude over the stationary magnitude (missing where the stationary value is near zero)",
            cl.peak_to_stationary,
        );
        push(
            &mut out,
            format!("{n}.dynamic_peak_to_stationary"),
            "1",
            "dynamic peak over the stationary magnitude (missing where the stationary value is near zero)",
            cl.dynamic_peak_to_stationary,
        );
        push(
            &mut out,
            format!("{n}.nonlinear_excess"),
            "%",
            "non-linear dynamic peak above the linearised one",
            cl.nonlinear_above_linearised_percent,
        );
    }
    out
}

/// Stationary random response: mean, σ, dynamic coefficient and the
/// mean up-crossing rate.
pub(crate) fn of_spectral(s: &Spectral, channels: &[usize]) -> Vec<Metric> {
    let mut out = Vec::new();
    for &c in channels {
        let ch = &s.model.channels[c];
        let sc = &s.channels[c];
        let (n, u) = (&ch.name, ch.unit.as_str());
        push(
            &mut out,
            format!("{n}.mean"),
            u,
            "stationary value",
            Some(sc.stationary),
        );
        push(
            &mut out,
            format!("{n}.std"),
            u,
            "standard deviation of the random response",
            Some(sc.std),
        );
        push(
            &mut out,
            format!("{n}.dynamic_coefficient"),
            "1",
            "σ over the stationary magnitude",
            sc.dynamic_coefficient,
        );
        push(
            &mut out,
            format!("{n}.upcrossing_rate"),
            "Hz",
            "mean up-crossing rate of the mean level",
            sc.zero_upcrossing_rate_hz,
        );
    }
    out
}

/// Mean and standard-deviation histories from output index `first` on:
/// their largest values, the values at the end and the expected extremes.
pub(crate) fn of_stats(s: &Stats, first: usize, channels: &[usize]) -> Vec<Metric> {
    let mut out = Vec::new();
    let (model, mean, std, ext): (&Model, Vec<&[f64]>, Vec<Vec<f64>>, Vec<_>) = match s {
        Stats::Linear(l, _) => (
            &l.model,
            l.mean.iter().map(|m| &m[first..]).collect(),
            l.stds().into_iter().map(|v| v[first..].to_vec()).collect(),
            l.extremes(first),
        ),
        Stats::MonteCarlo(m) => {
            let e = &m.ensemble;
            let std = (0..m.model.channels.len())
                .map(|c| {
                    (first..e.time.len())
                        .map(|t| e.variance(c, t).max(0.0).sqrt())
                        .collect()
                })
                .collect();
            (
                &m.model,
                e.mean.iter().map(|v| &v[first..]).collect(),
                std,
                m.extremes.clone(),
            )
        }
    };
    let fold = |v: &[f64], f: fn(f64, f64) -> f64, init: f64| {
        let x = v.iter().copied().filter(|x| x.is_finite()).fold(init, f);
        x.is_finite().then_some(x)
    };
    for &c in channels {
        let ch = &model.channels[c];
        let (n, u) = (&ch.name, ch.unit.as_str());
        push(
            &mut out,
            format!("{n}.mean_max"),
            u,
            "largest mean",
            fold(mean[c], f64::max, f64::NEG_INFINITY),
        );
        push(
            &mut out,
            format!("{n}.mean_min"),
            u,
            "smallest mean",
            fold(mean[c], f64::min, f64::INFINITY),
        );
        push(
            &mut out,
            format!("{n}.mean_end"),
            u,
            "mean at the end",
            mean[c].last().copied(),
        );
        push(
            &mut out,
            format!("{n}.std_max"),
            u,
            "largest standard deviation",
            fold(&std[c], f64::max, f64::NEG_INFINITY),
        );
        push(
            &mut out,
            format!("{n}.std_end"),
            u,
            "standard deviation at the end",
            std[c].last().copied(),
        );
        let e = ext[c].as_ref();
        push(
            &mut out,
            format!("{n}.expected_max"),
            u,
            "expected largest value (Gaussian level crossings)",
            e.and_then(|e| e.maximum.and_then(|m| m.expected)),
        );
        push(
            &mut out,
            format!("{n}.expected_min"),
            u,
            "expected smallest value (Gaussian level crossings)",
            e.and_then(|e| e.minimum.and_then(|m| m.expected)),
        );
    }
    out
}

/// Natural frequencies and damping: the damped modes (oscillatory, by
/// natural frequency) and the undamped modes with their dominant
/// coordinate.
pub(crate) fn of_modes(r: &ModesResult, count: usize) -> Vec<Metric> {
    let mut out = Vec::new();
    let mut damped: Vec<_> = r
        .modes
        .damped
        .iter()
        .filter(|m| m.kind == trackdyn_linear::modes::ModeKind::Oscillatory)
        .collect();
    damped.sort_by(|a, b| a.natural_frequency_hz.total_cmp(&b.natural_frequency_hz));
    for (k, m) in damped.iter().take(count).enumerate() {
        let k = k + 1;
        push(
            &mut out,
            format!("mode{k}.freq"),
            "Hz",
            "undamped natural frequency |λ|/2π of damped mode k",
            Some(m.natural_frequency_hz),
        );
        push(
            &mut out,
            format!("mode{k}.damped_freq"),
            "Hz",
            "damped frequency |Im λ|/2π",
            Some(m.damped_frequency_hz),
        );
        push(
            &mut out,
            format!("mode{k}.damping_ratio"),
            "1",
            "damping ratio −Re λ/|λ|",
            Some(m.damping_ratio),
        );
    }
    let und = &r.modes.undamped;
    let mut k = 0;
    for (j, &f) in und.frequency_hz.iter().enumerate() {
        if f <= 0.0 {
            continue; // rigid modes
        }
        k += 1;
        if k > count {
            break;
        }
        push(
            &mut out,
            format!("undamped{k}.freq"),
            "Hz",
            "natural frequency of (K, M)",
            Some(f),
        );
        let coord = &r.model.coordinates[r.dominant[j].coordinate].name;
        out.push(Metric {
            name: format!("undamped{k}.dominant"),
            unit: String::new(),
            description: "coordinate with the largest share of the modal mass".into(),
            value: Cell::Text(coord.clone()),
        });
    }
    out
}

/// Per channel the largest FRF magnitude and where it is.
pub(crate) fn of_frf(h: &crate::analysis::frf::Frf, channels: &[usize]) -> Vec<Metric> {
    let mut out = Vec::new();
    for &c in channels {
        let ch = &h.model.channels[c];
        let col = h.response.column(c);
        let best = col
            .iter()
            .enumerate()
            .filter(|(_, z)| z.norm().is_finite())
            .max_by(|a, b| a.1.norm().total_cmp(&b.1.norm()));
        let unit = format!("{}/m", ch.unit);
        push(
            &mut out,
            format!("{}.frf_peak", ch.name),
            &unit,
            "largest FRF magnitude over the frequencies (per metre of profile)",
            best.map(|(_, z)| z.norm()),
        );
        push(
            &mut out,
            format!("{}.frf_peak_freq", ch.name),
            "Hz",
            "frequency of the largest FRF magnitude",
            best.map(|(i, _)| h.frequencies_hz[i]),
        );
    }
    out
}
