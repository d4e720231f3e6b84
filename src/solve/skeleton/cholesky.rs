//! Cholesky's factorisation of a small symmetric positive definite system, for DLS's stacked
//! system, the gradient's subspace step and Anderson's combination.

/// Solves `a x = b` for a symmetric positive definite `m x m` matrix `a` (row-major) in place:
/// `b` becomes `x`. False if `a` is not positive definite (or not finite).
pub(super) fn cholesky_solve(a: &mut [f64], m: usize, b: &mut [f64]) -> bool {
    if !cholesky_factor(a, m) {
        return false;
    }
    cholesky_substitute(a, m, b);
    true
}

/// The Cholesky factor `L` of a symmetric positive definite `m x m` matrix (row-major), in
/// place in its lower triangle. False if it is not positive definite (or not finite).
pub(super) fn cholesky_factor(a: &mut [f64], m: usize) -> bool {
    for j in 0..m {
        let mut d = a[j * m + j];
        for k in 0..j {
            d -= a[j * m + k] * a[j * m + k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let d = d.sqrt();
        a[j * m + j] = d;
        for i in j + 1..m {
            let mut s = a[i * m + j];
            for k in 0..j {
                s -= a[i * m + k] * a[j * m + k];
            }
            a[i * m + j] = s / d;
        }
    }
    true
}

/// `b` becomes `x` with `L L^T x = b`, `L` from [`cholesky_factor`].
pub(super) fn cholesky_substitute(l: &[f64], m: usize, b: &mut [f64]) {
    for i in 0..m {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * m + k] * b[k];
        }
        b[i] = s / l[i * m + i];
    }
    for i in (0..m).rev() {
        let mut s = b[i];
        for k in i + 1..m {
            s -= l[k * m + i] * b[k];
        }
        b[i] = s / l[i * m + i];
    }
}
