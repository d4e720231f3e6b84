//! Every body drawn by one path: limit wedges at each limited joint, the bones with stiffness as
//! colour and width, joint discs, red rings at a limit, the effectors, the active effector's
//! path and ring. What differs between a chain and another body is its look ([`Look`]), taken
//! from the body once per frame: a chain's bones are drawn as runs of equal stiffness along its
//! one branch and its effector in the chain's colour; any other body's bones are grouped by
//! stiffness, each effector in its own colour, large ones stamped from sprites.

#![allow(clippy::needless_range_loop)] // parallel per-bone arrays (start, tip, joints)

use glam::DVec2;
use tiny_skia::{LineCap, PixmapMut};

use super::palette::*;
use super::skeleton::{SPRITES_ABOVE, stamp};
use super::{AT_LIMIT, EFFECTOR, Frame, JOINT, Renderer, Rgb, ToColor, WEDGE, stiffness_color};
use crate::model::Skeleton;
use crate::scene::Scene;

/// How a body is drawn: its style, from the body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Look {
    /// Bones numbered along one branch (a chain): drawn as runs of equal stiffness, one
    /// target even before the first solve, no names, the chain's HUD and explanation.
    pub numbered: bool,
}

impl Look {
    pub(super) fn of(body: &Skeleton) -> Self {
        // One of the three places that ask whether a body is a chain, the renderer's only one:
        // a chain's look (runs of equal stiffness, one crosshair, its HUD) is its style, and
        // the goldens keep both looks.
        Look {
            numbered: body.is_chain(),
        }
    }
}

impl Renderer {
    /// One body: limit wedges (not when tinted), bones, joints, limit rings, effectors, the
    /// active effector. `tint`: the comparison mode's colour for this solver (translucent,
    /// stiffness not shown).
    pub(super) fn draw_body(
        &mut self,
        scene: &Scene,
        look: Look,
        tint: Option<Rgb>,
        Frame { ts, px, .. }: Frame,
        pixmap: &mut PixmapMut,
    ) {
        let sk = scene.body();
        let (start, tip) = sk.bone_positions();
        let joints = sk.joints();
        let n = joints.len();
        let mean_len = (joints.iter().map(|j| j.length).sum::<f64>() / n as f64) as f32;
        // Bone width: in proportion to the bones, within 1.5 .. 9 output pixels.
        let width = (0.16 * mean_len).clamp(1.5 * px, 9.0 * px);
        let sprites = !look.numbered && n + sk.effectors().len() > SPRITES_ABOVE;

        // Limit wedges: around each joint, from the parent's direction + min to + max.
        if self.style.limits && tint.is_none() {
            let mut abs = vec![0.0f64; n];
            for c in 0..n {
                let parent = sk.parents()[c].map_or(0.0, |p| abs[p]);
                abs[c] = parent + joints[c].angle;
                if let Some(l) = joints[c].limits {
                    let r = (0.55 * joints[c].length).clamp(6.0 * px as f64, 70.0 * px as f64);
                    self.wedge(start[c], r, parent + l.min, parent + l.max);
                    self.fill(pixmap, WEDGE.color(0.16), ts);
                    self.wedge(start[c], r, parent + l.min, parent + l.max);
                    self.stroke(pixmap, WEDGE.color(0.55), 1.0 * px, ts);
                }
            }
        }

        self.bones(sk, (&start, &tip), look, tint, width, ts, pixmap);
        if tint.is_none() && sk.slides() {
            self.telescopes(sk, (&start, &tip), (width, px), ts, pixmap);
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

        // Joints: discs when there is room, red rings where a joint sits at (or past) a limit.
        let joint_r = (0.75 * width).max(1.6 * px);
        let out = |p: DVec2| {
            DVec2::new(
                ts.sx as f64 * p.x + ts.tx as f64,
                ts.sy as f64 * p.y + ts.ty as f64,
            )
        };
        let alpha = if tint.is_some() { 0.75 } else { 1.0 };
        if mean_len / px >= 7.0 {
            for c in (0..n).filter(|&c| sk.parents()[c].is_some()) {
                if sprites {
                    stamp(self, pixmap, (0, JOINT, alpha, joint_r / px), out(start[c]));
                } else {
                    self.pb
                        .push_circle(start[c].x as f32, start[c].y as f32, joint_r);
                }
            }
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

        // Effectors: a disc each (a chain's in its colour, any other body's in the effector's;
        // one fill per colour), ringed in the solver's colour in the comparison mode.
        let order = sk.user_order();
        let colours = if look.numbered {
            1
        } else {
            EFFECTOR_PALETTE.len().min(order.len())
        };
        let colour = |k: usize| {
            if look.numbered {
                EFFECTOR
            } else {
                effector_color(k)
            }
        };
        if sprites {
            for (k, &e) in order.iter().enumerate() {
                let p = tip[sk.effectors()[e].bone];
                stamp(self, pixmap, (0, colour(k), 1.0, 5.0), out(p));
            }
        } else {
            for k in 0..colours {
                for &e in order.iter().skip(k).step_by(EFFECTOR_PALETTE.len()) {
                    let p = tip[sk.effectors()[e].bone];
                    self.pb.push_circle(p.x as f32, p.y as f32, 5.0 * px);
                }
                self.fill(pixmap, colour(k).color(1.0), ts);
            }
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

    /// The bones: in one stroke when tinted; else one stroke per stiffness, its width and
    /// colour (a chain's in runs along its branch, in order; any other body's grouped by
    /// stiffness value, butt-capped when its joints are stamped).
    #[allow(clippy::too_many_arguments)]
    fn bones(
        &mut self,
        sk: &Skeleton,
        (start, tip): (&[DVec2], &[DVec2]),
        look: Look,
        tint: Option<Rgb>,
        width: f32,
        ts: tiny_skia::Transform,
        pixmap: &mut PixmapMut,
    ) {
        let joints = sk.joints();
        let n = joints.len();
        if let Some(c) = tint {
            self.bones_path(sk, look, (start, tip));
            self.stroke(pixmap, c.color(0.75), width, ts);
            return;
        }
        let cap = if n + sk.effectors().len() > SPRITES_ABOVE && !look.numbered {
            LineCap::Butt
        } else {
            LineCap::Round
        };
        let mut done = vec![false; n];
        let mut b = 0;
        while b < n {
            let s = joints[b].stiffness;
            let mut last = None;
            for k in b..n {
                if !done[k] && joints[k].stiffness == s {
                    done[k] = true;
                    self.bone_path(start[k], tip[k], continues(sk, look, last, k));
                    last = Some(k);
                } else if look.numbered {
                    // A chain's run ends where the stiffness changes.
                    break;
                }
            }
            let w = width * (1.0 + 0.6 * (s / (1.0 + s)) as f32);
            self.stroke_capped(pixmap, stiffness_color(s).color(1.0), w, ts, cap);
            while b < n && done[b] {
                b += 1;
            }
        }
    }

    /// The sliding bones as telescopes: the outer sleeve (wider, darker) from the joint to the
    /// shortest length, the inner tube beyond it to the tip, a tick across at each end of the
    /// range and a thin line on to the longest.
    fn telescopes(
        &mut self,
        sk: &Skeleton,
        (start, tip): (&[DVec2], &[DVec2]),
        (width, px): (f32, f32),
        ts: tiny_skia::Transform,
        pixmap: &mut PixmapMut,
    ) {
        let slides =
            || (sk.joints().iter().enumerate()).filter_map(|(c, j)| j.slide.map(|s| (c, s)));
        let at = |c: usize, l: f64| {
            let u = (tip[c] - start[c]) / sk.joints()[c].length;
            (start[c] + u * l, u.perp())
        };
        for (c, s) in slides() {
            let (p, _) = at(c, s.min);
            self.pb.move_to(start[c].x as f32, start[c].y as f32);
            self.pb.line_to(p.x as f32, p.y as f32);
        }
        self.stroke(pixmap, SLEEVE.color(1.0), 1.9 * width, ts);
        for (c, s) in slides() {
            let (p, _) = at(c, s.max);
            self.pb.move_to(tip[c].x as f32, tip[c].y as f32);
            self.pb.line_to(p.x as f32, p.y as f32);
        }
        self.stroke(pixmap, SLEEVE.color(0.5), 1.0 * px, ts);
        let half = (1.3 * width) as f64;
        for (c, s) in slides() {
            for l in [s.min, s.max] {
                let (p, n) = at(c, l);
                let (a, b) = (p + n * half, p - n * half);
                self.pb.move_to(a.x as f32, a.y as f32);
                self.pb.line_to(b.x as f32, b.y as f32);
            }
        }
        self.stroke(pixmap, SLEEVE.color(0.9), 1.5 * px, ts);
    }

    /// Every bone into the path being built, in canonical order (a chain's as one line).
    pub(super) fn bones_path(
        &mut self,
        sk: &Skeleton,
        look: Look,
        (start, tip): (&[DVec2], &[DVec2]),
    ) {
        for b in 0..start.len() {
            self.bone_path(start[b], tip[b], continues(sk, look, b.checked_sub(1), b));
        }
    }

    fn bone_path(&mut self, start: DVec2, tip: DVec2, continues: bool) {
        if !continues {
            self.pb.move_to(start.x as f32, start.y as f32);
        }
        self.pb.line_to(tip.x as f32, tip.y as f32);
    }
}

/// Whether a chain's bone `k` continues the subpath of the bone `last` drawn just before it,
/// its parent (a chain is drawn as lines, not bone by bone).
fn continues(sk: &Skeleton, look: Look, last: Option<usize>, k: usize) -> bool {
    look.numbered && last.is_some() && sk.parents()[k] == last
}
