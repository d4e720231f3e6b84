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
        layer.fill(tiny_skia::Color::TRANSPARENT);
        draw(owner, &mut layer.as_mut());
        self.lay_over(&layer, canvas, out);
        self.layer = Some(layer);
    }

    /// Blends the drawn part of `layer` (the bounding box of its opaque pixels) over `out`.
    fn lay_over(&mut self, layer: &Pixmap, canvas: (u32, u32), out: &mut PixmapMut) {
        let Some(bounds) = drawn_bounds(layer) else {
            return;
        };
        let (bw, bh) = (bounds.width(), bounds.height());
        let part = match self.part.take() {
            Some(p) if (p.width(), p.height()) == (bw, bh) => Some(p),
            _ => Pixmap::new(bw, bh),
        };
        let Some(mut part) = part else { return };
        let stride = layer.width() as usize * 4;
        let row = bw as usize * 4;
        for (y, dst) in part.data_mut().chunks_exact_mut(row).enumerate() {
            let start = (bounds.y() as usize + y) * stride + bounds.x() as usize * 4;
            dst.copy_from_slice(&layer.data()[start..start + row]);
        }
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
        out.draw_pixmap(bounds.x(), bounds.y(), part.as_ref(), &paint, ts, None);
        self.part = Some(part);
    }
}

/// The smallest rectangle holding every pixel of `p` that is not fully transparent.
fn drawn_bounds(p: &Pixmap) -> Option<IntRect> {
    let w = p.width() as usize;
    let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
    for (y, row) in p.data().chunks_exact(w * 4).enumerate() {
        let mut first = None;
        let mut last = 0;
        for (x, px) in row.chunks_exact(4).enumerate() {
            if px[3] != 0 {
                first.get_or_insert(x);
                last = x;
            }
        }
        if let Some(f) = first {
            x0 = x0.min(f);
            x1 = x1.max(last);
            y0 = y0.min(y);
            y1 = y;
        }
    }
    if x0 == usize::MAX {
        return None;
    }
    IntRect::from_ltrb(x0 as i32, y0 as i32, x1 as i32 + 1, y1 as i32 + 1)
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
        assert_eq!(
            drawn_bounds(layer.layer.as_ref().unwrap()),
            IntRect::from_xywh(2, 3, 4, 4)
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
    fn an_empty_layer_leaves_the_output_alone() {
        let mut out = Pixmap::new(30, 15).unwrap();
        out.fill(Color::from_rgba8(9, 8, 7, 255));
        let before = out.data().to_vec();
        Layer::default().draw((20, 10), &mut out.as_mut(), &mut (), |_, _| {});
        assert_eq!(out.data(), &before[..]);
    }
}
