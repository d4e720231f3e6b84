//! CCD on a skeleton: from the leaves up, each joint turned to bring the weighted effectors of
//! its subtree toward their targets; sweeps Anderson-accelerated.

#![allow(clippy::needless_range_loop)] // index arithmetic over parallel per-bone arrays

use super::*;

impl SolveState {
    /// One CCD sweep from the leaves up, then forward kinematics.
    pub(super) fn ccd_sweep(&mut self, sk: &Skeleton) {
        let joints = sk.joints();
        self.eff.clear();
        self.eff.extend(self.act.iter().map(|a| a.at(&self.fk)));
        for c in (0..sk.len()).rev() {
            let (lo, hi) = self.range[c];
            if lo == hi {
                continue;
            }
            let p = self.fk.start[c];
            let (mut uv, mut uxv) = (0.0, 0.0);
            for (a, e) in self.act[lo..hi].iter().zip(&self.eff[lo..hi]) {
                let u = a.lever(*e, p);
                let v = a.goal(p);
                uv += a.weight * u.dot(v);
                uxv += a.weight * u.perp_dot(v);
            }
            if uv == 0.0 && uxv == 0.0 {
                continue;
            }
            let j = &joints[c];
            let turn = uxv.atan2(uv) / (1.0 + j.stiffness);
            let new = clamp_joint(j, self.angles[c] + turn);
            let d = new - self.angles[c];
            self.angles[c] = new;
            if d != 0.0 {
                let (s, co) = d.sin_cos();
                if self.angled {
                    for (a, e) in self.act[lo..hi].iter().zip(&mut self.eff[lo..hi]) {
                        *e = a.turned(*e, p, (s, co));
                    }
                } else {
                    for e in &mut self.eff[lo..hi] {
                        let r = *e - p;
                        *e = p + DVec2::new(co * r.x - s * r.y, s * r.x + co * r.y);
                    }
                }
            }
        }
        self.fk.run(sk, &self.angles, directions);
    }

    pub(super) fn ccd_solve(&mut self, sk: &Skeleton, params: &SolveParams) -> usize {
        let mut s2 = self.sq_sum(&self.fk);
        let mut iterations = 0;
        while self.unmet(&self.fk, params) && iterations < params.max_iterations {
            iterations += 1;
            self.mark();
            self.trial.clone_from(&self.angles);
            self.ccd_sweep(sk);
            self.fence
                .keep_free(sk, &self.trial, &mut self.angles, &mut self.fk);
            if self.rec.on {
                self.sweep_angles.clone_from(&self.angles);
            }
            let mut new = self.sq_sum(&self.fk);
            let mut accelerated = false;
            if new.is_nan() || new >= s2 {
                // Rounding can make a settled sweep a hair worse: keep the pose before it.
                self.angles.clone_from(&self.trial);
                self.fk.run(sk, &self.angles, directions);
                new = s2;
            } else {
                let swept = new;
                new = self.accelerate(sk, new);
                accelerated = new < swept;
            }
            let stop = self.settle_or_kick(sk, &mut s2, new, params.tolerance);
            if self.rec.on {
                let d = self.ccd_detail(sk, accelerated);
                self.log(sk, true, d);
            }
            if stop {
                break;
            }
        }
        self.unkick_if_worse(sk);
        iterations
    }

    /// After a sweep (or pass) from `trial` to `angles` with `sum w d^2` = `s2`: the
    /// Anderson-accelerated pose, kept if it lowers the sum (its history reset if not).
    /// Returns the sum of the pose kept.
    pub(super) fn accelerate(&mut self, sk: &Skeleton, s2: f64) -> f64 {
        let mut out = std::mem::take(&mut self.step);
        let proposed = self.anderson.propose(&self.trial, &self.angles, &mut out);
        let mut kept = s2;
        if proposed {
            // As one step from the pose before the sweep, so that the iteration trace's step
            // replays it exactly; capped at MAX_TURN like every step (with far targets that
            // nearly cancel, the combination can ask for 1e15 rad).
            let dmax = out
                .iter()
                .zip(&self.trial)
                .fold(0.0f64, |m, (o, x)| m.max((o - x).abs()));
            let f = if dmax > MAX_TURN {
                MAX_TURN / dmax
            } else {
                1.0
            };
            for ((o, &x), j) in out.iter_mut().zip(&self.trial).zip(sk.joints()) {
                *o = clamp_joint(j, x + f * (*o - x));
            }
            self.trial_fk.run(sk, &out, directions);
            self.fence
                .keep_free(sk, &self.trial, &mut out, &mut self.trial_fk);
            let t = self.sq_sum(&self.trial_fk);
            if t < s2 {
                std::mem::swap(&mut self.angles, &mut out);
                std::mem::swap(&mut self.fk, &mut self.trial_fk);
                kept = t;
            } else {
                self.anderson.reset();
            }
        }
        self.step = out;
        kept
    }
}
