//! The linearised model's matrices (`M, C, K, Ks, B0, B1, B2`, the state
//! space `A, B`, the outputs `Cy, Dy`) about static equilibrium.

use super::{build_linear, linearised, AnalysisError};
use crate::linear::LinearModel;
use crate::model::Model;
use crate::postprocess::plausibility::Warning;
use crate::scenario::Loaded;
use nalgebra::DMatrix;

/// The linearised model of a scenario.
pub struct Matrices {
    /// The model (realisations off): coordinates, internal states, wheels
    /// and channels name the rows and columns.
    pub model: Model,
    /// The matrices and the operating point.
    pub linear: LinearModel,
    /// Plausibility warnings of the static state.
    pub warnings: Vec<Warning>,
}

/// Linearises the scenario's model about its start state.
///
/// ```
/// let loaded = trackdyn::scenario::Loaded::built_in(trackdyn::presets::DEFAULT, &[])?;
/// let m = trackdyn::analysis::matrices::matrices(&loaded)?;
/// assert_eq!(m.linear.mass.nrows(), m.model.n());
/// # Ok::<(), trackdyn::analysis::AnalysisError>(())
/// ```
pub fn matrices(loaded: &Loaded) -> Result<Matrices, AnalysisError> {
    let model = build_linear(loaded)?;
    let (linear, warnings) = linearised(loaded, &model)?;
    Ok(Matrices {
        model,
        linear,
        warnings,
    })
}

/// One exported array of [`Matrices::exported`]: what `trackdyn matrices`
/// writes as `NAME.npy`, and what the Python package returns.
#[derive(Clone, Debug)]
pub struct ExportedArray {
    /// File stem, e.g. `"M"` (written as `M.npy`).
    pub name: &'static str,
    /// The array; a vector is an `n × 1` matrix with `vector = true`.
    pub values: DMatrix<f64>,
    /// Whether the array is one-dimensional (`y0`, `q0`).
    pub vector: bool,
    /// Its meaning, shape and units, as the index prints it.
    pub meaning: &'static str,
}

impl ExportedArray {
    /// The values in C (row-major) order, as `.npy` and numpy store them.
    pub fn row_major(&self) -> Vec<f64> {
        self.values.transpose().iter().copied().collect()
    }
}

/// The equations the exported arrays belong to, as the index states them.
pub const EQUATIONS: &str = "M q'' + C q' + K q + Ks s = B0 w + B1 w' + B2 w'' + F_v2 (v_c^2 - v_op^2) + M B_ac[n..2n] (a_c - a_op); x' = A x + B u + B_v2 (v_c^2 - v_op^2) + B_ac (a_c - a_op); y = y0 + Cy x + Dy u + Dy_v2 (v_c^2 - v_op^2) + Dy_ac (a_c - a_op) (deviations from the operating point)";

impl Matrices {
    /// Every array of the linear model in the order `trackdyn matrices`
    /// writes them: `M, C, K, Ks, B0, B1, B2, A, B, Cy, Dy`, the inputs
    /// beside the profile (`F_v2, B_v2, Dy_v2` for loads ∝ V², lift and
    /// wing moments; `B_ac, Dy_ac` for the d'Alembert forces of an
    /// accelerating reference), and the vectors `y0, q0`.
    pub fn exported(&self) -> Vec<ExportedArray> {
        let (model, lin) = (&self.model, &self.linear);
        let n = model.n();
        let nx = lin.a.nrows();
        let m = |name, values: &DMatrix<f64>, meaning| ExportedArray {
            name,
            values: values.clone(),
            vector: false,
            meaning,
        };
        let col = |name, len: usize, data: &[f64], vector, meaning| ExportedArray {
            name,
            values: DMatrix::from_column_slice(len, 1, data),
            vector,
            meaning,
        };
        vec![
            m("M", &lin.mass, "mass matrix, n x n [kg, kg m^2]"),
            m("C", &lin.damping, "damping matrix, n x n [N s/m, N m s/rad]"),
            m("K", &lin.stiffness, "stiffness matrix, n x n [N/m, N m/rad]"),
            m("Ks", &lin.state_stiffness, "force per internal state, n x ns"),
            m(
                "B0",
                &lin.b_value,
                "force per unit profile height under each wheel, n x nw [N/m]",
            ),
            m("B1", &lin.b_rate, "force per unit profile rate, n x nw [N s/m]"),
            m(
                "B2",
                &lin.b_accel,
                "force per unit profile acceleration, n x nw [N s^2/m]",
            ),
            m(
                "A",
                &lin.a,
                "state matrix for x = [q, qdot, s], (2n+ns) x (2n+ns) [1/s]",
            ),
            m(
                "B",
                &lin.b,
                "state input matrix for u = [w, wdot, wddot], (2n+ns) x 3nw",
            ),
            m("Cy", &lin.cy, "output matrix, channels x states"),
            m("Dy", &lin.dy, "feed-through, channels x inputs"),
            col(
                "F_v2",
                n,
                (&lin.mass * lin.b_speed2.rows(n, n)).as_slice(),
                false,
                "generalised force per unit (v_c^2 - v_op^2), n x 1 [N/(m^2/s^2), N m/(m^2/s^2)]: loads proportional to the speed squared (lift, wing moments)",
            ),
            col(
                "B_v2",
                nx,
                lin.b_speed2.as_slice(),
                false,
                "state rate per unit (v_c^2 - v_op^2), (2n+ns) x 1 [state unit/s per m^2/s^2]",
            ),
            col(
                "Dy_v2",
                lin.dy.nrows(),
                lin.dy_speed2.as_slice(),
                false,
                "output feed-through per unit (v_c^2 - v_op^2), channels x 1 [channel unit per m^2/s^2]",
            ),
            col(
                "B_ac",
                nx,
                lin.b_frame.as_slice(),
                false,
                "state rate per unit (a_c - a_op), (2n+ns) x 1 [state unit/s per m/s^2]: the d'Alembert forces of an accelerating reference",
            ),
            m(
                "Dy_ac",
                &lin.dy_extra.columns(0, 1).clone_owned(),
                "output feed-through per unit (a_c - a_op), channels x 1 [channel unit per m/s^2]",
            ),
            col(
                "y0",
                lin.y0.len(),
                lin.y0.as_slice(),
                true,
                "channel values at the operating point",
            ),
            col(
                "q0",
                lin.op.q.len(),
                &lin.op.q,
                true,
                "static equilibrium coordinates [m, rad]",
            ),
        ]
    }
}
