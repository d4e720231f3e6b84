//! The gradient method's escapes from a pose where its step stalls: the fold that unsticks a
//! straight chain whose target lies on its own line, the unfold of a folded stationary pose,
//! the straightening toward an unreachable target, and the re-expression of such a move as one
//! step from the iteration's start.

use super::*;

impl GradientSolver {
    /// The fold direction (see the module docs) into `dir`, as a step to subtract.
    pub(super) fn fold_direction(&mut self, chain: &Chain) {
        super::super::fold_bend(chain.joints(), &mut self.dir);
        // dir is subtracted: angles - t * dir bends by +t * bend.
        for d in self.dir.iter_mut() {
            *d = -*d;
        }
    }

    /// Tries the fold with both signs and shrinking amplitude; true if `err` fell.
    pub(super) fn try_fold(&mut self, chain: &Chain, probe: f64, hard: bool) -> bool {
        self.fold_direction(chain);
        for sign in [1.0, -1.0] {
            let mut t = sign * probe;
            for _ in 0..12 {
                self.set_trial(chain, t, hard);
                let obj = self.evaluate_trial(chain);
                if obj < self.obj {
                    self.accept_trial(obj);
                    self.how = GradientMove::Fold;
                    return true;
                }
                t *= 0.5;
            }
        }
        self.try_unfold(chain, hard)
    }

    /// A segment folded back on its parent (relative angle near ±180°) on the line to the
    /// target is a stationary point too, shorter than the straight chain. Turning that one
    /// segment alone (its joint by +h, the next by -h) lowers `err` to second order; try it
    /// for each folded joint, both ways, keeping the best. O(n) per folded joint; true if
    /// `err` fell.
    pub(super) fn try_unfold(&mut self, chain: &Chain, hard: bool) -> bool {
        const FOLDED: f64 = 2.6;
        let n = self.angles.len();
        let mut best: Option<(f64, usize, f64)> = None;
        for i in 0..n {
            if crate::model::wrap(self.angles[i]).abs() < FOLDED {
                continue;
            }
            // Turn segment k alone, for k the folded segment and its parent.
            for k in [i.wrapping_sub(1), i] {
                if k >= n {
                    continue;
                }
                for h in [0.2, -0.2, 0.05, -0.05] {
                    self.turn_one_segment(k, h);
                    self.set_trial(chain, 1.0, hard);
                    let obj = self.evaluate_trial(chain);
                    if obj < self.obj && best.is_none_or(|b| obj < b.0) {
                        best = Some((obj, k, h));
                    }
                }
            }
        }
        let Some((_, k, h)) = best else {
            return false;
        };
        self.turn_one_segment(k, h);
        self.set_trial(chain, 1.0, hard);
        let obj = self.evaluate_trial(chain);
        self.accept_trial(obj);
        self.how = GradientMove::Unfold;
        true
    }

    /// An unreachable target's best pose is the straight chain pointing at it, but near it
    /// `err` is flat to second order, so the line search creeps and stalls a little short of
    /// straight. When it stalls with the target out of reach, try the joints after the first
    /// unbent by a fraction `t` (1, then halving) with the first re-aimed so the effector lies
    /// on the ray to the target; keep the largest `t` that lowers `err` (a stiff or limited
    /// chain accepts a partial one, or none). O(n) per trial; true if `err` fell.
    pub(super) fn try_straighten(&mut self, chain: &Chain, hard: bool) -> bool {
        let base = chain.base();
        let to_t = self.target - base;
        if to_t.length() <= self.reach || self.angles.is_empty() {
            return false;
        }
        let mut t = 1.0;
        for _ in 0..20 {
            self.trial.clear();
            self.trial.extend_from_slice(&self.angles);
            for a in self.trial.iter_mut().skip(1) {
                *a *= 1.0 - t;
            }
            forward(base, chain.joints(), &self.trial, &mut self.trial_pos);
            let e = self.trial_pos[chain.len()];
            let d = e - base;
            self.trial[0] += crate::model::wrap(to_t.y.atan2(to_t.x) - d.y.atan2(d.x));
            if hard {
                clamp_into(chain.joints(), &mut self.trial);
            }
            let obj = self.evaluate_trial(chain);
            if obj < self.obj {
                self.accept_trial(obj);
                self.how = GradientMove::Straighten;
                return true;
            }
            t *= 0.5;
        }
        false
    }

    /// After an iteration of two moves (a stalled step, then the chain straightened or a
    /// segment unfolded): the pose re-expressed as one step from the iteration's start
    /// (`iter_start`), as the iteration trace records it (see `super::rebase`). The same pose
    /// but, in rare cases, for the last bits; the positions and `err` follow.
    pub(super) fn rebase(&mut self, chain: &Chain, hard: bool) {
        self.trial.clear();
        self.trial.extend(
            self.iter_start
                .iter()
                .zip(&self.angles)
                .zip(chain.joints())
                .map(|((&p, &a), j)| {
                    let x = p + (a - p);
                    if hard {
                        crate::solve::clamp_joint(j, x)
                    } else {
                        x
                    }
                }),
        );
        if self.trial != self.angles {
            let obj = self.evaluate_trial(chain);
            std::mem::swap(&mut self.angles, &mut self.trial);
            std::mem::swap(&mut self.pos, &mut self.trial_pos);
            self.obj = obj;
        }
    }

    /// `dir` (subtracted) that turns segment `k` alone by `h`: joint k by +h, joint k+1 by -h.
    pub(super) fn turn_one_segment(&mut self, k: usize, h: f64) {
        let n = self.angles.len();
        self.dir.clear();
        self.dir.resize(n, 0.0);
        self.dir[k] = -h;
        if k + 1 < n {
            self.dir[k + 1] = h;
        }
    }
}
