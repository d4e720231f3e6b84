//! The gradient method's escapes from a pose where its step stands still: the fold that
//! unsticks a straight path whose target lies on its own line (its gradient vanishes by
//! symmetry), the unfold of a bone folded back on its parent (a stationary point too), the
//! straightening of a path toward a target out of its reach (near that pose `err` is flat to
//! second order and the line search creeps), and the re-expression of an iteration of two
//! moves as one step from its start. Each is kept only if `err` falls.

use super::*;
use crate::solve::iterations::GradientMove;

/// A bone whose relative angle is at least this (radians) is folded back on its parent.
const FOLDED: f64 = 2.6;

/// Halvings of the fold's amplitude (from the probe) before it gives up.
const FOLD_HALVINGS: usize = 12;

/// Fractions of the straightening tried (1, then halving).
const STRAIGHTEN_TRIES: usize = 20;

impl SolveState {
    /// `trial = angles - t dir` (hard limits holding) scored; true (and taken) if it lowers
    /// `err`.
    fn take_if_lower(&mut self, sk: &Skeleton, t: f64, hard: bool) -> bool {
        self.set_trial(sk, t, hard);
        let o = self.err_of(self.sq_sum(&self.trial_fk), sk.joints(), &self.trial);
        if o < self.obj {
            self.accept_trial();
            self.obj = o;
            return true;
        }
        false
    }

    /// At a vanishing gradient: the fold of a blind path (see `unstick.rs`) with both signs
    /// and shrinking amplitude from the probe, kept if `err` falls; else [`Self::try_unfold`].
    /// A straight path pointing at a target out of reach is not blind, and stays still.
    pub(super) fn try_fold(&mut self, sk: &Skeleton, params: &SolveParams, hard: bool) -> bool {
        if self.blind_path(sk, params.tolerance) {
            let joints = sk.joints();
            let u = &mut self.unstick;
            unstick::fold_bend(u.path.iter().map(|&c| joints[c].length), &mut u.bend);
            self.dir.clear();
            self.dir.resize(sk.len(), 0.0);
            // `dir` is subtracted: `angles - t dir` bends by `t bend`.
            for (&c, &b) in self.unstick.path.iter().zip(&self.unstick.bend) {
                self.dir[c] = -b;
            }
            for sign in [1.0, -1.0] {
                let mut t = sign * params.probe;
                for _ in 0..FOLD_HALVINGS {
                    if self.take_if_lower(sk, t, hard) {
                        self.how = GradientMove::Fold;
                        return true;
                    }
                    t *= 0.5;
                }
            }
        }
        self.try_unfold(sk, hard)
    }

    /// A bone folded back on its parent (relative angle beyond [`FOLDED`]) is a stationary
    /// point shorter than the straight path. Turning one bone alone (its joint by `+h`, its
    /// children's by `-h`), for the folded bone and its parent, both ways, lowers `err` to
    /// second order: the best of these is kept. True if `err` fell.
    pub(super) fn try_unfold(&mut self, sk: &Skeleton, hard: bool) -> bool {
        let n = sk.len();
        let parents = sk.parents();
        let mut best: Option<(f64, usize, f64)> = None;
        for i in 0..n {
            if wrap(self.angles[i]).abs() < FOLDED {
                continue;
            }
            for k in [parents[i], Some(i)].into_iter().flatten() {
                if self.range[k].0 == self.range[k].1 {
                    continue;
                }
                for h in [0.2, -0.2, 0.05, -0.05] {
                    self.turn_one_bone(sk, k, h);
                    self.set_trial(sk, 1.0, hard);
                    let o = self.err_of(self.sq_sum(&self.trial_fk), sk.joints(), &self.trial);
                    if o < self.obj && best.is_none_or(|b| o < b.0) {
                        best = Some((o, k, h));
                    }
                }
            }
        }
        let Some((_, k, h)) = best else {
            return false;
        };
        self.turn_one_bone(sk, k, h);
        self.take_if_lower(sk, 1.0, hard);
        self.how = GradientMove::Unfold;
        true
    }

    /// `dir` (subtracted) that turns bone `k` alone by `h`: its joint by `+h`, each child's by
    /// `-h`.
    fn turn_one_bone(&mut self, sk: &Skeleton, k: usize, h: f64) {
        self.dir.clear();
        self.dir.resize(sk.len(), 0.0);
        self.dir[k] = -h;
        for c in k + 1..sk.subtree_ends()[k] {
            if sk.parents()[c] == Some(k) {
                self.dir[c] = h;
            }
        }
    }

    /// The best pose toward a target out of its path's reach is that path straight, pointing
    /// at it. For each such target in turn: its path's joints after the first
    /// unbent by a fraction `t` (1, then halving) and the first re-aimed so the effector lies
    /// on the ray from the base to the target; the largest `t` that lowers `err` is kept (a
    /// stiff or limited path, or other targets pulling elsewhere, accept a partial one, or
    /// none). True if `err` fell.
    pub(super) fn try_straighten(&mut self, sk: &Skeleton, hard: bool) -> bool {
        let base = sk.base();
        let parents = sk.parents();
        let joints = sk.joints();
        for k in 0..self.act.len() {
            let a = self.act[k];
            if a.angle {
                continue;
            }
            let to_t = a.target - base;
            let path = &mut self.unstick.path;
            path.clear();
            path.extend(std::iter::successors(Some(a.bone), |&c| parents[c]));
            let length: f64 = path.iter().map(|&c| joints[c].length).sum();
            if to_t.length() <= length {
                continue;
            }
            path.reverse();
            let root = path[0];
            let mut t = 1.0;
            for _ in 0..STRAIGHTEN_TRIES {
                self.trial.clone_from(&self.angles);
                for &c in &self.unstick.path[1..] {
                    self.trial[c] *= 1.0 - t;
                }
                self.trial_fk.run(sk, &self.trial, directions);
                let d = self.trial_fk.tip[a.bone] - base;
                self.trial[root] += wrap(to_t.y.atan2(to_t.x) - d.y.atan2(d.x));
                if hard {
                    for &c in &self.unstick.path {
                        self.trial[c] = clamp_joint(&joints[c], self.trial[c]);
                    }
                }
                self.trial_fk.run(sk, &self.trial, directions);
                self.fence
                    .keep_free(sk, &self.angles, &mut self.trial, &mut self.trial_fk);
                let o = self.err_of(self.sq_sum(&self.trial_fk), joints, &self.trial);
                if o < self.obj {
                    self.accept_trial();
                    self.obj = o;
                    self.how = GradientMove::Straighten;
                    return true;
                }
                t *= 0.5;
            }
        }
        false
    }

    /// After an iteration of two moves (a step that stood still, then an escape): the pose
    /// re-expressed as one step from the iteration's start, as the iteration trace records
    /// it (`last_angles` holds that start). The same pose but, in rare cases, for the last bits;
    /// the positions and `err` follow.
    pub(super) fn rebase(&mut self, sk: &Skeleton, hard: bool) {
        self.trial.clone_from(&self.angles);
        self.angles.clone_from(&self.last_angles);
        self.jump(sk, hard);
    }
}
