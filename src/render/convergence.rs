//! The bench's convergence plot, one code for `ikchain bench --plot` and the web page: the
//! median distance after each iteration per solver, on a log scale, the tolerance dashed and
//! named on its line, medians below the axis crossed on it, the iterations ticked, and a
//! legend below the plot, each solver in its colour of the comparison mode. Drawn by the
//! renderer itself (tiny-skia and the HUD's bitmap font): plotters, which drew the command
//! line's plot before, brings wasm-bindgen's imports and a font measured by the browser into
//! a module the page loads without either.

use tiny_skia::{Paint, PathBuilder, PixmapMut, Stroke, StrokeDash, Transform};

use super::palette::{AT_LIMIT, DIM, TEXT, solver_color};
use super::text::{LINE_HEIGHT, char_width, fill_rect, text};
use super::{Rgb, ToColor};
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
    let line = LINE_HEIGHT as f32;
    let n = max_iterations.max(1);
    let lo = (tolerance / 10.0).max(1e-12).log10();
    let hi = traces
        .iter()
        .filter_map(|(_, t)| t.first().copied())
        .fold(tolerance * 10.0, f64::max)
        .log10();
    let below = |d: f64| d.log10() < lo;
    let crossed = traces
        .iter()
        .any(|(_, t)| t.iter().take(n + 1).any(|&d| below(d)));
    // The legend below the plot: the tolerance, the crosses, then the solvers, set as words
    // are, a line filled before the next.
    let mut entries: Vec<(Mark, String)> = vec![(Mark::Dash, format!("tolerance {tolerance} px"))];
    if crossed {
        let bottom = crate::Num(10f64.powf(lo));
        entries.push((Mark::Cross(TEXT), format!("below {bottom} px")));
    }
    entries.extend(
        traces
            .iter()
            .map(|(k, _)| (Mark::Line(solver_color(*k)), k.name().to_string())),
    );
    let mut places = Vec::with_capacity(entries.len());
    let (mut x, mut row) = (4.0, 0.0);
    for (_, name) in &entries {
        let wide = cw * (name.len() as f32 + 5.0);
        if x > 4.0 && x + wide > w {
            (x, row) = (4.0, row + 1.0);
        }
        places.push((x, row));
        x += wide;
    }
    let rows = row + 1.0;
    let labels = cw * 6.0;
    let (left, right, top) = (labels + 6.0, cw * 2.0, line + 8.0);
    let bottom = 2.0 * line + 14.0 + line * rows;
    let (pw, ph) = (w - left - right, h - top - bottom);
    if pw < 20.0 || ph < 20.0 {
        return;
    }
    text(pixmap, 4, 2, "median distance to the target, px (log)", DIM);
    let to_y = |d: f64| {
        let l = d.max(1e-300).log10().clamp(lo, hi);
        top + ph * (1.0 - ((l - lo) / (hi - lo)) as f32)
    };
    let to_x = |k: usize| left + pw * (k.min(n) as f32 / n as f32);
    // Decades and their labels.
    let mut d = lo.ceil() as i32;
    while d as f64 <= hi {
        let y = to_y(10f64.powi(d));
        fill_rect(pixmap, left, y, pw, 1.0, DIM.color(0.25));
        let label = format!("1e{d}");
        let x = left as i32 - 4 - label.len() as i32 * cw as i32;
        text(pixmap, x, y as i32 - 8, &label, DIM);
        d += 1;
    }
    // The iterations: ticks at a round step, at most one label per eight characters.
    let axis = top + ph;
    fill_rect(pixmap, left, axis, pw, 1.0, DIM.color(0.6));
    fill_rect(pixmap, left, top, 1.0, ph, DIM.color(0.6));
    let fit = (pw / (cw * 8.0)).max(1.0) as usize;
    let step = [1, 2, 5, 10, 20, 25, 50, 100, 200, 500, 1000, 2000, 5000]
        .into_iter()
        .find(|s| n / s <= fit)
        .unwrap_or(n);
    for k in (0..=n).step_by(step) {
        let x = to_x(k);
        fill_rect(pixmap, x, top, 1.0, ph, DIM.color(0.1));
        fill_rect(pixmap, x, axis, 1.0, 4.0, DIM.color(0.6));
        let label = k.to_string();
        let half = (label.len() as f32 * cw / 2.0) as i32;
        text(pixmap, x as i32 - half, axis as i32 + 5, &label, DIM);
    }
    let desc = "iteration";
    let half = (desc.len() as f32 * cw / 2.0) as i32;
    text(
        pixmap,
        (left + pw / 2.0) as i32 - half,
        (axis + line + 6.0) as i32,
        desc,
        DIM,
    );
    // The tolerance, dashed and named on its line.
    let yt = to_y(tolerance);
    dash(pixmap, (left, yt), (left + pw, yt));
    let name = &entries[0].1;
    let x = left + pw - (name.len() as f32 + 1.0) * cw;
    text(pixmap, x as i32, yt as i32 - LINE_HEIGHT, name, AT_LIMIT);
    for (kind, trace) in traces {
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
        stroke(pixmap, pb, color, 1.5);
        let mut pb = PathBuilder::new();
        for (k, _) in trace
            .iter()
            .enumerate()
            .take(n + 1)
            .filter(|(_, d)| below(**d))
        {
            cross(&mut pb, to_x(k), axis, 3.0);
        }
        stroke(pixmap, pb, color, 1.2);
    }
    // The legend.
    let y0 = axis + 2.0 * line + 10.0;
    for ((mark, name), (x, row)) in entries.iter().zip(places) {
        let y = y0 + row * line;
        let mid = (y + line / 2.0).round() - 1.0;
        match *mark {
            Mark::Dash => dash(pixmap, (x, mid), (x + 2.0 * cw, mid)),
            Mark::Line(colour) => {
                fill_rect(pixmap, x, mid - 1.0, 2.0 * cw, 2.0, colour.color(1.0));
            }
            Mark::Cross(colour) => {
                let mut pb = PathBuilder::new();
                cross(&mut pb, x + cw, mid, 3.0);
                stroke(pixmap, pb, colour, 1.2);
            }
        }
        text(pixmap, (x + 3.0 * cw) as i32, y as i32, name, TEXT);
    }
}

/// A legend entry's mark.
#[derive(Clone, Copy)]
enum Mark {
    /// The tolerance's dash.
    Dash,
    /// A solver's line.
    Line(Rgb),
    /// The cross of a median below the axis.
    Cross(Rgb),
}

/// An x of half-size `r` at `(x, y)`, added to `pb`.
fn cross(pb: &mut PathBuilder, x: f32, y: f32, r: f32) {
    pb.move_to(x - r, y - r);
    pb.line_to(x + r, y + r);
    pb.move_to(x - r, y + r);
    pb.line_to(x + r, y - r);
}

fn stroke(pixmap: &mut PixmapMut, pb: PathBuilder, color: Rgb, width: f32) {
    if let Some(path) = pb.finish() {
        let mut paint = Paint::default();
        paint.set_color(color.color(1.0));
        paint.anti_alias = true;
        let stroke = Stroke {
            width,
            ..Default::default()
        };
        pixmap.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
    }
}

/// The tolerance's dashed line from `a` to `b`.
fn dash(pixmap: &mut PixmapMut, a: (f32, f32), b: (f32, f32)) {
    let mut pb = PathBuilder::new();
    pb.move_to(a.0, a.1);
    pb.line_to(b.0, b.1);
    if let Some(path) = pb.finish() {
        let mut paint = Paint::default();
        paint.set_color(AT_LIMIT.color(0.8));
        let stroke = Stroke {
            width: 1.0,
            dash: StrokeDash::new(vec![4.0, 3.0], 0.0),
            ..Default::default()
        };
        pixmap.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The page's plot (300 x 260): every solver's colour is in its legend, below the axis.
    #[test]
    fn every_solver_is_in_the_legend_of_a_small_plot() {
        let (w, h) = (300u32, 260u32);
        let mut rgba = vec![0u8; (w * h * 4) as usize];
        let traces: Vec<(SolverKind, Vec<f64>)> = SolverKind::ALL
            .iter()
            .enumerate()
            .map(|(i, &k)| {
                (
                    k,
                    (0..30)
                        .map(|j| 500.0 / (1.0 + (i * j) as f64).powi(3))
                        .collect(),
                )
            })
            .collect();
        let mut pm = PixmapMut::from_bytes(&mut rgba, w, h).unwrap();
        draw_convergence(&mut pm, &traces, 1e-3, 29);
        let legend_top = (h as f32 * 0.55) as usize;
        for &k in SolverKind::ALL {
            let Rgb(r, g, b) = solver_color(k);
            let found = rgba
                .chunks_exact(4)
                .enumerate()
                .any(|(i, p)| i / w as usize > legend_top && p[..3] == [r, g, b]);
            assert!(found, "{} is not in the legend", k.name());
        }
    }
}
