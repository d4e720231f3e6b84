//! The report of a solve: each effector's distance in the body's written pose.

use super::*;

impl SolveState {
    /// The report of a solve that took `iterations`: each effector's distance to its target in
    /// the body's written pose (positions by the standard library's `sin_cos`, as the body's
    /// own), the largest, and convergence; one effector's without an allocation.
    pub(crate) fn report(
        &mut self,
        sk: &Skeleton,
        targets: &[Option<DVec2>],
        angles: &[Option<f64>],
        iterations: usize,
        params: &SolveParams,
    ) -> SolveReport {
        let tolerance = params.tolerance;
        self.rep_angles.clear();
        self.rep_angles.extend(sk.joints().iter().map(|j| j.angle));
        self.rep_fk
            .run(sk, &self.rep_angles, crate::model::std_directions);
        let tips = &self.rep_fk.tip;
        let error_of = |(e, t): (&crate::model::Effector, &Option<DVec2>)| {
            t.map(|t| super::super::distance(tips[e.bone], t))
        };
        let each = sk.effectors().iter().zip(targets).map(error_of);
        let errors: super::super::Errors = if targets.len() == 1 {
            super::super::Errors::one(each.clone().next().flatten())
        } else {
            each.collect::<Vec<_>>().into()
        };
        let error = errors.iter().flatten().fold(0.0, |m: f64, &e| m.max(e));
        let mut angle_errors = Vec::new();
        if angles.iter().any(Option::is_some) {
            let abs = &self.rep_fk.abs;
            let of =
                |(e, a): (&crate::model::Effector, &Option<f64>)| a.map(|a| wrap(abs[e.bone] - a));
            angle_errors.extend(sk.effectors().iter().zip(angles).map(of));
        }
        let angles_met = angle_errors
            .iter()
            .flatten()
            .all(|e| e.abs() <= params.angle_tolerance);
        SolveReport {
            iterations,
            converged: angles_met && errors.iter().flatten().all(|&e| e <= tolerance),
            errors,
            error,
            angle_errors,
            stretch: self.stretched.clone(),
            restarts: self.restarts_used,
        }
    }
}
