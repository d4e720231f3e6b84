//! Hugo Elias's method: central differences of `err` with probe `g` around the
//! current pose, then `angles -= step * gradient`, while `err > d` and `iteration < max`.
//!
//! Two step rules: `classic` is the listing verbatim (`step = 1`); `default` scales each joint's
//! step by `1 / (1 + stiffness)` and line-searches the step along that direction, starting from
//! the step that a linear model of the effector says lands on the target, halving until `err`
//! falls. `err` never grows within a default solve.
//!
//! One iteration is O(n): probing joint `i` by `±g` rotates the effector about joint `i`'s
//! position, so `err(angles ± g e_i)` needs no new forward kinematics, and both penalties are
//! per joint. [`reference_gradient`] is the listing's O(n^2) form, kept to test against.
//!
//! A straight chain whose target lies on its own line has a zero gradient by symmetry. When the
//! gradient vanishes short of the target the solver tries a fold: bend the first half of the
//! chain one way and the second the other, so that the effector does not move sideways to first
//! order but comes closer along the line. It is kept only if `err` falls, so a straight chain
//! pointing at an unreachable target stays still.

mod escape;

use glam::DVec2;

use super::forward;
use super::iterations::{Detail, GradientDetail, GradientMove, Recorder};
use super::objective::joint_penalty;
use super::{ChainMethod, GradientMode, LimitMode, SolveParams, SolveReport};
use crate::model::{Chain, Joint};

/// Below this (in units of the chain's length per probe) every gradient component counts as zero.
const ZERO_GRADIENT: f64 = 1e-13;
/// Largest rotation of one joint in one default-mode step, radians.
const MAX_TURN: f64 = 0.5;
/// A default-mode step that lowers `err` by less than this (in pixels) ends the solve.
const STALL_PX: f64 = 1e-9;
/// Halvings of the step before a line search gives up.
const MAX_HALVINGS: usize = 60;

/// The gradient solver's scratch state; reuse one across solves to avoid allocating.
#[derive(Debug, Clone, Default)]
pub struct GradientSolver {
    angles: Vec<f64>,
    start: Vec<f64>,
    pos: Vec<DVec2>,
    trial: Vec<f64>,
    trial_pos: Vec<DVec2>,
    grad: Vec<f64>,
    dir: Vec<f64>,
    grad_dir: Vec<f64>,
    /// The last accepted step (new angles - old), for the two-direction step.
    prev: Vec<f64>,
    has_prev: bool,
    grad_max: f64,
    /// Some joint has limits or stiffness (else the penalty sum is skipped).
    any_penalty: bool,
    /// Consecutive steps that gained less than `STALL_PX`.
    small_steps: u8,
    /// Distance after every iteration of the last solve, when tracing.
    pub(crate) trace: Option<Vec<f64>>,
    /// Use the O(n^2) reference gradient (for benchmarks and tests).
    reference: bool,
    target: DVec2,
    reach: f64,
    /// The reachable distances from the base, `(inner, reach)`, for the linear model's aim.
    annulus: (f64, f64),
    obj: f64,
    last_step: f64,
    /// The iterations of the last solve, when recording.
    pub(crate) rec: Recorder,
    /// The pose at the start of an iteration that took two moves.
    iter_start: Vec<f64>,
    /// The pose at the start of the current iteration.
    last_pose: Vec<f64>,
    /// How the last iteration moved, and its step along the search direction.
    how: GradientMove,
    scale: Option<f64>,
}

fn penalty(joints: &[Joint], start: &[f64], angles: &[f64]) -> f64 {
    joints
        .iter()
        .zip(start)
        .zip(angles)
        .map(|((j, &a0), &a)| joint_penalty(j, a0, a))
        .sum()
}

fn clamp_into(joints: &[Joint], angles: &mut [f64]) {
    for (j, a) in joints.iter().zip(angles.iter_mut()) {
        if let Some(l) = j.limits {
            *a = l.clamp(*a);
        }
    }
}

/// The listing's gradient in its naive form: for each joint, two copies of the angles, each run
/// through forward kinematics from scratch. O(n^2); `start` is the pose at the start of the solve.
pub fn reference_gradient(
    chain: &Chain,
    angles: &[f64],
    start: &[f64],
    target: DVec2,
    probe: f64,
) -> Vec<f64> {
    let mut g = Vec::with_capacity(angles.len());
    let mut a = angles.to_vec();
    let mut b = angles.to_vec();
    for i in 0..angles.len() {
        a[i] += probe;
        b[i] -= probe;
        g.push(
            crate::solve::objective_of(chain, &a, start, target)
                - crate::solve::objective_of(chain, &b, start, target),
        );
        a[i] = angles[i];
        b[i] = angles[i];
    }
    g
}

impl GradientSolver {
    /// A solver with empty scratch buffers.
    #[cfg(feature = "hooks")]
    pub fn new() -> Self {
        Self::default()
    }

    /// Uses the naive O(n^2) gradient instead of the O(n) one (same numbers to ~1e-12; for
    /// benchmarks).
    #[cfg(feature = "hooks")]
    pub fn with_reference_gradient(mut self, on: bool) -> Self {
        self.reference = on;
        self
    }

    /// Loads the chain's pose as the start of a solve toward `target`.
    pub fn prepare(&mut self, chain: &Chain, target: DVec2) {
        chain.angles_into(&mut self.angles);
        self.start.clear();
        self.start.extend_from_slice(&self.angles);
        self.target = target;
        self.annulus = super::annulus(chain.joints().iter().map(|j| j.length));
        self.reach = self.annulus.1;
        self.any_penalty = chain
            .joints()
            .iter()
            .any(|j| j.limits.is_some() || j.stiffness > 0.0);
        forward(chain.base(), chain.joints(), &self.angles, &mut self.pos);
        self.obj = self.objective_at(chain.joints(), false);
        self.last_step = 1.0;
        self.has_prev = false;
        self.small_steps = 0;
    }

    /// Moves the target of the prepared solve (keeps the pose and the start pose).
    #[cfg(feature = "hooks")]
    pub fn retarget(&mut self, chain: &Chain, target: DVec2) {
        self.target = target;
        self.obj = self.objective_at(chain.joints(), false);
    }

    fn objective_at(&self, joints: &[Joint], trial: bool) -> f64 {
        let (pos, angles) = if trial {
            (&self.trial_pos, &self.trial)
        } else {
            (&self.pos, &self.angles)
        };
        let e = pos.last().copied().unwrap_or(DVec2::NAN);
        let d = (e - self.target).length() / self.reach;
        if self.any_penalty {
            d + penalty(joints, &self.start, angles)
        } else {
            d
        }
    }

    /// Distance from the effector of the current (prepared) pose to the target, pixels (NaN
    /// before [`GradientSolver::prepare`]).
    pub fn distance(&self) -> f64 {
        (self.pos.last().copied().unwrap_or(DVec2::NAN) - self.target).length()
    }

    /// Whether the solver holds a prepared pose for a chain of `chain`'s length; if not,
    /// prepares it from the chain's current pose toward the last target.
    fn ensure_prepared(&mut self, chain: &Chain) {
        let n = chain.len();
        if self.angles.len() != n || self.pos.len() != n + 1 || self.start.len() != n {
            self.prepare(chain, self.target);
        }
    }

    /// The current `err` (objective) of the prepared pose.
    #[cfg(feature = "hooks")]
    pub fn objective(&self) -> f64 {
        self.obj
    }

    /// The current pose of the prepared solve, radians.
    #[cfg(feature = "hooks")]
    pub fn angles(&self) -> &[f64] {
        &self.angles
    }

    /// The O(n) gradient at the prepared pose: `err(angles + g e_i) - err(angles - g e_i)`.
    #[cfg(feature = "hooks")]
    pub fn gradient(&mut self, chain: &Chain, probe: f64) -> &[f64] {
        self.compute_gradient(chain, probe);
        &self.grad
    }

    fn compute_gradient(&mut self, chain: &Chain, probe: f64) {
        self.ensure_prepared(chain);
        if self.reference {
            self.grad = reference_gradient(chain, &self.angles, &self.start, self.target, probe);
            self.grad_max = self.grad.iter().fold(0.0, |m, g| {
                if g.is_nan() || g.abs() > m {
                    g.abs()
                } else {
                    m
                }
            });
            return;
        }
        let joints = chain.joints();
        let (sn, c) = probe.sin_cos();
        let e = self.pos[joints.len()];
        let t = self.target;
        let inv_reach = 1.0 / self.reach;
        let mut gmax = 0.0f64;
        self.grad.clear();
        self.grad.reserve(joints.len());
        for ((j, &p), (&a, &a0)) in joints
            .iter()
            .zip(&self.pos)
            .zip(self.angles.iter().zip(&self.start))
        {
            // Effector rotated about p by ±g: e± - t = q + R(±g) r, with q = p - t, r = e - p.
            // |e±|² = A ± B with A = |q|² + |r|² + 2c q·r and B = 2 sin(g) (q · perp r).
            let q = p - t;
            let r = e - p;
            let a_ = q.length_squared() + r.length_squared() + 2.0 * c * q.dot(r);
            let b_ = 2.0 * sn * (q.y * r.x - q.x * r.y);
            let plus = (a_ + b_).max(0.0).sqrt();
            let minus = (a_ - b_).max(0.0).sqrt();
            let mut gi = (plus - minus) * inv_reach;
            if j.limits.is_some() || j.stiffness > 0.0 {
                gi += joint_penalty(j, a0, a + probe) - joint_penalty(j, a0, a - probe);
            }
            self.grad.push(gi);
            let a = gi.abs();
            // A NaN is kept, and then stops the solve.
            if a.is_nan() || a > gmax {
                gmax = a;
            }
        }
        self.grad_max = gmax;
    }

    /// `[err(a + g e_i), err(a - g e_i)]` per joint at the prepared pose (for the iteration
    /// trace): the effector rotated about each joint, as the gradient computes it, plus every
    /// joint's penalty with joint i's probed.
    fn probe_values(&mut self, chain: &Chain, probe: f64) -> Vec<[f64; 2]> {
        self.ensure_prepared(chain);
        let joints = chain.joints();
        let total = penalty(joints, &self.start, &self.angles);
        let e = self.pos[joints.len()];
        let t = self.target;
        let (sn, c) = probe.sin_cos();
        joints
            .iter()
            .zip(&self.pos)
            .zip(self.angles.iter().zip(&self.start))
            .map(|((j, &p), (&a, &a0))| {
                let r = e - p;
                let rot = |s: f64| p + DVec2::new(c * r.x - s * r.y, s * r.x + c * r.y);
                let here = joint_penalty(j, a0, a);
                let at = |s: f64, da: f64| {
                    (rot(s) - t).length() / self.reach + total - here + joint_penalty(j, a0, a + da)
                };
                [at(sn, probe), at(-sn, -probe)]
            })
            .collect()
    }

    /// Forward kinematics of the trial angles and their objective; true if it beats the
    /// current one.
    fn evaluate_trial(&mut self, chain: &Chain) -> f64 {
        forward(
            chain.base(),
            chain.joints(),
            &self.trial,
            &mut self.trial_pos,
        );
        self.objective_at(chain.joints(), true)
    }

    fn accept_trial(&mut self, obj: f64) {
        self.prev.clear();
        self.prev
            .extend(self.trial.iter().zip(&self.angles).map(|(t, a)| t - a));
        self.has_prev = true;
        std::mem::swap(&mut self.angles, &mut self.trial);
        std::mem::swap(&mut self.pos, &mut self.trial_pos);
        self.obj = obj;
    }

    /// `trial = angles - t * dir`, projected into the limits when they are hard.
    fn set_trial(&mut self, chain: &Chain, t: f64, hard: bool) {
        self.trial.clear();
        self.trial
            .extend(self.angles.iter().zip(&self.dir).map(|(&a, &d)| a - t * d));
        if hard {
            clamp_into(chain.joints(), &mut self.trial);
        }
    }

    /// One iteration from the prepared pose. Returns false when no step lowers `err`
    /// (the default mode has stalled at a local minimum, or the fold did not help).
    pub fn iterate(&mut self, chain: &Chain, params: &SolveParams) -> bool {
        let hard = params.limits == LimitMode::Hard;
        self.how = GradientMove::None;
        self.scale = None;
        self.compute_gradient(chain, params.probe);
        let gmax = self.grad_max;
        if !gmax.is_finite() {
            return false;
        }
        if gmax < ZERO_GRADIENT {
            return self.try_fold(chain, params.probe, hard);
        }
        match params.mode {
            GradientMode::Classic => {
                // The listing's step, each joint's capped at MAX_TURN: a large stiffness times
                // the probe makes the plain step overshoot more each time and diverge.
                self.dir.clear();
                self.dir
                    .extend(self.grad.iter().map(|g| g.clamp(-MAX_TURN, MAX_TURN)));
                self.set_trial(chain, 1.0, hard);
                let obj = self.evaluate_trial(chain);
                if !obj.is_finite() {
                    return false;
                }
                self.accept_trial(obj);
                self.how = GradientMove::Classic;
                self.scale = Some(1.0);
                true
            }
            GradientMode::Default => {
                let before = self.obj;
                // A step that gains next to nothing (in pixels) ends the solve: the chain has
                // settled (an unreachable target, a limit, a stiff joint) and would only creep,
                // unless a folded segment can still be turned out.
                // Two such steps in a row: the first of a solve has no previous step to pair with.
                let moved = self.line_search(chain, hard);
                if moved && (before - self.obj) * self.reach > STALL_PX {
                    self.small_steps = 0;
                    true
                } else if moved && self.small_steps == 0 {
                    self.small_steps = 1;
                    true
                } else {
                    self.small_steps = 0;
                    if moved {
                        // After an accepted step `trial` holds the pose before it: the start
                        // of this iteration.
                        self.iter_start.clone_from(&self.trial);
                    }
                    let more = self.try_straighten(chain, hard) || self.try_unfold(chain, hard);
                    if more && moved {
                        self.rebase(chain, hard);
                    }
                    more
                }
            }
        }
    }

    fn line_search(&mut self, chain: &Chain, hard: bool) -> bool {
        let joints = chain.joints();
        self.dir.clear();
        self.dir.extend(self.grad.iter().zip(joints).map(|(&g, j)| {
            if j.stiffness > 0.0 {
                g / (1.0 + j.stiffness)
            } else {
                g
            }
        }));
        // Linear model: angles - t*dir moves the effector by t*v, v = -sum dir_i perp(e - p_i);
        // angles + s*prev moves it by s*w, w = sum prev_i perp(e - p_i).
        let e = self.pos[joints.len()];
        let mut v = DVec2::ZERO;
        let mut w = DVec2::ZERO;
        let mut dmax = 0.0f64;
        for (i, (&d, &p)) in self.dir.iter().zip(&self.pos).enumerate() {
            let perp = DVec2::new(p.y - e.y, e.x - p.x);
            v -= d * perp;
            if self.has_prev {
                w += self.prev[i] * perp;
            }
            let a = d.abs();
            if a > dmax {
                dmax = a;
            }
        }
        // The linear model aims at the nearest point the chain can reach toward the target, so
        // an unreachable target asks for a sensible step, not an impossible one.
        let aim = super::nearest_reachable(self.pos[0], self.annulus, self.target);
        let err = e - aim;
        if self.has_prev && self.two_directions(chain, hard, v, w, err) {
            return true;
        }
        let vv = v.length_squared();
        let mut t = if vv > 0.0 { -err.dot(v) / vv } else { f64::NAN };
        if !(t.is_finite() && t > 0.0) {
            t = 2.0 * self.last_step;
        }
        t = t.min(MAX_TURN / dmax);
        for _ in 0..MAX_HALVINGS {
            self.set_trial(chain, t, hard);
            let obj = self.evaluate_trial(chain);
            if obj < self.obj {
                self.accept_trial(obj);
                self.last_step = t;
                self.how = GradientMove::LineSearch;
                self.scale = Some(t);
                return true;
            }
            t *= 0.5;
            if t * dmax < 1e-16 {
                break;
            }
        }
        false
    }

    /// The step in the span of this gradient and the last step that, to first order, puts the
    /// effector on the target (the two directions move it independently in the plane, as in
    /// nonlinear conjugate gradients). Tried with a few halvings; false if it does not lower
    /// `err`, and the caller falls back to the gradient alone. Leaves `dir` as it found it.
    fn two_directions(
        &mut self,
        chain: &Chain,
        hard: bool,
        v: DVec2,
        w: DVec2,
        err: DVec2,
    ) -> bool {
        // Solve alpha v + beta w = -err.
        let det = v.x * w.y - v.y * w.x;
        if det.is_nan() || det.abs() <= 1e-9 * v.length() * w.length() {
            return false;
        }
        let alpha = (-err.x * w.y + err.y * w.x) / det;
        let beta = (-v.x * err.y + v.y * err.x) / det;
        if !(alpha.is_finite() && beta.is_finite()) {
            return false;
        }
        // angles - (alpha dir - beta prev): keep the gradient direction in `grad_dir`.
        std::mem::swap(&mut self.dir, &mut self.grad_dir);
        self.dir.clear();
        let mut dmax = 0.0f64;
        for (&g, &p) in self.grad_dir.iter().zip(&self.prev) {
            let d = alpha * g - beta * p;
            let a = d.abs();
            if a > dmax {
                dmax = a;
            }
            self.dir.push(d);
        }
        let mut t = if dmax > MAX_TURN {
            MAX_TURN / dmax
        } else {
            1.0
        };
        let mut ok = false;
        for _ in 0..6 {
            self.set_trial(chain, t, hard);
            let obj = self.evaluate_trial(chain);
            if obj < self.obj {
                self.accept_trial(obj);
                self.how = GradientMove::TwoDirections;
                self.scale = Some(t);
                ok = true;
                break;
            }
            t *= 0.5;
        }
        std::mem::swap(&mut self.dir, &mut self.grad_dir);
        ok
    }
}

impl ChainMethod for GradientSolver {
    fn solve(&mut self, chain: &mut Chain, target: DVec2, params: &SolveParams) -> SolveReport {
        self.prepare(chain, target);
        let mut iterations = 0;
        if let Some(t) = &mut self.trace {
            t.clear();
        }
        self.rec.begin(&self.angles);
        while self.distance() > params.tolerance && iterations < params.max_iterations {
            iterations += 1;
            self.last_pose.clone_from(&self.angles);
            let probes = self.rec.on.then(|| self.probe_values(chain, params.probe));
            let moved = self.iterate(chain, params);
            let d = self.distance();
            if let Some(t) = &mut self.trace {
                t.push(d);
            }
            if let Some(probes) = probes {
                let detail = Detail::Gradient(GradientDetail {
                    gradient: self.grad.clone(),
                    probes,
                    probe: params.probe,
                    how: self.how,
                    step_scale: self.scale,
                    contributions: Vec::new(),
                });
                let hard = params.limits == LimitMode::Hard;
                self.rec
                    .push(chain.joints(), hard, &self.angles, self.obj, d, detail);
            }
            if !moved {
                break;
            }
        }
        if self.angles.iter().all(|a| a.is_finite()) {
            chain.write_angles(&self.angles);
            if iterations > 0 {
                crate::solve::keep_last_step(chain, &self.angles, &self.last_pose);
            }
        }
        let error = (chain.effector() - target).length();
        SolveReport {
            iterations,
            error,
            converged: error <= params.tolerance,
            errors: Default::default(),
        }
    }
}
