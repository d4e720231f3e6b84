//! Damped least squares on a skeleton's stacked Jacobian, with adaptive damping; beyond
//! `MAX_DLS_ROWS` rows, the damped Jacobian transpose.

#![allow(clippy::needless_range_loop)] // index arithmetic over parallel per-bone arrays

use super::*;

/// Most rows (two per effector with a target) of DLS's stacked system; beyond, each step is
/// the damped Jacobian transpose (no m x m matrix: a 100,000-effector skeleton would need
/// 320 GB for it).
const MAX_DLS_ROWS: usize = 512;

impl General {
    /// The damped least-squares step for damping `l` into `step`, over the joints not `free`d
    /// of the step (`free[c]` false: dropped at a limit).
    pub(super) fn dls_step(&mut self, sk: &Skeleton, l: f64) -> bool {
        let n = sk.len();
        let m = 2 * self.act.len();
        let joints = sk.joints();
        if m > MAX_DLS_ROWS {
            return self.transpose_step(sk, l);
        }
        // A = J W^-1 J^T + l^2 I, built per bone from its subtree's effectors.
        self.mat.clear();
        self.mat.resize(m * m, 0.0);
        self.jac.clear();
        self.jac.resize(self.act.len(), DVec2::ZERO);
        for c in 0..n {
            let (lo, hi) = self.range[c];
            if lo == hi || !self.free[c] {
                continue;
            }
            let wi = 1.0 / (1.0 + joints[c].stiffness);
            let p = self.fk.start[c];
            for k in lo..hi {
                let r = self.fk.tip[self.act[k].bone] - p;
                self.jac[k] = self.act[k].weight.sqrt() * DVec2::new(-r.y, r.x);
            }
            for k in lo..hi {
                let jk = self.jac[k] * wi;
                for q in k..hi {
                    let jq = self.jac[q];
                    let (r0, r1) = (2 * k, 2 * k + 1);
                    let (c0, c1) = (2 * q, 2 * q + 1);
                    self.mat[r0 * m + c0] += jk.x * jq.x;
                    self.mat[r0 * m + c1] += jk.x * jq.y;
                    self.mat[r1 * m + c0] += jk.y * jq.x;
                    self.mat[r1 * m + c1] += jk.y * jq.y;
                }
            }
        }
        // Mirror the upper block triangle, add the damping.
        for r in 0..m {
            for c in 0..r {
                // Entries with c < r in the same 2x2 block were set; below-block ones mirror.
                if c / 2 < r / 2 {
                    self.mat[r * m + c] = self.mat[c * m + r];
                }
            }
            self.mat[r * m + r] += l * l;
        }
        self.rhs.clear();
        for a in &self.act {
            let e = a.weight.sqrt() * (a.target - self.fk.tip[a.bone]);
            self.rhs.push(e.x);
            self.rhs.push(e.y);
        }
        if !cholesky_solve(&mut self.mat, m, &mut self.rhs) {
            return false;
        }
        // dq_c = W^-1 J_c^T y over the subtree's rows.
        self.transpose_into_step(
            joints,
            |g, k, col| {
                let jk = g.act[k].weight.sqrt() * col;
                jk.x * g.rhs[2 * k] + jk.y * g.rhs[2 * k + 1]
            },
            |c| 1.0 + joints[c].stiffness,
        )
    }

    /// [`General::transpose_sum`], then [`General::cap_step`].
    pub(super) fn transpose_into_step(
        &mut self,
        joints: &[Joint],
        term: impl Fn(&Self, usize, DVec2) -> f64,
        div: impl Fn(usize) -> f64,
    ) -> bool {
        let smax = self.transpose_sum(joints, term, div);
        self.cap_step(smax)
    }

    /// `step[c] = sum_k term(k, column) / div(c)` over the active effectors `k` below each
    /// joint `c` still free, `column` the effector's unweighted Jacobian column for `c`
    /// (`d tip_k / d theta_c`), 0 for the other joints. Returns the largest `|step[c]|`.
    pub(super) fn transpose_sum(
        &mut self,
        joints: &[Joint],
        term: impl Fn(&Self, usize, DVec2) -> f64,
        div: impl Fn(usize) -> f64,
    ) -> f64 {
        let mut step = std::mem::take(&mut self.step);
        step.clear();
        let mut smax = 0.0f64;
        for c in 0..joints.len() {
            let (lo, hi) = self.range[c];
            let mut d = 0.0;
            if lo < hi && self.free[c] {
                let p = self.fk.start[c];
                for k in lo..hi {
                    let r = self.fk.tip[self.act[k].bone] - p;
                    d += term(self, k, DVec2::new(-r.y, r.x));
                }
                d /= div(c);
            }
            smax = smax.max(d.abs());
            step.push(d);
        }
        self.step = step;
        smax
    }

    /// The step for more targets than the stacked system should hold ([`MAX_DLS_ROWS`]): the
    /// damped Jacobian-transpose step `dq = W^-1 J^T e / (|J^T e|-scaled)`, the direction the
    /// damped step tends to as the damping grows, sized by `l` as the damped step would be.
    /// O(bones x subtree effectors), no matrix.
    pub(super) fn transpose_step(&mut self, sk: &Skeleton, l: f64) -> bool {
        let joints = sk.joints();
        let smax = self.weighted_jte(joints, |c| (1.0 + joints[c].stiffness) * l * l);
        self.cap_step(smax)
    }

    /// `step[c] = sum_k w_k (d tip_k / d theta_c) . e_k / div(c)`: the weighted `J^T e` per
    /// joint over `div`. Returns the largest `|step[c]|`.
    pub(super) fn weighted_jte(&mut self, joints: &[Joint], div: impl Fn(usize) -> f64) -> f64 {
        self.transpose_sum(
            joints,
            |g, k, col| {
                let a = &g.act[k];
                a.weight * col.dot(a.target - g.fk.tip[a.bone])
            },
            div,
        )
    }

    /// `step` (whose largest turn is `smax`) scaled down to at most [`MAX_TURN`] on any joint;
    /// false if it is not finite.
    pub(super) fn cap_step(&mut self, smax: f64) -> bool {
        self.cap_turn(smax, MAX_TURN)
    }

    /// `step` (largest turn `smax`) scaled down to at most `limit` on any joint; false if it
    /// is not finite.
    pub(super) fn cap_turn(&mut self, smax: f64, limit: f64) -> bool {
        if !smax.is_finite() {
            return false;
        }
        if smax > limit {
            let f = limit / smax;
            for d in &mut self.step {
                *d *= f;
            }
        }
        true
    }

    pub(super) fn dls(&mut self, sk: &Skeleton, params: &SolveParams) -> usize {
        let joints = sk.joints();
        let n = sk.len();
        let min_damping = 1e-6 * self.reach;
        // A cautious start (a tenth of the reach): from a far pose, an undamped Gauss-Newton
        // step jumps into another basin of the multi-effector problem more often (over 2,000
        // random trees, 0.01 reached 98.2% of reachable sets, 0.1 reaches 99.85%).
        let mut damping = 0.1 * self.reach;
        let mut s2 = self.sq_sum(&self.fk.tip);
        let mut iterations = 0;
        'outer: while self.worst(&self.fk.tip) > params.tolerance
            && iterations < params.max_iterations
        {
            iterations += 1;
            self.mark();
            'attempts: for _ in 0..12 {
                // Drop joints at a limit that the step pushes further out, and solve again.
                self.free.clear();
                self.free.resize(n, true);
                let mut ok = false;
                for _ in 0..n.min(8) {
                    if !self.dls_step(sk, damping) {
                        break 'attempts;
                    }
                    ok = true;
                    let mut dropped = false;
                    for c in 0..n {
                        if let (true, Some(l)) = (self.free[c], joints[c].limits) {
                            let a = self.angles[c];
                            let d = self.step[c];
                            if (a >= l.max && d > 0.0) || (a <= l.min && d < 0.0) {
                                self.free[c] = false;
                                dropped = true;
                            }
                        }
                    }
                    if !dropped {
                        break;
                    }
                }
                if !ok {
                    break 'attempts;
                }
                self.trial.clear();
                for ((&a, &d), j) in self.angles.iter().zip(&self.step).zip(joints) {
                    self.trial.push(clamp_joint(j, a + d));
                }
                self.trial_fk.run(sk, &self.trial, directions);
                let new = self.sq_sum(&self.trial_fk.tip);
                if new < s2 {
                    self.accept_trial();
                    if self.rec.on {
                        let d = self.dls_detail(sk, damping);
                        self.log(sk, true, d);
                    }
                    damping = (damping * 0.5).max(min_damping);
                    if settled(&mut s2, new, self.total_w) {
                        break 'outer;
                    }
                    continue 'outer;
                }
                damping *= 4.0;
            }
            if self.rec.on {
                let d = self.dls_detail(sk, damping);
                self.log(sk, true, d);
            }
            break;
        }
        iterations
    }
}

/// Solves `a x = b` for a symmetric positive definite `m x m` matrix `a` (row-major) in place:
/// `b` becomes `x`. False if `a` is not positive definite (or not finite).
pub(super) fn cholesky_solve(a: &mut [f64], m: usize, b: &mut [f64]) -> bool {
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
    for i in 0..m {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i * m + k] * b[k];
        }
        b[i] = s / a[i * m + i];
    }
    for i in (0..m).rev() {
        let mut s = b[i];
        for k in i + 1..m {
            s -= a[k * m + i] * b[k];
        }
        b[i] = s / a[i * m + i];
    }
    true
}
