//! The one renderer: draws a [`Scene`] into a `tiny_skia::PixmapMut`, anti-aliased, for the
//! window and for every export alike, so that a student sees why the chain moves: the reach,
//! each limited joint's allowed range as a wedge, joints at a limit ringed in red, stiffness as
//! colour and width, the target's crosshair, and a HUD with an error plot.
//!
//! The scene lives in its own canvas (scene pixels); the renderer scales it to fit the pixmap,
//! centred, never cropped. The HUD keeps its layout in canvas pixels (`overlay.rs`). Paths and buffers are reused from
//! frame to frame: nothing is allocated per segment per frame.

mod bars;
mod body;
mod convergence;
mod explain;
mod hud;
mod landscape_panel;
mod live;
mod manipulability;
mod method_explain;
mod obstacles;
mod overlay;
mod palette;
mod skeleton;
mod skeleton_explain;
mod text;

pub use bars::draw_success_bars;
pub use convergence::draw_convergence;
pub use explain::{ExplainView, LANDSCAPE_SAMPLES};
pub use landscape_panel::LANDSCAPE_SIDE;
#[cfg(test)]
pub(crate) use live::help_line;
pub use live::{LiveView, SelectedJoint, draw_live};
use palette::*;
pub use palette::{EFFECTOR_PALETTE, effector_color, solver_color, stiffness_color};
pub(crate) use text::{panel_color, panel_size, text_panel};

use glam::DVec2;
use tiny_skia::{Color, FillRule, LineCap, LineJoin, Paint, PathBuilder, Stroke, Transform};

use crate::scene::Scene;

pub(crate) use crate::style::{Rgb, Style};
/// The pixmap the renderer draws into (tiny-skia's), re-exported so a front end needs no
/// tiny-skia of its own.
pub use tiny_skia::PixmapMut;

/// A colour as tiny-skia paints it (the style data itself knows nothing of pixels).
pub(crate) trait ToColor {
    /// As a tiny-skia colour with the given opacity.
    fn color(self, alpha: f32) -> Color;
}

impl ToColor for Rgb {
    fn color(self, alpha: f32) -> Color {
        Color::from_rgba8(
            self.0,
            self.1,
            self.2,
            (alpha.clamp(0.0, 1.0) * 255.0).round() as u8,
        )
    }
}

/// Converts opaque RGBA bytes to minifb's `0RGB` pixels (`out.len() * 4 == rgba.len()`).
pub fn to_0rgb(rgba: &[u8], out: &mut [u32]) {
    for (px, o) in rgba.chunks_exact(4).zip(out.iter_mut()) {
        *o = (px[0] as u32) << 16 | (px[1] as u32) << 8 | px[2] as u32;
    }
}

/// How one output frame maps the scene: the fit, its transform, and one output pixel in scene
/// lengths.
#[derive(Debug, Clone, Copy)]
struct Frame {
    fit: Fit,
    ts: Transform,
    px: f32,
}

/// Where the scene's canvas lands in the output: `out = scene * scale + offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fit {
    /// Output pixels per scene pixel.
    pub scale: f64,
    /// Output position of the scene's origin.
    pub offset: DVec2,
}

impl Fit {
    /// The largest uniform scale that fits a `scene` canvas into `out`, centred.
    pub fn new(scene: (u32, u32), out: (u32, u32)) -> Self {
        let sx = out.0 as f64 / scene.0.max(1) as f64;
        let sy = out.1 as f64 / scene.1.max(1) as f64;
        let scale = sx.min(sy);
        let offset = DVec2::new(
            (out.0 as f64 - scene.0 as f64 * scale) * 0.5,
            (out.1 as f64 - scene.1 as f64 * scale) * 0.5,
        );
        Self { scale, offset }
    }

    /// A scene point in output pixels.
    pub fn to_out(&self, p: DVec2) -> DVec2 {
        p * self.scale + self.offset
    }
}

/// Draws scenes; holds reusable paths and buffers.
#[derive(Debug)]
pub struct Renderer {
    /// What to draw.
    pub style: Style,
    pb: PathBuilder,
    /// Pre-drawn discs and crosshairs for large skeletons (see `skeleton.rs`).
    sprites: skeleton::Sprites,
    /// The panels' layer when the output is not the canvas's size (see `overlay.rs`).
    overlay: overlay::Layer,
    /// The last HUD panel's right and bottom edges in the panels' layer ((0, 0): none).
    hud_box: (i32, i32),
}

impl Renderer {
    /// A renderer with the given style.
    pub fn new(style: Style) -> Self {
        Self {
            style,
            pb: PathBuilder::new(),
            sprites: skeleton::Sprites::default(),
            overlay: overlay::Layer::default(),
            hud_box: (0, 0),
        }
    }

    /// Draws `scene`, whose canvas is `canvas` scene pixels, into `pixmap` (any size).
    pub fn render(&mut self, scene: &Scene, canvas: (u32, u32), pixmap: &mut PixmapMut) {
        self.render_scenes(std::slice::from_ref(scene), canvas, pixmap);
    }

    /// Draws several scenes that follow the same targets (the comparison mode: one solver
    /// each) over each other, each body in its solver's colour, with one HUD line per solver.
    /// One scene is the plain picture of [`Renderer::render`].
    pub fn render_scenes(&mut self, scenes: &[Scene], canvas: (u32, u32), pixmap: &mut PixmapMut) {
        self.render_any(scenes, None, canvas, pixmap);
    }

    /// Draws `scene`, its body in the pose of the iteration `view` shows, with the view's
    /// ghosts, the solver's own picture of that iteration (on a skeleton each effector's part
    /// in its colour, their combination in white), its caption and the landscape panel (see
    /// [`ExplainView`]).
    pub fn render_explained(
        &mut self,
        scene: &Scene,
        view: &ExplainView,
        canvas: (u32, u32),
        pixmap: &mut PixmapMut,
    ) {
        self.render_any(std::slice::from_ref(scene), Some(view), canvas, pixmap);
    }

    /// The one entry, for every body: the reach, the ghosts, each scene's body (`body.rs`), the
    /// base, the targets and the HUD, in the body's look (see [`body::Look`]: a chain's bones
    /// in runs of equal stiffness, its one target, its HUD).
    fn render_any(
        &mut self,
        scenes: &[Scene],
        view: Option<&ExplainView>,
        canvas: (u32, u32),
        pixmap: &mut PixmapMut,
    ) {
        let fit = Fit::new(canvas, (pixmap.width(), pixmap.height()));
        pixmap.fill(self.style.background.color(1.0));
        let Some(first) = scenes.first() else { return };
        let ts = Transform::from_row(
            fit.scale as f32,
            0.0,
            0.0,
            fit.scale as f32,
            fit.offset.x as f32,
            fit.offset.y as f32,
        );
        // Scene lengths that should look the same at every output size are divided by this.
        let px = 1.0 / fit.scale as f32;
        let body = first.body();
        let look = body::Look::of(body);
        if self.style.reach {
            self.circle(body.base(), body.reach() as f32);
            self.stroke(pixmap, REACH.color(0.35), 1.0 * px, ts);
        }
        let frame = Frame { fit, ts, px };
        self.draw_obstacles(first, frame, pixmap);
        if let Some(v) = view {
            self.draw_ghosts(body, look, v, frame, pixmap);
        }
        let compare = scenes.len() > 1;
        for scene in scenes {
            let tint = compare.then(|| solver_color(scene.solver_kind()));
            self.draw_body(scene, look, tint, frame, pixmap);
        }
        if self.style.manipulability {
            self.draw_manipulability(first, frame, pixmap);
        }
        for scene in scenes {
            self.draw_contacts(scene, frame, pixmap);
        }
        self.base_square(body.base(), px, ts, pixmap);
        self.draw_targets(first, look, view, frame, pixmap);
        self.overlay(canvas, pixmap, |r, pixmap| {
            if r.style.plot {
                hud::plot(r, scenes, pixmap);
            }
            r.hud_box = match (r.style.hud, look.numbered, compare) {
                (false, ..) => (0, 0),
                (true, false, _) => skeleton::panel(scenes, view, pixmap),
                (true, true, true) => hud::compare_panel(scenes, pixmap),
                (true, true, false) => hud::panel(first, view, pixmap),
            };
            if let Some(v) = view {
                explain::draw_overlay_panels(r, v, r.hud_box.1, pixmap);
            }
            if r.style.manipulability {
                manipulability::panel(first, r.style.plot, pixmap);
            }
        });
    }

    /// The HUD panel's right and bottom edges in the panels' layer, as the last picture drew
    /// it ((0, 0): no HUD); the window's live panel keeps clear of it.
    pub fn hud_box(&self) -> (i32, i32) {
        self.hud_box
    }

    /// Runs `draw` (panels, text, plots) at the layout of a `canvas`-sized output, whatever
    /// the size of `pixmap`; see `overlay.rs`.
    pub(crate) fn overlay(
        &mut self,
        canvas: (u32, u32),
        pixmap: &mut PixmapMut,
        draw: impl FnOnce(&mut Self, &mut PixmapMut),
    ) {
        let mut layer = std::mem::take(&mut self.overlay);
        layer.draw(canvas, pixmap, self, draw);
        self.overlay = layer;
    }

    /// The base: an anchor square.
    fn base_square(&mut self, base: DVec2, px: f32, ts: Transform, pixmap: &mut PixmapMut) {
        let b = 7.0 * px;
        if let Some(rect) =
            tiny_skia::Rect::from_xywh(base.x as f32 - b, base.y as f32 - b, 2.0 * b, 2.0 * b)
        {
            self.pb.push_rect(rect);
            self.fill(pixmap, BASE.color(1.0), ts);
        }
    }

    /// A target's crosshair (a ring and four arms) added to the path being built.
    fn crosshair(&mut self, t: DVec2, px: f32) {
        let (tx, ty) = (t.x as f32, t.y as f32);
        let arm = 11.0 * px;
        self.pb.push_circle(tx, ty, 7.0 * px);
        self.pb.move_to(tx - arm, ty);
        self.pb.line_to(tx - 3.0 * px, ty);
        self.pb.move_to(tx + 3.0 * px, ty);
        self.pb.line_to(tx + arm, ty);
        self.pb.move_to(tx, ty - arm);
        self.pb.line_to(tx, ty - 3.0 * px);
        self.pb.move_to(tx, ty + 3.0 * px);
        self.pb.line_to(tx, ty + arm);
    }

    /// A target with an angle goal: its ring, and an arrow from it along the direction the
    /// effector's bone should take (`degrees`, clockwise on screen from +x), ahead of the
    /// target where the bone, arriving along it, does not cover it.
    fn angle_target(&mut self, t: DVec2, degrees: f64, px: f32) {
        let (s, c) = degrees.to_radians().sin_cos();
        let u = DVec2::new(c, s);
        self.pb.push_circle(t.x as f32, t.y as f32, 7.0 * px);
        let px64 = f64::from(px);
        self.arrow(t + 7.0 * px64 * u, t + 34.0 * px64 * u, 1.4 * px);
    }

    fn circle(&mut self, c: DVec2, r: f32) {
        self.pb.push_circle(c.x as f32, c.y as f32, r);
    }

    /// A pie slice from angle `a0` to `a1` (radians, absolute), as a polygon.
    fn wedge(&mut self, c: DVec2, r: f64, a0: f64, a1: f64) {
        let span = (a1 - a0).min(std::f64::consts::TAU);
        if span >= std::f64::consts::TAU - 1e-9 {
            self.circle(c, r as f32);
            return;
        }
        let steps = ((span / 0.12).ceil() as usize).clamp(2, 64);
        self.pb.move_to(c.x as f32, c.y as f32);
        for k in 0..=steps {
            let a = a0 + span * k as f64 / steps as f64;
            self.pb
                .line_to((c.x + r * a.cos()) as f32, (c.y + r * a.sin()) as f32);
        }
        self.pb.close();
    }

    fn take_path(&mut self) -> Option<tiny_skia::Path> {
        std::mem::take(&mut self.pb).finish()
    }

    fn give_back(&mut self, path: tiny_skia::Path) {
        self.pb = path.clear();
    }

    fn stroke(&mut self, pixmap: &mut PixmapMut, color: Color, width: f32, ts: Transform) {
        self.stroke_capped(pixmap, color, width, ts, LineCap::Round);
    }

    /// A stroke with the given caps (butt caps where discs cover the ends anyway are cheaper).
    fn stroke_capped(
        &mut self,
        pixmap: &mut PixmapMut,
        color: Color,
        width: f32,
        ts: Transform,
        line_cap: LineCap,
    ) {
        let Some(path) = self.take_path() else { return };
        let mut paint = Paint::default();
        paint.set_color(color);
        paint.anti_alias = true;
        let stroke = Stroke {
            width,
            line_cap,
            line_join: LineJoin::Round,
            ..Stroke::default()
        };
        pixmap.stroke_path(&path, &paint, &stroke, ts, None);
        self.give_back(path);
    }

    fn fill(&mut self, pixmap: &mut PixmapMut, color: Color, ts: Transform) {
        let Some(path) = self.take_path() else { return };
        let mut paint = Paint::default();
        paint.set_color(color);
        paint.anti_alias = true;
        pixmap.fill_path(&path, &paint, FillRule::Winding, ts, None);
        self.give_back(path);
    }
}
