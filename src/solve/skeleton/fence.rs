//! Obstacles, once for every method: the fence that keeps a free pose free. Each method
//! proposes its poses as it always has; every proposal (a line search's trial, a CCD sweep, a
//! FABRIK pass, an accelerated step, the genetic algorithm's best) passes the fence before the
//! method weighs it, so what a method accepts is always free, and so is the way to it.
//!
//! **The motion between two poses** is the straight line in joint space, `q(t) = q0 + t dq`
//! (each turn the short way round). Along it no point of bone `b` moves faster than
//! `V_b = sum_j |dq_j| (P_b - S_j)` over the joints `j` of its path, `P_b` the path's length to
//! the bone's tip and `S_j` to joint `j`'s start: the farthest a point of `b` lies from joint
//! `j`. So a bone whose gap to an obstacle, less the clearance, is `m` cannot reach it before
//! `t + m / V_b` (two bones: `m / (V_a + V_b)`), and the fence advances by the smallest such
//! step, again and again (conservative advancement): every pose it passes is proved free, and
//! it stops at contact (a gap within [`CONTACT`] of the clearance) or at the proposal.
//!
//! **Cut, then slide.** A proposal that would enter is cut back to its free part, and the rest
//! of it slides along what it met: the part of the remaining step that would bring the nearest
//! points closer (the gradient of their distance, Maciejewski and Klein's closest-point
//! velocity, turned into joint space) is removed, and the fence advances along what is left,
//! up to [`SLIDES`] times. Limits hold: the slid pose is projected into them.
//!
//! Without obstacles and self-collision the fence is one flag's test: every solve is the
//! solve it was.

#![allow(clippy::needless_range_loop)] // index arithmetic over parallel per-bone arrays

use glam::DVec2;

use super::super::{SolveParams, clamp_joint, wrap};
use super::{Kinematics, Skeleton, directions};
use crate::model::{Against, Gap, gaps_below, share_joint};

/// A gap within this many pixels of the clearance is contact: the fence stops there.
const CONTACT: f64 = 1e-7;
/// Most advances along one motion (each proved free; the last reached is kept).
const ADVANCES: usize = 48;
/// Times the rest of a cut step slides along what it met.
const SLIDES: usize = 3;

/// The fence's settings and scratch (see the module docs).
#[derive(Debug, Clone, Default)]
pub(super) struct Fence {
    /// The body has obstacles or self-collision.
    pub(super) on: bool,
    clearance: f64,
    delta: Vec<f64>,
    pose: Vec<f64>,
    at: Vec<f64>,
    fk: Kinematics,
    speed: Vec<f64>,
    gaps: Vec<(usize, Against, Gap)>,
    grads: Vec<Vec<f64>>,
    /// Per bone: the sum of |dq| on its path, of |dq| S_j, and the path's length to its tip.
    sums: (Vec<f64>, Vec<f64>, Vec<f64>),
}

impl Fence {
    /// Set for a solve of `sk` with `params`.
    pub(super) fn begin(&mut self, sk: &Skeleton, params: &SolveParams) {
        self.on = sk.has_world();
        self.clearance = params.clearance;
    }

    /// Whether the positions `fk` keep the clearance.
    pub(super) fn free(&self, sk: &Skeleton, fk: &Kinematics) -> bool {
        !self.on || crate::model::margin(sk, fk, self.clearance) >= 0.0
    }

    /// Replaces the proposal `to` (with its positions `to_fk`) by the free part of the motion
    /// from the free pose `from`, slid along what it met (see the module docs). False (nothing
    /// changed) when the whole motion is free.
    #[inline(never)]
    pub(super) fn keep_free(
        &mut self,
        sk: &Skeleton,
        from: &[f64],
        to: &mut [f64],
        to_fk: &mut Kinematics,
    ) -> bool {
        if !self.on {
            return false;
        }
        let n = sk.len();
        self.delta.clear();
        // A limited joint turns within its limits; any other the short way round.
        let joints = sk.joints();
        let turn = |((&b, &a), j): ((&f64, &f64), &crate::model::Joint)| {
            if j.limits.is_some() {
                b - a
            } else {
                wrap(b - a)
            }
        };
        self.delta.extend(to.iter().zip(from).zip(joints).map(turn));
        self.at.clear();
        self.at.extend_from_slice(from);
        let mut t = self.advance(sk);
        if t >= 1.0 {
            return false;
        }
        for _ in 0..SLIDES {
            // The rest of the step from the contact pose, less its part toward what it met.
            for c in 0..n {
                self.delta[c] *= 1.0 - t;
            }
            if !self.slide_along(sk) {
                break;
            }
            // Into the limits.
            for c in 0..n {
                let a = clamp_joint(&joints[c], self.at[c] + self.delta[c]);
                self.delta[c] = a - self.at[c];
            }
            t = self.advance(sk);
            if t >= 1.0 {
                break;
            }
        }
        // The motion is the straight line from `from`: the slid pose is kept as far along
        // that line as it is free (the slides' corner may cut through what they went round).
        for c in 0..n {
            self.delta[c] = self.at[c] - from[c];
        }
        self.at.copy_from_slice(from);
        self.advance(sk);
        to.copy_from_slice(&self.at);
        to_fk.run(sk, to, directions);
        true
    }

    /// Whether the straight motion from the pose `from` to `to` is proved free (the whole
    /// of it; `from` free itself).
    #[cfg(feature = "bench")]
    #[inline(never)]
    fn reaches(&mut self, sk: &Skeleton, from: &[f64], to: &[f64]) -> bool {
        let joints = sk.joints();
        self.delta.clear();
        for ((&b, &a), j) in to.iter().zip(from).zip(joints) {
            self.delta.push(if j.limits.is_some() {
                b - a
            } else {
                wrap(b - a)
            });
        }
        self.at.clear();
        self.at.extend_from_slice(from);
        self.fk.run(sk, from, directions);
        crate::model::margin(sk, &self.fk, self.clearance) >= 0.0 && self.advance(sk) >= 1.0
    }

    /// Whether the bones of `sk` at the pose `angles` stay free while their lengths go
    /// straight to `lengths` (a tip moves at most the sum of the changes on its path).
    #[inline(never)]
    pub(super) fn lengths_free(&mut self, sk: &Skeleton, angles: &[f64], lengths: &[f64]) -> bool {
        if !self.on {
            return true;
        }
        let n = sk.len();
        let parents = sk.parents();
        let from = sk.lengths();
        self.speed.clear();
        for c in 0..n {
            let own = (lengths[c] - from[c]).abs();
            let v = parents[c].map_or(0.0, |p| self.speed[p]) + own;
            self.speed.push(v);
        }
        let mut body = sk.clone();
        let mut at = from.clone();
        let mut t = 0.0;
        for _ in 0..ADVANCES {
            for c in 0..n {
                at[c] = from[c] + t * (lengths[c] - from[c]);
            }
            body.set_slid_lengths(&at);
            self.fk.run(&body, angles, directions);
            let (dt, gap) = self.safe_step(&body);
            if gap < 0.0 || gap <= CONTACT {
                return false;
            }
            if t + dt >= 1.0 {
                return true;
            }
            t += dt;
        }
        false
    }

    /// Advances `at` along `delta` as far as is proved free (see the module docs), `at`
    /// left at the last pose reached; the fraction of `delta` taken (1: all of it).
    #[inline(never)]
    fn advance(&mut self, sk: &Skeleton) -> f64 {
        let n = sk.len();
        let parents = sk.parents();
        let joints = sk.joints();
        // Each bone's speed bound: A the sum of |dq| on its path, B the sum of |dq| S_j.
        self.speed.clear();
        self.speed.resize(n, 0.0);
        let (a, b, tip_len) = &mut self.sums;
        for v in [&mut *a, &mut *b, &mut *tip_len] {
            v.clear();
            v.resize(n, 0.0);
        }
        for c in 0..n {
            let (pa, pb, ps) = parents[c].map_or((0.0, 0.0, 0.0), |p| (a[p], b[p], tip_len[p]));
            let d = self.delta[c].abs();
            a[c] = pa + d;
            b[c] = pb + d * ps;
            tip_len[c] = ps + joints[c].length;
            self.speed[c] = a[c] * tip_len[c] - b[c];
        }
        if self.speed.iter().all(|&v| v == 0.0) {
            return 1.0;
        }
        self.pose.clear();
        self.pose.extend_from_slice(&self.at);
        let (mut t, mut free_t) = (0.0, 0.0);
        for _ in 0..ADVANCES {
            for c in 0..n {
                self.pose[c] = self.at[c] + t * self.delta[c];
            }
            self.fk.run(sk, &self.pose, directions);
            let (dt, gap) = self.safe_step(sk);
            if gap < 0.0 {
                // Rounding at contact: the last pose checked free stays.
                break;
            }
            free_t = t;
            if gap <= CONTACT {
                break;
            }
            if t + dt >= 1.0 {
                // The rest is proved free: the proposal itself.
                for c in 0..n {
                    self.at[c] += self.delta[c];
                }
                return 1.0;
            }
            t += dt;
        }
        // The pose at the fraction reached; the rest of `delta` is the caller's.
        for c in 0..n {
            self.at[c] += free_t * self.delta[c];
        }
        free_t
    }

    /// At the positions in `fk`: the largest step along `delta` proved free, and the
    /// smallest gap less the clearance.
    #[inline(never)]
    fn safe_step(&mut self, sk: &Skeleton) -> (f64, f64) {
        let n = sk.len();
        let c0 = self.clearance;
        let (mut dt, mut gap) = (f64::INFINITY, f64::INFINITY);
        for o in sk.obstacles() {
            for c in 0..n {
                let m = o.gap(self.fk.start[c], self.fk.tip[c]).distance - c0;
                gap = gap.min(m);
                if self.speed[c] > 0.0 {
                    dt = dt.min(m / self.speed[c]);
                }
            }
        }
        if sk.self_collision() {
            let parents = sk.parents();
            for i in 0..n {
                for j in i + 1..n {
                    if share_joint(parents, i, j) {
                        continue;
                    }
                    let fk = &self.fk;
                    let g =
                        crate::model::segment_gap(fk.start[i], fk.tip[i], fk.start[j], fk.tip[j]);
                    let m = g.distance - c0;
                    gap = gap.min(m);
                    let v = self.speed[i] + self.speed[j];
                    if v > 0.0 {
                        dt = dt.min(m / v);
                    }
                }
            }
        }
        (dt.max(0.0), gap)
    }

    /// Removes from `delta` its part toward each contact of the pose `at` (a gap within a
    /// hair of the smallest): the gradient of each contact's distance in joint space, and
    /// `delta` projected onto the half-spaces that do not close them. False when nothing of
    /// `delta` is left.
    #[inline(never)]
    fn slide_along(&mut self, sk: &Skeleton) -> bool {
        let n = sk.len();
        self.fk.run(sk, &self.at, directions);
        gaps_below(sk, &self.fk, f64::INFINITY, &mut self.gaps);
        let nearest = self
            .gaps
            .iter()
            .map(|g| g.2.distance)
            .fold(f64::INFINITY, f64::min);
        let limit = nearest + (0.5 * nearest).max(1e-6);
        let parents = sk.parents();
        let mut k = 0;
        for &(bone, with, g) in &self.gaps {
            if g.distance > limit {
                continue;
            }
            if k == self.grads.len() {
                self.grads.push(vec![0.0; n]);
            }
            let grad = &mut self.grads[k];
            grad.clear();
            grad.resize(n, 0.0);
            let away = g.on_bone - g.on_other;
            let len = away.length();
            if len == 0.0 {
                continue;
            }
            let u = away / len;
            // d|x - y| / dq_j = u . perp(x - p_j) over the joints of x's path (and minus, for
            // the other bone's point y).
            let mut add = |mut c: Option<usize>, x: DVec2, sign: f64| {
                while let Some(j) = c {
                    let r = x - self.fk.start[j];
                    grad[j] += sign * u.dot(DVec2::new(-r.y, r.x));
                    c = parents[j];
                }
            };
            add(Some(bone), g.on_bone, 1.0);
            if let Against::Bone(other) = with {
                add(Some(other), g.on_other, -1.0);
            }
            k += 1;
        }
        // Cyclic projections onto {g . d >= 0}.
        for _ in 0..8 {
            let mut any = false;
            for grad in &self.grads[..k] {
                let gd: f64 = grad.iter().zip(&self.delta).map(|(g, d)| g * d).sum();
                let gg: f64 = grad.iter().map(|g| g * g).sum();
                if gd < 0.0 && gg > 0.0 {
                    let f = gd / gg;
                    for (d, g) in self.delta.iter_mut().zip(grad) {
                        *d -= f * g;
                    }
                    any = true;
                }
            }
            if !any {
                break;
            }
        }
        self.delta.iter().any(|d| d.abs() > 1e-12)
    }
}

/// Whether the straight motion of `sk` from the pose `from` to `to` (canonical radians) keeps
/// `clearance` from every obstacle all the way, proved as the fence proves it (the bench's
/// random walks and tests).
#[cfg(feature = "bench")]
pub(crate) fn motion_is_free(sk: &Skeleton, from: &[f64], to: &[f64], clearance: f64) -> bool {
    let mut fence = Fence {
        on: sk.has_world(),
        clearance,
        ..Fence::default()
    };
    !fence.on || fence.reaches(sk, from, to)
}
