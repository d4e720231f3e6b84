//! FABRIK with several end effectors: forward passes from every effector, sub-bases at the
//! weighted centroid, the backward pass from the base; a pass that does not pay is tried part of
//! the way, then replaced by a CCD sweep.

#![allow(clippy::needless_range_loop)] // index arithmetic over parallel per-bone arrays

use super::*;

/// Halvings of a FABRIK pass that overshoots.
const PART_WAY_HALVINGS: usize = 4;

impl SolveState {
    /// One forward-and-backward pass into `trial`/`trial_fk`.
    pub(super) fn fabrik_pass(&mut self, sk: &Skeleton) {
        let n = sk.len();
        let joints = sk.joints();
        let parents = sk.parents();
        // Forward: from the leaves in, each active bone's proposed tip (`fwd`) and start.
        self.fwd.clear();
        self.fwd.resize(2 * n, DVec2::ZERO);
        self.sums.clear();
        self.sums.resize(n, Sums::default());
        for a in self.act.iter().filter(|a| !a.angle) {
            let s = &mut self.sums[a.bone];
            s.w += a.weight;
            s.wt += a.weight * a.target;
        }
        // sums[c].w, .wt: weight and weighted proposals for c's tip so far (its own effector's
        // target, then its children's proposed starts, each weighted by its subtree's weight).
        for c in (0..n).rev() {
            let (lo, hi) = self.range[c];
            if lo == hi {
                continue;
            }
            let s = self.sums[c];
            let q = s.wt / s.w;
            let old = self.fk.start[c];
            let dir = old - q;
            let len = dir.length();
            // Aristidou and Lasenby's orientation constraint: a bone with an angle goal is
            // laid along it, its start that far back from its proposed tip.
            let along = self.act[lo..hi]
                .iter()
                .take_while(|a| a.bone == c)
                .find(|a| a.angle);
            let st = if let Some(a) = along {
                q - joints[c].length * a.target
            } else if len > 0.0 {
                q + dir * (joints[c].length / len)
            } else {
                q - joints[c].length * DVec2::new(self.fk.abs[c].cos(), self.fk.abs[c].sin())
            };
            self.fwd[2 * c] = q;
            self.fwd[2 * c + 1] = st;
            let subtree_w = self.weight_prefix[hi] - self.weight_prefix[lo];
            if let Some(p) = parents[c] {
                let ps = &mut self.sums[p];
                ps.w += subtree_w;
                ps.wt += subtree_w * st;
            }
        }
        // Backward: from the base out, each active bone laid toward its proposed tip.
        self.trial.clear();
        self.trial_fk.abs.clear();
        self.trial_fk.start.clear();
        self.trial_fk.tip.clear();
        for c in 0..n {
            let (p, a0) = match parents[c] {
                Some(p) => (self.trial_fk.tip[p], self.trial_fk.abs[p]),
                None => (sk.base(), 0.0),
            };
            let old = self.angles[c];
            let j = &joints[c];
            let (lo, hi) = self.range[c];
            let rel = if lo == hi {
                old
            } else {
                let d = self.fwd[2 * c] - p;
                if d.length_squared() > 0.0 {
                    let want = old + wrap(d.y.atan2(d.x) - a0 - old);
                    clamp_joint(j, old + (want - old) / (1.0 + j.stiffness))
                } else {
                    old
                }
            };
            let a = a0 + rel;
            let (sn, cs) = sin_cos(a);
            self.trial.push(rel);
            self.trial_fk.abs.push(a);
            self.trial_fk.start.push(p);
            self.trial_fk.tip.push(p + j.length * DVec2::new(cs, sn));
        }
    }

    pub(super) fn fabrik(&mut self, sk: &Skeleton, params: &SolveParams) -> usize {
        let mut s2 = self.sq_sum(&self.fk);
        let mut iterations = 0;
        while self.unmet(&self.fk, params) && iterations < params.max_iterations {
            iterations += 1;
            self.mark();
            self.fabrik_pass(sk);
            let mut detail = self.rec.on.then(|| self.fabrik_detail(sk));
            self.cap_pass(sk);
            self.fence
                .keep_free(sk, &self.angles, &mut self.trial, &mut self.trial_fk);
            let mut new = self.sq_sum(&self.trial_fk);
            if new.is_nan() || new >= s2 {
                // A full pass overshoots: part of the way, along the pass's change of angles.
                new = self.fabrik_part_way(sk, s2);
            }
            if new < s2 {
                // trial <-> angles: `trial` holds the pose before the pass, as accelerate wants.
                self.accept_trial();
                new = self.accelerate(sk, new);
                if let Some(Detail::Fabrik(f)) = &mut detail {
                    f.accepted = true;
                }
            } else {
                // The centroid is no least-squares compromise: a CCD sweep instead.
                self.trial.clone_from(&self.angles);
                self.ccd_sweep(sk);
                self.fence
                    .keep_free(sk, &self.trial, &mut self.angles, &mut self.fk);
                new = self.sq_sum(&self.fk);
                if new.is_nan() || new >= s2 {
                    self.angles.clone_from(&self.trial);
                    self.fk.run(sk, &self.angles, directions);
                    new = s2;
                }
            }
            let stop = self.settle_or_kick(sk, &mut s2, new, params.tolerance);
            if let Some(d) = detail {
                self.log(sk, true, d);
            }
            if stop {
                break;
            }
        }
        self.unkick_if_worse(sk);
        iterations
    }

    /// A pass (in `trial`) that turns some joint by more than [`MAX_TURN`] is scaled down to
    /// that, as the gradient and DLS steps are: a large first pass jumps into another basin of
    /// a multi-effector problem more often.
    pub(super) fn cap_pass(&mut self, sk: &Skeleton) {
        let dmax = self
            .trial
            .iter()
            .zip(&self.angles)
            .fold(0.0f64, |m, (p, a)| m.max((p - a).abs()));
        if dmax > MAX_TURN {
            let f = MAX_TURN / dmax;
            for ((p, &a), j) in self.trial.iter_mut().zip(&self.angles).zip(sk.joints()) {
                *p = clamp_joint(j, a + f * (*p - a));
            }
            self.trial_fk.run(sk, &self.trial, directions);
        }
    }

    /// After a pass (in `trial`) that did not lower the sum `s2`: the poses a half, a quarter,
    /// ... of the way from the current one toward it, into `trial`/`trial_fk`; the sum of the
    /// first that is lower (or of the last tried).
    pub(super) fn fabrik_part_way(&mut self, sk: &Skeleton, s2: f64) -> f64 {
        self.dir.clear();
        self.dir
            .extend(self.trial.iter().zip(&self.angles).map(|(p, a)| p - a));
        let mut new = f64::NAN;
        let mut f = 0.5;
        for _ in 0..PART_WAY_HALVINGS {
            self.trial.clear();
            for ((&a, &d), j) in self.angles.iter().zip(&self.dir).zip(sk.joints()) {
                self.trial.push(clamp_joint(j, a + f * d));
            }
            self.trial_fk.run(sk, &self.trial, directions);
            self.fence
                .keep_free(sk, &self.angles, &mut self.trial, &mut self.trial_fk);
            new = self.sq_sum(&self.trial_fk);
            if new < s2 {
                break;
            }
            f *= 0.5;
        }
        new
    }
}
