//! What only the live window shows over the scene: the selected joint's ring, a panel with
//! frames per second, the solve's time, `d`, `g`, the iteration limit, the recording and the
//! selected joint, the status line, and the help overlay. The app hands over plain data
//! ([`LiveView`]); the drawing, with the HUD's colours and text, is here.

use super::palette::*;
use glam::DVec2;
use tiny_skia::PixmapMut;

use super::{Fit, Rgb, ToColor, panel_color, panel_size, solver_color, text_panel};
use crate::model::Joint;
use crate::solve::{SolveParams, SolverKind};

/// The selected joint, as the live panel shows it.
#[derive(Debug, Clone, Copy)]
pub struct SelectedJoint {
    /// Its index, from 0 at the base.
    pub index: usize,
    /// Where it is, scene pixels.
    pub position: DVec2,
    /// The joint (length, stiffness).
    pub joint: Joint,
    /// Its limits in degrees, as the user set them.
    pub limits_deg: Option<(f64, f64)>,
}

/// The live state to show, as plain data.
#[derive(Debug, Clone)]
pub struct LiveView<'a> {
    /// The scene's canvas.
    pub canvas: (u32, u32),
    /// The HUD panel's right and bottom edges ([`crate::render::Renderer::hud_box`]): where
    /// the live panel would overlap it, it goes below.
    pub hud: (i32, i32),
    /// The selected joint.
    pub selected: Option<SelectedJoint>,
    /// Frames per second of the window.
    pub fps: f64,
    /// The last solve's time, microseconds (with a coarse clock: the mean of the last frames).
    pub solve_micros: f64,
    /// The shell's clock resolution, microseconds; 0 when it is finer than a solve.
    pub clock_us: f64,
    /// Frames the means cover (with a coarse clock).
    pub mean_frames: usize,
    /// In the comparison mode, each solver's time, microseconds.
    pub compare_micros: Vec<(SolverKind, f64)>,
    /// The solver's parameters.
    pub params: SolveParams,
    /// The probe in degrees, as the user set it.
    pub probe_deg: f64,
    /// Frames recorded so far, when a recording runs.
    pub recording: Option<usize>,
    /// Solving is paused.
    pub paused: bool,
    /// The status line.
    pub message: Option<&'a str>,
    /// The help overlay's lines, when it is shown.
    pub help: Option<Vec<&'a str>>,
}

/// A solve time: whole microseconds with a fine clock (`clock_us` 0); with a coarse one the
/// mean with a decimal, or below the clock's resolution when every frame read 0.
fn micros(us: f64, clock_us: f64) -> String {
    if clock_us <= 0.0 {
        format!("{us:.0} us")
    } else if us <= 0.0 {
        format!("< {clock_us} us")
    } else {
        format!("{us:.1} us")
    }
}

/// Draws the live layer over the scene already in `pixmap`.
pub fn draw_live(pixmap: &mut PixmapMut, v: &LiveView) {
    let fit = Fit::new(v.canvas, (pixmap.width(), pixmap.height()));
    if let Some(sel) = v.selected {
        ring(pixmap, fit.to_out(sel.position), 10.0, HIGHLIGHT);
    }
    let mut lines: Vec<(Rgb, String)> = Vec::new();
    lines.push((
        DIM,
        format!(
            "{:.0} fps  solve {}",
            v.fps,
            micros(v.solve_micros, v.clock_us)
        ),
    ));
    for (k, t) in &v.compare_micros {
        lines.push((
            solver_color(*k),
            format!(
                "{:<w$} {:>10}",
                k.name(),
                micros(*t, v.clock_us),
                w = SolverKind::NAME_WIDTH
            ),
        ));
    }
    if v.clock_us > 0.0 {
        lines.push((
            DIM,
            format!(
                "times: means of {} frames (clock {} us)",
                v.mean_frames, v.clock_us
            ),
        ));
    }
    let p = v.params;
    lines.push((
        DIM,
        format!(
            "d {} px  g {} deg  max {}",
            p.tolerance, v.probe_deg, p.max_iterations
        ),
    ));
    if let Some(n) = v.recording {
        lines.push((RECORDING, format!("REC {n} frames")));
    }
    if v.paused {
        lines.push((HIGHLIGHT, "paused (Space)".into()));
    }
    if let Some(SelectedJoint {
        index: i,
        joint: j,
        limits_deg,
        ..
    }) = v.selected
    {
        let lim = match limits_deg {
            Some((a, b)) => format!("{a:.0}..{b:.0}"),
            None => "free".into(),
        };
        let slide = j.slide.map_or(String::new(), |s| {
            format!("  slides {:.0}..{:.0}", s.min, s.max)
        });
        lines.push((
            HIGHLIGHT,
            format!(
                "joint {i}: {:.1} px  {lim}  stiff {}{slide}",
                j.length, j.stiffness
            ),
        ));
    }
    if let Some(m) = v.message {
        lines.push((TEXT, m.to_string()));
    }
    lines.push((DIM, "H: help".into()));
    let (w, _) = panel_size(&lines, 6, 0, 0);
    let x = pixmap.width() as i32 - w - 4;
    let y = if x < v.hud.0 + 4 { v.hud.1 + 4 } else { 4 };
    text_panel(pixmap, x, y, &lines, 6, 0, 0, panel_color());
    if let Some(help) = &v.help {
        let help: Vec<(Rgb, String)> = help.iter().map(|s| (TEXT, help_line(s))).collect();
        let (w, h) = panel_size(&help, 12, 0, 0);
        let x = (pixmap.width() as i32 - w) / 2;
        let y = ((pixmap.height() as i32 - h) / 2).max(0);
        text_panel(pixmap, x, y, &help, 12, 0, 0, panel_color());
    }
}

/// A help line `KEY  what it does` with the key in a column of its own, wide enough for the
/// longest key (`Left/Right`, `Shift+click`), so no key runs into its text.
pub(crate) fn help_line(s: &str) -> String {
    const KEY_COLUMN: usize = 13;
    let (key, what) = match s.find("  ") {
        Some(i) => (&s[..i], s[i..].trim_start()),
        None => s.split_once(' ').unwrap_or((s, "")),
    };
    if what.is_empty() {
        return key.to_string();
    }
    format!("{key:<KEY_COLUMN$}{what}")
}

fn ring(pixmap: &mut PixmapMut, c: DVec2, r: f32, color: Rgb) {
    let Some(path) = tiny_skia::PathBuilder::from_circle(c.x as f32, c.y as f32, r) else {
        return;
    };
    let mut paint = tiny_skia::Paint::default();
    paint.set_color(color.color(1.0));
    paint.anti_alias = true;
    let stroke = tiny_skia::Stroke {
        width: 2.0,
        ..Default::default()
    };
    pixmap.stroke_path(
        &path,
        &paint,
        &stroke,
        tiny_skia::Transform::identity(),
        None,
    );
}

#[cfg(all(test, feature = "app"))]
mod tests {
    /// The live panel keeps clear of a HUD it would overlap: beside a narrow HUD it stays at
    /// the top, beside a wide one it goes below.
    #[test]
    fn the_live_panel_goes_below_a_hud_it_would_overlap() {
        let top_of_panel = |hud: (i32, i32)| {
            let (w, h) = (640u32, 480u32);
            let mut rgba = vec![0u8; (w * h * 4) as usize];
            let mut pm = super::PixmapMut::from_bytes(&mut rgba, w, h).unwrap();
            let view = super::LiveView {
                canvas: (w, h),
                hud,
                selected: None,
                fps: 60.0,
                solve_micros: 10.0,
                clock_us: 0.0,
                mean_frames: 60,
                compare_micros: Vec::new(),
                params: crate::solve::SolveParams::default(),
                probe_deg: 0.5,
                recording: None,
                paused: false,
                message: Some("a message long enough to make the panel wide"),
                help: None,
            };
            super::draw_live(&mut pm, &view);
            // The first row painted at the right edge's column of the panel.
            let x = (w - 10) as usize;
            (0..h as usize).find(|&y| rgba[(y * w as usize + x) * 4 + 3] != 0)
        };
        assert_eq!(top_of_panel((0, 0)), Some(4));
        assert_eq!(top_of_panel((200, 150)), Some(4), "no overlap: it stays");
        assert_eq!(
            top_of_panel((400, 150)),
            Some(154),
            "overlap: below the HUD"
        );
    }

    #[test]
    fn every_help_key_has_its_own_column() {
        assert_eq!(
            super::help_line("Up/Down selected segment"),
            "Up/Down      selected segment"
        );
        assert_eq!(
            super::help_line("Shift+click an effector: pin"),
            "Shift+click  an effector: pin"
        );
        assert_eq!(
            super::help_line("R       reset the pose"),
            "R            reset the pose"
        );
        assert_eq!(super::help_line(""), "");
    }
}
