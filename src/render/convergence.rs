//! The bench's convergence plot drawn by the renderer itself (tiny-skia and the HUD's font),
//! for the web page, whose module cannot carry plotters' font: the median distance after each
//! iteration per solver, on a log scale, the tolerance dashed, each solver in its colour.

use tiny_skia::{Paint, PathBuilder, PixmapMut, Stroke, StrokeDash, Transform};

use super::ToColor;
use super::palette::{DIM, TEXT, solver_color};
use super::text::{char_width, fill_rect, text};
use crate::solve::SolverKind;
use crate::style::Style;

/// Draws `traces` (per solver, the median distance after iteration k, k from 0) into the whole
/// of `pixmap`, iterations 0 to `max_iterations` (longer traces are cut there) against a log
/// distance from the largest start down to a tenth of `tolerance`.
pub fn draw_convergence(
    pixmap: &mut PixmapMut,
    traces: &[(SolverKind, Vec<f64>)],
    tolerance: f64,
    max_iterations: usize,
) {
    let (w, h) = (pixmap.width() as f32, pixmap.height() as f32);
    pixmap.fill(Style::default().background.color(1.0));
    let cw = char_width() as f32;
    // The legend below the plot, in two columns.
    let rows = traces.len().div_ceil(2) as f32;
    let (left, right, top, bottom) = (cw * 4.0, 8.0, 22.0, 24.0 + 16.0 * rows);
    let (pw, ph) = (w - left - right, h - top - bottom);
    if pw < 20.0 || ph < 20.0 {
        return;
    }
    text(pixmap, 4, 2, "median distance to the target, px, log", DIM);
    let lo = (tolerance / 10.0).max(1e-12).log10();
    let hi = traces
        .iter()
        .filter_map(|(_, t)| t.first().copied())
        .fold(tolerance * 10.0, f64::max)
        .log10();
    let to_y = |d: f64| {
        let l = d.max(1e-300).log10().clamp(lo, hi);
        top + ph * (1.0 - ((l - lo) / (hi - lo)) as f32)
    };
    let n = max_iterations.max(1);
    let to_x = |k: usize| left + pw * (k.min(n) as f32 / n as f32);
    // Decades and their labels.
    let mut d = lo.ceil() as i32;
    while d as f64 <= hi {
        let y = to_y(10f64.powi(d));
        fill_rect(pixmap, left, y, pw, 1.0, DIM.color(0.25));
        text(pixmap, 2, y as i32 - 8, &format!("1e{d}"), DIM);
        d += 1;
    }
    fill_rect(pixmap, left, top + ph, pw, 1.0, DIM.color(0.6));
    text(pixmap, left as i32, (top + ph) as i32 + 4, "0", DIM);
    let last = format!("{n} iterations");
    text(
        pixmap,
        (left + pw) as i32 - last.len() as i32 * cw as i32,
        (top + ph) as i32 + 4,
        &last,
        DIM,
    );
    // The tolerance, dashed.
    let mut pb = PathBuilder::new();
    let yt = to_y(tolerance);
    pb.move_to(left, yt);
    pb.line_to(left + pw, yt);
    if let Some(path) = pb.finish() {
        let mut paint = Paint::default();
        paint.set_color(super::palette::AT_LIMIT.color(0.8));
        let stroke = Stroke {
            width: 1.0,
            dash: StrokeDash::new(vec![4.0, 3.0], 0.0),
            ..Default::default()
        };
        pixmap.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
    }
    for (i, (kind, trace)) in traces.iter().enumerate() {
        let color = solver_color(*kind);
        let mut pb = PathBuilder::new();
        for (k, &d) in trace.iter().enumerate().take(n + 1) {
            let (x, y) = (to_x(k), to_y(d));
            if k == 0 {
                pb.move_to(x, y);
            } else {
                pb.line_to(x, y);
            }
        }
        if trace.len() == 1 {
            pb.line_to(to_x(1), to_y(trace[0]));
        }
        if let Some(path) = pb.finish() {
            let mut paint = Paint::default();
            paint.set_color(color.color(1.0));
            paint.anti_alias = true;
            let stroke = Stroke {
                width: 1.5,
                ..Default::default()
            };
            pixmap.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
        }
        let y = top as i32 + 2 + 16 * i as i32;
        fill_rect(
            pixmap,
            w - right + 8.0,
            y as f32 + 7.0,
            12.0,
            2.0,
            color.color(1.0),
        );
        text(pixmap, (w - right) as i32 + 24, y, kind.name(), TEXT);
    }
}
