//! One whole window frame without the window: input, solve (default settings), render (scene
//! and live panel), convert to minifb's 0RGB buffer, at 1280x720, with the target moving like a
//! mouse (about 4 px per frame on a circle).
//!
//! Run: `cargo bench --bench frame`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use ikchain::app::{App, AppConfig, Input};
use ikchain::render::{Style, to_0rgb};
use ikchain::{Chain, DVec2, SolveParams, SolverKind};
use std::hint::black_box;

fn frame(c: &mut Criterion) {
    let (w, h) = (1280u32, 720u32);
    let mut group = c.benchmark_group("window_frame_1280x720");
    for n in [100usize, 1000] {
        let chain = Chain::straight(DVec2::new(640.0, 360.0), n, 300.0 / n as f64).unwrap();
        let mut app = App::new(AppConfig {
            chain,
            kind: SolverKind::Gradient,
            params: SolveParams::default(),
            canvas: (w, h),
            out_dir: std::env::temp_dir(),
            style: Style::default(),
            compare: false,
        });
        let mut rgba = vec![0u8; (w * h * 4) as usize];
        let mut out = vec![0u32; (w * h) as usize];
        let mut k = 0u64;
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| {
                k += 1;
                let a = k as f64 * 0.02;
                let input = Input {
                    mouse: Some(DVec2::new(640.0, 360.0) + 200.0 * DVec2::new(a.cos(), a.sin())),
                    ..Input::default()
                };
                app.update(&input);
                {
                    let mut pm = tiny_skia::PixmapMut::from_bytes(&mut rgba, w, h).unwrap();
                    app.draw(&mut pm);
                }
                to_0rgb(&rgba, &mut out);
                black_box(out[0])
            })
        });
    }
    group.finish();
}

criterion_group!(benches, frame);
criterion_main!(benches);
