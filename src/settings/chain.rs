//! The chain as the user described it, and its validation into a [`Skeleton`].

use crate::error::Num;
use glam::DVec2;

use super::{Origin, Val, overlay};
use crate::error::Error;
use crate::limits::MAX_SEGMENTS;
use crate::model::{Joint, Limits, Skeleton, Slide};

/// Segments in the default chain.
pub const DEFAULT_SEGMENTS: usize = 5;
/// Length of each default segment, pixels.
pub const DEFAULT_LENGTH: f64 = 100.0;

/// Per-joint limits as given: one entry for all joints, or one per joint (`None`: free).
pub type LimitList = Vec<Option<(f64, f64)>>;

/// The chain as the user described it, before validation. Degrees and pixels.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ChainSettings {
    /// Number of segments.
    pub segments: Option<Val<usize>>,
    /// One length for every segment.
    pub length: Option<Val<f64>>,
    /// A length per segment.
    pub lengths: Option<Val<Vec<f64>>>,
    /// The base point.
    pub base: Option<Val<DVec2>>,
    /// The effector's pole (see [`crate::Effector::pole`]).
    pub pole: Option<Val<DVec2>>,
    /// Start angles, degrees, relative to the parent.
    pub angles: Option<Val<Vec<f64>>>,
    /// Start angles in radians, taken bit for bit (recordings write these so that a replay
    /// starts from exactly the recorded pose; degrees would round).
    pub angles_rad: Option<Val<Vec<f64>>>,
    /// Limits in degrees: one pair for all, or one per joint.
    pub limits: Option<Val<LimitList>>,
    /// Limits in radians, taken bit for bit (recordings write these, as `angles_rad`).
    pub limits_rad: Option<Val<LimitList>>,
    /// Slide ranges in pixels: one pair for all segments, or one per segment (`None`: a
    /// fixed length).
    pub slides: Option<Val<LimitList>>,
    /// The rest pose, degrees, one per joint (default: the start angles).
    pub rest: Option<Val<Vec<f64>>>,
    /// The rest pose in radians, taken bit for bit (recordings write these).
    pub rest_rad: Option<Val<Vec<f64>>>,
    /// Stiffness: one for all, or one per joint.
    pub stiffness: Option<Val<Vec<f64>>>,
    /// The circles and walls no bone enters.
    pub obstacles: Option<Val<Vec<crate::model::Obstacle>>>,
    /// Bones that share no joint are kept from crossing each other.
    pub self_collision: Option<Val<bool>>,
}

impl ChainSettings {
    /// `self` with every field that `top` sets replaced by `top`'s. Setting `length` drops a
    /// `lengths` from below and the other way round (a flag overrides a file's choice).
    pub fn overlaid(mut self, top: ChainSettings) -> Self {
        if top.length.is_some() {
            self.lengths = None;
        }
        if top.lengths.is_some() {
            self.length = None;
        }
        if top.angles.is_some() {
            self.angles_rad = None;
        }
        if top.angles_rad.is_some() {
            self.angles = None;
        }
        if top.limits.is_some() {
            self.limits_rad = None;
        }
        if top.limits_rad.is_some() {
            self.limits = None;
        }
        overlay(&mut self.segments, top.segments);
        overlay(&mut self.length, top.length);
        overlay(&mut self.lengths, top.lengths);
        overlay(&mut self.base, top.base);
        overlay(&mut self.pole, top.pole);
        overlay(&mut self.angles, top.angles);
        overlay(&mut self.angles_rad, top.angles_rad);
        overlay(&mut self.limits, top.limits);
        overlay(&mut self.limits_rad, top.limits_rad);
        if top.rest.is_some() {
            self.rest_rad = None;
        }
        if top.rest_rad.is_some() {
            self.rest = None;
        }
        overlay(&mut self.slides, top.slides);
        overlay(&mut self.rest, top.rest);
        overlay(&mut self.rest_rad, top.rest_rad);
        overlay(&mut self.stiffness, top.stiffness);
        overlay(&mut self.obstacles, top.obstacles);
        overlay(&mut self.self_collision, top.self_collision);
        self
    }

    /// The number of segments these settings describe: explicit (`segments`), or the length of
    /// a per-joint `lengths` or `angles` list, or the default. Per-joint `limits` and
    /// `stiffness` lists never set the count; they must agree with it (one entry means every
    /// joint).
    pub fn segment_count(&self) -> Result<usize, Error> {
        if let (Some(a), Some(b)) = (&self.length, &self.lengths) {
            return Err(Error::at(
                &b.origin,
                format!("contradicts the single length given at {}", a.origin),
            ));
        }
        if let (Some(a), Some(b)) = (&self.limits, &self.limits_rad) {
            return Err(Error::at(
                &b.origin,
                format!(
                    "give limits or limits_rad, not both (limits at {})",
                    a.origin
                ),
            ));
        }
        if let (Some(a), Some(b)) = (&self.angles, &self.angles_rad) {
            return Err(Error::at(
                &b.origin,
                format!(
                    "give angles or angles_rad, not both (angles at {})",
                    a.origin
                ),
            ));
        }
        let mut n: Option<(usize, Origin)> =
            self.segments.as_ref().map(|s| (s.value, s.origin.clone()));
        let mut check = |len: usize, origin: &Origin, what: &str| match &n {
            Some((count, o)) if *count != len => Err(Error::at(
                origin,
                format!("{len} {what} given, but {count} segments at {o}"),
            )),
            Some(_) => Ok(()),
            None => {
                n = Some((len, origin.clone()));
                Ok(())
            }
        };
        if let Some(l) = &self.lengths {
            check(l.value.len(), &l.origin, "lengths")?;
        }
        if let Some(a) = &self.angles {
            check(a.value.len(), &a.origin, "angles")?;
        }
        if let Some(a) = &self.angles_rad {
            check(a.value.len(), &a.origin, "angles")?;
        }
        let (count, origin) = match &n {
            Some((c, o)) => (*c, Some(o.clone())),
            None => (DEFAULT_SEGMENTS, None),
        };
        if count == 0 {
            return Err(Error::Setting {
                origin,
                message: "a chain needs at least one segment (got 0)".into(),
            });
        }
        if count > MAX_SEGMENTS {
            return Err(Error::Setting {
                origin,
                message: format!("a chain has at most {MAX_SEGMENTS} segments (got {count})"),
            });
        }
        let per_joint = |len: usize, origin: &Origin, what: &str| {
            if len == 1 || len == count {
                return Ok(());
            }
            let from = match &n {
                Some((_, o)) => format!("at {o}"),
                None => "by default".into(),
            };
            Err(Error::at(
                origin,
                format!(
                    "{len} {what} given, but the chain has {count} segments ({from}); give one for every joint or one per joint"
                ),
            ))
        };
        if let Some(l) = self.limits.as_ref().or(self.limits_rad.as_ref()) {
            per_joint(l.value.len(), &l.origin, "limits")?;
        }
        if let Some(s) = &self.stiffness {
            per_joint(s.value.len(), &s.origin, "stiffness values")?;
        }
        if let Some(s) = &self.slides {
            per_joint(s.value.len(), &s.origin, "slide ranges")?;
        }
        Ok(count)
    }

    /// Validates and builds the chain. The checks are [`Skeleton::new`]'s own; an error is
    /// reported at the flag or file field that gave the value at fault.
    pub fn build(&self) -> Result<Skeleton, Error> {
        let n = self.segment_count()?;
        let base = self.base.as_ref().map(|b| b.value).unwrap_or(DVec2::ZERO);
        let per_joint = |list: &Vec<f64>, i: usize| if list.len() == 1 { list[0] } else { list[i] };
        let mut joints = Vec::with_capacity(n);
        for i in 0..n {
            let length = match (&self.lengths, &self.length) {
                (Some(l), _) => l.value[i],
                (None, Some(l)) => l.value,
                (None, None) => DEFAULT_LENGTH,
            };
            let mut joint = Joint::new(length, 0.0);
            if let Some(a) = &self.angles {
                let deg = a.value[i];
                // Exact: the remainder of a double by 360 is exact, so any finite angle in
                // degrees keeps its direction (a non-finite one stays so, for the check).
                joint.angle = if deg.is_finite() {
                    (deg % 360.0).to_radians()
                } else {
                    deg
                };
            }
            if let Some(a) = &self.angles_rad {
                joint.angle = a.value[i];
            }
            let limits = (self.limits.as_ref().map(|l| (l, false)))
                .or(self.limits_rad.as_ref().map(|l| (l, true)));
            if let Some((l, in_radians)) = limits {
                let entry = if l.value.len() == 1 {
                    l.value[0]
                } else {
                    l.value[i]
                };
                if let Some((min, max)) = entry {
                    let made = if in_radians {
                        Limits::new(min, max)
                    } else {
                        Limits::from_degrees(min, max)
                    };
                    // One entry for every joint names no joint.
                    let at = |e: Error| match l.value.len() {
                        1 => e,
                        _ => e.at_index(i),
                    };
                    joint.limits = Some(made.map_err(|e| Error::at(&l.origin, at(e).to_string()))?);
                }
            }
            if let Some(s) = &self.stiffness {
                joint.stiffness = per_joint(&s.value, i);
            }
            if let Some(s) = &self.slides {
                let entry = if s.value.len() == 1 {
                    s.value[0]
                } else {
                    s.value[i]
                };
                joint.slide = entry.map(|(min, max)| Slide { min, max });
            }
            joints.push(joint);
        }
        let mut body = Skeleton::from_joints(base, joints).map_err(|e| {
            let origin = match &e {
                Error::BadLength { .. } => self
                    .lengths
                    .as_ref()
                    .map(|l| &l.origin)
                    .or(self.length.as_ref().map(|l| &l.origin)),
                Error::TooLarge { what, .. } if what == crate::model::SLID_REACH => {
                    self.slides.as_ref().map(|s| &s.origin)
                }
                Error::TooLarge { what, .. } if what.starts_with("the reach") => self
                    .lengths
                    .as_ref()
                    .map(|l| &l.origin)
                    .or(self.length.as_ref().map(|l| &l.origin)),
                Error::BadStiffness { .. } => self.stiffness.as_ref().map(|s| &s.origin),
                Error::BadSlide { .. } | Error::OutsideSlide { .. } => {
                    self.slides.as_ref().map(|s| &s.origin)
                }
                Error::BadLimits { .. } => self
                    .limits
                    .as_ref()
                    .or(self.limits_rad.as_ref())
                    .map(|l| &l.origin),
                Error::NonFinite { what } | Error::TooLarge { what, .. }
                    if what.starts_with("angle") =>
                {
                    self.angles
                        .as_ref()
                        .map(|a| &a.origin)
                        .or(self.angles_rad.as_ref().map(|a| &a.origin))
                }
                Error::NonFinite { .. } | Error::TooLarge { .. } => {
                    self.base.as_ref().map(|b| &b.origin)
                }
                _ => None,
            };
            // A value given once for every joint is named so, not as joint 0's.
            let message = match e {
                Error::BadLength { value, .. } if self.lengths.is_none() => format!(
                    "the length of every segment must be a finite number > 0 and at most {} pixels (got {})",
                    Num(crate::limits::MAX_COORD),
                    Num(value)
                ),
                Error::BadStiffness { value, .. }
                    if self.stiffness.as_ref().is_some_and(|s| s.value.len() == 1) =>
                {
                    format!(
                        "the stiffness of every joint must be a finite number >= 0 (got {})",
                        Num(value)
                    )
                }
                // One range for every segment names no segment.
                Error::BadSlide { min, max, .. } if self.slides.as_ref().is_some_and(|s| s.value.len() == 1) => {
                    Error::BadSlide { index: None, min, max }.to_string()
                }
                Error::OutsideSlide { length, min, max, .. }
                    if self.slides.as_ref().is_some_and(|s| s.value.len() == 1) =>
                {
                    Error::OutsideSlide { index: None, length, min, max }.to_string()
                }
                e => e.to_string(),
            };
            Error::Setting {
                origin: origin.cloned(),
                message,
            }
        })?;
        if let Some(p) = &self.pole {
            body.set_pole(0, Some(p.value))
                .map_err(|e| Error::at(&p.origin, e.to_string()))?;
        }
        let rest =
            (self.rest.as_ref().map(|r| (r, true))).or(self.rest_rad.as_ref().map(|r| (r, false)));
        if let Some((r, degrees)) = rest {
            let radians: Vec<f64> = if degrees {
                r.value.iter().map(|d| (d % 360.0).to_radians()).collect()
            } else {
                r.value.clone()
            };
            if radians.len() != n {
                return Err(Error::at(
                    &r.origin,
                    format!(
                        "{} rest angles given, but the chain has {n} segments; give one per joint",
                        radians.len()
                    ),
                ));
            }
            body.set_rest_pose(&radians).map_err(|e| {
                let message = match e {
                    Error::BadSkeleton { message, .. } => message,
                    e => e.to_string(),
                };
                Error::at(&r.origin, message)
            })?;
        }
        self.set_world(&mut body);
        Ok(body)
    }

    /// The obstacles and self-collision these settings give, set on `body` (any body: a
    /// skeleton file's too); those not given leave the body's as they are.
    pub fn set_world(&self, body: &mut Skeleton) {
        if let Some(o) = &self.obstacles {
            body.set_obstacles(o.value.clone());
        }
        if let Some(s) = &self.self_collision {
            body.set_self_collision(s.value);
        }
    }
}
