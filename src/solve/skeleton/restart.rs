//! Seeded restarts, once for every method (`SolveParams::restarts`): a run that ends off
//! targets that may be reachable starts again from a pose drawn within the limits, and the
//! solve keeps the best pose its runs found.
//!
//! - **When:** some goal is unmet and may be met: an angle goal, a bone that slides, or a
//!   point target inside its path's annulus (between the longest bone less the rest and the
//!   path's length). A chain settled straight toward a target out of its reach starts no
//!   restart, nor does a converged one.
//! - **The draw:** each joint with a target below it uniform within its limits (a full turn
//!   without), the others kept; among obstacles a pose that is not free is drawn again (up
//!   to [`DRAWS`] times; then the restarts end). The stream is the crate's SplitMix64 seeded
//!   from the targets and the start pose, so the same input gives the same output bit for bit.
//! - **The run:** the method again, from the drawn pose as a new start (its stiffness and the
//!   genetic algorithm's kept pose are the drawn pose's), with the whole iteration limit.
//! - **The best:** a run that meets every goal ends the restarts; else the lowest
//!   `sum w d^2` is kept, and the pose goes back to it at the end (a `back` record).
//! - **The budget:** a deadline (the bench's `--budget-ms`, [`crate::Solver::set_deadline`])
//!   starts no restart once passed; it is the one part of a solve that depends on the
//!   machine, and no solve but the bench's has one.
//!
//! A restart's jump is a new start, not a motion, and is recorded as one iteration
//! ([`Detail::Restart`]) whose step replays it.

use super::*;
use crate::solve::iterations::RestartDetail;

/// Draws of a restart's pose among obstacles before the restarts end for want of a free one.
const DRAWS: usize = 16;

/// The restarts' stream's seed before the targets and the start pose are mixed in.
const RESTART_SEED: u64 = 0x7e57_a27c_d1a6_0b5d;

impl SolveState {
    /// After the first run of `kind` (which took `iterations`): the restarts, and the
    /// iterations of the whole solve (each restart's jump, and a return to the best, one
    /// each). Sets `restarts_used`.
    pub(super) fn restart(
        &mut self,
        kind: SolverKind,
        sk: &mut Skeleton,
        params: &SolveParams,
        mut iterations: usize,
    ) -> usize {
        self.restarts_used = 0;
        if params.restarts == 0 || !self.may_restart(sk, params) {
            return iterations;
        }
        let hard = !(kind == SolverKind::Gradient && params.limits == LimitMode::Soft);
        let mut rng = SplitMix64::new(self.restart_seed());
        let first_start = self.start.clone();
        let lengths = |sk: &Skeleton, on: bool| if on { sk.lengths() } else { Vec::new() };
        let mut best = (
            self.angles.clone(),
            lengths(sk, self.sliding),
            self.sq_sum(&self.fk),
            0,
        );
        for r in 1..=params.restarts {
            if self
                .deadline
                .is_some_and(|d| std::time::Instant::now() >= d)
            {
                break;
            }
            if !self.draw(sk, &mut rng, hard) {
                break;
            }
            self.restarts_used = r;
            iterations += 1;
            self.mark();
            self.accept_trial();
            self.start.clone_from(&self.angles);
            self.push_trace();
            if self.rec.on {
                let d = Detail::Restart(RestartDetail {
                    restart: r,
                    back: false,
                });
                self.log(sk, hard, d);
            }
            self.begin_run(sk);
            iterations += self.run_sliding(kind, sk, params);
            self.fk.run(sk, &self.angles, directions);
            let s2 = self.sq_sum(&self.fk);
            if !self.unmet(&self.fk, params) {
                self.start = first_start;
                return iterations;
            }
            if s2 < best.2 {
                best = (self.angles.clone(), lengths(sk, self.sliding), s2, r);
            }
        }
        if self.angles != best.0 || (self.sliding && sk.lengths() != best.1) {
            iterations += 1;
            self.mark();
            if self.sliding {
                sk.set_slid_lengths(&best.1);
                if self.rec.on {
                    self.rec.lengths.clone_from(&best.1);
                }
            }
            self.trial.clone_from(&best.0);
            self.as_one_step(sk, hard);
            self.accept_trial();
            self.push_trace();
            if self.rec.on {
                let d = Detail::Restart(RestartDetail {
                    restart: best.3,
                    back: true,
                });
                self.log(sk, hard, d);
            }
        }
        self.start = first_start;
        iterations
    }

    /// Whether a restart may help: some goal unmet, and it an angle goal, a sliding body's,
    /// or a point target inside its path's annulus.
    fn may_restart(&self, sk: &Skeleton, params: &SolveParams) -> bool {
        let joints = sk.joints();
        let parents = sk.parents();
        let base = sk.base();
        self.act.iter().any(|a| {
            if a.angle {
                return wrap(self.fk.abs[a.bone] - a.theta).abs() > params.angle_tolerance;
            }
            if (self.fk.tip[a.bone] - a.target).length() <= params.tolerance {
                return false;
            }
            if self.sliding {
                return true;
            }
            let path = std::iter::successors(Some(a.bone), |&c| parents[c]);
            let (inner, outer) = annulus(path.map(|c| joints[c].length));
            let d = (a.target - base).length();
            // Beyond by more than rounding: a target on the rim is within reach.
            d <= outer * (1.0 + 1e-9) && d >= inner * (1.0 - 1e-9)
        })
    }

    /// The restarts' seed: the targets' and the start pose's bits mixed in turn.
    fn restart_seed(&self) -> u64 {
        let mut h = RESTART_SEED;
        let mut mix = |x: u64| h = SplitMix64::new(h ^ x).next_u64();
        for a in &self.act {
            mix(a.target.x.to_bits());
            mix(a.target.y.to_bits());
            mix(a.theta.to_bits());
        }
        for s in &self.start {
            mix(s.to_bits());
        }
        h
    }

    /// `trial` made one step from the current pose, `a + (t - a)` (clamped when `hard`), so
    /// that the jump's record replays to it exactly (it may differ from `t` in the last
    /// place), with its positions in `trial_fk`.
    fn as_one_step(&mut self, sk: &Skeleton, hard: bool) {
        for ((t, &a), j) in self.trial.iter_mut().zip(&self.angles).zip(sk.joints()) {
            let x = a + (*t - a);
            *t = if hard { clamp_joint(j, x) } else { x };
        }
        self.trial_fk.run(sk, &self.trial, directions);
    }

    /// Draws a restart's pose into `trial` (and `trial_fk`), one step from the current pose
    /// (see [`SolveState::as_one_step`]): false when, among obstacles, no draw of [`DRAWS`]
    /// was free.
    fn draw(&mut self, sk: &Skeleton, rng: &mut SplitMix64, hard: bool) -> bool {
        use std::f64::consts::PI;
        for _ in 0..DRAWS {
            self.trial.clear();
            for (c, (j, &a)) in sk.joints().iter().zip(&self.angles).enumerate() {
                let (lo, hi) = self.range[c];
                let u = rng.unit();
                self.trial.push(match j.limits {
                    _ if lo >= hi => a,
                    Some(l) => l.clamp(l.min + u * (l.max - l.min)),
                    None => PI * (2.0 * u - 1.0),
                });
            }
            self.as_one_step(sk, hard);
            if !self.fence.on || self.fence.free(sk, &self.trial_fk) {
                return true;
            }
        }
        false
    }
}
