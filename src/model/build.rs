//! Building a skeleton from bones as a user gives them (names, parents in any order): the
//! checks of every field, the canonical order (depth first, children by name), the effectors.

#![allow(clippy::needless_range_loop)] // index arithmetic over parallel per-bone arrays

use glam::DVec2;

use super::joint::{check_point, kept_angle};
use super::skeleton::{Effector, Skeleton};
use super::spec::{BoneSpec, bad, check_bone, valid_name};
use crate::error::{Error, Num};
use crate::limits::{MAX_COORD, MAX_SEGMENTS};

impl Skeleton {
    /// Builds a skeleton from bones in any order. `effectors` names the bones whose tips are
    /// effectors, in the user's order; `None` makes every leaf one, in file order.
    ///
    /// Errors name the bone (its index in `bones`) and the field: no bone, more than
    /// [`MAX_SEGMENTS`] bones, a bad or repeated name, a parent that does not exist, a cycle, a
    /// bad length, angle, limits, stiffness or weight, an effector that is no bone (or named
    /// twice), a base or a reach beyond the bounds of the `MAX_*` constants.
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
        super::sort_indices(&mut roots, &by_bone_name);
        for c in &mut children {
            super::sort_indices(c, &by_bone_name);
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
        let mut rest_pose = Vec::with_capacity(n);
        let mut given = false;
        for &k in &order {
            let mut j = bones[k].joint;
            j.angle = kept_angle(j.limits, j.angle);
            rest_pose.push(bones[k].rest.unwrap_or(j.angle));
            given |= bones[k].rest.is_some();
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
        super::sort_indices(&mut sorted, &by_bone_name);
        let effectors: Vec<Effector> = sorted
            .iter()
            .map(|&k| Effector {
                name: bones[k].name.clone(),
                bone: canon[k],
                weight: bones[k].weight.unwrap_or(1.0),
                pole: bones[k].pole,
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
        let mut longest = vec![0.0f64; n];
        for c in 0..n {
            longest[c] = parent[c].map_or(0.0, |p| longest[p]) + joints[c].longest();
        }
        if longest.iter().any(|&p| p > MAX_COORD) {
            return Err(bad(
                None,
                "length",
                format!(
                    "a path from the base is longer than {} pixels",
                    Num(MAX_COORD)
                ),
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
            path: false,
            numbered: false,
            rest: Vec::new(),
            rest_pose: given.then_some(rest_pose),
            obstacles: Vec::new(),
            self_collision: false,
        }
        .with_shape())
    }
}

/// A body as plain data: its base, its bones as specs (in the order given, with their
/// angles), its `effectors` list, and whether its bones are numbered (built as a chain).
/// [`Skeleton::from_plain`] builds the same body again.
#[derive(Debug, Clone, PartialEq)]
pub struct PlainBody {
    /// The base.
    pub base: DVec2,
    /// Built as a chain: its bones numbered base to tip (their names and parents are not
    /// read back).
    pub numbered: bool,
    /// The bones.
    pub bones: Vec<BoneSpec>,
    /// The `effectors` list (see [`Skeleton::effector_list`]).
    pub effectors: Option<Vec<String>>,
}

impl Skeleton {
    /// The body as plain data (see [`PlainBody`]).
    pub fn to_plain(&self) -> PlainBody {
        PlainBody {
            base: self.base,
            numbered: self.numbered,
            bones: self.to_specs(),
            effectors: self.effector_list(),
        }
    }

    /// The body of `plain`, checked as when first built: a numbered one as
    /// [`Skeleton::from_joints`] builds it, any other as [`Skeleton::new`] does.
    pub fn from_plain(plain: PlainBody) -> Result<Self, Error> {
        if plain.numbered {
            let rest: Option<Vec<f64>> = plain.bones.iter().map(|b| b.rest).collect();
            let joints = plain.bones.into_iter().map(|b| b.joint).collect();
            let mut body = Skeleton::from_joints(plain.base, joints)?;
            if let Some(r) = rest {
                body.set_rest_pose(&r)?;
            }
            Ok(body)
        } else {
            Skeleton::new(plain.base, plain.bones, plain.effectors.as_deref())
        }
    }
}
