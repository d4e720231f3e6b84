//! Obstacles: circles and walls that no bone may enter. Bones are segments; a pose is *free*
//! when every bone keeps at least the clearance from every circle's disc and every wall, and
//! (with self-collision) from every other bone it shares no joint with. With clearance 0 a
//! bone may touch a disc or a wall, never enter the one or cross the other. The distances are
//! written once, here, for the solvers' fence, the start pose's check, the bench's count, the
//! landscape and the window's placing.

use glam::DVec2;

use super::skeleton::{Kinematics, Skeleton, std_directions};
use crate::error::Error;
use crate::limits::MAX_COORD;

/// A circle's disc or a wall (a segment between two points).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Obstacle {
    /// A disc: its center and radius (> 0), pixels.
    Circle {
        /// The center.
        center: DVec2,
        /// The radius, > 0.
        radius: f64,
    },
    /// A wall from `a` to `b` (a point when they are one).
    Segment {
        /// One end.
        a: DVec2,
        /// The other end.
        b: DVec2,
    },
}

/// The distance between a bone and an obstacle (or another bone), and the two points that
/// have it: on the bone, and on the other. Negative inside a disc (how far in) and across a
/// wall or a bone (how far the nearer end is from the other).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gap {
    /// Pixels; negative when the bone is inside a disc.
    pub distance: f64,
    /// The point of the bone nearest the other.
    pub on_bone: DVec2,
    /// The point of the other nearest the bone.
    pub on_other: DVec2,
}

/// What a bone of a pose that is not free meets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Against {
    /// The obstacle of this index (in the order given).
    Obstacle(usize),
    /// Another bone (canonical index), with self-collision.
    Bone(usize),
}

/// A bone nearer something than the clearance (see [`Skeleton::collision`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Collision {
    /// The bone, canonical index.
    pub bone: usize,
    /// What it meets.
    pub with: Against,
    /// Their distance, pixels (negative: inside a disc).
    pub distance: f64,
}

fn check(what: &str, values: &[f64]) -> Result<(), String> {
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        return Err(format!("{what}: every number must be finite (got {v})"));
    }
    if let Some(v) = values.iter().find(|v| v.abs() > MAX_COORD) {
        return Err(format!("{what}: {v} is beyond {MAX_COORD:e} pixels"));
    }
    Ok(())
}

impl Obstacle {
    /// A circle at `(x, y)` of radius `r`: finite, within [`MAX_COORD`], `r > 0`.
    pub fn circle(x: f64, y: f64, r: f64) -> Result<Self, String> {
        check("circle", &[x, y, r])?;
        if r <= 0.0 {
            return Err(format!("circle: the radius must be > 0 (got {r})"));
        }
        Ok(Obstacle::Circle {
            center: DVec2::new(x, y),
            radius: r,
        })
    }

    /// A wall from `(x1, y1)` to `(x2, y2)`: finite, within [`MAX_COORD`].
    pub fn segment(x1: f64, y1: f64, x2: f64, y2: f64) -> Result<Self, String> {
        check("segment", &[x1, y1, x2, y2])?;
        Ok(Obstacle::Segment {
            a: DVec2::new(x1, y1),
            b: DVec2::new(x2, y2),
        })
    }

    /// `circle:X,Y,R` or `segment:X1,Y1,X2,Y2`, as the `--obstacle` flag takes it.
    pub fn parse(text: &str) -> Result<Self, String> {
        let (kind, rest) = text
            .split_once(':')
            .ok_or_else(|| format!("{text:?}: expected circle:X,Y,R or segment:X1,Y1,X2,Y2"))?;
        let numbers: Vec<f64> = rest
            .split(',')
            .map(|s| s.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("{text:?}: expected numbers after {kind}:"))?;
        match (kind.trim(), numbers.as_slice()) {
            ("circle", &[x, y, r]) => Self::circle(x, y, r),
            ("segment", &[x1, y1, x2, y2]) => Self::segment(x1, y1, x2, y2),
            ("circle", n) => Err(format!(
                "{text:?}: a circle takes 3 numbers X,Y,R, got {}",
                n.len()
            )),
            ("segment", n) => Err(format!(
                "{text:?}: a segment takes 4 numbers X1,Y1,X2,Y2, got {}",
                n.len()
            )),
            (other, _) => Err(format!(
                "{text:?}: unknown obstacle {other:?} (expected circle or segment)"
            )),
        }
    }

    /// The flag's form of this obstacle (what [`Obstacle::parse`] reads back).
    pub fn to_flag(&self) -> String {
        match *self {
            Obstacle::Circle { center, radius } => {
                format!("circle:{},{},{}", center.x, center.y, radius)
            }
            Obstacle::Segment { a, b } => format!("segment:{},{},{},{}", a.x, a.y, b.x, b.y),
        }
    }

    /// How a message names obstacle `k` (from 1, in the order given).
    pub fn describe(&self, k: usize) -> String {
        let n = |v: f64| short(v);
        match *self {
            Obstacle::Circle { center, radius } => format!(
                "obstacle {} (circle at {},{} radius {})",
                k + 1,
                n(center.x),
                n(center.y),
                n(radius)
            ),
            Obstacle::Segment { a, b } => format!(
                "obstacle {} (segment {},{} to {},{})",
                k + 1,
                n(a.x),
                n(a.y),
                n(b.x),
                n(b.y)
            ),
        }
    }

    /// The gap between the bone from `p` to `q` and this obstacle.
    #[inline]
    pub fn gap(&self, p: DVec2, q: DVec2) -> Gap {
        match *self {
            Obstacle::Circle { center, radius } => {
                let x = nearest_on(p, q, center);
                let d = x - center;
                let len = d.length();
                let dir = if len > 0.0 { d / len } else { DVec2::X };
                Gap {
                    distance: len - radius,
                    on_bone: x,
                    on_other: center + radius * dir,
                }
            }
            Obstacle::Segment { a, b } => segment_gap(p, q, a, b),
        }
    }

    /// The distance from a point to the obstacle (negative inside a disc).
    pub fn distance_to(&self, point: DVec2) -> f64 {
        self.gap(point, point).distance
    }

    /// This obstacle moved by `by`.
    pub fn moved(&self, by: DVec2) -> Self {
        match *self {
            Obstacle::Circle { center, radius } => Obstacle::Circle {
                center: center + by,
                radius,
            },
            Obstacle::Segment { a, b } => Obstacle::Segment {
                a: a + by,
                b: b + by,
            },
        }
    }
}

/// A number as a message writes it: to a hundredth of a pixel (a point the window placed has
/// every digit of a mouse's float).
pub(crate) fn short(v: f64) -> String {
    crate::error::Num((v * 100.0).round() / 100.0).to_string()
}

/// The point of the segment `p..q` nearest `c`.
#[inline]
fn nearest_on(p: DVec2, q: DVec2, c: DVec2) -> DVec2 {
    let d = q - p;
    let l2 = d.length_squared();
    if l2 == 0.0 {
        return p;
    }
    let t = ((c - p).dot(d) / l2).clamp(0.0, 1.0);
    p + t * d
}

/// The gap between the segments `p..q` (a bone) and `a..b`: where they cross, minus the
/// distance of the end nearest the other (0 where one touches the other).
#[inline]
pub fn segment_gap(p: DVec2, q: DVec2, a: DVec2, b: DVec2) -> Gap {
    let (r, s) = (q - p, b - a);
    let denom = r.perp_dot(s);
    // Parallel (or nearly: the ratios below would be rounding over rounding) segments meet,
    // if at all, at an end, which the distances of the ends find.
    if denom.abs() > 1e-9 * r.length() * s.length() {
        let t = (a - p).perp_dot(s) / denom;
        let u = (a - p).perp_dot(r) / denom;
        if (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u) {
            // Crossing: how far the nearer end is from the other segment, negative (an end
            // on the other, a touch, is 0).
            let x = p + t * r;
            let depth = [
                (p - nearest_on(a, b, p)).length(),
                (q - nearest_on(a, b, q)).length(),
                (a - nearest_on(p, q, a)).length(),
                (b - nearest_on(p, q, b)).length(),
            ]
            .into_iter()
            .fold(f64::INFINITY, f64::min);
            return Gap {
                distance: -depth,
                on_bone: x,
                on_other: x,
            };
        }
    }
    let candidates = [
        (p, nearest_on(a, b, p)),
        (q, nearest_on(a, b, q)),
        (nearest_on(p, q, a), a),
        (nearest_on(p, q, b), b),
    ];
    let mut best = Gap {
        distance: f64::INFINITY,
        on_bone: p,
        on_other: a,
    };
    for (x, y) in candidates {
        let d = (x - y).length();
        if d < best.distance {
            best = Gap {
                distance: d,
                on_bone: x,
                on_other: y,
            };
        }
    }
    best
}

/// Whether bones `i < j` share a joint (one the other's parent, or both from one joint): such
/// bones are never checked against each other.
/// How far (pixels) a gap may fall below the clearance by rounding and still be a touch: a
/// pose solved to contact, its angles written back, may sit that much closer.
pub(crate) const TOUCH: f64 = 1e-10;

impl Skeleton {
    /// The lowest bone whose joint turns both bones `i` and `j` (an ancestor of both, or one
    /// of them; `None`: they share no joint above them): every turn at or above it moves the
    /// two together, rigidly, and changes no distance between them.
    #[inline]
    pub(crate) fn common_ancestor(&self, i: usize, j: usize) -> Option<usize> {
        let (lo, hi) = (i.min(j), i.max(j));
        let mut a = Some(lo);
        // Canonical order is depth first: bone `a`'s subtree is `a..end[a]`.
        while let Some(c) = a {
            if hi < self.end[c] {
                return Some(c);
            }
            a = self.parent[c];
        }
        None
    }
}

#[inline]
pub(crate) fn share_joint(parents: &[Option<usize>], i: usize, j: usize) -> bool {
    parents[j] == Some(i) || parents[i] == Some(j) || parents[i] == parents[j]
}

/// Every gap of the pose `fk` below `limit` pixels, as `(bone, against, gap)`, into `out`
/// (cleared first); with `limit` infinite, every gap. Obstacles first, then bone pairs.
pub(crate) fn gaps_below(
    sk: &Skeleton,
    fk: &Kinematics,
    limit: f64,
    out: &mut Vec<(usize, Against, Gap)>,
) {
    out.clear();
    let n = sk.len();
    for (k, o) in sk.obstacles().iter().enumerate() {
        for c in 0..n {
            let g = o.gap(fk.start[c], fk.tip[c]);
            if g.distance < limit {
                out.push((c, Against::Obstacle(k), g));
            }
        }
    }
    if sk.self_collision() {
        super::sweep::self_gaps_below(sk, fk, limit, &mut |i, j, g| {
            out.push((i, Against::Bone(j), g))
        });
    }
}

/// The gaps of the pose `fk` nearest to touching: every gap within half the smallest of
/// them (and a micron) of it, into `out` (as [`gaps_below`] orders them).
pub(crate) fn nearest_gaps(sk: &Skeleton, fk: &Kinematics, out: &mut Vec<(usize, Against, Gap)>) {
    let nearest = margin(sk, fk, 0.0);
    let limit = nearest + (0.5 * nearest).max(1e-6);
    gaps_below(sk, fk, limit.next_up(), out);
}

/// The smallest gap of the pose `fk` less the clearance (infinite with nothing to meet).
pub(crate) fn margin(sk: &Skeleton, fk: &Kinematics, clearance: f64) -> f64 {
    let mut m = f64::INFINITY;
    let n = sk.len();
    for o in sk.obstacles() {
        for c in 0..n {
            m = m.min(o.gap(fk.start[c], fk.tip[c]).distance);
        }
    }
    if sk.self_collision() {
        m = m.min(super::sweep::nearest_self(sk, fk));
    }
    m - clearance
}

impl Skeleton {
    /// The obstacles, in the order given.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// Replaces the obstacles (the pose is not checked: see [`Skeleton::collision`]).
    pub fn set_obstacles(&mut self, obstacles: Vec<Obstacle>) {
        self.obstacles = obstacles;
    }

    /// Whether bones that share no joint are kept from crossing each other.
    pub fn self_collision(&self) -> bool {
        self.self_collision
    }

    /// Turns self-collision on or off.
    pub fn set_self_collision(&mut self, on: bool) {
        self.self_collision = on;
    }

    /// Whether a solve must keep this body's poses free: it has obstacles or self-collision.
    pub fn has_world(&self) -> bool {
        !self.obstacles.is_empty() || self.self_collision
    }

    /// The first bone of the current pose nearer an obstacle (or, with self-collision, a bone
    /// it shares no joint with) than `clearance`, the deepest first; `None`: the pose is free.
    pub fn collision(&self, clearance: f64) -> Option<Collision> {
        if !self.has_world() {
            return None;
        }
        let mut fk = Kinematics::default();
        fk.run(self, &self.angles(), std_directions);
        self.collision_of(&fk, clearance)
    }

    /// [`Skeleton::collision`] of the positions `fk`.
    pub(crate) fn collision_of(&self, fk: &Kinematics, clearance: f64) -> Option<Collision> {
        let mut gaps = Vec::new();
        gaps_below(self, fk, clearance - TOUCH, &mut gaps);
        gaps.iter()
            .min_by(|a, b| a.2.distance.total_cmp(&b.2.distance))
            .map(|&(bone, with, g)| Collision {
                bone,
                with,
                distance: g.distance,
            })
    }

    /// How messages name bone `c` (canonical): a chain's `joint i`, a skeleton's `bone NAME`.
    pub fn bone_label(&self, c: usize) -> String {
        if self.numbered {
            format!("joint {c}")
        } else {
            format!("bone {}", self.names[c])
        }
    }

    /// The error of a pose that is not free: which bone meets what.
    pub fn collision_error(&self, hit: &Collision, clearance: f64) -> Error {
        let with = match hit.with {
            Against::Obstacle(k) => self.obstacles[k].describe(k),
            Against::Bone(j) => self.bone_label(j),
        };
        Error::Collides {
            bone: self.bone_label(hit.bone),
            with,
            distance: hit.distance,
            clearance,
        }
    }

    /// An error naming the bone and the obstacle if the current pose is not free.
    pub fn check_free(&self, clearance: f64) -> Result<(), Error> {
        match self.collision(clearance) {
            Some(hit) => Err(self.collision_error(&hit, clearance)),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_reads_both_kinds_and_names_what_is_wrong() {
        assert_eq!(
            Obstacle::parse("circle:1,2,3").unwrap(),
            Obstacle::circle(1.0, 2.0, 3.0).unwrap()
        );
        assert!(matches!(
            Obstacle::parse("segment:0,0,10,0").unwrap(),
            Obstacle::Segment { .. }
        ));
        for (bad, says) in [
            ("circle:1,2,-3", "radius must be > 0"),
            ("circle:1,2", "3 numbers"),
            ("segment:0,0,NaN,1", "finite"),
            ("square:1,2,3", "unknown obstacle"),
            ("circle", "expected circle:X,Y,R"),
            ("circle:a,b,c", "expected numbers"),
        ] {
            let e = Obstacle::parse(bad).unwrap_err();
            assert!(e.contains(says), "{bad}: {e}");
        }
    }

    #[test]
    fn gaps_of_circles_and_crossing_walls() {
        let c = Obstacle::circle(0.0, 10.0, 4.0).unwrap();
        let g = c.gap(DVec2::new(-5.0, 0.0), DVec2::new(5.0, 0.0));
        assert!((g.distance - 6.0).abs() < 1e-12);
        assert_eq!(g.on_bone, DVec2::ZERO);
        let inside = c.gap(DVec2::new(-5.0, 8.0), DVec2::new(5.0, 8.0));
        assert!((inside.distance + 2.0).abs() < 1e-12);
        let w = Obstacle::segment(0.0, -1.0, 0.0, 1.0).unwrap();
        // Across the wall: as far in as the nearer end (1 px); an end on it touches.
        assert_eq!(
            w.gap(DVec2::new(-1.0, 0.0), DVec2::new(3.0, 0.0)).distance,
            -1.0
        );
        assert_eq!(w.gap(DVec2::ZERO, DVec2::new(1.0, 0.0)).distance, 0.0);
        // Collinear bones apart (the straight chain's) are apart.
        let line = segment_gap(
            DVec2::ZERO,
            DVec2::new(10.0, 1.0),
            DVec2::new(30.0, 3.0),
            DVec2::new(50.0, 5.0),
        );
        assert!(
            (line.distance - 20.0 * 1.01f64.sqrt()).abs() < 1e-9,
            "{line:?}"
        );
        let apart = w.gap(DVec2::new(2.0, 0.0), DVec2::new(5.0, 3.0));
        assert!((apart.distance - 2.0).abs() < 1e-12, "{apart:?}");
    }

    #[test]
    fn a_pose_through_a_wall_names_the_bone_and_the_wall() {
        let mut sk = Skeleton::straight(DVec2::ZERO, 3, 10.0).unwrap();
        sk.set_obstacles(vec![Obstacle::segment(15.0, -5.0, 15.0, 5.0).unwrap()]);
        let e = sk.check_free(0.0).unwrap_err().to_string();
        assert!(
            e.contains("joint 1") && e.contains("obstacle 1 (segment"),
            "{e}"
        );
        sk.set_obstacles(vec![Obstacle::segment(35.0, -5.0, 35.0, 5.0).unwrap()]);
        assert!(sk.check_free(0.0).is_ok());
        let e = sk.check_free(6.0).unwrap_err().to_string();
        assert!(e.contains("joint 2") && e.contains("clearance 6"), "{e}");
    }

    #[test]
    fn self_collision_skips_bones_that_share_a_joint() {
        // A chain folded onto itself: bone 0 and bone 2 cross; 0-1 and 1-2 share joints.
        let joints = [0.0, 2.5, 2.5]
            .iter()
            .map(|&a| crate::model::Joint::new(10.0, a))
            .collect();
        let mut sk = Skeleton::from_joints(DVec2::ZERO, joints).unwrap();
        assert!(sk.check_free(0.0).is_ok());
        sk.set_self_collision(true);
        let e = sk.check_free(0.0).unwrap_err().to_string();
        assert!(e.contains("joint 0") && e.contains("joint 2"), "{e}");
    }
}
