//! The four methods that have no chain fast path (the Jacobian transpose, the pseudo-inverse,
//! SDLS and the genetic algorithm), held to what they reach: with their default
//! settings, from the straight pose, the same target re-solved frame after frame (each solve
//! from the last pose, as the window does), at least 90% of reachable chain targets within
//! 0.1 px by the 10th frame, and every target of a two-effector skeleton with two-bone arms
//! within 1 px by the 10th frame. The genetic algorithm is also the same bit for bit on the same
//! input.

use ikchain::{BoneSpec, DVec2, Skeleton, SolveParams, Solver, SolverKind};
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

const NEW: [SolverKind; 4] = [
    SolverKind::JacobianTranspose,
    SolverKind::PseudoInverse,
    SolverKind::Sdls,
    SolverKind::Genetic,
];

/// Frames each target is given.
const FRAMES: usize = 10;

/// Random chains (2-12 segments of 5-150 px) with a target inside their reachable annulus, from
/// a fixed seed.
fn chain_cases(n: usize) -> Vec<(Vec<f64>, DVec2)> {
    let mut runner = TestRunner::new_with_rng(
        Config::default(),
        TestRng::from_seed(RngAlgorithm::ChaCha, &[11; 32]),
    );
    let strategy = (
        proptest::collection::vec(5.0f64..150.0, 2..12),
        0.0f64..std::f64::consts::TAU,
        0.0f64..1.0,
    );
    (0..n)
        .map(|_| {
            let (lengths, dir, frac) = strategy.new_tree(&mut runner).unwrap().current();
            let reach: f64 = lengths.iter().sum();
            let longest = lengths.iter().cloned().fold(0.0, f64::max);
            let inner = (2.0 * longest - reach).max(0.0);
            // Strictly inside the annulus (its edges are singular for every Jacobian method).
            let r = inner + (0.02 + 0.96 * frac) * (reach - inner);
            (lengths, r * DVec2::new(dir.cos(), dir.sin()))
        })
        .collect()
}

/// The share of chain targets each new method has within 0.1 px by the 10th frame.
fn chain_rates(cases: &[(Vec<f64>, DVec2)]) -> Vec<(SolverKind, f64)> {
    NEW.iter()
        .map(|&kind| {
            let mut ok = 0;
            for (lengths, t) in cases {
                let joints = lengths
                    .iter()
                    .map(|&l| ikchain::Joint::new(l, 0.0))
                    .collect();
                let mut c = Skeleton::from_joints(DVec2::ZERO, joints).unwrap();
                let mut s = Solver::new(kind);
                for _ in 0..FRAMES {
                    s.solve(&mut c, *t, &SolveParams::default()).unwrap();
                }
                ok += ((c.effector() - *t).length() <= 0.1) as usize;
            }
            (kind, ok as f64 / cases.len() as f64)
        })
        .collect()
}

#[test]
fn each_new_method_reaches_nine_in_ten_chain_targets_by_the_tenth_frame() {
    let cases = chain_cases(crate::util::cases(200) as usize);
    let rates = chain_rates(&cases);
    eprintln!("reachable chain targets within 0.1 px by frame {FRAMES}: {rates:?}");
    for (kind, r) in &rates {
        assert!(*r >= 0.9, "{kind:?} reached only {r}: {rates:?}");
    }
}

#[test]
fn each_new_method_reaches_both_arms_of_a_two_effector_skeleton() {
    // A trunk and two arms of two bones each; targets the tips of poses the arms can hold.
    let bones = vec![
        BoneSpec::new("trunk", None, 100.0, (-90f64).to_radians()),
        BoneSpec::new("l1", Some("trunk"), 70.0, -0.6),
        BoneSpec::new("l2", Some("l1"), 50.0, -0.3),
        BoneSpec::new("r1", Some("trunk"), 70.0, 0.6),
        BoneSpec::new("r2", Some("r1"), 50.0, 0.3),
    ];
    let base = DVec2::new(400.0, 500.0);
    let sk0 = Skeleton::new(base, bones, None).unwrap();
    let mut worst = Vec::new();
    for &kind in &NEW {
        let mut worst_px = 0.0f64;
        for k in 0..20 {
            let mut goal = sk0.clone();
            let a: Vec<f64> = sk0
                .angles()
                .iter()
                .enumerate()
                .map(|(c, &x)| x + 0.5 * ((k * 7 + c * 3) as f64).sin())
                .collect();
            goal.set_angles(&a).unwrap();
            let targets: Vec<Option<DVec2>> =
                goal.effector_positions().into_iter().map(Some).collect();
            let mut sk = sk0.clone();
            let mut s = Solver::new(kind);
            let mut r = None;
            for _ in 0..FRAMES {
                r = Some(
                    s.solve_all(&mut sk, &targets, &SolveParams::default())
                        .unwrap(),
                );
            }
            let r = r.unwrap();
            for e in r.errors.iter().flatten() {
                worst_px = worst_px.max(*e);
            }
        }
        worst.push((kind, worst_px));
    }
    eprintln!("two-arm skeleton, worst target after {FRAMES} frames: {worst:?}");
    for (kind, w) in &worst {
        assert!(*w <= 1.0, "{kind:?}: a target {w} px away: {worst:?}");
    }
}

#[test]
fn the_genetic_algorithm_is_the_same_bit_for_bit_on_the_same_input() {
    let run = || {
        let mut c = Skeleton::straight(DVec2::ZERO, 6, 50.0).unwrap();
        let mut s = Solver::new(SolverKind::Genetic);
        let r = s
            .solve(&mut c, DVec2::new(120.0, 90.0), &SolveParams::default())
            .unwrap();
        (
            c.angles().iter().map(|a| a.to_bits()).collect::<Vec<_>>(),
            r.iterations,
        )
    };
    let (a, ia) = run();
    let (b, ib) = run();
    assert_eq!(a, b);
    assert_eq!(ia, ib);
    assert!(ia > 0);
}

#[test]
fn the_lists_of_solvers_fit_every_name() {
    let longest = SolverKind::ALL
        .iter()
        .map(|k| k.name().len())
        .max()
        .unwrap();
    assert_eq!(SolverKind::NAME_WIDTH, longest);
    // The four Jacobian and search methods come after the first four, in this order.
    let names: Vec<&str> = SolverKind::ALL.iter().map(|k| k.name()).collect();
    assert_eq!(
        names,
        [
            "gradient",
            "ccd",
            "fabrik",
            "dls",
            "jacobian-transpose",
            "pseudo-inverse",
            "sdls",
            "genetic"
        ]
    );
}

/// Random trees: 4 to 25 bones, each bone's parent a random earlier bone (a
/// few on the base), lengths 20-80, start angles within 40 degrees, every leaf an effector,
/// targets the tips of a pose within 0.5 rad per joint of the start.
fn random_trees(count: usize) -> Vec<(Skeleton, Vec<Option<DVec2>>)> {
    use rand_chacha::ChaCha8Rng;
    use rand_core::{Rng, SeedableRng};
    let mut rng = ChaCha8Rng::seed_from_u64(19);
    let mut u = move || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    (0..count)
        .map(|_| {
            let n = 4 + (u() * 22.0) as usize;
            let bones: Vec<BoneSpec> = (0..n)
                .map(|i| {
                    let parent =
                        (i > 0 && u() > 0.1).then(|| format!("b{}", (u() * i as f64) as usize));
                    let angle = (u() * 80.0 - 40.0).to_radians();
                    BoneSpec::new(
                        &format!("b{i}"),
                        parent.as_deref(),
                        20.0 + 60.0 * u(),
                        angle,
                    )
                })
                .collect();
            let sk = Skeleton::new(DVec2::new(400.0, 400.0), bones, None).unwrap();
            let mut goal = sk.clone();
            let a: Vec<f64> = sk.angles().iter().map(|&x| x + u() - 0.5).collect();
            goal.set_angles(&a).unwrap();
            let targets = goal.effector_positions().into_iter().map(Some).collect();
            (sk, targets)
        })
        .collect()
}

/// The gradient on trees: with `solve`'s defaults at least
/// 90% of these reachable sets within the first solve and 99% within 10 frames (96% and 100%
/// with the hops out of pits; 90% and 97% without them, docs/solvers.md).
#[test]
fn the_gradient_reaches_random_trees_in_its_first_solve() {
    let trees = random_trees(crate::util::cases(200) as usize);
    let (mut first, mut ten) = (0, 0);
    for (sk0, targets) in &trees {
        let mut sk = sk0.clone();
        let mut s = Solver::new(SolverKind::Gradient);
        for frame in 0..10 {
            if s.solve_all(&mut sk, targets, &SolveParams::default())
                .unwrap()
                .converged
            {
                first += (frame == 0) as usize;
                ten += 1;
                break;
            }
        }
    }
    let n = trees.len() as f64;
    let (first, ten) = (first as f64 / n, ten as f64 / n);
    eprintln!(
        "the gradient on {n} random trees: {first} in the first solve, {ten} within 10 frames"
    );
    assert!(
        first >= 0.9 && ten >= 0.99,
        "first solve {first}, within 10 frames {ten}"
    );
}
