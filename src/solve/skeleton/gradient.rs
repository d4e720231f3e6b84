//! Hugo Elias's gradient method, one code for every body: the O(n) gradient from per-subtree
//! sums, the listing's fixed step (`classic`), or the default mode's subspace step (see
//! `subspace.rs`) and line search along the stiffness-scaled direction corrected by L-BFGS
//! curvature pairs, with the escapes of `escape.rs` and the hops of `hop.rs`.

#![allow(clippy::needless_range_loop)] // index arithmetic over parallel per-bone arrays

use super::*;

/// Curvature pairs the gradient solver remembers.
const LBFGS_MEMORY: usize = 4;

impl SolveState {
    /// The O(n) gradient at the current pose into `grad`; its largest magnitude.
    pub(super) fn compute_gradient(&mut self, sk: &Skeleton, probe: f64) -> f64 {
        let n = sk.len();
        let base = sk.base();
        let parents = sk.parents();
        let joints = sk.joints();
        // Subtree sums, in coordinates about the base (smaller numbers, less cancellation).
        // One target's are its own on its path and zero elsewhere: no table.
        let own = |a: &Active| {
            let w = a.weight;
            if a.angle {
                let (u, v) = (a.at(&self.fk), a.target);
                return Sums {
                    auv: w * u.dot(v),
                    auxv: w * u.perp_dot(v),
                    aw: w,
                    ..Sums::default()
                };
            }
            let e = self.fk.tip[a.bone] - base;
            let t = a.target - base;
            Sums {
                w,
                we: w * e,
                wt: w * t,
                wet: w * e.dot(t),
                wext: w * e.perp_dot(t),
                ..Sums::default()
            }
        };
        let one = match self.act.as_slice() {
            [a] => Some(own(a)),
            _ => None,
        };
        if one.is_none() {
            self.sums.clear();
            self.sums.resize(n, Sums::default());
            for a in &self.act {
                let o = own(a);
                let s = &mut self.sums[a.bone];
                s.add(&o);
            }
            for c in (1..n).rev() {
                if let Some(p) = parents[c] {
                    let s = self.sums[c];
                    self.sums[p].add(&s);
                }
            }
        }
        let total = self.sq_sum(&self.fk);
        let (sn, cs) = probe.sin_cos();
        let scale = 1.0 / (self.total_w.sqrt() * self.reach);
        // The curvature pairs and the direction use the gradient times the RMS distance: the
        // gradient of `err` (a distance, a cone at the targets) scaled to that of the squared
        // distance, whose curvature stays put as the effectors close in.
        self.gscale = (total.max(0.0) / self.total_w).sqrt().max(1e-300);
        let mut gmax = 0.0f64;
        self.grad.clear();
        for c in 0..n {
            let s = match one {
                Some(o) if self.range[c].0 < self.range[c].1 => o,
                Some(_) => Sums::default(),
                None => self.sums[c],
            };
            if s.w == 0.0 && s.aw == 0.0 {
                // No target below this bone: only the penalties move with it.
                let gi = penalty_diff(&joints[c], self.start[c], self.angles[c], probe);
                self.grad.push(gi);
                gmax = gmax.max(gi.abs());
                continue;
            }
            let p = self.fk.start[c] - base;
            // u = e - p, v = t - p: sum w u.v and sum w u x v from the subtree sums.
            let uv = s.wet - p.dot(s.wt) - p.dot(s.we) + p.length_squared() * s.w + s.auv;
            let uxv = s.wext - s.we.perp_dot(p) - p.perp_dot(s.wt) + s.auxv;
            let common = total + 2.0 * (1.0 - cs) * uv;
            let plus = (common - 2.0 * sn * uxv).max(0.0).sqrt();
            let minus = (common + 2.0 * sn * uxv).max(0.0).sqrt();
            let mut gi = (plus - minus) * scale;
            let j = &joints[c];
            if j.limits.is_some() || j.stiffness > 0.0 {
                gi += penalty_diff(j, self.start[c], self.angles[c], probe);
            }
            if gi.is_nan() {
                gmax = f64::NAN;
            } else if gi.abs() > gmax {
                gmax = gi.abs();
            }
            self.grad.push(gi);
        }
        gmax
    }

    /// `trial = angles - t dir` (projected into hard limits) and its forward kinematics.
    pub(super) fn set_trial(&mut self, sk: &Skeleton, t: f64, hard: bool) {
        let dir = std::mem::take(&mut self.dir);
        self.trial_along(sk, &dir, -t, hard);
        self.dir = dir;
    }

    /// `trial = angles + f step` (projected into hard limits) and its forward kinematics: the
    /// sums first, in one pass the compiler vectorises, then the projection where some joint
    /// has limits.
    pub(super) fn trial_along(&mut self, sk: &Skeleton, step: &[f64], f: f64, hard: bool) {
        self.trial.clear();
        let sums = self.angles.iter().zip(step).map(|(&x, &d)| x + f * d);
        self.trial.extend(sums);
        if hard && self.any_limits {
            for (x, j) in self.trial.iter_mut().zip(sk.joints()) {
                *x = clamp_joint(j, *x);
            }
        }
        self.trial_fk.run(sk, &self.trial, directions);
        self.fence
            .keep_free(sk, &self.angles, &mut self.trial, &mut self.trial_fk);
    }

    pub(super) fn accept_trial(&mut self) {
        std::mem::swap(&mut self.angles, &mut self.trial);
        std::mem::swap(&mut self.fk, &mut self.trial_fk);
    }

    pub(super) fn gradient(&mut self, sk: &Skeleton, params: &SolveParams) -> usize {
        self.obj = self.err_of(self.sq_sum(&self.fk), sk.joints(), &self.angles);
        self.small = 0;
        self.fresh = true;
        self.aim_paths(sk);
        let iterations = self.descend(sk, params, 0, params.max_iterations);
        self.hop(sk, params, iterations)
    }

    /// Gradient steps from the current pose until the targets are within the tolerance, no
    /// step gains, or `iterations` reaches `max`; the iterations so far.
    pub(super) fn descend(
        &mut self,
        sk: &Skeleton,
        params: &SolveParams,
        mut iterations: usize,
        max: usize,
    ) -> usize {
        let hard = params.limits == LimitMode::Hard;
        while self.unmet(&self.fk, params) && iterations < max {
            iterations += 1;
            self.mark();
            let go_on = self.gradient_step(sk, params);
            self.push_trace();
            if self.rec.on {
                let d = self.gradient_detail_as(sk, params.probe, self.how);
                self.log(sk, hard, d);
            }
            if !go_on {
                break;
            }
        }
        iterations
    }

    /// One iteration of the gradient method from the current pose: the gradient, then the
    /// listing's fixed step (`classic`), or the default mode's subspace step or line search,
    /// and at a standstill its escapes (see `escape.rs`). False when the solve should end (no
    /// move lowers `err`).
    pub(super) fn gradient_step(&mut self, sk: &Skeleton, params: &SolveParams) -> bool {
        let hard = params.limits == LimitMode::Hard;
        self.how = GradientMove::None;
        self.step_scale = None;
        let gmax = self.compute_gradient(sk, params.probe);
        if !gmax.is_finite() {
            return false;
        }
        if gmax < ZERO_GRADIENT {
            return self.try_fold(sk, params, hard);
        }
        if params.mode == GradientMode::Classic {
            return self.classic_step(sk, hard);
        }
        // One target out of its path's reach is best met by that path straight toward it: tried
        // first, on a solve's first iteration, and again at a standstill (with several targets
        // the best pose is a compromise that a straightened path seldom nears).
        if std::mem::take(&mut self.fresh) && self.act.len() == 1 {
            self.last_angles.clone_from(&self.angles);
            if self.try_straighten(sk, hard) {
                self.rebase(sk, hard);
                return true;
            }
        }
        let before = self.obj;
        let moved = self.default_step(sk, hard);
        if moved && self.gained(before) {
            return true;
        }
        // A standstill: no step lowers `err`, or two in a row gained next to nothing (the
        // pose has settled: a target out of reach, a limit, a stiff joint), unless one target's
        // path can still be straightened toward it (out of reach) or a folded bone turned out.
        self.small = 0;
        let one = self.act.len() == 1;
        let more = (one && self.try_straighten(sk, hard)) || self.try_unfold(sk, hard);
        if more && moved {
            self.rebase(sk, hard);
        }
        more
    }

    /// The listing's step, `angles -= gradient`, each joint's turn capped at [`MAX_TURN`] (a
    /// large stiffness times the probe makes the plain step overshoot more each time and
    /// diverge). False if it leaves `err` undefined.
    fn classic_step(&mut self, sk: &Skeleton, hard: bool) -> bool {
        self.dir.clear();
        self.dir
            .extend(self.grad.iter().map(|g| g.clamp(-MAX_TURN, MAX_TURN)));
        self.set_trial(sk, 1.0, hard);
        let o = self.err_of(self.sq_sum(&self.trial_fk), sk.joints(), &self.trial);
        if !o.is_finite() {
            return false;
        }
        self.accept_trial();
        self.obj = o;
        self.how = GradientMove::Classic;
        self.step_scale = Some(1.0);
        true
    }

    /// The default mode's move: the subspace step, else a line search along the direction
    /// (stiffness-scaled, corrected by curvature pairs). True if it moved.
    fn default_step(&mut self, sk: &Skeleton, hard: bool) -> bool {
        let joints = sk.joints();
        self.complete_pair();
        self.last_angles.clone_from(&self.angles);
        loop {
            self.lbfgs_direction();
            if self.split {
                // Several targets, some out of reach: their aims conflict, and the linear
                // model's steps only shrink toward the compromise; the line search finds it.
            } else if self.sub_wait > 0 {
                self.sub_wait -= 1;
            } else if self.subspace_step(sk, hard) {
                self.sub_miss = 0;
                self.remember();
                return true;
            } else {
                // Where the linear model misleads (targets pulling apart, far out of reach),
                // its step is tried less often: after 1, 2, 4, then every 8 iterations.
                self.sub_wait = (1u8 << self.sub_miss.min(3)) - 1;
                self.sub_miss = self.sub_miss.saturating_add(1);
            }
            let dmax = self.dir.iter().fold(0.0f64, |m, d| m.max(d.abs()));
            let quasi_newton = !self.memory.is_empty();
            // The quasi-Newton step (t = 1) with curvature pairs, else the step that a linear
            // model of the effectors says lands on the targets.
            let lin = self.linear_model_step(sk);
            let lin = if lin.is_finite() && lin > 0.0 {
                lin
            } else {
                f64::NAN
            };
            let mut t = if quasi_newton { lin.min(1.0) } else { lin };
            if !(t.is_finite() && t > 0.0) {
                t = 2.0 * self.last_step;
            }
            let cap = MAX_TURN / dmax;
            t = t.min(cap);
            let mut moved = false;
            for halving in 0..MAX_HALVINGS {
                self.set_trial(sk, t, hard);
                let o = self.err_of(self.sq_sum(&self.trial_fk), joints, &self.trial);
                if o < self.obj {
                    self.accept_trial();
                    self.obj = o;
                    moved = true;
                    // A plain gradient step taken at once may be too short: double it while
                    // that pays.
                    if halving == 0 && !quasi_newton {
                        while 2.0 * t <= cap {
                            // From the pose before this iteration (`last_angles`).
                            std::mem::swap(&mut self.angles, &mut self.last_angles);
                            self.set_trial(sk, 2.0 * t, hard);
                            std::mem::swap(&mut self.angles, &mut self.last_angles);
                            let o2 = self.err_of(self.sq_sum(&self.trial_fk), joints, &self.trial);
                            if o2 < self.obj {
                                self.accept_trial();
                                self.obj = o2;
                                t *= 2.0;
                            } else {
                                break;
                            }
                        }
                    }
                    self.last_step = t;
                    break;
                }
                // A rejected quasi-Newton step falls back to the linear model's, if shorter.
                t = if halving == 0 && quasi_newton && lin < 0.5 * t {
                    lin
                } else {
                    0.5 * t
                };
                if t * dmax < 1e-16 {
                    break;
                }
            }
            if !moved {
                if !quasi_newton {
                    return false;
                }
                // The curvature pairs led nowhere: forget them and try the plain gradient.
                self.memory.clear();
                continue;
            }
            self.how = GradientMove::LineSearch;
            self.step_scale = Some(t);
            self.remember();
            self.keep_step();
            return true;
        }
    }

    /// Each joint's step scale, `1 / (1 + stiffness)`; each target's aim for the linear model,
    /// the nearest point its effector's path from the base can reach (of the path's annulus,
    /// [`nearest_reachable`]), so a target out of reach asks for a sensible step, not an
    /// impossible one; and whether several targets have one beyond its path's length.
    pub(super) fn aim_paths(&mut self, sk: &Skeleton) {
        let joints = sk.joints();
        let parents = sk.parents();
        self.inv_stiff.clear();
        self.inv_stiff
            .extend(joints.iter().map(|j| 1.0 / (1.0 + j.stiffness)));
        self.aims.clear();
        let mut beyond = false;
        for a in &self.act {
            if a.angle {
                // A direction is always within reach.
                self.aims.push(a.target);
                continue;
            }
            let path = std::iter::successors(Some(a.bone), |&c| parents[c]);
            let reach = annulus(path.map(|c| joints[c].length));
            // Beyond by more than rounding: a target on a tip of the body is not.
            beyond |= (a.target - sk.base()).length() > reach.1 * (1.0 + 1e-9);
            self.aims
                .push(nearest_reachable(sk.base(), reach, a.target));
        }
        self.split = beyond && self.act.len() > 1;
    }

    /// After an accepted step from `err` = `before`: false when this and the last step both
    /// gained next to nothing (the solve ends).
    fn gained(&mut self, before: f64) -> bool {
        if (before - self.obj) * self.reach < SETTLE_PX {
            self.small += 1;
            return self.small < 2;
        }
        self.small = 0;
        true
    }
}

impl SolveState {
    /// The step direction (subtracted from the angles) into `dir`: the gradient (on the
    /// squared distance's scale) over `1 + stiffness` per joint, corrected by the curvature
    /// that the last few steps showed (L-BFGS's two loops over `memory`, `H0 = gamma P` with
    /// `P` that diagonal scaling). Without memory, or if the correction is no descent
    /// direction, the scaled gradient alone.
    pub(super) fn lbfgs_direction(&mut self) {
        let k = self.gscale;
        let (dir, grad, p) = (&mut self.dir, &self.grad, &self.inv_stiff);
        dir.clear();
        dir.extend(grad.iter().map(|g| g * k));
        let m = self.memory.len();
        self.alpha.clear();
        for (s, y, rho) in self.memory.iter().rev() {
            let a = rho * dot(s, dir);
            for (d, yi) in dir.iter_mut().zip(y) {
                *d -= a * yi;
            }
            self.alpha.push(a);
        }
        // gamma = s.y / y.P.y from the newest pair.
        let gamma = match self.memory.back() {
            Some((s, y, _)) => {
                let (mut ypy, mut sy) = (-0.0f64, -0.0f64);
                for ((&yi, &pi), &si) in y.iter().zip(p).zip(s) {
                    ypy += yi * yi * pi;
                    sy += si * yi;
                }
                sy / ypy
            }
            None => 1.0,
        };
        for (d, pi) in dir.iter_mut().zip(p) {
            *d *= gamma * pi;
        }
        for ((s, y, rho), a) in self.memory.iter().zip(self.alpha.iter().rev()) {
            let b = rho * dot(y, dir);
            for (d, si) in dir.iter_mut().zip(s) {
                *d += (a - b) * si;
            }
        }
        if m > 0 && !(dot(dir, grad) > 0.0 && dir.iter().all(|d| d.is_finite())) {
            self.memory.clear();
            dir.clear();
            dir.extend(grad.iter().zip(p).map(|(&g, pi)| g * k * pi));
        }
        self.prev_grad.clear();
        self.prev_grad.extend(grad.iter().map(|g| g * k));
    }

    /// After an accepted step: the pair (step, change of gradient) for the next directions
    /// (kept only with positive curvature). The gradient at the new pose is computed at the
    /// next iteration, so the pair is completed there.
    pub(super) fn remember(&mut self) {
        self.pending = true;
    }

    /// Completes a pending pair with the gradient just computed at the current pose.
    pub(super) fn complete_pair(&mut self) {
        if !self.pending {
            return;
        }
        self.pending = false;
        // Into the spare buffers, which take the oldest pair's place once the memory is full.
        let (mut s, mut y) = std::mem::take(&mut self.spare_pair);
        s.clear();
        s.extend(
            self.angles
                .iter()
                .zip(&self.last_angles)
                .map(|(a, b)| a - b),
        );
        let k = self.gscale;
        y.clear();
        y.extend(
            self.grad
                .iter()
                .zip(&self.prev_grad)
                .map(|(a, b)| a * k - b),
        );
        // The three dot products in one pass, each summed in its own order (as `dot` would).
        let (mut sy, mut ss, mut yy) = (-0.0f64, -0.0f64, -0.0f64);
        for (&a, &b) in s.iter().zip(&y) {
            sy += a * b;
            ss += a * a;
            yy += b * b;
        }
        if sy > 1e-12 * ss.sqrt() * yy.sqrt() && sy.is_finite() {
            if self.memory.len() == LBFGS_MEMORY
                && let Some((s0, y0, _)) = self.memory.pop_front()
            {
                self.spare_pair = (s0, y0);
            }
            self.memory.push_back((s, y, 1.0 / sy));
        } else {
            self.spare_pair = (s, y);
        }
    }
}

/// `penalty(a + g) - penalty(a - g)` of one joint: the stiffness part in closed form,
/// `s ((d + g)^2 - (d - g)^2) = 4 s d g` with `d = a - a0`, which is exactly 0 for a joint that
/// has not moved (the difference of the rounded squares is not), so a free, stiff bone stays
/// exactly where it is.
pub(super) fn penalty_diff(j: &Joint, a0: f64, a: f64, g: f64) -> f64 {
    let mut p = 4.0 * j.stiffness * (a - a0) * g;
    if let Some(l) = j.limits {
        let (up, down) = (l.excess(a + g), l.excess(a - g));
        p += crate::solve::LIMIT_WEIGHT * (up * up - down * down);
    }
    p
}

pub(super) fn rms(s2: f64, w: f64) -> f64 {
    (s2.max(0.0) / w).sqrt()
}

/// A pass that took the weighted squared error `sum w d^2` from `*s2` to `new` (kept in `*s2`):
/// true when it gained less than [`SETTLE_PX`] of RMS error, so the solve has settled.
pub(super) fn settled(s2: &mut f64, new: f64, total_w: f64) -> bool {
    let gain = rms(*s2, total_w) - rms(new, total_w);
    *s2 = new;
    gain < SETTLE_PX
}
