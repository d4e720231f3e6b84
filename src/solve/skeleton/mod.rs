//! The solvers on every body: every effector with a target at once, as one weighted
//! least-squares problem, `minimise sum_k w_k |e_k - t_k|^2` (plus, for the gradient method,
//! the limit and stiffness penalties of `err`). Each works in the skeleton's canonical order
//! (see [`crate::Skeleton`]), so the result never depends on the order bones or targets were
//! given in.
//!
//! - **gradient** (Hugo Elias's method): `err = sqrt(sum w d^2 / sum w) / R + penalties`, `R`
//!   the longest base-to-effector path (for one effector exactly the chain's `d / reach`).
//!   Probing bone `i` rotates the effectors of its subtree about its joint; with squared
//!   distances, per-subtree sums of `w`, `w e`, `w t`, `w e.t` and `w e x t` give each probe in
//!   O(1), so one gradient is O(bones). Then the step in the span of the stiffness-scaled
//!   direction (corrected by L-BFGS curvature pairs) and the last steps that a linear model
//!   says lands the effectors on their aims, else a line search along the direction from
//!   `t = 1` (or the linear model's step, when shorter), halving until `err` falls; the fold,
//!   unfold and straightening escapes and the hops out of pits (`escape.rs`, `hop.rs`).
//!   `reference_skeleton_gradient` (the `hooks` feature) is the O(n^2) form, kept to test
//!   against.
//!   CCD sweeps and FABRIK passes are Anderson-accelerated (see [`Anderson`]).
//! - **CCD**: bones from the leaves up; at each joint the rotation that best brings the
//!   weighted effectors of its subtree toward their targets, one `atan2` of weighted sums.
//! - **FABRIK**: Aristidou and Lasenby's multiple-end-effector form: a forward pass from every
//!   effector inward, a sub-base placed at the weighted centroid of the positions its branches
//!   (and an effector on that bone's own tip, if any) propose, then the backward pass from the
//!   base, turned into relative angles with limits and stiffness as for chains. The centroid is
//!   not the least-squares compromise when targets conflict, so a pass (capped at 0.5 rad per
//!   joint) that does not lower `sum w d^2` is tried part of the way, and failing that replaced
//!   by a CCD sweep: the solve then settles where the others do.
//! - **DLS**: the stacked Jacobian (two rows per effector with a target, scaled by `sqrt w`),
//!   `dq = W^-1 J^T (J W^-1 J^T + l^2 I)^-1 e`, adaptive damping (halved on success, x4 on
//!   failure), and a joint at a limit that the step pushes further out dropped from the step.
//!   One target aims at the nearest point its path can reach and, within that reach, steps
//!   with the second-order correction (see `dls.rs`).
//!
//! Every solver accepts an iteration only if it lowers its objective, and stops when the gain
//! is below a nanometre's worth of pixels, so with targets held still the pose stays still.
//! Each method is this one code for every body: a chain is the skeleton with one branch.

#![allow(clippy::needless_range_loop)] // index arithmetic over parallel per-bone arrays

mod anderson;
mod ccd;
mod cholesky;
mod contact;
mod dls;
mod escape;
mod explain;
mod fabrik;
mod fence;
mod genetic;
mod state_clone;
/// The seeded random numbers of the genetic algorithm and the gradient's hops (and tests').
pub(crate) use genetic::SplitMix64;
mod goal;
mod gradient;
mod hop;
mod jacobian;
mod pole;
mod reach;
#[cfg(feature = "hooks")]
mod reference;
mod report;
mod rest;
mod restart;
mod slide;
mod subspace;
mod transpose;
pub(super) mod unstick;

use anderson::{Anderson, dot};
use cholesky::cholesky_solve;
#[cfg(feature = "bench")]
pub(crate) use fence::motion_is_free;
use goal::Active;
use gradient::settled;
pub(crate) use reach::soft_target;
#[cfg(feature = "hooks")]
pub use reference::{objective_of, reference_skeleton_gradient, skeleton_objective};

use glam::DVec2;

use super::iterations::GradientMove;
use super::iterations::{Detail, Recorder};
use super::objective::err;
use super::trig::directions;
use super::{
    GradientMode, LimitMode, SETTLE_PX, SolveParams, SolveReport, SolverKind, clamp_joint, sin_cos,
    wrap,
};
use crate::error::Error;
use crate::model::Joint;
use crate::model::{Kinematics, Skeleton};

/// Largest turn of one joint in one step of the gradient and DLS solvers, radians.
const MAX_TURN: f64 = 0.5;
/// Halvings of the gradient's step before its line search gives up.
const MAX_HALVINGS: usize = 40;
/// A gradient whose every component is below this (a change of `err`, in reaches, per probe)
/// counts as zero: the gradient method tries its fold.
const ZERO_GRADIENT: f64 = 1e-13;

/// The distances from the base that the end of a path with these bones' lengths can reach:
/// `(inner, outer)`, the outer the path's length, the inner the longest bone minus the rest
/// (0 when that is negative).
fn annulus(lengths: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut reach, mut longest) = (0.0f64, 0.0f64);
    for l in lengths {
        reach += l;
        longest = longest.max(l);
    }
    ((2.0 * longest - reach).max(0.0), reach)
}

/// The point nearest `target` that a path's end can reach from `base` with the reachable
/// distances `(inner, outer)` of [`annulus`]: the target itself inside the annulus, else the
/// point on the ray from the base toward it at the nearer radius.
fn nearest_reachable(base: DVec2, (inner, outer): (f64, f64), target: DVec2) -> DVec2 {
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

/// What every method keeps through a solve of any body, all its targets at once: the pose,
/// its positions, the targets, and each method's scratch buffers (the inside of
/// [`crate::Solver`]).
#[derive(Debug, Default)]
pub(crate) struct SolveState {
    act: Vec<Active>,
    /// Range of `act` in each bone's subtree.
    range: Vec<(usize, usize)>,
    angles: Vec<f64>,
    start: Vec<f64>,
    trial: Vec<f64>,
    fk: Kinematics,
    trial_fk: Kinematics,
    grad: Vec<f64>,
    /// The RMS distance at the pose of `grad`, px (the curvature pairs' scale).
    gscale: f64,
    /// Scratch: each targeted effector's velocity along a direction (the linear model's).
    vel: Vec<DVec2>,
    /// The gradient method's last accepted steps (its subspace step's span).
    steps: std::collections::VecDeque<Vec<f64>>,
    dir: Vec<f64>,
    /// Per bone: subtree sums for the gradient, and path sums for its linear model.
    sums: Vec<Sums>,
    path_d: Vec<f64>,
    path_p: Vec<DVec2>,
    eff: Vec<DVec2>,
    fwd: Vec<DVec2>,
    jac: Vec<DVec2>,
    /// DLS's per-solve and per-iteration scratch.
    dls: dls::Scratch,
    /// A small linear system and a step (DLS's, the gradient's subspace step, CCD's sweep).
    mat: Vec<f64>,
    rhs: Vec<f64>,
    step: Vec<f64>,
    free: Vec<bool>,
    anderson: Anderson,
    /// The escape from a blind pose (see `unstick.rs`).
    unstick: unstick::Unstick,
    /// Prefix sums of the targets' weights (in `act` order), for any subtree's total in O(1).
    weight_prefix: Vec<f64>,
    /// L-BFGS pairs (step, change of gradient, 1 / their dot product).
    memory: std::collections::VecDeque<(Vec<f64>, Vec<f64>, f64)>,
    alpha: Vec<f64>,
    /// Buffers for the next pair and the next kept step.
    spare_pair: (Vec<f64>, Vec<f64>),
    spare_step: Vec<f64>,
    /// Iterations before the subspace step is tried again, and its failures in a row.
    sub_wait: u8,
    sub_miss: u8,
    /// No gradient iteration of this solve yet.
    fresh: bool,
    /// Several targets, one beyond its path's length (the gradient then takes no subspace
    /// step).
    split: bool,
    /// Some goal is an angle goal.
    angled: bool,
    /// Some bone slides.
    sliding: bool,
    /// Per joint, `1 / (1 + stiffness)`: the gradient method's step scale.
    inv_stiff: Vec<f64>,
    prev_grad: Vec<f64>,
    last_angles: Vec<f64>,
    pending: bool,
    /// Per target (in `act` order), the point the gradient's linear model aims at: the
    /// nearest its path can reach.
    aims: Vec<DVec2>,
    /// How the gradient method's last iteration moved, and its step along the direction.
    how: GradientMove,
    step_scale: Option<f64>,
    /// The gradient method's current `err`, and its count of steps that gained next to nothing.
    obj: f64,
    small: u8,
    total_w: f64,
    reach: f64,
    any_penalty: bool,
    any_limits: bool,
    last_step: f64,
    /// The iterations of the last solve, when recording, and the pose, positions and sweep
    /// they are built from.
    pub(crate) rec: Recorder,
    rec_fk: Kinematics,
    rec_angles: Vec<f64>,
    /// The pose at the start of the current iteration.
    last_pose: Vec<f64>,
    sweep_angles: Vec<f64>,
    /// The largest distance after every iteration of the last solve, when tracing.
    pub(crate) trace: Option<Vec<f64>>,
    /// The Jacobian methods' stacked Jacobian and its SVD; the genetic algorithm's state.
    jm: Vec<f64>,
    svd: super::svd::Svd,
    /// The pseudo-inverse's or SDLS's step per singular value used (`n` each, largest first),
    /// and how many (the transpose: 1, its step).
    parts: Vec<f64>,
    parts_used: usize,
    ga: genetic::Population,
    /// The Jacobian transpose's last direction before and after its conjugation (with angle
    /// goals).
    cg: (Vec<f64>, Vec<f64>),
    /// Per effector, the stretch factor its path asked for in this solve (empty: stretch off).
    stretched: Vec<Option<f64>>,
    /// Among obstacles: what keeps every pose free (see `fence.rs`).
    fence: fence::Fence,
    /// The report's pose and positions.
    rep_angles: Vec<f64>,
    rep_fk: Kinematics,
    /// No restart starts after this instant (see `restart.rs`); `None`: no deadline.
    pub(crate) deadline: Option<std::time::Instant>,
    /// The restarts the last solve used.
    restarts_used: usize,
}

#[derive(Debug, Clone, Copy, Default)]
struct Sums {
    w: f64,
    we: DVec2,
    wt: DVec2,
    wet: f64,
    wext: f64,
    /// The angle goals' `sum w u.v` and `sum w u x v` (about no pivot: see [`Active`]), and
    /// their weight.
    auv: f64,
    auxv: f64,
    aw: f64,
}

impl Sums {
    fn add(&mut self, o: &Sums) {
        self.w += o.w;
        self.we += o.we;
        self.wt += o.wt;
        self.wet += o.wet;
        self.wext += o.wext;
        self.auv += o.auv;
        self.auxv += o.auxv;
        self.aw += o.aw;
    }
}

impl SolveState {
    /// Checks `targets` (one per effector in [`Skeleton::effectors`] order, `None`: free) and
    /// loads those given, sorted by bone, a target beyond `FAR` reaches replaced by a stand-in
    /// on the ray from the base. An error changes nothing that a solve reads.
    #[cfg(test)]
    pub(crate) fn load(&mut self, sk: &Skeleton, targets: &[Option<DVec2>]) -> Result<(), Error> {
        self.load_goals(sk, targets, &[], &SolveParams::default())
    }

    /// [`SolveState::load`] with angle goals: `angles` empty (none) or one per effector, the
    /// absolute direction of its bone in radians (`None`: none), each weighed by
    /// `params.angle_weight` px per radian (`None`: the effector bone's length) times the
    /// effector's weight. An angle goal needs its effector's point target. With
    /// `params.softness`, each target is eased toward the base ([`soft_target`]).
    pub(crate) fn load_goals(
        &mut self,
        sk: &Skeleton,
        targets: &[Option<DVec2>],
        angles: &[Option<f64>],
        params: &SolveParams,
    ) -> Result<(), Error> {
        let angle_weight = params.angle_weight;
        let effs = sk.effectors();
        if targets.len() != effs.len() {
            return Err(Error::CountMismatch {
                what: "targets (one per effector, None for a free one)".into(),
                expected: effs.len(),
                got: targets.len(),
            });
        }
        if !angles.is_empty() {
            if angles.len() != effs.len() {
                return Err(Error::CountMismatch {
                    what: "angle goals (one per effector, None for none)".into(),
                    expected: effs.len(),
                    got: angles.len(),
                });
            }
            for ((a, t), e) in angles.iter().zip(targets).zip(effs) {
                if let Some(a) = *a {
                    if !a.is_finite() {
                        return Err(Error::BadParam {
                            name: "target angle",
                            value: a,
                            reason: format!("the angle goal of {} must be finite", e.name),
                        });
                    }
                    if t.is_none() {
                        return Err(Error::BadParam {
                            name: "target angle",
                            value: a.to_degrees(),
                            reason: format!(
                                "{} has an angle goal but no target point: an angle needs its x,y",
                                e.name
                            ),
                        });
                    }
                }
            }
        }
        for (t, e) in targets.iter().zip(effs) {
            // The effector's name is formatted only for a target in error.
            let bad = |t: &DVec2| crate::model::check_point("", *t).is_err();
            if let Some(t) = t.filter(bad) {
                crate::model::check_point(&format!("target of {}", e.name), t)?;
            }
        }
        // Among obstacles the start pose must be free: the fence keeps it so, never makes it.
        if sk.has_world() {
            sk.check_free(params.clearance)?;
        }
        let far = super::FAR * sk.reach().max(1.0);
        self.act.clear();
        for (i, (t, e)) in targets.iter().zip(effs).enumerate() {
            if let Some(t) = *t {
                // A stretched path meets its target: no softness eases it.
                let stretched = self
                    .stretched
                    .get(i)
                    .copied()
                    .flatten()
                    .is_some_and(|f| f > 1.0);
                let t = if params.softness > 0.0 && !stretched {
                    soft_target(sk.base(), sk.longest_path(e.bone), params.softness, t)
                } else {
                    t
                };
                let target = super::stand_in(sk.base(), far, t);
                self.act.push(Active {
                    bone: e.bone,
                    weight: e.weight,
                    target,
                    eff: i,
                    angle: false,
                    theta: 0.0,
                });
                if let Some(&Some(theta)) = angles.get(i) {
                    let w = angle_weight.unwrap_or(sk.joints()[e.bone].length);
                    let (s, c) = theta.sin_cos();
                    self.act.push(Active {
                        bone: e.bone,
                        weight: e.weight * w * w,
                        target: DVec2::new(c, s),
                        eff: i,
                        angle: true,
                        theta,
                    });
                }
            }
        }
        // Stable (ties by index): an effector's point goal stays before its angle goal.
        let bones: Vec<f64> = self.act.iter().map(|a| a.bone as f64).collect();
        let mut order: Vec<usize> = (0..bones.len()).collect();
        super::rank_by(&mut order, &bones);
        self.act = order.iter().map(|&k| self.act[k]).collect();
        self.angled = self.act.iter().any(|a| a.angle);
        self.rec.iterations.clear();
        self.restarts_used = 0;
        Ok(())
    }

    /// Whether any target was loaded.
    pub(crate) fn any(&self) -> bool {
        !self.act.is_empty()
    }

    /// Solves the loaded targets (at least one) with `kind` from the skeleton's pose and
    /// writes the pose back (see [`Skeleton::write_solved`]). The iterations.
    pub(crate) fn run(
        &mut self,
        kind: SolverKind,
        sk: &mut Skeleton,
        params: &SolveParams,
    ) -> usize {
        self.begin(sk);
        self.fence.begin(sk, params);
        let iterations = self.run_sliding(kind, sk, params);
        let iterations = self.restart(kind, sk, params, iterations);
        // Poles, once for every method, after a solve that moved (its last record amended).
        if iterations > 0 && self.apply_poles(sk) && self.rec.on {
            let s2 = self.sq_sum(&self.fk);
            let err = self.err_of(s2, sk.joints(), &self.angles);
            let px = self.worst(&self.fk.tip);
            self.rec.amend_last(sk.joints(), &self.angles, err, px);
        }
        // The rest pose, once for every method, after a solve that moved (its last record
        // amended).
        if iterations > 0 && params.rest_weight > 0.0 && self.apply_rest(sk, params) && self.rec.on
        {
            let s2 = self.sq_sum(&self.fk);
            let err = self.err_of(s2, sk.joints(), &self.angles);
            let px = self.worst(&self.fk.tip);
            self.rec.amend_last(sk.joints(), &self.angles, err, px);
        }
        // A solve of no iteration leaves the pose as it was (writing it again could move a
        // reduced angle by a unit in the last place).
        if iterations > 0 && self.angles.iter().all(|a| a.is_finite()) {
            sk.write_solved(&self.angles);
            super::keep_last_step(sk, &self.last_pose);
        }
        iterations
    }

    /// One run of `kind` from the current pose (the iterations).
    fn method(&mut self, kind: SolverKind, sk: &Skeleton, params: &SolveParams) -> usize {
        match kind {
            SolverKind::Gradient => self.gradient(sk, params),
            SolverKind::Ccd => self.ccd_solve(sk, params),
            SolverKind::Fabrik => self.fabrik(sk, params),
            SolverKind::Dls => self.dls(sk, params),
            SolverKind::JacobianTranspose | SolverKind::PseudoInverse | SolverKind::Sdls => {
                self.jacobian(sk, params, kind)
            }
            SolverKind::Genetic => self.genetic(sk, params),
        }
    }

    fn begin(&mut self, sk: &Skeleton) {
        self.angles.clear();
        self.angles.extend(sk.joints().iter().map(|j| j.angle));
        self.start.clear();
        self.start.extend_from_slice(&self.angles);
        self.rec.begin(&self.angles);
        self.rec.lengths.clear();
        self.sliding = sk.slides();
        if self.sliding && self.rec.on {
            self.rec.lengths = sk.lengths();
        }
        if let Some(t) = &mut self.trace {
            t.clear();
        }
        self.begin_run(sk);
    }

    /// What each run of a method starts from: the positions of the current pose at the
    /// body's lengths, the goals' ranges and weights, and fresh accelerators.
    fn begin_run(&mut self, sk: &Skeleton) {
        let n = sk.len();
        self.fk.run(sk, &self.angles, directions);
        // The range of `act` (sorted by bone) inside each subtree [c, end[c]).
        let ends = sk.subtree_ends();
        self.range.clear();
        for c in 0..n {
            let lo = self.act.partition_point(|a| a.bone < c);
            let hi = self.act.partition_point(|a| a.bone < ends[c]);
            self.range.push((lo, hi));
        }
        // The weights of the point goals (an angle goal's adds to the sum of squares only).
        let point_w = |a: &Active| if a.angle { 0.0 } else { a.weight };
        self.total_w = self.act.iter().map(point_w).sum();
        self.weight_prefix.clear();
        self.weight_prefix.push(0.0);
        let mut acc = 0.0;
        for a in &self.act {
            acc += point_w(a);
            self.weight_prefix.push(acc);
        }
        self.reach = sk.reach();
        self.any_limits = sk.joints().iter().any(|j| j.limits.is_some());
        self.any_penalty = self.any_limits || sk.joints().iter().any(|j| j.stiffness > 0.0);
        self.last_step = 1.0;
        self.sub_wait = 0;
        self.sub_miss = 0;
        self.anderson.reset();
        self.unstick.reset();
        self.memory.clear();
        self.steps.clear();
        self.pending = false;
        self.cg.0.clear();
    }

    /// Keeps the largest distance of the current pose as the one after another iteration
    /// (when tracing).
    fn push_trace(&mut self) {
        if self.trace.is_some() {
            let worst = self.worst(&self.fk.tip);
            if let Some(t) = &mut self.trace {
                t.push(worst);
            }
        }
    }

    /// `sum w d^2` of a pose: its tips' distances, and its angle goals' chords times their
    /// weights (see [`Active`]).
    #[inline]
    fn sq_sum(&self, fk: &Kinematics) -> f64 {
        if !self.angled {
            let tip = &fk.tip;
            return self
                .act
                .iter()
                .map(|a| a.weight * (tip[a.bone] - a.target).length_squared())
                .sum();
        }
        self.act
            .iter()
            .map(|a| a.weight * (a.at(fk) - a.target).length_squared())
            .sum()
    }

    /// Largest distance of an effector with a target.
    #[inline]
    fn worst(&self, tip: &[DVec2]) -> f64 {
        let far = |a: &Active| (tip[a.bone] - a.target).length();
        if !self.angled {
            return self.act.iter().map(far).fold(0.0, f64::max);
        }
        let points = self.act.iter().filter(|a| !a.angle);
        points.map(far).fold(0.0, f64::max)
    }

    /// Largest wrapped difference of an angle goal, radians (0 without any).
    fn worst_angle(&self, fk: &Kinematics) -> f64 {
        if !self.angled {
            return 0.0;
        }
        self.act
            .iter()
            .filter(|a| a.angle)
            .map(|a| wrap(fk.abs[a.bone] - a.theta).abs())
            .fold(0.0, f64::max)
    }

    /// Some goal of the pose is not met: a tip farther than the tolerance, or a bone's
    /// direction farther than the angle tolerance.
    #[inline(always)]
    fn unmet(&self, fk: &Kinematics, params: &SolveParams) -> bool {
        let far = self.worst(&fk.tip) > params.tolerance;
        far || (self.angled && self.worst_angle(fk) > params.angle_tolerance)
    }

    fn err_of(&self, s2: f64, joints: &[Joint], angles: &[f64]) -> f64 {
        let d = (s2.max(0.0) / self.total_w).sqrt();
        if self.any_penalty {
            err(d, self.reach, joints, &self.start, angles)
        } else {
            d / self.reach
        }
    }
}
