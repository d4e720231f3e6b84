//! A bone as a user gives it and the checks of its fields, which building a skeleton and
//! editing one share (a leaf: it knows joints and errors, not skeletons).

use super::joint::{Joint, check_joint};
use crate::error::{Error, Num};
use crate::limits::MAX_WEIGHT;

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
    /// The pole of this bone's tip as an effector: the side the joints of its path bend
    /// toward (see [`crate::Effector::pole`]).
    pub pole: Option<glam::DVec2>,
    /// Its rest angle, radians, relative as `joint.angle` (`None`: its start angle): what a
    /// rest weight pulls it toward (see [`crate::Skeleton::rest_pose`]).
    pub rest: Option<f64>,
}

impl BoneSpec {
    /// A free bone.
    pub fn new(name: &str, parent: Option<&str>, length: f64, angle: f64) -> Self {
        Self {
            name: name.into(),
            parent: parent.map(Into::into),
            joint: Joint::new(length, angle),
            weight: None,
            pole: None,
            rest: None,
        }
    }
}

/// Whether `name` matches `[A-Za-z_][A-Za-z0-9_-]*`.
pub fn valid_name(name: &str) -> bool {
    let mut c = name.chars();
    matches!(c.next(), Some(f) if f.is_ascii_alphabetic() || f == '_')
        && c.all(|ch| ch.is_ascii_alphanumeric() || ch == '_' || ch == '-')
}

pub(super) fn bad(bone: Option<usize>, field: &'static str, message: String) -> Error {
    Error::BadSkeleton {
        bone,
        field,
        message,
    }
}

/// Checks one bone's own numbers (index `k` in the file): its joint as every body's is
/// checked, then its weight.
pub(super) fn check_bone(k: usize, b: &BoneSpec) -> Result<(), Error> {
    check_joint(&b.joint).map_err(|f| f.at_bone(k, &b.name))?;
    if let Some(w) = b.weight {
        check_weight(&b.name, w).map_err(|m| bad(Some(k), "weight", m))?;
    }
    if let Some(p) = b.pole {
        super::check_point(&format!("the pole of {}", b.name), p)
            .map_err(|e| bad(Some(k), "pole", e.to_string()))?;
    }
    if let Some(r) = b.rest {
        super::joint::check_rest(r)
            .map_err(|m| bad(Some(k), "rest", format!("bone {}: {m}", b.name)))?;
    }
    Ok(())
}

/// Most names an error message lists: a skeleton of 100,000 effectors would fill a screen.
pub const LISTED_NAMES: usize = 20;

/// `names` for an error message, joined by commas: the first `LISTED_NAMES` of them and how
/// many more there are.
pub fn name_list(names: &[String]) -> String {
    let shown = names[..names.len().min(LISTED_NAMES)].join(", ");
    match names.len().saturating_sub(LISTED_NAMES) {
        0 => shown,
        more => format!("{shown} and {more} more"),
    }
}

/// An effector's weight must be finite and > 0 (and at most 1e12, so sums stay finite).
pub fn check_weight(name: &str, w: f64) -> Result<(), String> {
    if w.is_finite() && w > 0.0 && w <= MAX_WEIGHT {
        Ok(())
    } else {
        Err(format!(
            "weight of effector {name} must be a finite number > 0 and at most {} (got {})",
            Num(MAX_WEIGHT),
            Num(w)
        ))
    }
}
