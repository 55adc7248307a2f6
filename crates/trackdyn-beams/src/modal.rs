//! Modal reduction of a [`Beam`]: the lowest modes of `K φ = ω² M φ`,
//! mass-normalised, the full modal damping matrix, and evaluation of mode
//! shapes and modal section loads at any station.
//!
//! The symmetric-definite problem is reduced to a standard symmetric one by
//! the Cholesky factor of the mass matrix, `M = L Lᵀ`,
//! `(L⁻¹ K L⁻ᵀ) y = ω² y`, `φ = L⁻ᵀ y` (Golub & Van Loan, *Matrix
//! Computations*, 4th ed., Sec. 8.7.2), and solved by nalgebra's symmetric QR
//! eigensolver. Rigid-body modes are not taken from the eigensolver, whose
//! zero eigenvalues come out as round-off of either sign with an arbitrary
//! basis: they are built exactly (`w = 1`, `w = r`, `θ = 1`, which the
//! elements reproduce exactly, so `K φ = 0`), Gram–Schmidt orthonormalised in
//! the mass inner product in the order heave, pitch, roll (so pitch turns
//! about the mass centre) and given ω = 0. The elastic eigenvectors are
//! re-orthogonalised against them.
//!
//! Accuracy: the discretisation error of ω falls as h⁴ (bending) and h²
//! (torsion). Round-off in the eigenvalues is ~ε λ_max, a relative error of
//! the lowest ω of order ε λ_max/λ₁ ∝ ε (L/h)⁴: measured ~1e-8 (up to 7e-8)
//! at 100–300 elements on a free–free beam, below the discretisation error
//! up to ~60 elements. It is inherent in factorising K on nodal unknowns
//! (a shift-invert solve was tried and does not help), so 30–60 elements are
//! the useful range.
//!
//! The modal damping matrix is the full `D = Φᵀ C Φ` (1/s), not diagonal in
//! general (seed Appendix A3, A8: `D_ik`). The modal equations are
//! `η̈ + D η̇ + diag(ω²) η = Φᵀ f`.
//!
//! Units: modal coordinates are mass-normalised (`Φᵀ M Φ = I`, unit modal
//! mass), so `η` carries the unit kg^½ m; a deflection shape is then in
//! kg^−½ (m per kg^½ m), a twist shape in rad/(kg^½ m), a modal bending
//! moment or torque in N m/(kg^½ m).

use nalgebra::{DMatrix, DVector, SymmetricEigen};

use crate::beam::{locate, Beam, Motion, RigidMotion};
use crate::element::{Layout, MAX_LOCAL};
use crate::error::BeamError;
use crate::section::Section;

/// What a mode is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ModeKind {
    /// A zero-frequency rigid-body mode.
    Rigid(RigidMotion),
    /// An elastic mode; `bending_share` is the fraction of its strain energy
    /// stored in bending (1 = pure bending, 0 = pure torsion).
    Elastic {
        /// Bending strain energy / total strain energy, in [0, 1].
        bending_share: f64,
    },
}

/// A quantity of a mode shape at a station.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Deflection `w`, m per unit modal coordinate.
    Deflection,
    /// Slope `w'`, rad per unit modal coordinate.
    Slope,
    /// Curvature `w''`, 1/m per unit modal coordinate.
    Curvature,
    /// Twist `θ`, rad per unit modal coordinate.
    Twist,
    /// Twist rate `θ'`, rad/m per unit modal coordinate.
    TwistRate,
    /// Bending moment `EI w''`, N m per unit modal coordinate.
    BendingMoment,
    /// Torque `GJ θ'`, N m per unit modal coordinate.
    Torque,
}

impl Quantity {
    /// Whether the quantity is a derivative that is discontinuous at nodes
    /// (`w''`, `θ'`), which are then averaged over the two elements.
    fn jumps_at_nodes(self) -> bool {
        matches!(
            self,
            Quantity::Curvature | Quantity::TwistRate | Quantity::BendingMoment | Quantity::Torque
        )
    }
}

/// The lowest modes of a beam, mass-normalised, with what is needed to
/// evaluate them anywhere along the beam.
#[derive(Debug, Clone)]
pub struct Modes {
    omega: Vec<f64>,
    kinds: Vec<ModeKind>,
    shapes: DMatrix<f64>,
    damping: DMatrix<f64>,
    n_rigid: usize,
    nodes: Vec<f64>,
    layout: Layout,
    section: Section,
    motion: Motion,
}

impl Beam {
    /// The lowest `n` modes (rigid ones first, then elastic in ascending
    /// frequency), mass-normalised, with the full modal damping matrix.
    ///
    /// Cost: a dense symmetric eigen-decomposition of the free degrees of
    /// freedom, O(n_dof³); a few hundred degrees of freedom take
    /// milliseconds.
    pub fn modes(&self, n: usize) -> Result<Modes, BeamError> {
        let nf = self.free.len();
        if n == 0 {
            return Err(BeamError::NoModes);
        }
        if n > nf {
            return Err(BeamError::TooManyModes {
                requested: n,
                available: nf,
            });
        }
        let k_full = self.stiffness();
        let pick =
            |a: &DMatrix<f64>| DMatrix::from_fn(nf, nf, |i, j| a[(self.free[i], self.free[j])]);
        let kr = pick(&k_full);
        let mr = pick(&self.mass);
        let l = mr
            .clone()
            .cholesky()
            .ok_or(BeamError::MassNotPositiveDefinite { dofs: nf })?
            .l();
        let x = l
            .solve_lower_triangular(&kr)
            .ok_or(BeamError::MassNotPositiveDefinite { dofs: nf })?;
        let a = l
            .solve_lower_triangular(&x.transpose())
            .ok_or(BeamError::MassNotPositiveDefinite { dofs: nf })?;
        let a = (&a + a.transpose()) * 0.5;
        let eig = SymmetricEigen::try_new(a, f64::EPSILON, 1000 * nf.max(10))
            .ok_or(BeamError::EigenNoConvergence { dofs: nf })?;
        let mut order: Vec<usize> = (0..nf).collect();
        order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
        let lambda: Vec<f64> = order.iter().map(|&i| eig.eigenvalues[i]).collect();

        let n_rigid = self.rigid.len();
        let largest = lambda.last().copied().unwrap_or(0.0).abs();
        if n_rigid > 0 && n_rigid < nf {
            // The rigid eigenvalues are round-off; the first elastic one must
            // stand well clear of them, or the rigid count is not what the
            // supports imply.
            let noise = lambda[..n_rigid]
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()))
                .max(f64::EPSILON * largest);
            let first = lambda[n_rigid];
            if first <= 1e3 * noise {
                return Err(BeamError::RigidModeMismatch {
                    rigid: n_rigid,
                    index: n_rigid,
                    value: first,
                    largest,
                });
            }
        }

        let nd = self.dof_count();
        let m_full = &self.mass;
        let mdot = |a: &DVector<f64>, b: &DVector<f64>| -> f64 { a.dot(&(m_full * b)) };
        let mut shapes = DMatrix::zeros(nd, n);
        let mut omega = Vec::with_capacity(n);
        let mut kinds = Vec::with_capacity(n);
        let mut basis: Vec<DVector<f64>> = Vec::with_capacity(n);

        for (kind, v) in self.rigid.iter().take(n) {
            let mut v = v.clone();
            for b in &basis {
                let c = mdot(b, &v);
                v.axpy(-c, b, 1.0);
            }
            let norm = mdot(&v, &v).sqrt();
            v /= norm;
            basis.push(v);
            omega.push(0.0);
            kinds.push(ModeKind::Rigid(*kind));
        }
        for idx in n_rigid..n {
            let y = eig.eigenvectors.column(order[idx]).into_owned();
            let z = l
                .tr_solve_lower_triangular(&y)
                .ok_or(BeamError::MassNotPositiveDefinite { dofs: nf })?;
            let mut v = DVector::zeros(nd);
            for (i, &dof) in self.free.iter().enumerate() {
                v[dof] = z[i];
            }
            for b in basis.iter().take(n_rigid) {
                let c = mdot(b, &v);
                v.axpy(-c, b, 1.0);
            }
            let norm = mdot(&v, &v).sqrt();
            v /= norm;
            orient(&mut v, self.layout, self.nodes.len());
            let ub = v.dot(&(&self.k_bending * &v));
            let ut = v.dot(&(&self.k_torsion * &v));
            let share = if ub + ut > 0.0 { ub / (ub + ut) } else { 1.0 };
            omega.push(lambda[idx].max(0.0).sqrt());
            kinds.push(ModeKind::Elastic {
                bending_share: share.clamp(0.0, 1.0),
            });
            basis.push(v);
        }
        for (j, v) in basis.iter().enumerate() {
            shapes.set_column(j, v);
        }
        let damping = shapes.transpose() * &self.damping * &shapes;
        let damping = (&damping + damping.transpose()) * 0.5;
        Ok(Modes {
            omega,
            kinds,
            shapes,
            damping,
            n_rigid: n_rigid.min(n),
            nodes: self.nodes.clone(),
            layout: self.layout,
            section: self.spec.section.clone(),
            motion: self.spec.motion,
        })
    }
}

/// Deterministic sign: the largest deflection or twist entry is positive.
fn orient(v: &mut DVector<f64>, layout: Layout, n_nodes: usize) {
    let mut best = 0.0f64;
    let mut sign = 1.0;
    for node in 0..n_nodes {
        for o in [layout.w, layout.theta].into_iter().flatten() {
            let x = v[node * layout.dpn + o];
            if x.abs() > best * (1.0 + 1e-9) {
                best = x.abs();
                sign = x.signum();
            }
        }
    }
    if sign < 0.0 {
        v.neg_mut();
    }
}

impl Modes {
    /// The modes at indices `keep` (in that order; rigid ones must come
    /// first), with their block of the modal damping matrix.
    pub fn select(&self, keep: &[usize]) -> Result<Modes, BeamError> {
        let n = self.len();
        if keep.is_empty() {
            return Err(BeamError::NoModes);
        }
        if let Some(&bad) = keep.iter().find(|&&k| k >= n) {
            return Err(BeamError::TooManyModes {
                requested: bad + 1,
                available: n,
            });
        }
        let n_rigid = keep.iter().take_while(|&&k| k < self.n_rigid).count();
        let shapes = DMatrix::from_fn(self.shapes.nrows(), keep.len(), |i, j| {
            self.shapes[(i, keep[j])]
        });
        let damping = DMatrix::from_fn(keep.len(), keep.len(), |i, j| {
            self.damping[(keep[i], keep[j])]
        });
        Ok(Modes {
            omega: keep.iter().map(|&k| self.omega[k]).collect(),
            kinds: keep.iter().map(|&k| self.kinds[k]).collect(),
            shapes,
            damping,
            n_rigid,
            nodes: self.nodes.clone(),
            layout: self.layout,
            section: self.section.clone(),
            motion: self.motion,
        })
    }

    /// Number of modes.
    pub fn len(&self) -> usize {
        self.omega.len()
    }

    /// Whether there are no modes (never, for a successful reduction).
    pub fn is_empty(&self) -> bool {
        self.omega.is_empty()
    }

    /// Number of rigid-body modes (they come first).
    pub fn rigid_count(&self) -> usize {
        self.n_rigid
    }

    /// Natural angular frequencies ω_k, rad/s (exactly 0 for rigid modes).
    pub fn omega(&self) -> &[f64] {
        &self.omega
    }

    /// Natural frequencies f_k = ω_k / 2π, Hz.
    pub fn frequencies_hz(&self) -> Vec<f64> {
        self.omega
            .iter()
            .map(|w| w / (2.0 * std::f64::consts::PI))
            .collect()
    }

    /// What each mode is.
    pub fn kinds(&self) -> &[ModeKind] {
        &self.kinds
    }

    /// Mode shapes over the full degree-of-freedom vector of the beam
    /// (rows = degrees of freedom as numbered by [`Beam`], columns = modes),
    /// mass-normalised. Constrained degrees of freedom are 0.
    pub fn shapes(&self) -> &DMatrix<f64> {
        &self.shapes
    }

    /// Modal damping matrix `D = Φᵀ C Φ`, 1/s (symmetric, full).
    pub fn damping(&self) -> &DMatrix<f64> {
        &self.damping
    }

    /// Modal damping ratio `ζ_k = D_kk / (2 ω_k)` of mode `k` (0-based);
    /// `None` for rigid modes (ω = 0) or an index out of range.
    pub fn damping_ratio(&self, k: usize) -> Option<f64> {
        let w = *self.omega.get(k)?;
        if w > 0.0 {
            Some(self.damping[(k, k)] / (2.0 * w))
        } else {
            None
        }
    }

    /// The motion the modes were computed for.
    pub fn motion(&self) -> Motion {
        self.motion
    }

    /// Value of `quantity` of mode `k` (0-based) at station `r` (m).
    ///
    /// Curvature, twist rate, moment and torque are piecewise polynomials
    /// that jump at nodes; at an interior node the two elements' values are
    /// averaged (which is also more accurate than either side). Quantities
    /// the motion does not carry are 0.
    pub fn value(&self, k: usize, r: f64, quantity: Quantity) -> Result<f64, BeamError> {
        if k >= self.len() {
            return Err(BeamError::ModeIndex {
                index: k,
                first: 0,
                last: self.len() - 1,
            });
        }
        let mut out = 0.0;
        self.eval_into(r, quantity, k..k + 1, std::slice::from_mut(&mut out))?;
        Ok(out)
    }

    /// `quantity` of every mode at station `r` (m) into `out`
    /// (`out.len()` = number of modes). Allocation-free: this is the row of a
    /// port map on the beam.
    pub fn row(&self, r: f64, quantity: Quantity, out: &mut [f64]) -> Result<(), BeamError> {
        if out.len() != self.len() {
            return Err(BeamError::OutputLength {
                expected: self.len(),
                got: out.len(),
            });
        }
        self.eval_into(r, quantity, 0..self.len(), out)
    }

    /// Vertical deflection `w + g θ` of every mode at a point at station `r`
    /// (m) and lateral distance `g` (m) from the elastic axis (same sign
    /// convention as the section offset: the mass centre is at `g = −e`), into
    /// `out` (m per unit modal coordinate). Allocation-free.
    pub fn point_row(&self, r: f64, g: f64, out: &mut [f64]) -> Result<(), BeamError> {
        if out.len() != self.len() {
            return Err(BeamError::OutputLength {
                expected: self.len(),
                got: out.len(),
            });
        }
        if !g.is_finite() {
            return Err(BeamError::NonFinite {
                what: "g",
                value: g,
            });
        }
        self.eval_into(r, Quantity::Deflection, 0..self.len(), out)?;
        if self.motion.has_torsion() {
            let (e, xi) = self.place(r)?;
            let s = self.layout.interp(xi, self.nodes[e + 1] - self.nodes[e]);
            for (k, o) in out.iter_mut().enumerate() {
                *o += g * self.dot(&s.t, e, k, s.n);
            }
        }
        Ok(())
    }

    fn place(&self, r: f64) -> Result<(usize, f64), BeamError> {
        let (start, end) = (self.nodes[0], self.nodes[self.nodes.len() - 1]);
        if !r.is_finite() {
            return Err(BeamError::NonFinite {
                what: "r",
                value: r,
            });
        }
        let slack = 1e-9 * (end - start);
        if r < start - slack || r > end + slack {
            return Err(BeamError::StationOutside { r, start, end });
        }
        Ok(locate(&self.nodes, r.clamp(start, end)))
    }

    fn dot(&self, wts: &[f64; MAX_LOCAL], e: usize, k: usize, n: usize) -> f64 {
        let base = e * self.layout.dpn;
        (0..n).map(|i| wts[i] * self.shapes[(base + i, k)]).sum()
    }

    fn eval_into(
        &self,
        r: f64,
        quantity: Quantity,
        modes: std::ops::Range<usize>,
        out: &mut [f64],
    ) -> Result<(), BeamError> {
        let (e, xi) = self.place(r)?;
        let n_el = self.nodes.len() - 1;
        // An interior node: average the two adjacent elements.
        let tol = 1e-12 * (self.nodes[n_el] - self.nodes[0]);
        let mut elems = [(e, xi), (e, xi)];
        let mut count = 1;
        if quantity.jumps_at_nodes() {
            if xi * (self.nodes[e + 1] - self.nodes[e]) <= tol && e > 0 {
                elems = [(e - 1, 1.0), (e, 0.0)];
                count = 2;
            } else if (1.0 - xi) * (self.nodes[e + 1] - self.nodes[e]) <= tol && e + 1 < n_el {
                elems = [(e, 1.0), (e + 1, 0.0)];
                count = 2;
            }
        }
        let rr = r.clamp(self.nodes[0], self.nodes[n_el]);
        let factor = match quantity {
            Quantity::BendingMoment => self.section.at(rr).ei,
            Quantity::Torque => self.section.at(rr).gj,
            _ => 1.0,
        };
        out.iter_mut().for_each(|o| *o = 0.0);
        for &(el, x) in elems.iter().take(count) {
            let s = self.layout.interp(x, self.nodes[el + 1] - self.nodes[el]);
            let wts = match quantity {
                Quantity::Deflection => &s.w,
                Quantity::Slope => &s.w1,
                Quantity::Curvature | Quantity::BendingMoment => &s.w2,
                Quantity::Twist => &s.t,
                Quantity::TwistRate | Quantity::Torque => &s.t1,
            };
            for (o, k) in out.iter_mut().zip(modes.clone()) {
                *o += self.dot(wts, el, k, s.n);
            }
        }
        let scale = factor / count as f64;
        out.iter_mut().for_each(|o| *o *= scale);
        Ok(())
    }
}
