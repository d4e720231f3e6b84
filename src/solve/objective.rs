//! `err`, the objective of Hugo Elias's gradient method, shared by every solver: distance from the effector to the target in units
//! of the chain's length (so the listing's plain `angles -= gradient` is stable at any scale),
//! plus, per joint, a penalty that grows past its limits and, for a stiff joint, a penalty that
//! grows the more it has rotated since the start of the solve.
//!
//! Both penalties depend on one joint's angle only, which is what lets the gradient solver
//! evaluate `err` with one joint probed in O(1).

use crate::model::Joint;

/// Weight of the squared excess (radians) past a limit. With soft limits a pull of the whole
/// chain's length on one joint passes its limit by about `1 / (2 * LIMIT_WEIGHT)` radians.
pub const LIMIT_WEIGHT: f64 = 10.0;

/// The penalty of one joint at angle `a` (radians) given its angle `a0` at the start of the solve.
#[inline]
pub(crate) fn joint_penalty(joint: &Joint, a0: f64, a: f64) -> f64 {
    let mut p = 0.0;
    if let Some(l) = joint.limits {
        let x = l.excess(a);
        p += LIMIT_WEIGHT * x * x;
    }
    if joint.stiffness > 0.0 {
        let d = a - a0;
        p += joint.stiffness * d * d;
    }
    p
}

/// `err`, the one formula every solver and reference uses: `distance` (px: the
/// effector's distance to its target, or a skeleton's weighted RMS distance over its targets) in
/// units of `reach`, plus every joint's [`joint_penalty`] at `angles` from `start`.
#[inline]
pub(crate) fn err(
    distance: f64,
    reach: f64,
    joints: &[Joint],
    start: &[f64],
    angles: &[f64],
) -> f64 {
    distance / reach
        + joints
            .iter()
            .zip(start)
            .zip(angles)
            .map(|((j, &a0), &a)| joint_penalty(j, a0, a))
            .sum::<f64>()
}
