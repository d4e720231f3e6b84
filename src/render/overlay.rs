//! The panels, text and plots over the scene. At the canvas's size or smaller (`render --size
//! 320x200`) they are drawn straight into the output, at the font's own size, so they stay
//! readable. On a larger output (the page on a high-density screen draws at
//! `devicePixelRatio`; `render --size` above the canvas) they keep their layout in canvas
//! pixels: they are drawn into a transparent layer of the canvas's size and laid over the
//! output scaled by the fit, while the scene under them is drawn at the output's full
//! resolution. A whole scale is laid nearest-neighbour, so the bitmap font's pixels stay crisp
//! blocks, never smoothed.

use tiny_skia::{FilterQuality, IntRect, Pixmap, PixmapMut, PixmapPaint, Transform};

use super::Fit;

/// The reused layer and the part of it copied out for the blend.
#[derive(Debug, Default)]
pub(super) struct Layer {
    layer: Option<Pixmap>,
    part: Option<Pixmap>,
}

impl Layer {
    /// Runs `draw` on `out` itself when the fit does not enlarge the canvas, else on the layer
    /// of the `canvas`'s size, then laid over `out`.
    pub(super) fn draw<R>(
        &mut self,
        canvas: (u32, u32),
        out: &mut PixmapMut,
        owner: &mut R,
        draw: impl FnOnce(&mut R, &mut PixmapMut),
    ) {
        if Fit::new(canvas, (out.width(), out.height())).scale <= 1.0 {
            draw(owner, out);
            return;
        }
        let layer = match self.layer.take() {
            Some(p) if (p.width(), p.height()) == canvas => Some(p),
            _ => Pixmap::new(canvas.0, canvas.1),
        };
        let Some(mut layer) = layer else { return };
        draw(owner, &mut layer.as_mut());
        let parts = drawn_parts(&layer);
        self.lay_over(&layer, &parts, canvas, out);
        // Transparent again for the next frame: only the parts were drawn.
        for r in &parts {
            clear(&mut layer, r);
        }
        self.layer = Some(layer);
    }

    /// Blends the drawn parts of `layer` over `out`, each on its own: a panel in each corner
    /// must not cost a blend of the whole canvas.
    fn lay_over(
        &mut self,
        layer: &Pixmap,
        parts: &[IntRect],
        canvas: (u32, u32),
        out: &mut PixmapMut,
    ) {
        let fit = Fit::new(canvas, (out.width(), out.height()));
        let whole = fit.scale.fract() == 0.0 && fit.offset.fract() == glam::DVec2::ZERO;
        let paint = PixmapPaint {
            quality: if whole {
                FilterQuality::Nearest
            } else {
                FilterQuality::Bilinear
            },
            ..PixmapPaint::default()
        };
        let s = fit.scale as f32;
        let ts = Transform::from_row(s, 0.0, 0.0, s, fit.offset.x as f32, fit.offset.y as f32);
        for &bounds in parts {
            let (bw, bh) = (bounds.width(), bounds.height());
            let part = match self.part.take() {
                Some(p) if (p.width(), p.height()) == (bw, bh) => Some(p),
                _ => Pixmap::new(bw, bh),
            };
            let Some(mut part) = part else { continue };
            let stride = layer.width() as usize * 4;
            let row = bw as usize * 4;
            for (y, dst) in part.data_mut().chunks_exact_mut(row).enumerate() {
                let start = (bounds.y() as usize + y) * stride + bounds.x() as usize * 4;
                dst.copy_from_slice(&layer.data()[start..start + row]);
            }
            out.draw_pixmap(bounds.x(), bounds.y(), part.as_ref(), &paint, ts, None);
            self.part = Some(part);
        }
    }
}

/// Side of the tiles the layer is searched in, pixels.
const TILE: usize = 32;

/// Rectangles that together hold every pixel of `p` that is not fully transparent, none
/// overlapping another: the bounding boxes of groups of touching tiles with drawn pixels, one
/// pixel wider all round (transparent, so a smoothed blend fades at their edges as over the
/// whole layer).
fn drawn_parts(p: &Pixmap) -> Vec<IntRect> {
    let (w, h) = (p.width() as usize, p.height() as usize);
    let (tw, th) = (w.div_ceil(TILE), h.div_ceil(TILE));
    let mut drawn = vec![false; tw * th];
    for (y, row) in p.data().chunks_exact(w * 4).enumerate() {
        let tiles = &mut drawn[(y / TILE) * tw..(y / TILE + 1) * tw];
        for (t, run) in row.chunks(TILE * 4).enumerate() {
            tiles[t] = tiles[t] || any_alpha(run);
        }
    }
    // Groups of tiles touching by a side or a corner, as tile boxes [x0, y0, x1, y1).
    let mut boxes: Vec<[usize; 4]> = Vec::new();
    let mut stack = Vec::new();
    for start in 0..drawn.len() {
        if !drawn[start] {
            continue;
        }
        drawn[start] = false;
        stack.push(start);
        let mut b = [usize::MAX, usize::MAX, 0, 0];
        while let Some(t) = stack.pop() {
            let (tx, ty) = (t % tw, t / tw);
            b = [
                b[0].min(tx),
                b[1].min(ty),
                b[2].max(tx + 1),
                b[3].max(ty + 1),
            ];
            for ny in ty.saturating_sub(1)..(ty + 2).min(th) {
                for nx in tx.saturating_sub(1)..(tx + 2).min(tw) {
                    if drawn[ny * tw + nx] {
                        drawn[ny * tw + nx] = false;
                        stack.push(ny * tw + nx);
                    }
                }
            }
        }
        boxes.push(b);
    }
    // Boxes of groups that wrap round each other overlap: merged, or a pixel would be blended
    // twice.
    let mut merged = true;
    while merged {
        merged = false;
        'outer: for i in 0..boxes.len() {
            for j in i + 1..boxes.len() {
                let (a, b) = (boxes[i], boxes[j]);
                if a[0] <= b[2] && b[0] <= a[2] && a[1] <= b[3] && b[1] <= a[3] {
                    boxes[i] = [
                        a[0].min(b[0]),
                        a[1].min(b[1]),
                        a[2].max(b[2]),
                        a[3].max(b[3]),
                    ];
                    boxes.swap_remove(j);
                    merged = true;
                    break 'outer;
                }
            }
        }
    }
    boxes
        .into_iter()
        .filter_map(|[x0, y0, x1, y1]| {
            let (x0, x1) = (x0 * TILE, (x1 * TILE).min(w));
            let (y0, y1) = (y0 * TILE, (y1 * TILE).min(h));
            let [l, t, r, b] = tight(p, [x0, y0, x1, y1])?;
            let grow = |v: usize, by: isize, max: usize| (v as isize + by).clamp(0, max as isize);
            IntRect::from_ltrb(
                grow(l, -1, w) as i32,
                grow(t, -1, h) as i32,
                grow(r, 1, w) as i32,
                grow(b, 1, h) as i32,
            )
        })
        .collect()
}

/// Whether any pixel of `run` (RGBA bytes) has a non-zero alpha, eight bytes at a time.
fn any_alpha(run: &[u8]) -> bool {
    let mut acc = 0u64;
    let mut words = run.chunks_exact(8);
    for c in &mut words {
        acc |= u64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]);
    }
    let rest = words.remainder();
    acc & 0xff00_0000_ff00_0000 != 0 || rest.chunks_exact(4).any(|px| px[3] != 0)
}

/// The bounding box [left, top, right, bottom) of the pixels of `p` with a non-zero alpha
/// inside the box `b`, if any.
fn tight(p: &Pixmap, [x0, y0, x1, y1]: [usize; 4]) -> Option<[usize; 4]> {
    let w = p.width() as usize;
    let mut out: Option<[usize; 4]> = None;
    for y in y0..y1 {
        let row = &p.data()[(y * w + x0) * 4..(y * w + x1) * 4];
        let Some(first) = row.chunks_exact(4).position(|px| px[3] != 0) else {
            continue;
        };
        let last = row
            .chunks_exact(4)
            .rposition(|px| px[3] != 0)
            .unwrap_or(first);
        let (l, r) = (x0 + first, x0 + last + 1);
        out = Some(match out {
            None => [l, y, r, y + 1],
            Some([ol, ot, or, _]) => [ol.min(l), ot, or.max(r), y + 1],
        });
    }
    out
}

/// Makes the rectangle `r` of `p` transparent.
fn clear(p: &mut Pixmap, r: &IntRect) {
    let w = p.width() as usize;
    let (x0, x1) = (r.left() as usize, r.right() as usize);
    for y in r.top() as usize..r.bottom() as usize {
        p.data_mut()[(y * w + x0) * 4..(y * w + x1) * 4].fill(0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tiny_skia::{Color, Paint, Rect};

    fn square(pm: &mut PixmapMut, x: f32, y: f32, side: f32) {
        let mut paint = Paint::default();
        paint.set_color(Color::from_rgba8(200, 100, 50, 255));
        if let Some(r) = Rect::from_xywh(x, y, side, side) {
            pm.fill_rect(r, &paint, Transform::identity(), None);
        }
    }

    #[test]
    fn at_the_canvas_size_it_draws_straight_in() {
        let mut out = Pixmap::new(20, 10).unwrap();
        let mut layer = Layer::default();
        layer.draw((20, 10), &mut out.as_mut(), &mut (), |_, pm| {
            square(pm, 2.0, 3.0, 4.0)
        });
        assert!(layer.layer.is_none(), "no layer at scale 1");
        assert_eq!(out.pixel(2, 3).unwrap().red(), 200);
        assert_eq!(out.pixel(6, 3).unwrap().alpha(), 0);
    }

    #[test]
    fn at_twice_the_size_each_pixel_becomes_a_crisp_block() {
        let mut out = Pixmap::new(40, 20).unwrap();
        out.fill(Color::from_rgba8(0, 0, 0, 255));
        let mut layer = Layer::default();
        layer.draw((20, 10), &mut out.as_mut(), &mut (), |_, pm| {
            square(pm, 2.0, 3.0, 4.0)
        });
        for y in 0..20 {
            for x in 0..40 {
                let inside = (4..12).contains(&x) && (6..14).contains(&y);
                let red = out.pixel(x, y).unwrap().red();
                assert_eq!(red, if inside { 200 } else { 0 }, "at {x},{y}");
            }
        }
        let left = layer.layer.as_ref().unwrap();
        assert!(
            left.data().iter().all(|&b| b == 0),
            "the layer is cleared after the blend"
        );
    }

    #[test]
    fn a_smaller_output_draws_straight_in_at_the_fonts_size() {
        let mut out = Pixmap::new(10, 5).unwrap();
        let mut layer = Layer::default();
        layer.draw((20, 10), &mut out.as_mut(), &mut (), |_, pm| {
            square(pm, 2.0, 1.0, 4.0)
        });
        assert!(layer.layer.is_none());
        assert_eq!(out.pixel(5, 4).unwrap().red(), 200);
        assert_eq!(out.pixel(6, 4).unwrap().alpha(), 0);
    }

    #[test]
    fn panels_apart_are_blended_apart_and_as_over_the_whole_layer() {
        let (cw, ch) = (300, 200);
        let draw = |pm: &mut PixmapMut| {
            square(pm, 5.0, 5.0, 40.0);
            square(pm, 250.0, 150.0, 30.0);
            // Round the first square's corner: an L that wraps a third group's box.
            square(pm, 100.0, 60.0, 20.0);
            square(pm, 100.0, 100.0, 80.0);
        };
        let mut layer = Pixmap::new(cw, ch).unwrap();
        draw(&mut layer.as_mut());
        let parts = drawn_parts(&layer);
        assert!(parts.len() >= 2, "{parts:?}");
        // Each part is its pixels' bounding box and one transparent pixel round it.
        assert!(
            parts.contains(&IntRect::from_ltrb(4, 4, 46, 46).unwrap()),
            "{parts:?}"
        );
        for (i, a) in parts.iter().enumerate() {
            for b in &parts[i + 1..] {
                assert!(a.intersect(b).is_none(), "{a:?} overlaps {b:?}");
            }
        }
        for x in 0..cw {
            for y in 0..ch {
                if layer.pixel(x, y).unwrap().alpha() != 0 {
                    let inside = |r: &IntRect| {
                        (r.left()..r.right()).contains(&(x as i32))
                            && (r.top()..r.bottom()).contains(&(y as i32))
                    };
                    assert!(parts.iter().any(inside), "{x},{y} in no part");
                }
            }
        }
        // Blended in parts at a scale that is not whole: the same pixels as the whole layer.
        let (ow, oh) = (751, 500);
        let mut parted = Pixmap::new(ow, oh).unwrap();
        parted.fill(Color::from_rgba8(20, 30, 40, 255));
        let mut whole = parted.clone();
        Layer::default().draw((cw, ch), &mut parted.as_mut(), &mut (), |_, pm| draw(pm));
        let fit = Fit::new((cw, ch), (ow, oh));
        let s = fit.scale as f32;
        let ts = Transform::from_row(s, 0.0, 0.0, s, fit.offset.x as f32, fit.offset.y as f32);
        let paint = PixmapPaint {
            quality: FilterQuality::Bilinear,
            ..PixmapPaint::default()
        };
        whole.draw_pixmap(0, 0, layer.as_ref(), &paint, ts, None);
        // Up to rounding: the part's sampling is offset by its corner in floating point.
        let worst = parted
            .data()
            .iter()
            .zip(whole.data())
            .map(|(a, b)| a.abs_diff(*b))
            .max();
        let differ = parted
            .data()
            .iter()
            .zip(whole.data())
            .filter(|(a, b)| a != b);
        eprintln!("{} bytes differ, by at most {worst:?}", differ.count());
        assert!(worst <= Some(1), "a channel differs by {worst:?}");
    }

    #[test]
    fn an_empty_layer_leaves_the_output_alone() {
        let mut out = Pixmap::new(30, 15).unwrap();
        out.fill(Color::from_rgba8(9, 8, 7, 255));
        let before = out.data().to_vec();
        Layer::default().draw((20, 10), &mut out.as_mut(), &mut (), |_, _| {});
        assert_eq!(out.data(), &before[..]);
    }
}
