//! The feasible bench's plot (`ikchain bench --feasible --plot`): per method, its success rate
//! without restarts and with them, two bars side by side on a 0 to 100% axis, each with its
//! rate written above it, in the method's colour of the comparison mode (faint without
//! restarts). Drawn by the renderer itself, as the convergence plot is.

use tiny_skia::PixmapMut;

use super::ToColor;
use super::palette::{DIM, TEXT, solver_color};
use super::text::{LINE_HEIGHT, char_width, fill_rect, text};
use crate::solve::SolverKind;
use crate::style::Style;

/// The opacity of a bar without restarts.
const FAINT: f32 = 0.4;

/// Draws `bars` (per solver: the success rate without restarts, then with `restarts`, each 0
/// to 1) into the whole of `pixmap`, under `title`.
pub fn draw_success_bars(
    pixmap: &mut PixmapMut,
    bars: &[(SolverKind, f64, f64)],
    restarts: usize,
    title: &str,
) {
    let (w, h) = (pixmap.width() as f32, pixmap.height() as f32);
    pixmap.fill(Style::default().background.color(1.0));
    let cw = char_width() as f32;
    let line = LINE_HEIGHT as f32;
    text(pixmap, 4, 2, title, DIM);
    let (left, right, top) = (cw * 5.0 + 8.0, cw * 2.0, 2.0 * line + 12.0);
    // Below the axis: two lines of names, a gap and the legend's line.
    let bottom = 4.0 * line + 16.0;
    let (pw, ph) = (w - left - right, h - top - bottom);
    if pw < 40.0 || ph < 40.0 || bars.is_empty() {
        return;
    }
    let to_y = |rate: f64| top + ph * (1.0 - rate.clamp(0.0, 1.0) as f32);
    for k in 0..=10 {
        let y = to_y(k as f64 / 10.0);
        fill_rect(
            pixmap,
            left,
            y,
            pw,
            1.0,
            DIM.color(if k == 10 { 0.4 } else { 0.2 }),
        );
        let label = format!("{}%", k * 10);
        let x = left as i32 - 4 - label.len() as i32 * cw as i32;
        text(pixmap, x, y as i32 - 8, &label, DIM);
    }
    let axis = to_y(0.0);
    fill_rect(pixmap, left, top, 1.0, ph, DIM.color(0.6));
    fill_rect(pixmap, left, axis, pw, 1.0, DIM.color(0.6));
    let group = pw / bars.len() as f32;
    let bar = (group * 0.36).min(cw * 7.0);
    for (i, &(kind, without, with)) in bars.iter().enumerate() {
        let colour = solver_color(kind);
        let mid = left + group * (i as f32 + 0.5);
        for (x, rate, alpha) in [(mid - bar - 1.0, without, FAINT), (mid + 1.0, with, 1.0)] {
            let y = to_y(rate);
            fill_rect(pixmap, x, y, bar, axis - y, colour.color(alpha));
            let label = format!("{:.1}", 100.0 * rate);
            let lx = x + bar / 2.0 - label.len() as f32 * cw / 2.0;
            text(pixmap, lx as i32, (y - line) as i32, &label, TEXT);
        }
        // The name below, split at its hyphen when it is wider than the group.
        let name = kind.name();
        let lines: Vec<&str> = if name.len() as f32 * cw > group - 4.0 {
            name.splitn(2, '-').collect()
        } else {
            vec![name]
        };
        for (k, part) in lines.iter().enumerate() {
            let x = mid - part.len() as f32 * cw / 2.0;
            text(
                pixmap,
                x as i32,
                (axis + 5.0 + k as f32 * line) as i32,
                part,
                TEXT,
            );
        }
    }
    // The legend: a faint block for no restarts, a full one for the restarts.
    let y = (h - line - 4.0) as i32;
    let legend = [
        ("no restarts".to_string(), FAINT),
        (format!("{restarts} restarts"), 1.0),
    ];
    let mut x = left;
    for (name, alpha) in legend {
        fill_rect(
            pixmap,
            x,
            y as f32 + 3.0,
            2.0 * cw,
            line - 6.0,
            TEXT.color(alpha),
        );
        text(pixmap, (x + 3.0 * cw) as i32, y, &name, TEXT);
        x += cw * (name.len() as f32 + 6.0);
    }
    text(
        pixmap,
        x as i32,
        y,
        "(the percentage of targets reached, above each bar)",
        DIM,
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each bar's height is its rate: walking up each bar's middle column from the axis, the
    /// bar with restarts (90%) ends higher than the one without (50%), each near its rate.
    #[test]
    fn each_bar_is_as_tall_as_its_rate() {
        let (w, h) = (480usize, 300usize);
        let mut rgba = vec![0u8; w * h * 4];
        let mut pm = PixmapMut::from_bytes(&mut rgba, w as u32, h as u32).unwrap();
        draw_success_bars(&mut pm, &[(SolverKind::Ccd, 0.5, 0.9)], 8, "title");
        let px = |x: usize, y: usize| &rgba[(y * w + x) * 4..][..3];
        let bg = px(w - 1, h / 2).to_vec();
        let cw = char_width() as f32;
        let line = LINE_HEIGHT as f32;
        let (left, top) = (cw * 5.0 + 8.0, 2.0 * line + 12.0);
        let (pw, ph) = (
            w as f32 - left - cw * 2.0,
            h as f32 - top - 4.0 * line - 16.0,
        );
        let axis = (top + ph) as usize;
        let bar = (pw * 0.36).min(cw * 7.0);
        let mid = left + pw / 2.0;
        let top_of = |x: f32| {
            let x = x as usize;
            (0..axis - 1).rev().find(|&y| px(x, y) == &bg[..]).unwrap() + 1
        };
        let faint = top_of(mid - bar / 2.0 - 1.0);
        let full = top_of(mid + bar / 2.0 + 1.0);
        let expect = |rate: f32| top + ph * (1.0 - rate);
        assert!(
            (faint as f32 - expect(0.5)).abs() <= 2.0,
            "50% bar top at {faint}"
        );
        assert!(
            (full as f32 - expect(0.9)).abs() <= 2.0,
            "90% bar top at {full}"
        );
        let super::super::Rgb(r, g, b) = solver_color(SolverKind::Ccd);
        assert_eq!(px((mid + bar / 2.0) as usize, axis - 3), &[r, g, b]);
    }
}
