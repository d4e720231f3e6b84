//! What happens inside one solve, iteration by iteration: the pose after each iteration, the
//! step that led there, `err`, and what the solver computed to take it (the gradient and its
//! probe values, CCD's turns, FABRIK's two passes, DLS's Jacobian columns and damping).
//!
//! Recording is off by default. A solver whose recording is on keeps one [`Iteration`] per
//! iteration of its last solve; off, it keeps nothing and pays one branch per iteration.
//!
//! The steps replay: starting from the pose at the start of the solve, `angles[i] =
//! project(angles[i] + step[i])` for every recorded iteration in order, `project` being the
//! clamp into the joint's limits ([`Iteration::replay`]), gives every recorded pose exactly
//! (equal as numbers; a zero angle's sign may differ), and the last is the solve's final pose (a chain then keeps an unlimited joint's angle
//! within one turn, see [`crate::model::Skeleton`]). Where the solver's own arithmetic does not
//! give such a step directly (an accepted fold, an accelerated sweep), the recorded step is the
//! nearest float that does.

use glam::DVec2;

use crate::model::Joint;

/// One iteration of a solve, recorded after its step and any projection into limits.
#[derive(Debug, Clone, PartialEq)]
pub struct Iteration {
    /// The relative angles after this iteration, radians (for a skeleton, in canonical order).
    pub angles: Vec<f64>,
    /// The change of each angle in this iteration (see the module docs for how it replays).
    pub step: Vec<f64>,
    /// `err` of the pose after this iteration (measured from the start of the solve).
    pub err: f64,
    /// Distance from the effector to the target after this iteration, pixels (for a skeleton,
    /// the largest over the effectors with a target).
    pub error_px: f64,
    /// The bones' lengths after this iteration (canonical order) when some bone slides;
    /// empty when none does.
    pub lengths: Vec<f64>,
    /// What the solver computed in this iteration.
    pub detail: Detail,
}

/// What a solver computed in one iteration.
#[derive(Debug, Clone, PartialEq)]
pub enum Detail {
    /// The gradient method.
    Gradient(GradientDetail),
    /// Cyclic coordinate descent.
    Ccd(CcdDetail),
    /// FABRIK.
    Fabrik(FabrikDetail),
    /// Damped least squares.
    Dls(DlsDetail),
    /// The Jacobian transpose.
    JacobianTranspose(TransposeDetail),
    /// The pseudo-inverse.
    PseudoInverse(SvdDetail),
    /// Selectively damped least squares.
    Sdls(SvdDetail),
    /// The genetic algorithm: one generation.
    Genetic(GeneticDetail),
    /// The sliding bones' step, which every method takes between its runs (see
    /// `docs/solvers.md`): the angles stay, the lengths change.
    Slide(SlideDetail),
    /// A seeded restart, which every method takes when a solve ends off targets that may be
    /// reachable (see [`crate::SolveParams::restarts`]): a new start, not a motion.
    Restart(RestartDetail),
}

/// A restart's record: the pose jumps to the one drawn within the limits (its step the whole
/// jump), or at the end back to the best pose the runs found. A restart is a new start: its
/// record's `err`, and the next run's, are measured from the drawn pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RestartDetail {
    /// The restart this record begins (1 for the first); with `back`, the run whose end the
    /// pose returns to (0: the first run, before any restart).
    pub restart: usize,
    /// The return to the best pose, after the last restart ended worse.
    pub back: bool,
}

/// The sliding bones' step: with the angles held, the lengths that bring the effectors
/// nearest their targets within the slide ranges.
#[derive(Debug, Clone, PartialEq)]
pub struct SlideDetail {
    /// The change of each bone's length, pixels (canonical order; 0 for a fixed bone).
    pub step: Vec<f64>,
}

/// How the gradient method moved in one iteration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GradientMove {
    /// The listing's fixed step, `angles -= gradient` (the `classic` mode).
    Classic,
    /// A line search along the (stiffness-scaled, curvature-corrected) gradient.
    LineSearch,
    /// The step in the span of this direction and the last steps that a linear model says
    /// lands on the targets (for one target: this direction and the last step).
    TwoDirections,
    /// The fold that unsticks a straight path whose gradient vanishes.
    Fold,
    /// A bone folded back on its parent turned out.
    Unfold,
    /// A path straightened toward a target out of its reach.
    Straighten,
    /// A skeleton's descent ended off its targets with iterations left: the pose is kicked
    /// (each joint by a seeded random turn) and the descent starts again from there.
    Hop,
    /// The hops found no lower `err`: back to the best pose found.
    Back,
    /// No step lowered `err`: the solve ends here.
    #[default]
    None,
}

impl GradientMove {
    /// Its name in the iteration trace.
    pub fn name(self) -> &'static str {
        match self {
            GradientMove::Classic => "classic",
            GradientMove::LineSearch => "line-search",
            GradientMove::TwoDirections => "two-directions",
            GradientMove::Fold => "fold",
            GradientMove::Unfold => "unfold",
            GradientMove::Straighten => "straighten",
            GradientMove::Hop => "hop",
            GradientMove::Back => "back",
            GradientMove::None => "none",
        }
    }
}

/// The gradient method's iteration.
#[derive(Debug, Clone, PartialEq)]
pub struct GradientDetail {
    /// `err(a + g e_i) - err(a - g e_i)` per joint, at the pose before the step (the listing's
    /// gradient: a difference, not divided by `2g`).
    pub gradient: Vec<f64>,
    /// `[err(a + g e_i), err(a - g e_i)]` per joint.
    pub probes: Vec<[f64; 2]>,
    /// The probe `g`, radians.
    pub probe: f64,
    /// How the step was taken.
    pub how: GradientMove,
    /// The accepted step length along the search direction (`angles - t dir`), when the move
    /// was a line search or the classic step.
    pub step_scale: Option<f64>,
    /// Skeletons: per effector with a target (its index in
    /// [`crate::Skeleton::effectors`]), its share of each joint's gradient; the shares of a
    /// joint sum to its gradient less the penalties' part. Empty for a chain.
    pub contributions: Vec<(usize, Vec<f64>)>,
}

/// One joint turned in a CCD sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CcdTurn {
    /// The joint (for a skeleton, the canonical bone index).
    pub joint: usize,
    /// Its turn, radians, after the limits.
    pub turn: f64,
    /// The joint's position when it was turned.
    pub pivot: DVec2,
    /// The effector's position just before the turn (a skeleton: the weighted centre of the
    /// subtree's effectors with a target).
    pub effector: DVec2,
}

/// CCD's iteration: one sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct CcdDetail {
    /// The joints in the order the sweep turned them (tip first).
    pub turns: Vec<CcdTurn>,
    /// Skeletons: per turn, each effector with a target in that joint's subtree (its index in
    /// [`crate::Skeleton::effectors`]) and the turn it alone asks for; the turn taken combines
    /// them. Empty for a chain.
    pub contributions: Vec<Vec<(usize, f64)>>,
    /// An acceleration of the sweeps (skeletons) moved the pose further than the sweep.
    pub accelerated: bool,
}

/// FABRIK's iteration: a forward and a backward pass.
#[derive(Debug, Clone, PartialEq)]
pub struct FabrikDetail {
    /// The forward pass's proposed tip of each bone (canonical order, NaN for a bone with no
    /// effector below it); an effector's bone's is its target.
    pub forward: Vec<DVec2>,
    /// The forward pass's proposed start of each bone (as `forward`).
    pub starts: Vec<DVec2>,
    /// The backward pass's bone tips, before the solver decides whether to keep the pass.
    pub backward: Vec<DVec2>,
    /// Whether the pass (or part of it) was kept; if not, a CCD sweep replaced it.
    pub accepted: bool,
    /// Each bone where branches meet, with the positions its branches (and an effector on its
    /// own tip) propose for its tip and their weighted centroid, the sub-base.
    pub sub_bases: Vec<SubBase>,
}

impl FabrikDetail {
    /// The two passes of a serial chain from `base` as its `n + 1` joints from the base end to
    /// the effector: the forward pass's (the last on the target) and the backward pass's (the
    /// first on the base).
    pub fn joints_of_chain(&self, base: DVec2) -> (Vec<DVec2>, Vec<DVec2>) {
        let forward = self.starts.iter().take(1).chain(&self.forward).copied();
        let backward = std::iter::once(base).chain(self.backward.iter().copied());
        (forward.collect(), backward.collect())
    }
}

/// A sub-base of FABRIK's forward pass on a skeleton.
#[derive(Debug, Clone, PartialEq)]
pub struct SubBase {
    /// The bone (canonical) whose tip the branches meet at.
    pub bone: usize,
    /// Each proposal: the effector on this bone's tip whose target it is (its index in
    /// [`crate::Skeleton::effectors`]), or `None` for a child bone's branch, and the position.
    pub proposals: Vec<(Option<usize>, DVec2)>,
    /// Their weighted centroid.
    pub centroid: DVec2,
}

/// DLS's iteration.
#[derive(Debug, Clone, PartialEq)]
pub struct DlsDetail {
    /// Per effector with a target (its index in [`crate::Skeleton::effectors`]; a chain's one
    /// effector is 0), each joint's Jacobian column: how fast the effector moves, pixels per
    /// radian, when that joint turns (zero for a joint not on its path), at the pose before the
    /// step.
    pub columns: Vec<(usize, Vec<DVec2>)>,
    /// The damping of the accepted step, pixels.
    pub damping: f64,
}

/// The step from `prev` to `new` that replays exactly: `project(prev + step) == new` (equal
/// as numbers: the sign of a zero angle may differ), `project` the clamp into `joints`' limits when `hard`. The plain difference almost
/// always does; otherwise the nearest float that does, searched a few units in the last place
/// either way.
pub(crate) fn exact_step(joints: &[Joint], hard: bool, prev: &[f64], new: &[f64]) -> Vec<f64> {
    prev.iter()
        .zip(new)
        .zip(joints)
        .map(|((&p, &n), j)| exact_one(j, hard, p, n))
        .collect()
}

/// Whether one step of joint `j` from `p` lands exactly on `n` (the step [`exact_step`]
/// finds replays).
pub(crate) fn one_step_lands(j: &Joint, p: f64, n: f64) -> bool {
    apply_one(j, true, p, exact_one(j, true, p, n)) == n
}

fn apply_one(j: &Joint, hard: bool, p: f64, s: f64) -> f64 {
    let x = p + s;
    if hard { super::clamp_joint(j, x) } else { x }
}

fn exact_one(j: &Joint, hard: bool, p: f64, n: f64) -> f64 {
    let d = n - p;
    if apply_one(j, hard, p, d) == n {
        return d;
    }
    let (mut up, mut down) = (d, d);
    for _ in 0..64 {
        up = up.next_up();
        down = down.next_down();
        for s in [up, down] {
            if apply_one(j, hard, p, s) == n {
                return s;
            }
        }
    }
    d
}

impl Iteration {
    /// Applies this iteration's step to `angles` (the pose before it): `angles[i] =
    /// project(angles[i] + step[i])`, `project` the clamp into `joints`' limits when `hard`
    /// (always, except the gradient method with soft limits).
    pub fn replay(&self, joints: &[Joint], hard: bool, angles: &mut [f64]) {
        for ((a, &s), j) in angles.iter_mut().zip(&self.step).zip(joints) {
            *a = apply_one(j, hard, *a, s);
        }
    }
}

/// Where a recording solver sends its iterations as it goes ([`crate::Solver::set_spill`]),
/// instead of keeping them all: a solve of 10,000 joints and thousands of iterations would
/// hold gigabytes.
#[derive(Clone)]
pub struct Spill(std::sync::Arc<std::sync::Mutex<SpillFn>>);

/// What a [`Spill`] calls.
type SpillFn = dyn FnMut(&Iteration) + Send;

impl Spill {
    /// A spill that hands each finished iteration to `f`, in order.
    pub fn new(f: impl FnMut(&Iteration) + Send + 'static) -> Self {
        Spill(std::sync::Arc::new(std::sync::Mutex::new(f)))
    }

    fn send(&self, it: &Iteration) {
        if let Ok(mut f) = self.0.lock() {
            f(it);
        }
    }
}

impl std::fmt::Debug for Spill {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Spill")
    }
}

/// Records a spilling recorder keeps: the last ones can still change (the end of a solve
/// settles the last, a fold undone rewrites it from the one before).
const KEPT: usize = 2;

/// The recording a solver keeps: off, or on with the iterations of its last solve (with a
/// spill, only the last [`KEPT`]; the others went to it).
#[derive(Debug, Clone, Default)]
pub(crate) struct Recorder {
    pub(crate) on: bool,
    pub(crate) iterations: Vec<Iteration>,
    pub(crate) spill: Option<Spill>,
    /// Nothing goes to the spill until the solve ends (a genetic search not taken records
    /// nothing, which it knows only at the end).
    pub(crate) hold: bool,
    /// The pose before the current iteration.
    pub(crate) prev: Vec<f64>,
    /// The pose at the start of the solve.
    pub(crate) start: Vec<f64>,
    /// The bones' lengths while some bone slides (empty otherwise), kept in each record.
    pub(crate) lengths: Vec<f64>,
}

impl Recorder {
    pub(crate) fn begin(&mut self, angles: &[f64]) {
        self.iterations.clear();
        self.hold = false;
        if self.on {
            self.prev.clear();
            self.prev.extend_from_slice(angles);
            self.start.clear();
            self.start.extend_from_slice(angles);
        }
    }

    /// Records the iteration that led from the last recorded pose to `angles`.
    pub(crate) fn push(
        &mut self,
        joints: &[Joint],
        hard: bool,
        angles: &[f64],
        err: f64,
        error_px: f64,
        detail: Detail,
    ) {
        let step = exact_step(joints, hard, &self.prev, angles);
        self.prev.clear();
        self.prev.extend_from_slice(angles);
        self.iterations.push(Iteration {
            angles: angles.to_vec(),
            step,
            err,
            error_px,
            lengths: self.lengths.clone(),
            detail,
        });
        if !self.hold && self.iterations.len() > KEPT {
            self.spill_up_to(self.iterations.len() - KEPT);
        }
    }

    /// Sends the first `n` records to the spill (none without one).
    fn spill_up_to(&mut self, n: usize) {
        if let Some(s) = &self.spill {
            for it in self.iterations.drain(..n) {
                s.send(&it);
            }
        }
    }

    /// At the end of a solve: every record left goes to the spill.
    pub(crate) fn flush(&mut self) {
        self.spill_up_to(self.iterations.len());
    }

    /// Makes the last record's pose the solve's result `angles` exactly (a chain keeps an
    /// unlimited angle within one turn, a skeleton its angles settled into their limits, after
    /// the solver's last iteration), its step recomputed from the pose before it so that the
    /// records still replay; its `err`, distance and detail stay.
    pub(crate) fn settle_last(&mut self, joints: &[Joint], hard: bool, angles: &[f64]) {
        let k = self.iterations.len();
        if k == 0 || self.iterations[k - 1].angles == angles {
            return;
        }
        let before = if k >= 2 {
            &self.iterations[k - 2].angles
        } else {
            &self.start
        };
        let step = exact_step(joints, hard, before, angles);
        // Per joint, kept only where it replays exactly; every joint does, since the solvers
        // write a reduced angle as one step from the pose before (`solve::keep_last_step`).
        // One that did not would keep the angle as solved, a turn away (the same pose).
        let replays: Vec<bool> = before
            .iter()
            .zip(&step)
            .zip(joints)
            .zip(angles)
            .map(|(((&p, &d), j), &a)| apply_one(j, hard, p, d) == a)
            .collect();
        let last = &mut self.iterations[k - 1];
        for (c, ok) in replays.into_iter().enumerate() {
            if ok {
                last.step[c] = step[c];
                last.angles[c] = angles[c];
            }
        }
    }

    /// Rewrites the last record's pose (a fold undone at the end of a solve), keeping its
    /// detail: its step is recomputed from the pose before it, clamped into the limits (the
    /// solvers that fold keep their angles inside them).
    pub(crate) fn amend_last(&mut self, joints: &[Joint], angles: &[f64], err: f64, px: f64) {
        let Some(last) = self.iterations.pop() else {
            return;
        };
        self.prev
            .clone_from(self.iterations.last().map_or(&self.start, |it| &it.angles));
        self.push(joints, true, angles, err, px, last.detail);
    }
}

/// The Jacobian transpose's iteration.
#[derive(Debug, Clone, PartialEq)]
pub struct TransposeDetail {
    /// Each joint's turn, radians, before the line search's scale and any limit (canonical
    /// order for a skeleton): `alpha W^-1 J^T e`.
    pub step: Vec<f64>,
    /// Buss's step size `alpha = <e, J J^T e> / <J J^T e, J J^T e>`, radians per pixel^2.
    pub alpha: f64,
    /// The part of the step taken (1, or less when the full step did not lower the error).
    pub scale: f64,
}

/// One singular triple of the (weighted, stacked) Jacobian, as the pseudo-inverse and SDLS
/// use it.
#[derive(Debug, Clone, PartialEq)]
pub struct Singular {
    /// The singular value, pixels per radian.
    pub value: f64,
    /// The left singular vector as a direction at each effector with a target (its index in
    /// [`crate::Skeleton::effectors`]; a chain's one effector is 0): where the effectors move
    /// when the joints turn along the right singular vector. Unit length over all effectors.
    pub directions: Vec<(usize, DVec2)>,
    /// Used in the step: above the pseudo-inverse's cut-off (SDLS: nonzero).
    pub used: bool,
    /// SDLS: the largest turn this singular vector's part of the step may give a joint,
    /// radians (its own damping); `None` for the pseudo-inverse.
    pub clamp: Option<f64>,
}

/// The pseudo-inverse's or SDLS's iteration.
#[derive(Debug, Clone, PartialEq)]
pub struct SvdDetail {
    /// The Jacobian's singular triples, largest value first.
    pub singular: Vec<Singular>,
    /// The part of the step taken (1, or less when the full step did not lower the error).
    pub scale: f64,
}

/// The genetic algorithm's iteration: one generation.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneticDetail {
    /// The best of the population after the generation (at most
    /// [`GeneticDetail::RECORDED`]), each pose's angles (canonical order), best first.
    pub population: Vec<Vec<f64>>,
    /// Each pose's `err`, in the same order.
    pub errs: Vec<f64>,
    /// The mutation's scale this generation, radians (before each joint's `1 + stiffness`).
    pub sigma: f64,
}

impl GeneticDetail {
    /// Members kept in a record: the best 32, which the step mode draws (a population of
    /// 10,000 would write 10,000 poses per generation).
    pub const RECORDED: usize = 32;
}
