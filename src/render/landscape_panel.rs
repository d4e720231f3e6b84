//! The landscape panel of a watched solve: the error over two joints as a viridis heatmap
//! (forbidden cells hatched) with its axes, legend, the solve's path and the slice's minimum.

use glam::DVec2;
use tiny_skia::{Color, FilterQuality, Pixmap, PixmapMut, PixmapPaint, Transform};

use super::palette::*;
use super::text::{char_width, fill_rect, short, text};
use super::{Renderer, ToColor};
use crate::landscape::Landscape;

/// Side of the landscape panel's heatmap, output pixels.
pub const LANDSCAPE_SIDE: u32 = 256;

/// The landscape panel: the heatmap (viridis, forbidden cells hatched), axis names and
/// ranges, a colour legend, the solve's path up to the iteration shown, the held pose ringed
/// and the slice's minimum marked. Bottom right of the output.
pub(super) fn draw_landscape(
    r: &mut Renderer,
    l: &Landscape,
    path: &[(f64, f64)],
    pixmap: &mut PixmapMut,
) {
    let side = LANDSCAPE_SIDE;
    let legend_w = 14 + 6 * char_width() as u32;
    let (w, h) = (pixmap.width(), pixmap.height());
    if w < side + legend_w + 24 || h < side + 80 {
        return;
    }
    let x0 = (w - side - legend_w - 10) as f32;
    let y0 = (h - side - 45) as f32;
    fill_rect(
        pixmap,
        x0 - 8.0,
        y0 - 24.0,
        (side + legend_w + 14) as f32,
        (side + 67) as f32,
        super::panel_color(),
    );
    let Some(img) = heatmap(l, side) else { return };
    pixmap.draw_pixmap(
        x0 as i32,
        y0 as i32,
        img.as_ref(),
        &PixmapPaint {
            quality: FilterQuality::Nearest,
            ..PixmapPaint::default()
        },
        Transform::identity(),
        None,
    );
    let to_px = |a: f64, b: f64| {
        let f = |v: f64, rg: (f64, f64)| (v - rg.0).rem_euclid(rg.1 - rg.0) / (rg.1 - rg.0);
        DVec2::new(
            x0 as f64 + f(a, l.x_range) * side as f64,
            // Angles grow upward.
            y0 as f64 + (1.0 - f(b, l.y_range)) * side as f64,
        )
    };
    // The path, jumping over the wrap-around of an axis.
    let ts = Transform::identity();
    let mut last: Option<DVec2> = None;
    for &(a, b) in path {
        let p = to_px(a, b);
        match last {
            Some(q) if (p - q).length() < 0.5 * side as f64 => r.pb.line_to(p.x as f32, p.y as f32),
            _ => r.pb.move_to(p.x as f32, p.y as f32),
        }
        last = Some(p);
    }
    r.stroke(pixmap, WHITE.color(0.9), 1.5, ts);
    for (k, &(a, b)) in path.iter().enumerate() {
        let p = to_px(a, b);
        let rad = if k + 1 == path.len() { 3.5 } else { 2.0 };
        r.pb.push_circle(p.x as f32, p.y as f32, rad);
    }
    r.fill(pixmap, WHITE.color(1.0), ts);
    // The pose of the iteration shown ringed (the held pose without a path), the minimum as a
    // cross.
    let (ra, rb) = path.last().copied().unwrap_or(l.at);
    let at = to_px(ra, rb);
    r.pb.push_circle(at.x as f32, at.y as f32, 6.0);
    r.stroke(pixmap, super::EFFECTOR.color(1.0), 1.5, ts);
    if l.best.0.is_finite() {
        let m = to_px(l.best.0, l.best.1);
        let s = 6.0f32;
        r.pb.move_to(m.x as f32 - s, m.y as f32 - s);
        r.pb.line_to(m.x as f32 + s, m.y as f32 + s);
        r.pb.move_to(m.x as f32 - s, m.y as f32 + s);
        r.pb.line_to(m.x as f32 + s, m.y as f32 - s);
        r.stroke(pixmap, super::TARGET.color(1.0), 2.5, ts);
    }
    // Titles and the legend.
    let (jx, jy) = l.joints;
    text(
        pixmap,
        x0 as i32,
        y0 as i32 - 20,
        &format!("err over joints {jx} (x) and {jy} (y)"),
        TEXT,
    );
    let deg = |v: f64| format!("{:.0}", v.to_degrees());
    text(
        pixmap,
        x0 as i32,
        (y0 + side as f32) as i32 + 4,
        &format!(
            "x {}..{} deg  y {}..{} deg",
            deg(l.x_range.0),
            deg(l.x_range.1),
            deg(l.y_range.0),
            deg(l.y_range.1)
        ),
        DIM,
    );
    text(
        pixmap,
        x0 as i32,
        (y0 + side as f32) as i32 + 21,
        if l.forbidden.iter().any(|f| *f) {
            "ring: the pose  cross: best  red: collides"
        } else {
            "ring: the pose  cross: lowest allowed"
        },
        DIM,
    );
    let lx = x0 + side as f32 + 8.0;
    for k in 0..side {
        let t = 1.0 - k as f64 / (side - 1) as f64;
        let c = colorous::VIRIDIS.eval_continuous(t);
        fill_rect(
            pixmap,
            lx,
            y0 + k as f32,
            10.0,
            1.0,
            Color::from_rgba8(c.r, c.g, c.b, 255),
        );
    }
    text(pixmap, lx as i32 + 13, y0 as i32, &short(l.max), DIM);
    text(
        pixmap,
        lx as i32 + 13,
        (y0 + side as f32) as i32 - 16,
        &short(l.min),
        DIM,
    );
}

/// The heatmap image: `side` x `side` pixels, each the viridis colour of its cell's `err`
/// between the allowed samples' minimum and maximum (above it: the top colour), cells outside
/// the limits hatched grey.
fn heatmap(l: &Landscape, side: u32) -> Option<Pixmap> {
    let mut img = Pixmap::new(side, side)?;
    let n = l.size;
    let span = if l.max > l.min { l.max - l.min } else { 1.0 };
    let lut: Vec<[u8; 3]> = (0..256)
        .map(|k| {
            let c = colorous::VIRIDIS.eval_continuous(k as f64 / 255.0);
            [c.r, c.g, c.b]
        })
        .collect();
    let data = img.data_mut();
    for y in 0..side as usize {
        // Row 0 of the image is the top: the highest y angle.
        let row = n - 1 - (y * n / side as usize).min(n - 1);
        for x in 0..side as usize {
            let col = (x * n / side as usize).min(n - 1);
            let i = row * n + col;
            let v = l.values[i];
            let t = if v.is_finite() {
                ((v - l.min) / span).clamp(0.0, 1.0)
            } else {
                1.0
            };
            let mut c = lut[(t * 255.0).round() as usize];
            if l.forbidden.get(i).copied().unwrap_or(false) {
                // Hatched red: the pose collides, where no solve among the obstacles goes.
                c = if (x + y) % 6 < 2 {
                    [0x20, 0x08, 0x0a]
                } else {
                    [0x8a, 0x2a, 0x30]
                };
            } else if !l.allowed[i] {
                // Hatched grey: outside the limits, where a hard-limited solve cannot go.
                c = if (x + y) % 6 < 2 {
                    [0x12, 0x12, 0x16]
                } else {
                    [0x3a, 0x3c, 0x44]
                };
            }
            let o = (y * side as usize + x) * 4;
            data[o..o + 4].copy_from_slice(&[c[0], c[1], c[2], 255]);
        }
    }
    Some(img)
}
