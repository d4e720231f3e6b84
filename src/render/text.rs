//! Text and panels in output pixels: the bitmap font's glyphs (Noto Sans Mono, carried by a
//! crate, never a system font, so pictures match on every machine), blended rectangles, panels
//! of lines, and short numbers. A leaf that every picture's text draws through.

use noto_sans_mono_bitmap::{FontWeight, RasterHeight, get_raster, get_raster_width};
use tiny_skia::{Color, Paint, PixmapMut, Rect, Transform};

use super::Rgb;

const FONT: RasterHeight = RasterHeight::Size16;
const WEIGHT: FontWeight = FontWeight::Regular;
/// Height of a line of HUD text, pixels.
pub const LINE_HEIGHT: i32 = 17;
pub(super) const LINE: i32 = LINE_HEIGHT;
pub(super) const PAD: i32 = 6;

/// Width of one character, pixels.
pub fn char_width() -> i32 {
    get_raster_width(WEIGHT, FONT) as i32
}

/// Draws `s` with its top-left corner at `(x, y)`, blending the glyphs' coverage.
pub fn text(pixmap: &mut PixmapMut, x: i32, y: i32, s: &str, color: Rgb) {
    let (w, h) = (pixmap.width() as i32, pixmap.height() as i32);
    let cw = char_width();
    let pixels = pixmap.pixels_mut();
    for (k, ch) in s.chars().enumerate() {
        let glyph = get_raster(ch, WEIGHT, FONT).or_else(|| get_raster('?', WEIGHT, FONT));
        let Some(glyph) = glyph else { continue };
        let gx = x + k as i32 * cw;
        for (row, line) in glyph.rows().enumerate() {
            let py = y + row as i32;
            if py < 0 || py >= h {
                continue;
            }
            for (col, &cov) in line.iter().enumerate() {
                let px = gx + col as i32;
                if cov == 0 || px < 0 || px >= w {
                    continue;
                }
                let p = &mut pixels[(py * w + px) as usize];
                let a = cov as u32;
                let mix = |src: u8, dst: u8| {
                    ((src as u32 * a + dst as u32 * (255 - a) + 127) / 255) as u8
                };
                let out = tiny_skia::PremultipliedColorU8::from_rgba(
                    mix(color.0, p.red()),
                    mix(color.1, p.green()),
                    mix(color.2, p.blue()),
                    mix(255, p.alpha()),
                );
                if let Some(out) = out {
                    *p = out;
                }
            }
        }
    }
}

/// Fills a rectangle in output pixels (blended).
pub fn fill_rect(pixmap: &mut PixmapMut, x: f32, y: f32, w: f32, h: f32, color: Color) {
    if let Some(r) = Rect::from_xywh(x, y, w, h) {
        let mut paint = Paint::default();
        paint.set_color(color);
        pixmap.fill_rect(r, &paint, Transform::identity(), None);
    }
}

/// Draws `lines` (one per row, each in its colour) on a translucent panel whose top-left
/// corner is `(x, y)`, with `pad` pixels round the text, at least `min_cols` characters wide,
/// and `extra_rows` empty rows below for the caller. Returns the top of the first extra row.
#[allow(clippy::too_many_arguments)]
pub fn text_panel(
    pixmap: &mut PixmapMut,
    x: i32,
    y: i32,
    lines: &[(Rgb, String)],
    pad: i32,
    min_cols: usize,
    extra_rows: usize,
    background: Color,
) -> i32 {
    let (w, h) = panel_size(lines, pad, min_cols, extra_rows);
    fill_rect(pixmap, x as f32, y as f32, w as f32, h as f32, background);
    let mut row = y + pad - 2;
    for (color, s) in lines {
        text(pixmap, x + pad, row, s, *color);
        row += LINE;
    }
    row
}

/// Width and height of the panel [`text_panel`] draws, pixels.
pub fn panel_size(
    lines: &[(Rgb, String)],
    pad: i32,
    min_cols: usize,
    extra_rows: usize,
) -> (i32, i32) {
    let cols = lines
        .iter()
        .map(|(_, s)| s.chars().count())
        .max()
        .unwrap_or(0)
        .max(min_cols) as i32;
    let rows = (lines.len() + extra_rows) as i32;
    (char_width() * cols + 2 * pad, rows * LINE + 2 * pad - 2)
}

/// The HUD's panel colour: opaque, so nothing of the scene shows under a panel's text.
pub fn panel_color() -> Color {
    Color::from_rgba8(0x0c, 0x0d, 0x12, 0xff)
}

/// A number in at most ~6 characters: 0.084, 12.3, 1.2e-5.
pub fn short(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else if a < 1.0 {
        format!("{v:.3}")
    } else if a < 100.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.0}")
    }
}
