//! Errors of the engine's numerical work (not of scenario validation).

/// A numerical or modelling problem found while solving.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// Static equilibrium: a free coordinate carries a net force nothing resists.
    #[error("no static equilibrium: coordinate `{coordinate}` carries an unbalanced {force:.6e} {unit} that no element resists")]
    NoEquilibrium {
        /// Coordinate name.
        coordinate: String,
        /// Residual force.
        force: f64,
        /// N or N m.
        unit: &'static str,
    },
    /// Static equilibrium: Newton did not converge.
    #[error("static equilibrium did not converge after {iterations} iterations: largest residual {residual:.3e} at coordinate `{coordinate}`{hint}")]
    StaticNotConverged {
        /// Iterations made.
        iterations: usize,
        /// Largest residual force.
        residual: f64,
        /// Where.
        coordinate: String,
        /// What to look at (may be empty).
        hint: String,
    },
    /// The time integration stopped.
    #[error("time integration stopped: {0}")]
    Integration(#[from] trackdyn_ode::OdeError),
    /// Linear analysis failed.
    #[error("linear analysis: {0}")]
    Linear(#[from] trackdyn_linear::LinearError),
    /// The state became non-finite at an output time.
    #[error("the solution became non-finite at t = {t} s in channel `{channel}`")]
    NonFinite {
        /// Time (s).
        t: f64,
        /// Channel name.
        channel: String,
    },
    /// A method that needs something the model does not offer.
    #[error("{method}: {reason}")]
    Unsupported {
        /// Method name.
        method: &'static str,
        /// Why not.
        reason: String,
    },
    /// The state matrix cannot be diagonalised reliably (modal solution):
    /// its eigenvector matrix is (nearly) singular.
    #[error("modal: the eigenvector matrix of the state matrix has condition number {condition:.3e} (limit {limit:.1e}): A is defective or nearly so (a free rigid-body coordinate gives a double zero root); use solver = \"exact\"")]
    IllConditionedModes {
        /// 2-norm condition number of the column-normalised eigenvector
        /// matrix (∞ when a multiple root lacks eigenvectors).
        condition: f64,
        /// The largest accepted.
        limit: f64,
    },
    /// The mass matrix could not be factorised.
    #[error("the mass matrix is not positive definite")]
    MassNotPositiveDefinite,
}
