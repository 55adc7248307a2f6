//! Force laws of the elements that connect two ports.
//!
//! Every law maps the element's deflection `d = pos_a − pos_b` (m, or rad on
//! angular ports) and deflection rate `v` (m/s or rad/s), plus any internal
//! states of its own, to the element force `F` (N, or N·m on angular ports).
//! `F > 0` resists extension (tension); the generalised force on port `a` is
//! `−F` and on port `b` is `+F`.
//!
//! Laws with memory (the series spring–damper, Dahl friction) carry internal
//! first-order states that the engine integrates with the coordinates.
//!
//! References:
//! - Dahl, P. R. (1968/1976), *A solid friction model*, Aerospace Corp.
//!   TOR-0158(3107-18)-1; the first-order form `dF/dx = σ (1 − F/F_c sgn v)`.
//! - Maxwell element (spring in series with a dashpot): any viscoelasticity
//!   text, e.g. Findley, Lai & Onaran, *Creep and relaxation of nonlinear
//!   viscoelastic materials* (1976), ch. 5.

use std::fmt::Debug;

/// Partial derivatives of a law at one state, for linearisation and Newton.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LawJacobian {
    /// ∂F/∂d (N/m or N·m/rad).
    pub df_dd: f64,
    /// ∂F/∂v (N·s/m or N·m·s/rad).
    pub df_dv: f64,
    /// ∂F/∂s for the law's (at most one) internal state.
    pub df_ds: f64,
    /// ∂ṡ/∂d of the internal state rate.
    pub dsdot_dd: f64,
    /// ∂ṡ/∂v of the internal state rate.
    pub dsdot_dv: f64,
    /// ∂ṡ/∂s of the internal state rate.
    pub dsdot_ds: f64,
}

/// A force law between two ports. Implementations must not allocate.
pub trait ForceLaw: Send + Sync + Debug {
    /// Number of internal states (0 or 1 for the built-in laws).
    fn n_states(&self) -> usize {
        0
    }
    /// Element force for deflection `d`, rate `v` and internal state `s`
    /// (`s` is 0 for laws without a state).
    fn force(&self, d: f64, v: f64, s: f64) -> f64;
    /// Rate of the internal state (0 for laws without one).
    fn state_rate(&self, _d: f64, _v: f64, _s: f64) -> f64 {
        0.0
    }
    /// The internal state of the law at rest under static deflection `d`.
    fn static_state(&self, _d: f64) -> f64 {
        0.0
    }
    /// Partial derivatives at `(d, v, s)`.
    fn jacobian(&self, d: f64, v: f64, s: f64) -> LawJacobian;
    /// True when the law is linear (its Jacobian is constant).
    fn is_linear(&self) -> bool {
        false
    }
    /// True when the law acts on the absolute rate of its port (speed
    /// characteristics of drives and resistances) rather than on the rate
    /// relative to the reference motion.
    fn absolute_rate(&self) -> bool {
        false
    }
    /// True when its internal state is a level that the steady state solves
    /// for (a torque balancing the resistances) rather than a rest value.
    fn balanced(&self) -> bool {
        false
    }
    /// A force that depends on the reference speed alone (added to `force`).
    fn reference_force(&self, _v_ref: f64) -> f64 {
        0.0
    }
    /// `Some(k)` when `reference_force(v) = k v²` exactly: the linear
    /// methods then carry it as the known input `v(t)²` at any speed
    /// history (aerodynamic loads); other speed dependence holds at one
    /// speed only.
    fn reference_force_per_speed_squared(&self) -> Option<f64> {
        None
    }
}

/// `F = −c V(t)²`: a load pushing its port in the positive sense that grows
/// with the square of the reference speed (aerodynamic lift or moment).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedSquared {
    /// c (N·s²/m²).
    pub coefficient: f64,
}

impl ForceLaw for SpeedSquared {
    fn force(&self, _d: f64, _v: f64, _s: f64) -> f64 {
        0.0
    }
    fn reference_force(&self, v_ref: f64) -> f64 {
        -self.coefficient * v_ref * v_ref
    }
    fn reference_force_per_speed_squared(&self) -> Option<f64> {
        Some(-self.coefficient)
    }
    fn jacobian(&self, _d: f64, _v: f64, _s: f64) -> LawJacobian {
        LawJacobian::default()
    }
}

/// `F = k d + c v`: a linear spring and a linear damper in parallel. A spring
/// alone has `c = 0`, a damper alone `k = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearSpringDamper {
    /// Stiffness k (N/m, or N·m/rad).
    pub stiffness: f64,
    /// Viscous damping c (N·s/m, or N·m·s/rad).
    pub damping: f64,
}

impl ForceLaw for LinearSpringDamper {
    fn force(&self, d: f64, v: f64, _s: f64) -> f64 {
        self.stiffness * d + self.damping * v
    }
    fn jacobian(&self, _d: f64, _v: f64, _s: f64) -> LawJacobian {
        LawJacobian {
            df_dd: self.stiffness,
            df_dv: self.damping,
            ..Default::default()
        }
    }
    fn is_linear(&self) -> bool {
        true
    }
}

/// A spring k in series with a damper c (Maxwell element). The internal state
/// `s` is the damper stroke: `F = k (d − s) = c ṡ`. It carries no static load
/// (the damper creeps until the spring is relaxed).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SeriesSpringDamper {
    /// Spring stiffness k (N/m, or N·m/rad).
    pub stiffness: f64,
    /// Damper coefficient c (N·s/m, or N·m·s/rad).
    pub damping: f64,
}

impl ForceLaw for SeriesSpringDamper {
    fn n_states(&self) -> usize {
        1
    }
    fn force(&self, d: f64, _v: f64, s: f64) -> f64 {
        self.stiffness * (d - s)
    }
    fn state_rate(&self, d: f64, _v: f64, s: f64) -> f64 {
        self.stiffness * (d - s) / self.damping
    }
    fn static_state(&self, d: f64) -> f64 {
        d
    }
    fn jacobian(&self, _d: f64, _v: f64, _s: f64) -> LawJacobian {
        let r = self.stiffness / self.damping;
        LawJacobian {
            df_dd: self.stiffness,
            df_dv: 0.0,
            df_ds: -self.stiffness,
            dsdot_dd: r,
            dsdot_dv: 0.0,
            dsdot_ds: -r,
        }
    }
    fn is_linear(&self) -> bool {
        true
    }
}

/// Piecewise-linear table `y(x)`: linear between points, continued with the
/// slope of the end segments outside the table.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    xs: Vec<f64>,
    ys: Vec<f64>,
}

impl Table {
    /// A table through `(xs[i], ys[i])`; the caller has validated that `xs`
    /// increases strictly and that there are at least two points.
    pub fn new(xs: Vec<f64>, ys: Vec<f64>) -> Self {
        Self { xs, ys }
    }
    fn segment(&self, x: f64) -> usize {
        let n = self.xs.len();
        // partition_point gives the first knot > x; clamp to a valid segment.
        let i = self.xs.partition_point(|&k| k <= x);
        i.clamp(1, n - 1) - 1
    }
    /// Value and slope at `x`.
    pub fn eval(&self, x: f64) -> (f64, f64) {
        let i = self.segment(x);
        let slope = (self.ys[i + 1] - self.ys[i]) / (self.xs[i + 1] - self.xs[i]);
        (self.ys[i] + slope * (x - self.xs[i]), slope)
    }
}

/// `F = f(d) + c v` with `f` a tabulated force–deflection curve.
#[derive(Clone, Debug, PartialEq)]
pub struct TabulatedDeflection {
    /// Force (N) against deflection (m).
    pub table: Table,
    /// Parallel viscous damping (N·s/m).
    pub damping: f64,
}

impl ForceLaw for TabulatedDeflection {
    fn force(&self, d: f64, v: f64, _s: f64) -> f64 {
        self.table.eval(d).0 + self.damping * v
    }
    fn jacobian(&self, d: f64, _v: f64, _s: f64) -> LawJacobian {
        LawJacobian {
            df_dd: self.table.eval(d).1,
            df_dv: self.damping,
            ..Default::default()
        }
    }
}

/// `F = k d + g(v)` with `g` a tabulated force–velocity curve.
#[derive(Clone, Debug, PartialEq)]
pub struct TabulatedVelocity {
    /// Force (N) against deflection rate (m/s).
    pub table: Table,
    /// Parallel linear stiffness (N/m).
    pub stiffness: f64,
}

impl ForceLaw for TabulatedVelocity {
    fn force(&self, d: f64, v: f64, _s: f64) -> f64 {
        self.stiffness * d + self.table.eval(v).0
    }
    fn jacobian(&self, _d: f64, v: f64, _s: f64) -> LawJacobian {
        LawJacobian {
            df_dd: self.stiffness,
            df_dv: self.table.eval(v).1,
            ..Default::default()
        }
    }
}

/// `F = Σ_i k_i d^i + Σ_i c_i v^i`, i = 1, 2, …
#[derive(Clone, Debug, PartialEq)]
pub struct Polynomial {
    /// `k_i` (N/m^i), first entry multiplies `d`.
    pub stiffness: Vec<f64>,
    /// `c_i` (N·(s/m)^i), first entry multiplies `v`.
    pub damping: Vec<f64>,
}

fn poly_and_slope(coeffs: &[f64], x: f64) -> (f64, f64) {
    // Horner on Σ c_i x^(i+1); the slope from the same pass.
    let mut p = 0.0;
    let mut dp = 0.0;
    for &c in coeffs.iter().rev() {
        dp = dp * x + p;
        p = p * x + c;
    }
    // p(x) = Σ c_i x^i (i from 0); the law is x·p(x).
    (x * p, p + x * dp)
}

impl ForceLaw for Polynomial {
    fn force(&self, d: f64, v: f64, _s: f64) -> f64 {
        poly_and_slope(&self.stiffness, d).0 + poly_and_slope(&self.damping, v).0
    }
    fn jacobian(&self, d: f64, v: f64, _s: f64) -> LawJacobian {
        LawJacobian {
            df_dd: poly_and_slope(&self.stiffness, d).1,
            df_dv: poly_and_slope(&self.damping, v).1,
            ..Default::default()
        }
    }
    fn is_linear(&self) -> bool {
        self.stiffness.len() <= 1 && self.damping.len() <= 1
    }
}

/// Which sense of deflection a unilateral element resists.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sense {
    /// Pushes only: active while `d < −clearance` (port `a` pressed toward `b`).
    Compression,
    /// Pulls only: active while `d > clearance`.
    Tension,
}

/// Unilateral spring–damper with a clearance: a tyre that lifts off, a bump
/// stop, a slack coupling. The force never changes sign: once the spring–damper
/// sum would pull (push) in compression (tension), the contact is open.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gap {
    /// Contact stiffness (N/m).
    pub stiffness: f64,
    /// Contact damping (N·s/m).
    pub damping: f64,
    /// Free travel before contact (m), ≥ 0.
    pub clearance: f64,
    /// Direction that carries load.
    pub sense: Sense,
}

impl Gap {
    fn active(&self, d: f64, v: f64) -> (bool, f64) {
        match self.sense {
            Sense::Compression => {
                let e = d + self.clearance;
                let f = self.stiffness * e + self.damping * v;
                (e < 0.0 && f < 0.0, f)
            }
            Sense::Tension => {
                let e = d - self.clearance;
                let f = self.stiffness * e + self.damping * v;
                (e > 0.0 && f > 0.0, f)
            }
        }
    }
}

impl ForceLaw for Gap {
    fn force(&self, d: f64, v: f64, _s: f64) -> f64 {
        let (on, f) = self.active(d, v);
        if on {
            f
        } else {
            0.0
        }
    }
    fn jacobian(&self, d: f64, v: f64, _s: f64) -> LawJacobian {
        let (on, _) = self.active(d, v);
        if on {
            LawJacobian {
                df_dd: self.stiffness,
                df_dv: self.damping,
                ..Default::default()
            }
        } else {
            LawJacobian::default()
        }
    }
}

/// Bilinear spring, symmetric about zero: stiffness `k1` up to the knee
/// deflection, `k2` beyond it, plus parallel damping.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bilinear {
    /// Stiffness inside the knee (N/m).
    pub stiffness: f64,
    /// Knee deflection (m), > 0.
    pub knee: f64,
    /// Stiffness beyond the knee (N/m).
    pub stiffness_beyond: f64,
    /// Parallel damping (N·s/m).
    pub damping: f64,
}

impl ForceLaw for Bilinear {
    fn force(&self, d: f64, v: f64, _s: f64) -> f64 {
        let a = d.abs();
        let spring = if a <= self.knee {
            self.stiffness * d
        } else {
            d.signum() * (self.stiffness * self.knee + self.stiffness_beyond * (a - self.knee))
        };
        spring + self.damping * v
    }
    fn jacobian(&self, d: f64, _v: f64, _s: f64) -> LawJacobian {
        LawJacobian {
            df_dd: if d.abs() <= self.knee {
                self.stiffness
            } else {
                self.stiffness_beyond
            },
            df_dv: self.damping,
            ..Default::default()
        }
    }
}

/// Dry (Coulomb) friction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Friction {
    /// Dahl's model: the friction force `F` is an internal state with
    /// `Ḟ = σ v (1 − (F/F_c) sgn v)`. Below the slip force it behaves as a
    /// spring of stiffness σ (stick); under sustained sliding it tends to
    /// `±F_c`. Continuous, so the integrators need no event handling.
    Dahl {
        /// Sliding (Coulomb) force F_c (N), > 0.
        slip_force: f64,
        /// Pre-sliding (stick) stiffness σ (N/m), > 0.
        stick_stiffness: f64,
        /// Parallel viscous damping (N·s/m), ≥ 0.
        damping: f64,
    },
    /// Memory-less regularisation `F = F_c tanh(v / v_reg)`: no stick, only a
    /// steep viscous branch around v = 0.
    Tanh {
        /// Sliding force F_c (N), > 0.
        slip_force: f64,
        /// Regularisation velocity (m/s), > 0.
        velocity_scale: f64,
        /// Parallel viscous damping (N·s/m), ≥ 0.
        damping: f64,
    },
}

impl ForceLaw for Friction {
    fn n_states(&self) -> usize {
        match self {
            Friction::Dahl { .. } => 1,
            Friction::Tanh { .. } => 0,
        }
    }
    fn force(&self, _d: f64, v: f64, s: f64) -> f64 {
        match *self {
            Friction::Dahl { damping, .. } => s + damping * v,
            Friction::Tanh {
                slip_force,
                velocity_scale,
                damping,
            } => slip_force * (v / velocity_scale).tanh() + damping * v,
        }
    }
    fn state_rate(&self, _d: f64, v: f64, s: f64) -> f64 {
        match *self {
            Friction::Dahl {
                slip_force,
                stick_stiffness,
                ..
            } => stick_stiffness * v * (1.0 - s / slip_force * sign(v)),
            Friction::Tanh { .. } => 0.0,
        }
    }
    fn jacobian(&self, _d: f64, v: f64, s: f64) -> LawJacobian {
        match *self {
            Friction::Dahl {
                slip_force,
                stick_stiffness,
                damping,
            } => LawJacobian {
                df_dd: 0.0,
                df_dv: damping,
                df_ds: 1.0,
                dsdot_dd: 0.0,
                // d/dv of σ v − σ |v| s / F_c; at v = 0 the stick branch (σ).
                dsdot_dv: stick_stiffness * (1.0 - s / slip_force * sign(v)),
                dsdot_ds: -stick_stiffness * v.abs() / slip_force,
            },
            Friction::Tanh {
                slip_force,
                velocity_scale,
                damping,
            } => {
                let t = (v / velocity_scale).tanh();
                LawJacobian {
                    df_dv: slip_force * (1.0 - t * t) / velocity_scale + damping,
                    ..Default::default()
                }
            }
        }
    }
}

/// A driving torque `T(ω)` on an angular port: constant or tabulated against
/// the port's absolute speed, times a level (an internal state with zero rate
/// when balanced, else 1). Element force convention: `F = −level·T`, so the
/// port is driven in its positive sense.
#[derive(Clone, Debug, PartialEq)]
pub struct TorqueSource {
    /// Constant torque (N·m) when `table` is `None`.
    pub torque: f64,
    /// Torque (N·m) against absolute speed (rad/s).
    pub table: Option<Table>,
    /// Whether the level is solved by the steady state.
    pub balance: bool,
}

impl TorqueSource {
    fn torque_and_slope(&self, v: f64) -> (f64, f64) {
        match &self.table {
            Some(t) => t.eval(v),
            None => (self.torque, 0.0),
        }
    }
}

impl ForceLaw for TorqueSource {
    fn n_states(&self) -> usize {
        usize::from(self.balance)
    }
    fn force(&self, _d: f64, v: f64, s: f64) -> f64 {
        let level = if self.balance { s } else { 1.0 };
        -level * self.torque_and_slope(v).0
    }
    fn static_state(&self, _d: f64) -> f64 {
        1.0
    }
    fn jacobian(&self, _d: f64, v: f64, s: f64) -> LawJacobian {
        let level = if self.balance { s } else { 1.0 };
        let (t, dt) = self.torque_and_slope(v);
        LawJacobian {
            df_dv: -level * dt,
            df_ds: if self.balance { -t } else { 0.0 },
            ..Default::default()
        }
    }
    fn absolute_rate(&self) -> bool {
        true
    }
    fn balanced(&self) -> bool {
        self.balance
    }
    fn is_linear(&self) -> bool {
        // a constant torque at a fixed level; a balanced level multiplies it
        self.table.is_none() && !self.balance
    }
}

/// Running resistance `F = a tanh(V/V_s) + b V + c V|V|` against the absolute
/// speed V: the Davis form `a + bV + cV²` for forward running, odd in V, with
/// the constant term regularised below `V_s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunningResistance {
    /// a (N).
    pub a: f64,
    /// b (N·s/m).
    pub b: f64,
    /// c (N·s²/m²).
    pub c: f64,
    /// V_s (m/s), > 0.
    pub speed_scale: f64,
}

impl ForceLaw for RunningResistance {
    fn force(&self, _d: f64, v: f64, _s: f64) -> f64 {
        self.a * (v / self.speed_scale).tanh() + self.b * v + self.c * v * v.abs()
    }
    fn jacobian(&self, _d: f64, v: f64, _s: f64) -> LawJacobian {
        let t = (v / self.speed_scale).tanh();
        LawJacobian {
            df_dv: self.a * (1.0 - t * t) / self.speed_scale + self.b + 2.0 * self.c * v.abs(),
            ..Default::default()
        }
    }
    fn absolute_rate(&self) -> bool {
        true
    }
}

/// An oleo-pneumatic shock strut: a polytropic gas spring and a quadratic
/// orifice damper. The gas (volume `V₀`, absolute pressure `p₀` at zero
/// deflection) is compressed by the piston (area `A_p`) as the strut
/// closes (`d < 0`): `F = −A_p p₀ [(V₀/(V₀ + A_p d))ⁿ − 1] + c₂ ḋ|ḋ|`,
/// zero at `d = 0` so that statics finds the preload. Near full
/// compression the volume vanishes and the force grows without bound.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OleoStrut {
    /// Piston area A_p (m²).
    pub piston_area: f64,
    /// Gas volume V₀ at zero deflection (m³).
    pub gas_volume: f64,
    /// Gas pressure p₀ at zero deflection (Pa, absolute).
    pub gas_pressure: f64,
    /// Polytropic index n (1 isothermal … 1.4 adiabatic).
    pub index: f64,
    /// Orifice coefficient c₂ (N·s²/m²).
    pub orifice: f64,
}

impl OleoStrut {
    fn ratio(&self, d: f64) -> f64 {
        // keep a sliver of volume: the force is then huge but finite
        let v = (self.gas_volume + self.piston_area * d).max(1e-6 * self.gas_volume);
        self.gas_volume / v
    }
}

impl ForceLaw for OleoStrut {
    fn force(&self, d: f64, v: f64, _s: f64) -> f64 {
        -self.piston_area * self.gas_pressure * (self.ratio(d).powf(self.index) - 1.0)
            + self.orifice * v * v.abs()
    }
    fn jacobian(&self, d: f64, v: f64, _s: f64) -> LawJacobian {
        let r = self.ratio(d);
        LawJacobian {
            df_dd: self.index * self.gas_pressure * self.piston_area * self.piston_area
                / self.gas_volume
                * r.powf(self.index + 1.0),
            df_dv: 2.0 * self.orifice * v.abs(),
            ..Default::default()
        }
    }
}

fn sign(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fd_check(law: &dyn ForceLaw, d: f64, v: f64, s: f64) {
        let h = 1e-7;
        let j = law.jacobian(d, v, s);
        let fdd = (law.force(d + h, v, s) - law.force(d - h, v, s)) / (2.0 * h);
        let fdv = (law.force(d, v + h, s) - law.force(d, v - h, s)) / (2.0 * h);
        let fds = (law.force(d, v, s + h) - law.force(d, v, s - h)) / (2.0 * h);
        let scale = 1.0 + j.df_dd.abs() + j.df_dv.abs();
        assert!(
            (fdd - j.df_dd).abs() < 1e-5 * scale,
            "{law:?} dF/dd {fdd} vs {}",
            j.df_dd
        );
        assert!(
            (fdv - j.df_dv).abs() < 1e-5 * scale,
            "{law:?} dF/dv {fdv} vs {}",
            j.df_dv
        );
        assert!((fds - j.df_ds).abs() < 1e-5 * scale, "{law:?} dF/ds");
        let rdd = (law.state_rate(d + h, v, s) - law.state_rate(d - h, v, s)) / (2.0 * h);
        let rdv = (law.state_rate(d, v + h, s) - law.state_rate(d, v - h, s)) / (2.0 * h);
        let rds = (law.state_rate(d, v, s + h) - law.state_rate(d, v, s - h)) / (2.0 * h);
        let sc = 1.0 + j.dsdot_dd.abs() + j.dsdot_dv.abs() + j.dsdot_ds.abs();
        assert!((rdd - j.dsdot_dd).abs() < 1e-5 * sc);
        assert!(
            (rdv - j.dsdot_dv).abs() < 1e-5 * sc,
            "{law:?} ds/dv {rdv} vs {}",
            j.dsdot_dv
        );
        assert!((rds - j.dsdot_ds).abs() < 1e-5 * sc);
    }

    #[test]
    fn jacobians_match_finite_differences_away_from_kinks() {
        fd_check(
            &LinearSpringDamper {
                stiffness: 3e4,
                damping: 12.0,
            },
            0.01,
            0.3,
            0.0,
        );
        fd_check(
            &SeriesSpringDamper {
                stiffness: 3e4,
                damping: 120.0,
            },
            0.01,
            0.3,
            0.004,
        );
        fd_check(
            &TabulatedDeflection {
                table: Table::new(vec![-1.0, 0.0, 2.0], vec![-5.0, 0.0, 40.0]),
                damping: 3.0,
            },
            0.7,
            0.1,
            0.0,
        );
        fd_check(
            &TabulatedVelocity {
                table: Table::new(vec![-1.0, 0.0, 2.0], vec![-5.0, 0.0, 40.0]),
                stiffness: 7.0,
            },
            0.7,
            -0.4,
            0.0,
        );
        fd_check(
            &Polynomial {
                stiffness: vec![1e3, -20.0, 5e4],
                damping: vec![10.0, 0.0, 3.0],
            },
            0.03,
            -0.2,
            0.0,
        );
        fd_check(
            &Gap {
                stiffness: 1e5,
                damping: 100.0,
                clearance: 0.002,
                sense: Sense::Compression,
            },
            -0.01,
            0.1,
            0.0,
        );
        fd_check(
            &Bilinear {
                stiffness: 1e4,
                knee: 0.01,
                stiffness_beyond: 5e4,
                damping: 2.0,
            },
            -0.03,
            0.1,
            0.0,
        );
        fd_check(
            &Friction::Dahl {
                slip_force: 100.0,
                stick_stiffness: 1e5,
                damping: 1.0,
            },
            0.0,
            0.05,
            40.0,
        );
        fd_check(
            &OleoStrut {
                piston_area: 0.02,
                gas_volume: 0.004,
                gas_pressure: 2e6,
                index: 1.3,
                orifice: 3e4,
            },
            -0.05,
            -0.4,
            0.0,
        );
        fd_check(
            &Friction::Tanh {
                slip_force: 100.0,
                velocity_scale: 0.01,
                damping: 1.0,
            },
            0.0,
            0.003,
            0.0,
        );
    }

    #[test]
    fn gap_opens_and_never_pulls() {
        let g = Gap {
            stiffness: 1e5,
            damping: 1e3,
            clearance: 0.0,
            sense: Sense::Compression,
        };
        assert_eq!(g.force(0.001, 0.0, 0.0), 0.0, "open when separated");
        assert!(
            (g.force(-0.001, 0.0, 0.0) + 100.0).abs() < 1e-9,
            "compressed: k d"
        );
        // compressed but separating fast: the damper would pull, the contact opens
        assert_eq!(g.force(-0.001, 1.0, 0.0), 0.0);
        let t = Gap {
            sense: Sense::Tension,
            clearance: 0.01,
            ..g
        };
        assert_eq!(t.force(0.005, 0.0, 0.0), 0.0);
        assert!((t.force(0.02, 0.0, 0.0) - 1000.0).abs() < 1e-9);
    }

    #[test]
    fn dahl_sticks_then_saturates_at_the_slip_force() {
        let law = Friction::Dahl {
            slip_force: 50.0,
            stick_stiffness: 1e5,
            damping: 0.0,
        };
        // small motion: force grows like a spring of stiffness σ
        let mut s = 0.0;
        let dt = 1e-6;
        let v = 0.01;
        for _ in 0..10 {
            s += dt * law.state_rate(0.0, v, s);
        }
        let x = 10.0 * dt * v;
        assert!((s - 1e5 * x).abs() < 1e-3 * 1e5 * x);
        // long sliding (σ x / F_c = 40 over 20 mm): F → F_c and never beyond
        for _ in 0..200_000 {
            s += dt * law.state_rate(0.0, 10.0 * v, s);
            assert!(s <= 50.0 + 1e-9);
        }
        assert!((s - 50.0).abs() < 1e-6);
    }

    #[test]
    fn polynomial_is_sum_of_powers() {
        let p = Polynomial {
            stiffness: vec![2.0, 3.0, 4.0],
            damping: vec![5.0, 0.0, 1.0],
        };
        let d: f64 = 0.5;
        let v: f64 = -2.0;
        let expect = 2.0 * d + 3.0 * d * d + 4.0 * d.powi(3) + 5.0 * v + v.powi(3);
        assert!((p.force(d, v, 0.0) - expect).abs() < 1e-12);
    }

    #[test]
    fn table_extrapolates_with_end_slopes() {
        let t = Table::new(vec![0.0, 1.0, 2.0], vec![0.0, 10.0, 30.0]);
        assert_eq!(t.eval(0.5), (5.0, 10.0));
        assert_eq!(t.eval(1.5), (20.0, 20.0));
        assert_eq!(t.eval(3.0), (50.0, 20.0));
        assert_eq!(t.eval(-1.0), (-10.0, 10.0));
    }
}
