//! Damped least squares (Levenberg-Marquardt): the step `dq = W^-1 J^T (J W^-1 J^T + l^2 I)^-1 e`
//! solves the linearised problem in the norm weighted by `W = diag(1 + stiffness)`, so a stiff
//! joint takes a smaller share of every step. With one 2D effector `J W^-1 J^T` is 2x2, so an
//! iteration is O(n). The damping `l` adapts: halved after a step that brings the effector
//! closer, quadrupled and retried after one that does not.
//!
//! Limits (always hard): a joint at a limit that the step would push further out is dropped
//! from the step, which is solved again without it; what remains is projected into the limits.

use glam::DVec2;

use super::iterations::{Detail, DlsDetail};
use super::{
    ChainMethod, Run, SETTLE_PX, SolveParams, SolveReport, clamp_joint, distance, forward,
};
use crate::model::Chain;

/// Largest turn of one joint in one step, radians.
const MAX_TURN: f64 = 1.0;

/// The largest share of a step's move at the effector that its second-order correction may
/// make (Transtrum and Sethna's 0.75).
const ACCEL_SHARE: f64 = 0.75;

/// Scratch state of the DLS solver.
#[derive(Debug, Clone, Default)]
pub struct DlsSolver {
    /// The pose, positions, fold and trace every position-based solver keeps.
    pub(crate) run: Run,
    trial: Vec<f64>,
    trial_pos: Vec<DVec2>,
    active: Vec<bool>,
    step: Vec<f64>,
    /// Per joint `1 / (1 + stiffness)`, and its Jacobian column at the iteration's start.
    weight: Vec<f64>,
    cols: Vec<DVec2>,
    /// The straight chain's fold ([`super::straight_fold`]): its unit bend, pose, positions.
    bend: Vec<f64>,
    fold: Vec<f64>,
    fold_pos: Vec<DVec2>,
}

/// The factor that brings a step whose largest turn is `big` down to [`MAX_TURN`].
fn cap(big: f64) -> f64 {
    if big > MAX_TURN { MAX_TURN / big } else { 1.0 }
}

/// What a chain's effector falls short of its linear move `J dq` by, to second order, for the
/// joint positions `pos` and the step `dq`: `-a / 2 = sum_k seg_k phi_k^2 / 2`, `seg_k` the
/// segment from joint `k` to the next and `phi_k` the step's turn of it (the sum of `dq` up to
/// `k`); `e(q + dq) = e(q) + J dq - shortfall + O(|dq|^3)`.
fn shortfall(pos: &[DVec2], step: &[f64]) -> DVec2 {
    let mut phi = 0.0;
    let mut sum = DVec2::ZERO;
    for (&dq, seg) in step.iter().zip(pos.windows(2)) {
        phi += dq;
        sum += (seg[1] - seg[0]) * (0.5 * phi * phi);
    }
    sum
}

/// The largest `|dq|` of a step, in four independent lanes (a single running maximum is a
/// chain of dependent instructions as long as the chain).
fn largest_turn(step: &[f64]) -> f64 {
    let mut lanes = [0.0f64; 4];
    let mut chunks = step.chunks_exact(4);
    for c in &mut chunks {
        for (l, d) in lanes.iter_mut().zip(c) {
            *l = l.max(d.abs());
        }
    }
    for (l, d) in lanes.iter_mut().zip(chunks.remainder()) {
        *l = l.max(d.abs());
    }
    lanes[0].max(lanes[1]).max(lanes[2].max(lanes[3]))
}

impl DlsSolver {
    /// Caps the linear step (the move `err`) at [`MAX_TURN`] and adds its second-order
    /// correction, the geodesic acceleration of Transtrum and Sethna's Levenberg-Marquardt:
    /// along a step the effector moves on arcs, and the same damped system (`inverse`) solved
    /// for the arcs' [`shortfall`] makes the step aim at the target to second order, for no
    /// more forward kinematics. Where the expansion is poor, the correction is shrunk until its share of the
    /// move is at most [`ACCEL_SHARE`] of the linear one's (Transtrum's bound, measured at the
    /// effector); toward a target out of reach, whose aim on the edge of the reach asks for a
    /// straight chain where `J` is singular, it is left out. The corrected step's largest turn.
    fn curve(&mut self, err: DVec2, out_of_reach: bool, inverse: impl Fn(DVec2) -> DVec2) -> f64 {
        let scale = cap(largest_turn(&self.step));
        let y = (!out_of_reach).then(|| {
            // The curvature of the capped step is the square of the cap times the step's.
            let half_a = shortfall(&self.run.pos, &self.step) * (scale * scale);
            let (second, first) = (2.0 * half_a.length(), scale * err.length());
            let shrink = if second > ACCEL_SHARE * first {
                ACCEL_SHARE * first / second
            } else {
                1.0
            };
            inverse(half_a * shrink)
        });
        for (((dq, &col), &w), &on) in self
            .step
            .iter_mut()
            .zip(&self.cols)
            .zip(&self.weight)
            .zip(&self.active)
        {
            *dq *= scale;
            if let (true, Some(y)) = (on, y) {
                *dq += col.dot(y) * w;
            }
        }
        largest_turn(&self.step)
    }

    /// The iteration just taken, from the positions at its start (when recording): each
    /// joint's Jacobian column there, and the damping of the step.
    fn detail(&self, damping: f64) -> Detail {
        let pos = &self.run.rec_pos;
        let e = pos[pos.len() - 1];
        let columns = pos[..pos.len() - 1]
            .iter()
            .map(|&p| {
                let r = e - p;
                DVec2::new(-r.y, r.x)
            })
            .collect();
        Detail::Dls(DlsDetail {
            columns: vec![(0, columns)],
            damping,
        })
    }
}

impl ChainMethod for DlsSolver {
    fn solve(&mut self, chain: &mut Chain, target: DVec2, params: &SolveParams) -> SolveReport {
        let joints = chain.joints();
        let n = joints.len();
        let base = chain.base();
        let reach = chain.reach();
        let mut dist = self.run.begin(chain, target);
        // Damping in pixels (J's columns are pixels per radian).
        let min_damping = 1e-6 * reach;
        let mut damping = 0.01 * reach;
        // An unreachable target is aimed at through the nearest point the chain can reach.
        let aim = super::nearest_reachable(base, super::annulus(joints), target);
        let out_of_reach = aim != target;
        let limited = joints.iter().any(|j| j.limits.is_some());
        self.weight.clear();
        self.weight
            .extend(joints.iter().map(|j| 1.0 / (1.0 + j.stiffness)));
        while self.run.next(dist, params) {
            let mut used_damping = damping;
            let e = self.run.pos[n];
            let err = aim - e;
            self.cols.clear();
            self.cols.extend(self.run.pos[..n].iter().map(|&p| {
                let r = e - p;
                DVec2::new(-r.y, r.x)
            }));
            self.active.clear();
            self.active.resize(n, true);
            let mut accepted = false;
            // A straight chain's first iteration also tries the fold that brings its effector
            // level with the aim along its line, and takes whichever of the two ends nearer.
            let start_dist = dist;
            let fold_dist = (self.run.iterations == 1
                && super::straight_fold(
                    joints,
                    &self.run.angles,
                    base,
                    aim,
                    &mut self.bend,
                    &mut self.fold,
                ))
            .then(|| {
                forward(base, joints, &self.fold, &mut self.fold_pos);
                self.fold_pos[n].distance(target)
            });
            for _ in 0..12 {
                // Solve, dropping joints pushed past their limits, at most a few times.
                for _ in 0..4 {
                    let (mut a, mut b, mut c) = (0.0, 0.0, 0.0);
                    for ((&col, &w), _) in self
                        .cols
                        .iter()
                        .zip(&self.weight)
                        .zip(&self.active)
                        .filter(|(_, on)| **on)
                    {
                        a += w * col.x * col.x;
                        b += w * col.x * col.y;
                        c += w * col.y * col.y;
                    }
                    let l2 = damping * damping;
                    let (a, c) = (a + l2, c + l2);
                    let det = a * c - b * b;
                    if det.abs() < 1e-300 || !det.is_finite() {
                        break;
                    }
                    let inverse = |r: DVec2| DVec2::new(c * r.x - b * r.y, a * r.y - b * r.x) / det;
                    // The step, at most MAX_TURN radians on any joint (a linear model far from
                    // the target asks for whole turns), then its second-order correction.
                    let y = inverse(err);
                    self.step.clear();
                    self.step.extend(
                        self.cols
                            .iter()
                            .zip(&self.weight)
                            .zip(&self.active)
                            .map(|((&col, &w), &on)| if on { col.dot(y) * w } else { 0.0 }),
                    );
                    let big = self.curve(err, out_of_reach, inverse);
                    let scale = cap(big);
                    self.trial.clear();
                    if !limited {
                        let moved = self.run.angles.iter().zip(&self.step);
                        self.trial.extend(moved.map(|(&old, &dq)| old + dq * scale));
                        break;
                    }
                    let mut dropped = false;
                    for (i, j) in joints.iter().enumerate() {
                        let old = self.run.angles[i];
                        let dq = self.step[i] * scale;
                        if let Some(l) = j.limits
                            && ((old >= l.max && dq > 0.0) || (old <= l.min && dq < 0.0))
                            && self.active[i]
                        {
                            self.active[i] = false;
                            dropped = true;
                        }
                        self.trial.push(clamp_joint(j, old + dq));
                    }
                    if !dropped {
                        break;
                    }
                }
                if self.trial.len() != n {
                    break;
                }
                forward(base, joints, &self.trial, &mut self.trial_pos);
                let new_dist = self.trial_pos[n].distance(target);
                if new_dist < dist {
                    used_damping = damping;
                    std::mem::swap(&mut self.run.angles, &mut self.trial);
                    std::mem::swap(&mut self.run.pos, &mut self.trial_pos);
                    damping = (damping * 0.5).max(min_damping);
                    let gain = dist - new_dist;
                    dist = new_dist;
                    accepted = gain >= SETTLE_PX;
                    break;
                }
                damping *= 4.0;
            }
            if let Some(fd) = fold_dist.filter(|&fd| fd < dist) {
                std::mem::swap(&mut self.run.angles, &mut self.fold);
                std::mem::swap(&mut self.run.pos, &mut self.fold_pos);
                dist = fd;
                accepted = start_dist - fd >= SETTLE_PX;
            }
            self.run.record(dist);
            let detail = self.run.rec.on.then(|| self.detail(used_damping));
            if !accepted {
                if dist > params.tolerance && self.run.kick(chain, dist) {
                    dist = distance(self.run.pos[n], target);
                    damping = 0.01 * reach;
                    self.run.log_detail(chain, target, detail);
                    continue;
                }
                self.run.log_detail(chain, target, detail);
                break;
            }
            self.run.log_detail(chain, target, detail);
        }
        self.run.finish(chain, dist, target, params.tolerance)
    }
}

#[cfg(test)]
mod tests {
    use super::super::{forward, straight_fold};
    use super::*;

    /// The fold puts an evenly folded straight chain's effector level with the aim along its
    /// line, on the aim's side, and leaves a bent chain and a target beyond the reach alone.
    #[test]
    fn the_straight_fold_brings_the_effector_level_with_the_aim() {
        let chain = Chain::straight(DVec2::new(10.0, 20.0), 10, 90.0).unwrap();
        let (joints, base) = (chain.joints(), chain.base());
        let angles = vec![0.0; 10];
        let (mut bend, mut out, mut pos) = (Vec::new(), Vec::new(), Vec::new());
        for aim in [
            DVec2::new(-300.0, 87.0),
            DVec2::new(400.0, -50.0),
            DVec2::new(10.0, 20.0),
        ] {
            assert!(straight_fold(
                joints, &angles, base, aim, &mut bend, &mut out
            ));
            forward(base, joints, &out, &mut pos);
            let e = pos[10];
            assert!((e.x - aim.x).abs() < 1e-9, "{aim}: effector at {e}");
            assert!(
                out[0] * (aim.y - base.y) >= 0.0,
                "{aim}: bent away from the aim"
            );
        }
        let mut bent = angles.clone();
        bent[3] = 0.1;
        let aim = DVec2::new(-300.0, 0.0);
        assert!(!straight_fold(
            joints, &bent, base, aim, &mut bend, &mut out
        ));
        let beyond = DVec2::new(950.0, 0.0);
        assert!(!straight_fold(
            joints, &angles, base, beyond, &mut bend, &mut out
        ));
    }

    /// The second-order term of a step is the forward kinematics' own: its central second
    /// difference along the step, for a bent chain of uneven segments.
    #[test]
    fn the_shortfall_is_half_the_curvature_along_the_step() {
        let chain = Chain::from_joints(
            DVec2::new(5.0, -3.0),
            [(60.0, 0.3), (45.0, -0.8), (80.0, 1.1), (25.0, 0.4)]
                .into_iter()
                .map(|(l, a)| crate::model::Joint::new(l, a))
                .collect(),
        )
        .unwrap();
        let (joints, base) = (chain.joints(), chain.base());
        let angles: Vec<f64> = joints.iter().map(|j| j.angle).collect();
        let dq = [0.2, -0.1, 0.35, -0.25];
        let mut pos = Vec::new();
        forward(base, joints, &angles, &mut pos);
        let at = |t: f64| {
            let moved: Vec<f64> = angles.iter().zip(&dq).map(|(a, d)| a + t * d).collect();
            let mut p = Vec::new();
            forward(base, joints, &moved, &mut p);
            p[4]
        };
        let h = 1e-3;
        let curvature = (at(h) - 2.0 * at(0.0) + at(-h)) / (h * h);
        let predicted = -2.0 * shortfall(&pos, &dq);
        assert!(
            (curvature - predicted).length() < 1e-3 * predicted.length(),
            "finite differences {curvature}, shortfall says {predicted}"
        );
    }

    /// The second-order step earns its keep: from random bent poses of random chains toward
    /// reachable targets, DLS needs fewer iterations than the linear step did (5.50 over this
    /// set before the correction, 4.43 with it).
    #[test]
    fn the_corrected_step_saves_iterations_from_bent_poses() {
        let mut rng = crate::solve::skeleton::SplitMix64::new(12345);
        let mut rnd = || rng.unit();
        let chain_of = |lengths: &[f64], degrees: &[f64]| {
            let joints = lengths.iter().zip(degrees);
            let joints = joints.map(|(&l, &a)| crate::model::Joint::new(l, a.to_radians()));
            Chain::from_joints(DVec2::ZERO, joints.collect()).unwrap()
        };
        let params = SolveParams {
            tolerance: 0.1,
            max_iterations: 200,
            ..SolveParams::default()
        };
        let mut solver = DlsSolver::default();
        let (mut iterations, cases) = (0, 2000);
        for _ in 0..cases {
            let n = 2 + (rnd() * 10.0) as usize;
            let lengths: Vec<f64> = (0..n).map(|_| 20.0 + 60.0 * rnd()).collect();
            let start: Vec<f64> = (0..n).map(|_| (rnd() - 0.5) * 180.0).collect();
            let other: Vec<f64> = (0..n).map(|_| (rnd() - 0.5) * 360.0).collect();
            let target = chain_of(&lengths, &other).effector();
            let mut chain = chain_of(&lengths, &start);
            let r = solver.solve(&mut chain, target, &params);
            assert!(r.converged, "{lengths:?} from {start:?} to {target}: {r:?}");
            iterations += r.iterations;
        }
        let mean = iterations as f64 / cases as f64;
        assert!(mean < 5.0, "mean iterations {mean}");
    }

    /// A straight chain reaches a target on its own line behind its base, where its Jacobian
    /// sees nothing of the error, in a handful of iterations.
    #[test]
    fn a_straight_chain_reaches_a_target_behind_its_base() {
        let mut chain = Chain::straight(DVec2::ZERO, 10, 90.0).unwrap();
        let params = SolveParams {
            tolerance: 1e-3,
            max_iterations: 10_000,
            ..SolveParams::default()
        };
        let r = DlsSolver::default().solve(&mut chain, DVec2::new(-300.0, 0.0), &params);
        assert!(r.converged && r.iterations <= 6, "{r:?}");
    }
}
