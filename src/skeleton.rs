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
//! use ikchain::{BoneSpec, DVec2, Skeleton, SkeletonSolver, SolveParams, SolverKind};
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
//! let mut solver = SkeletonSolver::new(SolverKind::Dls);
//! let report = solver.solve(&mut sk, &targets, &SolveParams::default())?;
//! assert!(report.converged, "{report:?}");
//! # Ok::<(), ikchain::Error>(())
//! ```

#![allow(clippy::needless_range_loop)] // index arithmetic over parallel per-bone arrays

use glam::DVec2;

use crate::chain::{Joint, Limits, check_angle, check_point, kept_angle};
use crate::error::{Error, Num};
use crate::limits::{MAX_COORD, MAX_SEGMENTS};

/// One bone as a user gives it: names, not indices, and the parent may come later.
#[derive(Debug, Clone, PartialEq)]
pub struct BoneSpec {
    /// Unique, matching `[A-Za-z_][A-Za-z0-9_-]*`.
    pub name: String,
    /// The bone it starts at the tip of; `None` for a bone on the base.
    pub parent: Option<String>,
    /// Length, start angle relative to the parent (radians; a root's relative to +x), limits
    /// and stiffness, as a chain's joint.
    pub joint: Joint,
    /// The weight of this bone's tip as an effector (default 1).
    pub weight: Option<f64>,
}

impl BoneSpec {
    /// A free bone.
    pub fn new(name: &str, parent: Option<&str>, length: f64, angle: f64) -> Self {
        Self {
            name: name.into(),
            parent: parent.map(Into::into),
            joint: Joint::new(length, angle),
            weight: None,
        }
    }
}

/// A bone's tip that a target can pull.
#[derive(Debug, Clone, PartialEq)]
pub struct Effector {
    /// The bone's name.
    pub name: String,
    /// The bone, canonical index.
    pub bone: usize,
    /// Its weight in `sum w_k d_k^2` (> 0).
    pub weight: f64,
}

/// A base point and a tree of bones (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Skeleton {
    base: DVec2,
    /// Canonical order.
    joints: Vec<Joint>,
    names: Vec<String>,
    parent: Vec<Option<usize>>,
    /// End (exclusive) of each bone's subtree, which starts at the bone.
    end: Vec<usize>,
    /// Canonical index of the bone given `k`-th in the file.
    canon: Vec<usize>,
    /// Sorted by name.
    effectors: Vec<Effector>,
    /// The effectors in the user's order (the `effectors` list, or the leaves in file order):
    /// indices into `effectors`.
    user_order: Vec<usize>,
    /// Effector index at each bone's tip, if any.
    effector_at: Vec<Option<usize>>,
    /// The longest base-to-effector path, pixels.
    reach: f64,
}

/// Whether `name` matches `[A-Za-z_][A-Za-z0-9_-]*`.
pub fn valid_name(name: &str) -> bool {
    let mut c = name.chars();
    matches!(c.next(), Some(f) if f.is_ascii_alphabetic() || f == '_')
        && c.all(|ch| ch.is_ascii_alphanumeric() || ch == '_' || ch == '-')
}

fn bad(bone: Option<usize>, field: &'static str, message: String) -> Error {
    Error::BadSkeleton {
        bone,
        field,
        message,
    }
}

/// Checks one bone's own numbers (index `k` in the file).
fn check_bone(k: usize, b: &BoneSpec) -> Result<(), Error> {
    let j = &b.joint;
    let name = &b.name;
    if !(j.length.is_finite() && j.length > 0.0 && j.length <= MAX_COORD) {
        return Err(bad(
            Some(k),
            "length",
            format!(
                "length of bone {name} must be a finite number > 0 and at most 1e12 pixels (got {})",
                Num(j.length)
            ),
        ));
    }
    check_angle(k, j.angle).map_err(|e| {
        bad(
            Some(k),
            "angle",
            format!(
                "bone {name}: {}",
                e.to_string().replace(&format!("joint {k}"), "the bone")
            ),
        )
    })?;
    if !(j.stiffness.is_finite() && j.stiffness >= 0.0) {
        return Err(bad(
            Some(k),
            "stiffness",
            format!(
                "stiffness of bone {name} must be a finite number >= 0 (got {})",
                Num(j.stiffness)
            ),
        ));
    }
    if let Some(l) = j.limits {
        Limits::new(l.min, l.max)
            .map_err(|e| bad(Some(k), "limits", format!("bone {name}: {e}")))?;
    }
    if let Some(w) = b.weight {
        check_weight(name, w).map_err(|m| bad(Some(k), "weight", m))?;
    }
    Ok(())
}

/// An effector's weight must be finite and > 0 (and at most 1e12, so sums stay finite).
pub fn check_weight(name: &str, w: f64) -> Result<(), String> {
    if w.is_finite() && w > 0.0 && w <= 1e12 {
        Ok(())
    } else {
        Err(format!(
            "weight of effector {name} must be a finite number > 0 and at most 1e12 (got {})",
            Num(w)
        ))
    }
}

impl Skeleton {
    /// Builds a skeleton from bones in any order. `effectors` names the bones whose tips are
    /// effectors, in the user's order; `None` makes every leaf one, in file order.
    ///
    /// Errors name the bone (its index in `bones`) and the field: no bone, more than
    /// [`MAX_SEGMENTS`] bones, a bad or repeated name, a parent that does not exist, a cycle, a
    /// bad length, angle, limits, stiffness or weight, an effector that is no bone (or named
    /// twice), a base or a reach beyond the bounds of [`crate::limits`].
    pub fn new(
        base: DVec2,
        bones: Vec<BoneSpec>,
        effectors: Option<&[String]>,
    ) -> Result<Self, Error> {
        check_point("base", base)?;
        let n = bones.len();
        if n == 0 {
            return Err(bad(
                None,
                "bone",
                "a skeleton needs at least one bone".into(),
            ));
        }
        if n > MAX_SEGMENTS {
            return Err(bad(
                None,
                "bone",
                format!("a skeleton has at most {MAX_SEGMENTS} bones (got {n})"),
            ));
        }
        let mut by_name = std::collections::HashMap::with_capacity(n);
        for (k, b) in bones.iter().enumerate() {
            if !valid_name(&b.name) {
                return Err(bad(
                    Some(k),
                    "name",
                    format!("bone name {:?} must match [A-Za-z_][A-Za-z0-9_-]*", b.name),
                ));
            }
            if by_name.insert(b.name.as_str(), k).is_some() {
                return Err(bad(
                    Some(k),
                    "name",
                    format!("two bones are named {}", b.name),
                ));
            }
            check_bone(k, b)?;
        }
        // Parents, as file indices; children lists sorted by name.
        let mut parent_file = vec![None; n];
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
        let mut roots = Vec::new();
        for (k, b) in bones.iter().enumerate() {
            match &b.parent {
                None => roots.push(k),
                Some(p) => match by_name.get(p.as_str()) {
                    Some(&pk) if pk == k => {
                        return Err(bad(
                            Some(k),
                            "parent",
                            format!("bone {} is its own parent", b.name),
                        ));
                    }
                    Some(&pk) => {
                        parent_file[k] = Some(pk);
                        children[pk].push(k);
                    }
                    None => {
                        return Err(bad(
                            Some(k),
                            "parent",
                            format!("bone {}: parent {p:?} is no bone", b.name),
                        ));
                    }
                },
            }
        }
        let by_bone_name = |a: &usize, b: &usize| bones[*a].name.cmp(&bones[*b].name);
        roots.sort_by(by_bone_name);
        for c in &mut children {
            c.sort_by(by_bone_name);
        }
        // Depth first, iteratively (a 100,000-bone chain must not overflow the stack).
        let mut order = Vec::with_capacity(n);
        let mut stack: Vec<usize> = roots.iter().rev().copied().collect();
        while let Some(k) = stack.pop() {
            order.push(k);
            stack.extend(children[k].iter().rev());
        }
        if order.len() < n {
            let mut seen = vec![false; n];
            for &k in &order {
                seen[k] = true;
            }
            let k = (0..n).find(|&k| !seen[k]).unwrap_or(0);
            // Walk up from k until a bone repeats: that loop is the cycle.
            let mut path = vec![k];
            let mut at = k;
            while let Some(p) = parent_file[at] {
                if let Some(i) = path.iter().position(|&q| q == p) {
                    path.drain(..i);
                    path.push(p);
                    break;
                }
                path.push(p);
                at = p;
            }
            let names: Vec<&str> = path.iter().map(|&q| bones[q].name.as_str()).collect();
            return Err(bad(
                Some(path[0]),
                "parent",
                format!(
                    "bones {} form a cycle (each is the next one's parent's child)",
                    names.join(" -> ")
                ),
            ));
        }
        let mut canon = vec![0; n];
        for (c, &k) in order.iter().enumerate() {
            canon[k] = c;
        }
        let mut joints = Vec::with_capacity(n);
        let mut names = Vec::with_capacity(n);
        let mut parent = Vec::with_capacity(n);
        for &k in &order {
            let mut j = bones[k].joint;
            j.angle = kept_angle(j.limits, j.angle);
            joints.push(j);
            names.push(bones[k].name.clone());
            parent.push(parent_file[k].map(|p| canon[p]));
        }
        let mut end: Vec<usize> = (1..=n).collect();
        for c in (0..n).rev() {
            if let Some(p) = parent[c] {
                end[p] = end[p].max(end[c]);
            }
        }
        // Effectors.
        let chosen: Vec<usize> = match effectors {
            Some(list) => {
                if list.is_empty() {
                    return Err(bad(
                        None,
                        "effectors",
                        "effectors must name at least one bone".into(),
                    ));
                }
                let mut v = Vec::with_capacity(list.len());
                for name in list {
                    let Some(&k) = by_name.get(name.as_str()) else {
                        return Err(bad(
                            None,
                            "effectors",
                            format!("effector {name:?} is no bone"),
                        ));
                    };
                    if v.contains(&k) {
                        return Err(bad(
                            None,
                            "effectors",
                            format!("effector {name} is named twice"),
                        ));
                    }
                    v.push(k);
                }
                v
            }
            None => (0..n).filter(|&k| children[k].is_empty()).collect(),
        };
        let mut sorted = chosen.clone();
        sorted.sort_by(by_bone_name);
        let effectors: Vec<Effector> = sorted
            .iter()
            .map(|&k| Effector {
                name: bones[k].name.clone(),
                bone: canon[k],
                weight: bones[k].weight.unwrap_or(1.0),
            })
            .collect();
        let user_order = chosen
            .iter()
            .map(|&k| sorted.iter().position(|&s| s == k).unwrap_or(0))
            .collect();
        let mut effector_at = vec![None; n];
        for (e, eff) in effectors.iter().enumerate() {
            effector_at[eff.bone] = Some(e);
        }
        // Path lengths from the base, in canonical order (parents first).
        let mut path = vec![0.0f64; n];
        for c in 0..n {
            path[c] = parent[c].map_or(0.0, |p| path[p]) + joints[c].length;
        }
        let reach = effectors.iter().map(|e| path[e.bone]).fold(0.0, f64::max);
        if path.iter().any(|&p| p > MAX_COORD) {
            return Err(bad(
                None,
                "length",
                "a path from the base is longer than 1e12 pixels".into(),
            ));
        }
        Ok(Self {
            base,
            joints,
            names,
            parent,
            end,
            canon,
            effectors,
            user_order,
            effector_at,
            reach,
        })
    }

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

    /// Moves the base. A non-finite point is an error and leaves the skeleton unchanged.
    pub fn set_base(&mut self, base: DVec2) -> Result<(), Error> {
        check_point("base", base)?;
        self.base = base;
        Ok(())
    }

    /// Replaces bone `c`'s joint (canonical index; its length, angle, limits, stiffness),
    /// checked as when built; an error leaves the skeleton unchanged.
    pub fn set_joint(&mut self, c: usize, mut joint: Joint) -> Result<(), Error> {
        let Some(name) = self.names.get(c) else {
            return Err(bad(None, "bone", format!("no bone {c}")));
        };
        let spec = BoneSpec {
            name: name.clone(),
            parent: None,
            joint,
            weight: None,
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

    fn recompute_reach(&mut self) {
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

    /// Relative angles in canonical order, radians.
    pub fn angles(&self) -> Vec<f64> {
        self.joints.iter().map(|j| j.angle).collect()
    }

    /// Relative angles in the order the bones were given, radians.
    pub fn angles_in_file_order(&self) -> Vec<f64> {
        self.canon.iter().map(|&c| self.joints[c].angle).collect()
    }

    /// Writes solved angles (canonical order), keeping each as a chain does.
    pub(crate) fn write_angles(&mut self, angles: &[f64]) {
        for (j, &a) in self.joints.iter_mut().zip(angles) {
            j.angle = kept_angle(j.limits, a);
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
        self.write_angles(angles);
        Ok(())
    }

    /// Each bone's start and tip positions, canonical order.
    pub fn positions(&self) -> (Vec<DVec2>, Vec<DVec2>) {
        // With the standard library's sin_cos, as a chain's positions are.
        let mut fk = Fk::default();
        fk.run(self, &self.angles(), f64::sin_cos);
        (fk.start, fk.tip)
    }

    /// Each bone's start and tip positions in the pose `angles` (canonical order).
    #[cfg(feature = "render")]
    pub(crate) fn positions_of(&self, angles: &[f64]) -> (Vec<DVec2>, Vec<DVec2>) {
        let mut fk = Fk::default();
        fk.run(self, angles, f64::sin_cos);
        (fk.start, fk.tip)
    }

    /// The tips of the effectors (in [`Skeleton::effectors`] order).
    pub fn effector_positions(&self) -> Vec<DVec2> {
        let (_, tip) = self.positions();
        self.effectors.iter().map(|e| tip[e.bone]).collect()
    }

    /// The bones as specs in the order they were given (with their current angles).
    pub fn to_specs(&self) -> Vec<BoneSpec> {
        self.canon
            .iter()
            .map(|&c| BoneSpec {
                name: self.names[c].clone(),
                parent: self.parent[c].map(|p| self.names[p].clone()),
                joint: self.joints[c],
                weight: self.effector_at[c].map(|e| self.effectors[e].weight),
            })
            .collect()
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
        (1..self.joints.len()).all(|c| self.parent[c] == Some(c - 1))
    }
}

/// Forward kinematics of a tree in canonical order, into reusable buffers: each bone's
/// absolute angle, start (its parent's tip, or the base) and tip. O(bones).
#[derive(Debug, Clone, Default)]
pub(crate) struct Fk {
    pub(crate) abs: Vec<f64>,
    pub(crate) start: Vec<DVec2>,
    pub(crate) tip: Vec<DVec2>,
}

impl Fk {
    #[inline]
    pub(crate) fn run(
        &mut self,
        s: &Skeleton,
        angles: &[f64],
        sin_cos: impl Fn(f64) -> (f64, f64),
    ) {
        let n = s.joints.len();
        self.abs.resize(n, 0.0);
        self.start.resize(n, DVec2::ZERO);
        self.tip.resize(n, DVec2::ZERO);
        let (abs, start, tip) = (&mut self.abs[..n], &mut self.start[..n], &mut self.tip[..n]);
        let (angles, parents, joints) = (&angles[..n], &s.parent[..n], &s.joints[..n]);
        for c in 0..n {
            let (p, a0) = match parents[c] {
                // Parents come first (`p < c`): already written.
                Some(p) => (tip[p], abs[p]),
                None => (s.base, 0.0),
            };
            let a = a0 + angles[c];
            let (sn, cs) = sin_cos(a);
            abs[c] = a;
            start[c] = p;
            tip[c] = p + joints[c].length * DVec2::new(cs, sn);
        }
    }
}
