//! Poles, once for every method: after a solve, an effector's path whose inner joints (the
//! joints of its bones but the base's) lie on the other side of the line from the base to its
//! target than its pole is mirrored about that line. A reflection about a line through the
//! base and the target keeps the base where it is and every distance to the target, so the
//! mirror pose reaches exactly as far: it is taken only when no goal of the body ends farther
//! (within rounding) and every mirrored joint stays within its limits, so a pole never costs
//! reach. A pole on the line states no preference.

use super::*;

impl SolveState {
    /// Mirrors, for each effector with a target and a pole (in `act` order), its path's pose
    /// when that puts its inner joints on the pole's side (see the module docs). True if some
    /// path was mirrored.
    pub(super) fn apply_poles(&mut self, sk: &Skeleton) -> bool {
        let effs = sk.effectors();
        if !effs.iter().any(|e| e.pole.is_some()) {
            return false;
        }
        let mut mirrored = false;
        for k in 0..self.act.len() {
            let a = self.act[k];
            let Some(pole) = effs[a.eff].pole.filter(|_| !a.angle) else {
                continue;
            };
            mirrored |= self.mirror_toward(sk, a.bone, a.target, pole);
        }
        mirrored
    }

    /// The mirror of the path to `bone` about the line from the base to `target`, taken when
    /// its inner joints' mean signed side is not `pole`'s and the mirror costs no goal.
    fn mirror_toward(&mut self, sk: &Skeleton, bone: usize, target: DVec2, pole: DVec2) -> bool {
        let parents = sk.parents();
        let joints = sk.joints();
        let path = &mut self.unstick.path;
        path.clear();
        path.extend(std::iter::successors(Some(bone), |&c| parents[c]));
        path.reverse();
        if path.len() < 2 {
            return false;
        }
        let base = sk.base();
        let line = target - base;
        let len = line.length();
        if len.is_nan() || len <= 1e-9 * self.reach.max(1.0) || !len.is_finite() {
            return false;
        }
        let u = line / len;
        let side = |p: DVec2| u.perp_dot(p - base);
        let pole_side = side(pole);
        if pole_side.abs() <= 1e-9 * self.reach.max(1.0) {
            return false;
        }
        // The inner joints are the tips of the path's bones but its last.
        let mean: f64 = path[..path.len() - 1]
            .iter()
            .map(|&c| side(self.fk.tip[c]))
            .sum();
        if mean * pole_side >= 0.0 {
            return false;
        }
        // The reflection, as a step from the pose: the root's direction mirrored about the
        // line's, every other relative angle negated.
        let mut step = std::mem::take(&mut self.step);
        step.clear();
        step.resize(self.angles.len(), 0.0);
        let phi = line.y.atan2(line.x);
        let root = path[0];
        step[root] = wrap(2.0 * phi - 2.0 * self.angles[root]);
        for &c in &path[1..] {
            step[c] = -2.0 * self.angles[c];
        }
        self.trial_along(sk, &step, 1.0, false);
        self.step = step;
        let path = &self.unstick.path;
        let outside = |c: &usize| {
            joints[*c]
                .limits
                .is_some_and(|l| !l.contains(self.trial[*c]))
        };
        if path.iter().any(outside) {
            return false;
        }
        let slack = 1e-9 * self.reach.max(1.0);
        let no_farther = self.act.iter().all(|g| {
            let was = (g.at(&self.fk) - g.target).length();
            let now = (g.at(&self.trial_fk) - g.target).length();
            // An angle goal's chord is at most 2: its slack is the reach's share of it.
            now <= was + if g.angle { 1e-9 } else { slack }
        });
        if !no_farther {
            return false;
        }
        self.accept_trial();
        true
    }
}
