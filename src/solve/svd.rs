//! The singular value decomposition of a small dense matrix, ours: one-sided Jacobi
//! (Hestenes 1958). The columns of the narrower side are rotated pairwise until they are
//! orthogonal; their lengths are then the singular values. It is exact to rounding for any
//! shape (a chain's 2 x n Jacobian, a skeleton's stacked 2m x n), needs no pivoting, and for a
//! 2 x n matrix is one rotation per sweep.

/// `A = U diag(s) V^T` of a `rows x cols` matrix, `k = min(rows, cols)` singular triples,
/// largest first.
#[derive(Debug, Clone, Default)]
pub(crate) struct Svd {
    /// Rows of `A`.
    pub rows: usize,
    /// Columns of `A`.
    pub cols: usize,
    /// `k` singular values, descending, each >= 0.
    pub s: Vec<f64>,
    /// `U`, column-major: `u[j * rows + i]` is row `i` of left singular vector `j`.
    pub u: Vec<f64>,
    /// `V`, column-major: `v[j * cols + i]` is entry `i` of right singular vector `j`.
    pub v: Vec<f64>,
    /// Scratch: the rotated columns and the accumulated rotations.
    w: Vec<f64>,
    r: Vec<f64>,
    order: Vec<usize>,
}

/// Sweeps before the decomposition gives up improving (it has converged long before on any
/// matrix of finite entries: Jacobi converges quadratically).
const MAX_SWEEPS: usize = 60;

impl Svd {
    /// Decomposes `a` (row-major, `rows x cols`). Non-finite entries give non-finite values,
    /// which the callers reject.
    pub(crate) fn decompose(&mut self, a: &[f64], rows: usize, cols: usize) {
        debug_assert_eq!(a.len(), rows * cols);
        self.rows = rows;
        self.cols = cols;
        // Work on B = A (tall, or square) or B = A^T (wide), both with `len` rows and `k`
        // columns, k <= len. Then B R = W with orthogonal columns: B = W' diag(s) R^T.
        let wide = rows < cols;
        let (len, k) = if wide { (cols, rows) } else { (rows, cols) };
        self.w.clear();
        self.w.resize(len * k, 0.0);
        for i in 0..rows {
            for j in 0..cols {
                let x = a[i * cols + j];
                if wide {
                    self.w[i * len + j] = x;
                } else {
                    self.w[j * len + i] = x;
                }
            }
        }
        self.r.clear();
        self.r.resize(k * k, 0.0);
        for j in 0..k {
            self.r[j * k + j] = 1.0;
        }
        for _ in 0..MAX_SWEEPS {
            let mut rotated = false;
            for p in 0..k {
                for q in p + 1..k {
                    let (mut alpha, mut beta, mut gamma) = (0.0, 0.0, 0.0);
                    for i in 0..len {
                        let (x, y) = (self.w[p * len + i], self.w[q * len + i]);
                        alpha += x * x;
                        beta += y * y;
                        gamma += x * y;
                    }
                    if gamma == 0.0 || gamma.abs() <= 1e-15 * (alpha * beta).sqrt() {
                        continue;
                    }
                    if !gamma.is_finite() {
                        break;
                    }
                    rotated = true;
                    let zeta = (beta - alpha) / (2.0 * gamma);
                    let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                    let c = 1.0 / (1.0 + t * t).sqrt();
                    let s = c * t;
                    rotate(&mut self.w, len, p, q, c, s);
                    rotate(&mut self.r, k, p, q, c, s);
                }
            }
            if !rotated {
                break;
            }
        }
        // Singular values: the columns' lengths, negated so that the ranking puts the largest
        // first (ties in column order).
        let negated: Vec<f64> = (0..k)
            .map(|j| {
                -self.w[j * len..(j + 1) * len]
                    .iter()
                    .map(|x| x * x)
                    .sum::<f64>()
                    .sqrt()
            })
            .collect();
        self.order.clear();
        self.order.extend(0..k);
        super::rank_by(&mut self.order, &negated);
        self.s.clear();
        self.u.clear();
        self.v.clear();
        self.u.resize(k * rows, 0.0);
        self.v.resize(k * cols, 0.0);
        for (out, &j) in self.order.iter().enumerate() {
            let sigma = -negated[j];
            self.s.push(sigma);
            let inv = if sigma > 0.0 { 1.0 / sigma } else { 0.0 };
            // The normalised column of W is a singular vector of B's column space; the
            // column of R one of B's row space. For a wide A they swap roles.
            let (col_space, row_space) = if wide {
                (&mut self.v, &mut self.u)
            } else {
                (&mut self.u, &mut self.v)
            };
            for i in 0..len {
                col_space[out * len + i] = self.w[j * len + i] * inv;
            }
            for i in 0..k {
                row_space[out * k + i] = self.r[j * k + i];
            }
        }
    }

    /// Entry `i` of left singular vector `j`.
    pub(crate) fn u(&self, i: usize, j: usize) -> f64 {
        self.u[j * self.rows + i]
    }

    /// Entry `i` of right singular vector `j`.
    pub(crate) fn v(&self, i: usize, j: usize) -> f64 {
        self.v[j * self.cols + i]
    }
}

/// Rotates columns `p` and `q` (each `len` long, column-major) by `(c, s)`.
fn rotate(m: &mut [f64], len: usize, p: usize, q: usize, c: f64, s: f64) {
    for i in 0..len {
        let (x, y) = (m[p * len + i], m[q * len + i]);
        m[p * len + i] = c * x - s * y;
        m[q * len + i] = s * x + c * y;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(a: &[f64], rows: usize, cols: usize) {
        let mut svd = Svd::default();
        svd.decompose(a, rows, cols);
        let k = rows.min(cols);
        assert_eq!(svd.s.len(), k);
        for w in svd.s.windows(2) {
            assert!(w[0] >= w[1], "not descending: {:?}", svd.s);
        }
        // Reconstruction.
        for i in 0..rows {
            for j in 0..cols {
                let x: f64 = (0..k).map(|t| svd.u(i, t) * svd.s[t] * svd.v(j, t)).sum();
                assert!(
                    (x - a[i * cols + j]).abs() < 1e-9,
                    "A[{i}][{j}] {x} vs {}",
                    a[i * cols + j]
                );
            }
        }
        // Orthonormal V columns (and U columns for nonzero singular values).
        for p in 0..k {
            for q in 0..k {
                let dv: f64 = (0..cols).map(|i| svd.v(i, p) * svd.v(i, q)).sum();
                let want = if p == q { 1.0 } else { 0.0 };
                if svd.s[p] > 1e-12 && svd.s[q] > 1e-12 {
                    let du: f64 = (0..rows).map(|i| svd.u(i, p) * svd.u(i, q)).sum();
                    assert!((du - want).abs() < 1e-9, "U^T U [{p}][{q}] = {du}");
                    assert!((dv - want).abs() < 1e-9, "V^T V [{p}][{q}] = {dv}");
                }
            }
        }
    }

    #[test]
    fn decomposes_wide_tall_square_and_rank_deficient_matrices() {
        // A chain's 2 x 4 Jacobian.
        check(&[-10.0, -7.0, -3.0, -1.0, 40.0, 30.0, 20.0, 5.0], 2, 4);
        // Tall.
        check(
            &[
                1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.5, 9.0, 10.0, 11.0, 12.0,
            ],
            4,
            3,
        );
        // Square, rank 1.
        check(&[1.0, 2.0, 2.0, 4.0], 2, 2);
        // A straight chain (every column parallel): rank 1 of 2.
        check(&[0.0, 0.0, 0.0, 30.0, 20.0, 10.0], 2, 3);
        // Zero.
        check(&[0.0; 6], 3, 2);
    }

    #[test]
    fn singular_values_of_a_known_matrix() {
        // diag(3, 2) rotated: singular values 3 and 2.
        let (c, s) = (0.6f64, 0.8f64);
        let a = [3.0 * c, -2.0 * s, 3.0 * s, 2.0 * c];
        let mut svd = Svd::default();
        svd.decompose(&a, 2, 2);
        assert!(
            (svd.s[0] - 3.0).abs() < 1e-12 && (svd.s[1] - 2.0).abs() < 1e-12,
            "{:?}",
            svd.s
        );
    }
}
