//! Inverse-kinematics solvers: given a chain in its current pose and a target, move the joints
//! so the effector reaches the target. Every solver starts from the chain's current pose, takes
//! the same [`SolveParams`] and answers with the same [`SolveReport`].
//!
//! `err`, the objective of Hugo Elias's gradient method, lives in `objective.rs`: the effector's distance to the target in units of
//! the chain's length, plus a penalty past a joint's limits and a penalty for rotating a stiff
//! joint away from its pose at the start of the solve. The gradient solver minimises it; CCD,
//! FABRIK and DLS work on the distance itself and carry limits and stiffness in their own steps.

pub mod iterations;
pub(crate) mod objective;
mod params;
mod skeleton;
mod svd;
mod trig;

use glam::DVec2;

use crate::error::Error;
use crate::model::Skeleton;

pub use iterations::Iteration;
pub use objective::LIMIT_WEIGHT;
pub use params::{Errors, GradientMode, LimitMode, SolveParams, SolveReport, SolverKind};

/// A solver of any kind for any body, holding its scratch buffers so that solving allocates
/// little once warm. Each method is one code for every body, every effector with a target at
/// once: a chain is the skeleton with one branch.
#[derive(Debug, Clone, Default)]
pub struct Solver {
    kind: SolverKind,
    state: skeleton::SolveState,
    /// [`Solver::solve`]'s list of targets.
    one_target: Vec<Option<DVec2>>,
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
        self.state.trace = on.then(Vec::new);
    }

    /// The distance after every iteration of the last solve (empty unless tracing).
    pub fn trace(&self) -> &[f64] {
        self.state.trace.as_deref().unwrap_or(&[])
    }

    /// Records every iteration of each solve (see [`crate::iterations`]): off by default, and free
    /// when off.
    pub fn set_recording(&mut self, on: bool) {
        self.state.rec.on = on;
        if !on {
            self.state.rec.iterations.clear();
        }
    }

    /// Whether iterations are recorded.
    pub fn recording(&self) -> bool {
        self.state.rec.on
    }

    /// The iterations of the last solve, in order (empty unless recording).
    pub fn iterations(&self) -> &[Iteration] {
        &self.state.rec.iterations
    }

    /// No seeded restart ([`SolveParams::restarts`]) starts after `deadline` (`None`, the
    /// default: none): a time budget, the one part of a solve that then depends on the
    /// machine (the feasible bench's `--budget-ms`).
    pub fn set_deadline(&mut self, deadline: Option<std::time::Instant>) {
        self.state.deadline = deadline;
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
        // A buffer kept between solves, so that a solve allocates nothing once warm.
        let mut targets = std::mem::take(&mut self.one_target);
        targets.clear();
        targets.resize(body.effectors().len(), None);
        targets[0] = Some(target);
        let report = self.solve_all(body, &targets, params);
        self.one_target = targets;
        report
    }

    /// When recording: the last record's pose made the result's exactly, and with a spill
    /// every record sent to it.
    fn settle_record(&mut self, body: &Skeleton, params: &SolveParams) {
        if !self.recording() {
            return;
        }
        let hard = !(self.kind == SolverKind::Gradient && params.limits == LimitMode::Soft);
        let angles = body.angles();
        let rec = &mut self.state.rec;
        rec.settle_last(body.joints(), hard, &angles);
        rec.flush();
    }

    /// Sends every recorded iteration to `spill` as the solve goes (see
    /// [`iterations::Spill`]), instead of keeping them for [`Solver::iterations`],
    /// which then holds none after a solve; `None` keeps them again.
    pub fn set_spill(&mut self, spill: Option<iterations::Spill>) {
        self.state.rec.spill = spill;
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
        self.solve_goals(body, targets, &[], params)
    }

    /// [`Solver::solve_all`] with angle goals: `angles` is empty (none) or holds one entry per
    /// effector, the absolute direction its bone should take (radians, measured as
    /// [`Skeleton::absolute_angle`]: the sum of the relative angles along its path), `None`
    /// for none. An angle goal needs its effector's target point, and weighs as
    /// [`SolveParams::angle_weight`] says; the solve has converged when every distance is
    /// within the tolerance and every angle within [`SolveParams::angle_tolerance`].
    pub fn solve_goals(
        &mut self,
        body: &mut Skeleton,
        targets: &[Option<DVec2>],
        angles: &[Option<f64>],
        params: &SolveParams,
    ) -> Result<SolveReport, Error> {
        params.validate()?;
        check_population(self.kind, body.len(), params.population)?;
        // Checked first, so that an error changes nothing; loaded again on the stretched body.
        self.state.load_goals(body, targets, angles, params)?;
        if self.state.stretch(body, targets, params) {
            self.state.load_goals(body, targets, angles, params)?;
        }
        let mut iterations = 0;
        if self.state.any() {
            iterations = self.state.run(self.kind, body, params);
            self.settle_record(body, params);
        }
        Ok(self.state.report(body, targets, angles, iterations, params))
    }

    /// The O(n) gradient of the general gradient solver's `err` at the body's current pose
    /// toward `targets` (the start pose being the current one); for tests and benches.
    #[cfg(feature = "hooks")]
    pub fn gradient_at(
        &mut self,
        body: &Skeleton,
        targets: &[Option<DVec2>],
        probe: f64,
    ) -> Result<Vec<f64>, Error> {
        self.state.gradient_at(body, targets, probe)
    }

    /// Loads the body's pose and `targets` as the start of a general gradient solve whose
    /// iterations [`Solver::gradient_iterate`] takes one by one (for the per-iteration bench
    /// and tests); the body is not changed.
    #[cfg(feature = "hooks")]
    pub fn prepare_gradient(
        &mut self,
        body: &Skeleton,
        targets: &[Option<DVec2>],
    ) -> Result<(), Error> {
        self.state.prepare_gradient(body, targets)
    }

    /// One iteration of the prepared gradient solve; false when the solve would end there.
    #[cfg(feature = "hooks")]
    pub fn gradient_iterate(&mut self, body: &Skeleton, params: &SolveParams) -> bool {
        self.state.gradient_iterate(body, params)
    }

    /// The pose of the prepared gradient solve (canonical order, radians).
    #[cfg(feature = "hooks")]
    pub fn prepared_angles(&self) -> &[f64] {
        self.state.prepared_angles()
    }

    /// Moves the targets of the prepared gradient solve, keeping its pose, start pose and
    /// steps so far (the effectors targeted stay those prepared).
    #[cfg(feature = "hooks")]
    pub fn retarget_gradient(&mut self, body: &Skeleton, targets: &[Option<DVec2>]) {
        self.state.retarget_gradient(body, targets)
    }

    /// The O(n) gradient at the prepared pose, relative to the prepared start pose.
    #[cfg(feature = "hooks")]
    pub fn prepared_gradient(&mut self, body: &Skeleton, probe: f64) -> Vec<f64> {
        self.state.prepared_gradient(body, probe)
    }

    /// `err` at the prepared pose.
    #[cfg(feature = "hooks")]
    pub fn prepared_objective(&self) -> f64 {
        self.state.prepared_objective()
    }
}

/// How far beyond its reach (in reaches from the base) a target may lie before the solvers aim
/// at a stand-in on the same ray: the best pose (straight, pointing at the target) is the
/// same, and squares stay finite.
pub(crate) const FAR: f64 = 1e6;

/// `target`, or for a target more than `far` pixels from `base`, the point on the ray from the
/// base toward it at `far`: the one far-target stand-in of every solver.
pub(crate) fn stand_in(base: DVec2, far: f64, target: DVec2) -> DVec2 {
    let d = target - base;
    // The square first: the exact distance only for a far target (or one so far its square
    // overflows).
    if d.length_squared() <= far * far {
        return target;
    }
    let dist = d.x.hypot(d.y);
    if dist > far {
        base + d * (far / dist)
    } else {
        target
    }
}

pub(crate) use crate::model::rank_by;

/// Distance without overflow for far-apart points.
pub(crate) fn distance(a: DVec2, b: DVec2) -> f64 {
    let d = a - b;
    d.x.hypot(d.y)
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
#[cfg(feature = "bench")]
pub(crate) use skeleton::{SplitMix64, motion_is_free};
#[cfg(feature = "hooks")]
pub use skeleton::{objective_of, reference_skeleton_gradient, skeleton_objective};
pub(crate) use trig::sin_cos;

/// The written pose of `body` made one step from `before`, the pose the last iteration of a
/// solve started from: an unlimited angle reduced into (-pi, pi] lies a turn from the
/// solver's, and a float there may lie between the sums that one step from the pose before
/// can give (whose spacing is that of the larger angle); so may the solver's own angle when
/// it is no step from the pose before (a genetic child) and that pose lies turns away. Such
/// an angle is written as the nearest sum instead (a few units in the last place away at
/// most), so that the last iteration's record can hold the result exactly and still replay.
pub(crate) fn keep_last_step(body: &mut Skeleton, before: &[f64]) {
    use std::f64::consts::PI;
    for (c, &p) in before.iter().enumerate().take(body.len()) {
        let j = &body.joints()[c];
        let r = j.angle;
        if j.limits.is_some() || iterations::one_step_lands(j, p, r) {
            continue;
        }
        let near = p + (r - p);
        if near > -PI && near <= PI {
            body.set_kept_angle(c, near);
        }
    }
}

/// Settling rule shared by the position-based solvers: an iteration that brings the effector
/// closer by less than this many pixels ends the solve.
pub(crate) const SETTLE_PX: f64 = 1e-9;

/// The genetic algorithm holds joints x population numbers (twice, with the next
/// generation): above [`crate::limits::MAX_GENETIC_NUMBERS`] a solve is refused, naming both.
pub(crate) fn check_population(
    kind: SolverKind,
    joints: usize,
    population: usize,
) -> Result<(), Error> {
    let held = joints as u64 * population as u64;
    let max = crate::limits::MAX_GENETIC_NUMBERS;
    if kind == SolverKind::Genetic && held > max {
        return Err(Error::BadParam {
            name: "population",
            value: population as f64,
            reason: format!(
                "times the {joints} joints is {held} numbers for the genetic algorithm to hold, above its bound of {max} (1e8): use fewer joints or a smaller population"
            ),
        });
    }
    Ok(())
}
