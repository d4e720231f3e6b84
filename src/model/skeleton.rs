//! Skeletons: trees of bones with several effectors. A bone is a [`Joint`] (length, angle
//! relative to its parent, limits, stiffness) with a name and a parent; its tip may be an
//! effector, which a target pulls with a weight.
//!
//! When a skeleton is built its bones are stored in a *canonical* order: depth first from the
//! base, children sorted by name. A parent comes before its children and every subtree is a
//! contiguous range, so forward kinematics is one pass and subtree sums are one reverse pass.
//! Effectors are sorted by name too. Every solver works in this order only, so the same bones
//! listed in another order, or targets given in another order, give bit-identical results.
//! What users see (angles, effectors) is reported in the order they gave.
//!
//! ```
//! use ikchain::{BoneSpec, DVec2, Skeleton, Solver, SolveParams, SolverKind};
//!
//! let bones = vec![
//!     BoneSpec::new("trunk", None, 120.0, (-90f64).to_radians()),
//!     BoneSpec::new("left", Some("trunk"), 80.0, (-40f64).to_radians()),
//!     BoneSpec::new("right", Some("trunk"), 80.0, 40f64.to_radians()),
//! ];
//! let mut sk = Skeleton::new(DVec2::new(400.0, 500.0), bones, None)?;
//! // One target per effector, in `effectors()` order (sorted by name); None leaves one free.
//! let left = sk.effector_index("left").unwrap();
//! let mut targets = vec![None; sk.effectors().len()];
//! targets[left] = Some(DVec2::new(380.0, 320.0));
//! let mut solver = Solver::new(SolverKind::Dls);
//! let report = solver.solve_all(&mut sk, &targets, &SolveParams::default())?;
//! assert!(report.converged, "{report:?}");
//! # Ok::<(), ikchain::Error>(())
//! ```

#![allow(clippy::needless_range_loop)] // index arithmetic over parallel per-bone arrays

use glam::DVec2;

use super::joint::{Joint, check_angle, check_point, kept_angle};
use super::spec::{BoneSpec, bad, check_bone, check_weight};
use crate::error::Error;

/// A bone's tip that a target can pull.
#[derive(Debug, Clone, PartialEq)]
pub struct Effector {
    /// The bone's name.
    pub name: String,
    /// The bone, canonical index.
    pub bone: usize,
    /// Its weight in `sum w_k d_k^2` (> 0).
    pub weight: f64,
    /// Its pole, if any: among the poses that reach its target, one whose inner joints (the
    /// joints of its path but the base's) lie on the pole's side of the line from the base to
    /// the target; a secondary goal that never costs reach.
    pub pole: Option<DVec2>,
}

/// A base point and a tree of bones (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Skeleton {
    pub(super) base: DVec2,
    /// Canonical order.
    pub(super) joints: Vec<Joint>,
    pub(super) names: Vec<String>,
    pub(super) parent: Vec<Option<usize>>,
    /// End (exclusive) of each bone's subtree, which starts at the bone.
    pub(super) end: Vec<usize>,
    /// Canonical index of the bone given `k`-th in the file.
    pub(super) canon: Vec<usize>,
    /// Sorted by name.
    pub(super) effectors: Vec<Effector>,
    /// The effectors in the user's order (the `effectors` list, or the leaves in file order):
    /// indices into `effectors`.
    pub(super) user_order: Vec<usize>,
    /// Effector index at each bone's tip, if any.
    pub(super) effector_at: Vec<Option<usize>>,
    /// The longest base-to-effector path, pixels.
    pub(super) reach: f64,
    /// One serial chain: bone `c`'s parent is `c - 1` (see [`Skeleton::is_path`]).
    pub(super) path: bool,
    /// Built as a chain (see [`Skeleton::from_joints`]): its bones are numbered, not named,
    /// its errors say "joint i", and it grows and shrinks at its end.
    pub(super) numbered: bool,
    /// While a solve's stretch lengthens some bones: every bone's rest length (empty
    /// otherwise; see [`Skeleton::set_stretch`]).
    pub(super) rest: Vec<f64>,
    /// The rest pose (canonical, radians), if one was given: what a rest weight pulls the
    /// joints toward.
    pub(super) rest_pose: Option<Vec<f64>>,
    /// The circles and walls no bone enters (see [`crate::Obstacle`]).
    pub(super) obstacles: Vec<super::Obstacle>,
    /// Bones that share no joint are kept from crossing each other.
    pub(super) self_collision: bool,
}

impl Skeleton {
    /// The base point.
    pub fn base(&self) -> DVec2 {
        self.base
    }

    /// Number of bones (always >= 1).
    #[allow(clippy::len_without_is_empty)]
    pub fn len(&self) -> usize {
        self.joints.len()
    }

    /// The bones' joints in canonical order.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Bone names in canonical order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Each bone's parent (canonical index), in canonical order.
    pub fn parents(&self) -> &[Option<usize>] {
        &self.parent
    }

    /// The end (exclusive) of each bone's subtree `[i, end[i])`, in canonical order.
    pub fn subtree_ends(&self) -> &[usize] {
        &self.end
    }

    /// Canonical index of the bone given `k`-th.
    pub fn canonical(&self, k: usize) -> usize {
        self.canon[k]
    }

    /// The effectors, sorted by name (the order every solver uses and targets are given in).
    pub fn effectors(&self) -> &[Effector] {
        &self.effectors
    }

    /// The effectors in the user's order, as indices into [`Skeleton::effectors`].
    pub fn user_order(&self) -> &[usize] {
        &self.user_order
    }

    /// The effector at bone `c`'s tip (canonical), if any.
    pub fn effector_at(&self, c: usize) -> Option<usize> {
        self.effector_at[c]
    }

    /// Index into [`Skeleton::effectors`] of the effector called `name`.
    pub fn effector_index(&self, name: &str) -> Option<usize> {
        self.effectors
            .binary_search_by(|e| e.name.as_str().cmp(name))
            .ok()
    }

    /// Sets effector `e`'s weight (finite, > 0, at most 1e12).
    pub fn set_weight(&mut self, e: usize, w: f64) -> Result<(), Error> {
        let eff = self.effectors.get(e).ok_or_else(|| Error::CountMismatch {
            what: "effector index".into(),
            expected: self.effectors.len(),
            got: e,
        })?;
        check_weight(&eff.name, w).map_err(|m| bad(None, "weight", m))?;
        self.effectors[e].weight = w;
        Ok(())
    }

    /// Sets (`Some`) or clears effector `e`'s pole (see [`Effector::pole`]). A non-finite
    /// point or a point beyond 1e12 pixels is an error and changes nothing.
    pub fn set_pole(&mut self, e: usize, pole: Option<DVec2>) -> Result<(), Error> {
        let eff = self.effectors.get(e).ok_or_else(|| Error::CountMismatch {
            what: "effector index".into(),
            expected: self.effectors.len(),
            got: e,
        })?;
        if let Some(p) = pole {
            super::check_point(&format!("the pole of {}", eff.name), p)?;
        }
        self.effectors[e].pole = pole;
        Ok(())
    }

    /// Moves the base. A non-finite point is an error and leaves the skeleton unchanged.
    pub fn set_base(&mut self, base: DVec2) -> Result<(), Error> {
        check_point("base", base)?;
        self.base = base;
        Ok(())
    }

    /// Replaces bone `c`'s joint (canonical index; its length, angle, limits, stiffness),
    /// checked as when built; an error leaves the skeleton unchanged. A chain's errors name
    /// the joint by its index, as [`Skeleton::from_joints`] does.
    pub fn set_joint(&mut self, c: usize, mut joint: Joint) -> Result<(), Error> {
        self.unstretch();
        if self.numbered {
            return self.set_chain_joint(c, joint);
        }
        let Some(name) = self.names.get(c) else {
            return Err(bad(None, "bone", format!("no bone {c}")));
        };
        let spec = BoneSpec {
            name: name.clone(),
            parent: None,
            joint,
            weight: None,
            pole: None,
            rest: None,
        };
        check_bone(c, &spec)?;
        joint.angle = kept_angle(joint.limits, joint.angle);
        let old = self.joints[c].length;
        self.joints[c] = joint;
        if old != joint.length {
            self.recompute_reach();
        }
        Ok(())
    }

    pub(super) fn recompute_reach(&mut self) {
        let n = self.joints.len();
        let mut path = vec![0.0f64; n];
        for c in 0..n {
            path[c] = self.parent[c].map_or(0.0, |p| path[p]) + self.joints[c].length;
        }
        self.reach = self
            .effectors
            .iter()
            .map(|e| path[e.bone])
            .fold(0.0, f64::max);
    }

    /// The longest base-to-effector path: `R` of the gradient solver's `err`.
    pub fn reach(&self) -> f64 {
        self.reach
    }

    /// The summed length of bone `c` (canonical index) and every bone between it and the
    /// base: how far from the base its tip can get.
    pub fn path_length(&self, c: usize) -> f64 {
        let mut sum = 0.0;
        let mut b = Some(c).filter(|&c| c < self.joints.len());
        while let Some(k) = b {
            sum += self.joints[k].length;
            b = self.parent[k];
        }
        sum
    }

    /// The absolute direction of bone `c` (canonical index), radians from +x (clockwise on
    /// screen): the sum of the relative angles along its path, from the base, as an angle goal
    /// measures it; 0 for no such bone.
    pub fn absolute_angle(&self, c: usize) -> f64 {
        let mut path = Vec::new();
        let mut b = Some(c).filter(|&c| c < self.joints.len());
        while let Some(k) = b {
            path.push(k);
            b = self.parent[k];
        }
        path.iter()
            .rev()
            .fold(0.0, |acc, &k| acc + self.joints[k].angle)
    }

    /// Relative angles in canonical order, radians.
    pub fn angles(&self) -> Vec<f64> {
        self.joints.iter().map(|j| j.angle).collect()
    }

    /// Relative angles in the order the bones were given, radians.
    pub fn angles_in_file_order(&self) -> Vec<f64> {
        self.canon.iter().map(|&c| self.joints[c].angle).collect()
    }

    /// Sets bone `c`'s (canonical) relative angle to `angle` as it is, which the caller has
    /// kept (within (-pi, pi] for an unlimited joint).
    pub(crate) fn set_kept_angle(&mut self, c: usize, angle: f64) {
        self.joints[c].angle = angle;
    }

    /// Writes angles a solver produced or recorded (canonical order): an unlimited joint's
    /// reduced into (-pi, pi], a limited one's as is (the solver keeps hard limits itself; soft
    /// limits may pass a limit a little). The caller guarantees they are finite and as many
    /// as the bones.
    pub(crate) fn write_solved(&mut self, angles: &[f64]) {
        debug_assert_eq!(angles.len(), self.joints.len());
        for (j, &a) in self.joints.iter_mut().zip(angles) {
            debug_assert!(a.is_finite());
            j.angle = if j.limits.is_some() {
                a
            } else {
                super::joint::wrap(a)
            };
        }
    }

    /// Sets the relative angles in canonical order (reduced and projected as a chain's).
    pub fn set_angles(&mut self, angles: &[f64]) -> Result<(), Error> {
        if angles.len() != self.joints.len() {
            return Err(Error::CountMismatch {
                what: "angles".into(),
                expected: self.joints.len(),
                got: angles.len(),
            });
        }
        for (c, &a) in angles.iter().enumerate() {
            check_angle(c, a)?;
        }
        for (j, &a) in self.joints.iter_mut().zip(angles) {
            j.angle = kept_angle(j.limits, a);
        }
        Ok(())
    }

    /// Each bone's start and tip positions, canonical order.
    pub fn bone_positions(&self) -> (Vec<DVec2>, Vec<DVec2>) {
        // With the standard library's sin_cos, as a chain's positions are.
        let mut fk = Kinematics::default();
        fk.run(self, &self.angles(), std_directions);
        (fk.start, fk.tip)
    }

    /// Each bone's start and tip positions in the pose `angles` (canonical order).
    #[cfg(feature = "render")]
    pub(crate) fn positions_of(&self, angles: &[f64]) -> (Vec<DVec2>, Vec<DVec2>) {
        let mut fk = Kinematics::default();
        fk.run(self, angles, std_directions);
        (fk.start, fk.tip)
    }

    /// The tips of the effectors (in [`Skeleton::effectors`] order).
    pub fn effector_positions(&self) -> Vec<DVec2> {
        let (_, tip) = self.bone_positions();
        self.effectors.iter().map(|e| tip[e.bone]).collect()
    }

    /// The bones as specs in the order they were given (with their current angles).
    pub fn to_specs(&self) -> Vec<BoneSpec> {
        self.canon
            .iter()
            .map(|&c| BoneSpec {
                name: self.names[c].clone(),
                parent: self.parent[c].map(|p| self.names[p].clone()),
                joint: Joint {
                    length: self.rest_length(c),
                    ..self.joints[c]
                },
                weight: self.effector_at[c].map(|e| self.effectors[e].weight),
                pole: self.effector_at[c].and_then(|e| self.effectors[e].pole),
                rest: self.rest_pose.as_ref().map(|r| r[c]),
            })
            .collect()
    }

    /// The `effectors` list a file would need to give these effectors: `None` when they are
    /// every leaf (the default), else their names in the user's order. An explicit list is
    /// kept when bones are added; the default grows with the leaves.
    pub fn effector_list(&self) -> Option<Vec<String>> {
        let leaf = |c: usize| self.end[c] == c + 1;
        let leaves = (0..self.joints.len()).filter(|&c| leaf(c)).count();
        let all_leaves =
            self.effectors.len() == leaves && self.effectors.iter().all(|e| leaf(e.bone));
        (!all_leaves).then(|| self.effector_names())
    }

    /// The effectors' names in the user's order.
    pub fn effector_names(&self) -> Vec<String> {
        self.user_order
            .iter()
            .map(|&e| self.effectors[e].name.clone())
            .collect()
    }

    /// Whether the skeleton is one serial chain: one bone on the base, every bone at most one
    /// child (in canonical order, bone `c`'s parent is `c - 1`).
    pub fn is_path(&self) -> bool {
        self.path
    }

    /// Whether the skeleton was built as a chain ([`Skeleton::from_joints`],
    /// [`Skeleton::straight`]): one path, its one effector at the end, bones numbered.
    pub fn is_chain(&self) -> bool {
        self.numbered
    }

    /// `self` with its shape flag computed from the parents.
    pub(super) fn with_shape(mut self) -> Self {
        self.path = (1..self.joints.len()).all(|c| self.parent[c] == Some(c - 1));
        self
    }
}

/// Forward kinematics of a tree in canonical order, into reusable buffers: each bone's
/// absolute angle, start (its parent's tip, or the base) and tip. O(bones).
#[derive(Debug, Clone, Default)]
pub(crate) struct Kinematics {
    pub(crate) abs: Vec<f64>,
    pub(crate) start: Vec<DVec2>,
    pub(crate) tip: Vec<DVec2>,
}

impl Kinematics {
    /// The positions of `angles`: the absolute angles first, then every bone's direction at
    /// once by `directions` (which turns each `(angle, 0)` into `(cos, sin)`: a loop without
    /// branches that the compiler can vectorise), then the starts and tips.
    #[inline]
    pub(crate) fn run(
        &mut self,
        s: &Skeleton,
        angles: &[f64],
        directions: impl FnOnce(&mut [DVec2]),
    ) {
        let n = s.joints.len();
        self.abs.resize(n, 0.0);
        self.start.resize(n, DVec2::ZERO);
        self.tip.resize(n, DVec2::ZERO);
        let (abs, start, tip) = (&mut self.abs[..n], &mut self.start[..n], &mut self.tip[..n]);
        let (angles, parents, joints) = (&angles[..n], &s.parent[..n], &s.joints[..n]);
        // A kernel of the serial path, not a second method: there every bone's parent is the
        // bone before it, so the sums run in registers without the parent table (the same
        // values, bit for bit, for half the instructions).
        if s.path {
            let mut acc = 0.0;
            for ((a, t), &q) in abs.iter_mut().zip(tip.iter_mut()).zip(angles) {
                acc += q;
                *a = acc;
                *t = DVec2::new(acc, 0.0);
            }
            directions(tip);
            let mut p = s.base;
            for ((st, t), j) in start.iter_mut().zip(tip.iter_mut()).zip(joints) {
                *st = p;
                p += j.length * *t;
                *t = p;
            }
            return;
        }
        // Parents come first (`p < c`): already written.
        for c in 0..n {
            let a0 = parents[c].map_or(0.0, |p| abs[p]);
            abs[c] = a0 + angles[c];
            tip[c] = DVec2::new(abs[c], 0.0);
        }
        directions(tip);
        for c in 0..n {
            let p = parents[c].map_or(s.base, |p| tip[p]);
            start[c] = p;
            tip[c] = p + joints[c].length * tip[c];
        }
    }
}

/// Each `(angle, 0)` into `(cos angle, sin angle)` by the standard library's `sin_cos`.
pub(crate) fn std_directions(dirs: &mut [DVec2]) {
    for d in dirs {
        let (s, c) = d.x.sin_cos();
        *d = DVec2::new(c, s);
    }
}
