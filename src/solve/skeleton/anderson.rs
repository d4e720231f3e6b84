//! Anderson acceleration of the fixed-point maps of CCD sweeps and FABRIK passes.

use super::*;

/// Anderson acceleration of a fixed-point map `x -> G(x)` (a CCD sweep, a FABRIK pass): from
/// the last few steps, the combination of earlier images whose residuals `G(x) - x` cancel
/// best. Coordinate descent on branches that share bones converges linearly and slowly; this
/// takes it to the fixed point in far fewer sweeps. The caller keeps a proposal only if it
/// lowers the objective, and [`Anderson::reset`]s otherwise.
#[derive(Debug, Clone, Default)]
pub(super) struct Anderson {
    df: std::collections::VecDeque<Vec<f64>>,
    dg: std::collections::VecDeque<Vec<f64>>,
    prev_f: Vec<f64>,
    prev_g: Vec<f64>,
    has_prev: bool,
    gram: Vec<f64>,
    coef: Vec<f64>,
}

/// Steps Anderson remembers.
const ANDERSON_MEMORY: usize = 5;

impl Anderson {
    pub(super) fn reset(&mut self) {
        self.df.clear();
        self.dg.clear();
        self.has_prev = false;
    }

    /// Given `x` and its image `g = G(x)`, writes the accelerated next point into `out`;
    /// false if there is no history yet (use `g`).
    pub(super) fn propose(&mut self, x: &[f64], g: &[f64], out: &mut Vec<f64>) -> bool {
        let n = x.len();
        if self.has_prev {
            // The oldest pair's buffers reused once the memory is full.
            let (mut df, mut dg) = if self.df.len() == ANDERSON_MEMORY {
                let df = self.df.pop_front().unwrap_or_default();
                (df, self.dg.pop_front().unwrap_or_default())
            } else {
                (Vec::with_capacity(n), Vec::with_capacity(n))
            };
            df.clear();
            dg.clear();
            for i in 0..n {
                let f = g[i] - x[i];
                df.push(f - self.prev_f[i]);
                dg.push(g[i] - self.prev_g[i]);
            }
            self.df.push_back(df);
            self.dg.push_back(dg);
        }
        self.prev_f.clear();
        self.prev_f.extend(g.iter().zip(x).map(|(a, b)| a - b));
        self.prev_g.clear();
        self.prev_g.extend_from_slice(g);
        self.has_prev = true;
        let m = self.df.len();
        if m == 0 {
            return false;
        }
        // (dF^T dF + eps I) gamma = dF^T f.
        self.gram.clear();
        self.gram.resize(m * m, 0.0);
        self.coef.clear();
        let mut trace = 0.0;
        for i in 0..m {
            for j in 0..=i {
                let v: f64 = self.df[i].iter().zip(&self.df[j]).map(|(a, b)| a * b).sum();
                self.gram[i * m + j] = v;
                self.gram[j * m + i] = v;
            }
            trace += self.gram[i * m + i];
            let r: f64 = self.df[i]
                .iter()
                .zip(&self.prev_f)
                .map(|(a, b)| a * b)
                .sum();
            self.coef.push(r);
        }
        let eps = 1e-10 * trace.max(1e-300);
        for i in 0..m {
            self.gram[i * m + i] += eps;
        }
        if !cholesky_solve(&mut self.gram, m, &mut self.coef) {
            self.reset();
            return false;
        }
        out.clear();
        out.extend_from_slice(g);
        for (gamma, dg) in self.coef.iter().zip(&self.dg) {
            for (o, d) in out.iter_mut().zip(dg) {
                *o -= gamma * d;
            }
        }
        out.iter().all(|v| v.is_finite())
    }
}

pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
