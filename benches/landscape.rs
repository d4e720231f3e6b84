//! The error landscape panel's samples: 128 x 128 values of `err` over two joints of a
//! 10-joint chain, the other joints held (at most 4 ms), and of a 100-segment
//! chain (the window's frame time is measured at 100 segments).
//!
//! Run: `cargo bench --bench landscape`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use ikchain::error_landscape;
use ikchain::{DVec2, Joint, Limits, Skeleton};
use std::hint::black_box;

fn chain(n: usize) -> Skeleton {
    let joints = (0..n)
        .map(|i| {
            let mut j = Joint::new(300.0 / n as f64, 0.25);
            if i % 3 == 1 {
                j.limits = Some(Limits::new(-1.0, 1.0).unwrap());
            }
            if i % 4 == 2 {
                j.stiffness = 1.0;
            }
            j
        })
        .collect();
    Skeleton::from_joints(DVec2::new(640.0, 360.0), joints).unwrap()
}

fn landscape(c: &mut Criterion) {
    let mut group = c.benchmark_group("landscape_128");
    for n in [10usize, 100] {
        let chain = chain(n);
        let start = chain.angles();
        let target = DVec2::new(700.0, 200.0);
        let pair = (n / 2 - 1, n / 2);
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| {
                black_box(error_landscape(&chain, &start, &[Some(target)], pair, 128).unwrap())
            })
        });
    }
    group.finish();
}

criterion_group!(benches, landscape);
criterion_main!(benches);
