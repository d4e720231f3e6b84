//! The gradient solver's edges: the O(n) gradient against the listing's naive form, the target
//! at the base, on the chain's own line, far out of reach, NaN, limits and stiffness.

use ikchain::{
    DVec2, GradientMode, Joint, LimitMode, Limits, Skeleton, SolveParams, Solver, SolverKind,
    reference_skeleton_gradient,
};

fn solver() -> Solver {
    Solver::new(SolverKind::Gradient)
}

/// Solves `frames` times toward `target` (as the window does), returning the last report.
fn follow(
    chain: &mut Skeleton,
    target: DVec2,
    params: &SolveParams,
    frames: usize,
) -> ikchain::SolveReport {
    let mut s = solver();
    let mut r = Default::default();
    for _ in 0..frames {
        r = s.solve(chain, target, params).unwrap();
    }
    r
}

fn bent_chain(n: usize) -> Skeleton {
    let joints = (0..n)
        .map(|i| {
            let mut j = Joint::new(
                20.0 + (i % 7) as f64 * 9.0,
                ((i * 37 % 11) as f64 - 5.0) * 0.11,
            );
            if i % 3 == 1 {
                j.limits = Some(Limits::new(j.angle - 0.2, j.angle + 0.004).unwrap());
            }
            if i % 4 == 2 {
                j.stiffness = 0.5 * i as f64;
            }
            j
        })
        .collect();
    Skeleton::from_joints(DVec2::new(13.0, -7.0), joints).unwrap()
}

#[test]
fn fast_gradient_equals_reference_to_1e_9() {
    for n in [1, 2, 5, 37, 200] {
        let chain = bent_chain(n);
        for target in [
            DVec2::new(150.0, 80.0),
            DVec2::new(-400.0, 30.0),
            DVec2::new(1e5, -3e4),
            chain.base(),
        ] {
            let mut g = solver();
            let targets = [Some(target)];
            g.prepare_gradient(&chain, &targets).unwrap();
            // Move a little so the stiffness term (relative to the start pose) is non-zero too.
            let params = SolveParams::default();
            g.gradient_iterate(&chain, &params);
            let angles = g.prepared_angles().to_vec();
            let start = chain.angles();
            let fast = g.prepared_gradient(&chain, params.probe);
            let slow = reference_skeleton_gradient(&chain, &angles, &start, &targets, params.probe);
            let worst = fast
                .iter()
                .zip(&slow)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(worst <= 1e-9, "n={n} target={target}: max diff {worst:e}");
            if target != chain.base() {
                assert!(
                    fast.iter().any(|g| *g != 0.0),
                    "n={n} {target}: gradient vanished"
                );
            }
        }
    }
}

#[test]
fn reachable_target_converges() {
    let mut c = Skeleton::straight(DVec2::ZERO, 5, 100.0).unwrap();
    let t = DVec2::new(200.0, 150.0);
    let r = follow(&mut c, t, &SolveParams::default(), 3);
    assert!(r.converged, "{r:?}");
    assert!((c.effector() - t).length() <= 0.1);
}

#[test]
fn straight_chain_target_on_its_line_still_moves() {
    // Caliko #25: straight chain, target on the chain's own line inside reach: zero gradient.
    for t in [
        DVec2::new(250.0, 0.0),  // between base and tip
        DVec2::new(-200.0, 0.0), // behind the base
        DVec2::new(0.0, 0.0),    // at the base
        DVec2::new(499.0, 0.0),  // just short of the tip
    ] {
        let mut c = Skeleton::straight(DVec2::ZERO, 5, 100.0).unwrap();
        let r = follow(&mut c, t, &SolveParams::default(), 5);
        assert!(r.converged, "target {t}: {r:?}, pose {:?}", c.angles());
    }
}

#[test]
fn diagonal_straight_chain_on_its_line_still_moves() {
    let a = 0.7f64;
    let joints = std::iter::once(Joint::new(60.0, a))
        .chain((0..6).map(|_| Joint::new(60.0, 0.0)))
        .collect();
    let mut c = Skeleton::from_joints(DVec2::new(10.0, 10.0), joints).unwrap();
    let t = DVec2::new(10.0, 10.0) + 150.0 * DVec2::new(a.cos(), a.sin());
    let r = follow(&mut c, t, &SolveParams::default(), 5);
    assert!(r.converged, "{r:?}");
}

#[test]
fn two_segments_target_at_base_curls() {
    let mut c = Skeleton::straight(DVec2::ZERO, 2, 100.0).unwrap();
    let r = follow(&mut c, DVec2::ZERO, &SolveParams::default(), 5);
    assert!(r.converged, "{r:?}");
}

#[test]
fn single_segment_on_its_line() {
    // One segment pointing away from a target behind the base must turn round.
    let mut c = Skeleton::straight(DVec2::ZERO, 1, 100.0).unwrap();
    let t = DVec2::new(-100.0, 0.0);
    let r = follow(&mut c, t, &SolveParams::default(), 5);
    assert!(r.converged, "{r:?} angle {}", c.angles()[0]);
}

#[test]
fn unreachable_target_ends_straight_pointing_at_it_and_stays_still() {
    let mut c = Skeleton::from_joints(
        DVec2::new(50.0, 60.0),
        vec![
            Joint::new(100.0, 0.4),
            Joint::new(80.0, -0.9),
            Joint::new(60.0, 1.2),
            Joint::new(40.0, 0.3),
        ],
    )
    .unwrap();
    let t = DVec2::new(-900.0, 700.0);
    let r = follow(&mut c, t, &SolveParams::default(), 10);
    let dist = (t - c.base()).length();
    let expected = dist - c.reach();
    assert!(
        (r.error - expected).abs() <= 0.005 * expected,
        "error {} vs distance - reach {expected}",
        r.error
    );
    assert!(!r.converged);
    // Straight: every relative angle after the first near zero; pointing at the target.
    for a in &c.angles()[1..] {
        assert!(a.abs() < 0.01, "not straight: {:?}", c.angles());
    }
    let dir = (t - c.base()).normalize();
    let chain_dir = (c.effector() - c.base()).normalize();
    assert!(dir.dot(chain_dir) > 0.9999, "{dir} vs {chain_dir}");
    // Still: further frames toward the same target change nothing visible.
    let before = c.angles();
    let e0 = c.effector();
    follow(&mut c, t, &SolveParams::default(), 10);
    let moved = (c.effector() - e0).length();
    let turned = before
        .iter()
        .zip(c.angles())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(
        moved < 1e-3 && turned < 1e-4,
        "moved {moved} px, turned {turned} rad"
    );
}

#[test]
fn target_at_infinity_and_nan_are_rejected_not_panics() {
    let mut c = Skeleton::straight(DVec2::ZERO, 3, 10.0).unwrap();
    let before = c.clone();
    let p = SolveParams::default();
    for t in [
        DVec2::new(f64::NAN, 0.0),
        DVec2::new(0.0, f64::INFINITY),
        DVec2::new(f64::NEG_INFINITY, 1.0),
    ] {
        assert!(solver().solve(&mut c, t, &p).is_err(), "{t}");
        assert_eq!(c, before);
    }
}

#[test]
fn target_at_the_coordinate_bound_gives_a_finite_straight_pose_beyond_it_an_error() {
    let mut c = Skeleton::straight(DVec2::ZERO, 4, 10.0).unwrap();
    let t = DVec2::new(-1e12, 1e12);
    let r = follow(&mut c, t, &SolveParams::default(), 3);
    assert!(c.angles().iter().all(|a| a.is_finite()));
    assert!(r.error.is_finite() && r.error > 1e12);
    let dir = c.effector().normalize();
    assert!(dir.dot(DVec2::new(-1.0, 1.0).normalize()) > 0.9999, "{dir}");
    let before = c.clone();
    let e = solver()
        .solve(&mut c, DVec2::new(-1e300, 1e300), &SolveParams::default())
        .unwrap_err();
    assert!(e.to_string().contains("at most 1e12"), "{e}");
    assert_eq!(c, before);
}

#[test]
fn bad_params_are_errors() {
    let mut c = Skeleton::straight(DVec2::ZERO, 3, 10.0).unwrap();
    let t = DVec2::new(5.0, 5.0);
    for p in [
        SolveParams {
            tolerance: -1.0,
            ..Default::default()
        },
        SolveParams {
            tolerance: f64::NAN,
            ..Default::default()
        },
        SolveParams {
            probe: 0.0,
            ..Default::default()
        },
        SolveParams {
            probe: f64::NAN,
            ..Default::default()
        },
    ] {
        assert!(solver().solve(&mut c, t, &p).is_err(), "{p:?}");
    }
}

#[test]
fn hard_limits_hold_and_soft_limits_pass_a_little() {
    let lim = Limits::from_degrees(-20.0, 20.0).unwrap();
    let make = || {
        let joints = (0..4)
            .map(|_| Joint {
                limits: Some(lim),
                ..Joint::new(50.0, 0.0)
            })
            .collect();
        Skeleton::from_joints(DVec2::ZERO, joints).unwrap()
    };
    // Behind the base: needs far more than 4 x 20 degrees of curl.
    let t = DVec2::new(-50.0, 60.0);
    let mut hard = make();
    follow(&mut hard, t, &SolveParams::default(), 20);
    for a in hard.angles() {
        assert!(a >= lim.min && a <= lim.max, "hard limit broken: {a}");
    }
    assert!(
        hard.angles()
            .iter()
            .any(|a| (a - lim.max).abs() < 1e-12 || (a - lim.min).abs() < 1e-12)
    );
    let mut soft = make();
    let sp = SolveParams {
        limits: LimitMode::Soft,
        ..Default::default()
    };
    follow(&mut soft, t, &sp, 20);
    let worst = soft
        .angles()
        .iter()
        .map(|a| lim.excess(*a))
        .fold(0.0, f64::max);
    assert!(
        worst > 1e-4,
        "soft limits should give a little: {:?}",
        soft.angles()
    );
    assert!(worst < 0.2, "but only a little: {worst} rad");
}

#[test]
fn stiff_joint_moves_measurably_less() {
    let t = DVec2::new(150.0, 250.0);
    let k = 1;
    for mode in [GradientMode::Default, GradientMode::Classic] {
        let params = SolveParams {
            mode,
            max_iterations: 2000,
            tolerance: 0.5,
            ..Default::default()
        };
        let mut free = Skeleton::straight(DVec2::ZERO, 5, 100.0).unwrap();
        let r_free = follow(&mut free, t, &params, 1);
        let mut stiff = Skeleton::straight(DVec2::ZERO, 5, 100.0).unwrap();
        let j = Joint {
            stiffness: 20.0,
            ..stiff.joints()[k]
        };
        stiff.set_joint(k, j).unwrap();
        let r_stiff = follow(&mut stiff, t, &params, 1);
        let moved_free = free.angles()[k].abs();
        let moved_stiff = stiff.angles()[k].abs();
        assert!(
            moved_stiff < 0.5 * moved_free,
            "{mode:?}: stiff joint moved {moved_stiff} rad vs {moved_free} free ({r_free:?} / {r_stiff:?})"
        );
        // The others make up for it: the target is still reached.
        assert!(r_stiff.error <= 2.0, "{mode:?}: {r_stiff:?}");
    }
}

#[test]
fn classic_mode_is_stable_and_gets_close() {
    let params = SolveParams {
        mode: GradientMode::Classic,
        max_iterations: 5000,
        tolerance: 1.0,
        ..Default::default()
    };
    let mut c = Skeleton::straight(DVec2::ZERO, 5, 100.0).unwrap();
    let t = DVec2::new(120.0, 260.0);
    let r = follow(&mut c, t, &params, 1);
    assert!(c.angles().iter().all(|a| a.is_finite()));
    assert!(r.error < 10.0, "{r:?}");
}

#[test]
fn start_pose_outside_limits_gives_best_effort_not_error() {
    // IKPy #132: a pose outside its limits is projected, then solved.
    let j = Joint {
        limits: Some(Limits::from_degrees(-10.0, 10.0).unwrap()),
        ..Joint::new(100.0, 1.5)
    };
    let mut c = Skeleton::from_joints(DVec2::ZERO, vec![j, Joint::new(100.0, 0.0)]).unwrap();
    let r = follow(&mut c, DVec2::new(100.0, 100.0), &SolveParams::default(), 5);
    assert!(r.error.is_finite());
    assert!(c.angles()[0].abs() <= 10f64.to_radians() + 1e-12);
}

#[test]
fn already_at_target_takes_no_iteration() {
    let mut c = Skeleton::straight(DVec2::ZERO, 3, 10.0).unwrap();
    let r = solver()
        .solve(&mut c, DVec2::new(30.0, 0.0), &SolveParams::default())
        .unwrap();
    assert_eq!(r.iterations, 0);
    assert!(r.converged);
}

#[test]
fn classic_mode_with_a_large_stiffness_times_probe_does_not_diverge() {
    // Found by fuzzing: the listing's plain step on a stiffness penalty overshoots by a
    // factor of about 4 * stiffness * probe; at 15 and 7.3 degrees it grew to 1e15 rad.
    let joints = (0..4)
        .map(|i| Joint {
            stiffness: 15.0,
            ..Joint::new(230.0, 2.0 - 0.1 * i as f64)
        })
        .collect();
    let mut c = Skeleton::from_joints(DVec2::ZERO, joints).unwrap();
    let p = SolveParams {
        mode: GradientMode::Classic,
        probe: 7.3f64.to_radians(),
        max_iterations: 400,
        ..Default::default()
    };
    let start = c.angles();
    let r = follow(&mut c, DVec2::new(-2100.0, -400.0), &p, 3);
    assert!(r.error.is_finite());
    for (a, a0) in c.angles().iter().zip(&start) {
        assert!(a.abs() <= std::f64::consts::PI, "{a}");
        // Stiff joints stay near where they were (within a few steps' worth).
        assert!((a - a0).abs() < 3.0, "{a} from {a0}");
    }
}

#[test]
fn gradient_hooks_do_not_panic_before_prepare_or_on_another_chain() {
    let mut g = solver();
    let c = Skeleton::straight(DVec2::ZERO, 3, 10.0).unwrap();
    let params = SolveParams::default();
    // Unprepared: nothing to iterate, a zero gradient of the chain's length.
    assert!(!g.gradient_iterate(&c, &params));
    assert_eq!(g.prepared_gradient(&c, 0.01), vec![0.0; 3]);
    g.prepare_gradient(&c, &[Some(DVec2::new(5.0, 20.0))])
        .unwrap();
    assert!(g.gradient_iterate(&c, &params));
    // Prepared for 3 joints, then given 5: refused, no index out of range.
    let longer = Skeleton::straight(DVec2::ZERO, 5, 10.0).unwrap();
    assert_eq!(g.prepared_gradient(&longer, 0.01), vec![0.0; 5]);
    assert!(!g.gradient_iterate(&longer, &params));
}
