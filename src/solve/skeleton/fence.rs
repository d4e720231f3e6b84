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

use super::super::{SolveParams, clamp_joint, rank_by, wrap};
use super::contact::{Moving, Other, away, leave_step};
use super::{Kinematics, Skeleton, directions};
use crate::model::{Against, BROAD, Gap, Obstacle, Sweep, TOUCH, nearest_gaps, share_joint};

/// A gap within this many pixels of the clearance is contact: the fence stops there.
const CONTACT: f64 = 1e-7;
/// Most advances along one motion (each proved free; the last reached is kept).
const ADVANCES: usize = 48;
/// Times the rest of a cut step slides along what it met.
const SLIDES: usize = 3;
/// A gap within this many pixels of the clearance is near: the speed bound's steps shrink
/// with the gap there, so the step that the motion's second order proves is taken if longer.
const NEAR: f64 = 1.0;
/// A gap within this many pixels of the clearance is a contact that a slide lifts off from.
const LIFT_BAND: f64 = 1e-3;
/// How much of a slid step a contact asks to point away from it (the cosine's lower bound).
const LIFT: f64 = 0.1;
/// Most contacts one slide goes along (the nearest).
const MOST_CONTACTS: usize = 16;
/// A step below this fraction of the motion, from a contact, is no step: the fence stops.
const STALL: f64 = 1e-12;

/// What the motion being advanced changes: the joints' turns (`delta`) or the lengths.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
enum Motion {
    #[default]
    Turns,
    Lengths,
}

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
    /// What `delta` (or `grow`) moves, for the steps from a contact.
    motion: Motion,
    /// The lengths' change of a [`Motion::Lengths`] motion, per bone.
    grow: Vec<f64>,
    /// Per bone at the pose checked: its start's and tip's motion (see `contact.rs`), filled
    /// when some pair is at contact.
    ends: Vec<[Moving; 2]>,
    /// Per contact a slide removes: whether it is lifted off (see `slide_along`).
    lifts: Vec<bool>,
    /// The broad phase of self-collision's pairs.
    sweep: Sweep,
    /// The smallest gap (less the clearance) where the last advance stopped.
    stop_gap: f64,
    /// The pose the first slide of a cut step reached (empty: none cut short).
    first_leg: Vec<f64>,
}

impl Fence {
    /// Set for a solve of `sk` with `params`.
    pub(super) fn begin(&mut self, sk: &Skeleton, params: &SolveParams) {
        self.on = sk.has_world();
        self.clearance = params.clearance;
    }

    /// Whether the positions `fk` keep the clearance.
    pub(super) fn free(&self, sk: &Skeleton, fk: &Kinematics) -> bool {
        !self.on || crate::model::margin(sk, fk, self.clearance) >= -TOUCH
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
        let joints = sk.joints();
        self.pose.clear();
        self.pose.extend_from_slice(to);
        let mut t = self.straight_from(sk, from);
        if t >= 1.0 {
            return false;
        }
        if self.stop_gap > NEAR {
            // Cut short by the count of advances, nowhere near anything: nothing to slide
            // along, and the part proved is the motion's own.
            to.copy_from_slice(&self.at);
            to_fk.run(sk, to, directions);
            return true;
        }
        self.first_leg.clear();
        for leg in 0..SLIDES {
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
            if leg == 0 && t < 1.0 {
                self.first_leg.extend_from_slice(&self.at);
            }
            if t >= 1.0 {
                break;
            }
        }
        // The motion is the straight line from `from`: the slid pose is kept as far along
        // that line as it is free (the slides' corners may cut through what they went round).
        // Where that is cut short, the end of the first slide (which starts at, or next to,
        // `from`) is tried too, and the farther of the two kept.
        self.pose.clone_from(&self.at);
        let reach = self.straight_from(sk, from);
        if reach < 1.0 && !self.first_leg.is_empty() {
            let far = std::mem::take(&mut self.at);
            let moved = |q: &[f64]| -> f64 { q.iter().zip(from).map(|(a, b)| (a - b).abs()).sum() };
            let far_moved = moved(&far);
            self.pose.clone_from(&self.first_leg);
            self.straight_from(sk, from);
            if moved(&self.at) <= far_moved {
                self.at = far;
            }
        }
        to.copy_from_slice(&self.at);
        to_fk.run(sk, to, directions);
        true
    }

    /// `at` set as far along the straight motion from `from` to `pose` as is proved free
    /// (a limited joint turning within its limits, any other the short way round); the
    /// fraction reached (1: all of it).
    fn straight_from(&mut self, sk: &Skeleton, from: &[f64]) -> f64 {
        let joints = sk.joints();
        self.delta.clear();
        for ((&b, &a), j) in self.pose.iter().zip(from).zip(joints) {
            let d = b - a;
            self.delta
                .push(if j.limits.is_some() { d } else { wrap(d) });
        }
        self.at.clear();
        self.at.extend_from_slice(from);
        self.advance(sk)
    }

    /// Whether the straight motion from the pose `from` to `to` is proved free (the whole
    /// of it; `from` free itself).
    #[cfg(feature = "bench")]
    #[inline(never)]
    fn reaches(&mut self, sk: &Skeleton, from: &[f64], to: &[f64]) -> bool {
        self.fk.run(sk, from, directions);
        if crate::model::margin(sk, &self.fk, self.clearance) < -TOUCH {
            return false;
        }
        self.pose.clear();
        self.pose.extend_from_slice(to);
        self.straight_from(sk, from) >= 1.0
    }

    /// Whether the bones of `sk` at the pose `angles` stay free while the sliding bones'
    /// lengths go straight to `lengths` (each within its range; the fixed bones' entries are
    /// not read).
    #[inline(never)]
    pub(super) fn lengths_free(&mut self, sk: &Skeleton, angles: &[f64], lengths: &[f64]) -> bool {
        if !self.on {
            return true;
        }
        let to: Vec<f64> = (sk.joints().iter().zip(lengths))
            .map(|(j, &l)| j.slide.map_or(j.length, |s| s.clamp(l)))
            .collect();
        self.lengths_reach(sk, angles, &to) >= 1.0
    }

    /// How far (the fraction, 1: all of it) the bones of `sk` at the pose `angles` are proved
    /// to stay free while every length goes straight from its length to `lengths` (a tip
    /// moves at most the sum of the changes on its path): a stretch, its release, a slide.
    #[inline(never)]
    pub(super) fn lengths_reach(&mut self, sk: &Skeleton, angles: &[f64], lengths: &[f64]) -> f64 {
        if !self.on {
            return 1.0;
        }
        let n = sk.len();
        let parents = sk.parents();
        let from = sk.lengths();
        self.motion = Motion::Lengths;
        self.grow.clear();
        self.grow
            .extend(lengths.iter().zip(&from).map(|(l, f)| l - f));
        self.speed.clear();
        for c in 0..n {
            let v = parents[c].map_or(0.0, |p| self.speed[p]) + self.grow[c].abs();
            self.speed.push(v);
        }
        let mut body = sk.clone();
        let mut at = from.clone();
        let (mut t, mut free_t) = (0.0, 0.0);
        for _ in 0..ADVANCES {
            for c in 0..n {
                at[c] = from[c] + t * self.grow[c];
            }
            body.set_lengths_to_check(&at);
            self.fk.run(&body, angles, directions);
            let (dt, gap) = self.safe_step(&body, 1.0 - t + 1e-9);
            if gap < -TOUCH {
                break;
            }
            free_t = t;
            if gap <= CONTACT && dt <= STALL {
                break;
            }
            if t + dt >= 1.0 {
                free_t = 1.0;
                break;
            }
            t += dt;
        }
        self.motion = Motion::Turns;
        free_t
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
            let (dt, gap) = self.safe_step(sk, 1.0 - t + 1e-9);
            self.stop_gap = gap;
            if gap < -TOUCH {
                // Rounding at contact: the last pose checked free stays.
                break;
            }
            free_t = t;
            if gap <= CONTACT && dt <= STALL {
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
    /// smallest gap less the clearance, exact where they fall within `horizon` (the rest of
    /// the motion) and below a contact; beyond, they may be any larger value. A pair at contact (a gap within [`CONTACT`] of the
    /// clearance) takes the step that leaving it proves (see `contact.rs`), if longer.
    #[inline(never)]
    fn safe_step(&mut self, sk: &Skeleton, horizon: f64) -> (f64, f64) {
        let n = sk.len();
        let c0 = self.clearance;
        let (mut dt, mut gap) = (f64::INFINITY, f64::INFINITY);
        self.ends.clear();
        for o in sk.obstacles() {
            for c in 0..n {
                let g = o.gap(self.fk.start[c], self.fk.tip[c]);
                let m = g.distance - c0;
                gap = gap.min(m);
                if self.speed[c] > 0.0 {
                    let mut step = m / self.speed[c];
                    if m <= NEAR {
                        self.fill_ends(sk);
                        let other = match *o {
                            Obstacle::Circle { center, radius } => Other::Disc(center, radius),
                            Obstacle::Segment { a, b } => Other::Wall(a, b),
                        };
                        let leave = leave_step(self.ends[c], other, g.on_bone, g.on_other, c0);
                        step = step.max(leave);
                    }
                    dt = dt.min(step);
                }
            }
        }
        if sk.self_collision() {
            let mut pairs = std::mem::take(&mut self.sweep.pairs);
            if n < BROAD {
                pairs.clear();
                let parents = sk.parents();
                for i in 0..n {
                    for j in i + 1..n {
                        if !share_joint(parents, i, j) {
                            pairs.push((i, j));
                        }
                    }
                }
            } else {
                // Only the pairs that could meet within `reach` of the motion or are within
                // a contact of the clearance now (see `model/sweep.rs`); `reach` is the rest
                // of the motion, or less where the fastest bone would sweep past twice the
                // longest bone (its neighbours' gaps cut the step sooner anyway), and the
                // step found is at most `reach`.
                self.sweep.pairs = pairs;
                let fastest = self.speed.iter().copied().fold(0.0, f64::max);
                let longest = sk.joints().iter().map(|j| j.length).fold(0.0, f64::max);
                let reach = horizon.min(2.0 * longest / fastest.max(f64::MIN_POSITIVE));
                dt = dt.min(reach);
                let speed = &self.speed;
                let h = 0.5 * (c0 + CONTACT);
                self.sweep
                    .near(sk, &self.fk, &|c| speed[c] * reach + h, false);
                pairs = std::mem::take(&mut self.sweep.pairs);
            }
            for &(i, j) in &pairs {
                let fk = &self.fk;
                let g = crate::model::segment_gap(fk.start[i], fk.tip[i], fk.start[j], fk.tip[j]);
                let m = g.distance - c0;
                gap = gap.min(m);
                let v = self.relative_speed(sk, i, j);
                if v > 0.0 {
                    let mut step = m / v;
                    if m <= NEAR {
                        self.fill_ends(sk);
                        let other = Other::Bone(self.ends[j]);
                        let leave = leave_step(self.ends[i], other, g.on_bone, g.on_other, c0);
                        step = step.max(leave);
                    }
                    dt = dt.min(step);
                }
            }
            self.sweep.pairs = pairs;
        }
        (dt.max(0.0), gap)
    }

    /// How fast bones `i` and `j` may close on each other along the motion: the turns of
    /// the joints at or above their common ancestor move the two rigidly together, so only
    /// the joints below it count, each bone's `sum |dq_k| (P - S_k)` over its own part of the
    /// path (see the module docs). With the lengths changing, the sum of their speeds.
    #[inline]
    fn relative_speed(&self, sk: &Skeleton, i: usize, j: usize) -> f64 {
        if self.motion == Motion::Lengths {
            return self.speed[i] + self.speed[j];
        }
        let Some(c) = sk.common_ancestor(i, j) else {
            return self.speed[i] + self.speed[j];
        };
        let (a, b, tip_len) = &self.sums;
        let own = |k: usize| ((a[k] - a[c]) * tip_len[k] - (b[k] - b[c])).max(0.0);
        own(i) + own(j)
    }

    /// Every bone's ends' motion at the pose in `fk` (once per pose): their velocities along
    /// the motion and the bounds on their accelerations (see `contact.rs`).
    fn fill_ends(&mut self, sk: &Skeleton) {
        if !self.ends.is_empty() {
            return;
        }
        let n = sk.len();
        let parents = sk.parents();
        let joints = sk.joints();
        let fk = &self.fk;
        let perp = |v: DVec2| DVec2::new(-v.y, v.x);
        // Per bone, turns: the sums of dq_j and of dq_j p_j on its path (a point's velocity is
        // perp(W x - Q)); lengths: its tip's velocity.
        let mut turn: Vec<(f64, DVec2)> = Vec::with_capacity(n);
        for c in 0..n {
            let (start, tip) = (fk.start[c], fk.tip[c]);
            let ends = match self.motion {
                Motion::Turns => {
                    let (pw, pq) = parents[c].map_or((0.0, DVec2::ZERO), |p| turn[p]);
                    let (w, q) = (pw + self.delta[c], pq + self.delta[c] * start);
                    turn.push((w, q));
                    let (a, b, tip_len) = &self.sums;
                    let to_start = tip_len[c] - joints[c].length;
                    let sigma0 = (a[c] * to_start - b[c]).max(0.0);
                    [
                        Moving {
                            at: start,
                            velocity: perp(w * start - q),
                            accel: a[c] * sigma0,
                            speed: sigma0,
                        },
                        Moving {
                            at: tip,
                            velocity: perp(w * tip - q),
                            accel: a[c] * self.speed[c],
                            speed: self.speed[c],
                        },
                    ]
                }
                Motion::Lengths => {
                    let from = parents[c].map_or(DVec2::ZERO, |p| self.ends[p][1].velocity);
                    let below = parents[c].map_or(0.0, |p| self.speed[p]);
                    let dir = DVec2::from_angle(fk.abs[c]);
                    let straight = |at, velocity, speed| Moving {
                        at,
                        velocity,
                        accel: 0.0,
                        speed,
                    };
                    [
                        straight(start, from, below),
                        straight(tip, from + self.grow[c] * dir, self.speed[c]),
                    ]
                }
            };
            self.ends.push(ends);
        }
    }

    /// Removes from `delta` its part toward each contact of the pose `at` (a gap within a
    /// hair of the smallest): the gradient of each contact's distance in joint space, and
    /// `delta` projected onto the half-spaces that do not close them. False when nothing of
    /// `delta` is left.
    #[inline(never)]
    fn slide_along(&mut self, sk: &Skeleton) -> bool {
        let n = sk.len();
        self.fk.run(sk, &self.at, directions);
        nearest_gaps(sk, &self.fk, &mut self.gaps);
        if self.gaps.len() > MOST_CONTACTS {
            // The nearest few, in the order found (a long body folded on itself touches
            // itself in hundreds of places at once).
            let dist: Vec<f64> = self.gaps.iter().map(|g| g.2.distance).collect();
            let mut keep: Vec<usize> = (0..dist.len()).collect();
            rank_by(&mut keep, &dist);
            keep.truncate(MOST_CONTACTS);
            let at: Vec<f64> = keep.iter().map(|&k| k as f64).collect();
            let mut by: Vec<usize> = (0..keep.len()).collect();
            rank_by(&mut by, &at);
            let kept: Vec<_> = by.iter().map(|&k| self.gaps[keep[k]]).collect();
            self.gaps = kept;
        }
        let nearest = self
            .gaps
            .iter()
            .map(|g| g.2.distance)
            .fold(f64::INFINITY, f64::min);
        let limit = nearest + (0.5 * nearest).max(1e-6);
        let parents = sk.parents();
        let mut k = 0;
        self.lifts.clear();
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
            let (p, q) = (self.fk.start[bone], self.fk.tip[bone]);
            let other = match with {
                Against::Obstacle(o) => match sk.obstacles()[o] {
                    Obstacle::Circle { center, radius } => Other::Disc(center, radius),
                    Obstacle::Segment { a, b } => Other::Wall(a, b),
                },
                Against::Bone(j) => {
                    Other::Bone([self.fk.start[j], self.fk.tip[j]].map(|at| Moving {
                        at,
                        ..Moving::default()
                    }))
                }
            };
            let u = away([p, q], other, g.on_bone, g.on_other);
            if u == DVec2::ZERO {
                continue;
            }
            self.lifts.push(g.distance - self.clearance <= LIFT_BAND);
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
        // Cyclic projections onto {g . d >= 0}; a contact (within `LIFT_BAND`) asks a little
        // more, `g . d >= LIFT |g| |d|`: a step along its tangent alone would touch it all the
        // way, which no bound proves free, and the lift leaves it.
        let size = self.delta.iter().map(|d| d * d).sum::<f64>().sqrt();
        for _ in 0..8 {
            let mut any = false;
            for (grad, &lift) in self.grads[..k].iter().zip(&self.lifts) {
                let gd: f64 = grad.iter().zip(&self.delta).map(|(g, d)| g * d).sum();
                let gg: f64 = grad.iter().map(|g| g * g).sum();
                let want = if lift { LIFT * gg.sqrt() * size } else { 0.0 };
                if gd < want && gg > 0.0 {
                    let f = (gd - want) / gg;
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
