//! Sliding bones, once for every method. A sliding bone's length is a variable within its
//! range besides its angle. With the angles held, every tip is linear in the lengths (`tip =
//! base + sum l_c u_c` over its path, `u_c` bone `c`'s direction), so the lengths that bring
//! the tips nearest their targets are one regularised linear least-squares problem, solved
//! exactly in the space of the goals (the size of DLS's): the lengths' step. A solve runs the
//! method at the current lengths; while a goal is unmet it takes the lengths' step (recorded
//! as an iteration of its own), and runs the method again from there, until the step gains
//! nothing or the iterations are spent.
//!
//! Minimised: `sum_k w_k |r_k - J_k dl|^2 + W sum_c (s_c + EPS) dl_c^2`, `r_k` the point goals'
//! residuals, `J_k` their columns `u_c` (every sliding bone on the path), `W` the targets'
//! total weight and `s_c` the bone's stiffness: a stiffness of 1 takes half the step a free
//! bone alone would, as a joint of stiffness 1 turns half as far in the gradient's step. A
//! length in pixels and an angle in radians never meet in one step, so no weight between the
//! two is needed. The ranges hold exactly: a length that the step takes past its range stops
//! at its end and leaves the step, which is solved again for the others.

use super::*;
use crate::iterations::SlideDetail;

/// The regularisation that keeps the step unique where the goals leave lengths free (a
/// ridge this small gives, to about 1e-7 relative, the least-norm step).
const EPS: f64 = 1e-9;
/// The first run's most iterations; each later run may take twice as many as the one before.
const FIRST_RUN: usize = 32;

impl SolveState {
    /// Runs `kind` at the current lengths, then, while some bone slides and a goal is unmet,
    /// the lengths' step and `kind` again (see the module docs). The iterations, the lengths'
    /// steps among them; `sk` ends at the last lengths (the caller writes the angles).
    pub(super) fn run_sliding(
        &mut self,
        kind: SolverKind,
        sk: &mut Skeleton,
        params: &SolveParams,
    ) -> usize {
        if !sk.slides() {
            return self.method(kind, sk, params);
        }
        // Each run at most twice as long as the one before, so that a method that creeps
        // toward a target beyond its current reach (the Jacobian transpose) lets the lengths
        // move in time.
        let run = |used: usize, budget: usize| SolveParams {
            max_iterations: (params.max_iterations - used).min(budget),
            ..*params
        };
        let mut budget = FIRST_RUN;
        let mut ran = self.method(kind, sk, &run(0, budget));
        let mut used = ran;
        loop {
            self.fk.run(sk, &self.angles, directions);
            if used >= params.max_iterations || !self.unmet(&self.fk, params) {
                break;
            }
            // A run that its budget cut goes on even when the lengths gain nothing.
            let cut = ran >= budget;
            let before = self.rec.on.then(|| sk.lengths());
            let step = self.slide_step(sk);
            // Among obstacles, a lengths' step that a bone would not make free is not taken.
            let step = step.filter(|(l, _)| self.fence.lengths_free(sk, &self.angles, l));
            match step {
                Some((lengths, s2)) => {
                    sk.set_slid_lengths(&lengths);
                    used += 1;
                    if let Some(before) = before {
                        let after = sk.lengths();
                        let step = after.iter().zip(&before).map(|(a, b)| a - b).collect();
                        self.rec.lengths = after;
                        let err = self.err_of(s2, sk.joints(), &self.angles);
                        self.fk.run(sk, &self.angles, directions);
                        let px = self.worst(&self.fk.tip);
                        let detail = Detail::Slide(SlideDetail { step });
                        self.rec
                            .push(sk.joints(), true, &self.angles, err, px, detail);
                    }
                    self.push_trace();
                }
                None if cut && used < params.max_iterations => {}
                None => break,
            }
            self.begin_run(sk);
            budget = budget.saturating_mul(2);
            ran = self.method(kind, sk, &run(used, budget));
            used += ran;
        }
        used
    }

    /// The sliding bones' lengths after the lengths' step from the current pose (canonical
    /// order; the fixed bones' as they are), and `sum w d^2` there; `None` when no step
    /// lowers `sum w d^2` by more than a nanometre's worth.
    fn slide_step(&mut self, sk: &Skeleton) -> Option<(Vec<f64>, f64)> {
        let joints = sk.joints();
        let n = joints.len();
        self.fk.run(sk, &self.angles, directions);
        let before = self.sq_sum(&self.fk);
        let points: Vec<usize> = (0..self.act.len())
            .filter(|&a| !self.act[a].angle)
            .collect();
        if points.is_empty() {
            return None;
        }
        // Each point goal's place among the points, per `act` index.
        let mut slot = vec![usize::MAX; self.act.len()];
        for (k, &a) in points.iter().enumerate() {
            slot[a] = k;
        }
        let dirs: Vec<DVec2> = (self.fk.abs.iter())
            .map(|&a| {
                let (s, c) = sin_cos(a);
                DVec2::new(c, s)
            })
            .collect();
        let total = self.total_w.max(f64::MIN_POSITIVE);
        let mut lengths: Vec<f64> = joints.iter().map(|j| j.length).collect();
        let mut free: Vec<bool> = joints.iter().map(|j| j.slide.is_some()).collect();
        let m = 2 * points.len();
        // The body at the step's lengths (one copy, its sliding bones set on each pass).
        let mut held = sk.clone();
        let mut fk = Kinematics::default();
        for _ in 0..n.min(64) + 1 {
            // The residuals at the current lengths.
            held.set_slid_lengths(&lengths);
            fk.run(&held, &self.angles, directions);
            let mut r = vec![0.0; m];
            for (k, &a) in points.iter().enumerate() {
                let d = self.act[a].target - fk.tip[self.act[a].bone];
                r[2 * k] = d.x;
                r[2 * k + 1] = d.y;
            }
            // G = J P^-1 J^T + W^-1, P = W (s + EPS).
            let mut g = vec![0.0; m * m];
            for (k, &a) in points.iter().enumerate() {
                let w = self.act[a].weight.max(f64::MIN_POSITIVE);
                g[2 * k * m + 2 * k] += 1.0 / w;
                g[(2 * k + 1) * m + 2 * k + 1] += 1.0 / w;
            }
            let inv_p = |c: usize| 1.0 / (total * (joints[c].stiffness + EPS));
            for c in (0..n).filter(|&c| free[c]) {
                let (lo, hi) = self.range[c];
                let u = dirs[c];
                let q = inv_p(c);
                let uu = [u.x * u.x * q, u.x * u.y * q, u.y * u.y * q];
                let ks: Vec<usize> = (lo..hi)
                    .map(|a| slot[a])
                    .filter(|&k| k != usize::MAX)
                    .collect();
                for &i in &ks {
                    for &j in &ks {
                        let (r0, c0) = (2 * i, 2 * j);
                        g[r0 * m + c0] += uu[0];
                        g[r0 * m + c0 + 1] += uu[1];
                        g[(r0 + 1) * m + c0] += uu[1];
                        g[(r0 + 1) * m + c0 + 1] += uu[2];
                    }
                }
            }
            if !cholesky_solve(&mut g, m, &mut r) {
                return None;
            }
            // dl_c = P_c^-1 u_c . (the sum of y over the goals below c). A length the step
            // takes past its range stops at its end and leaves the step; the others are
            // solved again from where they are.
            let mut stepped = lengths.clone();
            let mut clamped = false;
            for c in 0..n {
                let Some(s) = joints[c].slide.filter(|_| free[c]) else {
                    continue;
                };
                let (lo, hi) = self.range[c];
                let mut y = DVec2::ZERO;
                for k in (lo..hi).map(|a| slot[a]).filter(|&k| k != usize::MAX) {
                    y += DVec2::new(r[2 * k], r[2 * k + 1]);
                }
                let l = lengths[c] + inv_p(c) * dirs[c].dot(y);
                if !s.contains(l) {
                    lengths[c] = s.clamp(l);
                    free[c] = false;
                    clamped = true;
                }
                stepped[c] = s.clamp(l);
            }
            if !clamped {
                lengths = stepped;
                break;
            }
            if !free.iter().any(|&f| f) {
                break;
            }
        }
        held.set_slid_lengths(&lengths);
        fk.run(&held, &self.angles, directions);
        let after = self.sq_sum(&fk);
        let gain = before - after;
        (gain.is_finite() && gain > SETTLE_PX * SETTLE_PX * total).then_some((lengths, after))
    }
}
