//! Every solver passes the same properties as the gradient solver: no NaN, hard limits never
//! exceeded, lengths exact, reachable targets reached, unreachable targets end straight and
//! still, the straight-chain singular case escaped, and a stiff joint moves less.

use std::f64::consts::{PI, TAU};

use ikchain::{DVec2, Joint, Skeleton, SolveParams, Solver, SolverKind};
use proptest::prelude::*;

use crate::util::{cases, chain};

fn kind() -> impl Strategy<Value = SolverKind> {
    prop::sample::select(SolverKind::ALL.to_vec())
}

/// The iterations a solve of `k` gets where the others get `n`: the Jacobian transpose, a
/// steepest descent, creeps where the error is nearly along the chain (a far target beyond
/// short bones at the base, or a pose straightening toward an unreachable one) and needs
/// some ten thousand iterations where the others need tens (the FABRIK paper's Table 1 has it
/// at 1311 on average), so it gets four times the budget.
fn budget(k: SolverKind, n: usize) -> usize {
    if k == SolverKind::JacobianTranspose {
        4 * n
    } else {
        n
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(400)))]

    #[test]
    fn finite_within_limits_lengths_exact(c in chain(), k in kind(), tx in -3000.0f64..3000.0, ty in -3000.0f64..3000.0) {
        let t = DVec2::new(tx, ty);
        let mut s = Solver::new(k);
        let mut c2 = c.clone();
        for _ in 0..3 {
            let r = s.solve(&mut c2, t, &SolveParams::default()).unwrap();
            prop_assert!(r.error.is_finite());
            for (j, j0) in c2.joints().iter().zip(c.joints()) {
                prop_assert!(j.angle.is_finite());
                prop_assert_eq!(j.length, j0.length);
                prop_assert_eq!(j.limits, j0.limits);
                match j.limits {
                    Some(l) => prop_assert!(j.angle >= l.min && j.angle <= l.max, "{:?}: {} outside {:?}", k, j.angle, l),
                    None => prop_assert!(j.angle > -PI && j.angle <= PI, "{:?}: {} beyond one turn", k, j.angle),
                }
            }
            prop_assert_eq!(c2.base(), c.base());
            prop_assert!((r.error - (c2.effector() - t).length()).abs() < 1e-6);
        }
    }

    #[test]
    fn reachable_targets_are_reached(
        lengths in prop::collection::vec(5.0f64..150.0, 2..12),
        dir in 0.0f64..std::f64::consts::TAU,
        frac in 0.1f64..0.9,
        k in kind(),
    ) {
        let joints: Vec<Joint> = lengths.iter().map(|&l| Joint::new(l, 0.3)).collect();
        let mut c = Skeleton::from_joints(DVec2::ZERO, joints).unwrap();
        let reach = c.reach();
        let longest = lengths.iter().cloned().fold(0.0, f64::max);
        let inner = (2.0 * longest - reach).max(0.0);
        let t = (inner + (0.1 + 0.8 * frac) * (reach - inner)) * DVec2::new(dir.cos(), dir.sin());
        let p = SolveParams { max_iterations: budget(k, 2000), ..Default::default() };
        let mut s = Solver::new(k);
        let mut ok = false;
        for _ in 0..5 {
            if s.solve(&mut c, t, &p).unwrap().converged { ok = true; break; }
        }
        prop_assert!(ok, "{:?} did not reach {} (reach {})", k, t, reach);
    }

    #[test]
    fn unreachable_targets_end_straight_and_still(
        lengths in prop::collection::vec(5.0f64..150.0, 1..10),
        angles in prop::collection::vec(-1.0f64..1.0, 10),
        dir in 0.0f64..std::f64::consts::TAU,
        beyond in 1.1f64..3.0,
        k in kind(),
    ) {
        let joints: Vec<Joint> = lengths.iter().zip(&angles).map(|(&l, &a)| Joint::new(l, a)).collect();
        let mut c = Skeleton::from_joints(DVec2::new(10.0, 20.0), joints).unwrap();
        let reach = c.reach();
        let t = c.base() + beyond * reach * DVec2::new(dir.cos(), dir.sin());
        let p = SolveParams { max_iterations: budget(k, 5000), ..Default::default() };
        let mut s = Solver::new(k);
        let mut r = Default::default();
        for _ in 0..5 {
            r = s.solve(&mut c, t, &p).unwrap();
        }
        let expected = (t - c.base()).length() - reach;
        prop_assert!((r.error - expected).abs() <= 0.005 * expected, "{:?}: error {} vs {}", k, r.error, expected);
        let before = c.effector();
        s.solve(&mut c, t, &p).unwrap();
        prop_assert!((c.effector() - before).length() < 1e-3, "{:?} moved", k);
    }
}

#[test]
fn every_solver_escapes_the_straight_singular_case() {
    for &k in SolverKind::ALL {
        for t in [
            DVec2::new(250.0, 0.0),
            DVec2::new(-200.0, 0.0),
            DVec2::ZERO,
            DVec2::new(450.0, 0.0),
        ] {
            let mut c = Skeleton::straight(DVec2::ZERO, 5, 100.0).unwrap();
            let mut s = Solver::new(k);
            let mut r = Default::default();
            for _ in 0..5 {
                r = s
                    .solve(
                        &mut c,
                        t,
                        &SolveParams {
                            max_iterations: 2000,
                            ..Default::default()
                        },
                    )
                    .unwrap();
            }
            assert!(r.converged, "{k:?} stuck on {t}: {r:?}");
        }
    }
}

#[test]
fn every_solver_moves_a_stiff_joint_less() {
    let t = DVec2::new(150.0, 250.0);
    for &k in SolverKind::ALL {
        let p = SolveParams {
            max_iterations: 2000,
            tolerance: 0.5,
            ..Default::default()
        };
        let mut free = Skeleton::straight(DVec2::ZERO, 5, 100.0).unwrap();
        Solver::new(k).solve(&mut free, t, &p).unwrap();
        let mut stiff = Skeleton::straight(DVec2::ZERO, 5, 100.0).unwrap();
        let j = Joint {
            stiffness: 20.0,
            ..stiff.joints()[1]
        };
        stiff.set_joint(1, j).unwrap();
        Solver::new(k).solve(&mut stiff, t, &p).unwrap();
        let (a, b) = (free.angles()[1].abs(), stiff.angles()[1].abs());
        assert!(b < 0.5 * a, "{k:?}: stiff joint turned {b} rad vs {a} free");
    }
}

#[test]
fn every_solver_starts_from_the_current_pose() {
    // Already on the target: no iteration, nothing moves.
    for &k in SolverKind::ALL {
        let mut c = Skeleton::from_joints(
            DVec2::ZERO,
            vec![Joint::new(100.0, 0.4), Joint::new(80.0, -0.7)],
        )
        .unwrap();
        let before = c.clone();
        let r = Solver::new(k)
            .solve(&mut c, before.effector(), &SolveParams::default())
            .unwrap();
        assert_eq!(r.iterations, 0, "{k:?}");
        assert_eq!(c, before, "{k:?}");
    }
}

#[test]
fn angles_stay_within_one_turn_after_the_target_circles_the_base_50_times() {
    for &k in SolverKind::ALL {
        let mut c = Skeleton::straight(DVec2::new(400.0, 300.0), 5, 60.0).unwrap();
        let mut s = Solver::new(k);
        let p = SolveParams::default();
        // 50 turns, 120 frames each, at 0.7 of the reach: the base joint turns 50 times.
        for f in 0..50 * 120 {
            let a = f as f64 / 120.0 * TAU;
            let t = c.base() + 210.0 * DVec2::new(a.cos(), a.sin());
            s.solve(&mut c, t, &p).unwrap();
            for (i, j) in c.joints().iter().enumerate() {
                assert!(
                    j.angle > -PI && j.angle <= PI,
                    "{k:?} frame {f}: angle_{i} = {} degrees",
                    j.angle.to_degrees()
                );
            }
        }
        let t = c.base() + DVec2::new(210.0, 0.0);
        assert!(s.solve(&mut c, t, &p).unwrap().converged);
    }
}

#[test]
fn start_angles_are_reduced_into_one_turn_keeping_the_pose() {
    let raw = [7.0 * TAU + 0.25, -3.0 * TAU - 0.5, PI, -PI];
    let joints: Vec<Joint> = raw.iter().map(|&a| Joint::new(10.0, a)).collect();
    let c = Skeleton::from_joints(DVec2::ZERO, joints).unwrap();
    let expect = [0.25, -0.5, PI, PI];
    for (j, e) in c.joints().iter().zip(expect) {
        assert!((j.angle - e).abs() < 1e-12, "{} != {e}", j.angle);
    }
    let unreduced = ikchain::effector_of(DVec2::ZERO, [10.0; 4], &raw);
    assert!((c.effector() - unreduced).length() < 1e-9);
    // Beyond 1e9 degrees a radian angle cannot be reduced meaningfully: an error.
    assert!(Skeleton::from_joints(DVec2::ZERO, vec![Joint::new(1.0, 1e300)]).is_err());
}
