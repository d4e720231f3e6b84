//! The gradient method's way out of a pit on a skeleton: kicks from the best pose found, each
//! followed by a new descent (`SolveState::hop`).

use super::*;
use crate::solve::iterations::GradientMove;
use gradient::rms;

/// The hops' kick: each joint's turn is uniform within plus or minus these radians, one scale
/// per hop in turn (small first: the nearest pit).
const HOP_SCALES: [f64; 3] = [0.3, 0.6, 1.0];

/// The hops are tried only when the RMS distance is at most this fraction of the reach (the
/// longest base-to-effector path).
const HOP_NEAR: f64 = 0.01;

/// The hops' stream's seed, the same every solve.
const HOP_SEED: u64 = 0x6b1c_4f0b_a77e_d5e1;

impl SolveState {
    /// Out of a pit: on a tree, effectors that pull against each other can hold the pose where
    /// no step lowers `err` although every target is reachable. When the descent ends there
    /// (off the targets but near them: the RMS distance within [`HOP_NEAR`] of the reach;
    /// iterations left), the pose is kicked: each joint with a target below it turned by a
    /// seeded random amount (uniform within `HOP_SCALES`, cycling, over `1 + stiffness`; hard
    /// limits hold), and the descent starts again from there, its curvature pairs forgotten.
    /// A hop that ends lower in `err` is the new best pose; the next kicks start from the best.
    /// With two iterations left and the best no nearer, the pose goes back to the best (a
    /// `back` iteration). The stream starts from the same seed every solve, so a solve depends
    /// on its input alone (and replays exactly). Near targets that no pose reaches, the hops
    /// take the whole iteration budget.
    pub(super) fn hop(
        &mut self,
        sk: &Skeleton,
        params: &SolveParams,
        mut iterations: usize,
    ) -> usize {
        let hard = params.limits == LimitMode::Hard;
        let max = params.max_iterations;
        if self.act.is_empty() || !self.unmet(&self.fk, params) {
            return iterations;
        }
        // Only a pit near the targets: farther off, the pose is most often the compromise of
        // targets out of reach or pulling apart, which kicks seldom better, at the cost of the
        // whole budget every frame.
        if rms(self.sq_sum(&self.fk), self.total_w) > HOP_NEAR * self.reach {
            return iterations;
        }
        let mut rng = super::SplitMix64::new(HOP_SEED);
        let mut best = (self.angles.clone(), self.obj);
        let mut kicks = 0;
        // A kick and at least one step, and room for the way back.
        while iterations + 3 <= max {
            iterations += 1;
            self.mark();
            self.record_gradient(sk, params.probe);
            let scale = HOP_SCALES[kicks % HOP_SCALES.len()];
            kicks += 1;
            self.trial.clear();
            for (c, (&a, j)) in best.0.iter().zip(sk.joints()).enumerate() {
                let u = 2.0 * rng.unit() - 1.0;
                // A bone with no target below it keeps its angle.
                let (lo, hi) = self.range[c];
                let turn = if lo < hi {
                    scale * u / (1.0 + j.stiffness)
                } else {
                    0.0
                };
                self.trial.push(a + turn);
            }
            self.jump(sk, hard);
            self.push_trace();
            self.memory.clear();
            self.steps.clear();
            self.pending = false;
            self.last_step = 1.0;
            self.small = 0;
            if self.rec.on {
                let d = self.gradient_detail_as(sk, params.probe, GradientMove::Hop);
                self.log(sk, hard, d);
            }
            iterations = self.descend(sk, params, iterations, max - 1);
            if self.obj < best.1 {
                best = (self.angles.clone(), self.obj);
                if !self.unmet(&self.fk, params) {
                    return iterations;
                }
            }
        }
        if self.angles != best.0 {
            iterations += 1;
            self.mark();
            self.record_gradient(sk, params.probe);
            self.trial.clone_from(&best.0);
            self.jump(sk, hard);
            self.push_trace();
            if self.rec.on {
                let d = self.gradient_detail_as(sk, params.probe, GradientMove::Back);
                self.log(sk, hard, d);
            }
        }
        iterations
    }

    /// When recording, the gradient at the current pose (a kick's record shows the gradient
    /// at the pose it jumps from, as every record does).
    fn record_gradient(&mut self, sk: &Skeleton, probe: f64) {
        if self.rec.on {
            self.compute_gradient(sk, probe);
        }
    }

    /// Moves the pose to the one in `trial` as a step from the current pose, `a + (t - a)`
    /// (clamped when `hard`), so that the recorded step replays to it exactly (the jump's
    /// landing may differ from `trial` in the last place), with its positions and `err`.
    pub(super) fn jump(&mut self, sk: &Skeleton, hard: bool) {
        if self.fence.on {
            // Among obstacles, as far along the straight way to it as the fence lets.
            for ((t, &a), j) in self.trial.iter_mut().zip(&self.angles).zip(sk.joints()) {
                let x = a + (*t - a);
                *t = if hard { clamp_joint(j, x) } else { x };
            }
            self.trial_fk.run(sk, &self.trial, directions);
            self.fence
                .keep_free(sk, &self.angles, &mut self.trial, &mut self.trial_fk);
            self.accept_trial();
            self.obj = self.err_of(self.sq_sum(&self.fk), sk.joints(), &self.angles);
            return;
        }
        for ((a, &t), j) in self.angles.iter_mut().zip(&self.trial).zip(sk.joints()) {
            let x = *a + (t - *a);
            *a = if hard { clamp_joint(j, x) } else { x };
        }
        self.fk.run(sk, &self.angles, directions);
        self.obj = self.err_of(self.sq_sum(&self.fk), sk.joints(), &self.angles);
    }
}
