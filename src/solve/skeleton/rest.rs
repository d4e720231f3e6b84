//! The rest pose, once for every method: after a solve that moved, the joints are pulled toward
//! the body's rest pose as a secondary goal that never costs reach. Each step is the rest
//! pose's pull projected into the null space of the task (the stacked Jacobian of every goal,
//! through our SVD, in the stiffness-weighted metric the Jacobian methods use), then two
//! pseudo-inverse steps that bring every effector back to where the method left it (the
//! projection is exact only to first order). A step is kept only when no effector ends more
//! than a nanometre from there and the pose is nearer the rest pose; the first that is not
//! kept ends the pull. So the rest pose never costs reach: every distance to a target is the
//! method's own. The pseudo-inverse, DLS and SDLS thus move in the null space of their task; for
//! the other methods it is the same rule, dropped whenever it would make a distance larger.

use super::jacobian::{PINV_CUTOFF, SVD_MAX_WORK};
use super::*;

/// Most steps toward the rest pose after one solve.
const REST_STEPS: usize = 24;
/// Most pseudo-inverse steps that bring the goals back after each pull (Gauss-Newton: each
/// squares the drift, so a few reach [`DRIFT`]).
const CORRECTIONS: usize = 8;
/// How far a pull may leave an effector from where the method left it, pixels (a bone's
/// direction: its unit vector's chord): a nanometre's worth, below which the solvers count
/// no gain either.
const DRIFT: f64 = 1e-9;

impl SolveState {
    /// The pull toward the rest pose (see the module docs). True if the pose changed.
    pub(super) fn apply_rest(&mut self, sk: &Skeleton, params: &SolveParams) -> bool {
        let w = params.rest_weight;
        let (rows, n) = (2 * self.act.len(), sk.len());
        let (lo, hi) = (rows.min(n), rows.max(n));
        if w <= 0.0 || rows == 0 || lo.saturating_mul(lo).saturating_mul(hi) > SVD_MAX_WORK {
            return false;
        }
        let gain = w / (1.0 + w);
        let joints = sk.joints();
        let Some(rest) = sk.rest_pose() else {
            return false;
        };
        // A limited joint's angle is as it is; an unlimited one's the nearer way round.
        let off = |c: usize, a: f64| {
            let d = rest[c] - a;
            if joints[c].limits.is_some() {
                d
            } else {
                wrap(d)
            }
        };
        let far = |angles: &[f64]| (0..n).map(|c| off(c, angles[c]).powi(2)).sum::<f64>();
        self.free.clear();
        self.free.resize(n, true);
        self.fk.run(sk, &self.angles, directions);
        // The task is where the method left it: every goal's aim is its effector's place now
        // (a point, or a bone's direction), so the pull moves in the null space of that and
        // the distances to the targets stay as they were (to [`DRIFT`]).
        let held = self.act.clone();
        for a in &mut self.act {
            a.target = a.at(&self.fk);
            a.theta = self.fk.abs[a.bone];
        }
        let scale: Vec<f64> = joints.iter().map(|j| (1.0 + j.stiffness).sqrt()).collect();
        // A step not kept puts the pose back where it was: the last kept one stands.
        let saved = self.angles.clone();
        for _ in 0..REST_STEPS {
            let before = far(&self.angles);
            if before < 1e-24 {
                break;
            }
            let kept = self.angles.clone();
            // The pull, in the metric where the Jacobian is `J W^-1/2`, less its part in the
            // row space of that Jacobian.
            self.stacked_jacobian(sk);
            self.svd.decompose(&self.jm, rows, n);
            let mut step: Vec<f64> = (0..n)
                .map(|c| gain * off(c, self.angles[c]) * scale[c])
                .collect();
            let cut = PINV_CUTOFF * self.svd.s.first().copied().unwrap_or(0.0);
            for i in 0..self.svd.s.len() {
                if self.svd.s[i] > cut && self.svd.s[i] > 0.0 {
                    let dot: f64 = (0..n).map(|c| self.svd.v(c, i) * step[c]).sum();
                    for (c, s) in step.iter_mut().enumerate() {
                        *s -= dot * self.svd.v(c, i);
                    }
                }
            }
            self.take_rest_step(sk, &step, &scale);
            self.rest_correct(sk, &scale);
            let ok = self.angles.iter().all(|a| a.is_finite())
                && self.rest_drift() <= DRIFT
                && far(&self.angles) < before
                && self.rest_step_free(sk, &kept);
            if !ok {
                self.angles = kept;
                self.fk.run(sk, &self.angles, directions);
                break;
            }
        }
        self.act = held;
        self.angles != saved
    }

    /// Among obstacles, whether the way from `kept` to the current pose is free (a pull that
    /// the fence would cut is not taken).
    fn rest_step_free(&mut self, sk: &Skeleton, kept: &[f64]) -> bool {
        if !self.fence.on {
            return true;
        }
        self.trial.clone_from(&self.angles);
        !self
            .fence
            .keep_free(sk, kept, &mut self.trial, &mut self.trial_fk)
    }

    /// The largest distance of an effector from its aim.
    fn rest_drift(&self) -> f64 {
        (self.act.iter())
            .map(|a| (a.at(&self.fk) - a.target).length())
            .fold(0.0f64, f64::max)
    }

    /// Pseudo-inverse steps toward the goals from the current pose, until every effector is
    /// within [`DRIFT`] of its aim (at most [`CORRECTIONS`]).
    fn rest_correct(&mut self, sk: &Skeleton, scale: &[f64]) {
        let (rows, n) = (2 * self.act.len(), sk.len());
        for _ in 0..CORRECTIONS {
            if self.rest_drift() <= DRIFT {
                break;
            }
            self.stacked_jacobian(sk);
            self.svd.decompose(&self.jm, rows, n);
            let cut = PINV_CUTOFF * self.svd.s.first().copied().unwrap_or(0.0);
            let mut fix = vec![0.0; n];
            for i in 0..self.svd.s.len() {
                let sigma = self.svd.s[i];
                if sigma > cut && sigma > 0.0 {
                    let alpha: f64 = (0..rows).map(|r| self.svd.u(r, i) * self.rhs[r]).sum();
                    for (c, f) in fix.iter_mut().enumerate() {
                        *f += alpha / sigma * self.svd.v(c, i);
                    }
                }
            }
            self.take_rest_step(sk, &fix, scale);
        }
    }

    /// `angles += W^-1/2 step` (capped at [`MAX_TURN`] per joint, kept within the limits),
    /// and the positions there.
    fn take_rest_step(&mut self, sk: &Skeleton, step: &[f64], scale: &[f64]) {
        let big = (step.iter().zip(scale)).fold(0.0f64, |m, (s, k)| m.max((s / k).abs()));
        let f = if big > MAX_TURN { MAX_TURN / big } else { 1.0 };
        for (c, j) in sk.joints().iter().enumerate() {
            self.angles[c] = clamp_joint(j, self.angles[c] + f * step[c] / scale[c]);
        }
        self.fk.run(sk, &self.angles, directions);
    }
}
