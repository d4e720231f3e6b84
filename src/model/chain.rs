//! A chain is a skeleton with one branch: bones numbered base to tip, each the child of the one
//! before, its one effector at the last tip. This file holds what only a chain has: its
//! constructors (from joints, or `n` straight segments), the edits at its end (push, pop), its
//! checks that name a joint by its index, and forward kinematics along the path.

use glam::DVec2;

use super::joint::{Joint, check_joint, check_point, kept_angle, walk};
use super::skeleton::{Effector, Skeleton};
use crate::error::Error;
use crate::limits::{MAX_COORD, MAX_SEGMENTS};

/// The name of a chain's bone `i` (a chain's bones are numbered; the name is what a skeleton
/// file and the per-effector outputs would call it).
fn bone_name(i: usize) -> String {
    format!("j{i}")
}

/// Checks a chain's joints as [`Skeleton::from_joints`] does and keeps each angle (an
/// unlimited one reduced into (-pi, pi], a limited one projected into its limits). The sum
/// of the lengths.
fn check_chain(joints: &mut [Joint]) -> Result<f64, Error> {
    if joints.is_empty() {
        return Err(Error::NoSegments);
    }
    if joints.len() > MAX_SEGMENTS {
        return Err(Error::TooManySegments { got: joints.len() });
    }
    let (mut reach, mut longest) = (0.0, 0.0);
    for (i, j) in joints.iter_mut().enumerate() {
        check_joint(j).map_err(|f| f.at_joint(i))?;
        reach += j.length;
        longest += j.longest();
        j.angle = kept_angle(j.limits, j.angle);
    }
    if longest > MAX_COORD {
        return Err(reach_too_large(reach, longest));
    }
    Ok(reach)
}

impl Skeleton {
    /// A chain: a base point followed by `joints`, base to effector, each bone the child of
    /// the one before and the last tip the one effector (weight 1).
    ///
    /// Zero segments or more than [`MAX_SEGMENTS`], a length that is not finite and in
    /// `(0, 1e12]`, a reach over `1e12`, limits that [`Limits::new`](crate::model::Limits::new) refuses, a negative or
    /// non-finite stiffness, a non-finite angle or one beyond [`crate::MAX_ANGLE_DEG`], a base
    /// that is not finite or beyond [`MAX_COORD`] are errors, each naming the joint by its
    /// index. Angles are reduced: an unlimited one into (-pi, pi]; a start angle outside its
    /// limits is not an error, it is projected into them.
    pub fn from_joints(base: DVec2, joints: Vec<Joint>) -> Result<Self, Error> {
        check_point("base", base)?;
        let mut joints = joints;
        let reach = check_chain(&mut joints)?;
        let n = joints.len();
        let mut effector_at = vec![None; n];
        effector_at[n - 1] = Some(0);
        Ok(Self {
            base,
            joints,
            names: (0..n).map(bone_name).collect(),
            parent: (0..n).map(|c| c.checked_sub(1)).collect(),
            end: vec![n; n],
            canon: (0..n).collect(),
            effectors: vec![Effector {
                name: bone_name(n - 1),
                bone: n - 1,
                weight: 1.0,
                pole: None,
            }],
            user_order: vec![0],
            effector_at,
            reach,
            path: true,
            numbered: true,
            rest: Vec::new(),
            rest_pose: None,
            obstacles: Vec::new(),
            self_collision: false,
        })
    }

    /// A chain of `n` straight segments of `length` pixels from `base`, along +x.
    pub fn straight(base: DVec2, n: usize, length: f64) -> Result<Self, Error> {
        if n > MAX_SEGMENTS {
            return Err(Error::TooManySegments { got: n });
        }
        Self::from_joints(base, vec![Joint::new(length, 0.0); n])
    }

    /// A chain's joint replaced, the whole chain checked again (see [`Skeleton::set_joint`]).
    pub(super) fn set_chain_joint(&mut self, index: usize, joint: Joint) -> Result<(), Error> {
        if index >= self.joints.len() {
            return Err(Error::CountMismatch {
                what: "joint index".into(),
                expected: self.joints.len(),
                got: index,
            });
        }
        let mut joints = self.joints.clone();
        joints[index] = joint;
        self.reach = check_chain(&mut joints)?;
        self.joints = joints;
        Ok(())
    }

    /// Appends a segment at a chain's end, which becomes the effector (validated; on error,
    /// or for a skeleton not built as a chain, nothing changes).
    pub fn push(&mut self, joint: Joint) -> Result<(), Error> {
        self.unstretch();
        if !self.numbered {
            return Err(Error::BadSkeleton {
                bone: None,
                field: "bone",
                message: "only a chain grows at its end; a skeleton's bones come from its file"
                    .into(),
            });
        }
        let n = self.joints.len();
        if n >= MAX_SEGMENTS {
            return Err(Error::TooManySegments { got: n + 1 });
        }
        let longest: f64 = self.joints.iter().map(Joint::longest).sum::<f64>() + joint.longest();
        if longest > MAX_COORD {
            let reach = self.joints.iter().map(|j| j.length).sum::<f64>() + joint.length;
            return Err(reach_too_large(reach, longest));
        }
        check_joint(&joint).map_err(|f| f.at_joint(n))?;
        let angle = kept_angle(joint.limits, joint.angle);
        self.joints.push(Joint { angle, ..joint });
        if let Some(r) = &mut self.rest_pose {
            r.push(angle);
        }
        self.names.push(bone_name(n));
        self.parent.push(Some(n - 1));
        self.end.iter_mut().for_each(|e| *e = n + 1);
        self.end.push(n + 1);
        self.canon.push(n);
        self.move_effector(n);
        Ok(())
    }

    /// Removes a chain's last segment (the one before becomes the effector); the last
    /// remaining one cannot be removed, nor a bone of a skeleton not built as a chain.
    pub fn pop(&mut self) -> Option<Joint> {
        let n = self.joints.len();
        if !self.numbered || n <= 1 {
            return None;
        }
        self.unstretch();
        let j = self.joints.pop();
        if let Some(r) = &mut self.rest_pose {
            r.pop();
        }
        self.names.pop();
        self.parent.pop();
        self.end.truncate(n - 1);
        self.end.iter_mut().for_each(|e| *e = n - 1);
        self.canon.pop();
        self.move_effector(n - 2);
        j
    }

    /// A chain's effector moved to bone `last`, the reach its path.
    fn move_effector(&mut self, last: usize) {
        self.effector_at.clear();
        self.effector_at.resize(last + 1, None);
        self.effector_at[last] = Some(0);
        self.effectors[0].bone = last;
        self.effectors[0].name = bone_name(last);
        self.reach = self.joints.iter().map(|j| j.length).sum();
    }

    /// Position of the first effector (a chain's: the end of its last segment).
    pub fn effector(&self) -> DVec2 {
        if self.path && self.effectors[0].bone == self.joints.len() - 1 {
            walk(self.base, self.segments(), f64::sin_cos, |_| {})
        } else {
            self.effector_positions()[0]
        }
    }

    fn segments(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.joints.iter().map(|j| (j.length, j.angle))
    }

    /// Writes the joint positions into `out`: the base, then each bone's tip in canonical
    /// order (`len() + 1` points; on a chain the last is the effector).
    pub fn positions_into(&self, out: &mut Vec<DVec2>) {
        out.clear();
        out.reserve(self.joints.len() + 1);
        out.push(self.base);
        if self.path {
            walk(self.base, self.segments(), f64::sin_cos, |p| out.push(p));
        } else {
            let (_, tips) = self.bone_positions();
            out.extend(tips);
        }
    }

    /// The joint positions (see [`Skeleton::positions_into`]).
    pub fn positions(&self) -> Vec<DVec2> {
        let mut v = Vec::new();
        self.positions_into(&mut v);
        v
    }

    /// Writes the relative angles (canonical order) into `out` (cleared first).
    pub fn angles_into(&self, out: &mut Vec<f64>) {
        out.clear();
        out.extend(self.joints.iter().map(|j| j.angle));
    }
}

/// The error of a chain whose reach is too large: its lengths' sum (`reach`), or, where only
/// the sliding segments at their longest make it so, the longest reach (the slides' fault).
fn reach_too_large(reach: f64, longest: f64) -> Error {
    let (what, value) = if reach <= MAX_COORD {
        (SLID_REACH, longest)
    } else {
        ("the reach (the sum of the lengths)", reach)
    };
    Error::TooLarge {
        what: what.into(),
        value,
        max: MAX_COORD,
    }
}

/// How [`reach_too_large`] names a reach that only the sliding segments make too large.
pub(crate) const SLID_REACH: &str =
    "the longest reach (the sum of the lengths, sliding segments at their longest)";

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::joint::Limits;

    #[test]
    fn straight_chain_effector_is_base_plus_reach() {
        let c = Skeleton::straight(DVec2::new(10.0, 20.0), 5, 100.0).unwrap();
        assert_eq!(c.effector(), DVec2::new(510.0, 20.0));
        assert_eq!(c.reach(), 500.0);
    }

    #[test]
    fn positive_angle_turns_clockwise_on_screen() {
        // y grows downward; +90 degrees points the segment down the screen.
        let c = Skeleton::from_joints(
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
        let c = Skeleton::from_joints(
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
            Skeleton::from_joints(DVec2::ZERO, vec![]),
            Err(Error::NoSegments)
        ));
    }

    #[test]
    fn bad_lengths_are_errors() {
        for l in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e =
                Skeleton::from_joints(DVec2::ZERO, vec![Joint::new(1.0, 0.0), Joint::new(l, 0.0)]);
            assert!(
                matches!(e, Err(Error::BadLength { index: 1, .. })),
                "{l}: {e:?}"
            );
        }
    }

    #[test]
    fn nan_angle_and_base_are_errors() {
        assert!(Skeleton::from_joints(DVec2::ZERO, vec![Joint::new(1.0, f64::NAN)]).is_err());
        assert!(
            Skeleton::from_joints(DVec2::new(f64::NAN, 0.0), vec![Joint::new(1.0, 0.0)]).is_err()
        );
        let mut c = Skeleton::straight(DVec2::ZERO, 2, 1.0).unwrap();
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
            Skeleton::from_joints(DVec2::ZERO, vec![j]),
            Err(Error::BadLimits { index: Some(0), .. })
        ));
    }

    #[test]
    fn start_angle_outside_limits_is_projected() {
        let j = Joint {
            limits: Some(Limits::from_degrees(-30.0, 30.0).unwrap()),
            ..Joint::new(1.0, 80f64.to_radians())
        };
        let c = Skeleton::from_joints(DVec2::ZERO, vec![j]).unwrap();
        assert!((c.joints()[0].angle - 30f64.to_radians()).abs() < 1e-15);
    }

    #[test]
    fn negative_stiffness_is_an_error() {
        let j = Joint {
            stiffness: -1.0,
            ..Joint::new(1.0, 0.0)
        };
        assert!(matches!(
            Skeleton::from_joints(DVec2::ZERO, vec![j]),
            Err(Error::BadStiffness { index: 0, .. })
        ));
    }

    #[test]
    fn ten_thousand_segments() {
        let c = Skeleton::straight(DVec2::ZERO, 10_000, 0.1).unwrap();
        assert_eq!(c.len(), 10_000);
        assert!((c.effector().x - 1000.0).abs() < 1e-6);
    }

    #[test]
    fn pop_keeps_one_segment() {
        let mut c = Skeleton::straight(DVec2::ZERO, 2, 1.0).unwrap();
        assert!(c.pop().is_some());
        assert!(c.pop().is_none());
        assert_eq!(c.len(), 1);
    }

    #[test]
    fn push_and_pop_move_the_effector_to_the_end() {
        let mut c = Skeleton::straight(DVec2::ZERO, 2, 10.0).unwrap();
        c.push(Joint::new(5.0, 0.0)).unwrap();
        assert_eq!(c.effectors()[0].bone, 2);
        assert_eq!(c.reach(), 25.0);
        assert_eq!(c.effector(), DVec2::new(25.0, 0.0));
        assert_eq!(c.effector_positions(), vec![DVec2::new(25.0, 0.0)]);
        assert_eq!(c.subtree_ends(), &[3, 3, 3]);
        c.pop().unwrap();
        assert_eq!(c.effectors()[0].bone, 1);
        assert_eq!(c.subtree_ends(), &[2, 2]);
        assert_eq!(c.effector(), DVec2::new(20.0, 0.0));
    }
}
