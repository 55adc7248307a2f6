//! Monte Carlo ensembles computed in pieces: [`realisations`] runs a range
//! of realisations (a Dask task), returning their histories; an
//! [`EnsembleBuilder`] on the client merges them in realisation order
//! ([`Ensemble::push`], Welford's sequential updates), so the result is bit
//! for bit that of `stats(method="montecarlo")` on one machine, whatever ran
//! where. Histories travel as float64 arrays, exact.

use crate::analyses::montecarlo_dict;
use crate::errors;
use crate::scenario::Scenario;
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray1, PyArray3, PyReadonlyArray1, PyReadonlyArray3};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use trackdyn::analysis::stats::montecarlo::{from_ensemble, preflight};
use trackdyn::model::Model;
use trackdyn::postprocess::plausibility::Warning;
use trackdyn::random::montecarlo::{realisation, Ensemble};
use trackdyn::scenario::Loaded;

/// Output times and histories `(realisation, channel, time)`.
type Histories<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray3<f64>>);

/// Realisations `start..stop` of the ensemble of `scenario`, one after the
/// other on the calling thread: the output times `(time,)` and the
/// histories `(realisation, channel, time)`.
#[pyfunction]
pub fn realisations<'py>(
    py: Python<'py>,
    scenario: PyRef<'_, Scenario>,
    start: u64,
    stop: u64,
) -> PyResult<Histories<'py>> {
    if stop <= start {
        return Err(errors::option(format!(
            "realisations {start}..{stop}: the range is empty"
        )));
    }
    let loaded = scenario.loaded.clone();
    let runs = py.detach(|| {
        (start..stop)
            .map(|k| realisation(&loaded, k))
            .collect::<Result<Vec<_>, _>>()
    });
    let runs = runs.map_err(|e| errors::numerical(&e))?;
    let time = runs[0].time.clone();
    let (nc, nt) = (runs[0].values.len(), time.len());
    let a = Array3::from_shape_fn((runs.len(), nc, nt), |(k, c, t)| runs[k].values[c][t]);
    Ok((
        numpy::ndarray::Array1::from(time).into_pyarray(py),
        a.into_pyarray(py),
    ))
}

/// Merges realisations pushed in order into the ensemble statistics of
/// `realisations` realisations of `scenario`.
#[pyclass(module = "trackdyn._core")]
pub struct EnsembleBuilder {
    loaded: Loaded,
    realisations: usize,
    skip_s: f64,
    model: Option<Model>,
    warnings: Vec<Warning>,
    ensemble: Option<Ensemble>,
    next: u64,
}

#[pymethods]
impl EnsembleBuilder {
    /// Checks the scenario and the options as `stats` does before it runs.
    #[new]
    #[pyo3(signature = (scenario, realisations, skip_s = 0.0))]
    fn new(
        py: Python<'_>,
        scenario: PyRef<'_, Scenario>,
        realisations: usize,
        skip_s: f64,
    ) -> PyResult<Self> {
        let loaded = scenario.loaded.clone();
        let (model, warnings) = py
            .detach(|| preflight(&loaded, realisations, skip_s))
            .map_err(errors::analysis)?;
        Ok(Self {
            loaded,
            realisations,
            skip_s,
            model: Some(model),
            warnings,
            ensemble: None,
            next: 0,
        })
    }

    /// The next realisation the ensemble expects.
    #[getter]
    fn next(&self) -> u64 {
        self.next
    }

    /// Merge realisations `start, start + 1, …` (`values` as
    /// [`realisations`] returns them); `start` must be [`Self::next`].
    fn push(
        &mut self,
        py: Python<'_>,
        start: u64,
        time: PyReadonlyArray1<'_, f64>,
        values: PyReadonlyArray3<'_, f64>,
    ) -> PyResult<()> {
        if start != self.next {
            return Err(errors::option(format!(
                "realisation {start} pushed where {} is next: push in realisation order",
                self.next
            )));
        }
        let v = values.as_array();
        let (k, nc, nt) = v.dim();
        if self.next as usize + k > self.realisations {
            return Err(errors::option(format!(
                "{} realisations pushed into an ensemble of {}",
                self.next as usize + k,
                self.realisations
            )));
        }
        let t = time.as_array().to_vec();
        if t.len() != nt {
            return Err(errors::option(format!(
                "{} output times for histories of {nt}",
                t.len()
            )));
        }
        let rows: Vec<Vec<Vec<f64>>> = (0..k)
            .map(|r| {
                (0..nc)
                    .map(|c| v.slice(numpy::ndarray::s![r, c, ..]).to_vec())
                    .collect()
            })
            .collect();
        let ensemble = &mut self.ensemble;
        py.detach(|| {
            if ensemble.is_none() {
                *ensemble = Some(Ensemble::new(t, nc)?);
            }
            let e = ensemble.as_mut().expect("made above");
            if e.time.len() != nt || e.mean.len() != nc {
                return Err(trackdyn::ModelError::Unsupported {
                    method: "montecarlo",
                    reason: format!(
                        "histories of {nc} channels x {nt} times pushed into an ensemble of {} x {}",
                        e.mean.len(),
                        e.time.len()
                    ),
                });
            }
            for r in &rows {
                e.push(r)?;
            }
            Ok(())
        })
        .map_err(|e| errors::numerical(&e))?;
        self.next += k as u64;
        Ok(())
    }

    /// The statistics once every realisation is in: the dict of
    /// `stats(method="montecarlo")`.
    fn finish<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        if self.next as usize != self.realisations {
            return Err(errors::option(format!(
                "the ensemble has {} of its {} realisations",
                self.next, self.realisations
            )));
        }
        let (Some(model), Some(e)) = (self.model.take(), self.ensemble.take()) else {
            return Err(errors::option("the ensemble was finished already"));
        };
        let s = from_ensemble(
            &self.loaded,
            model,
            std::mem::take(&mut self.warnings),
            e,
            self.skip_s,
        );
        montecarlo_dict(py, &self.loaded, &s, self.realisations)
    }
}
