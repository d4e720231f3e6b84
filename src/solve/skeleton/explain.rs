//! The skeleton solvers' iteration trace (see [`crate::solve::iterations`]): what each iteration
//! computed, built only when recording, from the pose and positions at the iteration's start.

use glam::DVec2;

use super::super::iterations::{
    CcdDetail, CcdTurn, Detail, DlsDetail, FabrikDetail, GradientDetail, GradientMove, SubBase,
};
use super::super::objective::joint_penalty;
use super::SolveState;
use crate::model::Skeleton;

impl SolveState {
    /// Keeps the pose at the start of an iteration, and its positions when recording.
    pub(super) fn mark(&mut self) {
        self.last_pose.clone_from(&self.angles);
        if self.rec.on {
            self.rec_fk.clone_from(&self.fk);
            self.rec_angles.clone_from(&self.angles);
        }
    }

    /// Records the iteration that led to the current pose (call only when recording).
    pub(super) fn log(&mut self, sk: &Skeleton, hard: bool, detail: Detail) {
        let s2 = self.sq_sum(&self.fk);
        let err = self.err_of(s2, sk.joints(), &self.angles);
        let px = self.worst(&self.fk.tip);
        self.rec
            .push(sk.joints(), hard, &self.angles, err, px, detail);
    }

    /// `sum w d^2` with bone `c` probed by `g` (its subtree's effectors rotated about its joint).
    fn probed_sum(&self, c: usize, g: f64) -> f64 {
        let (lo, hi) = self.range[c];
        let p = self.rec_fk.start[c];
        let (s, co) = g.sin_cos();
        self.act
            .iter()
            .enumerate()
            .map(|(k, a)| {
                let mut e = self.rec_fk.tip[a.bone];
                if k >= lo && k < hi {
                    let r = e - p;
                    e = p + DVec2::new(co * r.x - s * r.y, s * r.x + co * r.y);
                }
                a.weight * (e - a.target).length_squared()
            })
            .sum()
    }

    /// The gradient iteration just taken, that moved as `how` says: the gradient at its start
    /// (still in `grad`), the probe values, each effector's share of each joint's gradient, and
    /// the step along the direction when `how` is the last move's.
    pub(super) fn gradient_detail_as(
        &self,
        sk: &Skeleton,
        probe: f64,
        how: GradientMove,
    ) -> Detail {
        let joints = sk.joints();
        let n = sk.len();
        let a = &self.rec_angles;
        let total_pen: f64 = joints
            .iter()
            .zip(&self.start)
            .zip(a)
            .map(|((j, &a0), &x)| joint_penalty(j, a0, x))
            .sum();
        let dist = |s2: f64| (s2.max(0.0) / self.total_w).sqrt() / self.reach;
        let mut probes = Vec::with_capacity(n);
        let mut contributions: Vec<(usize, Vec<f64>)> =
            self.act.iter().map(|a| (a.eff, vec![0.0; n])).collect();
        for c in 0..n {
            let j = &joints[c];
            let here = joint_penalty(j, self.start[c], a[c]);
            let pen = |da: f64| total_pen - here + joint_penalty(j, self.start[c], a[c] + da);
            let (sp, sm) = (self.probed_sum(c, probe), self.probed_sum(c, -probe));
            probes.push([dist(sp) + pen(probe), dist(sm) + pen(-probe)]);
            // Each effector's share of the distance part, in proportion to its change of w d^2.
            let (lo, hi) = self.range[c];
            let p = self.rec_fk.start[c];
            let (s, co) = probe.sin_cos();
            let mut deltas = Vec::with_capacity(hi - lo);
            for k in lo..hi {
                let act = &self.act[k];
                let r = self.rec_fk.tip[act.bone] - p;
                let rot = |s: f64| p + DVec2::new(co * r.x - s * r.y, s * r.x + co * r.y);
                let d = act.weight
                    * ((rot(s) - act.target).length_squared()
                        - (rot(-s) - act.target).length_squared());
                deltas.push(d);
            }
            let sum: f64 = deltas.iter().sum();
            let part = dist(sp) - dist(sm);
            if sum != 0.0 && sum.is_finite() {
                for (k, d) in (lo..hi).zip(deltas) {
                    contributions[k].1[c] = part * d / sum;
                }
            }
        }
        Detail::Gradient(GradientDetail {
            gradient: self.grad.clone(),
            probes,
            probe,
            how,
            step_scale: self.step_scale.filter(|_| how == self.how),
            contributions,
        })
    }

    /// The CCD sweep just taken (from the pose in `rec_angles` to the one in `angles`): each
    /// bone's turn, with the weighted centre of its subtree's effectors before it, and the
    /// turn each of those effectors alone asks for.
    pub(super) fn ccd_detail(&self, sk: &Skeleton, accelerated: bool) -> Detail {
        let joints = sk.joints();
        let mut eff: Vec<DVec2> = self.act.iter().map(|a| self.rec_fk.tip[a.bone]).collect();
        let mut turns = Vec::new();
        let mut contributions = Vec::new();
        for c in (0..sk.len()).rev() {
            let (lo, hi) = self.range[c];
            if lo == hi {
                continue;
            }
            let p = self.rec_fk.start[c];
            let (mut centre, mut w) = (DVec2::ZERO, 0.0);
            let mut asks = Vec::with_capacity(hi - lo);
            // The picture is of the tips' turns (an angle goal has no point to draw).
            for k in (lo..hi).filter(|&k| !self.act[k].angle) {
                let a = &self.act[k];
                centre += a.weight * eff[k];
                w += a.weight;
                let (u, v) = (eff[k] - p, a.target - p);
                asks.push((
                    a.eff,
                    u.perp_dot(v).atan2(u.dot(v)) / (1.0 + joints[c].stiffness),
                ));
            }
            let turn = self.sweep_angles[c] - self.rec_angles[c];
            turns.push(CcdTurn {
                joint: c,
                turn,
                pivot: p,
                effector: centre / w,
            });
            contributions.push(asks);
            let (s, co) = turn.sin_cos();
            for e in &mut eff[lo..hi] {
                let r = *e - p;
                *e = p + DVec2::new(co * r.x - s * r.y, s * r.x + co * r.y);
            }
        }
        Detail::Ccd(CcdDetail {
            turns,
            contributions,
            accelerated,
        })
    }

    /// The FABRIK pass just computed (in `fwd` and `trial_fk`): the forward pass's proposed
    /// tips, the backward pass's tips, and every sub-base where branches meet.
    pub(super) fn fabrik_detail(&self, sk: &Skeleton) -> Detail {
        let n = sk.len();
        let parents = sk.parents();
        let mut forward = vec![DVec2::NAN; n];
        let mut starts = vec![DVec2::NAN; n];
        let mut proposals: Vec<Vec<(Option<usize>, DVec2)>> = vec![Vec::new(); n];
        for a in self.act.iter().filter(|a| !a.angle) {
            proposals[a.bone].push((Some(a.eff), a.target));
        }
        for c in 0..n {
            let (lo, hi) = self.range[c];
            if lo == hi {
                continue;
            }
            forward[c] = self.fwd[2 * c];
            starts[c] = self.fwd[2 * c + 1];
            if let Some(p) = parents[c] {
                proposals[p].push((None, self.fwd[2 * c + 1]));
            }
        }
        let sub_bases = proposals
            .into_iter()
            .enumerate()
            .filter(|(_, p)| p.len() > 1)
            .map(|(c, p)| SubBase {
                bone: c,
                proposals: p,
                centroid: self.fwd[2 * c],
            })
            .collect();
        Detail::Fabrik(FabrikDetail {
            forward,
            starts,
            backward: self.trial_fk.tip.clone(),
            accepted: false,
            sub_bases,
        })
    }

    /// The DLS iteration just taken: per effector with a target, each bone's Jacobian column
    /// at the iteration's start (zero off its path), and the damping of the step.
    pub(super) fn dls_detail(&self, sk: &Skeleton, damping: f64) -> Detail {
        let n = sk.len();
        let columns = self
            .act
            .iter()
            .enumerate()
            .filter(|(_, a)| !a.angle)
            .map(|(k, a)| {
                let col = (0..n)
                    .map(|c| {
                        let (lo, hi) = self.range[c];
                        if k >= lo && k < hi {
                            let r = self.rec_fk.tip[a.bone] - self.rec_fk.start[c];
                            DVec2::new(-r.y, r.x)
                        } else {
                            DVec2::ZERO
                        }
                    })
                    .collect();
                (a.eff, col)
            })
            .collect();
        Detail::Dls(DlsDetail { columns, damping })
    }
}
