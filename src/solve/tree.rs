//! The four solvers on skeletons: every effector with a target at once, as one weighted
//! least-squares problem, `minimise sum_k w_k |e_k - t_k|^2` (plus, for the gradient method,
//! the limit and stiffness penalties of `err`). Each works in the skeleton's canonical order
//! (see [`crate::skeleton`]), so the result never depends on the order bones or targets were
//! given in.
//!
//! - **gradient** (the brief's method): `err = sqrt(sum w d^2 / sum w) / R + penalties`, `R`
//!   the longest base-to-effector path (for one effector exactly the chain's `d / reach`).
//!   Probing bone `i` rotates the effectors of its subtree about its joint; with squared
//!   distances, per-subtree sums of `w`, `w e`, `w t`, `w e.t` and `w e x t` give each probe in
//!   O(1), so one gradient is O(bones). Then a line search along the stiffness-scaled
//!   gradient corrected by L-BFGS curvature pairs, from `t = 1` (or the step a linear model
//!   says lands on the targets, when shorter), halving until `err` falls.
//!   [`reference_tree_gradient`] is the O(n^2) form, kept to test against.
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
//!   `dq = W^-1 J^T (J W^-1 J^T + l^2 I)^-1 e`, adaptive damping (from a tenth of the reach,
//!   halved on success, x4 on failure), and a joint at a limit that
//!   the step pushes further out dropped from the step, as for chains.
//!
//! Every solver accepts an iteration only if it lowers its objective, and stops when the gain
//! is below a nanometre's worth of pixels, so with targets held still the pose stays still.
//! A skeleton that is one serial chain with its only effector at the end is solved by the chain
//! solvers themselves: the special case gives today's results bit for bit.

#![allow(clippy::needless_range_loop)] // index arithmetic over parallel per-bone arrays

mod explain;

use glam::DVec2;

use super::iterations::{Detail, Iteration, Recorder};
use super::objective::joint_penalty;
use super::{LimitMode, SETTLE_PX, SolveParams, Solver, SolverKind, clamp_joint, sin_cos, wrap};
use crate::error::Error;
use crate::model::{Chain, Joint};
use crate::model::{Fk, Skeleton};

/// Largest turn of one joint in one step of the gradient and DLS solvers, radians.
const MAX_TURN: f64 = 0.5;
/// Halvings of the gradient's step before its line search gives up.
const MAX_HALVINGS: usize = 40;
/// How far beyond the reach a target may lie before it is replaced by a stand-in on the ray
/// from the base (as for chains).
const FAR: f64 = 1e6;

/// What one skeleton solve did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SkeletonReport {
    /// Iterations taken.
    pub iterations: usize,
    /// Per effector (in [`Skeleton::effectors`] order): its distance to its target, pixels, or
    /// `None` for a free effector.
    pub errors: Vec<Option<f64>>,
    /// The largest error of an effector with a target (0 with no target).
    pub error: f64,
    /// Every effector with a target is within the tolerance.
    pub converged: bool,
}

/// One effector with a target, as the solvers see it.
#[derive(Debug, Clone, Copy)]
struct Active {
    /// Its bone (canonical); the list is sorted by bone, so a subtree's effectors are a range.
    bone: usize,
    weight: f64,
    target: DVec2,
    /// Its index in [`Skeleton::effectors`].
    eff: usize,
}

/// A solver for skeletons, holding its scratch buffers (reuse it across solves).
#[derive(Debug, Clone, Default)]
pub struct SkeletonSolver {
    kind: SolverKind,
    chain_solver: Solver,
    act: Vec<Active>,
    /// Range of `act` in each bone's subtree.
    range: Vec<(usize, usize)>,
    angles: Vec<f64>,
    start: Vec<f64>,
    trial: Vec<f64>,
    fk: Fk,
    trial_fk: Fk,
    grad: Vec<f64>,
    dir: Vec<f64>,
    /// Per bone: subtree sums for the gradient, and path sums for its linear model.
    sums: Vec<Sums>,
    path_d: Vec<f64>,
    path_p: Vec<DVec2>,
    eff: Vec<DVec2>,
    fwd: Vec<DVec2>,
    jac: Vec<DVec2>,
    mat: Vec<f64>,
    rhs: Vec<f64>,
    step: Vec<f64>,
    free: Vec<bool>,
    anderson: Anderson,
    /// Prefix sums of the targets' weights (in `act` order), for any subtree's total in O(1).
    weight_prefix: Vec<f64>,
    /// L-BFGS pairs (step, change of gradient, 1 / their dot product).
    memory: std::collections::VecDeque<(Vec<f64>, Vec<f64>, f64)>,
    alpha: Vec<f64>,
    prev_angles: Vec<f64>,
    prev_grad: Vec<f64>,
    last_angles: Vec<f64>,
    pending: bool,
    /// The gradient method's current `err`, and its count of steps that gained next to nothing.
    obj: f64,
    small: u8,
    total_w: f64,
    reach: f64,
    any_penalty: bool,
    last_step: f64,
    /// The iterations of the last solve, when recording, and the pose, positions and sweep
    /// they are built from.
    rec: Recorder,
    rec_fk: Fk,
    rec_angles: Vec<f64>,
    sweep_angles: Vec<f64>,
    /// The last solve went to the chain solver (whose recording then holds its iterations).
    delegated: bool,
}

#[derive(Debug, Clone, Copy, Default)]
struct Sums {
    w: f64,
    we: DVec2,
    wt: DVec2,
    wet: f64,
    wext: f64,
    wd2: f64,
}

impl SkeletonSolver {
    /// A solver of the given kind.
    pub fn new(kind: SolverKind) -> Self {
        Self {
            kind,
            chain_solver: Solver::new(kind),
            ..Self::default()
        }
    }

    /// Which solver this is.
    pub fn kind(&self) -> SolverKind {
        self.kind
    }

    /// Records every iteration of each solve (see [`crate::iterations`]; poses in canonical
    /// order): off by default, and free when off.
    pub fn set_recording(&mut self, on: bool) {
        self.rec.on = on;
        self.chain_solver.set_recording(on);
        if !on {
            self.rec.iterations.clear();
        }
    }

    /// Whether iterations are recorded.
    pub fn recording(&self) -> bool {
        self.rec.on
    }

    /// The iterations of the last solve, in order (empty unless recording). A skeleton that is
    /// one chain with one target at its end is solved by the chain solvers, and its
    /// iterations are theirs.
    pub fn iterations(&self) -> &[Iteration] {
        if self.delegated {
            self.chain_solver.iterations()
        } else {
            &self.rec.iterations
        }
    }

    /// Moves the skeleton from its current pose toward `targets`, one per effector in
    /// [`Skeleton::effectors`] order (`None`: free). A non-finite target, a list of another
    /// length or invalid parameters are an error and leave the skeleton unchanged.
    pub fn solve(
        &mut self,
        sk: &mut Skeleton,
        targets: &[Option<DVec2>],
        params: &SolveParams,
    ) -> Result<SkeletonReport, Error> {
        params.validate()?;
        let effs = sk.effectors();
        if targets.len() != effs.len() {
            return Err(Error::CountMismatch {
                what: "targets (one per effector, None for a free one)".into(),
                expected: effs.len(),
                got: targets.len(),
            });
        }
        for (t, e) in targets.iter().zip(effs) {
            if let Some(t) = t {
                crate::model::check_point(&format!("target of {}", e.name), *t)?;
            }
        }
        let far = FAR * sk.reach().max(1.0);
        self.act.clear();
        for (i, (t, e)) in targets.iter().zip(effs).enumerate() {
            if let Some(t) = *t {
                let d = t - sk.base();
                let dist = d.x.hypot(d.y);
                let target = if dist > far {
                    sk.base() + d * (far / dist)
                } else {
                    t
                };
                self.act.push(Active {
                    bone: e.bone,
                    weight: e.weight,
                    target,
                    eff: i,
                });
            }
        }
        self.act.sort_by_key(|a| a.bone);
        let mut iterations = 0;
        self.delegated = false;
        self.rec.iterations.clear();
        if !self.act.is_empty() {
            if sk.is_path() && self.act.len() == 1 && self.act[0].bone == sk.len() - 1 {
                self.delegated = true;
                let (iterations, error) = self.solve_as_chain(sk, params)?;
                // The chain solver's own report (its effector, its rounding).
                let mut r = report(sk, targets, iterations, params.tolerance);
                for e in r.errors.iter_mut().flatten() {
                    *e = error;
                }
                r.error = error;
                r.converged = error <= params.tolerance;
                return Ok(r);
            } else {
                self.begin(sk);
                iterations = match self.kind {
                    SolverKind::Gradient => self.gradient(sk, params),
                    SolverKind::Ccd => self.ccd_solve(sk, params),
                    SolverKind::Fabrik => self.fabrik(sk, params),
                    SolverKind::Dls => self.dls(sk, params),
                };
                if self.angles.iter().all(|a| a.is_finite()) {
                    sk.write_settled(&self.angles);
                }
            }
        }
        Ok(report(sk, targets, iterations, params.tolerance))
    }

    fn solve_as_chain(
        &mut self,
        sk: &mut Skeleton,
        params: &SolveParams,
    ) -> Result<(usize, f64), Error> {
        let mut chain = Chain::from_joints(sk.base(), sk.joints().to_vec())?;
        let target = self.act[0].target;
        if self.chain_solver.kind() != self.kind {
            self.chain_solver = Solver::new(self.kind);
        }
        let r = self.chain_solver.solve(&mut chain, target, params)?;
        sk.write_settled(&chain.angles());
        Ok((r.iterations, r.error))
    }

    fn begin(&mut self, sk: &Skeleton) {
        let n = sk.len();
        self.angles.clear();
        self.angles.extend(sk.joints().iter().map(|j| j.angle));
        self.start.clear();
        self.start.extend_from_slice(&self.angles);
        self.fk.run(sk, &self.angles, sin_cos);
        // The range of `act` (sorted by bone) inside each subtree [c, end[c]).
        let ends = sk.subtree_ends();
        self.range.clear();
        for c in 0..n {
            let lo = self.act.partition_point(|a| a.bone < c);
            let hi = self.act.partition_point(|a| a.bone < ends[c]);
            self.range.push((lo, hi));
        }
        self.total_w = self.act.iter().map(|a| a.weight).sum();
        self.weight_prefix.clear();
        self.weight_prefix.push(0.0);
        let mut acc = 0.0;
        for a in &self.act {
            acc += a.weight;
            self.weight_prefix.push(acc);
        }
        self.reach = sk.reach();
        self.any_penalty = sk
            .joints()
            .iter()
            .any(|j| j.limits.is_some() || j.stiffness > 0.0);
        self.last_step = 1.0;
        self.anderson.reset();
        self.memory.clear();
        self.pending = false;
        self.rec.begin(&self.angles);
    }

    /// `sum w d^2` of a pose's tips.
    fn sq_sum(&self, tip: &[DVec2]) -> f64 {
        self.act
            .iter()
            .map(|a| a.weight * (tip[a.bone] - a.target).length_squared())
            .sum()
    }

    /// Largest distance of an effector with a target.
    fn worst(&self, tip: &[DVec2]) -> f64 {
        self.act
            .iter()
            .map(|a| (tip[a.bone] - a.target).length())
            .fold(0.0, f64::max)
    }

    fn err_of(&self, s2: f64, joints: &[Joint], angles: &[f64]) -> f64 {
        let d = (s2.max(0.0) / self.total_w).sqrt() / self.reach;
        if self.any_penalty {
            d + joints
                .iter()
                .zip(&self.start)
                .zip(angles)
                .map(|((j, &a0), &a)| joint_penalty(j, a0, a))
                .sum::<f64>()
        } else {
            d
        }
    }

    // ---------------------------------------------------------------------------------------
    // Gradient.

    /// The O(n) gradient at the current pose into `grad`; its largest magnitude.
    fn compute_gradient(&mut self, sk: &Skeleton, probe: f64) -> f64 {
        let n = sk.len();
        let base = sk.base();
        let parents = sk.parents();
        let joints = sk.joints();
        // Subtree sums, in coordinates about the base (smaller numbers, less cancellation).
        self.sums.clear();
        self.sums.resize(n, Sums::default());
        for a in &self.act {
            let e = self.fk.tip[a.bone] - base;
            let t = a.target - base;
            let s = &mut self.sums[a.bone];
            let w = a.weight;
            s.w += w;
            s.we += w * e;
            s.wt += w * t;
            s.wet += w * e.dot(t);
            s.wext += w * e.perp_dot(t);
            s.wd2 += w * (e - t).length_squared();
        }
        for c in (1..n).rev() {
            if let Some(p) = parents[c] {
                let s = self.sums[c];
                let q = &mut self.sums[p];
                q.w += s.w;
                q.we += s.we;
                q.wt += s.wt;
                q.wet += s.wet;
                q.wext += s.wext;
                q.wd2 += s.wd2;
            }
        }
        let total: f64 = self
            .act
            .iter()
            .map(|a| a.weight * (self.fk.tip[a.bone] - a.target).length_squared())
            .sum();
        let (sn, cs) = probe.sin_cos();
        let scale = 1.0 / (self.total_w.sqrt() * self.reach);
        let mut gmax = 0.0f64;
        self.grad.clear();
        for c in 0..n {
            let s = self.sums[c];
            if s.w == 0.0 {
                // No target below this bone: only the penalties move with it.
                let gi = penalty_diff(&joints[c], self.start[c], self.angles[c], probe);
                self.grad.push(gi);
                gmax = gmax.max(gi.abs());
                continue;
            }
            let p = self.fk.start[c] - base;
            // u = e - p, v = t - p: sum w u.v and sum w u x v from the subtree sums.
            let uv = s.wet - p.dot(s.wt) - p.dot(s.we) + p.length_squared() * s.w;
            let uxv = s.wext - s.we.perp_dot(p) - p.perp_dot(s.wt);
            let common = total + 2.0 * (1.0 - cs) * uv;
            let plus = (common - 2.0 * sn * uxv).max(0.0).sqrt();
            let minus = (common + 2.0 * sn * uxv).max(0.0).sqrt();
            let mut gi = (plus - minus) * scale;
            let j = &joints[c];
            if j.limits.is_some() || j.stiffness > 0.0 {
                gi += penalty_diff(j, self.start[c], self.angles[c], probe);
            }
            if gi.is_nan() {
                gmax = f64::NAN;
            } else if gi.abs() > gmax {
                gmax = gi.abs();
            }
            self.grad.push(gi);
        }
        gmax
    }

    /// `trial = angles - t dir` (projected into hard limits) and its forward kinematics.
    fn set_trial(&mut self, sk: &Skeleton, t: f64, hard: bool) {
        self.trial.clear();
        for ((&a, &d), j) in self.angles.iter().zip(&self.dir).zip(sk.joints()) {
            let x = a - t * d;
            self.trial.push(if hard { clamp_joint(j, x) } else { x });
        }
        self.trial_fk.run(sk, &self.trial, sin_cos);
    }

    fn accept_trial(&mut self) {
        std::mem::swap(&mut self.angles, &mut self.trial);
        std::mem::swap(&mut self.fk, &mut self.trial_fk);
    }

    fn gradient(&mut self, sk: &Skeleton, params: &SolveParams) -> usize {
        self.obj = self.err_of(self.sq_sum(&self.fk.tip), sk.joints(), &self.angles);
        self.small = 0;
        let mut iterations = 0;
        let hard = params.limits == LimitMode::Hard;
        while self.worst(&self.fk.tip) > params.tolerance && iterations < params.max_iterations {
            iterations += 1;
            self.mark();
            let before = self.obj;
            let go_on = self.gradient_step(sk, params);
            if self.rec.on {
                let moved = self.obj < before;
                let d = self.gradient_detail(sk, params.probe, moved);
                self.log(sk, hard, d);
            }
            if !go_on {
                break;
            }
        }
        iterations
    }

    /// One iteration of the gradient method from the current pose: the gradient, the
    /// direction, the line search. False when the solve should end (no step lowers `err`, or
    /// two steps in a row gained next to nothing).
    fn gradient_step(&mut self, sk: &Skeleton, params: &SolveParams) -> bool {
        let hard = params.limits == LimitMode::Hard;
        let joints = sk.joints();
        let n = sk.len();
        let gmax = self.compute_gradient(sk, params.probe);
        if !(gmax.is_finite() && gmax > 1e-15) {
            return false;
        }
        self.complete_pair();
        self.last_angles.clone_from(&self.angles);
        loop {
            self.lbfgs_direction(joints);
            let dmax = self.dir.iter().fold(0.0f64, |m, d| m.max(d.abs()));
            let quasi_newton = !self.memory.is_empty();
            // The quasi-Newton step (t = 1) with curvature pairs, else the step that a linear
            // model of the effectors says lands on the targets.
            let lin = self.linear_model_step(sk, n);
            let lin = if lin.is_finite() && lin > 0.0 {
                lin
            } else {
                f64::NAN
            };
            let mut t = if quasi_newton { lin.min(1.0) } else { lin };
            if !(t.is_finite() && t > 0.0) {
                t = 2.0 * self.last_step;
            }
            let cap = MAX_TURN / dmax;
            t = t.min(cap);
            let before = self.obj;
            let mut moved = false;
            for halving in 0..MAX_HALVINGS {
                self.set_trial(sk, t, hard);
                let o = self.err_of(self.sq_sum(&self.trial_fk.tip), joints, &self.trial);
                if o < self.obj {
                    self.accept_trial();
                    self.obj = o;
                    moved = true;
                    // A plain gradient step taken at once may be too short: double it while
                    // that pays.
                    if halving == 0 && !quasi_newton {
                        while 2.0 * t <= cap {
                            // From the pose before this iteration (`last_angles`).
                            std::mem::swap(&mut self.angles, &mut self.last_angles);
                            self.set_trial(sk, 2.0 * t, hard);
                            std::mem::swap(&mut self.angles, &mut self.last_angles);
                            let o2 =
                                self.err_of(self.sq_sum(&self.trial_fk.tip), joints, &self.trial);
                            if o2 < self.obj {
                                self.accept_trial();
                                self.obj = o2;
                                t *= 2.0;
                            } else {
                                break;
                            }
                        }
                    }
                    self.last_step = t;
                    break;
                }
                // A rejected quasi-Newton step falls back to the linear model's, if shorter.
                t = if halving == 0 && quasi_newton && lin < 0.5 * t {
                    lin
                } else {
                    0.5 * t
                };
            }
            if !moved {
                if !quasi_newton {
                    return false;
                }
                // The curvature pairs led nowhere: forget them and try the plain gradient.
                self.memory.clear();
                continue;
            }
            self.remember();
            if (before - self.obj) * self.reach < SETTLE_PX {
                self.small += 1;
                return self.small < 2;
            }
            self.small = 0;
            return true;
        }
    }

    /// The step `t` along `dir` that a linear model of the effectors says brings them nearest
    /// their targets: `angles - t dir` moves effector k by `t v_k`, `v_k = -perp(D e_k - P)`
    /// with `D`, `P` the sums of `dir_c` and `dir_c p_c` along its path from the base.
    fn linear_model_step(&mut self, sk: &Skeleton, n: usize) -> f64 {
        self.path_d.clear();
        self.path_p.clear();
        for c in 0..n {
            let (d0, p0) = match sk.parents()[c] {
                Some(p) => (self.path_d[p], self.path_p[p]),
                None => (0.0, DVec2::ZERO),
            };
            let d = self.dir[c];
            self.path_d.push(d0 + d);
            self.path_p.push(p0 + d * self.fk.start[c]);
        }
        let (mut num, mut den) = (0.0, 0.0);
        for a in &self.act {
            let e = self.fk.tip[a.bone];
            let x = self.path_d[a.bone] * e - self.path_p[a.bone];
            let v = -DVec2::new(-x.y, x.x);
            num -= a.weight * (e - a.target).dot(v);
            den += a.weight * v.length_squared();
        }
        if den > 0.0 { num / den } else { f64::NAN }
    }

    /// The step direction (subtracted from the angles) into `dir`: the gradient scaled by
    /// `1 / (1 + stiffness)` per joint, corrected by the curvature that the last few steps
    /// showed (L-BFGS's two loops over `memory`). Without memory, or if the correction is no
    /// descent direction, the scaled gradient alone.
    fn lbfgs_direction(&mut self, joints: &[Joint]) {
        let h0 = |j: &Joint| 1.0 / (1.0 + j.stiffness);
        self.dir.clear();
        self.dir.extend_from_slice(&self.grad);
        let m = self.memory.len();
        self.alpha.clear();
        for (s, y, rho) in self.memory.iter().rev() {
            let a = rho * dot(s, &self.dir);
            for (d, yi) in self.dir.iter_mut().zip(y) {
                *d -= a * yi;
            }
            self.alpha.push(a);
        }
        let gamma = match self.memory.back() {
            Some((s, y, _)) => dot(s, y) / dot(y, y),
            None => 1.0,
        };
        for (d, j) in self.dir.iter_mut().zip(joints) {
            *d *= if m > 0 { gamma } else { h0(j) };
        }
        for ((s, y, rho), a) in self.memory.iter().zip(self.alpha.iter().rev()) {
            let b = rho * dot(y, &self.dir);
            for (d, si) in self.dir.iter_mut().zip(s) {
                *d += (a - b) * si;
            }
        }
        if m > 0 && !(dot(&self.dir, &self.grad) > 0.0 && self.dir.iter().all(|d| d.is_finite())) {
            self.memory.clear();
            self.dir.clear();
            self.dir
                .extend(self.grad.iter().zip(joints).map(|(&g, j)| g * h0(j)));
        }
        self.prev_angles.clone_from(&self.trial);
        self.prev_grad.clone_from(&self.grad);
    }

    /// After an accepted step: the pair (step, change of gradient) for the next directions
    /// (kept only with positive curvature). The gradient at the new pose is computed at the
    /// next iteration, so the pair is completed there.
    fn remember(&mut self) {
        self.pending = true;
    }

    /// Completes a pending pair with the gradient just computed at the current pose.
    fn complete_pair(&mut self) {
        if !self.pending {
            return;
        }
        self.pending = false;
        let s: Vec<f64> = self
            .angles
            .iter()
            .zip(&self.last_angles)
            .map(|(a, b)| a - b)
            .collect();
        let y: Vec<f64> = self
            .grad
            .iter()
            .zip(&self.prev_grad)
            .map(|(a, b)| a - b)
            .collect();
        let sy = dot(&s, &y);
        if sy > 1e-12 * dot(&s, &s).sqrt() * dot(&y, &y).sqrt() && sy.is_finite() {
            if self.memory.len() == LBFGS_MEMORY {
                self.memory.pop_front();
            }
            self.memory.push_back((s, y, 1.0 / sy));
        }
    }

    // ---------------------------------------------------------------------------------------
    // CCD.

    /// One CCD sweep from the leaves up, then forward kinematics.
    fn ccd_sweep(&mut self, sk: &Skeleton) {
        let joints = sk.joints();
        self.eff.clear();
        self.eff
            .extend(self.act.iter().map(|a| self.fk.tip[a.bone]));
        for c in (0..sk.len()).rev() {
            let (lo, hi) = self.range[c];
            if lo == hi {
                continue;
            }
            let p = self.fk.start[c];
            let (mut uv, mut uxv) = (0.0, 0.0);
            for (a, e) in self.act[lo..hi].iter().zip(&self.eff[lo..hi]) {
                let u = *e - p;
                let v = a.target - p;
                uv += a.weight * u.dot(v);
                uxv += a.weight * u.perp_dot(v);
            }
            if uv == 0.0 && uxv == 0.0 {
                continue;
            }
            let j = &joints[c];
            let turn = uxv.atan2(uv) / (1.0 + j.stiffness);
            let new = clamp_joint(j, self.angles[c] + turn);
            let d = new - self.angles[c];
            self.angles[c] = new;
            if d != 0.0 {
                let (s, co) = d.sin_cos();
                for e in &mut self.eff[lo..hi] {
                    let r = *e - p;
                    *e = p + DVec2::new(co * r.x - s * r.y, s * r.x + co * r.y);
                }
            }
        }
        self.fk.run(sk, &self.angles, sin_cos);
    }

    fn ccd_solve(&mut self, sk: &Skeleton, params: &SolveParams) -> usize {
        let mut s2 = self.sq_sum(&self.fk.tip);
        let mut iterations = 0;
        while self.worst(&self.fk.tip) > params.tolerance && iterations < params.max_iterations {
            iterations += 1;
            self.mark();
            self.trial.clone_from(&self.angles);
            self.ccd_sweep(sk);
            if self.rec.on {
                self.sweep_angles.clone_from(&self.angles);
            }
            let mut new = self.sq_sum(&self.fk.tip);
            if new.is_nan() || new >= s2 {
                // Rounding can make a settled sweep a hair worse: keep the pose before it.
                self.angles.clone_from(&self.trial);
                self.fk.run(sk, &self.angles, sin_cos);
                if self.rec.on {
                    let d = self.ccd_detail(sk, false);
                    self.log(sk, true, d);
                }
                break;
            }
            let swept = new;
            new = self.accelerate(sk, new);
            if self.rec.on {
                let d = self.ccd_detail(sk, new < swept);
                self.log(sk, true, d);
            }
            let gain = rms(s2, self.total_w) - rms(new, self.total_w);
            s2 = new;
            if gain < SETTLE_PX {
                break;
            }
        }
        iterations
    }

    /// After a sweep (or pass) from `trial` to `angles` with `sum w d^2` = `s2`: the
    /// Anderson-accelerated pose, kept if it lowers the sum (its history reset if not).
    /// Returns the sum of the pose kept.
    fn accelerate(&mut self, sk: &Skeleton, s2: f64) -> f64 {
        let mut out = std::mem::take(&mut self.step);
        let proposed = self.anderson.propose(&self.trial, &self.angles, &mut out);
        let mut kept = s2;
        if proposed {
            // As one step from the pose before the sweep, so that the iteration trace's step
            // replays it exactly.
            for ((o, &x), j) in out.iter_mut().zip(&self.trial).zip(sk.joints()) {
                *o = clamp_joint(j, x + (*o - x));
            }
            self.trial_fk.run(sk, &out, sin_cos);
            let t = self.sq_sum(&self.trial_fk.tip);
            if t < s2 {
                std::mem::swap(&mut self.angles, &mut out);
                std::mem::swap(&mut self.fk, &mut self.trial_fk);
                kept = t;
            } else {
                self.anderson.reset();
            }
        }
        self.step = out;
        kept
    }

    // ---------------------------------------------------------------------------------------
    // FABRIK.

    /// One forward-and-backward pass into `trial`/`trial_fk`.
    fn fabrik_pass(&mut self, sk: &Skeleton) {
        let n = sk.len();
        let joints = sk.joints();
        let parents = sk.parents();
        // Forward: from the leaves in, each active bone's proposed tip (`fwd`) and start.
        self.fwd.clear();
        self.fwd.resize(2 * n, DVec2::ZERO);
        self.sums.clear();
        self.sums.resize(n, Sums::default());
        for a in &self.act {
            let s = &mut self.sums[a.bone];
            s.w += a.weight;
            s.wt += a.weight * a.target;
        }
        // sums[c].w, .wt: weight and weighted proposals for c's tip so far (its own effector's
        // target, then its children's proposed starts, each weighted by its subtree's weight).
        for c in (0..n).rev() {
            let (lo, hi) = self.range[c];
            if lo == hi {
                continue;
            }
            let s = self.sums[c];
            let q = s.wt / s.w;
            let old = self.fk.start[c];
            let dir = old - q;
            let len = dir.length();
            let st = if len > 0.0 {
                q + dir * (joints[c].length / len)
            } else {
                q - joints[c].length * DVec2::new(self.fk.abs[c].cos(), self.fk.abs[c].sin())
            };
            self.fwd[2 * c] = q;
            self.fwd[2 * c + 1] = st;
            let subtree_w = self.weight_prefix[hi] - self.weight_prefix[lo];
            if let Some(p) = parents[c] {
                let ps = &mut self.sums[p];
                ps.w += subtree_w;
                ps.wt += subtree_w * st;
            }
        }
        // Backward: from the base out, each active bone laid toward its proposed tip.
        self.trial.clear();
        self.trial_fk.abs.clear();
        self.trial_fk.start.clear();
        self.trial_fk.tip.clear();
        for c in 0..n {
            let (p, a0) = match parents[c] {
                Some(p) => (self.trial_fk.tip[p], self.trial_fk.abs[p]),
                None => (sk.base(), 0.0),
            };
            let old = self.angles[c];
            let j = &joints[c];
            let (lo, hi) = self.range[c];
            let rel = if lo == hi {
                old
            } else {
                let d = self.fwd[2 * c] - p;
                if d.length_squared() > 0.0 {
                    let want = old + wrap(d.y.atan2(d.x) - a0 - old);
                    clamp_joint(j, old + (want - old) / (1.0 + j.stiffness))
                } else {
                    old
                }
            };
            let a = a0 + rel;
            let (sn, cs) = sin_cos(a);
            self.trial.push(rel);
            self.trial_fk.abs.push(a);
            self.trial_fk.start.push(p);
            self.trial_fk.tip.push(p + j.length * DVec2::new(cs, sn));
        }
    }

    fn fabrik(&mut self, sk: &Skeleton, params: &SolveParams) -> usize {
        let mut s2 = self.sq_sum(&self.fk.tip);
        let mut iterations = 0;
        while self.worst(&self.fk.tip) > params.tolerance && iterations < params.max_iterations {
            iterations += 1;
            self.mark();
            self.fabrik_pass(sk);
            let mut detail = self.rec.on.then(|| self.fabrik_detail(sk));
            self.cap_pass(sk);
            let mut new = self.sq_sum(&self.trial_fk.tip);
            if new.is_nan() || new >= s2 {
                // A full pass overshoots: part of the way, along the pass's change of angles.
                new = self.fabrik_part_way(sk, s2);
            }
            if new < s2 {
                // trial <-> angles: `trial` holds the pose before the pass, as accelerate wants.
                self.accept_trial();
                new = self.accelerate(sk, new);
                if let Some(Detail::Fabrik(f)) = &mut detail {
                    f.accepted = true;
                }
            } else {
                // The centroid is no least-squares compromise: a CCD sweep instead.
                self.trial.clone_from(&self.angles);
                self.ccd_sweep(sk);
                new = self.sq_sum(&self.fk.tip);
                if new.is_nan() || new >= s2 {
                    self.angles.clone_from(&self.trial);
                    self.fk.run(sk, &self.angles, sin_cos);
                    if let Some(d) = detail {
                        self.log(sk, true, d);
                    }
                    break;
                }
            }
            if let Some(d) = detail {
                self.log(sk, true, d);
            }
            let gain = rms(s2, self.total_w) - rms(new, self.total_w);
            s2 = new;
            if gain < SETTLE_PX {
                break;
            }
        }
        iterations
    }

    /// A pass (in `trial`) that turns some joint by more than [`MAX_TURN`] is scaled down to
    /// that, as the gradient and DLS steps are: a large first pass jumps into another basin of
    /// a multi-effector problem more often.
    fn cap_pass(&mut self, sk: &Skeleton) {
        let dmax = self
            .trial
            .iter()
            .zip(&self.angles)
            .fold(0.0f64, |m, (p, a)| m.max((p - a).abs()));
        if dmax > MAX_TURN {
            let f = MAX_TURN / dmax;
            for ((p, &a), j) in self.trial.iter_mut().zip(&self.angles).zip(sk.joints()) {
                *p = clamp_joint(j, a + f * (*p - a));
            }
            self.trial_fk.run(sk, &self.trial, sin_cos);
        }
    }

    /// After a pass (in `trial`) that did not lower the sum `s2`: the poses a half, a quarter,
    /// ... of the way from the current one toward it, into `trial`/`trial_fk`; the sum of the
    /// first that is lower (or of the last tried).
    fn fabrik_part_way(&mut self, sk: &Skeleton, s2: f64) -> f64 {
        self.dir.clear();
        self.dir
            .extend(self.trial.iter().zip(&self.angles).map(|(p, a)| p - a));
        let mut new = f64::NAN;
        let mut f = 0.5;
        for _ in 0..PART_WAY_HALVINGS {
            self.trial.clear();
            for ((&a, &d), j) in self.angles.iter().zip(&self.dir).zip(sk.joints()) {
                self.trial.push(clamp_joint(j, a + f * d));
            }
            self.trial_fk.run(sk, &self.trial, sin_cos);
            new = self.sq_sum(&self.trial_fk.tip);
            if new < s2 {
                break;
            }
            f *= 0.5;
        }
        new
    }

    // ---------------------------------------------------------------------------------------
    // DLS.

    /// The damped least-squares step for damping `l` into `step`, over the joints not `free`d
    /// of the step (`free[c]` false: dropped at a limit).
    fn dls_step(&mut self, sk: &Skeleton, l: f64) -> bool {
        let n = sk.len();
        let m = 2 * self.act.len();
        let joints = sk.joints();
        if m > MAX_DLS_ROWS {
            return self.transpose_step(sk, l);
        }
        // A = J W^-1 J^T + l^2 I, built per bone from its subtree's effectors.
        self.mat.clear();
        self.mat.resize(m * m, 0.0);
        self.jac.clear();
        self.jac.resize(self.act.len(), DVec2::ZERO);
        for c in 0..n {
            let (lo, hi) = self.range[c];
            if lo == hi || !self.free[c] {
                continue;
            }
            let wi = 1.0 / (1.0 + joints[c].stiffness);
            let p = self.fk.start[c];
            for k in lo..hi {
                let r = self.fk.tip[self.act[k].bone] - p;
                self.jac[k] = self.act[k].weight.sqrt() * DVec2::new(-r.y, r.x);
            }
            for k in lo..hi {
                let jk = self.jac[k] * wi;
                for q in k..hi {
                    let jq = self.jac[q];
                    let (r0, r1) = (2 * k, 2 * k + 1);
                    let (c0, c1) = (2 * q, 2 * q + 1);
                    self.mat[r0 * m + c0] += jk.x * jq.x;
                    self.mat[r0 * m + c1] += jk.x * jq.y;
                    self.mat[r1 * m + c0] += jk.y * jq.x;
                    self.mat[r1 * m + c1] += jk.y * jq.y;
                }
            }
        }
        // Mirror the upper block triangle, add the damping.
        for r in 0..m {
            for c in 0..r {
                // Entries with c < r in the same 2x2 block were set; below-block ones mirror.
                if c / 2 < r / 2 {
                    self.mat[r * m + c] = self.mat[c * m + r];
                }
            }
            self.mat[r * m + r] += l * l;
        }
        self.rhs.clear();
        for a in &self.act {
            let e = a.weight.sqrt() * (a.target - self.fk.tip[a.bone]);
            self.rhs.push(e.x);
            self.rhs.push(e.y);
        }
        if !cholesky_solve(&mut self.mat, m, &mut self.rhs) {
            return false;
        }
        // dq_c = W^-1 J_c^T y over the subtree's rows.
        self.step.clear();
        let mut smax = 0.0f64;
        for c in 0..n {
            let (lo, hi) = self.range[c];
            let mut d = 0.0;
            if lo < hi && self.free[c] {
                let p = self.fk.start[c];
                for k in lo..hi {
                    let a = &self.act[k];
                    let r = self.fk.tip[a.bone] - p;
                    let jk = a.weight.sqrt() * DVec2::new(-r.y, r.x);
                    d += jk.x * self.rhs[2 * k] + jk.y * self.rhs[2 * k + 1];
                }
                d /= 1.0 + joints[c].stiffness;
            }
            smax = smax.max(d.abs());
            self.step.push(d);
        }
        self.cap_step(smax)
    }

    /// The step for more targets than the stacked system should hold ([`MAX_DLS_ROWS`]): the
    /// damped Jacobian-transpose step `dq = W^-1 J^T e / (|J^T e|-scaled)`, the direction the
    /// damped step tends to as the damping grows, sized by `l` as the damped step would be.
    /// O(bones x subtree effectors), no matrix.
    fn transpose_step(&mut self, sk: &Skeleton, l: f64) -> bool {
        let n = sk.len();
        let joints = sk.joints();
        self.step.clear();
        let mut smax = 0.0f64;
        for c in 0..n {
            let (lo, hi) = self.range[c];
            let mut d = 0.0;
            if lo < hi && self.free[c] {
                let p = self.fk.start[c];
                for a in &self.act[lo..hi] {
                    let r = self.fk.tip[a.bone] - p;
                    let e = a.target - self.fk.tip[a.bone];
                    d += a.weight * DVec2::new(-r.y, r.x).dot(e);
                }
                d /= (1.0 + joints[c].stiffness) * l * l;
            }
            smax = smax.max(d.abs());
            self.step.push(d);
        }
        self.cap_step(smax)
    }

    /// `step` (whose largest turn is `smax`) scaled down to at most [`MAX_TURN`] on any joint;
    /// false if it is not finite.
    fn cap_step(&mut self, smax: f64) -> bool {
        if !smax.is_finite() {
            return false;
        }
        if smax > MAX_TURN {
            let f = MAX_TURN / smax;
            for d in &mut self.step {
                *d *= f;
            }
        }
        true
    }

    fn dls(&mut self, sk: &Skeleton, params: &SolveParams) -> usize {
        let joints = sk.joints();
        let n = sk.len();
        let min_damping = 1e-6 * self.reach;
        // A cautious start (a tenth of the reach): from a far pose, an undamped Gauss-Newton
        // step jumps into another basin of the multi-effector problem more often (over 2,000
        // random trees, 0.01 reached 98.2% of reachable sets, 0.1 reaches 99.85%).
        let mut damping = 0.1 * self.reach;
        let mut s2 = self.sq_sum(&self.fk.tip);
        let mut iterations = 0;
        'outer: while self.worst(&self.fk.tip) > params.tolerance
            && iterations < params.max_iterations
        {
            iterations += 1;
            self.mark();
            'attempts: for _ in 0..12 {
                // Drop joints at a limit that the step pushes further out, and solve again.
                self.free.clear();
                self.free.resize(n, true);
                let mut ok = false;
                for _ in 0..n.min(8) {
                    if !self.dls_step(sk, damping) {
                        break 'attempts;
                    }
                    ok = true;
                    let mut dropped = false;
                    for c in 0..n {
                        if let (true, Some(l)) = (self.free[c], joints[c].limits) {
                            let a = self.angles[c];
                            let d = self.step[c];
                            if (a >= l.max && d > 0.0) || (a <= l.min && d < 0.0) {
                                self.free[c] = false;
                                dropped = true;
                            }
                        }
                    }
                    if !dropped {
                        break;
                    }
                }
                if !ok {
                    break 'attempts;
                }
                self.trial.clear();
                for ((&a, &d), j) in self.angles.iter().zip(&self.step).zip(joints) {
                    self.trial.push(clamp_joint(j, a + d));
                }
                self.trial_fk.run(sk, &self.trial, sin_cos);
                let new = self.sq_sum(&self.trial_fk.tip);
                if new < s2 {
                    self.accept_trial();
                    if self.rec.on {
                        let d = self.dls_detail(sk, damping);
                        self.log(sk, true, d);
                    }
                    damping = (damping * 0.5).max(min_damping);
                    let gain = rms(s2, self.total_w) - rms(new, self.total_w);
                    s2 = new;
                    if gain < SETTLE_PX {
                        break 'outer;
                    }
                    continue 'outer;
                }
                damping *= 4.0;
            }
            if self.rec.on {
                let d = self.dls_detail(sk, damping);
                self.log(sk, true, d);
            }
            break;
        }
        iterations
    }
}

/// Anderson acceleration of a fixed-point map `x -> G(x)` (a CCD sweep, a FABRIK pass): from
/// the last few steps, the combination of earlier images whose residuals `G(x) - x` cancel
/// best. Coordinate descent on branches that share bones converges linearly and slowly; this
/// takes it to the fixed point in far fewer sweeps. The caller keeps a proposal only if it
/// lowers the objective, and [`Anderson::reset`]s otherwise.
#[derive(Debug, Clone, Default)]
struct Anderson {
    df: std::collections::VecDeque<Vec<f64>>,
    dg: std::collections::VecDeque<Vec<f64>>,
    prev_f: Vec<f64>,
    prev_g: Vec<f64>,
    has_prev: bool,
    gram: Vec<f64>,
    coef: Vec<f64>,
}

/// Most rows (two per effector with a target) of DLS's stacked system; beyond, each step is
/// the damped Jacobian transpose (no m x m matrix: a 100,000-effector skeleton would need
/// 320 GB for it).
const MAX_DLS_ROWS: usize = 512;

/// Halvings of a FABRIK pass that overshoots.
const PART_WAY_HALVINGS: usize = 4;

/// Curvature pairs the gradient solver remembers.
const LBFGS_MEMORY: usize = 4;

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Steps Anderson remembers.
const ANDERSON_MEMORY: usize = 5;

impl Anderson {
    fn reset(&mut self) {
        self.df.clear();
        self.dg.clear();
        self.has_prev = false;
    }

    /// Given `x` and its image `g = G(x)`, writes the accelerated next point into `out`;
    /// false if there is no history yet (use `g`).
    fn propose(&mut self, x: &[f64], g: &[f64], out: &mut Vec<f64>) -> bool {
        let n = x.len();
        if self.has_prev {
            let mut df = if self.df.len() == ANDERSON_MEMORY {
                self.dg.pop_front();
                self.df.pop_front().unwrap_or_default()
            } else {
                Vec::with_capacity(n)
            };
            let mut dg = Vec::with_capacity(n);
            df.clear();
            for i in 0..n {
                let f = g[i] - x[i];
                df.push(f - self.prev_f[i]);
                dg.push(g[i] - self.prev_g[i]);
            }
            self.df.push_back(df);
            self.dg.push_back(dg);
        }
        self.prev_f.clear();
        self.prev_f.extend(g.iter().zip(x).map(|(a, b)| a - b));
        self.prev_g.clear();
        self.prev_g.extend_from_slice(g);
        self.has_prev = true;
        let m = self.df.len();
        if m == 0 {
            return false;
        }
        // (dF^T dF + eps I) gamma = dF^T f.
        self.gram.clear();
        self.gram.resize(m * m, 0.0);
        self.coef.clear();
        let mut trace = 0.0;
        for i in 0..m {
            for j in 0..=i {
                let v: f64 = self.df[i].iter().zip(&self.df[j]).map(|(a, b)| a * b).sum();
                self.gram[i * m + j] = v;
                self.gram[j * m + i] = v;
            }
            trace += self.gram[i * m + i];
            let r: f64 = self.df[i]
                .iter()
                .zip(&self.prev_f)
                .map(|(a, b)| a * b)
                .sum();
            self.coef.push(r);
        }
        let eps = 1e-10 * trace.max(1e-300);
        for i in 0..m {
            self.gram[i * m + i] += eps;
        }
        if !cholesky_solve(&mut self.gram, m, &mut self.coef) {
            self.reset();
            return false;
        }
        out.clear();
        out.extend_from_slice(g);
        for (gamma, dg) in self.coef.iter().zip(&self.dg) {
            for (o, d) in out.iter_mut().zip(dg) {
                *o -= gamma * d;
            }
        }
        out.iter().all(|v| v.is_finite())
    }
}

/// `penalty(a + g) - penalty(a - g)` of one joint: the stiffness part in closed form,
/// `s ((d + g)^2 - (d - g)^2) = 4 s d g` with `d = a - a0`, which is exactly 0 for a joint that
/// has not moved (the difference of the rounded squares is not), so a free, stiff bone stays
/// exactly where it is.
fn penalty_diff(j: &Joint, a0: f64, a: f64, g: f64) -> f64 {
    let mut p = 4.0 * j.stiffness * (a - a0) * g;
    if let Some(l) = j.limits {
        let (up, down) = (l.excess(a + g), l.excess(a - g));
        p += super::LIMIT_WEIGHT * (up * up - down * down);
    }
    p
}

fn rms(s2: f64, w: f64) -> f64 {
    (s2.max(0.0) / w).sqrt()
}

/// Solves `a x = b` for a symmetric positive definite `m x m` matrix `a` (row-major) in place:
/// `b` becomes `x`. False if `a` is not positive definite (or not finite).
fn cholesky_solve(a: &mut [f64], m: usize, b: &mut [f64]) -> bool {
    for j in 0..m {
        let mut d = a[j * m + j];
        for k in 0..j {
            d -= a[j * m + k] * a[j * m + k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let d = d.sqrt();
        a[j * m + j] = d;
        for i in j + 1..m {
            let mut s = a[i * m + j];
            for k in 0..j {
                s -= a[i * m + k] * a[j * m + k];
            }
            a[i * m + j] = s / d;
        }
    }
    for i in 0..m {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i * m + k] * b[k];
        }
        b[i] = s / a[i * m + i];
    }
    for i in (0..m).rev() {
        let mut s = b[i];
        for k in i + 1..m {
            s -= a[k * m + i] * b[k];
        }
        b[i] = s / a[i * m + i];
    }
    true
}

fn report(
    sk: &Skeleton,
    targets: &[Option<DVec2>],
    iterations: usize,
    tolerance: f64,
) -> SkeletonReport {
    let tips = sk.effector_positions();
    let errors: Vec<Option<f64>> = tips
        .iter()
        .zip(targets)
        .map(|(e, t)| t.map(|t| super::distance(*e, t)))
        .collect();
    let error = errors.iter().flatten().fold(0.0, |m: f64, &e| m.max(e));
    SkeletonReport {
        iterations,
        converged: errors.iter().flatten().all(|&e| e <= tolerance),
        errors,
        error,
    }
}

/// The gradient method's `err` for arbitrary angles (canonical order), with `start` the pose
/// at the start of the solve and one target per effector (`None`: free). The reference form:
/// forward kinematics from scratch.
pub fn tree_objective(
    sk: &Skeleton,
    angles: &[f64],
    start: &[f64],
    targets: &[Option<DVec2>],
) -> f64 {
    let mut fk = Fk::default();
    fk.run(sk, angles, |a| a.sin_cos());
    let (mut s2, mut w) = (0.0, 0.0);
    for (e, t) in sk.effectors().iter().zip(targets) {
        if let Some(t) = t {
            s2 += e.weight * (fk.tip[e.bone] - *t).length_squared();
            w += e.weight;
        }
    }
    let mut err = if w > 0.0 {
        (s2 / w).sqrt() / sk.reach()
    } else {
        0.0
    };
    for ((j, &a), &a0) in sk.joints().iter().zip(angles).zip(start) {
        err += joint_penalty(j, a0, a);
    }
    err
}

/// The gradient method's gradient in its naive O(n^2) form: for each bone, `err` with its angle
/// `± probe`, each by forward kinematics from scratch. The O(n) solver is tested against it.
pub fn reference_tree_gradient(
    sk: &Skeleton,
    angles: &[f64],
    start: &[f64],
    targets: &[Option<DVec2>],
    probe: f64,
) -> Vec<f64> {
    let mut a = angles.to_vec();
    (0..angles.len())
        .map(|i| {
            a[i] = angles[i] + probe;
            let plus = tree_objective(sk, &a, start, targets);
            a[i] = angles[i] - probe;
            let minus = tree_objective(sk, &a, start, targets);
            a[i] = angles[i];
            plus - minus
        })
        .collect()
}

impl SkeletonSolver {
    /// The O(n) gradient of `err` at the skeleton's current pose toward `targets` (the start
    /// pose being the current one), as the gradient solver computes it; for tests and benches.
    pub fn gradient_at(
        &mut self,
        sk: &Skeleton,
        targets: &[Option<DVec2>],
        probe: f64,
    ) -> Result<Vec<f64>, Error> {
        if targets.len() != sk.effectors().len() {
            return Err(Error::CountMismatch {
                what: "targets".into(),
                expected: sk.effectors().len(),
                got: targets.len(),
            });
        }
        self.act.clear();
        for (i, (t, e)) in targets.iter().zip(sk.effectors()).enumerate() {
            if let Some(t) = *t {
                self.act.push(Active {
                    bone: e.bone,
                    weight: e.weight,
                    target: t,
                    eff: i,
                });
            }
        }
        self.act.sort_by_key(|a| a.bone);
        self.begin(sk);
        if self.act.is_empty() {
            return Ok(vec![0.0; sk.len()]);
        }
        self.compute_gradient(sk, probe);
        Ok(self.grad.clone())
    }

    /// Loads the skeleton's pose and `targets` (one per effector, `None`: free) as the start of
    /// a gradient solve whose iterations [`SkeletonSolver::gradient_iterate`] takes one by
    /// one (for the per-iteration bench and tests); the skeleton is not changed.
    pub fn prepare_gradient(
        &mut self,
        sk: &Skeleton,
        targets: &[Option<DVec2>],
    ) -> Result<(), Error> {
        self.gradient_at(sk, targets, 0.0)?;
        self.obj = if self.act.is_empty() {
            0.0
        } else {
            self.err_of(self.sq_sum(&self.fk.tip), sk.joints(), &self.angles)
        };
        self.small = 0;
        Ok(())
    }

    /// One gradient iteration of the prepared solve; false when the solve would end there.
    /// [`SkeletonSolver::prepared_angles`] holds the pose.
    pub fn gradient_iterate(&mut self, sk: &Skeleton, params: &SolveParams) -> bool {
        if self.act.is_empty() || self.angles.len() != sk.len() || self.range.len() != sk.len() {
            return false;
        }
        self.gradient_step(sk, params)
    }

    /// The pose of the prepared gradient solve (canonical order, radians).
    pub fn prepared_angles(&self) -> &[f64] {
        &self.angles
    }
}
