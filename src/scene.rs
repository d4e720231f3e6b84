//! A scene is what both front ends step and draw: the chain, its solver and parameters, the
//! target, and a short per-frame history of the error. [`Scene::step`] is the one entry the
//! window and the headless renderer call, once per frame, each solve starting from the pose the
//! previous frame left.

use std::collections::VecDeque;

use glam::DVec2;

use crate::error::Error;
use crate::model::Chain;
use crate::solve::{SolveParams, SolveReport, Solver, SolverKind};

/// Frames of error history kept for the plot.
pub const HISTORY: usize = 240;

/// Chain, solver and target, stepped one frame at a time.
#[derive(Debug, Clone)]
pub struct Scene {
    chain: Chain,
    params: SolveParams,
    solver: Solver,
    target: DVec2,
    frame: u64,
    last: SolveReport,
    history: VecDeque<f64>,
    /// The pose before the last solve that took iterations, and its target (empty once the
    /// chain was edited since).
    before: Vec<f64>,
    explain_target: DVec2,
    spare: Vec<f64>,
}

/// A scene's last solve, solved again with every iteration recorded (see
/// [`crate::iterations`]): what the window's step mode and the iteration views draw.
#[derive(Debug, Clone, PartialEq)]
pub struct Explained {
    /// The pose before the solve.
    pub start: Vec<f64>,
    /// Its iterations.
    pub iterations: Vec<crate::solve::Iteration>,
    /// Its target.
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
}

impl Scene {
    /// A scene at frame 0 whose target is the chain's effector (nothing to solve yet).
    pub fn new(chain: Chain, kind: SolverKind, params: SolveParams) -> Self {
        let target = chain.effector();
        Self {
            chain,
            params,
            solver: Solver::new(kind),
            target,
            frame: 0,
            last: SolveReport {
                iterations: 0,
                error: 0.0,
                converged: true,
                errors: vec![Some(0.0)],
            },
            history: VecDeque::with_capacity(HISTORY),
            before: Vec::new(),
            explain_target: DVec2::NAN,
            spare: Vec::new(),
        }
    }

    /// Solves toward `target` from the current pose and advances the frame counter. A
    /// non-finite target is an error and changes nothing.
    pub fn step(&mut self, target: DVec2) -> Result<&SolveReport, Error> {
        let mut before = std::mem::take(&mut self.spare);
        self.chain.angles_into(&mut before);
        let report = self.solver.solve(&mut self.chain, target, &self.params);
        match report {
            // The last solve that moved is the one to explain: later ones that took no
            // iterations left the pose as it was.
            Ok(ref r) if r.iterations > 0 => {
                self.spare = std::mem::replace(&mut self.before, before);
                self.explain_target = target;
            }
            _ => self.spare = before,
        }
        let report = report?;
        self.target = target;
        self.frame += 1;
        if self.history.len() == HISTORY {
            self.history.pop_front();
        }
        self.history.push_back(report.error);
        self.last = report;
        Ok(&self.last)
    }

    /// The chain in its current pose.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// The chain, to edit between frames (its own methods keep it valid; the history of
    /// solved frames is unchanged).
    pub fn chain_mut(&mut self) -> &mut Chain {
        self.before.clear();
        &mut self.chain
    }

    /// The last solve that took iterations, again, from the pose before it, with every
    /// iteration recorded (the solves after it took none, so it ends in the current pose);
    /// `None` before any such solve or after an edit of the chain (or of the parameters or
    /// the solver). Its last pose is the chain's (an unlimited joint's angle taken into one
    /// turn).
    pub fn explain_last(&self) -> Option<Explained> {
        if self.before.len() != self.chain.len() {
            return None;
        }
        let mut chain = self.chain.clone();
        chain.write_angles(&self.before);
        let mut solver = Solver::new(self.solver.kind());
        solver.set_recording(true);
        solver
            .solve(&mut chain, self.explain_target, &self.params)
            .ok()?;
        Some(Explained {
            start: self.before.clone(),
            iterations: solver.iterations().to_vec(),
            target: self.explain_target,
            kind: self.solver.kind(),
        })
    }

    /// The error landscape of the last solve's `err` over `joints`, the chain's other joints
    /// held in the current pose, stiffness measured from the pose before the solve; `size`
    /// samples per side.
    pub fn landscape(
        &self,
        joints: (usize, usize),
        size: usize,
    ) -> Result<crate::landscape::Landscape, Error> {
        let start = if self.before.len() == self.chain.len() {
            self.before.clone()
        } else {
            self.chain.angles()
        };
        let target = if self.before.len() == self.chain.len() {
            self.explain_target
        } else {
            self.target
        };
        crate::landscape::chain_landscape(&self.chain, &start, target, joints, size)
    }

    /// A copy of the scene with the chain in `angles` (a pose of one of its solve's
    /// iterations), to draw; the history and the reports stay.
    pub fn posed(&self, angles: &[f64]) -> Scene {
        let mut s = self.clone();
        if angles.len() == s.chain.len() && angles.iter().all(|a| a.is_finite()) {
            s.chain.write_angles(angles);
        }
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

    /// The target of the last step.
    pub fn target(&self) -> DVec2 {
        self.target
    }

    /// Index of the frame last stepped: 0 after the first step (and before any).
    pub fn frame(&self) -> u64 {
        self.frame.saturating_sub(1)
    }

    /// What the last solve did.
    pub fn last_report(&self) -> &SolveReport {
        &self.last
    }

    /// The error (pixels) of the last frames, oldest first, at most [`HISTORY`].
    pub fn history(&self) -> &VecDeque<f64> {
        &self.history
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

/// A skeleton's scene: the skeleton, its solver and parameters, one target per effector (in
/// [`crate::Skeleton::effectors`] order, `None`: free), and the history of the largest error.
#[derive(Debug, Clone)]
pub struct SkeletonScene {
    skeleton: crate::model::Skeleton,
    params: SolveParams,
    solver: crate::solve::Solver,
    targets: Vec<Option<DVec2>>,
    frame: u64,
    last: crate::solve::SolveReport,
    history: VecDeque<f64>,
    /// The pose before the last solve that took iterations (canonical), and its targets.
    before: Vec<f64>,
    explain_targets: Vec<Option<DVec2>>,
}

impl SkeletonScene {
    /// A scene at frame 0: every effector free.
    pub fn new(skeleton: crate::model::Skeleton, kind: SolverKind, params: SolveParams) -> Self {
        let n = skeleton.effectors().len();
        Self {
            skeleton,
            params,
            solver: crate::solve::Solver::new(kind),
            targets: vec![None; n],
            frame: 0,
            last: crate::solve::SolveReport {
                iterations: 0,
                errors: vec![None; n],
                error: 0.0,
                converged: true,
            },
            history: VecDeque::with_capacity(HISTORY),
            before: Vec::new(),
            explain_targets: Vec::new(),
        }
    }

    /// One frame: solve toward `targets` from the current pose.
    pub fn step(&mut self, targets: &[Option<DVec2>]) -> Result<&crate::solve::SolveReport, Error> {
        let before = self.skeleton.angles();
        let report = self
            .solver
            .solve_all(&mut self.skeleton, targets, &self.params)?;
        if report.iterations > 0 {
            self.before = before;
            self.explain_targets.clear();
            self.explain_targets.extend_from_slice(targets);
        }
        self.targets.clear();
        self.targets.extend_from_slice(targets);
        self.last = report;
        self.frame += 1;
        if self.history.len() == HISTORY {
            self.history.pop_front();
        }
        self.history.push_back(self.last.error);
        Ok(&self.last)
    }

    /// The skeleton.
    pub fn skeleton(&self) -> &crate::model::Skeleton {
        &self.skeleton
    }

    /// The skeleton, to edit (its pose, weights).
    pub fn skeleton_mut(&mut self) -> &mut crate::model::Skeleton {
        self.before.clear();
        &mut self.skeleton
    }

    /// The last solve that took iterations, again, with every iteration recorded (poses in
    /// canonical order); `None` before one or after an edit.
    pub fn explain_last(&self) -> Option<Explained> {
        if self.before.len() != self.skeleton.len() {
            return None;
        }
        let mut sk = self.skeleton.clone();
        sk.write_settled(&self.before);
        let mut solver = crate::solve::Solver::new(self.solver.kind());
        solver.set_recording(true);
        solver
            .solve_all(&mut sk, &self.explain_targets, &self.params)
            .ok()?;
        Some(Explained {
            start: self.before.clone(),
            iterations: solver.iterations().to_vec(),
            target: DVec2::NAN,
            kind: self.solver.kind(),
        })
    }

    /// The error landscape of the last solve's `err` over two bones (the second below the
    /// first, canonical), the other bones held in the current pose.
    pub fn landscape(
        &self,
        joints: (usize, usize),
        size: usize,
    ) -> Result<crate::landscape::Landscape, Error> {
        let (start, targets) = if self.before.len() == self.skeleton.len() {
            (self.before.clone(), self.explain_targets.clone())
        } else {
            (self.skeleton.angles(), self.targets.clone())
        };
        crate::landscape::skeleton_landscape(&self.skeleton, &start, &targets, joints, size)
    }

    /// A copy with the skeleton in `angles` (canonical), to draw.
    pub fn posed(&self, angles: &[f64]) -> SkeletonScene {
        let mut s = self.clone();
        if angles.len() == s.skeleton.len() && angles.iter().all(|a| a.is_finite()) {
            s.skeleton.write_settled(angles);
        }
        s
    }

    /// The targets of the last frame, per effector.
    pub fn targets(&self) -> &[Option<DVec2>] {
        &self.targets
    }

    /// The last frame's report.
    pub fn last_report(&self) -> &crate::solve::SolveReport {
        &self.last
    }

    /// Frames stepped.
    pub fn frame(&self) -> u64 {
        self.frame
    }

    /// The largest error of the last [`HISTORY`] frames.
    pub fn history(&self) -> &VecDeque<f64> {
        &self.history
    }

    /// The parameters.
    pub fn params(&self) -> SolveParams {
        self.params
    }

    /// Which solver.
    pub fn solver_kind(&self) -> SolverKind {
        self.solver.kind()
    }

    /// Changes the solver (the pose stays).
    pub fn set_solver(&mut self, kind: SolverKind) {
        self.solver = crate::solve::Solver::new(kind);
        self.before.clear();
    }
}
