//! Parameter studies: any scenario key varied over values, ranges or
//! sampled designs ([`design`]), keys derived from the parameters by
//! expressions ([`expr`]) — a speed swept while the length of track
//! covered stays the same, one value on several keys —, every point run
//! by one of the analyses (run, loads, spectral, stats, modes, FRF) in
//! parallel, and the per-point results gathered into one tidy table
//! ([`SweepTable`]: one row per point, parameters then metrics, units per
//! column). A point that fails is a row with its error; the others go on.
//! [`campbell`] turns a sweep of modes over speed into a resonance map.

pub mod campbell;
pub mod design;
pub mod expr;
mod metrics;

use super::{AnalysisError, Cancel, Progress};
use crate::scenario::{get_value, Loaded};
use design::{Design, Values};
use expr::{Expr, Val};
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// A sweep specification that cannot be used; each names the key.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A parameter's values could not be read.
    #[error("--param {key}{}: {message}", if text.is_empty() { String::new() } else { format!("={text}") })]
    Values {
        /// The parameter.
        key: String,
        /// Its values as given.
        text: String,
        /// Why.
        message: String,
    },
    /// The design could not be read or formed.
    #[error("--design {design}: {message}")]
    Design {
        /// The design as given.
        design: String,
        /// Why.
        message: String,
    },
    /// A key does not resolve in the scenario, or its values are refused.
    #[error("sweep key `{key}`: {message}")]
    Key {
        /// The key path.
        key: String,
        /// Why.
        message: String,
    },
    /// A derived key's expression could not be read or evaluated.
    #[error("--derive {key}={text}: {message}")]
    Expression {
        /// The derived key.
        key: String,
        /// The expression as given.
        text: String,
        /// Why.
        message: String,
    },
}

impl From<SweepError> for AnalysisError {
    fn from(e: SweepError) -> Self {
        AnalysisError::invalid(e.to_string())
    }
}

/// One value of the results table.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    /// A number.
    Float(f64),
    /// An integer.
    Int(i64),
    /// Text.
    Text(String),
    /// A truth value.
    Bool(bool),
    /// No value (a failed point, an undefined ratio).
    Missing,
}

impl Cell {
    /// A table cell for a TOML value (arrays and tables as their TOML text).
    pub fn of_toml(v: &toml::Value) -> Cell {
        match v {
            toml::Value::Float(x) => Cell::Float(*x),
            toml::Value::Integer(i) => Cell::Int(*i),
            toml::Value::Boolean(b) => Cell::Bool(*b),
            toml::Value::String(s) => Cell::Text(s.clone()),
            other => Cell::Text(other.to_string()),
        }
    }

    /// The number, for floats and integers.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Cell::Float(x) => Some(*x),
            Cell::Int(i) => Some(*i as f64),
            _ => None,
        }
    }
}

/// One result of a point.
#[derive(Clone, Debug, PartialEq)]
pub struct Metric {
    /// Column name, `CHANNEL.STATISTIC` or `modeK.freq`.
    pub name: String,
    /// SI unit (`1` for ratios, empty for text).
    pub unit: String,
    /// What it is.
    pub description: String,
    /// The value.
    pub value: Cell,
}

/// A varied parameter: a scenario key (a name with `.` or `[`) set
/// directly, or a plain name that derived keys read.
#[derive(Clone, Debug)]
pub struct Parameter {
    /// Key path or variable name.
    pub name: String,
    /// The values as given.
    pub text: String,
    /// The values.
    pub values: Values,
}

impl Parameter {
    /// Whether the parameter is itself a scenario key.
    pub fn is_key(&self) -> bool {
        is_key(&self.name)
    }
}

fn is_key(name: &str) -> bool {
    name.contains('.') || name.contains('[')
}

/// A key set at every point from an expression of the parameters.
#[derive(Clone, Debug)]
pub struct Derived {
    /// The key path (name patterns allowed: `elements.primary_*.k_n_per_m`).
    pub key: String,
    /// The expression as given.
    pub text: String,
    /// The parsed expression.
    pub expr: Expr,
}

/// What is varied and how.
#[derive(Clone, Debug)]
pub struct SweepSpec {
    /// The parameters, in the table's column order.
    pub parameters: Vec<Parameter>,
    /// The derived keys, evaluated in order.
    pub derived: Vec<Derived>,
    /// How the parameters combine.
    pub design: Design,
}

/// One point: its parameter values and every key it sets.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// Position in the design (0-based).
    pub index: usize,
    /// One value per parameter.
    pub parameters: Vec<toml::Value>,
    /// Values of the derived keys, in order.
    pub derived: Vec<toml::Value>,
    /// Every key set, with its value (parameters that are keys, then the
    /// derived keys).
    pub assignments: Vec<(String, toml::Value)>,
}

impl Point {
    /// The assignments as `--set KEY=VALUE` arguments (TOML values).
    pub fn as_overrides(&self) -> Vec<String> {
        self.assignments
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect()
    }
}

impl SweepSpec {
    /// Reads `NAME=VALUES` parameters and `KEY=EXPRESSION` derived keys.
    ///
    /// ```
    /// use trackdyn::analysis::sweep::{design::Design, SweepSpec};
    /// let spec = SweepSpec::parse(
    ///     &["v=10:30:10".into()],
    ///     &["motion.coefficients=[0, v]".into(), "simulation.t_end_s=60 / v".into()],
    ///     Design::Grid,
    /// )?;
    /// let base = trackdyn::scenario::Loaded::built_in("quarter-car", &[])?;
    /// let points = spec.plan(&base)?;
    /// assert_eq!(points.len(), 3);
    /// assert_eq!(points[2].as_overrides()[1], "simulation.t_end_s=2.0");
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn parse(
        params: &[String],
        derived: &[String],
        design: Design,
    ) -> Result<Self, SweepError> {
        let mut parameters = Vec::new();
        for p in params {
            let Some((name, text)) = p.split_once('=') else {
                return Err(SweepError::Values {
                    key: p.clone(),
                    text: String::new(),
                    message: "expected NAME=VALUES, e.g. `motion.coefficients.1=10:40:5`".into(),
                });
            };
            let name = name.trim().to_string();
            if name.is_empty() {
                return Err(SweepError::Values {
                    key: p.clone(),
                    text: text.into(),
                    message: "empty parameter name".into(),
                });
            }
            if parameters.iter().any(|q: &Parameter| q.name == name) {
                return Err(SweepError::Values {
                    key: name,
                    text: text.into(),
                    message: "the parameter is given twice".into(),
                });
            }
            let values = design::parse_values(&name, text)?;
            parameters.push(Parameter {
                name,
                text: text.trim().to_string(),
                values,
            });
        }
        let mut out = Vec::new();
        for d in derived {
            let Some((key, text)) = d.split_once('=') else {
                return Err(SweepError::Expression {
                    key: d.clone(),
                    text: String::new(),
                    message: "expected KEY=EXPRESSION, e.g. `simulation.t_end_s=400/v`".into(),
                });
            };
            let key = key.trim().to_string();
            let expr = expr::parse(text).map_err(|message| SweepError::Expression {
                key: key.clone(),
                text: text.trim().into(),
                message,
            })?;
            if parameters.iter().any(|p| p.name == key) {
                return Err(SweepError::Expression {
                    key,
                    text: text.trim().into(),
                    message: "this key is also a parameter".into(),
                });
            }
            out.push(Derived {
                key,
                text: text.trim().to_string(),
                expr,
            });
        }
        Ok(Self {
            parameters,
            derived: out,
            design,
        })
    }

    /// Every point of the design on `base`, with the keys checked: each
    /// must resolve in the scenario and its first value must be accepted
    /// (an unknown key is an error naming it, not a failed point).
    pub fn plan(&self, base: &Loaded) -> Result<Vec<Point>, SweepError> {
        let values: Vec<(&str, &Values)> = self
            .parameters
            .iter()
            .map(|p| (p.name.as_str(), &p.values))
            .collect();
        let raw = design::points(&values, self.design)?;
        let mut points = Vec::with_capacity(raw.len());
        for (index, params) in raw.into_iter().enumerate() {
            let params: Vec<toml::Value> = params
                .into_iter()
                .zip(&self.parameters)
                .map(|(v, p)| typed_like(base, &p.name, v))
                .collect();
            let mut assignments: Vec<(String, toml::Value)> = self
                .parameters
                .iter()
                .zip(&params)
                .filter(|(p, _)| p.is_key())
                .map(|(p, v)| (p.name.clone(), v.clone()))
                .collect();
            let mut derived = Vec::with_capacity(self.derived.len());
            for d in &self.derived {
                let lookup = |n: &str| -> Option<Val> {
                    if let Some(k) = self.parameters.iter().position(|p| p.name == n) {
                        return to_val(&params[k]);
                    }
                    get_value(&base.value, n).and_then(to_val)
                };
                let v = d
                    .expr
                    .eval(&lookup)
                    .map_err(|message| SweepError::Expression {
                        key: d.key.clone(),
                        text: d.text.clone(),
                        message: format!("at point {index}: {message}"),
                    })?;
                let v = typed_like(base, &d.key, of_val(&v));
                derived.push(v.clone());
                assignments.push((d.key.clone(), v));
            }
            points.push(Point {
                index,
                parameters: params,
                derived,
                assignments,
            });
        }
        if let Some(first) = points.first() {
            for (k, v) in &first.assignments {
                base.with_values(&[(k.clone(), v.clone())])
                    .map_err(|e| SweepError::Key {
                        key: k.clone(),
                        message: match e {
                            // the assignment is the sweep's, not a --set
                            crate::scenario::ScenarioError::Override { message, .. } => message,
                            e => e.to_string(),
                        },
                    })?;
            }
        }
        Ok(points)
    }
}

/// `v` typed like the base scenario's value at `key`: an integral float
/// where the scenario has an integer becomes an integer, an integer where
/// it has a float becomes a float (so the table's columns are typed).
fn typed_like(base: &Loaded, key: &str, v: toml::Value) -> toml::Value {
    let here = if is_key(key) && !key.contains('*') && !key.contains('?') {
        get_value(&base.value, key)
    } else {
        None
    };
    match (here, v) {
        (Some(toml::Value::Integer(_)), toml::Value::Float(x))
            if x.fract() == 0.0 && x.abs() < 9.0e15 =>
        {
            toml::Value::Integer(x as i64)
        }
        (Some(toml::Value::Float(_)), toml::Value::Integer(i)) => toml::Value::Float(i as f64),
        (_, v) => v,
    }
}

fn to_val(v: &toml::Value) -> Option<Val> {
    Some(match v {
        toml::Value::Float(x) => Val::Num(*x),
        toml::Value::Integer(i) => Val::Num(*i as f64),
        toml::Value::String(s) => Val::Text(s.clone()),
        toml::Value::Array(a) => Val::List(a.iter().map(to_val).collect::<Option<_>>()?),
        _ => return None,
    })
}

fn of_val(v: &Val) -> toml::Value {
    match v {
        Val::Num(x) => toml::Value::Float(*x),
        Val::Text(s) => toml::Value::String(s.clone()),
        Val::List(l) => toml::Value::Array(l.iter().map(of_val).collect()),
    }
}

/// The analysis run at every point.
#[derive(Clone, Debug)]
pub enum PointAnalysis {
    /// One time history ([`crate::analysis::run`]); summaries after `skip_s`.
    Run,
    /// Non-linear and linearised runs ([`crate::analysis::loads`]).
    Loads(crate::analysis::loads::LoadsOptions),
    /// Stationary random response ([`crate::analysis::spectral`]).
    Spectral,
    /// Mean and variance histories ([`crate::analysis::stats`]).
    Stats(crate::analysis::stats::StatsOptions),
    /// Modes about static equilibrium: the first `count` of each kind,
    /// and with a track period the modes' geometric gains for its
    /// harmonics ([`campbell`]).
    Modes {
        /// Modes per kind in the table.
        count: usize,
        /// Track period (m) and the number of its harmonics for a
        /// resonance map.
        period: Option<(f64, usize)>,
    },
    /// Frequency response peaks ([`crate::analysis::frf`]).
    Frf(crate::analysis::frf::FrfOptions),
    /// Rainflow fatigue of one run ([`crate::analysis::fatigue`]): cycles,
    /// largest range, damage-equivalent range (per 1000 km) and damage.
    Fatigue(crate::analysis::fatigue::FatigueOptions),
}

impl PointAnalysis {
    /// The name used in summaries (`run`, `loads`, …).
    pub fn name(&self) -> String {
        match self {
            PointAnalysis::Run => "run".into(),
            PointAnalysis::Loads(_) => "loads".into(),
            PointAnalysis::Spectral => "spectral".into(),
            PointAnalysis::Stats(o) => match o.method {
                crate::analysis::stats::Method::MonteCarlo { realisations } => {
                    format!("stats:montecarlo:{realisations}")
                }
                crate::analysis::stats::Method::Linear(m) => format!("stats:{}", m.name()),
            },
            PointAnalysis::Modes { .. } => "modes".into(),
            PointAnalysis::Frf(_) => "frf".into(),
            PointAnalysis::Fatigue(_) => "fatigue".into(),
        }
    }
}

/// Options of a sweep.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    /// The analysis at every point.
    pub analysis: PointAnalysis,
    /// Channels in the table (empty: every channel).
    pub channels: Vec<String>,
    /// The first part of each run left out of the statistics (s).
    pub skip_s: f64,
    /// Keep each point's time histories in its result (`run` and `loads`:
    /// the non-linear run), for per-point output files.
    pub keep_series: bool,
}

impl Default for SweepOptions {
    fn default() -> Self {
        Self {
            analysis: PointAnalysis::Run,
            channels: Vec::new(),
            skip_s: 0.0,
            keep_series: false,
        }
    }
}

/// The time histories of one point.
#[derive(Clone, Debug, PartialEq)]
pub struct PointSeries {
    /// Output times (s).
    pub time: Vec<f64>,
    /// Channel names and units.
    pub channels: Vec<(String, String)>,
    /// Values, `[channel][time]`.
    pub values: Vec<Vec<f64>>,
}

impl PointSeries {
    fn of(model: &crate::model::Model, r: &crate::time_domain::RunResult) -> Self {
        Self {
            time: r.time.clone(),
            channels: model
                .channels
                .iter()
                .map(|c| (c.name.clone(), c.unit.clone()))
                .collect(),
            values: r.values.clone(),
        }
    }
}

/// How a point ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PointStatus {
    /// Finished, no plausibility warning.
    Ok,
    /// Finished with a warning that the result left physics (a contact in
    /// tension or lifting off, a profile overrun, …): see `warnings`.
    Flagged,
    /// Failed: see `error`; no metrics.
    Failed,
}

impl PointStatus {
    /// `ok`, `flagged` or `failed`.
    pub fn name(self) -> &'static str {
        match self {
            PointStatus::Ok => "ok",
            PointStatus::Flagged => "flagged",
            PointStatus::Failed => "failed",
        }
    }

    /// The status of a name written by [`PointStatus::name`].
    pub fn from_name(s: &str) -> Option<Self> {
        Some(match s {
            "ok" => PointStatus::Ok,
            "flagged" => PointStatus::Flagged,
            "failed" => PointStatus::Failed,
            _ => return None,
        })
    }
}

/// The result of one point.
#[derive(Clone, Debug, PartialEq)]
pub struct PointResult {
    /// The point's index.
    pub index: usize,
    /// How it ended.
    pub status: PointStatus,
    /// The error of a failed point.
    pub error: String,
    /// Kinds of the plausibility warnings (`contact_lift_off`, …).
    pub warnings: Vec<String>,
    /// The results (none for a failed point).
    pub metrics: Vec<Metric>,
    /// The time histories, with [`SweepOptions::keep_series`].
    pub series: Option<PointSeries>,
}

/// The analysis of one point. Never fails: an error (a value the scenario
/// refuses, a divergent run, even a panic) is the point's result.
pub fn run_point(base: &Loaded, point: &Point, opts: &SweepOptions) -> PointResult {
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| analyse(base, point, opts)));
    let failed = |error: String| PointResult {
        index: point.index,
        status: PointStatus::Failed,
        error,
        warnings: Vec::new(),
        metrics: Vec::new(),
        series: None,
    };
    match r {
        Ok(Ok((metrics, warnings, series))) => {
            let kinds: Vec<String> = warnings.iter().map(|w| w.kind().to_string()).collect();
            PointResult {
                index: point.index,
                status: if kinds.is_empty() {
                    PointStatus::Ok
                } else {
                    PointStatus::Flagged
                },
                error: String::new(),
                warnings: kinds,
                metrics,
                series,
            }
        }
        Ok(Err(e)) => failed(e),
        Err(p) => failed(format!(
            "internal error: {}",
            p.downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "panic".into())
        )),
    }
}

type Analysed = (
    Vec<Metric>,
    Vec<crate::postprocess::plausibility::Warning>,
    Option<PointSeries>,
);

fn analyse(base: &Loaded, point: &Point, opts: &SweepOptions) -> Result<Analysed, String> {
    use super::NoProgress;
    let loaded = base
        .with_values(&point.assignments)
        .map_err(|e| e.to_string())?;
    let msg = |e: AnalysisError| e.to_string();
    let never = Cancel::NEVER;
    let skip = opts.skip_s;
    Ok(match &opts.analysis {
        PointAnalysis::Run | PointAnalysis::Fatigue(_) => {
            let r = super::run::run(
                &loaded,
                &super::run::RunOptions { skip_s: skip },
                &NoProgress,
                never,
            )
            .map_err(msg)?;
            let ch = metrics::channel_indices(&r.model, &opts.channels)?;
            let series = opts
                .keep_series
                .then(|| PointSeries::of(&r.model, &r.result));
            let m = match &opts.analysis {
                PointAnalysis::Fatigue(o) => metrics::of_fatigue(&r, &ch, o).map_err(msg)?,
                _ => metrics::of_run(&r, &ch),
            };
            (m, r.warnings, series)
        }
        PointAnalysis::Loads(o) => {
            let o = super::loads::LoadsOptions {
                skip_s: skip,
                ..o.clone()
            };
            let l = super::loads::loads(&loaded, &o, &NoProgress, never).map_err(msg)?;
            let ch = metrics::channel_indices(&l.model, &opts.channels)?;
            let series = opts
                .keep_series
                .then(|| PointSeries::of(&l.model, &l.nonlinear));
            (metrics::of_loads(&l, &ch), l.warnings, series)
        }
        PointAnalysis::Spectral => {
            let s = super::spectral::spectral(&loaded).map_err(msg)?;
            let ch = metrics::channel_indices(&s.model, &opts.channels)?;
            (metrics::of_spectral(&s, &ch), s.warnings, None)
        }
        PointAnalysis::Stats(o) => {
            let o = super::stats::StatsOptions {
                skip_s: skip,
                ..o.clone()
            };
            let s = super::stats::stats(&loaded, &o, &NoProgress, never).map_err(msg)?;
            let (model, time, warnings) = match &s {
                super::stats::Stats::Linear(l, _) => (&l.model, &l.time, l.warnings.clone()),
                super::stats::Stats::MonteCarlo(m) => {
                    (&m.model, &m.ensemble.time, m.warnings.clone())
                }
            };
            let first = super::first_index(time, loaded.scenario.simulation.t_start_s, skip);
            let ch = metrics::channel_indices(model, &opts.channels)?;
            (metrics::of_stats(&s, first, &ch), warnings, None)
        }
        PointAnalysis::Modes { count, period } => {
            let m = super::modes::modes(&loaded).map_err(msg)?;
            let mut out = metrics::of_modes(&m, *count);
            if let Some((period_m, harmonics)) = *period {
                out.extend(campbell::gains(
                    &m.model,
                    &m.linear,
                    &m.modes.undamped,
                    *count,
                    period_m,
                    harmonics,
                ));
            }
            (out, m.warnings, None)
        }
        PointAnalysis::Frf(o) => {
            let h = super::frf::frf(&loaded, o, &NoProgress, never).map_err(msg)?;
            let ch = metrics::channel_indices(&h.model, &opts.channels)?;
            (metrics::of_frf(&h, &ch), h.warnings, None)
        }
    })
}

/// Runs `points` (those `pending` says are still to do) in parallel over
/// the machine's threads, handing every result to `done` as it finishes
/// (in any order; each result is the same whatever the thread count).
/// Stops starting points once `cancel` is raised and then returns
/// [`AnalysisError::Cancelled`] after the running ones finished.
pub fn sweep(
    base: &Loaded,
    points: &[Point],
    pending: &(dyn Fn(usize) -> bool + Sync),
    opts: &SweepOptions,
    progress: &dyn Progress,
    cancel: Cancel,
    done: &(dyn Fn(PointResult) + Sync),
) -> Result<(), AnalysisError> {
    let todo: Vec<&Point> = points.iter().filter(|p| pending(p.index)).collect();
    let finished = AtomicU64::new(0);
    progress.start("points", todo.len() as u64);
    todo.par_iter().with_max_len(1).for_each(|p| {
        if cancel.is_cancelled() {
            return;
        }
        let r = run_point(base, p, opts);
        done(r);
        progress.advance(finished.fetch_add(1, Ordering::Relaxed) + 1);
    });
    progress.finish();
    cancel.check()
}

/// The kind of a table column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColumnKind {
    /// Numbers.
    Float,
    /// Integers.
    Int,
    /// Text.
    Text,
    /// Truth values.
    Bool,
}

/// A column of the results table.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// Name (no unit in it).
    pub name: String,
    /// SI unit (`1` for ratios, empty for text and counts).
    pub unit: String,
    /// Kind of the values.
    pub kind: ColumnKind,
    /// What it holds.
    pub description: String,
}

/// One row per point: `point`, `status`, `error`, `warnings`, the
/// parameters, the derived keys, then the metrics (in the order the
/// lowest-numbered finished point gives them).
#[derive(Clone, Debug, PartialEq)]
pub struct SweepTable {
    /// The columns.
    pub columns: Vec<Column>,
    /// The rows, by point index.
    pub rows: Vec<Vec<Cell>>,
}

/// Columns before the parameters.
pub const FIXED_COLUMNS: usize = 4;

fn kind_of(v: &toml::Value) -> ColumnKind {
    match v {
        toml::Value::Float(_) => ColumnKind::Float,
        toml::Value::Integer(_) => ColumnKind::Int,
        toml::Value::Boolean(_) => ColumnKind::Bool,
        _ => ColumnKind::Text,
    }
}

/// Number of columns that describe the point (fixed, parameters, derived).
pub fn point_columns(spec: &SweepSpec) -> usize {
    FIXED_COLUMNS + spec.parameters.len() + spec.derived.len()
}

/// The table of the points with results, sorted by index.
pub fn table(spec: &SweepSpec, points: &[Point], results: &[PointResult]) -> SweepTable {
    let mut columns = vec![
        Column {
            name: "point".into(),
            unit: String::new(),
            kind: ColumnKind::Int,
            description: "index of the point in the design (0-based)".into(),
        },
        Column {
            name: "status".into(),
            unit: String::new(),
            kind: ColumnKind::Text,
            description: "ok | flagged (a plausibility warning: results left physics) | failed"
                .into(),
        },
        Column {
            name: "error".into(),
            unit: String::new(),
            kind: ColumnKind::Text,
            description: "why the point failed (empty otherwise)".into(),
        },
        Column {
            name: "warnings".into(),
            unit: String::new(),
            kind: ColumnKind::Text,
            description: "kinds of the plausibility warnings, separated by spaces".into(),
        },
    ];
    // a column's kind from the values: mixed numbers are floats, anything else text
    let kind = |vals: &mut dyn Iterator<Item = &toml::Value>| {
        let kinds: Vec<ColumnKind> = vals.map(kind_of).collect();
        match kinds.first() {
            Some(&k) if kinds.iter().all(|&x| x == k) => k,
            _ if kinds
                .iter()
                .all(|k| matches!(k, ColumnKind::Float | ColumnKind::Int)) =>
            {
                ColumnKind::Float
            }
            _ => ColumnKind::Text,
        }
    };
    for (j, p) in spec.parameters.iter().enumerate() {
        columns.push(Column {
            name: p.name.clone(),
            unit: unit_of_key(&p.name),
            kind: kind(&mut points.iter().map(|pt| &pt.parameters[j])),
            description: format!("parameter: {}", p.text),
        });
    }
    for (j, d) in spec.derived.iter().enumerate() {
        columns.push(Column {
            name: d.key.clone(),
            unit: unit_of_key(&d.key),
            kind: kind(&mut points.iter().map(|pt| &pt.derived[j])),
            description: format!("derived: {}", d.text),
        });
    }
    let mut sorted: Vec<&PointResult> = results.iter().collect();
    sorted.sort_by_key(|r| r.index);
    let mut metric_names: Vec<String> = Vec::new();
    for r in &sorted {
        for m in &r.metrics {
            if !metric_names.contains(&m.name) {
                metric_names.push(m.name.clone());
                columns.push(Column {
                    name: m.name.clone(),
                    unit: m.unit.clone(),
                    kind: match m.value {
                        Cell::Text(_) => ColumnKind::Text,
                        Cell::Int(_) => ColumnKind::Int,
                        Cell::Bool(_) => ColumnKind::Bool,
                        _ => ColumnKind::Float,
                    },
                    description: m.description.clone(),
                });
            }
        }
    }
    let cast = |c: Cell, k: ColumnKind| match (c, k) {
        (Cell::Int(i), ColumnKind::Float) => Cell::Float(i as f64),
        (Cell::Missing, _) => Cell::Missing,
        (c @ (Cell::Float(_) | Cell::Int(_) | Cell::Bool(_)), ColumnKind::Text) => {
            Cell::Text(match c {
                Cell::Float(x) => x.to_string(),
                Cell::Int(i) => i.to_string(),
                Cell::Bool(b) => b.to_string(),
                _ => unreachable!(),
            })
        }
        (c, _) => c,
    };
    let rows = sorted
        .iter()
        .map(|r| {
            let pt = points.iter().find(|p| p.index == r.index);
            let mut row = vec![
                Cell::Int(r.index as i64),
                Cell::Text(r.status.name().into()),
                Cell::Text(r.error.clone()),
                Cell::Text(r.warnings.join(" ")),
            ];
            let n_par = spec.parameters.len() + spec.derived.len();
            match pt {
                Some(pt) => {
                    for (k, v) in pt.parameters.iter().chain(&pt.derived).enumerate() {
                        row.push(cast(Cell::of_toml(v), columns[FIXED_COLUMNS + k].kind));
                    }
                }
                None => row.extend(std::iter::repeat_n(Cell::Missing, n_par)),
            }
            for (k, name) in metric_names.iter().enumerate() {
                let col = &columns[FIXED_COLUMNS + n_par + k];
                let v = r
                    .metrics
                    .iter()
                    .find(|m| &m.name == name)
                    .map(|m| m.value.clone());
                row.push(cast(v.unwrap_or(Cell::Missing), col.kind));
            }
            row
        })
        .collect();
    SweepTable { columns, rows }
}

/// The unit a scenario key carries in its name, by the project's
/// convention of unit words at the end (`stiffness_n_per_m` → `N/m`,
/// `damping_n_s_per_m` → `N s/m`, `a_prime_m2_per_rad_per_m` →
/// `m^2/(rad/m)`, `t_end_s` → `s`); empty when it says none.
pub fn unit_of_key(key: &str) -> String {
    let last = key.rsplit('.').next().unwrap_or(key);
    let last = last.split('[').next().unwrap_or(last);
    let unit = |t: &str| -> Option<&'static str> {
        Some(match t {
            "m" => "m",
            "s" => "s",
            "n" => "N",
            "kg" => "kg",
            "rad" => "rad",
            "hz" => "Hz",
            "pa" => "Pa",
            "w" => "W",
            "nm" => "N m",
            "mm" => "mm",
            "km" => "km",
            "h" => "h",
            "deg" => "deg",
            "m2" => "m^2",
            "m3" => "m^3",
            "s2" => "s^2",
            "rad2" => "rad^2",
            "cycles" | "cycle" => "cycles",
            _ => return None,
        })
    };
    let tokens: Vec<&str> = last.split('_').collect();
    // the longest tail of unit words joined by `per`, not starting with `per`
    let valid = |tail: &[&str]| {
        !tail.is_empty()
            && tail[0] != "per"
            && tail[tail.len() - 1] != "per"
            && tail.iter().all(|t| *t == "per" || unit(t).is_some())
            && !tail.windows(2).any(|w| w[0] == "per" && w[1] == "per")
    };
    // a quantity word must remain in front (`length_m`, not `m`)
    let Some(start) = (1..tokens.len()).find(|&k| valid(&tokens[k..])) else {
        return String::new();
    };
    let groups: Vec<String> = tokens[start..]
        .split(|t| *t == "per")
        .map(|g| {
            g.iter()
                .filter_map(|t| unit(t))
                .collect::<Vec<_>>()
                .join(" ")
        })
        .collect();
    match groups.as_slice() {
        [one] => one.clone(),
        [num, rest @ ..]
            if rest.len() == 2 && (rest[0] == "rad" || rest[0] == "cycles") && rest[1] == "m" =>
        {
            format!("{num}/({}/m)", rest[0])
        }
        [num, rest @ ..] => {
            let den: Vec<String> = rest
                .iter()
                .map(|g| {
                    if g.contains(' ') {
                        format!("({g})")
                    } else {
                        g.clone()
                    }
                })
                .collect();
            format!("{num}/{}", den.join("/"))
        }
        [] => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_from_key_names() {
        assert_eq!(unit_of_key("elements.susp.k_n_per_m"), "N/m");
        assert_eq!(unit_of_key("simulation.t_end_s"), "s");
        assert_eq!(unit_of_key("v"), "");
        assert_eq!(unit_of_key("bodies.car.mass_kg"), "kg");
        assert_eq!(unit_of_key("elements.d.damping_n_s_per_m"), "N s/m");
        assert_eq!(
            unit_of_key("paths.*.roughness.a_prime_m2_per_rad_per_m"),
            "m^2/(rad/m)"
        );
        assert_eq!(unit_of_key("gravity_m_per_s2"), "m/s^2");
        assert_eq!(unit_of_key("bodies.b.pitch_inertia_kg_m2"), "kg m^2");
        assert_eq!(unit_of_key("motion.coefficients.1"), "");
        assert_eq!(unit_of_key("ratio"), "");
        assert_eq!(unit_of_key("m"), "");
    }
}
