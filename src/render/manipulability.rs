//! The manipulability ellipses (`Y` in the window, `input#manipulability` on the page,
//! `[style] manipulability` in a script): at each effector the velocities that joint speeds of
//! unit norm can give it ([`crate::Manipulability`]), drawn at [`ELLIPSE_SCALE`] radians, so
//! the ellipse is where the effector gets, to first order, for joint motions of that norm; its
//! major axis as a thin line. A panel in the bottom-right corner lists `s_min`, `s_max` and the
//! condition number. At a singularity (a straight path) the ellipse is a line.

use glam::DVec2;
use tiny_skia::PixmapMut;

use super::palette::{DIM, MANIPULABILITY, TEXT};
use super::text::{panel_color, panel_size, short, text_panel};
use super::{Frame, Renderer, ToColor};
use crate::scene::Scene;

/// The ellipse is drawn at this norm of joint motion, radians.
pub const ELLIPSE_SCALE: f64 = 0.1;
/// Segments of a drawn ellipse.
const SEGMENTS: usize = 64;
/// Effectors listed in the panel (a note says how many more).
const LISTED: usize = 6;

impl Renderer {
    /// Every effector's ellipse and major axis, in `scene`'s pose.
    pub(super) fn draw_manipulability(
        &mut self,
        scene: &Scene,
        Frame { ts, px, .. }: Frame,
        pixmap: &mut PixmapMut,
    ) {
        let all = scene.body().manipulability();
        for m in &all {
            let (a, b) = (m.sigma[0] * ELLIPSE_SCALE, m.sigma[1] * ELLIPSE_SCALE);
            let (u, v) = (m.axis, m.axis.perp());
            for k in 0..=SEGMENTS {
                let t = std::f64::consts::TAU * k as f64 / SEGMENTS as f64;
                let p = m.at + u * (a * t.cos()) + v * (b * t.sin());
                if k == 0 {
                    self.pb.move_to(p.x as f32, p.y as f32);
                } else {
                    self.pb.line_to(p.x as f32, p.y as f32);
                }
            }
        }
        self.stroke(pixmap, MANIPULABILITY.color(0.95), 1.6 * px, ts);
        for m in &all {
            let r = m.axis * (m.sigma[0] * ELLIPSE_SCALE);
            let (p, q): (DVec2, DVec2) = (m.at - r, m.at + r);
            self.pb.move_to(p.x as f32, p.y as f32);
            self.pb.line_to(q.x as f32, q.y as f32);
        }
        self.stroke(pixmap, MANIPULABILITY.color(0.45), 1.0 * px, ts);
    }
}

/// The panel's lines: per effector (by name when there are several), `s_min`, `s_max` and the
/// condition number.
fn lines(scene: &Scene) -> Vec<(super::Rgb, String)> {
    let body = scene.body();
    let all = body.manipulability();
    let several = all.len() > 1;
    let mut out = vec![(
        TEXT,
        format!("manipulability (ellipse at {ELLIPSE_SCALE} rad)"),
    )];
    for &e in body.user_order().iter().take(LISTED) {
        let m = all[e];
        let cond = m.condition();
        let cond = if cond.is_finite() {
            short(cond)
        } else {
            "inf (singular)".into()
        };
        let name = if several {
            format!("{}: ", body.effectors()[e].name)
        } else {
            String::new()
        };
        out.push((
            DIM,
            format!(
                "{name}sigma min {}  max {} px/rad  cond {cond}",
                short(m.sigma[1]),
                short(m.sigma[0])
            ),
        ));
    }
    if all.len() > LISTED {
        out.push((DIM, format!("and {} more", all.len() - LISTED)));
    }
    out
}

/// The panel in the bottom-right corner of the panels' layer (above the error plot, bottom
/// left, when the two would overlap).
pub(super) fn panel(scene: &Scene, plot: bool, pixmap: &mut PixmapMut) {
    let lines = lines(scene);
    let (w, h) = panel_size(&lines, 6, 0, 0);
    let x = (pixmap.width() as i32 - w - 4).max(4);
    let above_plot = plot && x < 4 + super::hud::PLOT_SIZE.0 as i32 + 4;
    let lift = if above_plot {
        super::hud::PLOT_SIZE.1 as i32 + 4
    } else {
        0
    };
    let y = pixmap.height() as i32 - h - 4 - lift;
    text_panel(pixmap, x, y, &lines, 6, 0, 0, panel_color());
}
