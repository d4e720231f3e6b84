//! Time of one gradient iteration (the gradient by central differences, then one accepted
//! update) at n = 10 .. 10,000 segments, for the O(n) form and the listing's O(n^2) reference.
//! The target circles inside the reach so that every iteration has work to do.
//!
//! Run: `cargo bench --bench solve`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use ikchain::{Chain, DVec2, GradientSolver, Joint, SolveParams};
use std::hint::black_box;

fn chain(n: usize) -> Chain {
    let len = 600.0 / n as f64;
    let joints = (0..n)
        .map(|i| Joint::new(len, if i == 0 { 0.3 } else { 3.0 / n as f64 }))
        .collect();
    Chain::from_joints(DVec2::new(640.0, 360.0), joints).unwrap()
}

fn iteration(c: &mut Criterion) {
    let params = SolveParams::default();
    let mut group = c.benchmark_group("gradient_iteration");
    for n in [10usize, 100, 1000, 10_000] {
        for reference in [false, true] {
            if reference && n > 1000 {
                continue;
            }
            let chain = chain(n);
            let mut g = GradientSolver::new().with_reference_gradient(reference);
            let center = chain.base();
            let start = center + DVec2::new(300.0, 0.0);
            g.prepare(&chain, start);
            let mut k = 0u64;
            let name = if reference { "reference" } else { "fast" };
            group.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
                b.iter(|| {
                    k += 1;
                    // Restart from the initial pose now and then, so that a long run measures
                    // the same kind of pose (a target circling for minutes winds a long chain up).
                    if k.is_multiple_of(512) {
                        g.prepare(&chain, start);
                    }
                    let a = (k % 512) as f64 * 0.01;
                    let t = center + 300.0 * DVec2::new(a.cos(), a.sin());
                    g.retarget(&chain, t);
                    black_box(g.iterate(&chain, &params))
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, iteration);
criterion_main!(benches);
