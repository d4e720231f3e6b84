//! Reachable sets on random trees (the trees of `skeleton.rs`): the share each
//! solver reaches in one solve and within a few frames, without and with limits.

use ikchain::{SolveParams, Solver, SolverKind};
use proptest::strategy::Strategy;

use super::skeleton::{Tree, build, reachable_targets, tree_with};
use crate::util::cases;

/// Frames a reachable set may take: as in the window, the set is solved frame after frame from
/// the previous pose (the share reached in the first solve is printed too).
const FRAMES: usize = 20;

/// The share of reachable sets each solver reaches within one solve and within [`FRAMES`].
fn reach_rates(trees: &[Tree]) -> Vec<(SolverKind, f64, f64)> {
    SolverKind::ALL
        .iter()
        .map(|&kind| {
            let (mut first, mut ok) = (0, 0);
            for t in trees {
                let mut sk = build(t);
                let targets = reachable_targets(&sk, &t.offsets);
                let mut s = Solver::new(kind);
                for frame in 0..FRAMES {
                    let r = s
                        .solve_all(&mut sk, &targets, &SolveParams::default())
                        .unwrap();
                    if r.converged {
                        first += (frame == 0) as usize;
                        ok += 1;
                        break;
                    }
                }
            }
            let n = trees.len() as f64;
            (kind, first as f64 / n, ok as f64 / n)
        })
        .collect()
}

/// A fixed sample of random trees (proptest's generator with a fixed seed).
fn sample(n: usize, limited: bool) -> Vec<Tree> {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
    let mut runner = TestRunner::new_with_rng(
        Config::default(),
        TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]),
    );
    (0..n)
        .map(|_| {
            tree_with(false, limited)
                .new_tree(&mut runner)
                .unwrap()
                .current()
        })
        .collect()
}

/// The share the slow methods must reach on random trees: the Jacobian transpose (linear convergence,
/// slower the worse the stacked Jacobian is conditioned: the FABRIK paper's Table 1 gives it
/// 1311 iterations on one 10-joint chain) reaches about a fifth of these sets to 0.1 px within
/// 20 frames of 200 iterations, the genetic algorithm (a search, not a descent) about two in
/// three; held here so that a regression fails (docs/solvers.md). Every other solver must
/// reach 90%.
fn least_share(kind: SolverKind, share: f64) -> f64 {
    match kind {
        SolverKind::JacobianTranspose => 0.18,
        SolverKind::Genetic => 0.55,
        _ => share,
    }
}

/// Reachable sets on random trees without stiffness (a stiff joint is meant to
/// move less in each solve: the gradient's penalty is measured from each solve's start), and
/// without limits: the best solver reaches at least 99%, every solver at least 90% (the slow
/// two: [`least_share`]).
#[test]
fn reachable_sets_are_reached() {
    let n = cases(400) as usize;
    let rates = reach_rates(&sample(n, false));
    eprintln!(
        "reachable sets over {n} random trees (solver, in one solve, within {FRAMES}): {rates:?}"
    );
    let best = rates.iter().map(|r| r.2).fold(0.0, f64::max);
    assert!(best >= 0.99, "best solver {best}: {rates:?}");
    for (kind, _, r) in &rates {
        assert!(
            *r >= least_share(*kind, 0.90),
            "{kind:?} reached only {r}: {rates:?}"
        );
    }
}

/// The same with a sixth of the joints limited (the target pose projected into the limits),
/// which is harder: limits make coordinate-wise minima that FABRIK's passes and CCD's sweeps
/// cannot leave. What each solver reaches on this fixed sample is held so that a regression
/// fails: FABRIK is at 90% here and a little under it on larger samples (docs/solvers.md).
#[test]
fn reachable_sets_under_limits_are_reached() {
    let n = cases(400) as usize;
    let rates = reach_rates(&sample(n, true));
    eprintln!(
        "reachable sets under limits over {n} random trees (solver, in one solve, within {FRAMES}): {rates:?}"
    );
    let best = rates.iter().map(|r| r.2).fold(0.0, f64::max);
    assert!(best >= 0.99, "best solver {best}: {rates:?}");
    for (kind, _, r) in &rates {
        let least = if *kind == SolverKind::Fabrik {
            0.88
        } else {
            least_share(*kind, 0.90)
        };
        assert!(*r >= least, "{kind:?} reached only {r}: {rates:?}");
    }
}
