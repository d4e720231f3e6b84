//! A scene is what both front ends step and draw: the body (a chain or a skeleton), its solver
//! and parameters, the targets, and a short per-frame history of the error. [`Scene::step`]
//! (one target, a chain's) and [`Scene::step_all`] (one per effector) are the entries the
//! window, the web page and the headless renderer call, once per frame, each solve starting
//! from the pose the previous frame left.

use std::collections::VecDeque;

use glam::DVec2;

use crate::error::Error;
use crate::model::Skeleton;
use crate::solve::{SolveParams, SolveReport, Solver, SolverKind};

/// Frames of error history kept for the plot.
pub const HISTORY: usize = 240;

/// Body, solver and targets, stepped one frame at a time.
#[derive(Debug)]
pub struct Scene {
    body: Skeleton,
    params: SolveParams,
    solver: Solver,
    /// The targets of the last frame, per effector (the one list of every body; a chain's is
    /// its one effector's).
    targets: Vec<Option<DVec2>>,
    /// What [`Scene::target`] shows while the first effector has no target: at first the
    /// effector itself.
    rest: DVec2,
    frame: u64,
    last: SolveReport,
    history: VecDeque<f32>,
    /// The pose before the last solve that took iterations, and its targets (empty once the
    /// body was edited since).
    before: Vec<f64>,
    /// The bones' lengths before that solve when some bone slides (empty otherwise).
    before_lengths: Vec<f64>,
    explain_targets: Vec<Option<DVec2>>,
    spare: Vec<f64>,
    /// [`Scene::step`]'s list of targets.
    one: Vec<Option<DVec2>>,
    /// The effector the user moves (the window's active one), drawn so it stands out.
    active: Option<usize>,
    /// The angle goals of the last frame, degrees, per effector (empty: none), those of the
    /// solve to explain, and the radians of a solve.
    angles: Vec<Option<f64>>,
    explain_angles: Vec<Option<f64>>,
    radians: Vec<Option<f64>>,
}

/// Field by field as the derive would, each through one helper per type that is not inlined
/// (see the solver's state): the same clone in less of the page's module.
impl Clone for Scene {
    fn clone(&self) -> Self {
        #[inline(never)]
        fn c<T: Clone>(x: &T) -> T {
            x.clone()
        }
        Self {
            body: c(&self.body),
            params: self.params,
            solver: c(&self.solver),
            targets: c(&self.targets),
            rest: self.rest,
            frame: self.frame,
            last: c(&self.last),
            history: c(&self.history),
            before: c(&self.before),
            before_lengths: c(&self.before_lengths),
            explain_targets: c(&self.explain_targets),
            spare: c(&self.spare),
            one: c(&self.one),
            active: self.active,
            angles: c(&self.angles),
            explain_angles: c(&self.explain_angles),
            radians: c(&self.radians),
        }
    }
}

/// A scene's last solve, solved again with every iteration recorded (see
/// [`crate::iterations`]): what the window's step mode and the iteration views draw.
#[derive(Debug, Clone, PartialEq)]
pub struct Explained {
    /// The pose before the solve.
    pub start: Vec<f64>,
    /// The bones' lengths before the solve when some bone slides (empty otherwise).
    pub start_lengths: Vec<f64>,
    /// Its iterations.
    pub iterations: Vec<crate::solve::Iteration>,
    /// Its target when the body has one effector (NaN for several).
    pub target: DVec2,
    /// Its solver.
    pub kind: SolverKind,
}

impl Explained {
    /// The pose after `k` iterations (0: the start; past the last: the last).
    pub fn pose(&self, k: usize) -> &[f64] {
        match k.min(self.iterations.len()) {
            0 => &self.start,
            k => &self.iterations[k - 1].angles,
        }
    }

    /// The bones' lengths after `k` iterations when some bone slides (empty otherwise).
    pub fn lengths(&self, k: usize) -> &[f64] {
        match k.min(self.iterations.len()) {
            0 => &self.start_lengths,
            k => &self.iterations[k - 1].lengths,
        }
    }
}

impl Scene {
    /// A scene at frame 0: every effector free, the target the (first) effector.
    pub fn new(mut body: Skeleton, kind: SolverKind, params: SolveParams) -> Self {
        // A rest weight without a rest pose pulls toward the pose the scene starts in.
        if params.rest_weight > 0.0 {
            body.rest_from_start();
        }
        let rest = body.effector();
        let n = body.effectors().len();
        Self {
            body,
            params,
            solver: Solver::new(kind),
            targets: vec![None; n],
            rest,
            frame: 0,
            last: SolveReport {
                iterations: 0,
                error: 0.0,
                converged: true,
                errors: vec![None; n].into(),
                angle_errors: Vec::new(),
                stretch: Vec::new(),
                restarts: 0,
            },
            history: VecDeque::with_capacity(HISTORY),
            before: Vec::new(),
            before_lengths: Vec::new(),
            explain_targets: Vec::new(),
            spare: Vec::new(),
            one: Vec::new(),
            active: None,
            angles: Vec::new(),
            explain_angles: Vec::new(),
            radians: Vec::new(),
        }
    }

    /// One frame toward `target`, the first effector's (a chain's only one; any others free),
    /// from the current pose: [`Scene::step_all`] with that one target. A non-finite target is
    /// an error and changes nothing.
    pub fn step(&mut self, target: DVec2) -> Result<&SolveReport, Error> {
        let mut one = std::mem::take(&mut self.one);
        one.clear();
        one.resize(self.body.effectors().len(), None);
        one[0] = Some(target);
        let r = self.solve_frame(&one, &[]).map(|_| ());
        self.one = one;
        r.map(|()| &self.last)
    }

    /// One frame toward `targets`, one per effector in [`Skeleton::effectors`] order (`None`:
    /// free), from the current pose. A bad target list is an error and changes nothing.
    pub fn step_all(&mut self, targets: &[Option<DVec2>]) -> Result<&SolveReport, Error> {
        self.solve_frame(targets, &[])
    }

    /// [`Scene::step_all`] with angle goals: `angles` empty (none) or one per effector, the
    /// direction its bone should take in **degrees** (as files and the window give them:
    /// a recording replays them exactly), `None` for none; see [`Solver::solve_goals`].
    pub fn step_goals(
        &mut self,
        targets: &[Option<DVec2>],
        angles: &[Option<f64>],
    ) -> Result<&SolveReport, Error> {
        self.solve_frame(targets, angles)
    }

    fn solve_frame(
        &mut self,
        targets: &[Option<DVec2>],
        angles: &[Option<f64>],
    ) -> Result<&SolveReport, Error> {
        let mut before = std::mem::take(&mut self.spare);
        self.body.angles_into(&mut before);
        let lengths = if self.body.slides() {
            self.body.lengths()
        } else {
            Vec::new()
        };
        self.radians.clear();
        self.radians
            .extend(angles.iter().map(|a| a.map(f64::to_radians)));
        let report = self
            .solver
            .solve_goals(&mut self.body, targets, &self.radians, &self.params);
        match report {
            // The last solve that moved is the one to explain: later ones that took no
            // iterations left the pose as it was.
            Ok(ref r) if r.iterations > 0 => {
                self.spare = std::mem::replace(&mut self.before, before);
                self.before_lengths = lengths;
                self.explain_targets.clear();
                self.explain_targets.extend_from_slice(targets);
                self.explain_angles.clear();
                self.explain_angles.extend_from_slice(&self.radians);
            }
            _ => self.spare = before,
        }
        let report = report?;
        self.targets.clear();
        self.targets.extend_from_slice(targets);
        self.angles.clear();
        if angles.iter().any(Option::is_some) {
            self.angles.extend_from_slice(angles);
        }
        self.frame += 1;
        if self.history.len() == HISTORY {
            self.history.pop_front();
        }
        self.history.push_back(report.error as f32);
        self.last = report;
        Ok(&self.last)
    }

    /// Puts back what a scene drew (a shared link's, see `app::link`): the frames stepped, the
    /// last report, the error history (oldest first, at most [`HISTORY`] kept) and the last
    /// frame's target and targets. The body and the solver stay.
    pub fn restore_shown(
        &mut self,
        frame: u64,
        last: SolveReport,
        history: &[f32],
        target: DVec2,
        targets: Vec<Option<DVec2>>,
    ) {
        self.frame = frame;
        self.last = last;
        let keep = history.len().saturating_sub(HISTORY);
        self.history = history[keep..].iter().copied().collect();
        self.rest = target;
        self.targets = targets;
        self.before.clear();
    }

    /// Puts back the last frame's angle goals (degrees) and their errors (radians), as
    /// [`Scene::restore_shown`] puts back the rest; lists of another length than the
    /// effectors (but empty), or angles that are not finite, are an error.
    pub fn restore_angles(
        &mut self,
        angles: Vec<Option<f64>>,
        errors: Vec<Option<f64>>,
    ) -> Result<(), Error> {
        let n = self.body.effectors().len();
        for v in [&angles, &errors] {
            if !(v.is_empty() || v.len() == n) {
                return Err(Error::CountMismatch {
                    what: "angle goals (one per effector, None for none)".into(),
                    expected: n,
                    got: v.len(),
                });
            }
            if let Some(&a) = v.iter().flatten().find(|a| !a.is_finite()) {
                return Err(Error::BadParam {
                    name: "angle goal",
                    value: a,
                    reason: "must be a finite number".into(),
                });
            }
        }
        self.angles = angles;
        self.last.angle_errors = errors;
        Ok(())
    }

    /// The body in its current pose.
    pub fn body(&self) -> &Skeleton {
        &self.body
    }

    /// The body, to edit between frames (its own methods keep it valid; the history of
    /// solved frames is unchanged).
    pub fn body_mut(&mut self) -> &mut Skeleton {
        self.before.clear();
        &mut self.body
    }

    /// The last solve that took iterations, again, from the pose before it, with every
    /// iteration recorded (the solves after it took none, so it ends in the current pose);
    /// `None` before any such solve or after an edit of the body (or of the parameters or
    /// the solver). Its last pose is the body's (a chain's unlimited joint's angle taken into
    /// one turn).
    pub fn explain_last(&self) -> Option<Explained> {
        if self.before.len() != self.body.len() {
            return None;
        }
        let mut body = self.body.clone();
        body.write_solved(&self.before);
        body.set_slid_lengths(&self.before_lengths);
        let mut solver = Solver::new(self.solver.kind());
        solver.set_recording(true);
        let (targets, angles) = (&self.explain_targets, &self.explain_angles);
        solver
            .solve_goals(&mut body, targets, angles, &self.params)
            .ok()?;
        Some(Explained {
            start: self.before.clone(),
            start_lengths: self.before_lengths.clone(),
            iterations: solver.iterations().to_vec(),
            target: match self.explain_targets.as_slice() {
                [Some(t)] => *t,
                _ => DVec2::NAN,
            },
            kind: self.solver.kind(),
        })
    }

    /// The error landscape of the last solve's `err` over two joints (the second below the
    /// first, canonical), the other joints held in the current pose, stiffness measured from
    /// the pose before the solve; `size` samples per side.
    pub fn landscape(
        &self,
        joints: (usize, usize),
        size: usize,
    ) -> Result<crate::landscape::Landscape, Error> {
        let solved = self.before.len() == self.body.len();
        let start = if solved {
            self.before.clone()
        } else {
            self.body.angles()
        };
        let targets = if solved {
            &self.explain_targets
        } else {
            &self.targets
        };
        crate::landscape::error_landscape_among(
            &self.body,
            &start,
            targets,
            joints,
            size,
            self.params.clearance,
        )
    }

    /// A copy of the scene with the body in `angles` and its sliding bones at `lengths` (a
    /// pose of one of its solve's iterations, canonical order; `lengths` empty: as they are),
    /// to draw; the history and the reports stay.
    pub fn posed(&self, angles: &[f64], lengths: &[f64]) -> Scene {
        let mut s = self.clone();
        if angles.len() == s.body.len() && angles.iter().all(|a| a.is_finite()) {
            s.body.write_solved(angles);
        }
        s.body.set_slid_lengths(lengths);
        s
    }

    /// The solver's parameters.
    pub fn params(&self) -> SolveParams {
        self.params
    }

    /// Changes the solver's parameters between frames; invalid ones are an error and change
    /// nothing.
    pub fn set_params(&mut self, params: SolveParams) -> Result<(), Error> {
        params.validate()?;
        if params != self.params {
            self.before.clear();
        }
        if params.rest_weight > 0.0 {
            self.body.rest_from_start();
        }
        self.params = params;
        Ok(())
    }

    /// Switches the solver; the pose stays.
    pub fn set_solver(&mut self, kind: SolverKind) {
        self.solver = Solver::new(kind);
        self.before.clear();
    }

    /// The solver kind.
    pub fn solver_kind(&self) -> SolverKind {
        self.solver.kind()
    }

    /// The first effector's target in the last frame (a chain's one target); while it has
    /// none, where it was last shown (at first the effector itself).
    pub fn target(&self) -> DVec2 {
        self.targets.first().copied().flatten().unwrap_or(self.rest)
    }

    /// The targets of the last frame, per effector.
    pub fn targets(&self) -> &[Option<DVec2>] {
        &self.targets
    }

    /// The angle goals of the last frame, degrees, per effector; empty when it had none.
    pub fn angles(&self) -> &[Option<f64>] {
        &self.angles
    }

    /// Index of the frame last stepped: 0 after the first step (and before any).
    pub fn frame(&self) -> u64 {
        self.frame.saturating_sub(1)
    }

    /// Frames stepped.
    pub fn frames_stepped(&self) -> u64 {
        self.frame
    }

    /// What the last solve did.
    pub fn last_report(&self) -> &SolveReport {
        &self.last
    }

    /// The error (pixels) of the last frames, oldest first, at most [`HISTORY`]: the largest
    /// of an effector with a target.
    pub fn history(&self) -> &VecDeque<f32> {
        &self.history
    }

    /// The effector the user moves (in [`Skeleton::effectors`] order), if any: the window's
    /// active one, a recording's; drawn ringed, its path to the base highlighted, first in
    /// the HUD. It changes no solve.
    pub fn active(&self) -> Option<usize> {
        self.active
    }

    /// Sets the effector the user moves; an index past the effectors is none.
    pub fn set_active(&mut self, effector: Option<usize>) {
        self.active = effector.filter(|&e| e < self.body.effectors().len());
    }
}

/// Copies of `first`, one per solver in [`SolverKind::ALL`] order (the comparison mode).
#[cfg(feature = "app")]
pub(crate) fn one_per_solver<S: Clone>(first: &S, set: impl Fn(&mut S, SolverKind)) -> Vec<S> {
    SolverKind::ALL
        .iter()
        .map(|&k| {
            let mut s = first.clone();
            set(&mut s, k);
            s
        })
        .collect()
}
