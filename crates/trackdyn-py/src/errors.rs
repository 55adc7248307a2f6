//! Engine errors as Python exceptions: the classes live in
//! `trackdyn.errors` (one base `TrackdynError`; `ScenarioError` with the
//! file and key path, `NumericalError`, `TrackdynIOError`, `OptionError`,
//! `CancelledError`), so they can carry attributes and be caught by
//! `except`. The message is the whole chain the program prints
//! (`context: cause`).

use pyo3::prelude::*;
use trackdyn::analysis::AnalysisError;
use trackdyn::scenario::ScenarioError;

/// The exception class, file and key path of an error.
fn classify(e: &AnalysisError) -> (&'static str, Option<String>, Option<String>) {
    match e {
        AnalysisError::Scenario(s) => scenario_class(s),
        AnalysisError::Model(_) => ("NumericalError", None, None),
        AnalysisError::Step { source, .. } => classify(source),
        AnalysisError::Invalid(_) | AnalysisError::Design(_) => ("OptionError", None, None),
        AnalysisError::Cancelled => ("CancelledError", None, None),
    }
}

fn scenario_class(s: &ScenarioError) -> (&'static str, Option<String>, Option<String>) {
    match s {
        ScenarioError::Read { file, .. } => ("TrackdynIOError", Some(file.clone()), None),
        ScenarioError::Syntax { file, .. } => ("ScenarioError", Some(file.clone()), None),
        ScenarioError::Invalid { file, path, .. } => {
            ("ScenarioError", Some(file.clone()), Some(path.clone()))
        }
        ScenarioError::Override { assignment, .. } => {
            let key = assignment.split('=').next().unwrap_or_default().trim();
            ("ScenarioError", None, Some(key.to_string()))
        }
    }
}

/// The message with its causes, as the program prints it.
fn chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut cur = e.source();
    while let Some(c) = cur {
        let m = c.to_string();
        if !s.ends_with(&m) {
            s.push_str(": ");
            s.push_str(&m);
        }
        cur = c.source();
    }
    s
}

/// An instance of `trackdyn.errors.<class>(message, file, key_path)`.
pub fn raise(class: &str, message: String, file: Option<String>, key: Option<String>) -> PyErr {
    Python::attach(|py| {
        let made = py
            .import("trackdyn.errors")
            .and_then(|m| m.getattr(class))
            .and_then(|c| c.call1((message.clone(), file, key)));
        match made {
            Ok(obj) => PyErr::from_value(obj),
            Err(e) => e,
        }
    })
}

/// The Python exception of an analysis error.
pub fn analysis(e: AnalysisError) -> PyErr {
    let (class, file, key) = classify(&e);
    raise(class, chain(&e), file, key)
}

/// The Python exception of a scenario error.
pub fn scenario(e: ScenarioError) -> PyErr {
    analysis(AnalysisError::Scenario(e))
}

/// An `OptionError` (an argument out of range).
pub fn option(message: impl Into<String>) -> PyErr {
    raise("OptionError", message.into(), None, None)
}

/// A `NumericalError` from an engine error that is not an analysis error.
pub fn numerical(e: &dyn std::error::Error) -> PyErr {
    raise("NumericalError", chain(e), None, None)
}
