//! Self-collision on long chains: one iteration of every method (`max_iterations = 1`) on a
//! chain of 1,000 segments of 5 px curled into an arc (2 rad over its length), self-collision
//! on, toward a target that moves like a mouse, from the pose the previous solve left; and
//! the same at 100 segments. The broad phase (`src/model/sweep.rs`) and the fence's relative
//! speeds keep it far from the `n^2 / 2` pairs of every bone against every other.
//!
//! Run: `cargo bench --bench self_collision`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use ikchain::{DVec2, Skeleton, SolveParams, Solver, SolverKind};
use std::hint::black_box;

fn self_collision(c: &mut Criterion) {
    let params = SolveParams {
        max_iterations: 1,
        ..SolveParams::default()
    };
    let mut group = c.benchmark_group("self_collision_one_iteration");
    group.sample_size(10);
    for n in [100usize, 1000] {
        for &kind in SolverKind::ALL {
            let mut start = Skeleton::from_joints(
                DVec2::ZERO,
                (0..n)
                    .map(|_| ikchain::Joint::new(5000.0 / n as f64, 2.0 / n as f64))
                    .collect(),
            )
            .unwrap();
            start.set_self_collision(true);
            let mut chain = start.clone();
            let mut solver = Solver::new(kind);
            let mut k = 0u64;
            group.bench_with_input(BenchmarkId::new(kind.name(), n), &n, |b, _| {
                b.iter(|| {
                    k += 1;
                    // Back to the start pose now and then, so a long run measures the same poses.
                    if k.is_multiple_of(100) {
                        chain = start.clone();
                    }
                    let a = (k % 100) as f64 * 0.02;
                    let t = DVec2::new(2500.0, 1500.0) + 300.0 * DVec2::new(a.cos(), a.sin());
                    black_box(solver.solve(&mut chain, t, &params).unwrap())
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, self_collision);
criterion_main!(benches);
