//! What DLS's fallback for many targets and the Jacobian transpose share: `J^T` summed per
//! joint over its subtree's targets (no matrix), and a step's cap on its largest turn.

use super::*;

impl SolveState {
    /// `step[c] = sum_k term(k, column) / div(c)` over the active effectors `k` below each
    /// joint `c` still free, `column` the effector's unweighted Jacobian column for `c`
    /// (`d tip_k / d theta_c`), 0 for the other joints. Returns the largest `|step[c]|`.
    pub(super) fn transpose_sum(
        &mut self,
        joints: &[Joint],
        term: impl Fn(&Self, usize, DVec2) -> f64,
        div: impl Fn(usize) -> f64,
    ) -> f64 {
        let lever = |g: &Self, k: usize, p: DVec2| {
            let a = &g.act[k];
            a.lever(a.at(&g.fk), p)
        };
        self.transpose_sum_by(joints, lever, term, div)
    }

    /// [`SolveState::transpose_sum`] with each goal's lever about a pivot given by `lever`.
    fn transpose_sum_by(
        &mut self,
        joints: &[Joint],
        lever: impl Fn(&Self, usize, DVec2) -> DVec2,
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
                    let r = lever(self, k, p);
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

    /// The step for more targets than the stacked system should hold (`dls.rs`'s `MAX_DLS_ROWS`): the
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
        if !self.angled {
            return self.weighted_jte_points(joints, div);
        }
        self.transpose_sum(
            joints,
            |g, k, col| {
                let a = &g.act[k];
                a.weight * col.dot(a.target - a.at(&g.fk))
            },
            div,
        )
    }

    /// [`SolveState::weighted_jte`] when every goal is a point: each goal's error once (in
    /// `vel`), not once per joint above it, and its tip as the lever's end (the same numbers,
    /// bit for bit).
    fn weighted_jte_points(&mut self, joints: &[Joint], div: impl Fn(usize) -> f64) -> f64 {
        let mut err = std::mem::take(&mut self.vel);
        err.clear();
        let tip = &self.fk.tip;
        err.extend(self.act.iter().map(|a| a.target - tip[a.bone]));
        self.vel = err;
        self.transpose_sum_by(
            joints,
            |g, k, p| g.fk.tip[g.act[k].bone] - p,
            |g, k, col| g.act[k].weight * col.dot(g.vel[k]),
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
}
