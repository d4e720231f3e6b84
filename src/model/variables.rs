//! What a body keeps beside its pose: its lengths while a solve stretches or slides its bones,
//! and its rest pose. The same skeleton as `skeleton.rs`, its variable lengths and its rest
//! pose in one place.

#![allow(clippy::needless_range_loop)] // index arithmetic over parallel per-bone arrays

use super::skeleton::Skeleton;
use super::spec::bad;
use crate::error::Error;

impl Skeleton {
    /// Every bone's length its rest length times its factor in `factors` (canonical order;
    /// 1: its rest length), as a solve's stretch sets it; all 1 (or empty) puts every bone
    /// back at its rest length, exactly. Factors are at least 1.
    pub(crate) fn set_stretch(&mut self, factors: &[f64]) {
        self.unstretch();
        if factors.len() != self.joints.len() || factors.iter().all(|&f| f == 1.0) {
            return;
        }
        self.rest.extend(self.joints.iter().map(|j| j.length));
        for (j, &f) in self.joints.iter_mut().zip(factors) {
            if j.slide.is_none() {
                j.length *= f.max(1.0);
            }
        }
        self.recompute_reach();
    }

    /// Every bone's length while some are stretched (empty: none is), to put back exactly with
    /// [`Skeleton::set_stretched_lengths`] (a link's).
    #[cfg(feature = "app")]
    pub(crate) fn stretched_lengths(&self) -> Vec<f64> {
        if self.rest.is_empty() {
            return Vec::new();
        }
        self.joints.iter().map(|j| j.length).collect()
    }

    /// Every bone at `lengths` (each at least its rest length; empty: every bone at rest).
    /// False (nothing changed) for lengths of another count, or one not finite or below its
    /// rest length.
    #[cfg(feature = "app")]
    pub(crate) fn set_stretched_lengths(&mut self, lengths: &[f64]) -> bool {
        self.unstretch();
        if lengths.is_empty() {
            return true;
        }
        let fits = lengths.len() == self.joints.len()
            && lengths
                .iter()
                .zip(&self.joints)
                .all(|(&l, j)| l.is_finite() && l >= j.length && l <= crate::limits::MAX_COORD);
        if !fits {
            return false;
        }
        self.rest.extend(self.joints.iter().map(|j| j.length));
        for (j, &l) in self.joints.iter_mut().zip(lengths) {
            j.length = l;
        }
        self.recompute_reach();
        true
    }

    /// The rest pose, canonical order, radians: given (`rest` in a file, `--rest`), else the
    /// angles the body was built with. A solve's rest weight pulls the joints toward it as a
    /// secondary goal (see `SolveParams::rest_weight`).
    pub fn rest_pose(&self) -> Option<&[f64]> {
        self.rest_pose.as_deref()
    }

    /// The current pose as the rest pose, unless one was given (what a rest weight without a
    /// `rest` pulls toward: the start angles of the file or flags).
    pub fn rest_from_start(&mut self) {
        if self.rest_pose.is_none() {
            self.rest_pose = Some(self.joints.iter().map(|j| j.angle).collect());
        }
    }

    /// The rest pose in the order the bones were given, radians.
    pub fn rest_pose_in_file_order(&self) -> Option<Vec<f64>> {
        let r = self.rest_pose.as_ref()?;
        Some(self.canon.iter().map(|&c| r[c]).collect())
    }

    /// Sets the rest pose (radians, in the order the bones were given): one finite angle per
    /// bone, at most [`crate::MAX_ANGLE_DEG`] in magnitude, else an error that changes nothing.
    pub fn set_rest_pose(&mut self, angles: &[f64]) -> Result<(), Error> {
        if angles.len() != self.joints.len() {
            return Err(Error::CountMismatch {
                what: "rest angles (one per joint)".into(),
                expected: self.joints.len(),
                got: angles.len(),
            });
        }
        for (k, &a) in angles.iter().enumerate() {
            super::joint::check_rest(a).map_err(|m| bad(Some(k), "rest", m))?;
        }
        let mut pose = vec![0.0; angles.len()];
        for (k, &a) in angles.iter().enumerate() {
            pose[self.canon[k]] = a;
        }
        self.rest_pose = Some(pose);
        Ok(())
    }

    /// Whether some bone slides (see [`crate::model::Slide`]).
    pub fn slides(&self) -> bool {
        self.joints.iter().any(|j| j.slide.is_some())
    }

    /// Every bone's length, canonical order.
    pub fn lengths(&self) -> Vec<f64> {
        self.joints.iter().map(|j| j.length).collect()
    }

    /// Every bone's length in the order the bones were given.
    pub fn lengths_in_file_order(&self) -> Vec<f64> {
        self.canon.iter().map(|&c| self.joints[c].length).collect()
    }

    /// The sliding bones at `lengths` (canonical order; the fixed bones' entries are not
    /// read), each projected into its range, as a solve or a replay sets them. False (nothing
    /// changed) for a list of another count or a length that is not finite.
    pub fn set_slid_lengths(&mut self, lengths: &[f64]) -> bool {
        if lengths.len() != self.joints.len() || lengths.iter().any(|l| !l.is_finite()) {
            return false;
        }
        let mut moved = false;
        for (j, &l) in self.joints.iter_mut().zip(lengths) {
            if let Some(s) = j.slide {
                let l = s.clamp(l);
                moved |= l != j.length;
                j.length = l;
            }
        }
        if moved {
            self.recompute_reach();
        }
        true
    }

    /// Every bone at `lengths` as given (canonical order), on a copy of a body that only
    /// proves a motion of its lengths free (the fence's): nothing checked, no rest kept.
    pub(crate) fn set_lengths_to_check(&mut self, lengths: &[f64]) {
        for (j, &l) in self.joints.iter_mut().zip(lengths) {
            j.length = l;
        }
    }

    /// The longest the path from the base to bone `c`'s tip can get (its sliding bones at
    /// their longest).
    pub fn longest_path(&self, c: usize) -> f64 {
        let mut sum = 0.0;
        let mut b = Some(c).filter(|&c| c < self.joints.len());
        while let Some(k) = b {
            sum += self.joints[k].longest();
            b = self.parent[k];
        }
        sum
    }

    /// Whether a solve's stretch has lengthened some bone.
    pub fn is_stretched(&self) -> bool {
        !self.rest.is_empty()
    }

    /// Bone `c`'s rest length (canonical index): its length but for a solve's stretch.
    pub fn rest_length(&self, c: usize) -> f64 {
        let j = &self.joints[c];
        match j.slide {
            Some(_) => j.length,
            None => self.rest.get(c).copied().unwrap_or(j.length),
        }
    }

    /// Every bone back at its rest length, exactly (a sliding bone, which never stretches,
    /// keeps its length).
    pub(super) fn unstretch(&mut self) {
        if self.rest.is_empty() {
            return;
        }
        for (j, r) in self.joints.iter_mut().zip(self.rest.drain(..)) {
            if j.slide.is_none() {
                j.length = r;
            }
        }
        self.recompute_reach();
    }
}
