//! Leaving contact, proved: how far a motion may go from a pose where a bone touches
//! something (a gap within a hair of the clearance), where the fence's speed bound alone
//! proves no step at all.
//!
//! **A separating line.** The bone and what it touches (a disc, a wall, another bone) are
//! convex, so some unit normal `n` has every point of the bone on one side of a line and the
//! other on the other: `n . x >= support(n) + clearance` for every point `x` of the bone, the
//! support being the largest `n . y` over the other (`n . c + r` for a disc, the larger end
//! for a wall or a bone). Beyond that line no point is nearer than the clearance.
//!
//! **Each point's motion, to second order.** Along the straight motion in joint space a point
//! `x(t)` of the bone has the velocity `v = sum_j dq_j perp(x - p_j)` over the joints of its
//! path, and an acceleration at most `A sigma`, `A` the sum of `|dq_j|` on the path and
//! `sigma` the point's speed bound (the fence's). So
//! `n . x(t) >= n . x + t n . v - t^2 A sigma / 2`. The bound is affine along the bone (its
//! position, velocity and speed bound are), so its least value is at an end: checking the two
//! ends (and the other bone's two ends, moving the other way) checks every point.
//!
//! **The step** is the largest `t` for which every end's quadratic stays at or above the line,
//! maximised over a few candidate normals (the nearest points' direction, each segment's
//! perpendicular and direction): each candidate is a proof, so the best is too. A motion along
//! the outward normal gets a step; one that presses in gets none, as before.

use glam::DVec2;

use crate::model::{Obstacle, TOUCH, segment_gap};

/// A point of a bone (or of the other) along the motion: its position, its velocity, and the
/// bound on its acceleration (pixels per unit of the motion, squared).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Moving {
    pub(super) at: DVec2,
    pub(super) velocity: DVec2,
    pub(super) accel: f64,
    /// The bound on its speed all along the motion (the fence's).
    pub(super) speed: f64,
}

impl Moving {
    /// The point `s` of the way from `self` to `to` along a bone: position, velocity and both
    /// bounds are affine along a bone, so this is that point's own.
    fn toward(&self, to: &Moving, s: f64) -> Moving {
        Moving {
            at: self.at.lerp(to.at, s),
            velocity: self.velocity.lerp(to.velocity, s),
            accel: self.accel + s * (to.accel - self.accel),
            speed: self.speed + s * (to.speed - self.speed),
        }
    }
}

/// What a bone touches: a disc (`center`, `radius`), a fixed segment, or a moving bone's ends.
#[derive(Debug, Clone, Copy)]
pub(super) enum Other {
    Disc(DVec2, f64),
    Wall(DVec2, DVec2),
    Bone([Moving; 2]),
}

/// The largest fraction of the motion proved to keep `clearance` between the bone with the
/// ends `bone` and `other`, from a pose where their nearest points are `on_bone` and
/// `on_other` (0: none; infinite: the whole of any motion).
pub(super) fn leave_step(
    bone: [Moving; 2],
    other: Other,
    on_bone: DVec2,
    on_other: DVec2,
    clearance: f64,
) -> f64 {
    let whole = separated_step(bone, other, on_bone, on_other, clearance);
    // A bone along a disc's tangent lies on the separating line end to end, though only its
    // point of contact is near: then its part round the contact and the parts either side
    // are proved apart (each by its own nearest points' line, or the speed bound on its own
    // gap), and the least of their steps holds for the whole bone.
    let along = bone[1].at - bone[0].at;
    let l2 = along.length_squared();
    if l2 == 0.0 {
        return whole;
    }
    let at = ((on_bone - bone[0].at).dot(along) / l2).clamp(0.0, 1.0);
    let cuts = [0.0, (at - PART).max(0.0), (at + PART).min(1.0), 1.0];
    let mut parts = f64::INFINITY;
    for w in cuts.windows(2) {
        if w[1] <= w[0] {
            continue;
        }
        let piece = [
            bone[0].toward(&bone[1], w[0]),
            bone[0].toward(&bone[1], w[1]),
        ];
        parts = parts.min(piece_step(piece, other, clearance));
        if parts <= whole {
            return whole;
        }
    }
    whole.max(parts)
}

/// The fraction of a bone on either side of its point of contact that [`leave_step`] proves
/// apart as one part.
const PART: f64 = 0.1;

/// The step that proves the part `piece` of a bone and `other` apart: by the lines of its
/// own nearest points, or by its gap over the fastest its points and the other's move.
fn piece_step(piece: [Moving; 2], other: Other, clearance: f64) -> f64 {
    let (p, q) = (piece[0].at, piece[1].at);
    let (g, other_speed) = match other {
        Other::Disc(center, radius) => (Obstacle::Circle { center, radius }.gap(p, q), 0.0),
        Other::Wall(a, b) => (segment_gap(p, q, a, b), 0.0),
        Other::Bone(e) => (
            segment_gap(p, q, e[0].at, e[1].at),
            e[0].speed.max(e[1].speed),
        ),
    };
    let m = g.distance - clearance;
    let speed = piece[0].speed.max(piece[1].speed) + other_speed;
    let by_speed = if speed > 0.0 {
        m.max(0.0) / speed
    } else if m >= -TOUCH {
        f64::INFINITY
    } else {
        0.0
    };
    by_speed.max(separated_step(
        piece, other, g.on_bone, g.on_other, clearance,
    ))
}

/// The step the best of the candidate separating lines proves for the bone `bone`.
fn separated_step(
    bone: [Moving; 2],
    other: Other,
    on_bone: DVec2,
    on_other: DVec2,
    clearance: f64,
) -> f64 {
    let mut best = 0.0f64;
    for n in candidates(&bone, other, on_bone, on_other)
        .into_iter()
        .flatten()
    {
        for n in [n, -n] {
            best = best.max(step_along(n, &bone, other, clearance));
        }
    }
    best
}

/// The unit normal along which the bone from `bone[0]` to `bone[1]` and `other` part fastest
/// from the nearest points `on_bone` and `on_other`: a disc's radius through the bone's
/// point, else their direction, or where they touch (the same point) the candidate normal
/// that separates the two most.
pub(super) fn away(bone: [DVec2; 2], other: Other, on_bone: DVec2, on_other: DVec2) -> DVec2 {
    // A disc's outward normal is its radius through the nearest point, whichever side of the
    // rim rounding put that point (the nearest points' difference turns round inside it).
    if let Other::Disc(c, _) = other
        && let Some(u) = (on_bone - c).try_normalize()
    {
        return u;
    }
    if let Some(u) = (on_bone - on_other).try_normalize() {
        return u;
    }
    let still = |at| Moving {
        at,
        ..Moving::default()
    };
    let ends = bone.map(still);
    let mut best = (f64::NEG_INFINITY, DVec2::ZERO);
    for n in candidates(&ends, other, on_bone, on_other)
        .into_iter()
        .flatten()
    {
        for n in [n, -n] {
            let sep = separation(n, &ends, other);
            if sep > best.0 {
                best = (sep, n);
            }
        }
    }
    best.1
}

/// The least of `n . (x - y)` over the ends `x` of the bone and `y` of the other (a disc's
/// nearest point along `-n`): how far the line of normal `n` keeps them apart.
fn separation(n: DVec2, bone: &[Moving; 2], other: Other) -> f64 {
    let ends = other_ends(n, other);
    let mut sep = f64::INFINITY;
    for e in bone {
        for f in &ends {
            sep = sep.min(n.dot(e.at - f.at));
        }
    }
    sep
}

/// The normals tried: the nearest points' direction, each segment's perpendicular and
/// direction (a disc's radius through the contact).
fn candidates(
    bone: &[Moving; 2],
    other: Other,
    on_bone: DVec2,
    on_other: DVec2,
) -> [Option<DVec2>; 5] {
    let along = bone[1].at - bone[0].at;
    let mut c: [Option<DVec2>; 5] = [None; 5];
    c[0] = (on_bone - on_other).try_normalize();
    c[1] = along.perp().try_normalize();
    c[2] = along.try_normalize();
    match other {
        Other::Disc(center, _) => c[3] = (on_bone - center).try_normalize(),
        Other::Wall(a, b) => {
            c[3] = (b - a).perp().try_normalize();
            c[4] = (b - a).try_normalize();
        }
        Other::Bone(ends) => {
            c[3] = (ends[1].at - ends[0].at).perp().try_normalize();
            c[4] = (ends[1].at - ends[0].at).try_normalize();
        }
    }
    c
}

/// The other's points that bound it along `-n`: a disc's nearest point twice, a wall's or a
/// bone's ends.
fn other_ends(n: DVec2, other: Other) -> [Moving; 2] {
    let still = |at| Moving {
        at,
        ..Moving::default()
    };
    match other {
        Other::Disc(c, r) => [still(c + r * n), still(c + r * n)],
        Other::Wall(a, b) => [still(a), still(b)],
        Other::Bone(ends) => ends,
    }
}

/// The step that the separating normal `n` proves (0 when it does not separate).
fn step_along(n: DVec2, bone: &[Moving; 2], other: Other, clearance: f64) -> f64 {
    let ends = other_ends(n, other);
    let mut t = f64::INFINITY;
    for e in bone {
        for f in &ends {
            let h = n.dot(e.at - f.at) - clearance;
            let w = n.dot(e.velocity - f.velocity);
            t = t.min(root(h, w, e.accel + f.accel));
            if t == 0.0 {
                return 0.0;
            }
        }
    }
    t
}

/// The least `t >= 0` where `h + w t - a t^2 / 2` falls below zero (infinite if never; 0 if
/// it starts below).
fn root(h: f64, w: f64, a: f64) -> f64 {
    if h < -TOUCH {
        return 0.0;
    }
    let h = h.max(0.0);
    if a <= 0.0 {
        return if w >= 0.0 { f64::INFINITY } else { h / -w };
    }
    (w + (w * w + 2.0 * a * h).sqrt()) / a
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(at: DVec2, velocity: DVec2, accel: f64) -> Moving {
        Moving {
            at,
            velocity,
            accel,
            speed: 2.0 * velocity.length(),
        }
    }

    #[test]
    fn a_bone_touching_a_disc_may_leave_it_but_not_press_in() {
        // The bone from (200, 0) to (300, 0) touches the disc at (250, 30) radius 30 from
        // below; moving down (away) is free for a while, moving up is not.
        let disc = Other::Disc(DVec2::new(250.0, 30.0), 30.0);
        let (on_bone, on_other) = (DVec2::new(250.0, 0.0), DVec2::new(250.0, 0.0));
        let down = [
            point(DVec2::new(200.0, 0.0), DVec2::new(0.0, -10.0), 1.0),
            point(DVec2::new(300.0, 0.0), DVec2::new(0.0, -10.0), 1.0),
        ];
        let t = leave_step(down, disc, on_bone, on_other, 0.0);
        assert!(t >= 20.0 - 1e-9, "{t}");
        let up = down.map(|m| Moving {
            velocity: -m.velocity,
            ..m
        });
        assert_eq!(leave_step(up, disc, on_bone, on_other, 0.0), 0.0);
    }

    #[test]
    fn a_bone_along_a_tangent_may_turn_off_the_disc_about_a_point_away_from_the_contact() {
        // The bone from (0, -95) to (0, 5) touches the disc at (50, 0) radius 50 at (0, 0)
        // and turns about (0, -62): its start moves toward the disc's side of the tangent,
        // its tip and the contact away. The tangent alone proves nothing; its parts do.
        let disc = Other::Disc(DVec2::new(50.0, 0.0), 50.0);
        let pivot = DVec2::new(0.0, -62.0);
        let turn = |at: DVec2| {
            let r = at - pivot;
            point(at, DVec2::new(-r.y, r.x), 1.2 * r.length())
        };
        let bone = [turn(DVec2::new(0.0, -95.0)), turn(DVec2::new(0.0, 5.0))];
        let (on_bone, on_other) = (DVec2::ZERO, DVec2::ZERO);
        let whole = separated_step(bone, disc, on_bone, on_other, 0.0);
        assert_eq!(whole, 0.0);
        let t = leave_step(bone, disc, on_bone, on_other, 0.0);
        assert!(t > 1e-3, "{t}");
        // Sound: sampled along the bound's own worst case, every point stays out. The motion
        // is a rotation about the pivot by t (angle units of the velocities above).
        for k in 0..=100 {
            let a = t * k as f64 / 100.0;
            let (s, c) = a.sin_cos();
            for j in 0..=50 {
                let x = bone[0].at.lerp(bone[1].at, j as f64 / 50.0) - pivot;
                let y = pivot + DVec2::new(c * x.x - s * x.y, s * x.x + c * x.y);
                assert!(
                    (y - DVec2::new(50.0, 0.0)).length() >= 50.0 - 1e-9,
                    "{a} {y}"
                );
            }
        }
    }

    #[test]
    fn a_bone_turning_about_a_point_it_touches_is_free() {
        // The bone from the origin (a fixed joint) touches a wall of zero length there; a turn
        // about the origin moves its tip across its own direction, never toward the point.
        let wall = Other::Wall(DVec2::ZERO, DVec2::ZERO);
        let bone = [
            point(DVec2::ZERO, DVec2::ZERO, 0.0),
            point(DVec2::new(100.0, 0.0), DVec2::new(0.0, 10.0), 1.0),
        ];
        let t = leave_step(bone, wall, DVec2::ZERO, DVec2::ZERO, 0.0);
        assert!(t > 10.0, "{t}");
    }

    #[test]
    fn a_disc_s_normal_points_out_even_when_rounding_puts_the_bone_a_hair_inside() {
        let disc = Other::Disc(DVec2::new(0.0, 50.0), 50.0);
        let bone = [DVec2::new(-10.0, 1e-13), DVec2::new(10.0, 1e-13)];
        // The nearest point of the bone 1e-13 inside the rim, the rim's point just below it.
        let u = away(bone, disc, DVec2::new(0.0, 1e-13), DVec2::ZERO);
        assert!((u - DVec2::new(0.0, -1.0)).length() < 1e-12, "{u}");
    }

    #[test]
    fn two_bones_parting_are_free_and_closing_are_not() {
        let other = |v: f64| {
            Other::Bone([
                point(DVec2::new(0.0, 10.0), DVec2::new(0.0, v), 0.5),
                point(DVec2::new(100.0, 10.0), DVec2::new(0.0, v), 0.5),
            ])
        };
        let bone = [
            point(DVec2::new(0.0, 0.0), DVec2::new(0.0, -1.0), 0.5),
            point(DVec2::new(100.0, 0.0), DVec2::new(0.0, -1.0), 0.5),
        ];
        let (a, b) = (DVec2::new(50.0, 0.0), DVec2::new(50.0, 10.0));
        // 10 px apart, a clearance of 10: touching at the clearance.
        assert!(leave_step(bone, other(1.0), a, b, 10.0) > 1.0);
        assert_eq!(leave_step(bone, other(-3.0), a, b, 10.0), 0.0);
    }
}
