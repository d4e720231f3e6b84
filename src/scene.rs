//! A scene is what both front ends step and draw: the chain, its solver and parameters, the
//! target, and a short per-frame history of the error. [`Scene::step`] is the one entry the
//! window and the headless renderer call, once per frame, each solve starting from the pose the
//! previous frame left.

use std::collections::VecDeque;

use glam::DVec2;

use crate::chain::Chain;
use crate::error::Error;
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
            },
            history: VecDeque::with_capacity(HISTORY),
        }
    }

    /// Solves toward `target` from the current pose and advances the frame counter. A
    /// non-finite target is an error and changes nothing.
    pub fn step(&mut self, target: DVec2) -> Result<SolveReport, Error> {
        let report = self.solver.solve(&mut self.chain, target, &self.params)?;
        self.target = target;
        self.last = report;
        self.frame += 1;
        if self.history.len() == HISTORY {
            self.history.pop_front();
        }
        self.history.push_back(report.error);
        Ok(report)
    }

    /// The chain in its current pose.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// The chain, to edit between frames (its own methods keep it valid; the history of
    /// solved frames is unchanged).
    pub fn chain_mut(&mut self) -> &mut Chain {
        &mut self.chain
    }

    /// The solver's parameters.
    pub fn params(&self) -> SolveParams {
        self.params
    }

    /// Changes the solver's parameters between frames; invalid ones are an error and change
    /// nothing.
    pub fn set_params(&mut self, params: SolveParams) -> Result<(), Error> {
        params.validate()?;
        self.params = params;
        Ok(())
    }

    /// Switches the solver; the pose stays.
    pub fn set_solver(&mut self, kind: SolverKind) {
        self.solver = Solver::new(kind);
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
    pub fn last_report(&self) -> SolveReport {
        self.last
    }

    /// The error (pixels) of the last frames, oldest first, at most [`HISTORY`].
    pub fn history(&self) -> &VecDeque<f64> {
        &self.history
    }
}

/// Copies of `first`, one per solver in [`SolverKind::ALL`] order (the comparison mode).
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
    skeleton: crate::skeleton::Skeleton,
    params: SolveParams,
    solver: crate::solve::SkeletonSolver,
    targets: Vec<Option<DVec2>>,
    frame: u64,
    last: crate::solve::SkeletonReport,
    history: VecDeque<f64>,
}

impl SkeletonScene {
    /// A scene at frame 0: every effector free.
    pub fn new(skeleton: crate::skeleton::Skeleton, kind: SolverKind, params: SolveParams) -> Self {
        let n = skeleton.effectors().len();
        Self {
            skeleton,
            params,
            solver: crate::solve::SkeletonSolver::new(kind),
            targets: vec![None; n],
            frame: 0,
            last: crate::solve::SkeletonReport {
                iterations: 0,
                errors: vec![None; n],
                error: 0.0,
                converged: true,
            },
            history: VecDeque::with_capacity(HISTORY),
        }
    }

    /// One frame: solve toward `targets` from the current pose.
    pub fn step(
        &mut self,
        targets: &[Option<DVec2>],
    ) -> Result<&crate::solve::SkeletonReport, Error> {
        let report = self
            .solver
            .solve(&mut self.skeleton, targets, &self.params)?;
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
    pub fn skeleton(&self) -> &crate::skeleton::Skeleton {
        &self.skeleton
    }

    /// The skeleton, to edit (its pose, weights).
    pub fn skeleton_mut(&mut self) -> &mut crate::skeleton::Skeleton {
        &mut self.skeleton
    }

    /// The targets of the last frame, per effector.
    pub fn targets(&self) -> &[Option<DVec2>] {
        &self.targets
    }

    /// The last frame's report.
    pub fn last_report(&self) -> &crate::solve::SkeletonReport {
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
        self.solver = crate::solve::SkeletonSolver::new(kind);
    }
}
