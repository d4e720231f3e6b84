//! A joint (the bone after it: length, relative angle, limits, stiffness), its limits, the
//! checks of single numbers, and forward kinematics along a path, written once. Pure math in
//! `f64`; nothing here knows about pixels on a screen.
//!
//! Coordinates are canvas pixels: origin top-left, x right, y down (what a mouse reports).
//! Forward kinematics adds `length * (cos acc, sin acc)` per segment, where `acc` is the sum of
//! the relative angles so far, so a positive angle turns clockwise on screen.

use glam::DVec2;

use crate::error::{Error, Num};
use crate::limits::{MAX_ANGLE_DEG, MAX_COORD};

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

/// An angle in radians reduced into (-pi, pi], as the solvers measure an angle goal's error.
pub fn wrap_angle(a: f64) -> f64 {
    wrap(a)
}

/// An angle in degrees reduced into (-180, 180], exactly (as angle goals are shown).
pub fn wrap_degrees(d: f64) -> f64 {
    let w = d.rem_euclid(360.0);
    if w > 180.0 { w - 360.0 } else { w }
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
    pub(crate) fn settle(&self, angle: f64) -> f64 {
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

/// The allowed range `[min, max]` of a sliding bone's length, pixels: the bone telescopes
/// (its length a variable of every solve, besides its angle); `min == max` holds it fixed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slide {
    /// Shortest length, pixels (> 0).
    pub min: f64,
    /// Longest length, pixels (at most 1e12).
    pub max: f64,
}

impl Slide {
    /// A range: `0 < min <= max <= 1e12`, both finite, else an error.
    pub fn new(min: f64, max: f64) -> Result<Self, Error> {
        let s = Self { min, max };
        if s.valid() {
            Ok(s)
        } else {
            Err(Error::BadSlide {
                index: None,
                min,
                max,
            })
        }
    }

    fn valid(&self) -> bool {
        self.min.is_finite()
            && self.max.is_finite()
            && self.min > 0.0
            && self.min <= self.max
            && self.max <= MAX_COORD
    }

    /// `length` projected into the range.
    pub fn clamp(&self, length: f64) -> f64 {
        length.clamp(self.min, self.max)
    }

    /// Whether `length` lies within the range.
    pub fn contains(&self, length: f64) -> bool {
        (self.min..=self.max).contains(&length)
    }
}

/// One bone (a chain's segment) and the joint at its start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Joint {
    /// Segment length in pixels; finite and > 0.
    pub length: f64,
    /// Angle relative to the parent segment (the first: relative to +x), radians.
    pub angle: f64,
    /// Optional allowed range of `angle`.
    pub limits: Option<Limits>,
    /// Stiffness >= 0: how much the joint resists rotating (and a sliding bone sliding)
    /// within one solve. 0 is free.
    pub stiffness: f64,
    /// The range of a sliding bone's length (`None`: a fixed length); `length` lies in it.
    pub slide: Option<Slide>,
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

/// What is wrong with a joint's own numbers: the one check of a bone ([`check_joint`]), which
/// building and editing every body share. Each body words it its own way: a chain names the
/// joint by its index ([`JointFault::at_joint`]), a skeleton the bone by its name
/// ([`JointFault::at_bone`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum JointFault {
    /// A length that is not finite and in `(0, MAX_COORD]`.
    Length(f64),
    /// An angle that is not finite.
    AngleNotFinite,
    /// An angle beyond [`MAX_ANGLE_DEG`] (radians).
    AngleTooLarge(f64),
    /// A stiffness that is not finite and >= 0.
    Stiffness(f64),
    /// Limits that [`Limits::new`] refuses (radians).
    Limits(f64, f64),
    /// A slide range that [`Slide::new`] refuses.
    Slide(f64, f64),
    /// A sliding bone's start length outside its range.
    OutsideSlide(f64, Slide),
}

/// Checks a joint's length, angle, stiffness and limits, in that order.
pub(crate) fn check_joint(j: &Joint) -> Result<(), JointFault> {
    if !(j.length.is_finite() && j.length > 0.0 && j.length <= MAX_COORD) {
        return Err(JointFault::Length(j.length));
    }
    angle_fault(j.angle)?;
    if !(j.stiffness.is_finite() && j.stiffness >= 0.0) {
        return Err(JointFault::Stiffness(j.stiffness));
    }
    if let Some(l) = j.limits
        && Limits::new(l.min, l.max).is_err()
    {
        return Err(JointFault::Limits(l.min, l.max));
    }
    if let Some(s) = j.slide {
        if !s.valid() {
            return Err(JointFault::Slide(s.min, s.max));
        }
        if !s.contains(j.length) {
            return Err(JointFault::OutsideSlide(j.length, s));
        }
    }
    Ok(())
}

/// An angle that is not finite or too large to reduce.
fn angle_fault(angle: f64) -> Result<(), JointFault> {
    if !angle.is_finite() {
        Err(JointFault::AngleNotFinite)
    } else if angle.abs() > MAX_ANGLE_DEG.to_radians() {
        Err(JointFault::AngleTooLarge(angle))
    } else {
        Ok(())
    }
}

impl JointFault {
    /// The error of joint `index`, as a chain words it.
    pub(crate) fn at_joint(self, index: usize) -> Error {
        self.worded(Some(index), &format!("joint {index}"))
    }

    /// The error of the bone `name` (`k`: its index in the file), as a skeleton words it:
    /// the field, and a message that names the bone.
    pub(crate) fn at_bone(self, k: usize, name: &str) -> Error {
        let (field, message) = match self {
            JointFault::Length(v) => (
                "length",
                format!(
                    "length of bone {name} must be a finite number > 0 and at most {} pixels (got {})",
                    Num(MAX_COORD),
                    Num(v)
                ),
            ),
            JointFault::AngleNotFinite | JointFault::AngleTooLarge(_) => (
                "angle",
                format!("bone {name}: {}", self.worded(None, "the bone")),
            ),
            JointFault::Stiffness(v) => (
                "stiffness",
                format!(
                    "stiffness of bone {name} must be a finite number >= 0 (got {})",
                    Num(v)
                ),
            ),
            JointFault::Limits(..) => ("limits", format!("bone {name}: {}", self.worded(None, ""))),
            JointFault::Slide(..) | JointFault::OutsideSlide(..) => {
                ("slide", format!("bone {name}: {}", self.worded(None, "")))
            }
        };
        Error::BadSkeleton {
            bone: Some(k),
            field,
            message,
        }
    }

    /// The error with the joint called `joint` (`index`: its number, if it has one).
    fn worded(self, index: Option<usize>, joint: &str) -> Error {
        match self {
            JointFault::Length(value) => Error::BadLength {
                index: index.unwrap_or(0),
                value,
            },
            JointFault::AngleNotFinite => Error::NonFinite {
                what: format!("angle of {joint}"),
            },
            JointFault::AngleTooLarge(a) => Error::TooLarge {
                what: format!("angle of {joint} (degrees)"),
                value: a.to_degrees(),
                max: MAX_ANGLE_DEG,
            },
            JointFault::Stiffness(value) => Error::BadStiffness {
                index: index.unwrap_or(0),
                value,
            },
            JointFault::Limits(min, max) => Error::BadLimits {
                index,
                min: min.to_degrees(),
                max: max.to_degrees(),
            },
            JointFault::Slide(min, max) => Error::BadSlide { index, min, max },
            JointFault::OutsideSlide(length, s) => Error::OutsideSlide {
                index,
                length,
                min: s.min,
                max: s.max,
            },
        }
    }
}

/// A rest angle (radians) must be finite and within [`MAX_ANGLE_DEG`].
pub(crate) fn check_rest(angle: f64) -> Result<(), String> {
    if angle.is_finite() && angle.abs() <= MAX_ANGLE_DEG.to_radians() {
        Ok(())
    } else {
        Err(format!(
            "a rest angle must be a finite number of degrees, at most {} in magnitude (got {})",
            Num(MAX_ANGLE_DEG),
            Num(angle.to_degrees())
        ))
    }
}

/// Checks that `angle` (radians, of joint `index`) is finite and small enough to reduce.
pub(crate) fn check_angle(index: usize, angle: f64) -> Result<(), Error> {
    angle_fault(angle).map_err(|f| f.at_joint(index))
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
            slide: None,
        }
    }

    /// The longest this bone can get: its slide range's end, else its length.
    pub fn longest(&self) -> f64 {
        self.slide.map_or(self.length, |s| s.max)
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
    use super::*;

    #[test]
    fn one_check_words_a_fault_for_a_chains_joint_and_for_a_named_bone() {
        let mut j = Joint::new(10.0, f64::NAN);
        let f = check_joint(&j).unwrap_err();
        assert_eq!(
            f.at_joint(3).to_string(),
            "angle of joint 3 must be a finite number"
        );
        assert_eq!(
            f.at_bone(3, "arm").to_string(),
            "bone arm: angle of the bone must be a finite number"
        );
        j.angle = 0.0;
        j.limits = Some(Limits { min: 1.0, max: 0.0 });
        let f = check_joint(&j).unwrap_err();
        assert!(
            f.at_joint(2)
                .to_string()
                .starts_with("joint 2: limits must be finite")
        );
        assert!(
            f.at_bone(2, "arm")
                .to_string()
                .starts_with("bone arm: limits must be finite")
        );
        j.limits = None;
        j.length = -1.0;
        let f = check_joint(&j).unwrap_err();
        assert!(
            f.at_joint(1)
                .to_string()
                .starts_with("length of segment 1 must be")
        );
        assert!(
            f.at_bone(1, "arm")
                .to_string()
                .starts_with("length of bone arm must be")
        );
    }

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

    #[test]
    fn min_above_max_is_an_error() {
        assert!(super::Limits::from_degrees(10.0, -10.0).is_err());
    }
}
