//! Damped least squares (Levenberg-Marquardt) on any body's stacked Jacobian, with adaptive
//! damping, the one code for chains and trees: the step `dq = W^-1 J^T (J W^-1 J^T + l^2 I)^-1 e`
//! solves the linearised problem in the norm weighted by `W = diag(1 + stiffness)`, so a stiff
//! joint takes a smaller share of every step. One target's system is 2 x 2 and factored in
//! closed form; several targets' by Cholesky; beyond `MAX_DLS_ROWS` rows, the damped Jacobian
//! transpose. One target aims at the nearest point its path can reach, and within that reach
//! its step carries Transtrum and Sethna's second-order correction ([`SolveState::dls_correct`]).

#![allow(clippy::needless_range_loop)] // index arithmetic over parallel per-bone arrays

use super::cholesky::{cholesky_factor, cholesky_substitute};
use super::*;

/// Most rows (two per effector with a target) of DLS's stacked system; beyond, each step is
/// the damped Jacobian transpose (no m x m matrix: a 100,000-effector skeleton would need
/// 320 GB for it).
const MAX_DLS_ROWS: usize = 512;

/// The largest share of a step's move at the effectors that its second-order correction may
/// make (Transtrum and Sethna's 0.75).
const ACCEL_SHARE: f64 = 0.75;

/// Largest turn of one joint in one step with its second-order correction, radians: a
/// second-order model is trusted twice as far as the linear one ([`MAX_TURN`]), and a chain
/// from a bent pose needs the reach (4.43 iterations over the random chains of the tests
/// with it, 5.62 within [`MAX_TURN`]).
const CURVED_MAX_TURN: f64 = 1.0;

/// The factor that brings a step whose largest turn is `big` down to `limit`.
fn cap(big: f64, limit: f64) -> f64 {
    if big > limit { limit / big } else { 1.0 }
}

/// The largest `|dq|` of a step, in four independent lanes (a single running maximum is a
/// chain of dependent instructions as long as the body).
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

/// What DLS keeps through a solve.
#[derive(Debug, Clone, Default)]
pub(super) struct Scratch {
    /// Per target: its aim (the nearest point its path can reach) and `sqrt w`.
    pub(super) aim: Vec<DVec2>,
    root_w: Vec<f64>,
    /// Per bone, `1 / (1 + stiffness)`.
    inv_w: Vec<f64>,
}

impl SolveState {
    /// The damped least-squares step for damping `l` into `step`, over the joints not `free`d
    /// of the step (`free[c]` false: dropped at a limit), toward the aims: the linear step
    /// capped at [`MAX_TURN`], or unless `linear_only` with its second-order correction
    /// ([`SolveState::dls_correct`]) at [`CURVED_MAX_TURN`]. False if the system cannot be
    /// solved.
    pub(super) fn dls_step(&mut self, sk: &Skeleton, l: f64, linear_only: bool) -> bool {
        let m = 2 * self.act.len();
        if m > MAX_DLS_ROWS {
            return self.transpose_step(sk, l);
        }
        if !self.dls_factor(sk, l) {
            return false;
        }
        self.rhs.clear();
        for ((a, aim), &rw) in self.act.iter().zip(&self.dls.aim).zip(&self.dls.root_w) {
            let e = rw * (*aim - a.at(&self.fk));
            self.rhs.push(e.x);
            self.rhs.push(e.y);
        }
        let first = if linear_only {
            0.0
        } else {
            dot(&self.rhs, &self.rhs).sqrt()
        };
        self.dls_solve();
        let big = self.dls_transpose(sk);
        let limit = if linear_only {
            MAX_TURN
        } else {
            CURVED_MAX_TURN
        };
        let scale = cap(big, limit);
        if linear_only || !big.is_finite() {
            for d in &mut self.step {
                *d *= scale;
            }
        } else {
            self.dls_correct(sk, scale, scale * first);
        }
        let big = largest_turn(&self.step);
        if !big.is_finite() {
            return false;
        }
        let scale = cap(big, limit);
        for d in &mut self.step {
            *d *= scale;
        }
        true
    }

    /// Builds `A = J W^-1 J^T + l^2 I` per bone from its subtree's effectors (`J`'s rows
    /// scaled by `sqrt w`) into `mat` and factors it in place (Cholesky); false if it is not
    /// positive definite.
    fn dls_factor(&mut self, sk: &Skeleton, l: f64) -> bool {
        let m = 2 * self.act.len();
        if m == 2 {
            return self.dls_factor_one(sk.base(), l);
        }
        let d = &self.dls;
        self.mat.clear();
        self.mat.resize(m * m, 0.0);
        self.jac.clear();
        self.jac.resize(self.act.len(), DVec2::ZERO);
        for (c, &(lo, hi)) in self.range.iter().enumerate() {
            if lo == hi || !self.free[c] {
                continue;
            }
            let wi = d.inv_w[c];
            let p = self.fk.start[c];
            for k in lo..hi {
                let a = &self.act[k];
                let r = a.lever(a.at(&self.fk), p);
                self.jac[k] = d.root_w[k] * DVec2::new(-r.y, r.x);
            }
            for k in lo..hi {
                let jk = self.jac[k] * wi;
                for q in k..hi {
                    let jq = self.jac[q];
                    let (r0, r1) = (2 * k, 2 * k + 1);
                    let (c0, c1) = (2 * q, 2 * q + 1);
                    self.mat[r0 * m + c0] += jk.x * jq.x;
                    self.mat[r0 * m + c1] += jk.x * jq.y;
                    self.mat[r1 * m + c0] += jk.y * jq.x;
                    self.mat[r1 * m + c1] += jk.y * jq.y;
                }
            }
        }
        // Mirror the upper block triangle, add the damping.
        for r in 0..m {
            for c in 0..r {
                // Entries with c < r in the same 2x2 block were set; below-block ones mirror.
                if c / 2 < r / 2 {
                    self.mat[r * m + c] = self.mat[c * m + r];
                }
            }
            self.mat[r * m + r] += l * l;
        }
        cholesky_factor(&mut self.mat, m)
    }

    /// [`SolveState::dls_factor`] for one target, whose system is 2 x 2: `A`'s three entries
    /// summed over the bones of its path, then its Cholesky factor in closed form into
    /// `mat` (`l00, l10, l11`); the Jacobian's columns kept in `jac` (one per bone).
    fn dls_factor_one(&mut self, base: DVec2, l: f64) -> bool {
        let d = &self.dls;
        // The effector and the pivots relative to the base.
        let (e, rw) = (self.fk.tip[self.act[0].bone] - base, d.root_w[0]);
        let (mut a, mut b, mut c) = (0.0, 0.0, 0.0);
        self.jac.resize(self.range.len(), DVec2::ZERO);
        let bones = self.range.iter().zip(&self.free).zip(&self.fk.start);
        for ((((&(lo, hi), &free), &p), &wi), col) in bones.zip(&d.inv_w).zip(&mut self.jac) {
            // The column perp(e - p) (zero off the path and for a dropped joint), and its
            // outer product weighted by `1 / (1 + stiffness)`.
            let r = e - (p - base);
            *col = if lo < hi && free {
                DVec2::new(-r.y, r.x)
            } else {
                DVec2::ZERO
            };
            a += wi * col.x * col.x;
            b += wi * col.x * col.y;
            c += wi * col.y * col.y;
        }
        let (w, l2) = (rw * rw, l * l);
        let (a, b, c) = (w * a + l2, w * b, w * c + l2);
        let l00 = a.sqrt();
        let l10 = b / l00;
        let d11 = c - l10 * l10;
        if !(d11 > 0.0 && d11.is_finite() && l00 > 0.0 && l00.is_finite()) {
            return false;
        }
        self.mat.clear();
        self.mat.extend([l00, l10, d11.sqrt()]);
        true
    }

    /// `rhs` becomes `A^-1 rhs` with the factor in `mat` ([`SolveState::dls_factor`]).
    fn dls_solve(&mut self) {
        let m = 2 * self.act.len();
        if m == 2 {
            let [l00, l10, l11] = [self.mat[0], self.mat[1], self.mat[2]];
            let y0 = self.rhs[0] / l00;
            let y1 = (self.rhs[1] - l10 * y0) / l11;
            self.rhs[1] = y1 / l11;
            self.rhs[0] = (y0 - l10 * self.rhs[1]) / l00;
        } else {
            cholesky_substitute(&self.mat, m, &mut self.rhs);
        }
    }

    /// `step = W^-1 J^T y` over the free joints, `y` in `rhs` (for one target from the
    /// columns its factor kept); the largest `|step|`.
    fn dls_transpose(&mut self, sk: &Skeleton) -> f64 {
        let d = &self.dls;
        if self.act.len() == 1 {
            let y = d.root_w[0] * DVec2::new(self.rhs[0], self.rhs[1]);
            self.step.clear();
            let cols = self.jac.iter().zip(&d.inv_w);
            self.step.extend(cols.map(|(col, &wi)| wi * col.dot(y)));
            return largest_turn(&self.step);
        }
        let inv_w = std::mem::take(&mut self.dls.inv_w);
        let big = self.transpose_sum(
            sk.joints(),
            |g, k, col| {
                let jk = g.dls.root_w[k] * col;
                jk.x * g.rhs[2 * k] + jk.y * g.rhs[2 * k + 1]
            },
            |c| 1.0 / inv_w[c],
        );
        self.dls.inv_w = inv_w;
        big
    }

    /// Per bone, the step's turn of it (the sum of `step` along its path, into `path_d`) and
    /// its tip's shortfall from the linear move to second order (into `path_p`; see
    /// [`SolveState::dls_correct`]). A bone after its parent takes the parent's sums from a
    /// register (see `Kinematics::run`).
    fn shortfall(&mut self, sk: &Skeleton) {
        let n = sk.len();
        self.path_d.resize(n, 0.0);
        self.path_p.resize(n, DVec2::ZERO);
        let (mut phi, mut half) = (0.0, DVec2::ZERO);
        for (c, &p) in sk.parents().iter().enumerate() {
            let (phi0, half0) = match p {
                Some(p) if p + 1 == c => (phi, half),
                Some(p) => (self.path_d[p], self.path_p[p]),
                None => (0.0, DVec2::ZERO),
            };
            phi = phi0 + self.step[c];
            half = half0 + (self.fk.tip[c] - self.fk.start[c]) * (0.5 * phi * phi);
            self.path_d[c] = phi;
            self.path_p[c] = half;
        }
    }

    /// The linear step in `step` scaled by `scale`, plus its second-order correction, the
    /// geodesic acceleration of Transtrum and Sethna's Levenberg-Marquardt: along a step the
    /// effectors move on arcs, and the same damped system (factored in `mat`) solved for the
    /// arcs' shortfall makes the step aim at the targets to second order, for no more forward
    /// kinematics. An effector's shortfall from its linear move `J dq` is, to second order,
    /// `sum_k seg_k phi_k^2 / 2` over the bones `k` of its path, `seg_k` the bone and `phi_k`
    /// the step's turn of it (the sum of `dq` along the path up to `k`). Where the expansion
    /// is poor, the correction is shrunk until its share of the move is at most
    /// [`ACCEL_SHARE`] of the linear one's, `first` (Transtrum's bound, measured at the
    /// effectors).
    fn dls_correct(&mut self, sk: &Skeleton, scale: f64, first: f64) {
        for d in &mut self.step {
            *d *= scale;
        }
        self.shortfall(sk);
        self.rhs.clear();
        for (a, &rw) in self.act.iter().zip(&self.dls.root_w) {
            let h = rw * self.path_p[a.bone];
            self.rhs.push(h.x);
            self.rhs.push(h.y);
        }
        let second = 2.0 * dot(&self.rhs, &self.rhs).sqrt();
        let shrink = if second > ACCEL_SHARE * first {
            ACCEL_SHARE * first / second
        } else {
            1.0
        };
        for h in &mut self.rhs {
            *h *= shrink;
        }
        self.dls_solve();
        // The scaled linear step waits in `dir` while the correction's is built in `step`.
        std::mem::swap(&mut self.step, &mut self.dir);
        self.dls_transpose(sk);
        for (d, &l) in self.step.iter_mut().zip(&self.dir) {
            *d += l;
        }
    }

    /// Damped least squares for every body (see the module docs): the solve's iterations.
    pub(super) fn dls(&mut self, sk: &Skeleton, params: &SolveParams) -> usize {
        let joints = sk.joints();
        let n = sk.len();
        let min_damping = 1e-6 * self.reach;
        let start_damping = self.start_damping();
        let mut damping = start_damping;
        let linear_only = self.prepare_dls(sk);
        let limited = joints.iter().any(|j| j.limits.is_some());
        let mut s2 = self.sq_sum(&self.fk);
        let mut iterations = 0;
        while self.unmet(&self.fk, params) && iterations < params.max_iterations {
            iterations += 1;
            self.mark();
            // A straight path's first iteration also tries the fold that brings its end level
            // with its aim (see `unstick.rs`), kept if it ends nearer than the step.
            let fold = if iterations == 1 {
                self.level_fold(sk, params.tolerance)
            } else {
                None
            };
            let mut used = damping;
            let mut new = None;
            'attempts: for _ in 0..12 {
                // Drop joints at a limit that the step pushes further out, and solve again.
                self.free.clear();
                self.free.resize(n, true);
                let mut ok = false;
                for _ in 0..n.min(8) {
                    if !self.dls_step(sk, damping, linear_only) {
                        break 'attempts;
                    }
                    ok = true;
                    if !limited {
                        break;
                    }
                    let mut dropped = false;
                    for c in 0..n {
                        if let (true, Some(l)) = (self.free[c], joints[c].limits) {
                            let a = self.angles[c];
                            let d = self.step[c];
                            if (a >= l.max && d > 0.0) || (a <= l.min && d < 0.0) {
                                self.free[c] = false;
                                dropped = true;
                            }
                        }
                    }
                    if !dropped {
                        break;
                    }
                }
                if !ok {
                    break;
                }
                self.trial.clear();
                let moved = self.angles.iter().zip(&self.step);
                if limited {
                    let moved = moved.zip(joints);
                    self.trial
                        .extend(moved.map(|((&a, &d), j)| clamp_joint(j, a + d)));
                } else {
                    self.trial.extend(moved.map(|(&a, &d)| a + d));
                }
                self.trial_fk.run(sk, &self.trial, directions);
                self.fence
                    .keep_free(sk, &self.angles, &mut self.trial, &mut self.trial_fk);
                let t = self.sq_sum(&self.trial_fk);
                if t < s2 {
                    used = damping;
                    self.accept_trial();
                    damping = (damping * 0.5).max(min_damping);
                    new = Some(t);
                    break;
                }
                damping *= 4.0;
            }
            if let Some(f) = fold.filter(|&f| f < new.unwrap_or(s2)) {
                self.take_fold(sk);
                new = Some(f);
            }
            let stuck = new.is_none_or(|new| settled(&mut s2, new, self.total_w));
            let kicked = stuck && self.kick(sk, params.tolerance, s2);
            if kicked {
                s2 = self.sq_sum(&self.fk);
                damping = start_damping;
            }
            self.push_trace();
            if self.rec.on {
                let d = self.dls_detail(sk, used);
                self.log(sk, true, d);
            }
            if stuck && !kicked {
                break;
            }
        }
        self.unkick_if_worse(sk);
        iterations
    }

    /// The damping a solve starts from, in pixels (`J`'s columns are pixels per radian): a
    /// hundredth of the reach for one target, whose every basin reaches it; a tenth for
    /// several, where an undamped Gauss-Newton step from a far pose jumps into a basin that
    /// reaches fewer of them more often (over 2,000 random trees, 0.01 reached 98.2% of
    /// reachable sets, 0.1 reaches 99.85%).
    fn start_damping(&self) -> f64 {
        let share = if self.act.len() == 1 { 0.01 } else { 0.1 };
        share * self.reach
    }

    /// The solve's weights (`1 / (1 + stiffness)` per bone, `sqrt w` per target) and the
    /// aims. One target aims at the nearest point its effector's path from the base can reach
    /// (of the path's annulus, [`nearest_reachable`]): that point is the
    /// least-squares optimum, so an unreachable target asks for a sensible step, and inside
    /// the annulus the optimum is the target itself, a zero residual, where the step's
    /// second-order correction aims true. Several targets aim at themselves: their optimum is
    /// a compromise known only once found, and the correction, which assumes the targets are
    /// met, would overshoot it. True if the step is to stay linear (several targets, or one out
    /// of reach).
    fn prepare_dls(&mut self, sk: &Skeleton) -> bool {
        let joints = sk.joints();
        let parents = sk.parents();
        let d = &mut self.dls;
        d.inv_w.clear();
        d.inv_w
            .extend(joints.iter().map(|j| 1.0 / (1.0 + j.stiffness)));
        d.root_w.clear();
        d.root_w.extend(self.act.iter().map(|a| a.weight.sqrt()));
        d.aim.clear();
        let [one] = self.act.as_slice() else {
            d.aim.extend(self.act.iter().map(|a| a.target));
            return true;
        };
        // The annulus of the path, from the effector's bone down to the base.
        let path = std::iter::successors(Some(one.bone), |&c| parents[c]);
        let reach = annulus(path.map(|c| joints[c].length));
        let aim = nearest_reachable(sk.base(), reach, one.target);
        d.aim.push(aim);
        aim != one.target
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Skeleton;
    use crate::solve::Solver;

    fn chain_of(lengths: &[f64], degrees: &[f64]) -> Skeleton {
        let joints = lengths.iter().zip(degrees);
        let joints = joints.map(|(&l, &a)| Joint::new(l, a.to_radians()));
        Skeleton::from_joints(DVec2::ZERO, joints.collect()).unwrap()
    }

    /// A solver loaded with one target for `body`, its pose and aims ready.
    fn loaded(body: &Skeleton, target: DVec2) -> SolveState {
        let mut g = SolveState::default();
        let mut targets = vec![None; body.effectors().len()];
        targets[0] = Some(target);
        g.load(body, &targets).unwrap();
        g.begin(body);
        g.prepare_dls(body);
        g
    }

    /// The level fold puts an evenly folded straight chain's effector level with the aim along
    /// its line, on the aim's side, and leaves a bent chain and a target beyond the reach alone.
    #[test]
    fn the_level_fold_brings_the_effector_level_with_the_aim() {
        let chain = Skeleton::straight(DVec2::new(10.0, 20.0), 10, 90.0).unwrap();
        for aim in [
            DVec2::new(-300.0, 87.0),
            DVec2::new(400.0, -50.0),
            DVec2::new(10.0, 20.1),
        ] {
            let mut g = loaded(&chain, aim);
            assert!(g.level_fold(&chain, 1e-3).is_some(), "{aim}: no fold");
            g.take_fold(&chain);
            let e = g.fk.tip[9];
            assert!((e.x - aim.x).abs() < 1e-9, "{aim}: effector at {e}");
            assert!(
                g.angles[0] * (aim.y - 20.0) >= 0.0,
                "{aim}: bent away from the aim"
            );
        }
        let mut bent = chain.clone();
        let mut angles = bent.angles();
        angles[3] = 0.1;
        bent.set_angles(&angles).unwrap();
        let mut g = loaded(&bent, DVec2::new(-300.0, 0.0));
        assert!(g.level_fold(&bent, 1e-3).is_none());
        let mut g = loaded(&chain, DVec2::new(950.0, 20.0));
        assert!(g.level_fold(&chain, 1e-3).is_none());
    }

    /// The second-order term of a step is the forward kinematics' own: its central second
    /// difference along the step, for a bent chain of uneven segments.
    #[test]
    fn the_shortfall_is_half_the_curvature_along_the_step() {
        let lengths = [60.0, 45.0, 80.0, 25.0];
        let degrees = [0.3f64, -0.8, 1.1, 0.4].map(f64::to_degrees);
        let chain = chain_of(&lengths, &degrees);
        let dq = [0.2, -0.1, 0.35, -0.25];
        let mut g = loaded(&chain, DVec2::new(50.0, 50.0));
        g.step = dq.to_vec();
        g.shortfall(&chain);
        let predicted = -2.0 * g.path_p[3];
        let at = |t: f64| {
            let mut moved = chain.clone();
            let a: Vec<f64> = chain
                .angles()
                .iter()
                .zip(&dq)
                .map(|(a, d)| a + t * d)
                .collect();
            moved.set_angles(&a).unwrap();
            moved.effector()
        };
        let h = 1e-3;
        let curvature = (at(h) - 2.0 * at(0.0) + at(-h)) / (h * h);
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
        let mut rng = SplitMix64::new(12345);
        let mut rnd = || rng.unit();
        let params = SolveParams {
            tolerance: 0.1,
            max_iterations: 200,
            ..SolveParams::default()
        };
        let mut solver = Solver::new(SolverKind::Dls);
        let (mut iterations, cases) = (0, 2000);
        for _ in 0..cases {
            let n = 2 + (rnd() * 10.0) as usize;
            let lengths: Vec<f64> = (0..n).map(|_| 20.0 + 60.0 * rnd()).collect();
            let start: Vec<f64> = (0..n).map(|_| (rnd() - 0.5) * 180.0).collect();
            let other: Vec<f64> = (0..n).map(|_| (rnd() - 0.5) * 360.0).collect();
            let target = chain_of(&lengths, &other).effector();
            let mut chain = chain_of(&lengths, &start);
            let r = solver.solve(&mut chain, target, &params).unwrap();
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
        let mut chain = Skeleton::straight(DVec2::ZERO, 10, 90.0).unwrap();
        let params = SolveParams {
            tolerance: 1e-3,
            max_iterations: 10_000,
            ..SolveParams::default()
        };
        let mut solver = Solver::new(SolverKind::Dls);
        let r = solver.solve(&mut chain, DVec2::new(-300.0, 0.0), &params);
        let r = r.unwrap();
        assert!(r.converged && r.iterations <= 6, "{r:?}");
    }
}
