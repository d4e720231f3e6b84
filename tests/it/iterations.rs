//! The iteration trace (`ikchain::iterations`): the recorded steps replay to the solve's poses
//! bit for bit, one record per iteration, the gradient's probe values are `err` at the probe
//! poses, and recording changes no solve.

use ikchain::iterations::{Detail, Iteration};
use ikchain::{
    DVec2, GradientMode, Joint, LimitMode, Skeleton, SolveParams, Solver, SolverKind, objective_of,
};
use proptest::prelude::*;

use crate::util::{cases, chain};

fn kind() -> impl Strategy<Value = SolverKind> {
    prop::sample::select(SolverKind::ALL.to_vec())
}

/// Parameters with restarts in a third of the cases (each restart a recorded jump).
fn params() -> impl Strategy<Value = SolveParams> {
    (any::<bool>(), any::<bool>(), 1usize..300, 0usize..9).prop_map(|(classic, soft, max, r)| {
        SolveParams {
            restarts: if r < 3 { r + 1 } else { 0 },
            mode: if classic {
                GradientMode::Classic
            } else {
                GradientMode::Default
            },
            limits: if soft {
                LimitMode::Soft
            } else {
                LimitMode::Hard
            },
            max_iterations: max,
            ..SolveParams::default()
        }
    })
}

/// The chain's own reduction of an unlimited joint's angle into (-pi, pi].
fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let w = a.rem_euclid(t);
    if w > std::f64::consts::PI { w - t } else { w }
}

/// Replays `iterations` from `start`: every recorded pose must come out bit for bit; returns
/// the last.
fn replay(joints: &[Joint], hard: bool, start: &[f64], iterations: &[Iteration]) -> Vec<f64> {
    let mut a = start.to_vec();
    for (k, it) in iterations.iter().enumerate() {
        it.replay(joints, hard, &mut a);
        let same = a == it.angles;
        assert!(
            same,
            "iteration {}: replayed {:?}, recorded {:?}",
            k + 1,
            a,
            it.angles
        );
    }
    a
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Equal as numbers, element by element (0.0 == -0.0, and nothing else is forgiven).
fn same(a: &[f64], b: &[f64]) -> bool {
    a == b
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(600)))]

    /// For each solver: applying the recorded steps in order reproduces the final pose exactly,
    /// there is one record per iteration, and the same solve without recording ends in the same
    /// pose.
    #[test]
    fn recorded_steps_replay_to_the_final_pose(
        c in chain(), k in kind(), p in params(),
        targets in prop::collection::vec((-900.0f64..900.0, -900.0f64..900.0), 1..4),
    ) {
        let mut recorded = Solver::new(k);
        recorded.set_recording(true);
        let mut plain = Solver::new(k);
        let (mut c1, mut c2) = (c.clone(), c.clone());
        for (tx, ty) in targets {
            let t = DVec2::new(tx, ty);
            let start = c1.angles();
            let r = recorded.solve(&mut c1, t, &p).unwrap();
            let r2 = plain.solve(&mut c2, t, &p).unwrap();
            prop_assert_eq!(bits(&c1.angles()), bits(&c2.angles()), "recording changed the solve");
            prop_assert_eq!(&r, &r2);
            let its = recorded.iterations();
            prop_assert_eq!(its.len(), r.iterations);
            let hard = !(k == SolverKind::Gradient && p.limits == LimitMode::Soft);
            // The last record is the result itself (no solve: the pose stays).
            let end = replay(c1.joints(), hard, &start, its);
            prop_assert!(same(&end, &c1.angles()), "replayed {:?}, solved {:?}", end, c1.angles());
            for it in its {
                prop_assert!(it.err.is_finite() && it.error_px.is_finite());
                prop_assert_eq!(it.angles.len(), c1.len());
                prop_assert_eq!(it.step.len(), c1.len());
            }
            if let Some(last) = its.last() {
                prop_assert!(same(&last.angles, &c1.angles()),
                    "last record {:?}, result {:?}", last.angles, c1.angles());
                // A fold undone at the end is amended into the last record; otherwise its
                // distance is the solve's.
                prop_assert!((last.error_px - r.error).abs() <= 1e-6 * (1.0 + r.error),
                    "last record {} px, solve {} px", last.error_px, r.error);
            }
        }
    }

    /// The gradient's recorded probe values are `err` at the probe poses, and its gradient is
    /// their difference.
    #[test]
    fn gradient_probes_are_err_at_the_probe_poses(
        c in chain(), tx in -900.0f64..900.0, ty in -900.0f64..900.0,
    ) {
        let t = DVec2::new(tx, ty);
        let p = SolveParams::default();
        let mut s = Solver::new(SolverKind::Gradient);
        s.set_recording(true);
        let mut c1 = c.clone();
        let mut before = c1.angles();
        let start = before.clone();
        s.solve(&mut c1, t, &p).unwrap();
        let records = s.iterations().len();
        for (k, it) in s.iterations().iter().enumerate() {
            let Detail::Gradient(g) = &it.detail else {
                panic!("a gradient solve recorded {:?}", it.detail);
            };
            prop_assert_eq!(g.probes.len(), c.len());
            for (i, (pr, gi)) in g.probes.iter().zip(&g.gradient).enumerate() {
                let mut a = before.clone();
                a[i] += g.probe;
                let plus = objective_of(&c, &a, &start, t);
                a[i] = before[i] - g.probe;
                let minus = objective_of(&c, &a, &start, t);
                prop_assert!((pr[0] - plus).abs() <= 1e-9 * (1.0 + plus), "joint {}: {} vs {}", i, pr[0], plus);
                prop_assert!((pr[1] - minus).abs() <= 1e-9 * (1.0 + minus), "joint {}: {} vs {}", i, pr[1], minus);
                prop_assert!((gi - (pr[0] - pr[1])).abs() <= 1e-9 * (1.0 + gi.abs()));
            }
            // `err` is of the pose as the solve reached it: the last record's pose is the
            // result's, which keeps an unlimited angle within one turn, so it is taken back to
            // the turn the solve ended in (next to the pose before it) for the stiffness term.
            // Every other record holds the solver's own angles (a straightening may turn a
            // joint by more than half a turn in one iteration).
            let last = k + 1 == records;
            let reached: Vec<f64> = it.angles.iter().zip(&before).zip(c.joints())
                .map(|((&a, &b), j)| if j.limits.is_some() || !last { a } else {
                    a + ((b - a) / std::f64::consts::TAU).round() * std::f64::consts::TAU
                })
                .collect();
            let e = objective_of(&c, &reached, &start, t);
            prop_assert!((it.err - e).abs() <= 1e-9 * (1.0 + e));
            before = it.angles.clone();
        }
    }
}

/// The `limits` example's kind of chain: the trace shows each solver's own detail, and a
/// solve that ends at once records nothing.
#[test]
fn each_solver_records_its_own_detail() {
    let joints = vec![
        Joint::new(100.0, 0.3),
        Joint::new(80.0, 0.3),
        Joint::new(60.0, 0.3),
    ];
    let c = Skeleton::from_joints(DVec2::ZERO, joints).unwrap();
    for &k in SolverKind::ALL {
        let mut s = Solver::new(k);
        s.set_recording(true);
        let mut c1 = c.clone();
        let r = s
            .solve(&mut c1, DVec2::new(50.0, 150.0), &SolveParams::default())
            .unwrap();
        assert!(r.iterations > 0);
        let first = &s.iterations()[0];
        match (&first.detail, k) {
            (Detail::Gradient(g), SolverKind::Gradient) => {
                assert_eq!(g.gradient.len(), 3);
                assert!(g.step_scale.is_some());
            }
            (Detail::Ccd(d), SolverKind::Ccd) => {
                let joints: Vec<usize> = d.turns.iter().map(|t| t.joint).collect();
                assert_eq!(joints, [2, 1, 0], "a sweep goes from the tip");
                assert_eq!(d.turns[0].effector, c.effector());
            }
            (Detail::Fabrik(f), SolverKind::Fabrik) => {
                // Per bone: the forward pass's tips, the last on the target.
                assert_eq!(f.forward.len(), 3);
                assert_eq!(f.starts.len(), 3);
                assert_eq!(f.backward.len(), 3);
                assert_eq!(f.forward[2], DVec2::new(50.0, 150.0), "on the target");
                for k in 0..2 {
                    assert_eq!(f.forward[k], f.starts[k + 1], "a chain's tips are starts");
                }
                // As the chain's joints, from the base end.
                let (fwd, bwd) = f.joints_of_chain(c.base());
                assert_eq!(fwd.len(), 4);
                assert_eq!(
                    fwd[3],
                    DVec2::new(50.0, 150.0),
                    "the forward pass starts on the target"
                );
                assert_eq!(bwd[0], DVec2::ZERO, "the backward pass starts at the base");
            }
            (Detail::Dls(d), SolverKind::Dls) => {
                assert_eq!(d.columns.len(), 1);
                assert_eq!(d.columns[0].1.len(), 3);
                assert!(d.damping > 0.0);
            }
            (Detail::JacobianTranspose(t), SolverKind::JacobianTranspose) => {
                assert_eq!(t.step.len(), 3);
                assert!(t.alpha > 0.0, "alpha {}", t.alpha);
                // The first iteration's step is the recorded step (taken in full or scaled).
                for (a, b) in t.step.iter().zip(&first.step) {
                    assert!((a * t.scale - b).abs() < 1e-9, "{a} x {} vs {b}", t.scale);
                }
            }
            (Detail::PseudoInverse(d), SolverKind::PseudoInverse)
            | (Detail::Sdls(d), SolverKind::Sdls) => {
                // A 2 x 3 Jacobian: two singular triples, descending, unit directions.
                assert_eq!(d.singular.len(), 2);
                assert!(d.singular[0].value >= d.singular[1].value);
                for sv in &d.singular {
                    let l = sv.directions[0].1.length();
                    assert!((l - 1.0).abs() < 1e-9, "direction length {l}");
                    assert_eq!(sv.clamp.is_some(), k == SolverKind::Sdls);
                }
            }
            (Detail::Genetic(g), SolverKind::Genetic) => {
                assert_eq!(g.population.len(), SolveParams::default().population);
                assert!(g.errs.windows(2).all(|w| w[0] <= w[1]), "best first");
                assert_eq!(g.population[0], first.angles, "the best is the pose");
                assert!(g.sigma > 0.0);
            }
            (d, k) => panic!("{k:?} recorded {d:?}"),
        }
        // Already there: nothing to record.
        let e = c1.effector();
        let r = s.solve(&mut c1, e, &SolveParams::default()).unwrap();
        assert_eq!(r.iterations, 0);
        assert!(s.iterations().is_empty());
    }
    // Off by default.
    let mut s = Solver::new(SolverKind::Gradient);
    let mut c1 = c.clone();
    s.solve(&mut c1, DVec2::new(50.0, 150.0), &SolveParams::default())
        .unwrap();
    assert!(s.iterations().is_empty());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(150)))]

    /// The same for skeletons, in every solver: the recorded steps (canonical order) replay to
    /// every recorded pose and the final one, and recording changes nothing.
    #[test]
    fn skeleton_steps_replay_to_the_final_pose(
        t in crate::skeleton::tree(), far in 0.0f64..2.0, soft in any::<bool>(),
    ) {
        let sk0 = crate::skeleton::build(&t);
        let base = sk0.base();
        let targets: Vec<Option<DVec2>> = crate::skeleton::reachable_targets(&sk0, &t.offsets)
            .iter()
            .enumerate()
            .map(|(i, x)| if i % 3 == 2 { None } else { x.map(|p| base + (p - base) * (1.0 + far)) })
            .collect();
        let p = SolveParams {
            limits: if soft { LimitMode::Soft } else { LimitMode::Hard },
            ..SolveParams::default()
        };
        for &kind in SolverKind::ALL {
            let (mut sk, mut plain_sk) = (sk0.clone(), sk0.clone());
            let mut s = Solver::new(kind);
            s.set_recording(true);
            let mut plain = Solver::new(kind);
            for _ in 0..2 {
                let start = sk.angles();
                let r = s.solve_all(&mut sk, &targets, &p).unwrap();
                let r2 = plain.solve_all(&mut plain_sk, &targets, &p).unwrap();
                prop_assert_eq!(&r, &r2);
                prop_assert_eq!(bits(&sk.angles()), bits(&plain_sk.angles()), "{:?}: recording changed the solve", kind);
                prop_assert_eq!(s.iterations().len(), r.iterations, "{:?}", kind);
                let hard = !(kind == SolverKind::Gradient && soft);
                let end = replay(sk.joints(), hard, &start, s.iterations());
                if !s.iterations().is_empty() {
                    // The last record is the result itself.
                    prop_assert!(same(&end, &sk.angles()), "{:?}: replayed {:?}, solved {:?}", kind, end, sk.angles());
                }
            }
        }
    }
}

/// A Y's two effectors pull on the shared trunk: the gradient's per-effector shares at the
/// trunk's joint sum to its gradient, CCD lists both effectors' asks, FABRIK a sub-base with
/// both proposals, DLS one column set per effector.
#[test]
fn a_skeleton_records_per_effector_contributions() {
    let bones = crate::skeleton::y_bones();
    let sk0 = Skeleton::new(DVec2::new(400.0, 500.0), bones, None).unwrap();
    let n_eff = sk0.effectors().len();
    assert_eq!(n_eff, 2);
    let targets: Vec<Option<DVec2>> = sk0
        .effector_positions()
        .iter()
        .zip([DVec2::new(-60.0, 30.0), DVec2::new(50.0, 40.0)])
        .map(|(&p, d)| Some(p + d))
        .collect();
    for &kind in SolverKind::ALL {
        let mut sk = sk0.clone();
        let mut s = Solver::new(kind);
        s.set_recording(true);
        s.solve_all(&mut sk, &targets, &SolveParams::default())
            .unwrap();
        let first = &s.iterations()[0];
        match &first.detail {
            Detail::Gradient(g) => {
                assert_eq!(g.contributions.len(), 2);
                let shares: f64 = g.contributions.iter().map(|(_, c)| c[0]).sum();
                // Joint 0 (the trunk) has no penalty here: the shares are all of it.
                assert!(
                    (shares - g.gradient[0]).abs() < 1e-12,
                    "{shares} vs {}",
                    g.gradient[0]
                );
                assert!(g.contributions.iter().all(|(_, c)| c[0] != 0.0));
            }
            Detail::Ccd(c) => {
                let trunk = c.turns.iter().position(|t| t.joint == 0).unwrap();
                let asks: Vec<usize> = c.contributions[trunk].iter().map(|a| a.0).collect();
                assert_eq!(asks, [0, 1]);
            }
            Detail::Fabrik(f) => {
                assert_eq!(f.sub_bases.len(), 1, "{:?}", f.sub_bases);
                assert_eq!(f.sub_bases[0].bone, 0);
                assert_eq!(f.sub_bases[0].proposals.len(), 2);
            }
            Detail::Dls(d) => {
                let effs: Vec<usize> = d.columns.iter().map(|c| c.0).collect();
                assert_eq!(effs, [0, 1]);
                // The trunk moves both effectors; each arm only its own.
                assert!(d.columns.iter().all(|(_, c)| c[0] != DVec2::ZERO));
            }
            Detail::JacobianTranspose(t) => {
                assert_eq!(t.step.len(), sk.len());
                assert!(t.step[0] != 0.0, "the trunk turns for both arms");
            }
            Detail::PseudoInverse(d) | Detail::Sdls(d) => {
                // Each singular direction is spread over both effectors, unit over all.
                for sv in &d.singular {
                    let effs: Vec<usize> = sv.directions.iter().map(|x| x.0).collect();
                    assert_eq!(effs, [0, 1]);
                    let l2: f64 = sv.directions.iter().map(|x| x.1.length_squared()).sum();
                    assert!((l2 - 1.0).abs() < 1e-9 || sv.value == 0.0, "{l2}");
                }
            }
            Detail::Genetic(g) => {
                assert!(g.population.iter().all(|p| p.len() == sk.len()));
            }
            Detail::Slide(_) => panic!("{kind:?}: no bone slides, so no lengths' step"),
            Detail::Restart(_) => panic!("{kind:?}: restarts are off by default"),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(300)))]

    /// The landscape's best sample, refined by a local search, is no worse than the solver's
    /// end point (which lies on the slice), and every sample is `err` at its angles.
    #[test]
    fn the_landscape_minimum_is_no_worse_than_the_solve(
        c in chain(), k in kind(), tx in -900.0f64..900.0, ty in -900.0f64..900.0,
        pick in 0.0f64..1.0,
    ) {
        prop_assume!(c.len() >= 2);
        let t = DVec2::new(tx, ty);
        let mut c1 = c.clone();
        let start = c1.angles();
        Solver::new(k).solve(&mut c1, t, &SolveParams::default()).unwrap();
        let end = c1.angles();
        let end_err = objective_of(&c1, &end, &start, t);
        let i = ((pick * (c.len() - 1) as f64) as usize).min(c.len() - 2);
        let l = ikchain::error_landscape(&c1, &start, &[Some(t)], (i, i + 1), 128).unwrap();
        prop_assert_eq!(l.values.len(), 128 * 128);
        let step = std::f64::consts::TAU / 128.0;
        // Each basin's lowest sample and the 32 lowest samples, refined; the best of them.
        let minima = l.local_minima();
        prop_assert!(!minima.is_empty());
        prop_assert_eq!(minima[0].2, l.best.2);
        let refined = minima
            .iter()
            .chain(&l.lowest_samples(32))
            .map(|m| ikchain::local_minimum(&c1, &start, &[Some(t)], (i, i + 1), (m.0, m.1), step).unwrap().2)
            .fold(f64::INFINITY, f64::min);
        prop_assert!(refined <= end_err + 1e-12, "refined {} > end {} ({:?})", refined, end_err, k);
        prop_assert!(l.min <= l.max && l.best.2.is_finite());
        // Samples are err at their angles.
        for (row, col) in [(0usize, 0usize), (13, 50), (127, 127), (31, 100)] {
            let mut a = end.clone();
            (a[i], a[i + 1]) = l.angles_at(col, row);
            let e = objective_of(&c1, &a, &start, t);
            let v = l.values[row * 128 + col];
            prop_assert!((v - e).abs() <= 1e-9 * (1.0 + e), "sample {} vs err {}", v, e);
        }
    }
}

/// The `landscape-limits` kind of chain: two joints, the elbow limited so that the target
/// behind the base lies beyond a forbidden band; the landscape marks the band and its minimum
/// is where the solver is stuck only if nothing better is allowed.
#[test]
fn a_limited_two_joint_landscape_hatches_the_forbidden_band() {
    let mut j1 = Joint::new(120.0, 0.2);
    j1.limits = Some(ikchain::Limits::from_degrees(-30.0, 120.0).unwrap());
    let mut j2 = Joint::new(90.0, 0.4);
    j2.limits = Some(ikchain::Limits::from_degrees(-45.0, 45.0).unwrap());
    let c = Skeleton::from_joints(DVec2::ZERO, vec![j1, j2]).unwrap();
    let t = DVec2::new(-150.0, -60.0);
    let l = ikchain::error_landscape(&c, &c.angles(), &[Some(t)], (0, 1), 128).unwrap();
    let forbidden = l.allowed.iter().filter(|a| !**a).count();
    // Allowed: 150 of 360 degrees times 90 of 360.
    let expect = 128 * 128
        - (128.0f64 * 150.0 / 360.0).round() as usize * (128.0f64 * 90.0 / 360.0).round() as usize;
    assert!(
        forbidden.abs_diff(expect) <= 2 * 128,
        "{forbidden} forbidden, about {expect} expected"
    );
    let (bx, by, _) = l.best;
    assert!(
        c.joints()[0].limits.unwrap().contains(bx) && c.joints()[1].limits.unwrap().contains(by)
    );
    // The held pose's own angles are on the axes.
    assert!(l.at.0 >= l.x_range.0 && l.at.0 < l.x_range.1);
}

/// A scene's explanation of its last solve is that solve: solved again from the pose before
/// it, its last recorded pose is the scene's pose, in every solver; the solves after it that
/// took no iterations do not replace it; an edit of the chain ends it.
#[test]
fn a_scene_explains_its_last_solve_that_moved() {
    for &k in SolverKind::ALL {
        let chain = Skeleton::from_joints(
            DVec2::new(300.0, 300.0),
            (0..5).map(|_| Joint::new(50.0, 0.2)).collect(),
        )
        .unwrap();
        let mut scene = ikchain::Scene::new(chain, k, SolveParams::default());
        assert!(scene.explain_last().is_none(), "nothing solved yet");
        scene.step(DVec2::new(200.0, 180.0)).unwrap();
        let n = scene.last_report().iterations;
        scene.step(DVec2::new(200.0, 180.0)).unwrap();
        let ex = scene.explain_last().unwrap();
        assert_eq!(ex.iterations.len(), n, "{k:?}");
        let mut last = ex.pose(n).to_vec();
        for a in &mut last {
            *a = wrap(*a);
        }
        assert!(same(&last, &scene.body().angles()), "{k:?}");
        scene.body_mut().set_angles(&[0.0; 5]).unwrap();
        assert!(
            scene.explain_last().is_none(),
            "{k:?}: an edit ends the explanation"
        );
    }
}

/// The last record is the result: its angles are the solved pose's exactly, also when the
/// solve took an unlimited joint past half a turn (a CCD sweep can end at -228 degrees, which
/// the chain keeps as 132), in every solver.
#[test]
fn the_last_record_is_the_result_exactly() {
    for &k in SolverKind::ALL {
        let mut c = Skeleton::straight(DVec2::ZERO, 4, 50.0).unwrap();
        let mut s = Solver::new(k);
        s.set_recording(true);
        // Around the base, so that the angles wind.
        for step in 0..24 {
            let a = step as f64 * 0.5;
            let t = 150.0 * DVec2::new(a.cos(), a.sin());
            s.solve(&mut c, t, &SolveParams::default()).unwrap();
            let its = s.iterations();
            if let Some(last) = its.last() {
                // Equal as numbers (a zero's sign may differ).
                let same_pose = last.angles.iter().zip(c.angles()).all(|(&a, b)| a == b);
                assert!(
                    same_pose,
                    "{k:?}, target {step}: last record {:?}, result {:?}",
                    last.angles,
                    c.angles()
                );
            }
        }
    }
}
