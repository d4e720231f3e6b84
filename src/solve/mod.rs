//! Inverse-kinematics solvers: given a chain in its current pose and a target, move the joints
//! so the effector reaches the target. Every solver starts from the chain's current pose, takes
//! the same [`SolveParams`] and answers with the same [`SolveReport`].
//!
//! The brief's `err` lives in `objective.rs`: the effector's distance to the target in units of
//! the chain's length, plus a penalty past a joint's limits and a penalty for rotating a stiff
//! joint away from its pose at the start of the solve. The gradient solver minimises it; CCD,
//! FABRIK and DLS work on the distance itself and carry limits and stiffness in their own steps.

mod ccd;
mod dls;
mod fabrik;
mod gradient;
pub mod iterations;
pub(crate) mod objective;
mod skeleton;
mod trig;

use glam::DVec2;

use crate::error::Error;
use crate::model::{Chain, Skeleton};

pub use ccd::CcdSolver;
pub use dls::DlsSolver;
pub use fabrik::FabrikSolver;
pub use gradient::{GradientSolver, reference_gradient};
pub use iterations::Iteration;
pub use objective::{LIMIT_WEIGHT, objective_of};

/// How the gradient solver takes its step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum GradientMode {
    /// The brief's listing verbatim: `angles -= gradient`, fixed step.
    Classic,
    /// Step control: a line search that never lets the objective grow within a solve, with the
    /// step scaled per joint by `1 / (1 + stiffness)`.
    #[default]
    Default,
}

impl GradientMode {
    /// The name users type (`classic`, `default`).
    pub fn name(self) -> &'static str {
        match self {
            GradientMode::Classic => "classic",
            GradientMode::Default => "default",
        }
    }
}

impl std::str::FromStr for GradientMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "classic" => Ok(Self::Classic),
            "default" => Ok(Self::Default),
            _ => Err(format!("unknown mode {s:?} (expected classic or default)")),
        }
    }
}

/// Whether limits are enforced after every update or only through the objective's penalty.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LimitMode {
    /// Every angle is projected into its `[min, max]` after every update (and the penalty stays).
    #[default]
    Hard,
    /// Only the penalty: angles may pass a limit a little when the target pulls them.
    Soft,
}

/// Which solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum SolverKind {
    /// Finite-difference gradient descent of the brief (Hugo Elias).
    #[default]
    Gradient,
    /// Cyclic coordinate descent, from the tip.
    Ccd,
    /// FABRIK (Aristidou and Lasenby 2011).
    Fabrik,
    /// Jacobian damped least squares with adaptive damping.
    Dls,
}

impl SolverKind {
    /// Every solver, in display order.
    pub const ALL: &'static [SolverKind] = &[
        SolverKind::Gradient,
        SolverKind::Ccd,
        SolverKind::Fabrik,
        SolverKind::Dls,
    ];

    /// The name users type.
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::Gradient => "gradient",
            SolverKind::Ccd => "ccd",
            SolverKind::Fabrik => "fabrik",
            SolverKind::Dls => "dls",
        }
    }
}

impl std::str::FromStr for SolverKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        SolverKind::ALL
            .iter()
            .copied()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                let names: Vec<_> = SolverKind::ALL.iter().map(|k| k.name()).collect();
                format!(
                    "unknown solver {s:?} (expected one of: {})",
                    names.join(", ")
                )
            })
    }
}

/// Parameters of one solve. Units: pixels and radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveParams {
    /// `d` of the brief: stop when the effector is within this many pixels of the target.
    pub tolerance: f64,
    /// `g` of the brief: the finite-difference probe, radians.
    pub probe: f64,
    /// Most iterations per solve.
    pub max_iterations: usize,
    /// Step rule of the gradient solver.
    pub mode: GradientMode,
    /// Hard or soft limits.
    pub limits: LimitMode,
}

impl Default for SolveParams {
    fn default() -> Self {
        Self {
            tolerance: 0.1,
            probe: 0.5f64.to_radians(),
            max_iterations: 200,
            mode: GradientMode::Default,
            limits: LimitMode::Hard,
        }
    }
}

use crate::limits::{MAX_ITERATIONS, MIN_PROBE_DEG};

impl SolveParams {
    /// Checks every field: tolerance finite and >= 0, probe finite in
    /// [[`MIN_PROBE_DEG`], 90] degrees, at most [`MAX_ITERATIONS`] iterations.
    pub fn validate(&self) -> Result<(), Error> {
        if !(self.tolerance.is_finite() && self.tolerance >= 0.0) {
            return Err(Error::BadParam {
                name: "tolerance",
                value: self.tolerance,
                reason: "must be a finite number >= 0 pixels",
            });
        }
        if !(self.probe.is_finite()
            && self.probe >= MIN_PROBE_DEG.to_radians()
            && self.probe <= 90f64.to_radians())
        {
            return Err(Error::BadParam {
                name: "probe",
                value: self.probe.to_degrees(),
                reason: "must be an angle from 1e-6 to 90 degrees; a smaller one cannot change err in f64",
            });
        }
        if self.max_iterations > MAX_ITERATIONS {
            return Err(Error::BadParam {
                name: "max_iterations",
                value: self.max_iterations as f64,
                reason: "must be at most 1000000",
            });
        }
        Ok(())
    }
}

/// What one solve did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SolveReport {
    /// Iterations taken (0 when every effector already was within tolerance).
    pub iterations: usize,
    /// The largest distance of an effector with a target to its target, pixels (0 with no
    /// target); a chain's: its effector's.
    pub error: f64,
    /// Every effector with a target is within the tolerance.
    pub converged: bool,
    /// Per effector (in [`crate::Skeleton::effectors`] order): its distance to its target,
    /// pixels, or `None` for a free effector.
    pub errors: Vec<Option<f64>>,
}

/// A solver of any kind for any body, holding its scratch buffers so that solving allocates
/// little once warm. A body that is one serial chain whose only target is at its end is solved
/// by the chain solvers (their fast paths); any other by the general ones, every effector with
/// a target at once. The body's shape chooses, never the caller.
#[derive(Debug, Clone, Default)]
pub struct Solver {
    kind: SolverKind,
    gradient: GradientSolver,
    ccd: CcdSolver,
    fabrik: FabrikSolver,
    dls: DlsSolver,
    general: skeleton::General,
    /// The last solve went to the general solvers (whose recording then holds its iterations).
    general_last: bool,
}

impl Solver {
    /// A solver of the given kind.
    pub fn new(kind: SolverKind) -> Self {
        Self {
            kind,
            ..Self::default()
        }
    }

    /// Keeps the distance to the target after every iteration of each solve (see
    /// [`Solver::trace`]); for plots.
    pub fn set_tracing(&mut self, on: bool) {
        let t = || on.then(Vec::new);
        self.gradient.trace = t();
        self.ccd.run.trace = t();
        self.fabrik.run.trace = t();
        self.dls.run.trace = t();
    }

    /// The distance after every iteration of the last solve (empty unless tracing).
    pub fn trace(&self) -> &[f64] {
        let t = match self.kind {
            SolverKind::Gradient => &self.gradient.trace,
            SolverKind::Ccd => &self.ccd.run.trace,
            SolverKind::Fabrik => &self.fabrik.run.trace,
            SolverKind::Dls => &self.dls.run.trace,
        };
        t.as_deref().unwrap_or(&[])
    }

    /// Records every iteration of each solve (see [`iterations`]): off by default, and free
    /// when off.
    pub fn set_recording(&mut self, on: bool) {
        self.general.rec.on = on;
        if !on {
            self.general.rec.iterations.clear();
        }
        self.gradient.rec.on = on;
        self.ccd.run.rec.on = on;
        self.fabrik.run.rec.on = on;
        self.dls.run.rec.on = on;
        if !on {
            self.gradient.rec.iterations.clear();
            self.ccd.run.rec.iterations.clear();
            self.fabrik.run.rec.iterations.clear();
            self.dls.run.rec.iterations.clear();
        }
    }

    /// Whether iterations are recorded.
    pub fn recording(&self) -> bool {
        self.gradient.rec.on
    }

    /// The iterations of the last solve, in order (empty unless recording).
    pub fn iterations(&self) -> &[Iteration] {
        if self.general_last {
            return &self.general.rec.iterations;
        }
        match self.kind {
            SolverKind::Gradient => &self.gradient.rec.iterations,
            SolverKind::Ccd => &self.ccd.run.rec.iterations,
            SolverKind::Fabrik => &self.fabrik.run.rec.iterations,
            SolverKind::Dls => &self.dls.run.rec.iterations,
        }
    }

    /// Which solver this is.
    pub fn kind(&self) -> SolverKind {
        self.kind
    }

    /// Moves `body` from its current pose toward `target`, the target of its first effector
    /// (a chain's only one; any others are free). A non-finite target or invalid parameters
    /// are an error and leave the body unchanged.
    pub fn solve(
        &mut self,
        body: &mut Skeleton,
        target: DVec2,
        params: &SolveParams,
    ) -> Result<SolveReport, Error> {
        if !body.is_chain() {
            let mut targets = vec![None; body.effectors().len()];
            targets[0] = Some(target);
            return self.solve_all(body, &targets, params);
        }
        self.general_last = false;
        let mut report = self.solve_chain(body, target, params)?;
        report.errors = vec![Some(report.error)];
        Ok(report)
    }

    /// Moves `body` from its current pose toward `targets`, one per effector in
    /// [`Skeleton::effectors`] order (`None`: free), as one problem. A non-finite target, a
    /// list of another length or invalid parameters are an error and leave the body unchanged.
    pub fn solve_all(
        &mut self,
        body: &mut Skeleton,
        targets: &[Option<DVec2>],
        params: &SolveParams,
    ) -> Result<SolveReport, Error> {
        params.validate()?;
        self.general.load(body, targets)?;
        self.general_last = true;
        let mut iterations = 0;
        if self.general.any() {
            if let Some(target) = self.general.chain_target(body) {
                self.general_last = false;
                if !body.is_chain() {
                    body.rekeep();
                }
                let r = self.solve_chain(body, target, params)?;
                if !body.is_chain() {
                    let solved = body.angles();
                    body.write_settled(&solved);
                }
                // The chain solver's own report (its effector, its rounding).
                let mut report = skeleton::report(body, targets, r.iterations, params.tolerance);
                for e in report.errors.iter_mut().flatten() {
                    *e = r.error;
                }
                report.error = r.error;
                report.converged = r.error <= params.tolerance;
                return Ok(report);
            }
            iterations = self.general.run(self.kind, body, params);
        }
        Ok(skeleton::report(
            body,
            targets,
            iterations,
            params.tolerance,
        ))
    }

    /// A chain's solve by the chain solvers; `errors` left empty.
    fn solve_chain(
        &mut self,
        chain: &mut Skeleton,
        target: DVec2,
        params: &SolveParams,
    ) -> Result<SolveReport, Error> {
        crate::model::check_point("target", target)?;
        params.validate()?;
        let proxy = proxy_target(chain, target);
        let mut report = match self.kind {
            SolverKind::Gradient => self.gradient.solve(chain, proxy, params),
            SolverKind::Ccd => self.ccd.solve(chain, proxy, params),
            SolverKind::Fabrik => self.fabrik.solve(chain, proxy, params),
            SolverKind::Dls => self.dls.solve(chain, proxy, params),
        };
        if proxy != target {
            report.error = distance(chain.effector(), target);
            report.converged = report.error <= params.tolerance;
        }
        Ok(report)
    }

    /// The O(n) gradient of the general gradient solver's `err` at the body's current pose
    /// toward `targets` (the start pose being the current one); for tests and benches.
    #[doc(hidden)]
    pub fn gradient_at(
        &mut self,
        body: &Skeleton,
        targets: &[Option<DVec2>],
        probe: f64,
    ) -> Result<Vec<f64>, Error> {
        self.general.gradient_at(body, targets, probe)
    }

    /// Loads the body's pose and `targets` as the start of a general gradient solve whose
    /// iterations [`Solver::gradient_iterate`] takes one by one (for the per-iteration bench
    /// and tests); the body is not changed.
    #[doc(hidden)]
    pub fn prepare_gradient(
        &mut self,
        body: &Skeleton,
        targets: &[Option<DVec2>],
    ) -> Result<(), Error> {
        self.general.prepare_gradient(body, targets)
    }

    /// One iteration of the prepared gradient solve; false when the solve would end there.
    #[doc(hidden)]
    pub fn gradient_iterate(&mut self, body: &Skeleton, params: &SolveParams) -> bool {
        self.general.gradient_iterate(body, params)
    }

    /// The pose of the prepared gradient solve (canonical order, radians).
    #[doc(hidden)]
    pub fn prepared_angles(&self) -> &[f64] {
        self.general.prepared_angles()
    }
}

/// How far beyond its reach a target may lie before the solvers aim at a stand-in on the same
/// ray: the best pose (straight, pointing at the target) is the same, and squares stay finite.
const FAR: f64 = 1e6;

/// `target`, or for a target more than `FAR` reaches from the base, the point on the ray from
/// the base toward it at `FAR` reaches.
fn proxy_target(chain: &Chain, target: DVec2) -> DVec2 {
    let base = chain.base();
    let d = target - base;
    let dist = d.x.hypot(d.y);
    let far = FAR * chain.reach();
    if dist > far {
        base + d * (far / dist)
    } else {
        target
    }
}

/// The distances from the base that the effector of a chain with these joints can reach:
/// `(inner, outer)`, the outer the reach, the inner the longest segment minus the rest (0 when
/// that is negative).
pub(crate) fn annulus(joints: &[crate::model::Joint]) -> (f64, f64) {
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

/// Distance without overflow for far-apart points.
pub(crate) fn distance(a: DVec2, b: DVec2) -> f64 {
    let d = a - b;
    d.x.hypot(d.y)
}

/// The fold that unsticks a straight chain whose target lies on its own line (Caliko #25, the
/// FABRIK paper's section 5.4): per joint, the change of relative angle that bends the first
/// half of the length one way and the second half the other, so that the effector does not move
/// sideways to first order but comes closer along the line. Unit amplitude, into `out`.
pub(crate) fn fold_bend(joints: &[crate::model::Joint], out: &mut Vec<f64>) {
    let reach: f64 = joints.iter().map(|j| j.length).sum();
    let half = 0.5 * reach;
    let mut s = 0.0;
    // phi_k: absolute bend of segment k; +1 on the first half of the length, -1 after.
    out.clear();
    let mut mean = 0.0;
    for j in joints {
        let phi = if s + 0.5 * j.length < half { 1.0 } else { -1.0 };
        s += j.length;
        mean += phi * j.length;
        out.push(phi);
    }
    mean /= reach;
    let mut prev = 0.0;
    let mut any = false;
    for d in out.iter_mut() {
        let phi = *d - mean;
        *d = phi - prev;
        any |= d.abs() > 1e-12;
        prev = phi;
    }
    if !any {
        // One segment: rotating it is the only move.
        out[0] = 1.0;
    }
}

/// `angle` projected into the joint's limits.
#[inline]
pub(crate) fn clamp_joint(j: &crate::model::Joint, angle: f64) -> f64 {
    match j.limits {
        Some(l) => l.clamp(angle),
        None => angle,
    }
}

pub(crate) use crate::model::wrap;
pub use skeleton::{reference_skeleton_gradient, skeleton_objective};
pub(crate) use trig::sin_cos;

/// Settling rule shared by the position-based solvers: an iteration that brings the effector
/// closer by less than this many pixels ends the solve.
pub(crate) const SETTLE_PX: f64 = 1e-9;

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
    pub(crate) fn kick(
        &mut self,
        joints: &[crate::model::Joint],
        angles: &mut [f64],
        dist: f64,
    ) -> bool {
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
pub(crate) fn rebase(joints: &[crate::model::Joint], prev: &[f64], angles: &mut [f64]) {
    for ((a, &p), j) in angles.iter_mut().zip(prev).zip(joints) {
        *a = clamp_joint(j, p + (*a - p));
    }
}

/// Forward kinematics of `angles` over `joints` from `base` into `pos` (`n + 1` points), with
/// the solvers' fast `sin_cos`.
#[inline]
pub(crate) fn forward(
    base: DVec2,
    joints: &[crate::model::Joint],
    angles: &[f64],
    pos: &mut Vec<DVec2>,
) {
    pos.clear();
    pos.push(base);
    let segments = joints.iter().zip(angles).map(|(j, &a)| (j.length, a));
    crate::model::walk(base, segments, trig::sin_cos, |p| pos.push(p));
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
        distance(self.pos[chain.len()], target)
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

    /// The end of a solve: undo a fold that did not pay, write the angles back and report.
    pub(crate) fn finish(
        &mut self,
        chain: &mut Chain,
        dist: f64,
        target: DVec2,
        iterations: usize,
        tolerance: f64,
    ) -> SolveReport {
        if self.unstick.restore_if_worse(&mut self.angles, dist) {
            // As one step from the last iteration's start, as for the fold.
            rebase(chain.joints(), &self.prev, &mut self.angles);
            if self.rec.on {
                let err = objective_of(chain, &self.angles, &self.rec.start, target);
                forward(chain.base(), chain.joints(), &self.angles, &mut self.pos);
                let px = distance(self.pos[chain.len()], target);
                self.rec
                    .amend_last(chain.joints(), true, &self.angles, err, px);
            }
        }
        chain.write_angles(&self.angles);
        let error = distance(chain.effector(), target);
        SolveReport {
            iterations,
            error,
            converged: error <= tolerance,
            errors: Vec::new(),
        }
    }
}
