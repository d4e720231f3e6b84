//! One solve per solver toward a target that moves like a mouse (about 1% of the reach per
//! frame on a circle inside it), from the pose the previous frame left, at n = 10, 100, 1000
//! segments, with the default parameters (tolerance 0.1 px, at most 200 iterations).
//!
//! Run: `cargo bench --bench solvers`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use ikchain::{DVec2, Skeleton, SolveParams, Solver, SolverKind};
use std::hint::black_box;

fn solvers(c: &mut Criterion) {
    let params = SolveParams::default();
    let mut group = c.benchmark_group("solve_moving_target");
    for n in [10usize, 100, 1000] {
        for &kind in SolverKind::ALL {
            let start = Skeleton::from_joints(
                DVec2::ZERO,
                (0..n)
                    .map(|_| ikchain::Joint::new(600.0 / n as f64, 2.0 / n as f64))
                    .collect(),
            )
            .unwrap();
            let mut chain = start.clone();
            let mut solver = Solver::new(kind);
            let mut k = 0u64;
            group.bench_with_input(BenchmarkId::new(kind.name(), n), &n, |b, _| {
                b.iter(|| {
                    k += 1;
                    // Back to the start pose now and then, so a long run measures the same poses.
                    if k.is_multiple_of(600) {
                        chain = start.clone();
                    }
                    let a = (k % 600) as f64 * 0.02;
                    let t = 300.0 * DVec2::new(a.cos(), a.sin());
                    black_box(solver.solve(&mut chain, t, &params).unwrap())
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, solvers);
criterion_main!(benches);
