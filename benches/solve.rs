//! Time of one gradient iteration (the gradient by central differences, then one accepted
//! move) at n = 10 .. 10,000 segments, and of the listing's O(n^2) gradient alone beside it.
//! The target circles inside the reach so that every iteration has work to do.
//!
//! Run: `cargo bench --bench solve`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use ikchain::{
    DVec2, Joint, Skeleton, SolveParams, Solver, SolverKind, reference_skeleton_gradient,
};
use std::hint::black_box;

fn chain(n: usize) -> Skeleton {
    let len = 600.0 / n as f64;
    let joints = (0..n)
        .map(|i| Joint::new(len, if i == 0 { 0.3 } else { 3.0 / n as f64 }))
        .collect();
    Skeleton::from_joints(DVec2::new(640.0, 360.0), joints).unwrap()
}

fn iteration(c: &mut Criterion) {
    let params = SolveParams::default();
    let mut group = c.benchmark_group("gradient_iteration");
    for n in [10usize, 100, 1000, 10_000] {
        let chain = chain(n);
        let center = chain.base();
        let start = [Some(center + DVec2::new(300.0, 0.0))];
        let mut g = Solver::new(SolverKind::Gradient);
        g.prepare_gradient(&chain, &start).unwrap();
        let mut k = 0u64;
        group.bench_with_input(BenchmarkId::new("fast", n), &n, |b, _| {
            b.iter(|| {
                k += 1;
                // Restart from the initial pose now and then, so that a long run measures
                // the same kind of pose (a target circling for minutes winds a long chain up).
                if k.is_multiple_of(512) {
                    g.prepare_gradient(&chain, &start).unwrap();
                }
                let a = (k % 512) as f64 * 0.01;
                let t = center + 300.0 * DVec2::new(a.cos(), a.sin());
                g.retarget_gradient(&chain, &[Some(t)]);
                black_box(g.gradient_iterate(&chain, &params))
            })
        });
        if n <= 1000 {
            let angles = chain.angles();
            group.bench_with_input(BenchmarkId::new("reference", n), &n, |b, _| {
                b.iter(|| {
                    black_box(reference_skeleton_gradient(
                        &chain,
                        &angles,
                        &angles,
                        &start,
                        params.probe,
                    ))
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, iteration);
criterion_main!(benches);
