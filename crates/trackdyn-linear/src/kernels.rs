//! Allocation-free complex linear-algebra kernels used by the public modules.
//!
//! * [`ComplexLu`]: dense LU factorisation with partial pivoting, `P G = L U`
//!   (Golub & Van Loan, *Matrix Computations*, 4th ed., Alg. 3.4.1), on a
//!   preallocated buffer so repeated factorisations (one per frequency) do not
//!   allocate.
//! * [`hessenberg_shifted_solve`]: solves `(iωI − H) X = R` for an upper
//!   Hessenberg `H` in O(n²) per right-hand side by Gaussian elimination with
//!   adjacent-row partial pivoting (Laub, "Efficient multivariable frequency
//!   response computations", IEEE TAC 26(2), 1981).
//! * real × complex matrix products, which nalgebra does not provide for mixed
//!   scalar types.
//! * [`gemm`], [`gemm_complex`]: the dense BLAS-3 product `out ← α op(a) op(b) (+ out)` of real
//!   or complex nalgebra matrices by faer's cache-blocked SIMD kernels on the
//!   calling thread (Goto & van de Geijn, "Anatomy of high-performance matrix
//!   multiplication", ACM TOMS 34(3), 2008), for the covariance propagation
//!   and the batched frequency lines of the random response; callers
//!   parallelise over frequencies or runs, not inside a product.
//!
//! All matrices are nalgebra column-major; inner loops run down columns so
//! they stride contiguously through memory.

use nalgebra::DMatrix;
use num_complex::Complex;

use crate::LinearError;

/// How an operand of [`gemm`] enters the product.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Op {
    /// As stored.
    Plain,
    /// Transposed (not conjugated).
    Transposed,
}

macro_rules! faer_gemm {
    ($(#[$doc:meta])* $name:ident, $t:ty) => {
        $(#[$doc])*
        ///
        /// # Errors
        /// [`LinearError::DimensionMismatch`] when the shapes do not chain.
        pub fn $name(
            out: &mut DMatrix<$t>,
            accumulate: bool,
            alpha: $t,
            a: &DMatrix<$t>,
            op_a: Op,
            b: &DMatrix<$t>,
            op_b: Op,
        ) -> Result<(), LinearError> {
            fn view(m: &DMatrix<$t>, op: Op) -> faer::MatRef<'_, $t> {
                let v = faer::MatRef::from_column_major_slice(m.as_slice(), m.nrows(), m.ncols());
                match op {
                    Op::Plain => v,
                    Op::Transposed => v.transpose(),
                }
            }
            let (av, bv) = (view(a, op_a), view(b, op_b));
            if av.ncols() != bv.nrows() {
                return Err(LinearError::DimensionMismatch {
                    matrix: "b",
                    rows: bv.nrows(),
                    cols: bv.ncols(),
                    expected_rows: av.ncols(),
                    expected_cols: bv.ncols(),
                });
            }
            if out.shape() != (av.nrows(), bv.ncols()) {
                return Err(LinearError::DimensionMismatch {
                    matrix: "out",
                    rows: out.nrows(),
                    cols: out.ncols(),
                    expected_rows: av.nrows(),
                    expected_cols: bv.ncols(),
                });
            }
            let (r, c) = out.shape();
            let ov = faer::MatMut::from_column_major_slice_mut(out.as_mut_slice(), r, c);
            let acc = if accumulate {
                faer::Accum::Add
            } else {
                faer::Accum::Replace
            };
            faer::linalg::matmul::matmul(ov, acc, av, bv, alpha, faer::Par::Seq);
            Ok(())
        }
    };
}

faer_gemm!(
    /// `out ← α op(a) op(b)`, or `out ← out + α op(a) op(b)` with
    /// `accumulate`, for real matrices, on the calling thread (faer's blocked
    /// kernels, their packing buffers thread-local, so repeated products do
    /// not allocate). `out` cannot alias `a` or `b` (the borrows see to it).
    gemm,
    f64
);

faer_gemm!(
    /// [`gemm`] for complex matrices (`op` transposes, never conjugates).
    gemm_complex,
    Complex<f64>
);

/// Cheap modulus used for pivot choice (`|re| + |im|`, as LAPACK's `CABS1`);
/// it is within a factor √2 of the true modulus, which is all pivoting needs.
#[inline]
fn cabs1(z: Complex<f64>) -> f64 {
    z.re.abs() + z.im.abs()
}

/// Dense complex LU factorisation with partial (row) pivoting, in place.
#[derive(Debug, Clone)]
pub(crate) struct ComplexLu {
    /// On entry to [`ComplexLu::factor`]: the matrix; afterwards the unit
    /// lower factor (strictly below the diagonal) and the upper factor.
    lu: DMatrix<Complex<f64>>,
    /// Row interchanged with row `k` at elimination step `k`.
    perm: Vec<usize>,
}

impl ComplexLu {
    /// Workspace for `n × n` matrices.
    pub(crate) fn new(n: usize) -> Self {
        Self {
            lu: DMatrix::zeros(n, n),
            perm: vec![0; n],
        }
    }

    /// The buffer to fill with the matrix before calling [`Self::factor`].
    pub(crate) fn matrix_mut(&mut self) -> &mut DMatrix<Complex<f64>> {
        &mut self.lu
    }

    /// Factorises the matrix currently in the buffer; returns the smallest
    /// pivot modulus encountered.
    ///
    /// With `tiny_pivot = Some(t)`, pivots of modulus below `t` are replaced
    /// by `t` (same phase), which is what inverse iteration needs: the shifted
    /// matrix is singular by design and only the direction of the solution
    /// matters (LAPACK `xLAEIN` does the same).
    pub(crate) fn factor(&mut self, tiny_pivot: Option<f64>) -> f64 {
        let n = self.lu.nrows();
        let data = self.lu.as_mut_slice();
        let mut min_pivot = f64::INFINITY;
        for k in 0..n {
            // Pivot search down column k.
            let col_k = k * n;
            let mut p = k;
            let mut best = cabs1(data[col_k + k]);
            for i in (k + 1)..n {
                let v = cabs1(data[col_k + i]);
                if v > best {
                    best = v;
                    p = i;
                }
            }
            self.perm[k] = p;
            if p != k {
                for j in 0..n {
                    data.swap(j * n + k, j * n + p);
                }
            }
            let mut pivot = data[col_k + k];
            let modulus = pivot.norm();
            if let Some(t) = tiny_pivot {
                if modulus < t {
                    pivot = if modulus > 0.0 {
                        pivot * (t / modulus)
                    } else {
                        Complex::new(t, 0.0)
                    };
                    data[col_k + k] = pivot;
                }
            }
            min_pivot = min_pivot.min(pivot.norm());
            if pivot.re == 0.0 && pivot.im == 0.0 {
                // The whole sub-column is zero: nothing to eliminate. The
                // caller sees min_pivot == 0 and does not solve.
                continue;
            }
            let inv = pivot.inv();
            for v in &mut data[col_k + k + 1..col_k + n] {
                *v *= inv;
            }
            // Rank-one update of the trailing block, column by column.
            let (left, right) = data.split_at_mut((k + 1) * n);
            let l_col = &left[col_k + k + 1..col_k + n];
            for j in (k + 1)..n {
                let col = &mut right[(j - k - 1) * n..(j - k) * n];
                let a = col[k];
                if a.re == 0.0 && a.im == 0.0 {
                    continue;
                }
                for (x, &l) in col[k + 1..].iter_mut().zip(l_col) {
                    *x -= l * a;
                }
            }
        }
        if n == 0 {
            0.0
        } else {
            min_pivot
        }
    }

    /// Overwrites `x` (n × r) with `G⁻¹ x` using the factors from
    /// [`Self::factor`]. Only meaningful if no pivot was zero.
    pub(crate) fn solve_in_place(&self, x: &mut DMatrix<Complex<f64>>) {
        let n = self.lu.nrows();
        let lu = self.lu.as_slice();
        let r = x.ncols();
        let xs = x.as_mut_slice();
        for c in 0..r {
            let col = &mut xs[c * n..(c + 1) * n];
            for (k, &p) in self.perm.iter().enumerate() {
                if p != k {
                    col.swap(k, p);
                }
            }
            // Forward substitution with the unit lower factor.
            for k in 0..n {
                let xk = col[k];
                let l_col = &lu[k * n + k + 1..(k + 1) * n];
                for (xi, &l) in col[k + 1..].iter_mut().zip(l_col) {
                    *xi -= l * xk;
                }
            }
            // Back substitution with the upper factor.
            for k in (0..n).rev() {
                let xk = col[k] / lu[k * n + k];
                col[k] = xk;
                let u_col = &lu[k * n..k * n + k];
                for (xi, &u) in col[..k].iter_mut().zip(u_col) {
                    *xi -= u * xk;
                }
            }
        }
    }
}

/// Solves `(iωI − H) X = R` in place for upper Hessenberg `H` (n × n).
///
/// `g` is an n × n workspace (overwritten), `x` holds `R` on entry and `X` on
/// successful exit. Returns the smallest pivot modulus; if it is `<=
/// threshold` the back substitution is skipped and `Err(min_pivot)` returned
/// (`x` is then garbage). Entries of `h` below the subdiagonal are ignored.
pub(crate) fn hessenberg_shifted_solve(
    h: &DMatrix<f64>,
    omega: f64,
    threshold: f64,
    g: &mut DMatrix<Complex<f64>>,
    x: &mut DMatrix<Complex<f64>>,
) -> Result<f64, f64> {
    let n = h.nrows();
    let r = x.ncols();
    // Fill the Hessenberg band of G = iωI − H.
    for j in 0..n {
        let last = (j + 1).min(n - 1);
        for i in 0..=last {
            g[(i, j)] = Complex::new(-h[(i, j)], 0.0);
        }
        g[(j, j)].im += omega;
    }
    // Elimination: only row k+1 has a non-zero in column k below the diagonal.
    let mut min_pivot = f64::INFINITY;
    for k in 0..n.saturating_sub(1) {
        if cabs1(g[(k + 1, k)]) > cabs1(g[(k, k)]) {
            for j in k..n {
                g.swap((k, j), (k + 1, j));
            }
            for c in 0..r {
                x.swap((k, c), (k + 1, c));
            }
        }
        let pivot = g[(k, k)];
        min_pivot = min_pivot.min(pivot.norm());
        if pivot.re == 0.0 && pivot.im == 0.0 {
            continue; // both candidates zero: singular, reported below
        }
        let l = g[(k + 1, k)] / pivot;
        g[(k + 1, k)] = Complex::new(0.0, 0.0);
        for j in (k + 1)..n {
            let gkj = g[(k, j)];
            g[(k + 1, j)] -= l * gkj;
        }
        for c in 0..r {
            let xk = x[(k, c)];
            x[(k + 1, c)] -= l * xk;
        }
    }
    min_pivot = min_pivot.min(g[(n - 1, n - 1)].norm());
    if min_pivot <= threshold {
        return Err(min_pivot);
    }
    // Back substitution, column-oriented so `g` is read contiguously.
    let gs = g.as_slice();
    let xs = x.as_mut_slice();
    for c in 0..r {
        let col = &mut xs[c * n..(c + 1) * n];
        for k in (0..n).rev() {
            let xk = col[k] / gs[k * n + k];
            col[k] = xk;
            for (xi, &u) in col[..k].iter_mut().zip(&gs[k * n..k * n + k]) {
                *xi -= u * xk;
            }
        }
    }
    Ok(min_pivot)
}

/// `out = a · b` for real `a` (p × n) and complex `b` (n × r); `out` is
/// p × r and is overwritten.
pub(crate) fn real_mul_complex(
    a: &DMatrix<f64>,
    b: &DMatrix<Complex<f64>>,
    out: &mut DMatrix<Complex<f64>>,
) {
    let p = a.nrows();
    let n = a.ncols();
    let av = a.as_slice();
    out.fill(Complex::new(0.0, 0.0));
    for c in 0..b.ncols() {
        let oc = &mut out.as_mut_slice()[c * p..(c + 1) * p];
        for k in 0..n {
            let bkc = b[(k, c)];
            if bkc.re == 0.0 && bkc.im == 0.0 {
                continue;
            }
            for (o, &aik) in oc.iter_mut().zip(&av[k * p..(k + 1) * p]) {
                *o += bkc * aik;
            }
        }
    }
}

/// `out = aᵀ · b` for real `a` (n × p) and complex `b` (n × r); `out` is
/// p × r and is overwritten.
pub(crate) fn real_tr_mul_complex(
    a: &DMatrix<f64>,
    b: &DMatrix<Complex<f64>>,
    out: &mut DMatrix<Complex<f64>>,
) {
    let n = a.nrows();
    let av = a.as_slice();
    let bv = b.as_slice();
    for c in 0..b.ncols() {
        let bc = &bv[c * n..(c + 1) * n];
        for i in 0..a.ncols() {
            let ai = &av[i * n..(i + 1) * n];
            let mut s = Complex::new(0.0, 0.0);
            for (&x, &y) in ai.iter().zip(bc) {
                s += y * x;
            }
            out[(i, c)] = s;
        }
    }
}

/// `true` if every entry of `m` is finite.
pub(crate) fn all_finite(m: &DMatrix<Complex<f64>>) -> bool {
    m.iter().all(|z| z.re.is_finite() && z.im.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic complex test matrix with a zero leading entry, so the
    /// factorisation must pivot.
    fn test_matrix(n: usize) -> DMatrix<Complex<f64>> {
        DMatrix::from_fn(n, n, |i, j| {
            if i == 0 && j == 0 {
                Complex::new(0.0, 0.0)
            } else {
                let s = ((i * 7 + j * 13) % 11) as f64 - 5.0;
                Complex::new(s, ((i + 2 * j) % 5) as f64 - 2.0)
            }
        })
    }

    #[test]
    fn gemm_matches_nalgebra_products() {
        let a = DMatrix::from_fn(7, 5, |i, j| ((i * 3 + j * 5) % 7) as f64 - 3.0);
        let b = DMatrix::from_fn(5, 4, |i, j| ((i + 2 * j) % 5) as f64 - 1.5);
        let mut out = DMatrix::from_element(7, 4, 1.0);
        gemm(&mut out, true, 2.0, &a, Op::Plain, &b, Op::Plain).unwrap();
        let expected = DMatrix::from_element(7, 4, 1.0) + &a * &b * 2.0;
        assert!((&out - &expected).amax() < 1e-12);
        let mut t = DMatrix::zeros(5, 5);
        gemm(&mut t, false, 1.0, &a, Op::Transposed, &a, Op::Plain).unwrap();
        assert!((&t - a.transpose() * &a).amax() < 1e-12);
        let z = test_matrix(4);
        let mut zz = DMatrix::zeros(4, 4);
        gemm_complex(
            &mut zz,
            false,
            Complex::new(1.0, 0.0),
            &z,
            Op::Plain,
            &z,
            Op::Transposed,
        )
        .unwrap();
        assert!((&zz - &z * z.transpose()).norm() < 1e-12);
        let mut bad = DMatrix::zeros(3, 3);
        assert!(gemm(&mut bad, false, 1.0, &a, Op::Plain, &b, Op::Plain).is_err());
    }

    #[test]
    fn complex_lu_matches_nalgebra_with_pivoting() {
        let n = 7;
        let g = test_matrix(n);
        let rhs = DMatrix::from_fn(n, 3, |i, j| Complex::new(i as f64 - 2.0, j as f64 + 0.5));
        let mut lu = ComplexLu::new(n);
        lu.matrix_mut().copy_from(&g);
        assert!(lu.factor(None) > 0.0);
        let mut x = rhs.clone();
        lu.solve_in_place(&mut x);
        // Residual of the solution itself (independent of any reference).
        let res = (&g * &x - &rhs).norm() / (g.norm() * x.norm());
        assert!(res < 1e-14, "residual {res:e}");
        let reference = g.lu().solve(&rhs).unwrap();
        assert!((&x - &reference).norm() < 1e-12 * reference.norm());
    }

    #[test]
    fn hessenberg_solve_matches_dense_solve() {
        let n = 6;
        // Upper Hessenberg real matrix with a zero diagonal entry so the
        // adjacent-row pivoting is exercised.
        let h = DMatrix::from_fn(n, n, |i, j| {
            if i > j + 1 || i == j && i == 2 {
                0.0
            } else {
                ((i * 5 + j * 3) % 7) as f64 - 3.0
            }
        });
        let omega = 0.7;
        let rhs = DMatrix::from_fn(n, 2, |i, j| Complex::new(1.0 + i as f64, j as f64 - 1.0));
        let mut g = DMatrix::zeros(n, n);
        let mut x = rhs.clone();
        hessenberg_shifted_solve(&h, omega, 0.0, &mut g, &mut x).unwrap();
        let dense = DMatrix::from_fn(n, n, |i, j| {
            Complex::new(-h[(i, j)], if i == j { omega } else { 0.0 })
        });
        let res = (&dense * &x - &rhs).norm() / (dense.norm() * x.norm());
        assert!(res < 1e-14, "residual {res:e}");
    }

    #[test]
    fn singular_systems_report_zero_pivot() {
        // iω I − H singular: H = [[0, 1], [−1, 0]], ω = 1 → eigenvalue i.
        let h = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, 0.0]);
        let mut g = DMatrix::zeros(2, 2);
        let mut x = DMatrix::from_element(2, 1, Complex::new(1.0, 0.0));
        assert!(hessenberg_shifted_solve(&h, 1.0, 1e-15, &mut g, &mut x).is_err());
        let mut lu = ComplexLu::new(2);
        lu.matrix_mut().fill(Complex::new(1.0, 1.0));
        assert_eq!(lu.factor(None), 0.0);
    }
}
