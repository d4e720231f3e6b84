//! Time of one gradient iteration on a 1,000-bone tree: a 500-bone spine with a 5-bone branch
//! on every fifth spine bone (100 branches, their 100 tips the effectors), the targets the tips
//! of a nearby pose. One iteration: the O(n) gradient from subtree sums and one line search.
//!
//! Run: `cargo bench --bench skeleton`.

use criterion::{Criterion, criterion_group, criterion_main};
use ikchain::BoneSpec;
use ikchain::{DVec2, Skeleton, SolveParams, Solver, SolverKind};
use std::hint::black_box;

/// The bench's tree and its effectors' targets.
fn tree() -> (Skeleton, Vec<Option<DVec2>>) {
    let mut bones = Vec::with_capacity(1000);
    let mut tips = Vec::new();
    for s in 0..500 {
        let parent = (s > 0).then(|| format!("s{}", s - 1));
        bones.push(BoneSpec::new(
            &format!("s{s}"),
            parent.as_deref(),
            2.0,
            0.004,
        ));
        if s % 5 == 4 {
            for b in 0..5 {
                let parent = if b == 0 {
                    format!("s{s}")
                } else {
                    format!("s{s}b{}", b - 1)
                };
                let angle = if b == 0 { 1.0 } else { 0.05 };
                bones.push(BoneSpec::new(
                    &format!("s{s}b{b}"),
                    Some(&parent),
                    4.0,
                    angle,
                ));
            }
            tips.push(format!("s{s}b4"));
        }
    }
    let sk = Skeleton::new(DVec2::new(100.0, 600.0), bones, Some(&tips)).unwrap();
    let mut posed = sk.clone();
    let moved: Vec<f64> = sk
        .angles()
        .iter()
        .enumerate()
        .map(|(i, a)| a + 0.002 * ((i as f64) * 0.37).sin())
        .collect();
    posed.set_angles(&moved).unwrap();
    let targets = posed.effector_positions().into_iter().map(Some).collect();
    (sk, targets)
}

fn iteration(c: &mut Criterion) {
    let (sk0, targets) = tree();
    assert_eq!(sk0.len(), 1000);
    assert_eq!(sk0.effectors().len(), 100);
    let params = SolveParams::default();
    let mut solver = Solver::new(SolverKind::Gradient);
    solver.prepare_gradient(&sk0, &targets).unwrap();
    let mut k = 0u64;
    let mut ok = true;
    let mut iterations = 0u64;
    c.bench_function(
        "skeleton_gradient_iteration/1000_bones_100_effectors",
        |b| {
            b.iter(|| {
                k += 1;
                // Back to the start now and then, or when the solve has ended (its last iteration
                // found no step), so that every measured iteration is one of a running solve.
                if k.is_multiple_of(64) || !ok {
                    solver.prepare_gradient(&sk0, &targets).unwrap();
                    iterations += 1;
                }
                ok = black_box(solver.gradient_iterate(&sk0, &params));
            })
        },
    );
}

criterion_group!(benches, iteration);
criterion_main!(benches);
