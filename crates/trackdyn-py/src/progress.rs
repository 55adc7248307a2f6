//! Progress of an analysis reported to a Python callback
//! `callback(phase, done, total)` while the GIL is released: the engine
//! calls [`PyProgress`] from its threads, which takes the GIL at most every
//! [`INTERVAL`] (and at each phase's start and end), checks for Ctrl-C and
//! calls the callback. An exception in the callback (or a
//! `KeyboardInterrupt`) raises the cancellation flag; the analysis stops at
//! its next check and the exception is raised in its place.

use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};
use trackdyn::analysis::{AnalysisError, Cancel, Progress};

/// Least time between two calls into Python.
const INTERVAL: Duration = Duration::from_millis(100);

struct Phase {
    what: String,
    total: u64,
    last: Option<Instant>,
}

/// A [`Progress`] that calls a Python callable.
pub struct PyProgress {
    callback: Option<Py<PyAny>>,
    phase: Mutex<Phase>,
    error: Mutex<Option<PyErr>>,
    flag: AtomicBool,
}

impl PyProgress {
    /// Reports to `callback` (none: only Ctrl-C is watched).
    pub fn new(callback: Option<Py<PyAny>>) -> Self {
        Self {
            callback,
            phase: Mutex::new(Phase {
                what: String::new(),
                total: 0,
                last: None,
            }),
            error: Mutex::new(None),
            flag: AtomicBool::new(false),
        }
    }

    /// The cancellation token raised by a failed callback.
    pub fn cancel(&self) -> Cancel<'_> {
        Cancel::new(&self.flag)
    }

    fn report(&self, done: u64, force: bool) {
        let (what, total) = {
            let Ok(mut p) = self.phase.lock() else { return };
            let now = Instant::now();
            if !force && p.last.is_some_and(|t| now.duration_since(t) < INTERVAL) {
                return;
            }
            p.last = Some(now);
            (p.what.clone(), p.total)
        };
        Python::attach(|py| {
            let r = py.check_signals().and_then(|()| match &self.callback {
                Some(cb) => cb.call1(py, (what, done, total)).map(drop),
                None => Ok(()),
            });
            if let Err(e) = r {
                self.fail(e);
            }
        });
    }

    fn fail(&self, e: PyErr) {
        if let Ok(mut slot) = self.error.lock() {
            slot.get_or_insert(e);
        }
        self.flag.store(true, Ordering::Relaxed);
    }

    /// The callback's exception, if it raised one.
    pub fn take_error(&self) -> Option<PyErr> {
        self.error.lock().ok().and_then(|mut e| e.take())
    }

    /// The Python error of a finished analysis: the callback's exception
    /// before the engine's (a `Cancelled` it caused).
    pub fn outcome<T>(&self, r: Result<T, AnalysisError>) -> PyResult<T> {
        if let Some(e) = self.take_error() {
            return Err(e);
        }
        r.map_err(crate::errors::analysis)
    }
}

impl Progress for PyProgress {
    fn start(&self, what: &str, total: u64) {
        if let Ok(mut p) = self.phase.lock() {
            p.what = what.to_string();
            p.total = total;
            p.last = None;
        }
        self.report(0, true);
    }
    fn advance(&self, done: u64) {
        self.report(done, false);
    }
    fn finish(&self) {
        let total = self.phase.lock().map(|p| p.total).unwrap_or(0);
        self.report(total, true);
    }
}
