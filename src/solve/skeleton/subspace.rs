//! The gradient method's linear model of the effectors: how they move along a direction, the
//! step along one direction that it says lands them on their aims, and the subspace step (the
//! step in the span of the direction and the last steps).

#![allow(clippy::needless_range_loop)] // index arithmetic over parallel per-bone arrays

use super::*;
use crate::solve::iterations::GradientMove;

/// Most earlier steps that span the gradient method's subspace step on a skeleton.
const SUBSPACE: usize = 32;

/// Scales the subspace step is tried at (1, 1/2, ... 1/32).
const SUBSPACE_TRIES: usize = 6;

/// The subspace step's budget: span size times (bones + 2 x effectors) at most this.
const SUBSPACE_WORK: usize = 2048;

impl SolveState {
    /// How each targeted effector moves (px per unit of `t`) when the angles move by `t v`,
    /// appended to `out`: `perp(D e_k - P)`, `D` and `P` the sums of `v_c` and `v_c p_c` along
    /// its path.
    fn velocities(&mut self, sk: &Skeleton, v: &[f64], out: &mut Vec<DVec2>) {
        let parents = sk.parents();
        if let [a] = self.act.as_slice() {
            // One target: its path walked from the effector, no table.
            let (mut d, mut p) = (0.0, DVec2::ZERO);
            let mut b = Some(a.bone);
            while let Some(c) = b {
                d += v[c];
                p += v[c] * self.fk.start[c];
                b = parents[c];
            }
            let x = d * self.fk.tip[a.bone] - p;
            out.push(DVec2::new(-x.y, x.x));
            return;
        }
        self.path_d.clear();
        self.path_p.clear();
        for c in 0..sk.len() {
            let (d0, p0) = match parents[c] {
                Some(p) => (self.path_d[p], self.path_p[p]),
                None => (0.0, DVec2::ZERO),
            };
            self.path_d.push(d0 + v[c]);
            self.path_p.push(p0 + v[c] * self.fk.start[c]);
        }
        for a in &self.act {
            // An angle goal's direction turns with the sum along its path, about no pivot.
            let x = if a.angle {
                self.path_d[a.bone] * a.at(&self.fk)
            } else {
                self.path_d[a.bone] * self.fk.tip[a.bone] - self.path_p[a.bone]
            };
            out.push(DVec2::new(-x.y, x.x));
        }
    }

    /// The step in the span of this iteration's direction and the last steps (at most
    /// [`SUBSPACE`], and no more directions than the linear model has equations) that a linear
    /// model of the effectors says brings them nearest their aims, tried at most
    /// [`SUBSPACE_TRIES`] times, halving, and kept if it lowers `err` by a nanometre's worth
    /// of pixels. For one target the span is this direction and the last step, which to first
    /// order puts the effector on its aim (as nonlinear conjugate gradients). True when it was
    /// taken.
    pub(super) fn subspace_step(&mut self, sk: &Skeleton, hard: bool) -> bool {
        let n = sk.len();
        let m = self.act.len();
        // The span's size within a budget of work per iteration (about that of a few
        // gradients): the plant's 31 bones and 16 effectors get all SUBSPACE steps, a
        // 1,000-bone tree two directions, as a chain.
        let budget = (SUBSPACE_WORK / (n + 2 * m).max(1))
            .clamp(1, SUBSPACE)
            .min(2 * m - 1);
        while self.steps.len() > budget {
            if let Some(v) = self.steps.pop_front() {
                self.spare_step = v;
            }
        }
        let k = 1 + self.steps.len();
        // Each basis direction's velocities, `m` apiece, in `vel`: first `dir` (subtracted from
        // the angles, so its coefficient comes out negated: the same numbers as for `-dir`,
        // without negating it), then the steps.
        let mut vel = std::mem::take(&mut self.vel);
        vel.clear();
        let dir = std::mem::take(&mut self.dir);
        self.velocities(sk, &dir, &mut vel);
        let steps = std::mem::take(&mut self.steps);
        for b in &steps {
            self.velocities(sk, b, &mut vel);
        }
        let (a, rhs) = (&mut self.mat, &mut self.rhs);
        a.clear();
        a.resize(k * k, 0.0);
        rhs.clear();
        rhs.resize(k, 0.0);
        for (q, act) in self.act.iter().enumerate() {
            let e = self.aims[q] - act.at(&self.fk);
            for i in 0..k {
                let vi = vel[i * m + q];
                rhs[i] += act.weight * vi.dot(e);
                for j in i..k {
                    a[i * k + j] += act.weight * vi.dot(vel[j * m + q]);
                }
            }
        }
        self.vel = vel;
        let trace: f64 = (0..k).map(|i| a[i * k + i]).sum();
        let solved = trace > 0.0 && trace.is_finite() && {
            for i in 0..k {
                for j in 0..i {
                    a[i * k + j] = a[j * k + i];
                }
                a[i * k + i] += 1e-9 * trace / k as f64;
            }
            cholesky_solve(a, k, rhs)
        };
        let mut step = std::mem::take(&mut self.step);
        step.clear();
        if solved {
            step.extend(dir.iter().map(|d| rhs[0] * d));
            for (alpha, b) in rhs[1..].iter().zip(&steps) {
                for (s, x) in step.iter_mut().zip(b.iter()) {
                    *s += alpha * x;
                }
            }
        }
        self.dir = dir;
        self.steps = steps;
        let kept = solved && self.try_subspace(sk, &step, hard);
        self.step = step;
        if kept {
            self.keep_step();
        }
        kept
    }

    /// `angles + f step` from `f = min(1, MAX_TURN / largest turn)`, halving: the first that
    /// lowers `err` by at least [`SETTLE_PX`] taken (the linear model knows no penalty, and a
    /// compromise of out-of-reach targets is where it stops helping: those are left to the
    /// line search). True if one was taken.
    fn try_subspace(&mut self, sk: &Skeleton, step: &[f64], hard: bool) -> bool {
        let smax = step.iter().fold(0.0f64, |m, d| m.max(d.abs()));
        if !smax.is_finite() || smax == 0.0 {
            return false;
        }
        let mut f = (MAX_TURN / smax).min(1.0);
        // The linear model overshoots where the effectors swing far.
        for _ in 0..SUBSPACE_TRIES {
            self.trial_along(sk, step, f, hard);
            let o = self.err_of(self.sq_sum(&self.trial_fk), sk.joints(), &self.trial);
            if o < self.obj && (self.obj - o) * self.reach >= SETTLE_PX {
                self.accept_trial();
                self.obj = o;
                self.how = GradientMove::TwoDirections;
                self.step_scale = Some(f);
                return true;
            }
            f *= 0.5;
        }
        false
    }

    /// The step just taken (from `last_angles`, the pose at the iteration's start) kept for
    /// the subspace steps' span, the oldest dropped past [`SUBSPACE`].
    pub(super) fn keep_step(&mut self) {
        let mut taken = if self.steps.len() >= SUBSPACE {
            self.steps.pop_front().unwrap_or_default()
        } else {
            std::mem::take(&mut self.spare_step)
        };
        taken.clear();
        let from = self.angles.iter().zip(&self.last_angles);
        taken.extend(from.map(|(a, b)| a - b));
        self.steps.push_back(taken);
    }
    /// The step `t` along `dir` that a linear model of the effectors says brings them nearest
    /// their targets: `angles - t dir` moves effector k by `t v_k`, `v_k = -perp(D e_k - P)`
    /// with `D`, `P` the sums of `dir_c` and `dir_c p_c` along its path from the base.
    pub(super) fn linear_model_step(&mut self, sk: &Skeleton) -> f64 {
        let dir = std::mem::take(&mut self.dir);
        let mut vel = std::mem::take(&mut self.vel);
        vel.clear();
        self.velocities(sk, &dir, &mut vel);
        self.dir = dir;
        let (mut num, mut den) = (0.0, 0.0);
        for ((a, &u), &aim) in self.act.iter().zip(&vel).zip(&self.aims) {
            // `angles - t dir` moves the effector by `-t u`.
            let v = -u;
            num -= a.weight * (a.at(&self.fk) - aim).dot(v);
            den += a.weight * v.length_squared();
        }
        self.vel = vel;
        if den > 0.0 { num / den } else { f64::NAN }
    }
}
