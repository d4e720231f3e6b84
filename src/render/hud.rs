//! The HUD: a text panel (solver, segments, iterations, error, frame, stiffness legend) and a
//! small log-scale plot of the error over the last frames. Text comes from a bitmap font
//! carried by a crate (Noto Sans Mono), never a system font, so pictures match on every machine.

use super::explain::ExplainView;
use super::palette::*;
use super::text::{PAD, panel_color, panel_size, text_panel};
use super::text::{char_width, fill_rect, short, text};
use tiny_skia::{Color, Paint, PixmapMut, Transform};

use super::{Renderer, Rgb, ToColor, stiffness_color};
use crate::scene::{HISTORY, Scene};
use crate::solve::{LimitMode, SolverKind};

/// The HUD's last line: whether the solve converged and the frame; in step mode whether the
/// iteration shown is the last (and then whether the solve converged), or the start.
pub(super) fn status_line(
    converged: bool,
    view: Option<&ExplainView>,
    frame: u64,
) -> (Rgb, String) {
    let end = if converged {
        "converged"
    } else {
        "not converged"
    };
    match view {
        Some(v) if v.shown == 0 => (DIM, format!("the pose before the solve  frame {frame}")),
        Some(v) if v.shown < v.iterations.len() => (
            DIM,
            format!("not the last: N shows the next  frame {frame}"),
        ),
        Some(_) => (
            if converged { GOOD } else { BAD },
            format!("the last, {end}  frame {frame}"),
        ),
        None => (
            if converged { GOOD } else { BAD },
            format!("{end}  frame {frame}"),
        ),
    }
}

/// The HUD panel in the top-left corner; returns its right and bottom edges, pixels.
pub(super) fn panel(
    scene: &Scene,
    view: Option<&ExplainView>,
    pixmap: &mut PixmapMut,
) -> (i32, i32) {
    let report = scene.last_report();
    let chain = &scene.body();
    let max_stiff = chain
        .joints()
        .iter()
        .map(|j| j.stiffness)
        .fold(0.0f64, f64::max);
    let limits = match scene.params().limits {
        LimitMode::Hard => "hard limits",
        LimitMode::Soft => "soft limits",
    };
    let title = match scene.solver_kind() {
        SolverKind::Gradient => format!("gradient {}, {limits}", scene.params().mode.name()),
        // The other solvers always clamp to their limits.
        other => format!("{}, hard limits", other.name()),
    };
    let lines = [
        (TEXT, title),
        (
            DIM,
            format!(
                "segments {}  reach {:.0} px{}",
                chain.len(),
                chain.reach(),
                // A stretched path's factor (the first effector's, as the solve reported it).
                match report
                    .stretch
                    .first()
                    .copied()
                    .flatten()
                    .filter(|&f| f > 1.0)
                {
                    Some(f) => format!("  stretch {}", short(f)),
                    None => String::new(),
                }
            ),
        ),
        match view {
            // Step mode: the iteration shown, and the distance of the pose shown.
            Some(v) => (
                DIM,
                format!(
                    "iteration {} of {}  error {} px",
                    v.shown.min(v.iterations.len()),
                    v.iterations.len(),
                    short((chain.effector() - scene.target()).length())
                ),
            ),
            None => (
                DIM,
                format!(
                    "iterations {}  error {} px{}",
                    report.iterations,
                    short(report.error),
                    // With an angle goal, its difference too.
                    match report.angle_errors.first().copied().flatten() {
                        Some(a) => format!("  angle {} deg", short(a.to_degrees())),
                        None => String::new(),
                    }
                ),
            ),
        },
        status_line(report.converged, view, scene.frame()),
    ];
    let legend = max_stiff > 0.0;
    let (w, h) = panel_size(&lines, PAD, if legend { 26 } else { 0 }, legend as usize);
    let (right, bottom) = (4 + w, 4 + h);
    let y = text_panel(
        pixmap,
        4,
        4,
        &lines,
        PAD,
        if legend { 26 } else { 0 },
        legend as usize,
        panel_color(),
    );
    if legend {
        // "stiffness 0 [ramp] max"
        let cw = char_width();
        let label = "stiffness 0";
        text(pixmap, 4 + PAD, y, label, DIM);
        let x0 = 4 + PAD + cw * (label.len() as i32 + 1);
        let bar = cw * 8;
        for i in 0..bar {
            let s = max_stiff * i as f64 / (bar - 1) as f64;
            let c = stiffness_color(s);
            fill_rect(
                pixmap,
                (x0 + i) as f32,
                (y + 4) as f32,
                1.0,
                9.0,
                Color::from_rgba8(c.0, c.1, c.2, 255),
            );
        }
        let max_label = short(max_stiff);
        text(pixmap, x0 + bar + cw / 2, y, &max_label, DIM);
    }
    (right, bottom)
}

/// The error plot's size in output pixels (its bottom-left corner 4 px in).
pub(super) const PLOT_SIZE: (f32, f32) = (184.0, 64.0);

/// The error of the last frames, log scale from 1e-3 to 1e3 px, in the bottom-left corner;
/// a dashed line marks the tolerance.
pub(super) fn plot(r: &mut Renderer, scenes: &[Scene], pixmap: &mut PixmapMut) {
    let scene = &scenes[0];
    let (w, h) = PLOT_SIZE;
    let x0 = 4.0f32;
    let y0 = pixmap.height() as f32 - h - 4.0;
    if y0 < 0.0 || pixmap.width() as f32 <= w + 8.0 {
        return;
    }
    fill_rect(pixmap, x0, y0, w, h, panel_color());
    let inner = (x0 + 4.0, y0 + 18.0, w - 8.0, h - 22.0);
    text(pixmap, x0 as i32 + 4, y0 as i32 + 1, "error px, log", DIM);
    let to_y = |e: f64| {
        let l = e.max(1e-3).log10().clamp(-3.0, 3.0);
        inner.1 + inner.3 * (1.0 - ((l + 3.0) / 6.0) as f32)
    };
    // Decade ticks at 1e-3, 1, 1e3.
    for d in [1e-3, 1.0, 1e3] {
        fill_rect(
            pixmap,
            inner.0,
            to_y(d),
            inner.2,
            1.0,
            Color::from_rgba8(0x9a, 0xa0, 0xb0, 0x40),
        );
    }
    let tol = scene.params().tolerance;
    if tol > 0.0 {
        let y = to_y(tol);
        r.pb.move_to(inner.0, y);
        r.pb.line_to(inner.0 + inner.2, y);
        if let Some(path) = r.take_path() {
            let mut paint = Paint::default();
            paint.set_color(Color::from_rgba8(0xff, 0xd0, 0x60, 0xa0));
            let stroke = tiny_skia::Stroke {
                width: 1.0,
                dash: tiny_skia::StrokeDash::new(vec![3.0, 3.0], 0.0),
                ..Default::default()
            };
            pixmap.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
            r.give_back(path);
        }
    }
    for scene in scenes {
        let hist = scene.history();
        let color = if scenes.len() > 1 {
            super::solver_color(scene.solver_kind())
        } else {
            GOOD
        };
        if hist.len() >= 2 {
            let dx = inner.2 / (HISTORY - 1) as f32;
            let start = HISTORY - hist.len();
            for (k, &e) in hist.iter().enumerate() {
                let x = inner.0 + (start + k) as f32 * dx;
                let y = to_y(f64::from(e));
                if k == 0 {
                    r.pb.move_to(x, y);
                } else {
                    r.pb.line_to(x, y);
                }
            }
            if let Some(path) = r.take_path() {
                let mut paint = Paint::default();
                paint.set_color(color.color(1.0));
                paint.anti_alias = true;
                let stroke = tiny_skia::Stroke {
                    width: 1.2,
                    ..Default::default()
                };
                pixmap.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
                r.give_back(path);
            }
        }
    }
}

/// The comparison mode's panel: one line per solver, in its colour.
/// Returns its right and bottom edges, pixels.
pub(super) fn compare_panel(scenes: &[Scene], pixmap: &mut PixmapMut) -> (i32, i32) {
    let first = &scenes[0];
    let mut lines: Vec<(Rgb, String)> = Vec::with_capacity(scenes.len() + 2);
    lines.push((
        TEXT,
        format!(
            "{} solvers, one target  segments {}",
            scenes.len(),
            first.body().len()
        ),
    ));
    for s in scenes {
        let rep = s.last_report();
        lines.push((
            super::solver_color(s.solver_kind()),
            format!(
                "{:<w$} it {:<4} err {} px{}",
                s.solver_kind().name(),
                rep.iterations,
                short(rep.error),
                if rep.converged { "" } else { "  *" },
                w = SolverKind::NAME_WIDTH
            ),
        ));
    }
    // The legend only when a line carries the mark.
    let marked = scenes.iter().any(|s| !s.last_report().converged);
    lines.push((
        DIM,
        format!(
            "frame {}{}",
            first.frame(),
            if marked { "   * not converged" } else { "" }
        ),
    ));
    let (w, h) = panel_size(&lines, PAD, 0, 0);
    text_panel(pixmap, 4, 4, &lines, PAD, 0, 0, panel_color());
    (4 + w, 4 + h)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view(shown: usize, total: usize) -> (Vec<f64>, Vec<crate::solve::Iteration>, usize) {
        let it = crate::solve::Iteration {
            angles: vec![0.0],
            err: 1.0,
            error_px: 5.0,
            step: vec![0.1],
            lengths: Vec::new(),
            detail: crate::iterations::Detail::Ccd(crate::iterations::CcdDetail {
                turns: vec![],
                contributions: vec![],
                accelerated: false,
            }),
        };
        (vec![0.0], vec![it; total], shown)
    }

    /// Step mode's last line says which iteration is shown, never the final solve's state
    /// beside a caption of another iteration.
    #[test]
    fn the_status_line_follows_the_iteration_shown() {
        let status = |shown: usize, total: usize, converged: bool| {
            let (start, its, shown) = view(shown, total);
            let v = ExplainView {
                start: &start,
                iterations: &its,
                shown,
                kind: SolverKind::Ccd,
                selected: None,
                ghosts: true,
                explain: true,
                landscape: None,
            };
            status_line(converged, Some(&v), 7).1
        };
        assert_eq!(status(0, 3, true), "the pose before the solve  frame 7");
        assert_eq!(
            status(1, 3, true),
            "not the last: N shows the next  frame 7"
        );
        assert_eq!(status(3, 3, false), "the last, not converged  frame 7");
        assert_eq!(status(3, 3, true), "the last, converged  frame 7");
        assert_eq!(status_line(true, None, 7).1, "converged  frame 7");
    }
}
