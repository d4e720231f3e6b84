//! What the renderer draws around every body (`body.rs` draws the bones): the targets, a
//! crosshair each in its effector's colour with its name beside it when the HUD is on; the
//! HUD listing each effector's error; and the sprites that stamp a large skeleton's discs
//! and crosshairs.

#![allow(clippy::needless_range_loop)] // parallel per-bone arrays (start, tip, joints)

use super::palette::*;
use tiny_skia::{PixmapMut, Transform};

use super::body::Look;
use super::hud;
use super::text::{self, fill_rect, short, text};
use super::{Renderer, Rgb, ToColor, solver_color};
use crate::scene::Scene;
use crate::solve::LimitMode;

/// Above this many discs (joints, effectors, targets) a skeleton's discs and crosshairs are
/// stamped from pre-drawn sprites at whole output pixels instead of being filled as paths:
/// the same look within half a pixel, at a fraction of the cost. Smaller skeletons (every
/// golden) are drawn exactly.
pub(super) const SPRITES_ABOVE: usize = 64;

/// Pre-drawn shapes, by kind, colour and size (output pixels).
#[derive(Debug, Default)]
pub(super) struct Sprites {
    cache: Vec<((u8, u32, u32), tiny_skia::Pixmap)>,
}

impl Sprites {
    /// The sprite of `kind` (0 a disc of radius `r`, 1 a crosshair) in `colour` (output px).
    fn get(&mut self, kind: u8, colour: Rgb, alpha: f32, r: f32) -> Option<&tiny_skia::Pixmap> {
        let rgba = u32::from_be_bytes([colour.0, colour.1, colour.2, (alpha * 255.0) as u8]);
        let key = (kind, rgba, (r * 16.0).round() as u32);
        if let Some(i) = self.cache.iter().position(|(k, _)| *k == key) {
            return Some(&self.cache[i].1);
        }
        let reach = if kind == 0 { r } else { 11.0 };
        let side = (2.0 * reach + 4.0).ceil() as u32 | 1;
        let mut pm = tiny_skia::Pixmap::new(side, side)?;
        let c = side as f32 / 2.0;
        let mut pb = tiny_skia::PathBuilder::new();
        let mut paint = tiny_skia::Paint::default();
        paint.set_color(colour.color(alpha));
        paint.anti_alias = true;
        if kind == 0 {
            pb.push_circle(c, c, r);
            let path = pb.finish()?;
            pm.fill_path(
                &path,
                &paint,
                tiny_skia::FillRule::Winding,
                Transform::identity(),
                None,
            );
        } else {
            pb.push_circle(c, c, 7.0);
            for (a, b) in [(-11.0, -3.0), (3.0, 11.0)] {
                pb.move_to(c + a, c);
                pb.line_to(c + b, c);
                pb.move_to(c, c + a);
                pb.line_to(c, c + b);
            }
            let path = pb.finish()?;
            let stroke = tiny_skia::Stroke {
                width: 1.6,
                line_cap: tiny_skia::LineCap::Round,
                ..Default::default()
            };
            pm.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
        }
        self.cache.push((key, pm));
        self.cache.last().map(|(_, p)| p)
    }
}

/// Stamps sprite `kind` centred at output point `o`.
pub(super) fn stamp(
    r: &mut Renderer,
    pixmap: &mut PixmapMut,
    (kind, colour, alpha, size): (u8, Rgb, f32, f32),
    o: glam::DVec2,
) {
    if let Some(sp) = r.sprites.get(kind, colour, alpha, size) {
        let half = (sp.width() / 2) as i32;
        pixmap.draw_pixmap(
            o.x.round() as i32 - half,
            o.y.round() as i32 - half,
            sp.as_ref(),
            &tiny_skia::PixmapPaint::default(),
            Transform::identity(),
            None,
        );
    }
}

impl Renderer {
    /// The targets: a crosshair each in its effector's colour, its name beside it when the
    /// HUD is on, and over them the solver's view of the iteration shown. A chain's look: its
    /// one target (where the effector is before the first solve), unnamed.
    pub(super) fn draw_targets(
        &mut self,
        first: &Scene,
        look: Look,
        view: Option<&super::ExplainView>,
        frame: super::Frame,
        pixmap: &mut PixmapMut,
    ) {
        let super::Frame { fit, ts, px } = frame;
        let sk = first.body();
        let one = [Some(first.target())];
        let targets = if look.numbered {
            &one[..]
        } else {
            first.targets()
        };
        // Poles: a diamond each, a thin line to the middle joint of its effector's path.
        let order = sk.user_order();
        for (k, &e) in order.iter().enumerate() {
            let Some(pole) = sk.effectors()[e].pole else {
                continue;
            };
            let mut path: Vec<usize> =
                std::iter::successors(Some(sk.effectors()[e].bone), |&c| sk.parents()[c]).collect();
            path.reverse();
            let (start, _) = sk.bone_positions();
            let middle = start[path[path.len() / 2]];
            let colour = if look.numbered {
                super::palette::POLE
            } else {
                effector_color(k)
            };
            self.pb.move_to(pole.x as f32, pole.y as f32);
            self.pb.line_to(middle.x as f32, middle.y as f32);
            self.stroke(pixmap, colour.color(0.45), 1.0 * px, ts);
            let (x, y, r) = (pole.x as f32, pole.y as f32, 6.0 * px);
            self.pb.move_to(x, y - r);
            self.pb.line_to(x + r, y);
            self.pb.line_to(x, y + r);
            self.pb.line_to(x - r, y);
            self.pb.close();
            self.stroke(pixmap, colour.color(1.0), 1.6 * px, ts);
        }
        // Targets: a crosshair each, in its effector's colour (one stroke per colour).
        let sprites = !look.numbered && sk.len() + order.len() > SPRITES_ABOVE;
        if sprites {
            for (k, &e) in order.iter().enumerate() {
                if let Some(t) = targets.get(e).copied().flatten() {
                    stamp(
                        self,
                        pixmap,
                        (1, effector_color(k), 1.0, 11.0),
                        fit.to_out(t),
                    );
                }
            }
        }
        for colour in 0..EFFECTOR_PALETTE.len().min(order.len()) {
            if sprites {
                break;
            }
            for &e in order.iter().skip(colour).step_by(EFFECTOR_PALETTE.len()) {
                let Some(t) = targets.get(e).copied().flatten() else {
                    continue;
                };
                match first.angles().get(e).copied().flatten() {
                    Some(a) => self.angle_target(t, a, px),
                    None => self.crosshair(t, px),
                }
            }
            self.stroke(pixmap, effector_color(colour).color(1.0), 1.6 * px, ts);
        }
        for (k, &e) in order.iter().enumerate() {
            let Some(t) = targets.get(e).copied().flatten() else {
                continue;
            };
            if self.style.hud && !look.numbered {
                let o = fit.to_out(t);
                text(
                    pixmap,
                    o.x as i32 + 10,
                    o.y as i32 - 20,
                    &sk.effectors()[e].name,
                    effector_color(k),
                );
            }
        }
        match view {
            Some(v) if look.numbered => self.draw_explain(sk, first.target(), v, frame, pixmap),
            Some(v) => self.draw_skeleton_explain(sk, targets, v, frame, pixmap),
            None => {}
        }
    }
}

/// Whether effector `e`'s target lies beyond what the bones from the base to it can reach
/// (their summed length).
fn out_of_reach(scene: &Scene, e: usize) -> bool {
    let sk = scene.body();
    let Some(t) = scene.targets().get(e).copied().flatten() else {
        return false;
    };
    let path = sk.path_length(sk.effectors()[e].bone);
    (t - sk.base()).length() > path * (1.0 + 1e-9)
}

/// The HUD's effector lines (name, error), in the order a user reads them: the active effector
/// first (saying so, and "out of reach" when its target is beyond its bones), then those
/// with a target (pinned) in `effectors` order, up to [`HUD_EFFECTORS`] lines in all, then
/// "and N more" for those left out and "N free" for those without a target. Each line's
/// colour index is the effector's place in `effectors` order.
/// `posed`: the body is in a pose of the solve other than its end (step mode), so each
/// distance is measured on it, not taken from the last report.
pub(super) fn effector_lines(scene: &Scene, posed: bool) -> Vec<(Option<usize>, String)> {
    let sk = scene.body();
    let mut report = scene.last_report().clone();
    if posed {
        let tips = sk.effector_positions();
        for (e, err) in report.errors.iter_mut().enumerate() {
            if let (Some(d), Some(t)) = (err.as_mut(), scene.targets().get(e).copied().flatten()) {
                *d = (tips[e] - t).length();
            }
        }
    }
    let r = &report;
    let order = sk.user_order();
    let active = scene.active();
    let mut shown: Vec<usize> = Vec::new();
    if let Some(a) = active.filter(|a| order.contains(a)) {
        shown.push(a);
    }
    let pinned: Vec<usize> = order
        .iter()
        .copied()
        .filter(|&e| Some(e) != active && r.errors.get(e).copied().flatten().is_some())
        .collect();
    let free = order.len() - pinned.len() - shown.len();
    let mut lines = Vec::new();
    let place = |e: usize| order.iter().position(|&o| o == e);
    for &e in shown
        .iter()
        .chain(pinned.iter().take(HUD_EFFECTORS - shown.len()))
    {
        let name = &sk.effectors()[e].name;
        let mut line = match r.errors.get(e).copied().flatten() {
            Some(d) => format!("{name}  {} px", short(d)),
            None => format!("{name}  free"),
        };
        if Some(e) == active {
            line.push_str("  active");
            if out_of_reach(scene, e) {
                line.push_str(", out of reach");
            }
        }
        lines.push((place(e), line));
    }
    let listed = lines.len();
    let rest: Vec<usize> = pinned.iter().copied().skip(listed - shown.len()).collect();
    if !rest.is_empty() {
        let worst = rest
            .iter()
            .filter_map(|&e| r.errors.get(e).copied().flatten())
            .fold(0.0f64, f64::max);
        lines.push((
            None,
            format!("and {} more, worst {} px", rest.len(), short(worst)),
        ));
    }
    if free > 0 {
        lines.push((None, format!("{free} free")));
    }
    lines
}

/// Most effector lines the HUD lists before its summary line.
const HUD_EFFECTORS: usize = 9;

/// The HUD of skeleton scenes: the solver (or each solver's iterations and worst error in the
/// comparison mode), then the effectors ([`effector_lines`]), and the frame.
/// The HUD panel; returns its right and bottom edges, pixels.
pub(super) fn panel(
    scenes: &[Scene],
    view: Option<&super::explain::ExplainView>,
    pixmap: &mut PixmapMut,
) -> (i32, i32) {
    let first = &scenes[0];
    let sk = first.body();
    let r = first.last_report();
    let mut lines: Vec<(Rgb, String)> = Vec::new();
    if scenes.len() > 1 {
        for s in scenes {
            let rr = s.last_report();
            lines.push((
                solver_color(s.solver_kind()),
                format!(
                    "{:<w$} it {:>3}  worst {} px",
                    s.solver_kind().name(),
                    rr.iterations,
                    short(rr.error),
                    w = crate::solve::SolverKind::NAME_WIDTH
                ),
            ));
        }
    } else {
        let limits = match first.params().limits {
            LimitMode::Hard => "hard limits",
            LimitMode::Soft => "soft limits",
        };
        lines.push((TEXT, format!("{}, {limits}", first.solver_kind().name())));
        let its = match view {
            Some(v) => format!(
                "iteration {} of {}",
                v.shown.min(v.iterations.len()),
                v.iterations.len()
            ),
            None => format!("iterations {}", r.iterations),
        };
        lines.push((
            DIM,
            format!(
                "bones {}  effectors {}  {its}",
                sk.len(),
                sk.effectors().len()
            ),
        ));
    }
    for (place, line) in effector_lines(first, view.is_some()) {
        lines.push((place.map_or(DIM, effector_color), line));
    }
    lines.push(hud::status_line(r.converged, view, first.frames_stepped()));
    let (w, h) = text::panel_size(&lines, 6, 0, 0);
    fill_rect(pixmap, 4.0, 4.0, w as f32, h as f32, text::panel_color());
    let mut y = 4 + 6;
    for (c, l) in &lines {
        text(pixmap, 4 + 6, y, l, *c);
        y += text::LINE_HEIGHT;
    }
    (4 + w, 4 + h)
}
