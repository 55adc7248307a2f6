//! In-place LU factorisation with partial pivoting on a preallocated
//! nalgebra `DMatrix`, for the Newton iteration matrix of implicit methods.
//!
//! Why not `nalgebra::LU`: `LU::new` takes ownership of the matrix and
//! allocates a fresh permutation vector on every call, and the implicit
//! stepper refactors whenever the step size changes. Factoring in place into
//! storage allocated once keeps stepping allocation-free. The algorithm is the
//! textbook right-looking Gaussian elimination with row pivoting (Golub & Van
//! Loan, *Matrix Computations*, 4th ed., Alg. 3.4.1), organised by columns to
//! match nalgebra's column-major layout. A unit test checks it against
//! `nalgebra::LU`.

use nalgebra::DMatrix;

/// LU factors `P A = L U` stored in place (unit lower `L` below the diagonal,
/// `U` on and above), plus the row interchanges.
#[derive(Clone, Debug)]
pub(crate) struct LuWorkspace {
    /// Matrix to factor on input, factors on output.
    pub(crate) a: DMatrix<f64>,
    /// `piv[k]`: row swapped with row `k` at elimination step `k`.
    piv: Vec<usize>,
}

impl LuWorkspace {
    /// Workspace for `n × n` matrices.
    pub(crate) fn new(n: usize) -> Self {
        LuWorkspace {
            a: DMatrix::zeros(n, n),
            piv: vec![0; n],
        }
    }

    /// Factors `self.a` in place. Returns `false` if a pivot is zero or not
    /// finite (the matrix is singular to working precision or corrupted).
    pub(crate) fn factor(&mut self) -> bool {
        let n = self.a.nrows();
        let a = self.a.as_mut_slice();
        for k in 0..n {
            // Pivot search in column k, rows k..n.
            let col_k = k * n;
            let mut p = k;
            let mut amax = a[col_k + k].abs();
            for i in (k + 1)..n {
                let v = a[col_k + i].abs();
                if v > amax {
                    amax = v;
                    p = i;
                }
            }
            self.piv[k] = p;
            // `!is_finite` also catches NaN.
            if amax == 0.0 || !amax.is_finite() {
                return false;
            }
            if p != k {
                for j in 0..n {
                    a.swap(j * n + k, j * n + p);
                }
            }
            let inv = 1.0 / a[col_k + k];
            for i in (k + 1)..n {
                a[col_k + i] *= inv;
            }
            // Rank-1 update of the trailing block, column by column.
            for j in (k + 1)..n {
                let akj = a[j * n + k];
                if akj != 0.0 {
                    for i in (k + 1)..n {
                        a[j * n + i] -= a[col_k + i] * akj;
                    }
                }
            }
        }
        true
    }

    /// Solves `A x = b` in place using the factors (`b.len() == n`).
    pub(crate) fn solve(&self, b: &mut [f64]) {
        let n = self.a.nrows();
        let a = self.a.as_slice();
        for k in 0..n {
            b.swap(k, self.piv[k]);
        }
        // Forward substitution with unit L (column-oriented). The loops run
        // over zipped slices so they compile without bounds checks; the
        // operations and their order are those of the indexed loops.
        for k in 0..n {
            let (head, tail) = b.split_at_mut(k + 1);
            let bk = head[k];
            if bk != 0.0 {
                let col = &a[k * n + k + 1..(k + 1) * n];
                for (bi, &l) in tail.iter_mut().zip(col) {
                    *bi -= l * bk;
                }
            }
        }
        // Back substitution with U.
        for k in (0..n).rev() {
            let (head, tail) = b.split_at_mut(k);
            tail[0] /= a[k * n + k];
            let bk = tail[0];
            if bk != 0.0 {
                let col = &a[k * n..k * n + k];
                for (bi, &u) in head.iter_mut().zip(col) {
                    *bi -= u * bk;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DVector;

    #[test]
    fn matches_nalgebra_lu() {
        // Deterministic, non-symmetric, needs pivoting (zero leading entry).
        let n = 7;
        let m = DMatrix::from_fn(n, n, |i, j| {
            if i == 0 && j == 0 {
                0.0
            } else {
                ((i * 7 + j * 3) % 11) as f64 - 5.0 + if i == j { 0.5 } else { 0.0 }
            }
        });
        let b = DVector::from_fn(n, |i, _| (i as f64 * 0.37).sin());
        let reference = m.clone().lu().solve(&b).expect("test matrix is regular");
        let mut ws = LuWorkspace::new(n);
        ws.a.copy_from(&m);
        assert!(ws.factor());
        let mut x = b.as_slice().to_vec();
        ws.solve(&mut x);
        let diff = (DVector::from_vec(x.clone()) - &reference).abs().max();
        assert!(diff < 1e-12, "difference to nalgebra LU: {diff}");
        // Residual check, independent of both.
        let r = &m * DVector::from_vec(x) - &b;
        assert!(r.abs().max() < 1e-12);
    }

    #[test]
    fn singular_detected() {
        let mut ws = LuWorkspace::new(3);
        ws.a = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 0.0, 0.0]);
        assert!(!ws.factor());
        ws.a = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0, 1.0]);
        assert!(!ws.factor());
    }
}
