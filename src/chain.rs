//! The kinematic chain: a base point and segments with relative angles, and its forward
//! kinematics. Pure math in `f64`; nothing here knows about pixels on a screen.
//!
//! Coordinates are canvas pixels: origin top-left, x right, y down (what a mouse reports).
//! Forward kinematics adds `length * (cos acc, sin acc)` per segment, where `acc` is the sum of
//! the relative angles so far, so a positive angle turns clockwise on screen.

use glam::DVec2;

use crate::error::Error;
use crate::limits::{MAX_ANGLE_DEG, MAX_COORD, MAX_SEGMENTS};

/// `rad` in degrees, as the shortest decimal whose radians are `rad` bit for bit: the degrees
/// a user gave come back exactly (45, not 45.00000000000001), so live edits in whole steps and
/// the probe written into a recording stay the numbers the user sees, while the radians remain
/// the one stored truth.
#[cfg(feature = "scripts")]
pub(crate) fn shown_degrees(rad: f64) -> f64 {
    let d = rad.to_degrees();
    (0..17)
        .filter_map(|digits| format!("{d:.digits$e}").parse::<f64>().ok())
        .find(|r| r.to_radians() == rad)
        .unwrap_or(d)
}

/// `a` reduced into (-pi, pi]: the remainder by one turn (exact in `f64`), moved down by a turn
/// past a half. Always in range, even for huge `a` (where the direction is meaningless).
#[inline]
pub(crate) fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let w = a.rem_euclid(t);
    if w > std::f64::consts::PI { w - t } else { w }
}

/// Slack for limits given in degrees: `360f64.to_radians()` may round a hair past one turn.
const TURN_SLACK: f64 = 1e-9;

/// The allowed range `[min, max]` of a joint's relative angle, in radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Smallest allowed relative angle, radians.
    pub min: f64,
    /// Largest allowed relative angle, radians.
    pub max: f64,
}

impl Limits {
    /// Limits from degrees. `min > max` or a non-finite bound is an error.
    pub fn from_degrees(min: f64, max: f64) -> Result<Self, Error> {
        Self::new(min.to_radians(), max.to_radians())
    }

    /// Limits from radians. `min > max`, a non-finite bound, a bound outside `[-2pi, 2pi]` or
    /// a range wider than one turn is an error (a wider range would allow angles beyond one
    /// turn, which the chain never holds).
    pub fn new(min: f64, max: f64) -> Result<Self, Error> {
        let turn = std::f64::consts::TAU + TURN_SLACK;
        if !min.is_finite()
            || !max.is_finite()
            || min > max
            || min < -turn
            || max > turn
            || max - min > turn
        {
            return Err(Error::BadLimits {
                index: None,
                min: min.to_degrees(),
                max: max.to_degrees(),
            });
        }
        Ok(Self { min, max })
    }

    /// `angle` projected into the range.
    pub fn clamp(&self, angle: f64) -> f64 {
        angle.clamp(self.min, self.max)
    }

    /// Whether `angle` lies within the range.
    pub fn contains(&self, angle: f64) -> bool {
        (self.min..=self.max).contains(&angle)
    }

    /// A joint's angle as the chain keeps it: the representative of `angle` (mod one turn)
    /// inside the range if there is one, else the nearer bound.
    fn settle(&self, angle: f64) -> f64 {
        if self.contains(angle) {
            return angle;
        }
        let w = wrap(angle);
        let t = std::f64::consts::TAU;
        for c in [w, w + t, w - t] {
            if self.contains(c) {
                return c;
            }
        }
        if wrap(w - self.min).abs() <= wrap(w - self.max).abs() {
            self.min
        } else {
            self.max
        }
    }

    /// How far `angle` lies outside the range (0 inside).
    pub fn excess(&self, angle: f64) -> f64 {
        if angle < self.min {
            self.min - angle
        } else if angle > self.max {
            angle - self.max
        } else {
            0.0
        }
    }
}

/// One segment of the chain and the joint at its start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Joint {
    /// Segment length in pixels; finite and > 0.
    pub length: f64,
    /// Angle relative to the parent segment (the first: relative to +x), radians.
    pub angle: f64,
    /// Optional allowed range of `angle`.
    pub limits: Option<Limits>,
    /// Stiffness >= 0: how much the joint resists rotating within one solve. 0 is free.
    pub stiffness: f64,
}

/// The angle a joint keeps: an unlimited one reduced into (-pi, pi], a limited one inside its
/// limits (see [`Limits::settle`]).
#[inline]
pub(crate) fn kept_angle(limits: Option<Limits>, angle: f64) -> f64 {
    match limits {
        Some(l) => l.settle(angle),
        None => wrap(angle),
    }
}

/// Checks that `angle` (radians, of joint `index`) is finite and small enough to reduce.
pub(crate) fn check_angle(index: usize, angle: f64) -> Result<(), Error> {
    if !angle.is_finite() {
        return Err(Error::NonFinite {
            what: format!("angle of joint {index}"),
        });
    }
    if angle.abs() > MAX_ANGLE_DEG.to_radians() {
        return Err(Error::TooLarge {
            what: format!("angle of joint {index} (degrees)"),
            value: angle.to_degrees(),
            max: MAX_ANGLE_DEG,
        });
    }
    Ok(())
}

/// Checks a point's coordinates: finite and at most [`MAX_COORD`] in magnitude.
pub(crate) fn check_point(what: &str, p: DVec2) -> Result<(), Error> {
    if !p.is_finite() {
        return Err(Error::NonFinite { what: what.into() });
    }
    let m = p.x.abs().max(p.y.abs());
    if m > MAX_COORD {
        return Err(Error::TooLarge {
            what: what.into(),
            value: if p.x.abs() >= p.y.abs() { p.x } else { p.y },
            max: MAX_COORD,
        });
    }
    Ok(())
}

impl Joint {
    /// A free joint (no limits, no stiffness) with the given length and angle in radians.
    pub fn new(length: f64, angle: f64) -> Self {
        Self {
            length,
            angle,
            limits: None,
            stiffness: 0.0,
        }
    }
}

/// A base point followed by one or more segments.
///
/// Built through [`Chain::new`], which validates every field; the fields are private, read
/// through [`Chain::joints`] and [`Chain::base`], and the mutators keep the invariants
/// (positive lengths, angles within limits or one turn, finite numbers within the bounds of
/// [`crate::limits`]). A chain is never empty, so it has `len` without `is_empty`.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    base: DVec2,
    joints: Vec<Joint>,
}

#[allow(clippy::len_without_is_empty)]
impl Chain {
    /// Builds a chain, validating every joint.
    ///
    /// Zero segments or more than [`MAX_SEGMENTS`], a length that is not finite and in
    /// `(0, 1e12]`, a reach over `1e12`, limits that [`Limits::new`] refuses, a negative or
    /// non-finite stiffness, a non-finite angle or one beyond [`MAX_ANGLE_DEG`], a base that
    /// is not finite or beyond [`MAX_COORD`] are errors. Angles are reduced: an unlimited one
    /// into (-pi, pi]; a start angle outside its limits is not an error, it is projected into
    /// them.
    pub fn new(base: DVec2, joints: Vec<Joint>) -> Result<Self, Error> {
        check_point("base", base)?;
        if joints.is_empty() {
            return Err(Error::NoSegments);
        }
        if joints.len() > MAX_SEGMENTS {
            return Err(Error::TooManySegments { got: joints.len() });
        }
        let mut joints = joints;
        let mut reach = 0.0;
        for (i, j) in joints.iter_mut().enumerate() {
            if !(j.length.is_finite() && j.length > 0.0 && j.length <= MAX_COORD) {
                return Err(Error::BadLength {
                    index: i,
                    value: j.length,
                });
            }
            reach += j.length;
            check_angle(i, j.angle)?;
            if !(j.stiffness.is_finite() && j.stiffness >= 0.0) {
                return Err(Error::BadStiffness {
                    index: i,
                    value: j.stiffness,
                });
            }
            if let Some(l) = j.limits {
                Limits::new(l.min, l.max).map_err(|e| e.at_index(i))?;
            }
            j.angle = kept_angle(j.limits, j.angle);
        }
        if reach > MAX_COORD {
            return Err(Error::TooLarge {
                what: "the reach (the sum of the lengths)".into(),
                value: reach,
                max: MAX_COORD,
            });
        }
        Ok(Self { base, joints })
    }

    /// `n` straight segments of `length` pixels from `base`, along +x.
    pub fn straight(base: DVec2, n: usize, length: f64) -> Result<Self, Error> {
        if n > MAX_SEGMENTS {
            return Err(Error::TooManySegments { got: n });
        }
        Self::new(base, vec![Joint::new(length, 0.0); n])
    }

    /// The base point.
    pub fn base(&self) -> DVec2 {
        self.base
    }

    /// Moves the base. A non-finite point is an error and leaves the chain unchanged.
    pub fn set_base(&mut self, base: DVec2) -> Result<(), Error> {
        check_point("base", base)?;
        self.base = base;
        Ok(())
    }

    /// The joints, base to effector.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Number of segments (always >= 1).
    pub fn len(&self) -> usize {
        self.joints.len()
    }

    /// Sum of the segment lengths: how far the effector can get from the base.
    pub fn reach(&self) -> f64 {
        self.joints.iter().map(|j| j.length).sum()
    }

    /// Sets relative angles (radians) of all joints at once, reducing each into one turn and
    /// projecting it into its limits. Non-finite values, or values beyond [`MAX_ANGLE_DEG`],
    /// are an error and leave the chain unchanged.
    pub fn set_angles(&mut self, angles: &[f64]) -> Result<(), Error> {
        if angles.len() != self.joints.len() {
            return Err(Error::CountMismatch {
                what: "angles".into(),
                expected: self.joints.len(),
                got: angles.len(),
            });
        }
        for (i, &a) in angles.iter().enumerate() {
            check_angle(i, a)?;
        }
        for (j, &a) in self.joints.iter_mut().zip(angles) {
            j.angle = kept_angle(j.limits, a);
        }
        Ok(())
    }

    /// Writes angles a solver produced: an unlimited joint's reduced into (-pi, pi], a limited
    /// one's as is (soft limits may pass a limit a little). The solver guarantees they are
    /// finite and as many as the joints.
    pub(crate) fn write_angles(&mut self, angles: &[f64]) {
        debug_assert_eq!(angles.len(), self.joints.len());
        for (j, &a) in self.joints.iter_mut().zip(angles) {
            debug_assert!(a.is_finite());
            j.angle = if j.limits.is_some() { a } else { wrap(a) };
        }
    }

    /// Writes the relative angles into `out` (cleared first).
    pub fn angles_into(&self, out: &mut Vec<f64>) {
        out.clear();
        out.extend(self.joints.iter().map(|j| j.angle));
    }

    /// The relative angles, radians.
    pub fn angles(&self) -> Vec<f64> {
        self.joints.iter().map(|j| j.angle).collect()
    }

    /// Replaces one joint after validating it (index out of range is an error).
    pub fn set_joint(&mut self, index: usize, joint: Joint) -> Result<(), Error> {
        if index >= self.joints.len() {
            return Err(Error::CountMismatch {
                what: "joint index".into(),
                expected: self.joints.len(),
                got: index,
            });
        }
        let mut joints = self.joints.clone();
        joints[index] = joint;
        *self = Self::new(self.base, joints)?;
        Ok(())
    }

    /// Appends a segment (validated; on error the chain is unchanged).
    pub fn push(&mut self, joint: Joint) -> Result<(), Error> {
        if self.joints.len() >= MAX_SEGMENTS {
            return Err(Error::TooManySegments {
                got: self.joints.len() + 1,
            });
        }
        if self.reach() + joint.length > MAX_COORD {
            return Err(Error::TooLarge {
                what: "the reach (the sum of the lengths)".into(),
                value: self.reach() + joint.length,
                max: MAX_COORD,
            });
        }
        let checked = Self::new(self.base, vec![joint]).map_err(|e| e.at_index(self.len()))?;
        self.joints.push(checked.joints[0]);
        Ok(())
    }

    /// Removes the last segment; the last remaining one cannot be removed.
    pub fn pop(&mut self) -> Option<Joint> {
        if self.joints.len() > 1 {
            self.joints.pop()
        } else {
            None
        }
    }

    /// Position of the effector (end of the last segment).
    pub fn effector(&self) -> DVec2 {
        walk(self.base, self.segments(), f64::sin_cos, |_| {})
    }

    fn segments(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.joints.iter().map(|j| (j.length, j.angle))
    }

    /// Writes the joint positions into `out`: the base, then the end of each segment
    /// (`len() + 1` points, the last is the effector).
    pub fn positions_into(&self, out: &mut Vec<DVec2>) {
        out.clear();
        out.reserve(self.joints.len() + 1);
        out.push(self.base);
        walk(self.base, self.segments(), f64::sin_cos, |p| out.push(p));
    }

    /// The joint positions (see [`Chain::positions_into`]).
    pub fn positions(&self) -> Vec<DVec2> {
        let mut v = Vec::new();
        self.positions_into(&mut v);
        v
    }
}

/// Forward kinematics of arbitrary angles over `lengths` from `base`: the effector position.
/// The reference form used by tests and the naive solver; O(n).
pub fn effector_of(base: DVec2, lengths: impl IntoIterator<Item = f64>, angles: &[f64]) -> DVec2 {
    let segments = lengths.into_iter().zip(angles.iter().copied());
    walk(base, segments, f64::sin_cos, |_| {})
}

/// Forward kinematics, written once: from `base`, for each `(length, relative angle)`, add the
/// angle to the running sum and step `length * (cos, sin)` of it, calling `visit` with each
/// segment's end; returns the last (the effector). `sin_cos` is the trigonometry: the
/// standard library's for the chain's own queries, the solvers' branch-free kernel in their
/// inner loops.
#[inline]
pub(crate) fn walk(
    base: DVec2,
    segments: impl IntoIterator<Item = (f64, f64)>,
    sin_cos: impl Fn(f64) -> (f64, f64),
    mut visit: impl FnMut(DVec2),
) -> DVec2 {
    let mut acc = 0.0f64;
    let mut p = base;
    for (length, angle) in segments {
        acc += angle;
        let (s, c) = sin_cos(acc);
        p += length * DVec2::new(c, s);
        visit(p);
    }
    p
}

#[cfg(test)]
mod tests {
    #[test]
    #[cfg(feature = "scripts")]
    fn shown_degrees_are_the_shortest_exact_ones() {
        for d in [
            45.0,
            -40.0,
            0.5,
            1e-6,
            1.234_567_890_12e-6,
            359.9,
            -360.0,
            0.1,
        ] {
            let rad = f64::to_radians(d);
            assert_eq!(super::shown_degrees(rad), d);
        }
        // A whole radian has no short decimal in degrees: all its digits.
        assert_eq!(super::shown_degrees(1.0), 1f64.to_degrees());
    }

    use super::*;

    #[test]
    fn straight_chain_effector_is_base_plus_reach() {
        let c = Chain::straight(DVec2::new(10.0, 20.0), 5, 100.0).unwrap();
        assert_eq!(c.effector(), DVec2::new(510.0, 20.0));
        assert_eq!(c.reach(), 500.0);
    }

    #[test]
    fn positive_angle_turns_clockwise_on_screen() {
        // y grows downward; +90 degrees points the segment down the screen.
        let c = Chain::new(
            DVec2::ZERO,
            vec![Joint::new(10.0, std::f64::consts::FRAC_PI_2)],
        )
        .unwrap();
        let e = c.effector();
        assert!(e.x.abs() < 1e-12 && (e.y - 10.0).abs() < 1e-12, "{e}");
    }

    #[test]
    fn angles_are_relative_to_parent() {
        let q = std::f64::consts::FRAC_PI_2;
        let c = Chain::new(
            DVec2::ZERO,
            vec![Joint::new(1.0, q), Joint::new(1.0, q), Joint::new(1.0, q)],
        )
        .unwrap();
        let p = c.positions();
        // down, then left, then up: ends at (-1, 0).
        assert!(
            (p[2] - DVec2::new(-1.0, 1.0)).length() < 1e-12
                && (p[3] - DVec2::new(-1.0, 0.0)).length() < 1e-12,
            "{:?}",
            p
        );
    }

    #[test]
    fn zero_segments_is_an_error() {
        assert!(matches!(
            Chain::new(DVec2::ZERO, vec![]),
            Err(Error::NoSegments)
        ));
    }

    #[test]
    fn bad_lengths_are_errors() {
        for l in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = Chain::new(DVec2::ZERO, vec![Joint::new(1.0, 0.0), Joint::new(l, 0.0)]);
            assert!(
                matches!(e, Err(Error::BadLength { index: 1, .. })),
                "{l}: {e:?}"
            );
        }
    }

    #[test]
    fn nan_angle_and_base_are_errors() {
        assert!(Chain::new(DVec2::ZERO, vec![Joint::new(1.0, f64::NAN)]).is_err());
        assert!(Chain::new(DVec2::new(f64::NAN, 0.0), vec![Joint::new(1.0, 0.0)]).is_err());
        let mut c = Chain::straight(DVec2::ZERO, 2, 1.0).unwrap();
        assert!(c.set_angles(&[0.0, f64::NAN]).is_err());
        assert_eq!(c.angles(), vec![0.0, 0.0]);
    }

    #[test]
    fn min_above_max_is_an_error() {
        assert!(Limits::from_degrees(10.0, -10.0).is_err());
        let j = Joint {
            limits: Some(Limits { min: 1.0, max: 0.0 }),
            ..Joint::new(1.0, 0.0)
        };
        assert!(matches!(
            Chain::new(DVec2::ZERO, vec![j]),
            Err(Error::BadLimits { index: Some(0), .. })
        ));
    }

    #[test]
    fn start_angle_outside_limits_is_projected() {
        let j = Joint {
            limits: Some(Limits::from_degrees(-30.0, 30.0).unwrap()),
            ..Joint::new(1.0, 80f64.to_radians())
        };
        let c = Chain::new(DVec2::ZERO, vec![j]).unwrap();
        assert!((c.joints()[0].angle - 30f64.to_radians()).abs() < 1e-15);
    }

    #[test]
    fn negative_stiffness_is_an_error() {
        let j = Joint {
            stiffness: -1.0,
            ..Joint::new(1.0, 0.0)
        };
        assert!(matches!(
            Chain::new(DVec2::ZERO, vec![j]),
            Err(Error::BadStiffness { index: 0, .. })
        ));
    }

    #[test]
    fn ten_thousand_segments() {
        let c = Chain::straight(DVec2::ZERO, 10_000, 0.1).unwrap();
        assert_eq!(c.len(), 10_000);
        assert!((c.effector().x - 1000.0).abs() < 1e-6);
    }

    #[test]
    fn pop_keeps_one_segment() {
        let mut c = Chain::straight(DVec2::ZERO, 2, 1.0).unwrap();
        assert!(c.pop().is_some());
        assert!(c.pop().is_none());
        assert_eq!(c.len(), 1);
    }
}
