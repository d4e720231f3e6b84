//! The step-mode pictures of the methods that have no chain fast path, drawn once for every
//! body (a chain is a skeleton with one branch), over the pose before the iteration shown:
//!
//! - the Jacobian transpose: each joint's step as an arc arrow, the largest a quarter turn;
//! - the pseudo-inverse and SDLS: each singular vector as a direction at each effector, its
//!   length in proportion to its singular value (the largest 80 output pixels), labelled with
//!   the value (and SDLS's clamp, degrees); one left out of the step dim and dashed short;
//! - the genetic algorithm: the population as ghosts, the worse fainter, the best in front.

use glam::DVec2;
use tiny_skia::PixmapMut;

use super::palette::*;
use super::{Frame, Renderer, Rgb, ToColor};
use crate::model::Skeleton;
use crate::solve::iterations::Detail;

/// The colours of the singular directions, largest value first (then cycling).
const SINGULAR: [Rgb; 4] = [
    Rgb(0xff, 0xc4, 0x3d),
    Rgb(0x5a, 0xc8, 0xff),
    Rgb(0xff, 0x6e, 0xc7),
    Rgb(0x9c, 0xf0, 0x7a),
];

/// Most singular directions drawn at one effector.
const SINGULAR_SHOWN: usize = 4;

impl Renderer {
    /// The picture of `detail` when it is one of the four methods' (true), else nothing
    /// (false). `before`: the pose before the iteration (canonical).
    pub(super) fn draw_method_explain(
        &mut self,
        sk: &Skeleton,
        before: &[f64],
        detail: &Detail,
        frame: Frame,
        pixmap: &mut PixmapMut,
    ) -> bool {
        let Frame { fit, ts, px } = frame;
        let (start, tip) = sk.positions_of(before);
        let joints = sk.joints();
        let n = sk.len();
        match detail {
            Detail::JacobianTranspose(t) => {
                let mut abs = vec![0.0f64; n];
                for c in 0..n {
                    abs[c] = sk.parents()[c].map_or(0.0, |p| abs[p]) + before[c];
                }
                let smax = t.step.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                if smax > 0.0 {
                    let q = std::f64::consts::FRAC_PI_2 / smax;
                    for c in 0..n.min(t.step.len()) {
                        let turn = t.step[c] * q;
                        if turn.abs() > 1e-3 {
                            let r =
                                (0.4 * joints[c].length).clamp(10.0 * px as f64, 40.0 * px as f64);
                            self.arc_arrow(start[c], r, abs[c], turn, px);
                        }
                    }
                    self.stroke(pixmap, ARROW.color(0.95), 2.0 * px, ts);
                }
                true
            }
            Detail::PseudoInverse(s) | Detail::Sdls(s) => {
                let smax = s.singular.first().map_or(0.0, |x| x.value);
                if smax <= 0.0 {
                    return true;
                }
                for (i, sv) in s.singular.iter().enumerate().take(SINGULAR_SHOWN) {
                    let colour = SINGULAR[i % SINGULAR.len()];
                    let len = (sv.value / smax).max(0.08) * 80.0 * px as f64;
                    let mut label_at = None;
                    for &(e, d) in &sv.directions {
                        let Some(eff) = sk.effectors().get(e) else {
                            continue;
                        };
                        let at = tip[eff.bone];
                        let l = d.length();
                        if l < 1e-9 {
                            continue;
                        }
                        let to = at + d / l * len;
                        self.arrow(at, to, px);
                        label_at.get_or_insert(to);
                    }
                    let alpha = if sv.used { 0.95 } else { 0.35 };
                    self.stroke(pixmap, colour.color(alpha), 1.8 * px, ts);
                    if self.style.hud
                        && let Some(p) = label_at
                    {
                        let o = fit.to_out(p + DVec2::new(4.0, 4.0) * px as f64);
                        let text = match sv.clamp {
                            Some(g) => format!(
                                "s{} {}  max {} deg",
                                i + 1,
                                super::text::short(sv.value),
                                super::text::short(g.to_degrees())
                            ),
                            None => format!("s{} {}", i + 1, super::text::short(sv.value)),
                        };
                        let c = if sv.used { colour } else { DIM };
                        // Kept inside the frame.
                        let w = super::text::char_width() * text.chars().count() as i32;
                        let x = (o.x as i32).min(pixmap.width() as i32 - w - 4).max(4);
                        let y = (o.y as i32).clamp(4, (pixmap.height() as i32 - 20).max(4));
                        super::text::text(pixmap, x, y, &text, c);
                    }
                }
                true
            }
            Detail::Genetic(g) => {
                // Worst first, so the best lands in front.
                let count = g.population.len();
                for (k, pose) in g.population.iter().enumerate().rev() {
                    if pose.len() != n {
                        continue;
                    }
                    let (s, t) = sk.positions_of(pose);
                    for c in 0..n {
                        self.pb.move_to(s[c].x as f32, s[c].y as f32);
                        self.pb.line_to(t[c].x as f32, t[c].y as f32);
                    }
                    if k == 0 {
                        self.stroke(pixmap, EFFECTOR.color(0.95), 2.5 * px, ts);
                    } else {
                        let fade = 1.0 - k as f32 / count.max(1) as f32;
                        self.stroke(pixmap, GHOST.color(0.08 + 0.3 * fade), 1.0 * px, ts);
                    }
                }
                true
            }
            _ => false,
        }
    }
}
