//! Engine values as Python objects: histories `[channel][time]` as
//! `(time, channel)` float64 arrays (the layout of `series.csv`), nalgebra
//! matrices as 2-D arrays, summaries as dicts (through `json.loads`, so the
//! keys and numbers are those of the program's JSON files).

use nalgebra::DMatrix;
use num_complex::Complex64;
use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use trackdyn::model::Model;

/// A JSON value as the Python object `json.loads` makes of it.
pub fn json<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(v)
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// Histories `[channel][time]` as a `(time, channel)` array.
pub fn histories<'py>(
    py: Python<'py>,
    values: &[Vec<f64>],
    nt: usize,
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((nt, values.len()), |(t, c)| values[c][t]).into_pyarray(py)
}

/// A vector as a 1-D array.
pub fn vector<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    Array1::from(v.to_vec()).into_pyarray(py)
}

/// A real matrix.
pub fn matrix<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// A complex matrix.
pub fn complex_matrix<'py>(
    py: Python<'py>,
    m: &DMatrix<Complex64>,
) -> Bound<'py, PyArray2<Complex64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// The model's channel names and units into `d` (`channels`, `units`).
pub fn channels(d: &Bound<'_, PyDict>, model: &Model) -> PyResult<()> {
    let names: Vec<&str> = model.channels.iter().map(|c| c.name.as_str()).collect();
    let units: Vec<&str> = model.channels.iter().map(|c| c.unit.as_str()).collect();
    d.set_item("channels", names)?;
    d.set_item("units", units)?;
    Ok(())
}
