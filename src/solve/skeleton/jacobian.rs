//! The Jacobian methods that have no chain fast path, written once for every body (a chain is
//! a skeleton with one branch): the Jacobian transpose, the pseudo-inverse and selectively
//! damped least squares. Each iteration evaluates the Jacobian once and takes one step.
//!
//! `J` stacks two rows per effector with a target, scaled by `sqrt w`, and the error `e` is
//! scaled alike; `W = diag(1 + stiffness)` weighs the joints, so a stiff joint turns less.
//!
//! - **jacobian-transpose**: `dq = alpha W^-1 J^T e` with the step size of Buss's notes,
//!   `alpha = <e, J W^-1 J^T e> / <J W^-1 J^T e, J W^-1 J^T e>` (the step that a linear model
//!   says lowers the error most along that direction). No matrix is formed: O(bones x subtree
//!   effectors) per step.
//! - **pseudo-inverse**: `dq = W^-1/2 (J W^-1/2)^+ e` through our SVD (`svd.rs`); singular
//!   values below [`PINV_CUTOFF`] times the largest count as zero.
//! - **sdls** (Buss and Kim 2005): the same SVD; each singular vector's part of the step,
//!   `(u_i . e / s_i) v_i`, is clamped to its own largest joint turn
//!   `gamma_i = GAMMA_MAX min(1, N_i / M_i)` (`N_i`: the length of `u_i` summed over the
//!   effectors; `M_i`: how far the effectors would move per unit of `u_i . e`), and the sum to
//!   [`GAMMA_MAX`]: no single damping constant to tune.
//!
//! Limits, as DLS: a joint at a limit that the step pushes further out is dropped from the
//! step and the step computed again, and the trial pose is projected into the limits, with hard
//! and soft limits alike (these methods work on the distance, not on `err`'s penalty). A step
//! turning a joint by more than `MAX_TURN` is scaled down to that. A step that does not lower
//! `sum w d^2` is halved, up to [`HALVINGS`] times; then the solve ends, as it does when the
//! gain falls below `SETTLE_PX`. Beyond [`SVD_MAX_WORK`] the pseudo-inverse and SDLS take the
//! transpose's step (the SVD's cost grows as the cube of the Jacobian's smaller side).

use super::*;
use crate::solve::iterations::{Singular, SvdDetail, TransposeDetail};

/// Singular values below this fraction of the largest count as zero in the pseudo-inverse (and
/// are left out of SDLS's step).
pub const PINV_CUTOFF: f64 = 1e-6;

/// SDLS's largest turn of one joint in one step, radians (Buss and Kim's `pi / 4`).
pub const GAMMA_MAX: f64 = std::f64::consts::FRAC_PI_4;

/// Largest turn of one joint in one pseudo-inverse or SDLS step, radians.
const PINV_MAX_TURN: f64 = 1.0;

/// Halvings of a step that does not lower the error before the solve ends.
const HALVINGS: usize = 12;

/// Largest `smaller side^2 x larger side` of the Jacobian that is decomposed; beyond, the
/// transpose's step.
pub(super) const SVD_MAX_WORK: usize = 1 << 24;

impl SolveState {
    /// Solves the loaded targets with one of the three methods (see the module docs).
    pub(super) fn jacobian(
        &mut self,
        sk: &Skeleton,
        params: &SolveParams,
        kind: SolverKind,
    ) -> usize {
        let joints = sk.joints();
        let n = sk.len();
        let mut s2 = self.sq_sum(&self.fk);
        let mut iterations = 0;
        while self.unmet(&self.fk, params) && iterations < params.max_iterations {
            iterations += 1;
            self.mark();
            // The step, with the joints that it pushes past a limit dropped.
            self.free.clear();
            self.free.resize(n, true);
            let mut detail = None;
            let mut ok = false;
            for _ in 0..n.min(8) {
                detail = self.jacobian_step(sk, kind);
                ok = self.step.iter().all(|d| d.is_finite());
                if !ok {
                    break;
                }
                let mut dropped = false;
                for c in 0..n {
                    if let (true, Some(l)) = (self.free[c], joints[c].limits) {
                        let (a, d) = (self.angles[c], self.step[c]);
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
            // A body whose Jacobian does not see the error (a straight chain aiming along
            // itself) gets no step: it is folded instead ([`SolveState::fold_step`]), kept only
            // if the error falls.
            let folded = ok && self.step.iter().all(|d| d.abs() < 1e-12);
            if folded {
                self.fold_step(sk);
            }
            // Every truncation: the step from the `r` largest singular values for each `r`
            // (the full step among them; the transpose and a fold have one), each halved until
            // it lowers the error (at most HALVINGS times); the one that lowers it most is
            // taken. Near a singularity the smallest values' part of the full step is the part
            // that misleads, and dropping it is what gets the body out.
            let full = if folded { 1 } else { self.parts_used };
            let mut choice: Option<(usize, f64, f64)> = None;
            for r in (1..=full).rev() {
                if !ok {
                    break;
                }
                if r < full {
                    self.compose_step(sk, kind, r);
                }
                let mut scale = 1.0;
                for _ in 0..=HALVINGS {
                    let new = self.try_step(sk, scale);
                    if new < s2 {
                        if choice.is_none_or(|c| new < c.2) {
                            choice = Some((if folded { 0 } else { r }, scale, new));
                        }
                        break;
                    }
                    scale *= 0.5;
                }
            }
            // A rank-deficient Jacobian (a straight chain) cannot see how to bend: the fold is
            // a candidate too (rank 0 below), taken when it lowers the error most.
            // (Only after an SVD: the transpose, and the SVD methods past SVD_MAX_WORK, keep
            // their one step in `step`, with no parts.)
            let svd = !self.parts.is_empty();
            let deficient = self.parts_used < (2 * self.act.len()).min(n);
            if ok && !folded && deficient && svd {
                self.fold_step(sk);
                // Every depth from FOLD_DEEPEST folds down, halving, the best kept (a target
                // near the base wants a deep fold, one near the reach a shallow one).
                let mut scale = FOLD_DEEPEST;
                for _ in 0..=HALVINGS {
                    let new = self.try_step(sk, scale);
                    if new < s2 && choice.is_none_or(|c| new < c.2) {
                        choice = Some((0, scale, new));
                    }
                    scale *= 0.5;
                }
            }
            let Some((r, mut scale, mut new)) = choice else {
                self.log_jacobian(sk, detail.take(), 0.0);
                break;
            };
            // Rank 0 is the fold; a transpose step is still in place.
            if r == 0 {
                self.fold_step(sk);
            } else if svd {
                self.compose_step(sk, kind, r);
            }
            // A step that lands as far on the other side as it started (the Gauss-Newton step
            // of a short bone aiming at a far target is twice too long) lowers the error by
            // nothing: it is halved on while that gains.
            if settled(&mut s2.clone(), new, self.total_w) {
                for _ in 0..HALVINGS {
                    let half = self.try_step(sk, 0.5 * scale);
                    if half >= new {
                        break;
                    }
                    (scale, new) = (0.5 * scale, half);
                }
            }
            // A step that gains less than SETTLE_PX is not taken: with the targets held still
            // the pose stays still.
            if settled(&mut s2.clone(), new, self.total_w) {
                self.log_jacobian(sk, detail.take(), 0.0);
                return iterations;
            }
            self.try_step(sk, scale);
            self.accept_trial();
            s2 = new;
            self.log_jacobian(sk, detail.take(), scale);
        }
        iterations
    }

    /// The trial pose `angles + scale step` (projected into the limits) into `trial` and
    /// `trial_fk`; its `sum w d^2`.
    fn try_step(&mut self, sk: &Skeleton, scale: f64) -> f64 {
        self.trial.clear();
        for ((&a, &d), j) in self.angles.iter().zip(&self.step).zip(sk.joints()) {
            self.trial.push(clamp_joint(j, a + scale * d));
        }
        self.trial_fk.run(sk, &self.trial, directions);
        self.fence
            .keep_free(sk, &self.angles, &mut self.trial, &mut self.trial_fk);
        self.sq_sum(&self.trial_fk)
    }

    /// Records the iteration (when recording) with the step's detail and the part of it
    /// taken, and the distance (when tracing).
    fn log_jacobian(&mut self, sk: &Skeleton, detail: Option<Detail>, scale: f64) {
        let worst = self.worst(&self.fk.tip);
        if let Some(t) = &mut self.trace {
            t.push(worst);
        }
        if let Some(mut d) = detail {
            match &mut d {
                Detail::JacobianTranspose(t) => t.scale = scale,
                Detail::PseudoInverse(s) | Detail::Sdls(s) => s.scale = scale,
                _ => {}
            }
            self.log(sk, true, d);
        }
    }

    /// One step of `kind` into `step` over the `free` joints; its detail when recording.
    fn jacobian_step(&mut self, sk: &Skeleton, kind: SolverKind) -> Option<Detail> {
        let (rows, cols) = (2 * self.act.len(), sk.len());
        let (lo, hi) = (rows.min(cols), rows.max(cols));
        if kind == SolverKind::JacobianTranspose
            || lo.saturating_mul(lo).saturating_mul(hi) > SVD_MAX_WORK
        {
            self.parts.clear();
            self.parts_used = 1;
            return self.transpose_step_alpha(sk);
        }
        self.stacked_jacobian(sk);
        self.svd.decompose(&self.jm, rows, cols);
        let s0 = self.svd.s.first().copied().unwrap_or(0.0);
        let cut = PINV_CUTOFF * s0;
        let sdls = kind == SolverKind::Sdls;
        // Per joint: the summed length of its columns over the effectors (SDLS's rho).
        let rho: Vec<f64> = if sdls {
            (0..cols)
                .map(|c| {
                    (0..self.act.len())
                        .map(|k| self.jm[2 * k * cols + c].hypot(self.jm[(2 * k + 1) * cols + c]))
                        .sum()
                })
                .collect()
        } else {
            Vec::new()
        };
        self.parts.clear();
        self.parts_used = 0;
        let mut singular = Vec::new();
        let mut part = vec![0.0; cols];
        for i in 0..self.svd.s.len() {
            let sigma = self.svd.s[i];
            let used = sigma > cut && sigma > 0.0;
            let mut clamp = None;
            if used {
                let alpha: f64 = (0..rows).map(|r| self.svd.u(r, i) * self.rhs[r]).sum();
                for (c, p) in part.iter_mut().enumerate() {
                    *p = alpha / sigma * self.svd.v(c, i);
                }
                if sdls {
                    let ni: f64 = (0..self.act.len())
                        .map(|k| self.svd.u(2 * k, i).hypot(self.svd.u(2 * k + 1, i)))
                        .sum();
                    let mi: f64 = (0..cols)
                        .map(|c| self.svd.v(c, i).abs() * rho[c])
                        .sum::<f64>()
                        / sigma;
                    let gamma = if mi > 0.0 {
                        GAMMA_MAX * (ni / mi).min(1.0)
                    } else {
                        GAMMA_MAX
                    };
                    clamp_max_abs(&mut part, gamma);
                    clamp = Some(gamma);
                }
                self.parts.extend_from_slice(&part);
                self.parts_used += 1;
            }
            if self.rec.on {
                singular.push(Singular {
                    value: sigma,
                    directions: self
                        .act
                        .iter()
                        .enumerate()
                        .map(|(k, a)| {
                            (
                                a.eff,
                                DVec2::new(self.svd.u(2 * k, i), self.svd.u(2 * k + 1, i)),
                            )
                        })
                        .collect(),
                    used,
                    clamp,
                });
            }
        }
        self.compose_step(sk, kind, self.parts_used);
        self.rec.on.then(|| {
            let d = SvdDetail {
                singular,
                scale: 1.0,
            };
            if sdls {
                Detail::Sdls(d)
            } else {
                Detail::PseudoInverse(d)
            }
        })
    }

    /// The pseudo-inverse's or SDLS's step from the `rank` largest singular values' parts into
    /// `step` (SDLS: the sum clamped to [`GAMMA_MAX`]), back in joint units, capped; NaN when
    /// not finite.
    fn compose_step(&mut self, sk: &Skeleton, kind: SolverKind, rank: usize) {
        let joints = sk.joints();
        let n = sk.len();
        self.step.clear();
        self.step.resize(n, 0.0);
        for part in self.parts.chunks_exact(n).take(rank) {
            for (d, p) in self.step.iter_mut().zip(part) {
                *d += p;
            }
        }
        if kind == SolverKind::Sdls {
            clamp_max_abs(&mut self.step, GAMMA_MAX);
        }
        for (d, j) in self.step.iter_mut().zip(joints) {
            *d /= (1.0 + j.stiffness).sqrt();
        }
        let smax = self.step.iter().fold(0.0f64, |m, d| m.max(d.abs()));
        if !self.cap_turn(smax, PINV_MAX_TURN) {
            self.step.iter_mut().for_each(|d| *d = f64::NAN);
        }
    }

    /// The stacked, weighted Jacobian `J W^-1/2` into `jm` (row-major, two rows per effector
    /// with a target, one column per bone; zero for a joint not `free`) and `sqrt w e` into
    /// `rhs`.
    pub(super) fn stacked_jacobian(&mut self, sk: &Skeleton) {
        let joints = sk.joints();
        let (m, n) = (self.act.len(), sk.len());
        self.jm.clear();
        self.jm.resize(2 * m * n, 0.0);
        for c in 0..n {
            let (lo, hi) = self.range[c];
            if lo == hi || !self.free[c] {
                continue;
            }
            let sc = 1.0 / (1.0 + joints[c].stiffness).sqrt();
            let p = self.fk.start[c];
            for k in lo..hi {
                let a = &self.act[k];
                let r = a.lever(a.at(&self.fk), p);
                let col = a.weight.sqrt() * sc * DVec2::new(-r.y, r.x);
                self.jm[2 * k * n + c] = col.x;
                self.jm[(2 * k + 1) * n + c] = col.y;
            }
        }
        self.rhs.clear();
        for a in &self.act {
            let e = a.weight.sqrt() * (a.target - a.at(&self.fk));
            self.rhs.push(e.x);
            self.rhs.push(e.y);
        }
    }

    /// The transpose's step `alpha W^-1 J^T e` into `step`, capped; its detail when recording.
    fn transpose_step_alpha(&mut self, sk: &Skeleton) -> Option<Detail> {
        let joints = sk.joints();
        // g = W^-1 J^T e (weighted).
        self.weighted_jte(joints, |c| 1.0 + joints[c].stiffness);
        // With an angle goal, a stretched path (straight, at the edge of its reach) or sliding
        // bones (their targets at the edge of the reach too) the problem is ill-conditioned:
        // steepest descent zigzags.
        let stretching = self.stretched.iter().flatten().any(|&f| f > 1.0);
        if self.angled || stretching || self.sliding {
            self.conjugate(joints);
        }
        // v = J g: how each effector moves along g; alpha = <e, v>_w / <v, v>_w.
        self.jac.clear();
        self.jac.resize(self.act.len(), DVec2::ZERO);
        for c in 0..sk.len() {
            let (lo, hi) = self.range[c];
            let g = self.step[c];
            if g == 0.0 {
                continue;
            }
            let p = self.fk.start[c];
            if !self.angled {
                // Points only: the tip is the lever's end (the same numbers, fewer branches).
                for k in lo..hi {
                    let r = self.fk.tip[self.act[k].bone] - p;
                    self.jac[k] += g * DVec2::new(-r.y, r.x);
                }
                continue;
            }
            for k in lo..hi {
                let a = &self.act[k];
                let r = a.lever(a.at(&self.fk), p);
                self.jac[k] += g * DVec2::new(-r.y, r.x);
            }
        }
        let (mut num, mut den) = (0.0, 0.0);
        for (a, v) in self.act.iter().zip(&self.jac) {
            num += a.weight * v.dot(a.target - a.at(&self.fk));
            den += a.weight * v.length_squared();
        }
        let alpha = if den > 0.0 { num / den } else { 0.0 };
        for d in &mut self.step {
            *d *= alpha;
        }
        let smax = self.step.iter().fold(0.0f64, |m, d| m.max(d.abs()));
        if !self.cap_step(smax) {
            self.step.iter_mut().for_each(|d| *d = f64::NAN);
        }
        self.rec.on.then(|| {
            Detail::JacobianTranspose(TransposeDetail {
                step: self.step.clone(),
                alpha,
                scale: 1.0,
            })
        })
    }
}

impl SolveState {
    /// With an angle goal, a stretched path or sliding bones, the transpose's direction `g = W^-1 J^T e` (in `step`) made
    /// conjugate to the last one (Polak and Ribiere's `beta`, in the norm weighted by `W`,
    /// restarted at 0 when negative or when a joint was dropped at a limit): the angle rows
    /// leave a chain fewer spare joints, and steepest descent zigzags along the narrow valley
    /// that makes.
    fn conjugate(&mut self, joints: &[Joint]) {
        let n = joints.len();
        let restart = self.cg.0.len() != n || self.free.iter().any(|f| !f);
        let (prev_g, prev_d) = &mut self.cg;
        let mut beta = 0.0;
        if !restart {
            let (mut num, mut den) = (0.0, 0.0);
            for c in 0..n {
                let w = 1.0 + joints[c].stiffness;
                num += w * self.step[c] * (self.step[c] - prev_g[c]);
                den += w * prev_g[c] * prev_g[c];
            }
            if den > 0.0 && num > 0.0 && (num / den).is_finite() {
                beta = num / den;
            }
        }
        prev_g.clear();
        prev_g.extend_from_slice(&self.step);
        if beta > 0.0 {
            for (d, p) in self.step.iter_mut().zip(prev_d.iter()) {
                *d += beta * p;
            }
        }
        prev_d.clear();
        prev_d.extend_from_slice(&self.step);
    }

    /// The fold of a body its Jacobian cannot move toward the error, into `step`: on the path
    /// from the base to the first effector with a target, its first joint turned by `FOLD` and
    /// the joint halfway along (by length) by `-2 FOLD`, so the effector comes back along its
    /// line without moving sideways to first order (the fold of `unstick.rs`, in two joints).
    fn fold_step(&mut self, sk: &Skeleton) {
        self.step.clear();
        self.step.resize(sk.len(), 0.0);
        let Some(a) = self.act.first() else { return };
        let mut path = vec![a.bone];
        while let Some(p) = sk.parents()[*path.last().unwrap_or(&0)] {
            path.push(p);
        }
        path.reverse();
        let joints = sk.joints();
        let total: f64 = path.iter().map(|&c| joints[c].length).sum();
        let mut run = 0.0;
        let mut mid = None;
        for &c in &path {
            if run >= 0.5 * total {
                mid = Some(c);
                break;
            }
            run += joints[c].length;
        }
        self.step[path[0]] = FOLD;
        if let Some(m) = mid.filter(|&m| m != path[0]) {
            self.step[m] = -2.0 * FOLD;
        }
    }
}

/// The fold's turn, radians.
const FOLD: f64 = 0.25;

/// The deepest fold tried as a candidate beside a rank-deficient step, in folds (2 rad on
/// the first joint).
const FOLD_DEEPEST: f64 = 8.0;

/// `v` scaled down so that its largest entry's magnitude is at most `limit`.
fn clamp_max_abs(v: &mut [f64], limit: f64) {
    let m = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if m > limit {
        let f = limit / m;
        v.iter_mut().for_each(|x| *x *= f);
    }
}
