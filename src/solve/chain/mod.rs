//! The gradient's chain path (a serial chain whose only target is at its end) and what it
//! shares: the stand-in for a far target, the reachable annulus, the straight chain's fold and
//! forward kinematics with the fast `sin_cos`.

pub(super) mod gradient;

use glam::DVec2;

use super::{FAR, SolveReport, iterations, stand_in};
use crate::model::{Chain, Joint};

pub(super) use super::{GradientMode, LimitMode, SolveParams, objective, trig};

/// One chain method's solve: from the chain's current pose, the result written back (the
/// caller, [`crate::Solver::solve`], has checked the target and the parameters).
pub(crate) trait ChainMethod {
    fn solve(&mut self, chain: &mut Chain, target: DVec2, params: &SolveParams) -> SolveReport;
}

/// `target`, or for a target more than [`FAR`] reaches from the base, its stand-in.
pub(super) fn proxy_target(chain: &Chain, target: DVec2) -> DVec2 {
    stand_in(chain.base(), FAR * chain.reach(), target)
}

/// The distances from the base that the effector of a chain with these joints can reach:
/// `(inner, outer)`, the outer the reach, the inner the longest segment minus the rest (0 when
/// that is negative).
pub(crate) fn annulus(lengths: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut reach, mut longest) = (0.0f64, 0.0f64);
    for l in lengths {
        reach += l;
        longest = longest.max(l);
    }
    ((2.0 * longest - reach).max(0.0), reach)
}

/// The point nearest `target` that the effector can reach from `base` with the reachable
/// distances `(inner, outer)` of [`annulus`]: the target itself inside the annulus, else the
/// point on the ray from the base toward it at the nearer radius. The linear models of the
/// gradient and DLS solvers aim here, so an unreachable target asks for a sensible step.
pub(crate) fn nearest_reachable(base: DVec2, (inner, outer): (f64, f64), target: DVec2) -> DVec2 {
    let to_t = target - base;
    let dist = to_t.length();
    if dist > outer {
        base + to_t * (outer / dist)
    } else if dist < inner && dist > 0.0 {
        base + to_t * (inner / dist)
    } else {
        target
    }
}

/// The fold of [`super::skeleton::unstick::fold_bend`] over a whole chain.
pub(crate) fn fold_bend(joints: &[Joint], out: &mut Vec<f64>) {
    super::skeleton::unstick::fold_bend(joints.iter().map(|j| j.length), out);
}

/// Forward kinematics of `angles` over `joints` from `base` into `pos` (`n + 1` points), with
/// the solvers' fast `sin_cos`: the absolute angles first, then their sines and cosines in a
/// loop without branches (which the compiler vectorises), then the positions; the same bits as
/// the model's `walk` with [`trig::sin_cos`].
#[inline]
pub(crate) fn forward(base: DVec2, joints: &[Joint], angles: &[f64], pos: &mut Vec<DVec2>) {
    pos.clear();
    pos.push(base);
    let mut acc = 0.0f64;
    pos.extend(angles.iter().map(|&a| {
        acc += a;
        DVec2::new(acc, 0.0)
    }));
    let dirs = &mut pos[1..];
    if dirs.iter().all(|d| trig::fast(d.x)) {
        for d in dirs.iter_mut() {
            let (s, c) = trig::kernel(d.x);
            *d = DVec2::new(c, s);
        }
    } else {
        for d in dirs.iter_mut() {
            let (s, c) = trig::sin_cos(d.x);
            *d = DVec2::new(c, s);
        }
    }
    let mut p = base;
    for (d, j) in dirs.iter_mut().zip(joints) {
        p += j.length * *d;
        *d = p;
    }
}
