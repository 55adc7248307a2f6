//! Parameter sweeps from Python: a [`SweepPlan`] is the base scenario, the
//! sweep specification (the `--param`/`--derive`/`--design` syntax of
//! `trackdyn sweep`) and the analysis at every point. Points run here in
//! parallel ([`SweepPlan::run`]) or one at a time anywhere
//! ([`SweepPlan::run_point`], a Dask task); a point's result travels as a
//! plain tuple `(index, status, error, warnings, metrics)` and the table
//! is made from the tuples in point order, so it does not depend on where
//! or in which order the points ran.

use crate::errors;
use crate::progress::PyProgress;
use crate::scenario::Scenario;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};
use std::sync::Mutex;
use trackdyn::analysis::sweep::{
    self, design::Design, Cell, ColumnKind, Metric, Point, PointAnalysis, PointResult, PointStatus,
    SweepOptions, SweepSpec,
};
use trackdyn::analysis::{frf, loads, stats};
use trackdyn::scenario::Loaded;

/// A point's result as Python values.
type PointTuple = (
    usize,
    String,
    String,
    Vec<String>,
    Vec<(String, String, String, Py<PyAny>)>,
);

/// A sweep: its points and the analysis at each.
#[pyclass(module = "trackdyn._core", frozen)]
pub struct SweepPlan {
    base: Loaded,
    spec: SweepSpec,
    points: Vec<Point>,
    opts: SweepOptions,
    design: String,
}

fn cell_to_py(py: Python<'_>, c: &Cell) -> PyResult<Py<PyAny>> {
    Ok(match c {
        Cell::Float(x) => PyFloat::new(py, *x).into_any().unbind(),
        Cell::Int(i) => i.into_pyobject(py)?.into_any().unbind(),
        Cell::Text(s) => PyString::new(py, s).into_any().unbind(),
        Cell::Bool(b) => PyBool::new(py, *b).to_owned().into_any().unbind(),
        Cell::Missing => py.None(),
    })
}

fn cell_from_py(v: &Bound<'_, PyAny>) -> PyResult<Cell> {
    Ok(if v.is_none() {
        Cell::Missing
    } else if v.is_instance_of::<PyBool>() {
        Cell::Bool(v.extract()?)
    } else if v.is_instance_of::<PyInt>() {
        Cell::Int(v.extract()?)
    } else if v.is_instance_of::<PyFloat>() {
        Cell::Float(v.extract()?)
    } else {
        Cell::Text(v.extract()?)
    })
}

fn to_tuple(py: Python<'_>, r: &PointResult) -> PyResult<PointTuple> {
    let metrics = r
        .metrics
        .iter()
        .map(|m| {
            Ok((
                m.name.clone(),
                m.unit.clone(),
                m.description.clone(),
                cell_to_py(py, &m.value)?,
            ))
        })
        .collect::<PyResult<Vec<_>>>()?;
    Ok((
        r.index,
        r.status.name().to_string(),
        r.error.clone(),
        r.warnings.clone(),
        metrics,
    ))
}

/// A point's result as it comes back from Python.
type TupleIn<'py> = (
    usize,
    String,
    String,
    Vec<String>,
    Vec<(String, String, String, Bound<'py, PyAny>)>,
);

fn from_tuple(t: &Bound<'_, PyAny>) -> PyResult<PointResult> {
    let (index, status, error, warnings, metrics): TupleIn<'_> = t.extract()?;
    let status = PointStatus::from_name(&status).ok_or_else(|| {
        errors::option(format!(
            "point {index}: status `{status}` is not ok, flagged or failed"
        ))
    })?;
    let metrics = metrics
        .into_iter()
        .map(|(name, unit, description, v)| {
            Ok(Metric {
                name,
                unit,
                description,
                value: cell_from_py(&v)?,
            })
        })
        .collect::<PyResult<Vec<_>>>()?;
    Ok(PointResult {
        index,
        status,
        error,
        warnings,
        metrics,
        series: None,
    })
}

fn kind_name(k: ColumnKind) -> &'static str {
    match k {
        ColumnKind::Float => "float",
        ColumnKind::Int => "int",
        ColumnKind::Text => "text",
        ColumnKind::Bool => "bool",
    }
}

/// The analysis of `trackdyn sweep --analysis NAME` with its options
/// checked (the program's rules and messages).
#[allow(clippy::too_many_arguments)]
fn point_analysis(
    name: &str,
    method: &str,
    realisations: usize,
    modes: usize,
    period_m: Option<f64>,
    harmonics: usize,
    (f_min_hz, f_max_hz, points): (f64, f64, usize),
) -> PyResult<PointAnalysis> {
    let bad = |m: String| errors::option(m);
    if period_m.is_some() && name != "modes" {
        return Err(bad(
            "period_m draws a resonance map over modes: it needs analysis=\"modes\"".into(),
        ));
    }
    Ok(match name {
        "run" => PointAnalysis::Run,
        "loads" => PointAnalysis::Loads(loads::LoadsOptions::default()),
        "spectral" => PointAnalysis::Spectral,
        "stats" => {
            let o = stats::StatsOptions {
                method: stats::Method::from_name(method, realisations).map_err(errors::analysis)?,
                between: None,
                skip_s: 0.0,
            };
            o.validate().map_err(errors::analysis)?;
            PointAnalysis::Stats(o)
        }
        "modes" => {
            if !(1..=1000).contains(&modes) {
                return Err(bad(format!("modes must be 1 to 1000, got {modes}")));
            }
            let period = match period_m {
                Some(l) if l > 0.0 && l.is_finite() => {
                    if !(1..=100).contains(&harmonics) {
                        return Err(bad(format!("harmonics must be 1 to 100, got {harmonics}")));
                    }
                    Some((l, harmonics))
                }
                Some(l) => {
                    return Err(bad(format!(
                        "period_m must be a finite length > 0 m, got {l}"
                    )))
                }
                None => None,
            };
            PointAnalysis::Modes {
                count: modes,
                period,
            }
        }
        "frf" => {
            let o = frf::FrfOptions {
                source: frf::FrfSource::FirstPath,
                f_min_hz,
                f_max_hz,
                points,
                speed_m_per_s: None,
            };
            o.validate().map_err(errors::analysis)?;
            PointAnalysis::Frf(o)
        }
        other => {
            return Err(bad(format!(
            "analysis: `{other}` is not an analysis; use run, loads, spectral, stats, modes or frf"
        )))
        }
    })
}

#[pymethods]
impl SweepPlan {
    /// Plans a sweep of `scenario`: `params` are `NAME=VALUES`, `derive`
    /// `KEY=EXPRESSION`, `design` `grid`, `zip`, `lhs:N` or `sobol:N`
    /// (as `trackdyn sweep --param/--derive/--design`).
    #[new]
    #[pyo3(signature = (scenario, params, derive = Vec::new(), design = "grid".to_string(), seed = None,
        analysis = "run".to_string(), channels = Vec::new(), skip_s = 0.0, method = "pem".to_string(),
        realisations = 100, modes = 12, period_m = None, harmonics = 6, f_min_hz = 0.1, f_max_hz = 50.0,
        frf_points = 400))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        scenario: PyRef<'_, Scenario>,
        params: Vec<String>,
        derive: Vec<String>,
        design: String,
        seed: Option<u64>,
        analysis: String,
        channels: Vec<String>,
        skip_s: f64,
        method: String,
        realisations: usize,
        modes: usize,
        period_m: Option<f64>,
        harmonics: usize,
        f_min_hz: f64,
        f_max_hz: f64,
        frf_points: usize,
    ) -> PyResult<Self> {
        let base = scenario.loaded.clone();
        trackdyn::analysis::check_skip(skip_s, &base.scenario.simulation)
            .map_err(errors::analysis)?;
        let file = base.file.clone();
        let sweep_err = |e: sweep::SweepError| {
            let msg = e.to_string();
            match e {
                sweep::SweepError::Key { key, .. } => {
                    errors::raise("ScenarioError", msg, Some(file.clone()), Some(key))
                }
                sweep::SweepError::Values { key, .. }
                | sweep::SweepError::Expression { key, .. } => {
                    errors::raise("OptionError", msg, None, Some(key))
                }
                sweep::SweepError::Design { .. } => errors::raise("OptionError", msg, None, None),
            }
        };
        let d = Design::parse(&design, seed).map_err(sweep_err)?;
        let spec = SweepSpec::parse(&params, &derive, d).map_err(sweep_err)?;
        let points = spec.plan(&base).map_err(sweep_err)?;
        let analysis = point_analysis(
            &analysis,
            &method,
            realisations,
            modes,
            period_m,
            harmonics,
            (f_min_hz, f_max_hz, frf_points),
        )?;
        Ok(Self {
            base,
            spec,
            points,
            opts: SweepOptions {
                analysis,
                channels,
                skip_s,
                keep_series: false,
            },
            design,
        })
    }

    fn __len__(&self) -> usize {
        self.points.len()
    }

    /// Every point's overrides (`key=value` strings), in point order.
    fn overrides(&self) -> Vec<Vec<String>> {
        self.points.iter().map(Point::as_overrides).collect()
    }

    /// The analysis's name (`run`, `stats:pem`, …).
    #[getter]
    fn analysis(&self) -> String {
        self.opts.analysis.name()
    }

    /// Point `index`'s result tuple; a failing point is a result (status
    /// `failed` with its error), never an exception.
    fn run_point(&self, py: Python<'_>, index: usize) -> PyResult<PointTuple> {
        let p = self.points.get(index).ok_or_else(|| {
            errors::option(format!(
                "no point {index} (the sweep has {})",
                self.points.len()
            ))
        })?;
        let r = py.detach(|| sweep::run_point(&self.base, p, &self.opts));
        to_tuple(py, &r)
    }

    /// Every point, in parallel on this machine's threads; the result
    /// tuples in point order.
    #[pyo3(signature = (progress = None))]
    fn run(&self, py: Python<'_>, progress: Option<Py<PyAny>>) -> PyResult<Vec<PointTuple>> {
        let p = PyProgress::new(progress);
        let results = Mutex::new(Vec::with_capacity(self.points.len()));
        let r = py.detach(|| {
            sweep::sweep(
                &self.base,
                &self.points,
                &|_| true,
                &self.opts,
                &p,
                p.cancel(),
                &|r| {
                    if let Ok(mut v) = results.lock() {
                        v.push(r);
                    }
                },
            )
        });
        p.outcome(r)?;
        let mut v = results.into_inner().unwrap_or_default();
        v.sort_by_key(|r| r.index);
        v.iter().map(|r| to_tuple(py, r)).collect()
    }

    /// The results table of `results` (tuples, any order): `columns` as
    /// `(name, unit, kind, description)` and `rows` in point order, and
    /// `summary` (what `sweep.json` records).
    fn table<'py>(
        &self,
        py: Python<'py>,
        results: Vec<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let mut rs = results
            .iter()
            .map(from_tuple)
            .collect::<PyResult<Vec<_>>>()?;
        rs.sort_by_key(|r| r.index);
        let t = sweep::table(&self.spec, &self.points, &rs);
        let d = PyDict::new(py);
        let cols: Vec<(String, String, &str, String)> = t
            .columns
            .iter()
            .map(|c| {
                (
                    c.name.clone(),
                    c.unit.clone(),
                    kind_name(c.kind),
                    c.description.clone(),
                )
            })
            .collect();
        d.set_item("columns", cols)?;
        let rows = t
            .rows
            .iter()
            .map(|r| {
                r.iter()
                    .map(|c| cell_to_py(py, c))
                    .collect::<PyResult<Vec<_>>>()
            })
            .collect::<PyResult<Vec<_>>>()?;
        d.set_item("rows", rows)?;
        let done: std::collections::HashSet<usize> = rs.iter().map(|r| r.index).collect();
        let missing: Vec<usize> = self
            .points
            .iter()
            .map(|p| p.index)
            .filter(|i| !done.contains(i))
            .collect();
        let count = |s: PointStatus| rs.iter().filter(|r| r.status == s).count();
        let b = &self.base;
        let meta = serde_json::json!({
            "trackdyn_version": env!("CARGO_PKG_VERSION"),
            "scenario": { "file": b.file, "name": b.scenario.scenario.name, "sha256": b.hash() },
            "sweep": {
                "parameters": self.spec.parameters.iter().map(|p| serde_json::json!({"name": p.name, "values": p.text, "sets_key": p.is_key()})).collect::<Vec<_>>(),
                "derived": self.spec.derived.iter().map(|d| serde_json::json!({"key": d.key, "expression": d.text})).collect::<Vec<_>>(),
                "design": self.design,
                "analysis": self.opts.analysis.name(),
                "channels": self.opts.channels,
                "statistics_skip_s": self.opts.skip_s,
            },
            "complete": missing.is_empty(),
            "points": {
                "total": self.points.len(),
                "finished": rs.len(),
                "ok": count(PointStatus::Ok),
                "flagged": count(PointStatus::Flagged),
                "failed": count(PointStatus::Failed),
                "missing": missing,
            },
        });
        d.set_item("summary", crate::convert::json(py, &meta)?)?;
        Ok(d)
    }
}
