//! Property tests of the gradient solver over random chains, limits, stiffness and targets.

use ikchain::{DVec2, GradientMode, Joint, LimitMode, Skeleton, SolveParams, Solver, SolverKind};
use proptest::prelude::*;

use crate::util::{cases, chain};

fn target() -> impl Strategy<Value = DVec2> {
    (-3000.0f64..3000.0, -3000.0f64..3000.0).prop_map(|(x, y)| DVec2::new(x, y))
}

fn mode() -> impl Strategy<Value = GradientMode> {
    prop_oneof![Just(GradientMode::Default), Just(GradientMode::Classic)]
}

fn within_limits(chain: &Skeleton, angles: &[f64]) -> bool {
    chain
        .joints()
        .iter()
        .zip(angles)
        .all(|(j, &a)| j.limits.is_none_or(|l| a >= l.min && a <= l.max))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(300)))]

    #[test]
    fn never_nan_and_hard_limits_hold_every_iteration(
        c in chain(), t in target(), m in mode(), probe_deg in 0.01f64..5.0,
    ) {
        let params = SolveParams { mode: m, probe: probe_deg.to_radians(), ..Default::default() };
        let mut g = Solver::new(SolverKind::Gradient);
        g.prepare_gradient(&c, &[Some(t)]).unwrap();
        for _ in 0..100 {
            let moved = g.gradient_iterate(&c, &params);
            let angles = g.prepared_angles();
            prop_assert!(angles.iter().all(|a| a.is_finite()), "{:?}", angles);
            prop_assert!(g.prepared_objective().is_finite());
            prop_assert!(within_limits(&c, angles), "limits broken: {:?}", angles);
            if !moved { break; }
        }
        // And through the public entry point, several frames.
        let mut c2 = c.clone();
        let mut s = Solver::new(SolverKind::Gradient);
        for _ in 0..3 {
            let r = s.solve(&mut c2, t, &params).unwrap();
            prop_assert!(r.error.is_finite());
            prop_assert!(c2.effector().is_finite());
            prop_assert!(within_limits(&c2, &c2.angles()));
        }
    }

    #[test]
    fn soft_limits_never_nan(c in chain(), t in target(), m in mode()) {
        let params = SolveParams { mode: m, limits: LimitMode::Soft, ..Default::default() };
        let mut c = c;
        let mut s = Solver::new(SolverKind::Gradient);
        for _ in 0..3 {
            let r = s.solve(&mut c, t, &params).unwrap();
            prop_assert!(r.error.is_finite());
            prop_assert!(c.angles().iter().all(|a| a.is_finite()));
        }
    }

    #[test]
    fn default_mode_err_never_grows_within_a_solve(c in chain(), t in target(), soft in any::<bool>()) {
        let params = SolveParams {
            limits: if soft { LimitMode::Soft } else { LimitMode::Hard },
            ..Default::default()
        };
        let mut g = Solver::new(SolverKind::Gradient);
        g.prepare_gradient(&c, &[Some(t)]).unwrap();
        let mut last = g.prepared_objective();
        for _ in 0..200 {
            if !g.gradient_iterate(&c, &params) { break; }
            let now = g.prepared_objective();
            prop_assert!(now <= last, "err grew from {last} to {now}");
            last = now;
        }
    }

    #[test]
    fn reachable_targets_converge_within_a_few_solves(
        lengths in prop::collection::vec(5.0f64..150.0, 2..15),
        angles in prop::collection::vec(-1.5f64..1.5, 15),
        dir in 0.0f64..std::f64::consts::TAU,
        frac in 0.1f64..0.9,
    ) {
        let joints: Vec<Joint> = lengths.iter().zip(&angles).map(|(&l, &a)| Joint::new(l, a)).collect();
        let mut c = Skeleton::from_joints(DVec2::new(40.0, -20.0), joints).unwrap();
        let reach = c.reach();
        let longest = lengths.iter().cloned().fold(0.0, f64::max);
        // The reachable annulus: from max(0, 2 * longest - reach) to reach. Well inside it.
        let inner = (2.0 * longest - reach).max(0.0);
        let d = inner + (0.1 + 0.8 * frac) * (reach - inner);
        let t = c.base() + d * DVec2::new(dir.cos(), dir.sin());
        let params = SolveParams::default();
        let mut s = Solver::new(SolverKind::Gradient);
        let mut report = None;
        for _ in 0..5 {
            let r = s.solve(&mut c, t, &params).unwrap();
            if r.converged { report = Some(r); break; }
        }
        prop_assert!(report.is_some(), "no convergence in 5 solves: target {t}, reach {reach}, pose {:?}", c.angles());
    }

    #[test]
    fn lengths_are_exact_after_solving(c in chain(), t in target()) {
        // Angles are the only state a solve changes; lengths and base stay bit for bit.
        let mut c2 = c.clone();
        Solver::new(SolverKind::Gradient).solve(&mut c2, t, &SolveParams::default()).unwrap();
        prop_assert_eq!(c2.base(), c.base());
        for (a, b) in c.joints().iter().zip(c2.joints()) {
            prop_assert_eq!(a.length, b.length);
            prop_assert_eq!(a.limits, b.limits);
            prop_assert_eq!(a.stiffness, b.stiffness);
        }
    }
}
