//! One whole window frame without the window: input, solve (default settings), render (scene
//! and live panel), convert to minifb's 0RGB buffer, at 1280x720, with the target moving like a
//! mouse (about 4 px per frame on a circle).
//!
//! Run: `cargo bench --bench frame`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use ikchain::Style;
use ikchain::app::{App, AppConfig, Input};
use ikchain::render::to_0rgb;
use ikchain::{DVec2, Skeleton, SolveParams, SolverKind};
use std::hint::black_box;

/// One window frame: the input, the drawing into `rgba` (`w` x `h`), the window's pixels; the
/// first pixel.
fn one_frame(
    app: &mut App,
    input: &Input,
    (rgba, w, h): (&mut [u8], u32, u32),
    out: &mut [u32],
) -> u32 {
    app.update(input);
    {
        let mut pm = tiny_skia::PixmapMut::from_bytes(rgba, w, h).unwrap();
        app.draw(&mut pm);
    }
    to_0rgb(rgba, out);
    out[0]
}

/// The window's app on a straight chain of `n` segments, 300 px in all, on a `canvas`.
fn app_of(n: usize, canvas: (u32, u32)) -> App {
    let chain = Skeleton::straight(DVec2::new(640.0, 360.0), n, 300.0 / n as f64).unwrap();
    App::new(AppConfig {
        body: chain,
        effectors: None,
        kind: SolverKind::Gradient,
        params: SolveParams::default(),
        canvas,
        out_dir: std::env::temp_dir(),
        style: Style::default(),
        compare: false,
    })
}

fn frame(c: &mut Criterion) {
    let (w, h) = (1280u32, 720u32);
    let mut group = c.benchmark_group("window_frame_1280x720");
    for n in [100usize, 1000] {
        let mut app = app_of(n, (w, h));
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
                black_box(one_frame(&mut app, &input, (&mut rgba, w, h), &mut out))
            })
        });
    }
    group.finish();
}

/// The same frame with the solve being watched at 100 segments (at most 8 ms):
/// step mode (N and Shift+N in turn, so the iteration shown changes every frame) with the
/// landscape on; and live with the landscape on, the target moving, so that every frame
/// solves, explains the solve again and samples a new landscape (128 x 128).
fn watched(c: &mut Criterion) {
    use ikchain::app::Key;
    let (w, h) = (1280u32, 720u32);
    let mut group = c.benchmark_group("window_frame_watched_1280x720");
    for stepping in [true, false] {
        let n = 100;
        let mut app = app_of(n, (w, h));
        let at = |k: u64| {
            let a = k as f64 * 0.02;
            Some(DVec2::new(640.0, 360.0) + 200.0 * DVec2::new(a.cos(), a.sin()))
        };
        for k in 0..30 {
            app.update(&Input {
                mouse: at(k),
                ..Input::default()
            });
        }
        let press = |k: Key, shift: bool| Input {
            mouse: at(30),
            shift,
            keys: vec![k],
            ..Input::default()
        };
        app.update(&press(Key::Char('e'), false));
        if stepping {
            app.update(&press(Key::Char('n'), false));
            assert!(app.stepping().is_some());
        }
        let mut rgba = vec![0u8; (w * h * 4) as usize];
        let mut out = vec![0u32; (w * h) as usize];
        let mut k = 30u64;
        let name = if stepping { "step_mode" } else { "live" };
        group.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
            b.iter(|| {
                k += 1;
                let input = if stepping {
                    press(Key::Char('n'), k.is_multiple_of(2))
                } else {
                    Input {
                        mouse: at(k),
                        ..Input::default()
                    }
                };
                black_box(one_frame(&mut app, &input, (&mut rgba, w, h), &mut out))
            })
        });
    }
    group.finish();
}

criterion_group!(benches, frame, watched);
criterion_main!(benches);
