//! Cyclic coordinate descent: sweep the joints from the tip to the base, turning each so that
//! the effector points at the target as seen from that joint. One iteration is one sweep, O(n):
//! turning joint i moves the effector on a circle about joint i and leaves every joint before
//! i in place, so the sweep needs no forward kinematics until it ends.
//!
//! Limits: each turn is projected into the joint's range (always hard: CCD has no objective to
//! carry a soft penalty). Stiffness: each turn is scaled by `1 / (1 + stiffness)`.

use glam::DVec2;

use super::{SETTLE_PX, SolveParams, SolveReport, Unstick, clamp_joint, distance, finish, forward};
use crate::chain::Chain;

/// Scratch state of the CCD solver.
#[derive(Debug, Clone, Default)]
pub struct CcdSolver {
    angles: Vec<f64>,
    pos: Vec<DVec2>,
    unstick: Unstick,
    /// Distance after every iteration of the last solve, when tracing.
    pub(crate) trace: Option<Vec<f64>>,
}

impl CcdSolver {
    /// Solves from the chain's current pose and writes the result back (the caller,
    /// [`super::Solver::solve`], has checked the target and the parameters).
    pub(crate) fn solve(
        &mut self,
        chain: &mut Chain,
        target: DVec2,
        params: &SolveParams,
    ) -> SolveReport {
        let joints = chain.joints();
        let n = joints.len();
        chain.angles_into(&mut self.angles);
        forward(chain.base(), joints, &self.angles, &mut self.pos);
        let mut dist = distance(self.pos[n], target);
        let mut iterations = 0;
        self.unstick.reset();
        if let Some(t) = &mut self.trace {
            t.clear();
        }
        while dist > params.tolerance && iterations < params.max_iterations {
            iterations += 1;
            let mut e = self.pos[n];
            for i in (0..n).rev() {
                let p = self.pos[i];
                let a = e - p;
                let b = target - p;
                if a.length_squared() < 1e-24 || b.length_squared() < 1e-24 {
                    continue;
                }
                let j = &joints[i];
                let turn = a.perp_dot(b).atan2(a.dot(b)) / (1.0 + j.stiffness);
                let new = clamp_joint(j, self.angles[i] + turn);
                let d = new - self.angles[i];
                self.angles[i] = new;
                let (s, c) = d.sin_cos();
                e = p + DVec2::new(c * a.x - s * a.y, s * a.x + c * a.y);
            }
            forward(chain.base(), joints, &self.angles, &mut self.pos);
            let new_dist = distance(self.pos[n], target);
            if let Some(t) = &mut self.trace {
                t.push(new_dist);
            }
            if dist - new_dist < SETTLE_PX {
                if new_dist > params.tolerance
                    && self.unstick.kick(joints, &mut self.angles, new_dist)
                {
                    forward(chain.base(), joints, &self.angles, &mut self.pos);
                    dist = distance(self.pos[n], target);
                    continue;
                }
                dist = new_dist;
                break;
            }
            dist = new_dist;
        }
        finish(
            chain,
            &self.unstick,
            &mut self.angles,
            dist,
            target,
            iterations,
            params.tolerance,
        )
    }
}
