//! Time to draw one frame at 1280x720 (chain, limits, HUD, plot) for 10 and 100 segments, and
//! a whole frame of the PNG-sequence path without the disk: step, render, PNG-encode.
//!
//! Run: `cargo bench --bench render`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use ikchain::Style;
use ikchain::render::Renderer;
use ikchain::{DVec2, Joint, Limits, Scene, Skeleton, SolveParams, SolverKind};
use std::hint::black_box;

fn scene(n: usize, limits: bool) -> Scene {
    let len = 300.0 / n as f64;
    let joints = (0..n)
        .map(|i| Joint {
            limits: limits.then(|| Limits::from_degrees(-40.0, 40.0).unwrap()),
            stiffness: if i % 3 == 0 { 1.0 } else { 0.0 },
            ..Joint::new(len, 0.05)
        })
        .collect();
    let chain = Skeleton::from_joints(DVec2::new(640.0, 360.0), joints).unwrap();
    let mut s = Scene::new(chain, SolverKind::Gradient, SolveParams::default());
    for k in 0..120 {
        let a = k as f64 * 0.05;
        s.step(DVec2::new(640.0, 360.0) + 200.0 * DVec2::new(a.cos(), (2.0 * a).sin()))
            .unwrap();
    }
    s
}

fn render(c: &mut Criterion) {
    let mut group = c.benchmark_group("render_1280x720");
    for (n, limits) in [(10usize, false), (100, false), (100, true)] {
        let s = scene(n, limits);
        let mut r = Renderer::new(Style::default());
        let mut buf = vec![0u8; 1280 * 720 * 4];
        let name = if limits { "limits" } else { "free" };
        group.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
            b.iter(|| {
                let mut pm = tiny_skia::PixmapMut::from_bytes(&mut buf, 1280, 720).unwrap();
                r.render(&s, (1280, 720), &mut pm);
                black_box(buf[0])
            })
        });
    }
    group.finish();
}

criterion_group!(benches, render);
criterion_main!(benches);
