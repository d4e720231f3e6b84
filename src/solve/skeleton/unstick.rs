//! The escape from a pose whose every lever points along its error (Caliko #25, the FABRIK
//! paper's section 5.4): a straight path from the base to an effector whose target lies on its
//! own line, nearer than the path's length. Every joint's turn moves that effector across the
//! line, so CCD turns nothing, a FABRIK pass puts the pose back, and the Jacobian has no
//! column along the error. When such a solve stops short of its targets, the path is folded a
//! little, once per solve, and the method goes on; if the solve then ends farther from its
//! targets than before the fold, the pose before it is put back.

#![allow(clippy::needless_range_loop)] // index arithmetic over parallel per-bone arrays

use super::*;

/// The fold's amplitude, radians.
const KICK: f64 = 0.05;

/// The fold that brings a straight path's end back along its line: per bone of the path (in
/// order from the base, `lengths` theirs), the change of relative angle that bends the first
/// half of the length one way and the second half the other, so that the end does not move
/// sideways to first order but comes closer along the line. Unit amplitude, into `out`.
pub(crate) fn fold_bend(lengths: impl Iterator<Item = f64> + Clone, out: &mut Vec<f64>) {
    let reach: f64 = lengths.clone().sum();
    let half = 0.5 * reach;
    let mut s = 0.0;
    // phi_k: absolute bend of bone k; +1 on the first half of the length, -1 after.
    out.clear();
    let mut mean = 0.0;
    for l in lengths {
        let phi = if s + 0.5 * l < half { 1.0 } else { -1.0 };
        s += l;
        mean += phi * l;
        out.push(phi);
    }
    mean /= reach;
    let mut prev = 0.0;
    let mut any = false;
    for d in out.iter_mut() {
        let phi = *d - mean;
        *d = phi - prev;
        any |= d.abs() > 1e-12;
        prev = phi;
    }
    if !any && let Some(first) = out.first_mut() {
        // One bone: turning it is the only move.
        *first = 1.0;
    }
}

/// The escape's state within one solve.
#[derive(Debug, Clone, Default)]
pub(super) struct Unstick {
    used: bool,
    /// The pose before the fold and its `sum w d^2`.
    saved: Vec<f64>,
    saved_s2: f64,
    pub(super) path: Vec<usize>,
    pub(super) bend: Vec<f64>,
    /// The level fold's pose (see [`SolveState::level_fold`]).
    fold: Vec<f64>,
}

impl Unstick {
    pub(super) fn reset(&mut self) {
        self.used = false;
    }
}

impl SolveState {
    /// The first effector with a target farther than `tolerance` whose path from the base is
    /// blind to its error (every pivot on the line through the effector along its error, within
    /// 1e-9 of the reach), with
    /// the target nearer the base than the path's length: its path's bones into
    /// `unstick.path`, from the base.
    pub(super) fn blind_path(&mut self, sk: &Skeleton, tolerance: f64) -> bool {
        let parents = sk.parents();
        let joints = sk.joints();
        for a in self.act.iter().filter(|a| !a.angle) {
            let e = self.fk.tip[a.bone];
            let err = a.target - e;
            let d = err.length();
            if d.is_nan() || d <= tolerance {
                continue;
            }
            let path = &mut self.unstick.path;
            path.clear();
            let mut b = Some(a.bone);
            let mut length = 0.0;
            let mut blind = true;
            while let Some(c) = b {
                let lever = e - self.fk.start[c];
                // The pivot's distance from the line through the effector along its error.
                blind &= lever.perp_dot(err).abs() <= 1e-9 * self.reach * d;
                length += joints[c].length;
                path.push(c);
                b = parents[c];
            }
            if blind && (a.target - sk.base()).length() <= length {
                path.reverse();
                return true;
            }
        }
        false
    }

    /// At a solve's standstill short of the targets (the pose's `sum w d^2` is `s2`): folds a
    /// blind path (see [`SolveState::blind_path`]) by [`KICK`] within the limits, once per solve,
    /// and remembers the pose before. False (and nothing changed) if the fold was used or no
    /// path is blind.
    pub(super) fn kick(&mut self, sk: &Skeleton, tolerance: f64, s2: f64) -> bool {
        if self.unstick.used || !self.blind_path(sk, tolerance) {
            return false;
        }
        self.unstick.used = true;
        self.unstick.saved.clone_from(&self.angles);
        self.unstick.saved_s2 = s2;
        let joints = sk.joints();
        let u = &mut self.unstick;
        fold_bend(u.path.iter().map(|&c| joints[c].length), &mut u.bend);
        for (&c, &b) in u.path.iter().zip(&u.bend) {
            self.angles[c] = clamp_joint(&joints[c], self.angles[c] + KICK * b);
        }
        self.fk.run(sk, &self.angles, directions);
        // Among obstacles, as far along the straight way to the fold as the fence lets.
        let saved = &self.unstick.saved;
        self.fence
            .keep_free(sk, saved, &mut self.angles, &mut self.fk);
        self.anderson.reset();
        true
    }

    /// The end of a CCD or FABRIK iteration that brought `sum w d^2` from `s2` to `new`: `s2`
    /// updated, and at a standstill the fold tried ([`SolveState::kick`]); the distance kept
    /// (when tracing). True when the solve ends here.
    pub(super) fn settle_or_kick(
        &mut self,
        sk: &Skeleton,
        s2: &mut f64,
        new: f64,
        tolerance: f64,
    ) -> bool {
        let stuck = settled(s2, new, self.total_w);
        let kicked = stuck && self.kick(sk, tolerance, *s2);
        if kicked {
            *s2 = self.sq_sum(&self.fk);
        }
        self.push_trace();
        stuck && !kicked
    }

    /// At the end of a solve: the pose before the fold if the fold left the targets farther
    /// (the last iteration's record amended).
    pub(super) fn unkick_if_worse(&mut self, sk: &Skeleton) {
        if !self.unstick.used || self.sq_sum(&self.fk) <= self.unstick.saved_s2 {
            return;
        }
        // Among obstacles only when the way to it from the pose before the last iteration
        // (whose record it becomes) is free.
        if self.fence.on {
            self.trial.clone_from(&self.unstick.saved);
            let back = &mut self.trial;
            if (self.fence).keep_free(sk, &self.last_pose, back, &mut self.trial_fk) {
                return;
            }
        }
        self.angles.clone_from(&self.unstick.saved);
        self.fk.run(sk, &self.angles, directions);
        if self.rec.on {
            let s2 = self.sq_sum(&self.fk);
            let err = self.err_of(s2, sk.joints(), &self.angles);
            let px = self.worst(&self.fk.tip);
            self.rec.amend_last(sk.joints(), &self.angles, err, px);
        }
    }

    /// The first step of a straight path toward an aim off its end (DLS's first iteration):
    /// its Jacobian has no column along its own line, so a linear model cannot see how far
    /// the end must come back along it. For the first target farther than `tolerance` whose
    /// path from the base is straight (every bone's angle after the first within 1e-12 rad of
    /// 0) and whose aim lies nearer than the path's length along its line: the fold of
    /// [`fold_bend`] whose amplitude `a` brings the end of the evenly folded path,
    /// `length cos a` along the line, level with the aim there, bent toward the aim's side,
    /// within the limits. The pose is kept for [`SolveState::take_fold`]; its `sum w d^2`.
    pub(super) fn level_fold(&mut self, sk: &Skeleton, tolerance: f64) -> Option<f64> {
        let parents = sk.parents();
        let joints = sk.joints();
        let k = (0..self.act.len()).find(|&k| {
            let a = &self.act[k];
            if a.angle || (a.target - self.fk.tip[a.bone]).length() <= tolerance {
                return false;
            }
            let mut b = a.bone;
            while let Some(p) = parents[b] {
                if self.angles[b].abs() > 1e-12 {
                    return false;
                }
                b = p;
            }
            true
        })?;
        let path = &mut self.unstick.path;
        path.clear();
        let mut b = Some(self.act[k].bone);
        while let Some(c) = b {
            path.push(c);
            b = parents[c];
        }
        path.reverse();
        let length: f64 = path.iter().map(|&c| joints[c].length).sum();
        let root = path[0];
        let (s, c) = self.fk.abs[root].sin_cos();
        let rel = self.dls.aim[k] - self.fk.start[root];
        let along = rel.dot(DVec2::new(c, s)) / length;
        if path.len() < 2 || along.is_nan() || along >= 1.0 - 1e-9 {
            return None;
        }
        let side = if rel.dot(DVec2::new(-s, c)) < 0.0 {
            -1.0
        } else {
            1.0
        };
        let amplitude = side * along.max(-1.0).acos();
        let u = &mut self.unstick;
        fold_bend(u.path.iter().map(|&c| joints[c].length), &mut u.bend);
        u.fold.clone_from(&self.angles);
        for (&c, &b) in u.path.iter().zip(&u.bend) {
            u.fold[c] = clamp_joint(&joints[c], self.angles[c] + amplitude * b);
        }
        self.trial_fk.run(sk, &self.unstick.fold, directions);
        let fold = &mut self.unstick.fold;
        self.fence
            .keep_free(sk, &self.angles, fold, &mut self.trial_fk);
        Some(self.sq_sum(&self.trial_fk))
    }

    /// The pose of the last [`SolveState::level_fold`] made the current one.
    pub(super) fn take_fold(&mut self, sk: &Skeleton) {
        self.angles.clone_from(&self.unstick.fold);
        self.fk.run(sk, &self.angles, directions);
    }
}
