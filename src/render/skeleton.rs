//! Skeletons drawn by the same renderer: each bone as a chain's segment (stiffness as colour and
//! width, limit wedges at its joint, a red ring at a limit), every effector a disc in its own
//! colour (a small palette, cycling in `effectors` order), every target a crosshair in its
//! effector's colour with its name beside it when the HUD is on, and a HUD listing each
//! effector's error.

#![allow(clippy::needless_range_loop)] // parallel per-bone arrays (start, tip, joints)

use super::palette::*;
use tiny_skia::{PixmapMut, Transform};

use super::hud;
use super::text::{self, fill_rect, short, text};
use super::{AT_LIMIT, JOINT, Renderer, Rgb, ToColor, WEDGE, solver_color, stiffness_color};
use crate::scene::Scene;
use crate::solve::LimitMode;

/// Above this many discs (joints, effectors, targets) a skeleton's discs and crosshairs are
/// stamped from pre-drawn sprites at whole output pixels instead of being filled as paths:
/// the same look within half a pixel, at a fraction of the cost. Smaller skeletons (every
/// golden) are drawn exactly.
const SPRITES_ABOVE: usize = 64;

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
fn stamp(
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
    /// Draws skeleton scenes that follow the same targets (one, or one per solver in the
    /// comparison mode), with `view`'s picture of a solve if given (see
    /// [`Renderer::render_explained`]).
    /// A skeleton's targets: a crosshair each in its effector's colour, its name beside it
    /// when the HUD is on, and over them the solver's view of the iteration shown.
    pub(super) fn skeleton_targets(
        &mut self,
        first: &Scene,
        view: Option<&super::ExplainView>,
        frame: super::Frame,
        pixmap: &mut PixmapMut,
    ) {
        let super::Frame { fit, ts, px } = frame;
        let sk = first.body();
        // Targets: a crosshair each, in its effector's colour (one stroke per colour).
        let order = sk.user_order();
        let sprites = sk.len() + order.len() > SPRITES_ABOVE;
        if sprites {
            for (k, &e) in order.iter().enumerate() {
                if let Some(t) = first.targets().get(e).copied().flatten() {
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
                let Some(t) = first.targets().get(e).copied().flatten() else {
                    continue;
                };
                self.crosshair(t, px);
            }
            self.stroke(pixmap, effector_color(colour).color(1.0), 1.6 * px, ts);
        }
        for (k, &e) in order.iter().enumerate() {
            let Some(t) = first.targets().get(e).copied().flatten() else {
                continue;
            };
            if self.style.hud {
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
        if let Some(v) = view {
            self.draw_skeleton_explain(sk, first.targets(), v, frame, pixmap);
        }
    }

    pub(super) fn draw_skeleton(
        &mut self,
        scene: &Scene,
        tint: Option<Rgb>,
        super::Frame { ts, px, .. }: super::Frame,
        pixmap: &mut PixmapMut,
    ) {
        let sk = scene.body();
        let (start, tip) = sk.bone_positions();
        let joints = sk.joints();
        let n = joints.len();
        let mean_len = (joints.iter().map(|j| j.length).sum::<f64>() / n as f64) as f32;
        let width = (0.16 * mean_len).clamp(1.5 * px, 9.0 * px);
        // Absolute angle of each bone's parent, for the wedges.
        let mut abs = vec![0.0f64; n];
        for c in 0..n {
            abs[c] = sk.parents()[c].map_or(0.0, |p| abs[p]) + joints[c].angle;
        }
        if self.style.limits && tint.is_none() {
            for c in 0..n {
                if let Some(l) = joints[c].limits {
                    let parent = sk.parents()[c].map_or(0.0, |p| abs[p]);
                    let r = (0.55 * joints[c].length).clamp(6.0 * px as f64, 70.0 * px as f64);
                    self.wedge(start[c], r, parent + l.min, parent + l.max);
                    self.fill(pixmap, WEDGE.color(0.16), ts);
                    self.wedge(start[c], r, parent + l.min, parent + l.max);
                    self.stroke(pixmap, WEDGE.color(0.55), 1.0 * px, ts);
                }
            }
        }
        // Bones: one stroke per stiffness value (free bones together).
        if let Some(c) = tint {
            for b in 0..n {
                self.pb.move_to(start[b].x as f32, start[b].y as f32);
                self.pb.line_to(tip[b].x as f32, tip[b].y as f32);
            }
            self.stroke(pixmap, c.color(0.75), width, ts);
        } else {
            let mut done = vec![false; n];
            for b in 0..n {
                if done[b] {
                    continue;
                }
                let s = joints[b].stiffness;
                for k in b..n {
                    if !done[k] && joints[k].stiffness == s {
                        done[k] = true;
                        self.pb.move_to(start[k].x as f32, start[k].y as f32);
                        self.pb.line_to(tip[k].x as f32, tip[k].y as f32);
                    }
                }
                let w = width * (1.0 + 0.6 * (s / (1.0 + s)) as f32);
                // A large skeleton's joints are stamped discs: butt caps are cheaper and hidden.
                let cap = if n + sk.effectors().len() > SPRITES_ABOVE {
                    tiny_skia::LineCap::Butt
                } else {
                    tiny_skia::LineCap::Round
                };
                self.stroke_capped(pixmap, stiffness_color(s).color(1.0), w, ts, cap);
            }
        }
        // The active effector's path to the base, over its bones.
        let active = scene
            .active()
            .and_then(|e| sk.effectors().get(e))
            .map(|e| e.bone);
        if let (Some(mut b), None) = (active, tint) {
            loop {
                self.pb.move_to(start[b].x as f32, start[b].y as f32);
                self.pb.line_to(tip[b].x as f32, tip[b].y as f32);
                match sk.parents()[b] {
                    Some(p) => b = p,
                    None => break,
                }
            }
            self.stroke(pixmap, ACTIVE.color(0.85), (0.45 * width).max(1.5 * px), ts);
        }
        let joint_r = (0.75 * width).max(1.6 * px);
        let sprites = n + sk.effectors().len() > SPRITES_ABOVE;
        let out = |p: glam::DVec2| {
            glam::DVec2::new(
                ts.sx as f64 * p.x + ts.tx as f64,
                ts.sy as f64 * p.y + ts.ty as f64,
            )
        };
        if mean_len / px >= 7.0 && sprites {
            let alpha = if tint.is_some() { 0.75 } else { 1.0 };
            for c in 0..n {
                if sk.parents()[c].is_some() {
                    stamp(self, pixmap, (0, JOINT, alpha, joint_r / px), out(start[c]));
                }
            }
        } else if mean_len / px >= 7.0 {
            for c in 0..n {
                if sk.parents()[c].is_some() {
                    self.pb
                        .push_circle(start[c].x as f32, start[c].y as f32, joint_r);
                }
            }
            let alpha = if tint.is_some() { 0.75 } else { 1.0 };
            self.fill(pixmap, JOINT.color(alpha), ts);
        }
        if self.style.limits {
            let mut any = false;
            for c in 0..n {
                if let Some(l) = joints[c].limits
                    && (joints[c].angle <= l.min + 1e-9 || joints[c].angle >= l.max - 1e-9)
                {
                    self.pb
                        .push_circle(start[c].x as f32, start[c].y as f32, joint_r + 2.5 * px);
                    any = true;
                }
            }
            if any {
                self.stroke(pixmap, AT_LIMIT.color(1.0), 2.0 * px, ts);
            }
        }
        // Effectors: a disc each in its colour (ringed in the solver's in the comparison mode).
        // (One fill per colour.)
        let order = sk.user_order();
        if sprites {
            for (k, &e) in order.iter().enumerate() {
                let p = tip[sk.effectors()[e].bone];
                stamp(self, pixmap, (0, effector_color(k), 1.0, 5.0), out(p));
            }
        }
        for colour in 0..EFFECTOR_PALETTE.len().min(order.len()) {
            if sprites {
                break;
            }
            for &e in order.iter().skip(colour).step_by(EFFECTOR_PALETTE.len()) {
                let p = tip[sk.effectors()[e].bone];
                self.pb.push_circle(p.x as f32, p.y as f32, 5.0 * px);
            }
            self.fill(pixmap, effector_color(colour).color(1.0), ts);
        }
        if let Some(c) = tint {
            for &e in order {
                let p = tip[sk.effectors()[e].bone];
                self.pb.push_circle(p.x as f32, p.y as f32, 6.5 * px);
            }
            self.stroke(pixmap, c.color(1.0), 1.5 * px, ts);
        }
        // The active effector: a ring.
        if let Some(b) = active {
            let p = tip[b];
            self.pb.push_circle(p.x as f32, p.y as f32, 10.0 * px);
            self.stroke(pixmap, ACTIVE.color(1.0), 2.5 * px, ts);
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
/// The HUD panel; returns its bottom edge, pixels.
pub(super) fn panel(
    scenes: &[Scene],
    view: Option<&super::explain::ExplainView>,
    pixmap: &mut PixmapMut,
) -> i32 {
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
    4 + h
}
