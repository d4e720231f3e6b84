//! The chain solvers' fast paths (a serial chain whose only target is at its end): the
//! brief's gradient method, CCD, FABRIK and DLS, one file each, and what they share: the
//! stand-in for a far target, the reachable annulus, the fold that unsticks a straight chain,
//! forward kinematics with the fast `sin_cos`, and the run every position-based solver keeps.

pub(super) mod dls;
pub(super) mod gradient;

use glam::DVec2;

use super::{FAR, SolveReport, distance, iterations, objective_of, stand_in};
use crate::model::{Chain, Joint};

pub(super) use super::{
    GradientMode, LimitMode, SETTLE_PX, SolveParams, clamp_joint, objective, trig,
};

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
pub(crate) fn annulus(joints: &[Joint]) -> (f64, f64) {
    let (mut reach, mut longest) = (0.0f64, 0.0f64);
    for j in joints {
        reach += j.length;
        longest = longest.max(j.length);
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

/// The first step of a straight chain toward a target off its end. Its Jacobian has no column
/// along its own line, so a linear model cannot see how far the effector must come back along
/// it: the fold of [`fold_bend`] whose amplitude `a` brings the effector of an evenly folded
/// chain, `reach cos a` along the line, level with `aim` there, bent toward the aim's side,
/// leaves the rest to the solver. Into `out` (the folded pose, within limits); false unless the
/// chain is straight (every relative angle after the first within 1e-12 rad of 0) and the aim
/// is nearer than the reach along the line.
pub(crate) fn straight_fold(
    joints: &[Joint],
    angles: &[f64],
    base: DVec2,
    aim: DVec2,
    bend: &mut Vec<f64>,
    out: &mut Vec<f64>,
) -> bool {
    if joints.len() < 2 || angles[1..].iter().any(|a| a.abs() > 1e-12) {
        return false;
    }
    let reach: f64 = joints.iter().map(|j| j.length).sum();
    let (s, c) = angles[0].sin_cos();
    let rel = aim - base;
    let along = rel.dot(DVec2::new(c, s)) / reach;
    if along.is_nan() || along >= 1.0 - 1e-9 {
        return false;
    }
    let side = if rel.dot(DVec2::new(-s, c)) < 0.0 {
        -1.0
    } else {
        1.0
    };
    let a = side * along.max(-1.0).acos();
    fold_bend(joints, bend);
    out.clear();
    out.extend(
        joints
            .iter()
            .zip(angles)
            .zip(bend.iter())
            .map(|((j, &q), &b)| clamp_joint(j, q + a * b)),
    );
    true
}

/// The escape from a stuck straight pose shared by CCD, FABRIK and DLS: when an iteration makes
/// no progress short of the target, the chain is folded a little (once per solve) and the solver
/// goes on; if the solve ends farther from the target than before the fold, the pose before the
/// fold is put back, so a straight chain pointing at an unreachable target stays still.
#[derive(Debug, Clone, Default)]
pub(crate) struct Unstick {
    saved: Vec<f64>,
    saved_dist: f64,
    used: bool,
    bend: Vec<f64>,
}

impl Unstick {
    pub(crate) fn reset(&mut self) {
        self.used = false;
    }

    /// Folds `angles` (amplitude 0.05 rad, within limits) and remembers the pose; false if the
    /// fold was already used in this solve.
    pub(crate) fn kick(&mut self, joints: &[Joint], angles: &mut [f64], dist: f64) -> bool {
        if self.used {
            return false;
        }
        self.used = true;
        self.saved.clear();
        self.saved.extend_from_slice(angles);
        self.saved_dist = dist;
        fold_bend(joints, &mut self.bend);
        for ((a, b), j) in angles.iter_mut().zip(&self.bend).zip(joints) {
            *a = clamp_joint(j, *a + 0.05 * b);
        }
        true
    }

    /// At the end of a solve: the pose before the fold if the fold made things worse.
    pub(crate) fn restore_if_worse(&self, angles: &mut [f64], dist: f64) -> bool {
        if self.used && dist > self.saved_dist {
            angles.copy_from_slice(&self.saved);
            true
        } else {
            false
        }
    }
}

/// `angles` re-expressed as one step from `prev`: `clamp(prev + (angles - prev))` per joint.
/// The same pose but, in rare cases, for the last bits; after it the iteration trace's step
/// replays the pose exactly.
pub(crate) fn rebase(joints: &[Joint], prev: &[f64], angles: &mut [f64]) {
    for ((a, &p), j) in angles.iter_mut().zip(prev).zip(joints) {
        *a = clamp_joint(j, p + (*a - p));
    }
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

/// What every position-based solver (CCD, FABRIK, DLS) keeps from one solve to the next and
/// does at both ends of a solve, written once: the pose being moved, the joint positions, the
/// fold that unsticks a straight chain, and the per-iteration trace.
#[derive(Debug, Clone, Default)]
pub(crate) struct Run {
    /// The pose being moved, radians.
    pub(crate) angles: Vec<f64>,
    /// Its joint positions (`n + 1`, the last the effector).
    pub(crate) pos: Vec<DVec2>,
    /// The fold, at most once per solve.
    pub(crate) unstick: Unstick,
    /// Distance after every iteration of the last solve, when tracing.
    pub(crate) trace: Option<Vec<f64>>,
    /// The iterations of the last solve, when recording.
    pub(crate) rec: iterations::Recorder,
    /// The joint positions at the start of the current iteration, when recording.
    pub(crate) rec_pos: Vec<DVec2>,
    /// The pose at the start of the current iteration.
    pub(crate) prev: Vec<f64>,
    /// Iterations taken in this solve.
    pub(crate) iterations: usize,
}

impl Run {
    /// The start of a solve: the chain's pose and positions loaded, the fold unused, the
    /// trace emptied. The distance from the effector to the target.
    pub(crate) fn begin(&mut self, chain: &Chain, target: DVec2) -> f64 {
        chain.angles_into(&mut self.angles);
        forward(chain.base(), chain.joints(), &self.angles, &mut self.pos);
        self.unstick.reset();
        if let Some(t) = &mut self.trace {
            t.clear();
        }
        self.rec.begin(&self.angles);
        self.iterations = 0;
        // As the solvers' trials measure (the points are within the stand-in's distance of
        // the base, so the square cannot overflow).
        self.pos[chain.len()].distance(target)
    }

    /// Whether the solve goes on at distance `dist`: short of the tolerance and of the
    /// iteration limit. If so, the next iteration starts (counted, its pose kept, see
    /// [`Run::mark`]).
    #[inline]
    pub(crate) fn next(&mut self, dist: f64, params: &SolveParams) -> bool {
        if dist > params.tolerance && self.iterations < params.max_iterations {
            self.iterations += 1;
            self.mark();
            true
        } else {
            false
        }
    }

    /// Records the iteration that led to the current pose, if its `detail` was built (when
    /// recording).
    pub(crate) fn log_detail(
        &mut self,
        chain: &Chain,
        target: DVec2,
        detail: Option<iterations::Detail>,
    ) {
        if let Some(d) = detail {
            self.log(chain, target, d);
        }
    }

    /// The start of an iteration: keeps its pose (and, when recording, its joint positions).
    #[inline]
    pub(crate) fn mark(&mut self) {
        self.prev.clone_from(&self.angles);
        if self.rec.on {
            self.rec_pos.clone_from(&self.pos);
        }
    }

    /// Folds a stuck chain (see [`Unstick::kick`]) at the end of an iteration whose own step
    /// came first, and re-expresses the pose as one step from the iteration's start
    /// (`clamp(prev + (angles - prev))`, the same pose but for the last bits in rare cases), so
    /// that the iteration trace's single step per iteration replays it exactly. Updates the
    /// positions; false if the fold was already used.
    pub(crate) fn kick(&mut self, chain: &Chain, dist: f64) -> bool {
        let joints = chain.joints();
        if !self.unstick.kick(joints, &mut self.angles, dist) {
            return false;
        }
        rebase(joints, &self.prev, &mut self.angles);
        forward(chain.base(), joints, &self.angles, &mut self.pos);
        true
    }

    /// Records the iteration that led to the current pose (call only when recording), with
    /// `err` measured from the start of the solve.
    pub(crate) fn log(&mut self, chain: &Chain, target: DVec2, detail: iterations::Detail) {
        let err = objective_of(chain, &self.angles, &self.rec.start, target);
        let px = distance(self.pos[chain.len()], target);
        self.rec
            .push(chain.joints(), true, &self.angles, err, px, detail);
    }

    /// Keeps `dist` as the distance after one more iteration (when tracing).
    pub(crate) fn record(&mut self, dist: f64) {
        if let Some(t) = &mut self.trace {
            t.push(dist);
        }
    }

    /// The end of a solve: undo a fold that did not pay, write the angles back and report. The
    /// error is measured on the positions the solver keeps (the forward kinematics of its
    /// angles, before they are wrapped into one turn): the model's effector of the written
    /// pose is the same point but for the last bits, and walking the chain again would cost
    /// a short solve a tenth of its time (and the distance is the trials' own, without
    /// `hypot`: the points are near).
    pub(crate) fn finish(
        &mut self,
        chain: &mut Chain,
        dist: f64,
        target: DVec2,
        tolerance: f64,
    ) -> SolveReport {
        let iterations = self.iterations;
        if self.unstick.restore_if_worse(&mut self.angles, dist) {
            // As one step from the last iteration's start, as for the fold.
            rebase(chain.joints(), &self.prev, &mut self.angles);
            forward(chain.base(), chain.joints(), &self.angles, &mut self.pos);
            if self.rec.on {
                let err = objective_of(chain, &self.angles, &self.rec.start, target);
                let px = distance(self.pos[chain.len()], target);
                self.rec.amend_last(chain.joints(), &self.angles, err, px);
            }
        }
        chain.write_angles(&self.angles);
        let error = self.pos[chain.len()].distance(target);
        SolveReport {
            iterations,
            error,
            converged: error <= tolerance,
            errors: Default::default(),
        }
    }
}
