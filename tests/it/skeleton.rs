//! Skeletons in the library: building (canonical order, errors), forward kinematics, the O(n)
//! gradient against its O(n^2) reference, and every solver's properties over random trees.

use ikchain::BoneSpec;
use ikchain::{
    DVec2, Error, Joint, Limits, SolveParams, Solver, SolverKind, reference_skeleton_gradient,
};
use ikchain::{Skeleton, skeleton_objective};
use proptest::prelude::*;

use crate::util::cases;

/// The Y: a trunk and two branches.
pub fn y_bones() -> Vec<BoneSpec> {
    let mut trunk = BoneSpec::new("trunk", None, 120.0, (-90f64).to_radians());
    trunk.joint.limits = Some(Limits::from_degrees(-120.0, -60.0).unwrap());
    trunk.joint.stiffness = 2.0;
    vec![
        trunk,
        BoneSpec::new("left", Some("trunk"), 80.0, (-40f64).to_radians()),
        BoneSpec::new("right", Some("trunk"), 80.0, 40f64.to_radians()),
    ]
}

fn y() -> Skeleton {
    Skeleton::new(DVec2::new(400.0, 500.0), y_bones(), None).unwrap()
}

/// A random tree: 1-60 bones, depth at most 12, some limited, some stiff, up to 8 effectors.
#[derive(Debug, Clone)]
pub struct Tree {
    pub bones: Vec<BoneSpec>,
    pub effectors: Option<Vec<String>>,
    /// Offsets of the reachable pose from the start, per bone in file order (|d| <= 0.5).
    pub offsets: Vec<f64>,
}

pub fn tree() -> impl Strategy<Value = Tree> {
    tree_with(true, true)
}

/// Random trees, with some stiff joints or none, some limited joints or none.
pub fn tree_with(stiff_joints: bool, limited_joints: bool) -> impl Strategy<Value = Tree> {
    (1usize..=60)
        .prop_flat_map(|n| {
            (
                prop::collection::vec(
                    (
                        0.0f64..1.0,
                        5.0f64..60.0,
                        -1.2f64..1.2,
                        0u8..6,
                        0.0f64..3.0,
                        0.2f64..3.0,
                    ),
                    n,
                ),
                prop::collection::vec(-0.5f64..0.5, n),
                any::<u64>(),
            )
        })
        .prop_map(move |(raw, offsets, seed)| {
            let n = raw.len();
            let mut depth = vec![0usize; n];
            let mut bones: Vec<BoneSpec> = Vec::with_capacity(n);
            for (k, &(pick, len, angle, kind, stiff, w)) in raw.iter().enumerate() {
                // Parent among earlier bones with depth < 12, or the base (rarely).
                let parent = if k == 0 || pick < 0.05 {
                    None
                } else {
                    let cands: Vec<usize> = (0..k).filter(|&p| depth[p] < 11).collect();
                    if cands.is_empty() {
                        None
                    } else {
                        Some(cands[((pick * cands.len() as f64) as usize).min(cands.len() - 1)])
                    }
                };
                depth[k] = parent.map_or(0, |p| depth[p] + 1);
                let mut b = BoneSpec::new(
                    &format!("b{k}"),
                    parent.map(|p| format!("b{p}")).as_deref(),
                    len,
                    angle,
                );
                match kind {
                    0 if limited_joints => {
                        b.joint.limits = Some(Limits::new(angle - 0.8, angle + 0.8).unwrap())
                    }
                    1 if stiff_joints => b.joint.stiffness = stiff,
                    _ => {}
                }
                b.weight = Some(w);
                bones.push(b);
            }
            // Shuffle the file order (parents may come after their children).
            let mut order: Vec<usize> = (0..n).collect();
            let mut s = seed;
            for i in (1..n).rev() {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                order.swap(i, (s >> 33) as usize % (i + 1));
            }
            let shuffled: Vec<BoneSpec> = order.iter().map(|&k| bones[k].clone()).collect();
            let offsets: Vec<f64> = order.iter().map(|&k| offsets[k]).collect();
            // At most 8 effectors: the first leaves in file order.
            let has_child: Vec<bool> = shuffled
                .iter()
                .map(|b| {
                    shuffled
                        .iter()
                        .any(|c| c.parent.as_deref() == Some(&b.name))
                })
                .collect();
            let leaves: Vec<String> = shuffled
                .iter()
                .zip(&has_child)
                .filter(|(_, c)| !**c)
                .map(|(b, _)| b.name.clone())
                .collect();
            let effectors = (leaves.len() > 8).then(|| leaves[..8].to_vec());
            Tree {
                bones: shuffled,
                effectors,
                offsets,
            }
        })
}

pub fn build(t: &Tree) -> Skeleton {
    Skeleton::new(
        DVec2::new(500.0, 400.0),
        t.bones.clone(),
        t.effectors.as_deref(),
    )
    .unwrap()
}

/// The targets of a reachable set: the effector tips of the start pose moved by `offsets`.
pub fn reachable_targets(sk: &Skeleton, offsets_file: &[f64]) -> Vec<Option<DVec2>> {
    let mut moved = sk.clone();
    let mut a = sk.angles();
    for (k, d) in offsets_file.iter().enumerate() {
        a[sk.canonical(k)] += d;
    }
    // Projected into the limits, as a pose the skeleton can hold.
    moved.set_angles(&a).unwrap();
    moved.effector_positions().into_iter().map(Some).collect()
}

fn within_limits(sk: &Skeleton) -> bool {
    sk.joints()
        .iter()
        .all(|j| j.limits.is_none_or(|l| l.contains(j.angle)))
}

#[test]
fn canonical_order_puts_parents_first_and_sorts_by_name() {
    let sk = y();
    assert_eq!(sk.names(), ["trunk", "left", "right"]);
    assert_eq!(sk.parents(), [None, Some(0), Some(0)]);
    assert_eq!(sk.subtree_ends(), [3, 2, 3]);
    let names: Vec<&str> = sk.effectors().iter().map(|e| e.name.as_str()).collect();
    assert_eq!(names, ["left", "right"]);
    // The tips: the trunk points up from the base, 120 px.
    let (start, tip) = sk.bone_positions();
    assert!((tip[0] - DVec2::new(400.0, 380.0)).length() < 1e-9);
    assert_eq!(start[1], tip[0]);
    // A bone before its parent in the file, and the effectors listed by the user.
    let mut bones = y_bones();
    bones.reverse();
    let list = ["right".to_string(), "trunk".to_string()];
    let sk2 = Skeleton::new(DVec2::new(400.0, 500.0), bones, Some(&list)).unwrap();
    assert_eq!(sk2.names(), ["trunk", "left", "right"]);
    assert_eq!(sk2.effector_names(), ["right", "trunk"]);
    assert_eq!(sk2.angles_in_file_order()[0], sk2.joints()[2].angle);
}

#[test]
fn bad_skeletons_name_the_bone_and_field() {
    let base = DVec2::new(0.0, 0.0);
    let check = |bones: Vec<BoneSpec>, eff: Option<&[String]>, field: &str, needle: &str| {
        match Skeleton::new(base, bones, eff) {
            Err(Error::BadSkeleton {
                field: f, message, ..
            }) => {
                assert_eq!(f, field, "{message}");
                assert!(message.contains(needle), "{message}");
            }
            other => panic!("expected a BadSkeleton error, got {other:?}"),
        }
    };
    check(vec![], None, "bone", "at least one bone");
    check(
        vec![BoneSpec::new("a", Some("nope"), 10.0, 0.0)],
        None,
        "parent",
        "\"nope\" is no bone",
    );
    check(
        vec![
            BoneSpec::new("r", None, 10.0, 0.0),
            BoneSpec::new("a", Some("b"), 10.0, 0.0),
            BoneSpec::new("b", Some("a"), 10.0, 0.0),
        ],
        None,
        "parent",
        "cycle",
    );
    check(
        vec![
            BoneSpec::new("a", None, 10.0, 0.0),
            BoneSpec::new("a", None, 10.0, 0.0),
        ],
        None,
        "name",
        "two bones are named a",
    );
    check(
        vec![BoneSpec::new("1a", None, 10.0, 0.0)],
        None,
        "name",
        "must match",
    );
    check(
        vec![BoneSpec::new("a", None, -1.0, 0.0)],
        None,
        "length",
        "got -1",
    );
    check(
        vec![BoneSpec::new("a", None, f64::NAN, 0.0)],
        None,
        "length",
        "got NaN",
    );
    let mut w = BoneSpec::new("a", None, 10.0, 0.0);
    w.weight = Some(0.0);
    check(vec![w], None, "weight", "weight of effector a");
    check(
        vec![BoneSpec::new("a", None, 10.0, 0.0)],
        Some(&["zz".to_string()]),
        "effectors",
        "\"zz\" is no bone",
    );
}

#[test]
fn a_hundred_thousand_bone_chain_builds_without_overflowing_the_stack() {
    let bones: Vec<BoneSpec> = (0..100_000)
        .map(|k| {
            let parent = (k > 0).then(|| format!("b{}", k - 1));
            BoneSpec::new(&format!("b{k}"), parent.as_deref(), 1.0, 0.001)
        })
        .collect();
    let sk = Skeleton::new(DVec2::ZERO, bones, None).unwrap();
    assert_eq!(sk.effectors().len(), 1);
    assert!(sk.is_path());
    let too_many: Vec<BoneSpec> = (0..100_001)
        .map(|k| BoneSpec::new(&format!("b{k}"), None, 1.0, 0.0))
        .collect();
    assert!(Skeleton::new(DVec2::ZERO, too_many, None).is_err());
}

#[test]
fn every_solver_reaches_the_example_targets() {
    for &kind in SolverKind::ALL {
        let mut sk = y();
        let mut s = Solver::new(kind);
        // The tips of another pose within the limits: reachable together.
        let mut posed = y();
        posed
            .set_angles(&[
                (-80f64).to_radians(),
                (-20f64).to_radians(),
                60f64.to_radians(),
            ])
            .unwrap();
        let tips = posed.effector_positions();
        let targets = [Some(tips[0]), Some(tips[1])];
        let mut r = s
            .solve_all(&mut sk, &targets, &SolveParams::default())
            .unwrap();
        for _ in 0..10 {
            r = s
                .solve_all(&mut sk, &targets, &SolveParams::default())
                .unwrap();
        }
        assert!(r.converged, "{kind:?}: {r:?}");
        assert!(within_limits(&sk));
    }
}

#[test]
fn a_one_branch_skeleton_is_solved_as_the_chain() {
    let joints = [(100.0, 0.3), (80.0, -0.2), (60.0, 0.5)];
    let bones: Vec<BoneSpec> = joints
        .iter()
        .enumerate()
        .map(|(k, &(l, a))| {
            let parent = (k > 0).then(|| format!("s{}", k - 1));
            BoneSpec::new(&format!("s{k}"), parent.as_deref(), l, a)
        })
        .collect();
    let base = DVec2::new(100.0, 100.0);
    let target = DVec2::new(250.0, 180.0);
    for &kind in SolverKind::ALL {
        let mut sk = Skeleton::new(base, bones.clone(), None).unwrap();
        let js: Vec<Joint> = joints.iter().map(|&(l, a)| Joint::new(l, a)).collect();
        let mut chain = ikchain::Skeleton::from_joints(base, js).unwrap();
        let r1 = Solver::new(kind)
            .solve_all(&mut sk, &[Some(target)], &SolveParams::default())
            .unwrap();
        let r2 = ikchain::Solver::new(kind)
            .solve(&mut chain, target, &SolveParams::default())
            .unwrap();
        assert_eq!(sk.angles(), chain.angles(), "{kind:?}");
        assert_eq!(r1.iterations, r2.iterations);
        assert_eq!(r1.error, r2.error);
    }
}

#[test]
fn free_effectors_and_no_targets() {
    let mut sk = y();
    let before = sk.angles();
    let r = Solver::new(SolverKind::Dls)
        .solve_all(&mut sk, &[None, None], &SolveParams::default())
        .unwrap();
    assert_eq!(r.error, 0.0);
    assert!(r.converged);
    assert_eq!(r.errors, [None, None]);
    assert_eq!(sk.angles(), before);
    // Wrong count, NaN target: errors, the skeleton unchanged.
    let mut s = Solver::new(SolverKind::Ccd);
    assert!(
        s.solve_all(&mut sk, &[None], &SolveParams::default())
            .is_err()
    );
    assert!(
        s.solve_all(&mut sk, &[Some(DVec2::NAN), None], &SolveParams::default())
            .is_err()
    );
    assert_eq!(sk.angles(), before);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(64)))]

    #[test]
    fn the_fast_gradient_matches_the_reference(t in tree(), probe_deg in 0.01f64..5.0) {
        let sk = build(&t);
        let targets = reachable_targets(&sk, &t.offsets);
        // A few effectors free.
        let targets: Vec<Option<DVec2>> = targets
            .iter()
            .enumerate()
            .map(|(i, x)| if i % 3 == 2 { None } else { *x })
            .collect();
        let probe = probe_deg.to_radians();
        let fast = Solver::new(SolverKind::Gradient)
            .gradient_at(&sk, &targets, probe)
            .unwrap();
        let a = sk.angles();
        let slow = reference_skeleton_gradient(&sk, &a, &a, &targets, probe);
        for (f, s) in fast.iter().zip(&slow) {
            prop_assert!((f - s).abs() <= 1e-9, "{f} vs {s}");
        }
        // And the objective is finite.
        prop_assert!(skeleton_objective(&sk, &a, &a, &targets).is_finite());
    }

    #[test]
    fn every_solver_keeps_limits_lengths_and_order(t in tree(), far in 0.0f64..3.0) {
        let sk0 = build(&t);
        // Targets: reachable ones pushed out by `far` (some out of reach), every third free.
        let base = sk0.base();
        let targets: Vec<Option<DVec2>> = reachable_targets(&sk0, &t.offsets)
            .iter()
            .enumerate()
            .map(|(i, x)| if i % 3 == 2 { None } else { x.map(|p| base + (p - base) * (1.0 + far)) })
            .collect();
        // The same tree with bones and effectors listed in reverse.
        let mut rev = t.bones.clone();
        rev.reverse();
        let rev_eff = t.effectors.clone().map(|mut e| { e.reverse(); e });
        for &kind in SolverKind::ALL {
            let mut sk = sk0.clone();
            let mut sk_rev = Skeleton::new(base, rev.clone(), rev_eff.as_deref()).unwrap();
            let mut s = Solver::new(kind);
            let mut s_rev = Solver::new(kind);
            for _ in 0..3 {
                let r = s.solve_all(&mut sk, &targets, &SolveParams::default()).unwrap();
                s_rev.solve_all(&mut sk_rev, &targets, &SolveParams::default()).unwrap();
                prop_assert!(r.error.is_finite(), "{kind:?}");
                prop_assert!(sk.angles().iter().all(|a| a.is_finite()));
                prop_assert!(within_limits(&sk), "{kind:?}: limits broken");
            }
            // Free effectors just follow: a bone with no target below it keeps its angle.
            let ends = sk.subtree_ends();
            for (c, &end) in ends.iter().enumerate() {
                let pulled = sk
                    .effectors()
                    .iter()
                    .zip(&targets)
                    .any(|(e, t)| t.is_some() && (c..end).contains(&e.bone));
                // (The gradient method's limit penalty, probed at +-0.5 degrees, pushes a joint
                // within a probe of its limit inward, pulled or not, as on a chain.)
                let near_limit = sk0.joints()[c].limits.is_some_and(|l| {
                    let a = sk0.joints()[c].angle;
                    a - l.min < 0.6f64.to_radians() || l.max - a < 0.6f64.to_radians()
                });
                let exempt = kind == SolverKind::Gradient && near_limit;
                if !pulled && !exempt {
                    prop_assert_eq!(sk.joints()[c].angle, sk0.joints()[c].angle, "{:?} bone {}", kind, c);
                }
            }
            // Bit-identical in the other order (targets are per effector, sorted by name in
            // both).
            prop_assert_eq!(sk.angles(), sk_rev.angles(), "{:?}", kind);
            // Lengths exact: every bone's start is its parent's tip, `length` away from its tip.
            let (start, tip) = sk.bone_positions();
            for (c, j) in sk.joints().iter().enumerate() {
                let l = (tip[c] - start[c]).length();
                prop_assert!((l - j.length).abs() <= 1e-9 * j.length.max(1.0));
                if let Some(p) = sk.parents()[c] {
                    prop_assert_eq!(start[c], tip[p]);
                }
            }
        }
    }
}

/// Conflicting targets: every solver settles on the same weighted least-squares compromise.
#[test]
fn conflicting_targets_settle_on_one_compromise() {
    let mut bones = vec![
        BoneSpec::new("trunk", None, 100.0, (-90f64).to_radians()),
        BoneSpec::new("l1", Some("trunk"), 60.0, -0.5),
        BoneSpec::new("l2", Some("l1"), 40.0, -0.3),
        BoneSpec::new("r1", Some("trunk"), 60.0, 0.5),
        BoneSpec::new("r2", Some("r1"), 40.0, 0.3),
    ];
    bones[4].weight = Some(3.0);
    let base = DVec2::new(400.0, 500.0);
    // Both out of reach, on either side: the trunk cannot serve both.
    let targets = [
        Some(DVec2::new(150.0, 300.0)),
        Some(DVec2::new(700.0, 420.0)),
    ];
    let mut sums = Vec::new();
    for &kind in SolverKind::ALL {
        let mut sk = Skeleton::new(base, bones.clone(), None).unwrap();
        let mut s = Solver::new(kind);
        let mut r = None;
        for _ in 0..300 {
            r = Some(
                s.solve_all(&mut sk, &targets, &SolveParams::default())
                    .unwrap(),
            );
        }
        let r = r.unwrap();
        let e = |i: usize| r.errors[i].unwrap();
        // sum w d^2 with the weights 1 (l2) and 3 (r2).
        sums.push((kind, e(0) * e(0) + 3.0 * e(1) * e(1)));
    }
    let best = sums.iter().map(|s| s.1).fold(f64::INFINITY, f64::min);
    for (kind, s) in &sums {
        assert!(
            (s - best).abs() <= 1e-6 * best,
            "{kind:?}: sum w d^2 {s} against the best {best}: {sums:?}"
        );
    }
}

/// Thousands of targeted effectors: DLS steps by the damped Jacobian transpose instead of
/// building a 6,000 x 6,000 system, and every solver ends on the compromise.
#[test]
fn thousands_of_effectors_stay_cheap() {
    let bones: Vec<BoneSpec> = (0..3000)
        .map(|k| BoneSpec::new(&format!("b{k}"), None, 10.0, k as f64 * 0.12))
        .collect();
    let sk0 = Skeleton::new(DVec2::ZERO, bones, None).unwrap();
    // Each target 5 px from the base: a bone of 10 px ends 5 px from it at best.
    let targets: Vec<Option<DVec2>> = sk0
        .effectors()
        .iter()
        .map(|e| {
            let a = e.bone as f64;
            Some(5.0 * DVec2::new(a.cos(), a.sin()))
        })
        .collect();
    let start = Solver::new(SolverKind::Dls)
        .solve_all(
            &mut sk0.clone(),
            &targets,
            &SolveParams {
                max_iterations: 0,
                ..Default::default()
            },
        )
        .unwrap()
        .error;
    for &kind in SolverKind::ALL {
        let mut sk = sk0.clone();
        let r = Solver::new(kind)
            .solve_all(&mut sk, &targets, &SolveParams::default())
            .unwrap();
        if kind == SolverKind::Genetic {
            // A search over 3,000 joints at once does not get far in 200 generations; it
            // must still end, and never worse than it began.
            assert!(r.error <= start, "{kind:?}: {} from {start}", r.error);
        } else {
            assert!((r.error - 5.0).abs() < 1e-3, "{kind:?}: {}", r.error);
        }
    }
}
