//! The solver's state cloned field by field (see the impl's docs): kept apart from the
//! state's definition, which it lists whole.

use super::SolveState;

/// Field by field as the derive would, each through one helper per type that is not inlined:
/// the same clone in a fraction of the code (the page's module).
impl Clone for SolveState {
    fn clone(&self) -> Self {
        #[inline(never)]
        fn c<T: Clone>(x: &T) -> T {
            x.clone()
        }
        Self {
            act: c(&self.act),
            range: c(&self.range),
            angles: c(&self.angles),
            start: c(&self.start),
            trial: c(&self.trial),
            fk: c(&self.fk),
            trial_fk: c(&self.trial_fk),
            grad: c(&self.grad),
            gscale: self.gscale,
            vel: c(&self.vel),
            steps: c(&self.steps),
            dir: c(&self.dir),
            sums: c(&self.sums),
            path_d: c(&self.path_d),
            path_p: c(&self.path_p),
            eff: c(&self.eff),
            fwd: c(&self.fwd),
            jac: c(&self.jac),
            dls: c(&self.dls),
            mat: c(&self.mat),
            rhs: c(&self.rhs),
            step: c(&self.step),
            free: c(&self.free),
            anderson: c(&self.anderson),
            unstick: c(&self.unstick),
            weight_prefix: c(&self.weight_prefix),
            memory: c(&self.memory),
            alpha: c(&self.alpha),
            spare_pair: c(&self.spare_pair),
            spare_step: c(&self.spare_step),
            sub_wait: self.sub_wait,
            sub_miss: self.sub_miss,
            fresh: self.fresh,
            split: self.split,
            angled: self.angled,
            sliding: self.sliding,
            inv_stiff: c(&self.inv_stiff),
            prev_grad: c(&self.prev_grad),
            last_angles: c(&self.last_angles),
            pending: self.pending,
            aims: c(&self.aims),
            how: self.how,
            step_scale: self.step_scale,
            obj: self.obj,
            small: self.small,
            total_w: self.total_w,
            reach: self.reach,
            any_penalty: self.any_penalty,
            any_limits: self.any_limits,
            last_step: self.last_step,
            rec: c(&self.rec),
            rec_fk: c(&self.rec_fk),
            rec_angles: c(&self.rec_angles),
            last_pose: c(&self.last_pose),
            sweep_angles: c(&self.sweep_angles),
            trace: c(&self.trace),
            jm: c(&self.jm),
            svd: c(&self.svd),
            parts: c(&self.parts),
            parts_used: self.parts_used,
            ga: c(&self.ga),
            cg: c(&self.cg),
            stretched: c(&self.stretched),
            fence: c(&self.fence),
            rep_angles: c(&self.rep_angles),
            rep_fk: c(&self.rep_fk),
            deadline: self.deadline,
            restarts_used: self.restarts_used,
        }
    }
}
