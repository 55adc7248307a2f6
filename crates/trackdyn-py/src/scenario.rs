//! Scenarios from a file, a built-in preset, TOML text or a Python dict,
//! with `--set`-style overrides (`key.path=value`). A scenario travels (to
//! Dask workers, through pickle) as its resolved TOML text, its file label
//! and its base folder, and is read back to the same tree and hash.

use crate::errors;
use pyo3::prelude::*;
use std::path::PathBuf;
use trackdyn::scenario::{Loaded, ScenarioError};

/// A loaded scenario: the resolved TOML tree (includes merged, overrides
/// applied), checked against the scenario format.
#[pyclass(module = "trackdyn._core", frozen)]
#[derive(Clone)]
pub struct Scenario {
    pub loaded: Loaded,
}

fn top_level(file: &str, message: String) -> ScenarioError {
    ScenarioError::Invalid {
        file: file.to_string(),
        path: "(top level)".into(),
        message,
    }
}

#[pymethods]
impl Scenario {
    /// Read a scenario file; `overrides` are `key.path=value` strings.
    #[staticmethod]
    #[pyo3(signature = (path, overrides = Vec::new()))]
    fn from_file(py: Python<'_>, path: PathBuf, overrides: Vec<String>) -> PyResult<Self> {
        py.detach(|| Loaded::from_file(&path, &overrides))
            .map(|loaded| Self { loaded })
            .map_err(errors::scenario)
    }

    /// A built-in scenario (see `presets()`).
    #[staticmethod]
    #[pyo3(signature = (name, overrides = Vec::new()))]
    fn preset(name: &str, overrides: Vec<String>) -> PyResult<Self> {
        Loaded::built_in(name, &overrides)
            .map(|loaded| Self { loaded })
            .map_err(errors::scenario)
    }

    /// Scenario TOML text; `file` names it in messages, `base_dir` is the
    /// folder its relative files (includes, CSV profiles) are read from.
    #[staticmethod]
    #[pyo3(signature = (text, overrides = Vec::new(), file = "<string>".to_string(), base_dir = PathBuf::from(".")))]
    fn from_toml(
        text: &str,
        overrides: Vec<String>,
        file: String,
        base_dir: PathBuf,
    ) -> PyResult<Self> {
        Loaded::from_str(text, &file, base_dir, &overrides)
            .map(|loaded| Self { loaded })
            .map_err(errors::scenario)
    }

    /// A scenario from a Python dict (nested dicts and lists of numbers,
    /// strings and booleans, as the TOML file would read).
    #[staticmethod]
    #[pyo3(signature = (data, overrides = Vec::new(), file = "<dict>".to_string(), base_dir = PathBuf::from(".")))]
    fn from_dict(
        py: Python<'_>,
        data: Bound<'_, PyAny>,
        overrides: Vec<String>,
        file: String,
        base_dir: PathBuf,
    ) -> PyResult<Self> {
        let kwargs = pyo3::types::PyDict::new(py);
        kwargs.set_item("allow_nan", false)?;
        let json: String = py
            .import("json")?
            .call_method("dumps", (data,), Some(&kwargs))
            .map_err(|e| {
                errors::scenario(top_level(
                    &file,
                    format!("not a scenario of numbers, strings, booleans, lists and dicts: {e}"),
                ))
            })?
            .extract()?;
        let text = json_to_toml(&json).map_err(|m| errors::scenario(top_level(&file, m)))?;
        Self::from_toml(&text, overrides, file, base_dir)
    }

    /// The same scenario from its resolved text (what `__reduce__` sends).
    #[staticmethod]
    fn _from_text(text: &str, file: String, base_dir: PathBuf) -> PyResult<Self> {
        Self::from_toml(text, Vec::new(), file, base_dir)
    }

    /// This scenario with more `key.path=value` overrides.
    fn with_overrides(&self, overrides: Vec<String>) -> PyResult<Self> {
        Loaded::from_str(
            &self.to_toml()?,
            &self.loaded.file,
            self.loaded.base_dir.clone(),
            &overrides,
        )
        .map(|loaded| Self { loaded })
        .map_err(errors::scenario)
    }

    /// The resolved scenario as TOML text.
    fn to_toml(&self) -> PyResult<String> {
        toml::to_string(&self.loaded.value)
            .map_err(|e| errors::scenario(top_level(&self.loaded.file, e.to_string())))
    }

    /// The resolved scenario as JSON text (`json.loads` gives the dict).
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.loaded.value)
            .map_err(|e| errors::scenario(top_level(&self.loaded.file, e.to_string())))
    }

    /// The value at a key path (`bodies.body.mass_kg`) as JSON text, or
    /// None where the path does not resolve.
    fn get_json(&self, key: &str) -> Option<String> {
        trackdyn::scenario::get_value(&self.loaded.value, key)
            .and_then(|v| serde_json::to_string(v).ok())
    }

    /// Where the scenario came from (`<built-in NAME>` for presets).
    #[getter]
    fn file(&self) -> String {
        self.loaded.file.clone()
    }

    /// Folder of its relative files.
    #[getter]
    fn base_dir(&self) -> String {
        self.loaded.base_dir.display().to_string()
    }

    /// `scenario.name`.
    #[getter]
    fn name(&self) -> String {
        self.loaded.scenario.scenario.name.clone()
    }

    /// SHA-256 (hex) of the resolved scenario and the files it reads.
    #[getter]
    fn sha256(&self) -> String {
        self.loaded.hash()
    }

    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (String, String, String))> {
        let me = slf.get();
        let ctor = slf.get_type().getattr("_from_text")?;
        Ok((ctor, (me.to_toml()?, me.file(), me.base_dir())))
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(file={:?}, name={:?}, sha256={:?})",
            self.loaded.file,
            self.loaded.scenario.scenario.name,
            &self.loaded.hash()[..12]
        )
    }
}

/// JSON text of a table as TOML text.
fn json_to_toml(json: &str) -> Result<String, String> {
    let v: serde_json::Value = serde_json::from_str(json).map_err(|e| e.to_string())?;
    if !v.is_object() {
        return Err("a scenario is a dict of tables and keys".into());
    }
    let t = toml::Value::try_from(v).map_err(|e| {
        format!("cannot be written as TOML ({e}); None is not a TOML value: leave the key out")
    })?;
    toml::to_string(&t).map_err(|e| e.to_string())
}

/// The built-in scenarios: `(name, title)` pairs.
#[pyfunction]
pub fn presets() -> Vec<(String, String)> {
    trackdyn::presets::BUILT_IN
        .iter()
        .map(|p| {
            let title = Loaded::built_in(p.0, &[])
                .map(|l| l.scenario.scenario.name)
                .unwrap_or_default();
            (p.0.to_string(), title)
        })
        .collect()
}
