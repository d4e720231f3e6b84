//! One goal of an effector as every method sees it: a point for its tip, or a direction for
//! its bone (an angle goal), with the lever and the turn each method takes it by.

use glam::DVec2;

use crate::model::Kinematics;

/// One goal of an effector, as the solvers see it: its tip at a point, or (`angle`) its bone
/// along a direction. An angle goal is a unit vector that turns with every joint of its path
/// about no pivot: its lever is the bone's direction itself, its target the goal's direction,
/// and its error `|target - direction|`, the chord between the two (`2 sin(|delta| / 2)` for
/// a wrapped difference `delta`), weighed by `w W^2` (`W` the angle weight, px per radian): so
/// every method takes it as it takes a point, to first order `W |delta|` pixels.
#[derive(Debug, Clone, Copy)]
pub(super) struct Active {
    /// Its bone (canonical); the list is sorted by bone, so a subtree's effectors are a range.
    pub(super) bone: usize,
    pub(super) weight: f64,
    /// The point; for an angle goal, the unit vector of its direction.
    pub(super) target: DVec2,
    /// Its index in [`Skeleton::effectors`].
    pub(super) eff: usize,
    /// An angle goal: the direction of the effector's bone, `theta` radians.
    pub(super) angle: bool,
    pub(super) theta: f64,
}

impl Active {
    /// Where the solvers see this goal's effector in a pose: its tip, or for an angle goal its
    /// bone's direction (a unit vector).
    #[inline]
    pub(super) fn at(&self, fk: &Kinematics) -> DVec2 {
        if self.angle {
            let (s, c) = fk.abs[self.bone].sin_cos();
            DVec2::new(c, s)
        } else {
            fk.tip[self.bone]
        }
    }

    /// The lever of `at` about a pivot `p` on its path: `perp` of it is how it moves per radian
    /// the joint at `p` turns (an angle goal's direction turns about no point).
    #[inline]
    pub(super) fn lever(&self, at: DVec2, p: DVec2) -> DVec2 {
        if self.angle { at } else { at - p }
    }

    /// The target as seen from a pivot `p` (as [`Active::lever`]).
    #[inline]
    pub(super) fn goal(&self, p: DVec2) -> DVec2 {
        if self.angle {
            self.target
        } else {
            self.target - p
        }
    }

    /// `at` turned by `(sin, cos)` about the pivot `p`.
    #[inline]
    pub(super) fn turned(&self, at: DVec2, p: DVec2, (s, c): (f64, f64)) -> DVec2 {
        let r = self.lever(at, p);
        let r = DVec2::new(c * r.x - s * r.y, s * r.x + c * r.y);
        if self.angle { r } else { p + r }
    }
}
