//! Watching a skeleton's solve: its ghosts, and each solver's picture of an iteration with
//! every effector's part in its colour and their combination in white.

use glam::DVec2;
use tiny_skia::PixmapMut;

use super::explain::*;
use super::palette::*;
use super::{Renderer, Rgb, ToColor};
use crate::model::Skeleton;
use crate::solve::iterations::Detail;

/// The colour of effector `e` (its index in [`Skeleton::effectors`]): its place in the
/// user's order picks it, as everywhere else.
fn colour_of(sk: &Skeleton, e: usize) -> Rgb {
    let k = sk.user_order().iter().position(|&x| x == e).unwrap_or(e);
    super::effector_color(k)
}

impl Renderer {
    /// A skeleton's view of the iteration shown, on the pose before it: at a joint several
    /// effectors pull on, each effector's part in its colour and the combination in white.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn draw_skeleton_explain(
        &mut self,
        sk: &Skeleton,
        targets: &[Option<DVec2>],
        view: &ExplainView,
        frame: super::Frame,
        pixmap: &mut PixmapMut,
    ) {
        let super::Frame { ts, px, .. } = frame;
        if !view.explain || view.shown == 0 || view.shown > view.iterations.len() {
            return;
        }
        let before = view.pose(view.shown - 1);
        if before.len() != sk.len() {
            return;
        }
        let it = &view.iterations[view.shown - 1];
        if self.draw_method_explain(sk, before, &it.detail, frame, pixmap) {
            return;
        }
        let (start, tip) = sk.positions_of(before);
        let joints = sk.joints();
        let n = sk.len();
        let mut abs = vec![0.0f64; n];
        for c in 0..n {
            abs[c] = sk.parents()[c].map_or(0.0, |p| abs[p]) + before[c];
        }
        let radius = |c: usize| (0.4 * joints[c].length).clamp(12.0 * px as f64, 40.0 * px as f64);
        let ring = 5.0 * px as f64;
        match &it.detail {
            Detail::Gradient(g) => {
                // Per effector its share of each joint's -gradient, stacked outward; the whole
                // in white outside them. The largest share or sum a quarter turn.
                let gmax = g
                    .gradient
                    .iter()
                    .chain(g.contributions.iter().flat_map(|(_, c)| c.iter()))
                    .fold(0.0f64, |m, x| m.max(x.abs()));
                if gmax <= 0.0 {
                    return;
                }
                let q = std::f64::consts::FRAC_PI_2 / gmax;
                for c in 0..n {
                    let shares: Vec<(usize, f64)> = g
                        .contributions
                        .iter()
                        .map(|(e, v)| (*e, v[c]))
                        .filter(|(_, x)| x.abs() * q > 1e-3)
                        .collect();
                    let a0 = abs[c];
                    if shares.len() > 1 {
                        for (k, &(e, x)) in shares.iter().enumerate() {
                            self.arc_arrow(start[c], radius(c) + k as f64 * ring, a0, -x * q, px);
                            self.stroke(pixmap, colour_of(sk, e).color(0.95), 1.8 * px, ts);
                        }
                    }
                    let turn = -g.gradient[c] * q;
                    if turn.abs() > 1e-3 {
                        let r = radius(c) + shares.len().max(1) as f64 * ring;
                        self.arc_arrow(start[c], r, a0, turn, px);
                        let colour = if shares.len() > 1 { WHITE } else { ARROW };
                        self.stroke(pixmap, colour.color(0.95), 2.0 * px, ts);
                    }
                }
            }
            Detail::Ccd(cd) => {
                for (t, asks) in cd.turns.iter().zip(cd.contributions.iter()) {
                    let a0 = abs[t.joint];
                    let r = radius(t.joint);
                    if asks.len() > 1 {
                        for (k, &(e, x)) in asks.iter().enumerate() {
                            if x.abs() > 1e-4 {
                                self.arc_arrow(t.pivot, r + k as f64 * ring, a0, x, px);
                                self.stroke(pixmap, colour_of(sk, e).color(0.95), 1.8 * px, ts);
                            }
                        }
                    }
                    if t.turn.abs() > 1e-4 {
                        let rr = r + asks.len().max(1) as f64 * ring;
                        self.arc_arrow(t.pivot, rr, a0, t.turn, px);
                        let colour = if asks.len() > 1 { WHITE } else { TURN };
                        self.stroke(pixmap, colour.color(0.95), 2.0 * px, ts);
                    }
                }
            }
            Detail::Fabrik(f) => {
                // Forward pass (proposed tips) and backward pass (tips) as dots.
                for (pts, colour) in [(&f.forward, FORWARD), (&f.backward, BACKWARD)] {
                    for p in pts.iter().filter(|p| p.is_finite()) {
                        self.pb.push_circle(p.x as f32, p.y as f32, 3.0 * px);
                    }
                    self.fill(pixmap, colour.color(0.9), ts);
                }
                // Each sub-base: the branches' proposals joined to their centroid.
                for sb in &f.sub_bases {
                    for (e, p) in &sb.proposals {
                        self.pb.move_to(p.x as f32, p.y as f32);
                        self.pb.line_to(sb.centroid.x as f32, sb.centroid.y as f32);
                        self.stroke(pixmap, DIM.color(0.8), 1.0 * px, ts);
                        self.pb.push_circle(p.x as f32, p.y as f32, 4.0 * px);
                        let colour = e.map_or(DIM, |e| colour_of(sk, e));
                        self.fill(pixmap, colour.color(1.0), ts);
                    }
                    let c = sb.centroid;
                    self.pb.push_circle(c.x as f32, c.y as f32, 5.0 * px);
                    self.stroke(pixmap, WHITE.color(1.0), 2.0 * px, ts);
                }
                // Each effector's line to its target, faint, in its colour.
                for (k, &e) in sk.user_order().iter().enumerate() {
                    if let Some(t) = targets.get(e).copied().flatten() {
                        let p = tip[sk.effectors()[e].bone];
                        self.pb.move_to(p.x as f32, p.y as f32);
                        self.pb.line_to(t.x as f32, t.y as f32);
                        self.stroke(pixmap, super::effector_color(k).color(0.4), 1.0 * px, ts);
                    }
                }
            }
            Detail::JacobianTranspose(_)
            | Detail::PseudoInverse(_)
            | Detail::Sdls(_)
            | Detail::Genetic(_)
            | Detail::Slide(_)
            | Detail::Restart(_) => {}
            Detail::Dls(d) => {
                // Each effector's columns as arrows at that effector, in its colour.
                let cmax = d
                    .columns
                    .iter()
                    .flat_map(|(_, c)| c.iter())
                    .fold(0.0f64, |m, c| m.max(c.length()));
                if cmax <= 0.0 {
                    return;
                }
                let scale = 80.0 * px as f64 / cmax;
                for (e, cols) in &d.columns {
                    let at = tip[sk.effectors()[*e].bone];
                    for c in cols.iter().filter(|c| **c != DVec2::ZERO) {
                        self.arrow(at, at + *c * scale, px);
                    }
                    self.stroke(pixmap, colour_of(sk, *e).color(0.9), 1.5 * px, ts);
                }
            }
        }
    }
}
