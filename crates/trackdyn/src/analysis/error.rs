//! The error of the analyses: the engine's scenario and model errors, a
//! step of an analysis that failed (with what it was doing), options out of
//! range, and cancellation.

use crate::scenario::ScenarioError;
use crate::ModelError;

/// Why an analysis stopped.
///
/// The messages are those the `trackdyn` program prints: options are named
/// by their command-line flags (`--points`, `--skip-s`, …), failures by the
/// scenario file and the step that failed, followed by the cause
/// ([`std::error::Error::source`]).
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    /// Reading, overriding, validating or building the scenario.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A numerical or modelling problem of the engine.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A step of the analysis failed: what it was doing (`FILE: simulation
    /// failed`), the cause as its source.
    #[error("{context}")]
    Step {
        /// The scenario file and the step.
        context: String,
        /// The cause.
        #[source]
        source: Box<AnalysisError>,
    },
    /// A design quantity (fatigue, comfort, an index) could not be computed.
    #[error(transparent)]
    Design(#[from] crate::design::DesignError),
    /// An option out of its range, or a name the model does not have.
    #[error("{0}")]
    Invalid(String),
    /// The [`Cancel`](super::Cancel) flag was raised.
    #[error("cancelled")]
    Cancelled,
}

impl AnalysisError {
    /// `Invalid` with a message.
    pub(crate) fn invalid(message: impl Into<String>) -> Self {
        AnalysisError::Invalid(message.into())
    }
}

/// `.step(|| "FILE: what")` on engine results: the context of a failure.
pub(crate) trait StepContext<T> {
    /// Wrap an error with the step it happened in.
    fn step(self, context: impl FnOnce() -> String) -> Result<T, AnalysisError>;
}

impl<T, E: Into<AnalysisError>> StepContext<T> for Result<T, E> {
    fn step(self, context: impl FnOnce() -> String) -> Result<T, AnalysisError> {
        self.map_err(|e| AnalysisError::Step {
            context: context(),
            source: Box::new(e.into()),
        })
    }
}
