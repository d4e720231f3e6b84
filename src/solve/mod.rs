//! Inverse-kinematics solvers: given a chain in its current pose and a target, move the joints
//! so the effector reaches the target. Every solver starts from the chain's current pose, takes
//! the same [`SolveParams`] and answers with the same [`SolveReport`].
//!
//! The objective all solvers share lives in `objective.rs`: the effector's distance to the target
//! in units of the chain's length, plus a penalty past a joint's limits and a penalty for rotating
//! a stiff joint away from its pose at the start of the solve (the brief's `err`).

mod gradient;
mod objective;
mod trig;

use glam::DVec2;

use crate::chain::Chain;
use crate::error::Error;

pub use gradient::{GradientSolver, reference_gradient};
pub use objective::{LIMIT_WEIGHT, objective_of};

/// How the gradient solver takes its step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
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
pub enum SolverKind {
    /// Finite-difference gradient descent of the brief (Hugo Elias).
    #[default]
    Gradient,
}

impl SolverKind {
    /// Every solver, in display order.
    pub const ALL: &'static [SolverKind] = &[SolverKind::Gradient];

    /// The name users type.
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::Gradient => "gradient",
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

impl SolveParams {
    /// Checks every field: tolerance finite and >= 0, probe finite in (0, 90] degrees.
    pub fn validate(&self) -> Result<(), Error> {
        if !(self.tolerance.is_finite() && self.tolerance >= 0.0) {
            return Err(Error::BadParam {
                name: "tolerance",
                value: self.tolerance,
                reason: "must be a finite number >= 0 (pixels)",
            });
        }
        if !(self.probe.is_finite()
            && self.probe > 0.0
            && self.probe <= std::f64::consts::FRAC_PI_2)
        {
            return Err(Error::BadParam {
                name: "probe",
                value: self.probe.to_degrees(),
                reason: "must be a finite angle in (0, 90] degrees",
            });
        }
        Ok(())
    }
}

/// What one solve did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SolveReport {
    /// Iterations taken (0 when the effector already was within tolerance).
    pub iterations: usize,
    /// Final distance from the effector to the target, pixels.
    pub error: f64,
    /// `error <= tolerance`.
    pub converged: bool,
}

/// A solver of any kind, holding its scratch buffers so that solving allocates nothing once warm.
#[derive(Debug, Clone, Default)]
pub struct Solver {
    kind: SolverKind,
    gradient: GradientSolver,
}

impl Solver {
    /// A solver of the given kind.
    pub fn new(kind: SolverKind) -> Self {
        Self {
            kind,
            gradient: GradientSolver::default(),
        }
    }

    /// Which solver this is.
    pub fn kind(&self) -> SolverKind {
        self.kind
    }

    /// Moves `chain` from its current pose toward `target`. A non-finite target or invalid
    /// parameters are an error and leave the chain unchanged.
    pub fn solve(
        &mut self,
        chain: &mut Chain,
        target: DVec2,
        params: &SolveParams,
    ) -> Result<SolveReport, Error> {
        if !target.is_finite() {
            return Err(Error::NonFinite {
                what: "target".into(),
            });
        }
        params.validate()?;
        let proxy = proxy_target(chain, target);
        let mut report = match self.kind {
            SolverKind::Gradient => self.gradient.solve(chain, proxy, params),
        };
        if proxy != target {
            report.error = distance(chain.effector(), target);
            report.converged = report.error <= params.tolerance;
        }
        Ok(report)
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

/// Distance without overflow for far-apart points.
pub(crate) fn distance(a: DVec2, b: DVec2) -> f64 {
    let d = a - b;
    d.x.hypot(d.y)
}
