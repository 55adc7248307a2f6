//! Sums of complex exponentials at equally spaced integers, `F_k = Σ_n c_n
//! e^{−i k x_n}` for `k = 0..K` and arbitrary real `x_n`: the type-1
//! non-uniform fast Fourier transform by Gaussian gridding (Dutt & Rokhlin,
//! "Fast Fourier transforms for nonequispaced data", SIAM J. Sci. Comput.
//! 14(6), 1993; in the form and with the parameters of Greengard & Lee,
//! "Accelerating the nonuniform fast Fourier transform", SIAM Review 46(3),
//! 2004, eqs. 5–11: oversampling `R = 2`, `M_sp = 12` grid points each side,
//! `τ = π M_sp / (M² R (R − 1/2))`, about twelve digits).
//!
//! Each point spreads its coefficient onto the `2 M_sp` nearest points of an
//! oversampled periodic grid through the periodised Gaussian
//! `g_τ(x) = Σ_l e^{−(x − 2πl)²/(4τ)}`; one FFT of the grid then gives the
//! Fourier coefficients of the smoothed sum, and dividing by the Gaussian's
//! own, `√(τ/π) e^{−k²τ}`, gives `F_k`. The cost is `2 M_sp` operations per
//! point and function plus one FFT per function, in place of `K` per point.
//!
//! Many functions that share their points are transformed together: the
//! caller spreads every function's coefficients with one set of kernel
//! weights per point ([`UniformSums::point`]) into a row-major grid, one row
//! per grid point and one column per function, and [`UniformSums::finish`]
//! transforms the columns. Used by [`crate::random::modal`] for the
//! transient's Fourier integrals at equally spaced output times.

use num_complex::Complex;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

type C64 = Complex<f64>;

/// Grid points each side of a point that its Gaussian reaches (Greengard &
/// Lee's `M_sp`; twelve digits at `R = 2`).
pub const SPREAD: usize = 12;

/// Kernel weights of one point: its `2·SPREAD` grid points.
pub type Weights = [f64; 2 * SPREAD];

/// The plan of a type-1 transform onto `k = 0..K`.
pub struct UniformSums {
    k: usize,
    /// Offset of the output range: `k = k' + k0`, `k' ∈ [−k0, K − k0)`.
    k0: usize,
    /// Oversampled grid length.
    m_r: usize,
    tau: f64,
    /// `e^{−l² h²/(4τ)}` for `l = −SPREAD+1..=SPREAD` (Greengard & Lee's
    /// fast gridding, their eq. 11).
    e3: Weights,
    /// Per output `k`: the deconvolution `√(π/τ) e^{k'²τ} / M_r`.
    deconv: Vec<f64>,
    fft: Arc<dyn Fft<f64>>,
    scratch_len: usize,
}

impl std::fmt::Debug for UniformSums {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("UniformSums")
            .field("k", &self.k)
            .field("grid", &self.m_r)
            .finish()
    }
}

/// Smallest `2^a 3^b ≥ n` (lengths rustfft transforms fast).
fn smooth_length(n: usize) -> usize {
    let mut best = n.next_power_of_two();
    let mut p3 = 1usize;
    while p3 < best {
        let mut m = p3;
        while m < n {
            m *= 2;
        }
        best = best.min(m);
        p3 *= 3;
    }
    best
}

impl UniformSums {
    /// The plan for `k = 0..k_count` (`k_count ≥ 1`).
    pub fn new(k_count: usize) -> Self {
        let k = k_count.max(1);
        let k0 = k / 2;
        // modes k' ∈ [−M/2, M/2) cover [−k0, K − k0)
        let m = (2 * (k - k0)).max(2 * SPREAD);
        let m_r = smooth_length(2 * m);
        let r = m_r as f64 / m as f64;
        let tau = std::f64::consts::PI * SPREAD as f64 / ((m * m) as f64 * r * (r - 0.5));
        let h = 2.0 * std::f64::consts::PI / m_r as f64;
        let mut e3 = [0.0; 2 * SPREAD];
        for (i, e) in e3.iter_mut().enumerate() {
            let l = i as f64 - (SPREAD as f64 - 1.0);
            *e = (-(l * h).powi(2) / (4.0 * tau)).exp();
        }
        let scale = (std::f64::consts::PI / tau).sqrt() / m_r as f64;
        let deconv = (0..k)
            .map(|kk| {
                let kp = kk as f64 - k0 as f64;
                scale * (kp * kp * tau).exp()
            })
            .collect();
        let fft = FftPlanner::new().plan_fft_forward(m_r);
        let scratch_len = fft.get_inplace_scratch_len();
        Self {
            k,
            k0,
            m_r,
            tau,
            e3,
            deconv,
            fft,
            scratch_len,
        }
    }

    /// Rows of the grid (its oversampled length).
    pub fn grid_len(&self) -> usize {
        self.m_r
    }

    /// Number of outputs `K`.
    pub fn outputs(&self) -> usize {
        self.k
    }

    /// For the point `x` (any real): the phase `e^{−i k0 x}` its
    /// coefficients must be multiplied by before spreading, the first of
    /// its `2·SPREAD` consecutive grid rows (they wrap around modulo
    /// [`Self::grid_len`]) and their kernel weights.
    pub fn point(&self, x: f64, weights: &mut Weights) -> (C64, usize) {
        let two_pi = 2.0 * std::f64::consts::PI;
        let xr = x.rem_euclid(two_pi);
        let h = two_pi / self.m_r as f64;
        let m0 = ((xr / h).floor() as usize).min(self.m_r - 1);
        let delta = xr - m0 as f64 * h;
        // e^{−(δ − l h)²/(4τ)} = e^{−δ²/(4τ)} (e^{δh/(2τ)})^l e^{−l²h²/(4τ)}
        let e1 = (-delta * delta / (4.0 * self.tau)).exp();
        let e2 = (delta * h / (2.0 * self.tau)).exp();
        let mut p = e1 * e2.powi(-(SPREAD as i32 - 1));
        for (w, e) in weights.iter_mut().zip(&self.e3) {
            *w = p * e;
            p *= e2;
        }
        let first = (m0 + self.m_r - (SPREAD - 1)) % self.m_r;
        let phase = C64::from_polar(1.0, -(self.k0 as f64) * x);
        (phase, first)
    }

    /// Adds `weights · coef` to the `2·SPREAD` rows from `first` of the
    /// row-major grid whose rows hold `coef.len()` functions.
    ///
    /// On x86-64 with AVX the same loop is compiled for AVX (chosen at run
    /// time): the same multiplications and additions, so the same bits.
    pub fn spread(&self, first: usize, weights: &Weights, coef: &[C64], grid: &mut [C64]) {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx") {
                // SAFETY: the CPU has AVX (checked just above)
                unsafe { spread_avx(self.m_r, first, weights, coef, grid) };
                return;
            }
        }
        spread_rows(self.m_r, first, weights, coef, grid);
    }

    /// The sums `F_k` of the `functions` columns of the spread `grid`
    /// (`grid_len × functions`, row-major) into `out[f·K + k]`; `column`
    /// is scratch (resized as needed, so repeated calls allocate once).
    pub fn finish(&self, grid: &[C64], functions: usize, column: &mut Vec<C64>, out: &mut [C64]) {
        // columns gathered a tile at a time: one pass over the grid's rows
        // fills several buffers
        const TILE: usize = 8;
        let m_r = self.m_r;
        column.resize(TILE * m_r + self.scratch_len, C64::new(0.0, 0.0));
        let (bufs, scratch) = column.split_at_mut(TILE * m_r);
        for f0 in (0..functions).step_by(TILE) {
            let tile = TILE.min(functions - f0);
            for m in 0..m_r {
                let row = &grid[m * functions + f0..m * functions + f0 + tile];
                for (t, v) in row.iter().enumerate() {
                    bufs[t * m_r + m] = *v;
                }
            }
            for t in 0..tile {
                let buf = &mut bufs[t * m_r..(t + 1) * m_r];
                self.fft.process_with_scratch(buf, scratch);
                let f = f0 + t;
                let dst = &mut out[f * self.k..(f + 1) * self.k];
                for (kk, d) in dst.iter_mut().enumerate() {
                    // k' = kk − k0, stored at k' mod M_r
                    let idx = (kk + m_r - self.k0) % m_r;
                    *d = buf[idx] * self.deconv[kk];
                }
            }
        }
    }
}

/// `grid[row] += w_l · coef` for the `2·SPREAD` rows from `first`.
#[inline(always)]
fn spread_rows(m_r: usize, first: usize, weights: &Weights, coef: &[C64], grid: &mut [C64]) {
    let width = coef.len();
    for (l, &w) in weights.iter().enumerate() {
        let row = (first + l) % m_r;
        let dst = &mut grid[row * width..(row + 1) * width];
        for (d, c) in dst.iter_mut().zip(coef) {
            d.re += c.re * w;
            d.im += c.im * w;
        }
    }
}

/// [`spread_rows`] compiled for AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn spread_avx(m_r: usize, first: usize, weights: &Weights, coef: &[C64], grid: &mut [C64]) {
    spread_rows(m_r, first, weights, coef, grid)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn direct(x: &[f64], c: &[C64], k: usize) -> Vec<C64> {
        (0..k)
            .map(|kk| {
                x.iter()
                    .zip(c)
                    .map(|(&x, &c)| c * C64::from_polar(1.0, -(kk as f64) * x))
                    .sum()
            })
            .collect()
    }

    fn check(k: usize, n: usize, spread_x: f64) -> f64 {
        let plan = UniformSums::new(k);
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let x: Vec<f64> = (0..n).map(|_| (rnd() - 0.3) * spread_x).collect();
        // more functions than a tile of `finish`, the last tile partial
        const NF: usize = 11;
        let c: Vec<[C64; NF]> = (0..n)
            .map(|_| std::array::from_fn(|_| C64::new(rnd() - 0.5, rnd() - 0.5)))
            .collect();
        let mut grid = vec![C64::new(0.0, 0.0); plan.grid_len() * NF];
        let mut w = [0.0; 2 * SPREAD];
        for (xi, ci) in x.iter().zip(&c) {
            let (ph, first) = plan.point(*xi, &mut w);
            let shifted: Vec<C64> = ci.iter().map(|z| z * ph).collect();
            plan.spread(first, &w, &shifted, &mut grid);
        }
        let mut out = vec![C64::new(0.0, 0.0); NF * k];
        plan.finish(&grid, NF, &mut Vec::new(), &mut out);
        let mut worst: f64 = 0.0;
        for f in 0..NF {
            let cf: Vec<C64> = c.iter().map(|p| p[f]).collect();
            let l1: f64 = cf.iter().map(|z| z.norm()).sum();
            let d = direct(&x, &cf, k);
            for kk in 0..k {
                worst = worst.max((out[f * k + kk] - d[kk]).norm() / l1);
            }
        }
        worst
    }

    #[test]
    fn matches_the_direct_sums_to_twelve_digits() {
        // odd and even K, points over several periods (they wrap)
        for (k, n, s) in [
            (1, 7, 3.0),
            (2, 9, 1.0),
            (37, 200, 40.0),
            (400, 1000, 300.0),
            (1001, 500, 6.0),
        ] {
            let e = check(k, n, s);
            assert!(
                e < 1e-11,
                "K {k}, {n} points: error {e:e} of the coefficients' sum"
            );
        }
    }

    #[test]
    fn spreading_gives_the_same_bits_on_every_code_path() {
        let plan = UniformSums::new(300);
        let coef: Vec<C64> = (0..37)
            .map(|i| C64::new((i as f64).sin(), (i as f64 * 0.7).cos()))
            .collect();
        let mut w = [0.0; 2 * SPREAD];
        let (_, first) = plan.point(6.1, &mut w);
        let mut a = vec![C64::new(0.25, -0.5); plan.grid_len() * coef.len()];
        let mut b = a.clone();
        plan.spread(first, &w, &coef, &mut a);
        spread_rows(plan.grid_len(), first, &w, &coef, &mut b);
        assert!(a
            .iter()
            .zip(&b)
            .all(|(x, y)| x.re.to_bits() == y.re.to_bits() && x.im.to_bits() == y.im.to_bits()));
    }

    #[test]
    fn smooth_lengths() {
        assert_eq!(smooth_length(8004), 8192);
        assert_eq!(smooth_length(5000), 5184);
        assert_eq!(smooth_length(1), 1);
        for n in 1..300 {
            let m = smooth_length(n);
            assert!(m >= n);
            let mut r = m;
            while r.is_multiple_of(2) {
                r /= 2;
            }
            while r.is_multiple_of(3) {
                r /= 3;
            }
            assert_eq!(r, 1);
        }
    }
}
