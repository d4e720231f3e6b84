//! What a solve is asked and answers: the solver kinds and the gradient's and the limits'
//! modes, the parameters of one solve and its report.

use crate::error::Error;
use crate::limits::{
    DEFAULT_POPULATION, MAX_ITERATIONS, MAX_POPULATION, MIN_POPULATION, MIN_PROBE_DEG,
};

/// How the gradient solver takes its step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GradientMode {
    /// Hugo Elias's listing verbatim: `angles -= gradient`, fixed step.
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
pub enum SolverKind {
    /// Hugo Elias's finite-difference gradient descent of `err`, with a chain fast path.
    #[default]
    Gradient,
    /// Cyclic coordinate descent, from the tip, for every body.
    Ccd,
    /// FABRIK (Aristidou and Lasenby 2011), for every body.
    Fabrik,
    /// Damped least squares on the Jacobian with adaptive damping, for every body.
    Dls,
    /// The Jacobian transpose: each step `alpha W^-1 J^T e`, `alpha` the step size of Buss's
    /// notes; for every body (no chain fast path).
    JacobianTranspose,
    /// The Jacobian inverse: each step the weighted pseudo-inverse `J^+ e`, through
    /// the crate's own SVD; for every body.
    PseudoInverse,
    /// Buss and Kim's selectively damped least squares (2005): each singular vector's part of
    /// the step clamped on its own; for every body.
    Sdls,
    /// A genetic algorithm over whole poses, seeded: the same input gives the same output bit
    /// for bit; for every body.
    Genetic,
}

impl SolverKind {
    /// Every solver, in display order.
    pub const ALL: &'static [SolverKind] = &[
        SolverKind::Gradient,
        SolverKind::Ccd,
        SolverKind::Fabrik,
        SolverKind::Dls,
        SolverKind::JacobianTranspose,
        SolverKind::PseudoInverse,
        SolverKind::Sdls,
        SolverKind::Genetic,
    ];

    /// The longest [`SolverKind::name`], characters (for lists that align them).
    pub const NAME_WIDTH: usize = 18;

    /// The name users type.
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::Gradient => "gradient",
            SolverKind::Ccd => "ccd",
            SolverKind::Fabrik => "fabrik",
            SolverKind::Dls => "dls",
            SolverKind::JacobianTranspose => "jacobian-transpose",
            SolverKind::PseudoInverse => "pseudo-inverse",
            SolverKind::Sdls => "sdls",
            SolverKind::Genetic => "genetic",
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
    /// `d` of Hugo Elias's listing: stop when the effector is within this many pixels of the target.
    pub tolerance: f64,
    /// `g` of Hugo Elias's listing: the finite-difference probe, radians.
    pub probe: f64,
    /// Most iterations per solve.
    pub max_iterations: usize,
    /// Step rule of the gradient solver.
    pub mode: GradientMode,
    /// Hard or soft limits.
    pub limits: LimitMode,
    /// The genetic algorithm's population: poses per generation (the current pose among
    /// them), from [`MIN_POPULATION`] to [`MAX_POPULATION`].
    pub population: usize,
    /// How an angle goal's error weighs against a distance, pixels per radian (times the
    /// effector's weight); `None`: the effector bone's length.
    pub angle_weight: Option<f64>,
    /// An angle goal is met within this many radians (0.1 degrees by default).
    pub angle_tolerance: f64,
    /// Spine's soft IK, pixels (0: off): a target within this distance of full extension
    /// (or beyond it) is eased toward the base, so a chain straightens smoothly instead of
    /// snapping straight; the report still measures to the given target.
    pub softness: f64,
    /// Stretch (at least 1; 1: off): toward a target beyond its path's reach, the path's bones
    /// lengthen by one common factor up to this, so the effector gets there.
    pub stretch: f64,
    /// The rest pose's weight (0: off; at most [`crate::limits::MAX_REST_WEIGHT`]): after a
    /// solve that moved, the joints are pulled toward the body's rest pose
    /// ([`crate::Skeleton::rest_pose`]) in the null space of the task, a secondary goal that
    /// never costs reach; each step takes `W / (1 + W)` of the way.
    pub rest_weight: f64,
    /// Pixels every bone keeps from every obstacle (and, with self-collision, from every bone
    /// it shares no joint with); 0: bones may touch, never enter.
    pub clearance: f64,
    /// Seeded restarts (0: none; at most [`crate::limits::MAX_RESTARTS`]): a solve that ends
    /// off targets that may be reachable starts again from a pose drawn within the limits, up
    /// to this many times, and keeps the best (see `docs/solvers.md`).
    pub restarts: usize,
}

impl Default for SolveParams {
    fn default() -> Self {
        Self {
            tolerance: 0.1,
            probe: 0.5f64.to_radians(),
            max_iterations: 200,
            mode: GradientMode::Default,
            limits: LimitMode::Hard,
            population: DEFAULT_POPULATION,
            angle_weight: None,
            angle_tolerance: 0.1f64.to_radians(),
            softness: 0.0,
            stretch: 1.0,
            rest_weight: 0.0,
            clearance: 0.0,
            restarts: 0,
        }
    }
}

impl SolveParams {
    /// Checks every field: tolerance finite and >= 0, probe finite in
    /// [[`MIN_PROBE_DEG`], 90] degrees, at most [`MAX_ITERATIONS`] iterations, a population
    /// from [`MIN_POPULATION`] to [`MAX_POPULATION`].
    pub fn validate(&self) -> Result<(), Error> {
        if !(self.tolerance.is_finite() && self.tolerance >= 0.0) {
            return Err(Error::BadParam {
                name: "tolerance",
                value: self.tolerance,
                reason: "must be a finite number >= 0 pixels".into(),
            });
        }
        if !(self.probe.is_finite()
            && self.probe >= MIN_PROBE_DEG.to_radians()
            && self.probe <= 90f64.to_radians())
        {
            return Err(Error::BadParam {
                name: "probe",
                value: self.probe.to_degrees(),
                reason: format!(
                    "must be an angle from {} to 90 degrees; a smaller one cannot change err in f64",
                    crate::error::Num(MIN_PROBE_DEG)
                ),
            });
        }
        if !(MIN_POPULATION..=MAX_POPULATION).contains(&self.population) {
            return Err(Error::BadParam {
                name: "population",
                value: self.population as f64,
                reason: format!("must be a whole number from {MIN_POPULATION} to {MAX_POPULATION}"),
            });
        }
        if let Some(w) = self.angle_weight
            && !(w.is_finite() && w > 0.0 && w <= crate::limits::MAX_ANGLE_WEIGHT)
        {
            return Err(Error::BadParam {
                name: "angle_weight",
                value: w,
                reason: format!(
                    "must be a finite number > 0 and at most {} pixels per radian",
                    crate::error::Num(crate::limits::MAX_ANGLE_WEIGHT)
                ),
            });
        }
        if !(self.angle_tolerance.is_finite() && self.angle_tolerance > 0.0) {
            return Err(Error::BadParam {
                name: "angle_tolerance",
                value: self.angle_tolerance.to_degrees(),
                reason: "must be a finite number > 0 degrees".into(),
            });
        }
        if !(self.softness.is_finite() && self.softness >= 0.0) {
            return Err(Error::BadParam {
                name: "softness",
                value: self.softness,
                reason: "must be a finite number >= 0 pixels".into(),
            });
        }
        if !(self.stretch.is_finite() && (1.0..=crate::limits::MAX_STRETCH).contains(&self.stretch))
        {
            return Err(Error::BadParam {
                name: "stretch",
                value: self.stretch,
                reason: format!(
                    "must be a factor from 1 to {} (1: no stretch)",
                    crate::error::Num(crate::limits::MAX_STRETCH)
                ),
            });
        }
        if !(self.rest_weight.is_finite()
            && (0.0..=crate::limits::MAX_REST_WEIGHT).contains(&self.rest_weight))
        {
            return Err(Error::BadParam {
                name: "rest_weight",
                value: self.rest_weight,
                reason: format!(
                    "must be a finite number from 0 to {} (0: no rest pose)",
                    crate::error::Num(crate::limits::MAX_REST_WEIGHT)
                ),
            });
        }
        if !(self.clearance.is_finite()
            && (0.0..=crate::limits::MAX_COORD).contains(&self.clearance))
        {
            return Err(Error::BadParam {
                name: "clearance",
                value: self.clearance,
                reason: format!(
                    "must be a finite number from 0 to {} pixels",
                    crate::error::Num(crate::limits::MAX_COORD)
                ),
            });
        }
        if self.restarts > crate::limits::MAX_RESTARTS {
            return Err(Error::BadParam {
                name: "restarts",
                value: self.restarts as f64,
                reason: format!(
                    "must be a whole number from 0 to {}",
                    crate::limits::MAX_RESTARTS
                ),
            });
        }
        if self.max_iterations > MAX_ITERATIONS {
            return Err(Error::BadParam {
                name: "max_iterations",
                value: self.max_iterations as f64,
                reason: format!("must be at most {MAX_ITERATIONS}"),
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
    /// target); a chain's: its effector's (CCD, FABRIK and DLS measure it on their own forward
    /// kinematics of the result, which is the model's effector but for the last bits, about
    /// 1e-13 px).
    pub error: f64,
    /// Every effector with a target is within the tolerance.
    pub converged: bool,
    /// Per effector (in [`crate::Skeleton::effectors`] order): its distance to its target,
    /// pixels, or `None` for a free effector.
    pub errors: Errors,
    /// Per effector, the wrapped difference (in (-pi, pi]) of its bone's direction from its
    /// angle goal, radians, `None` without one; empty when the solve had no angle goal.
    pub angle_errors: Vec<Option<f64>>,
    /// With stretch on ([`SolveParams::stretch`] above 1): per effector, the factor its
    /// path asked for (1 within its reach, `None` for a free effector); empty otherwise.
    pub stretch: Vec<Option<f64>>,
    /// The restarts the solve used (0 unless [`SolveParams::restarts`] is above 0 and the
    /// first run ended off targets that may be reachable).
    pub restarts: usize,
}

/// Each effector's error of a [`SolveReport`], as a slice (`report.errors[e]`); a chain's one
/// is kept without an allocation, so a chain's solve allocates nothing for its report.
#[derive(Debug, Clone)]
pub struct Errors(ErrorList);

#[derive(Debug, Clone)]
enum ErrorList {
    One([Option<f64>; 1]),
    Many(Vec<Option<f64>>),
}

impl Errors {
    /// One effector's error.
    pub fn one(error: Option<f64>) -> Self {
        Errors(ErrorList::One([error]))
    }
}

impl Default for Errors {
    fn default() -> Self {
        Errors(ErrorList::Many(Vec::new()))
    }
}

impl From<Vec<Option<f64>>> for Errors {
    fn from(v: Vec<Option<f64>>) -> Self {
        Errors(ErrorList::Many(v))
    }
}

impl std::ops::Deref for Errors {
    type Target = [Option<f64>];
    fn deref(&self) -> &[Option<f64>] {
        match &self.0 {
            ErrorList::One(e) => e,
            ErrorList::Many(v) => v,
        }
    }
}

impl std::ops::DerefMut for Errors {
    fn deref_mut(&mut self) -> &mut [Option<f64>] {
        match &mut self.0 {
            ErrorList::One(e) => e,
            ErrorList::Many(v) => v,
        }
    }
}

impl PartialEq for Errors {
    fn eq(&self, other: &Self) -> bool {
        **self == **other
    }
}

impl<const N: usize> PartialEq<[Option<f64>; N]> for Errors {
    fn eq(&self, other: &[Option<f64>; N]) -> bool {
        **self == other[..]
    }
}
