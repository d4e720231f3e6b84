//! Watching a solve: the poses of one solve's earlier iterations as fading ghosts, what the
//! solver computed in the iteration shown (the gradient's arc arrows and probe poses, CCD's
//! turn, FABRIK's two passes, DLS's Jacobian columns and damping), and the error landscape of
//! two joints as a heatmap with the solve's path and the slice's minimum.
//!
//! The scene drawn underneath holds the chain in the shown iteration's pose; the overlays are
//! drawn on the pose before it, where the solver computed them.

use super::landscape_panel::draw_landscape;
use super::palette::*;
use glam::DVec2;
use tiny_skia::PixmapMut;

use super::text::short;
use super::{Renderer, Rgb, ToColor};
use crate::landscape::Landscape;
use crate::model::Skeleton;
use crate::solve::SolverKind;
use crate::solve::iterations::{Detail, GradientMove, Iteration};

/// Samples per side of the landscape a panel shows (the window's and a rendered script's).
pub const LANDSCAPE_SAMPLES: usize = 128;
/// Most ghosts drawn (the latest; older ones fade out anyway).
const MAX_GHOSTS: usize = 60;

/// One solve to show, iteration by iteration.
#[derive(Debug, Clone, Copy)]
pub struct ExplainView<'a> {
    /// The pose at the start of the solve.
    pub start: &'a [f64],
    /// Its iterations.
    pub iterations: &'a [Iteration],
    /// How many iterations are applied in the pose shown (0: the start).
    pub shown: usize,
    /// The solver that took them.
    pub kind: SolverKind,
    /// The joint whose probe poses the gradient view draws (default: the first).
    pub selected: Option<usize>,
    /// Earlier poses of this solve as ghosts.
    pub ghosts: bool,
    /// The solver's own view of the iteration shown.
    pub explain: bool,
    /// The landscape panel.
    pub landscape: Option<&'a Landscape>,
}

impl ExplainView<'_> {
    /// The ghosts drawn: the poses after the latest iterations before the one shown.
    pub(super) fn ghosts(&self) -> std::ops::Range<usize> {
        self.shown.saturating_sub(MAX_GHOSTS)..self.shown
    }

    /// The opacity of the ghost of pose `k`: the newest (the pose before the shown one) the
    /// most opaque.
    pub(super) fn ghost_alpha(&self, k: usize) -> f32 {
        let age = (self.shown - k) as f32;
        (0.55 / age.sqrt()).max(0.06)
    }

    /// The pose after `k` iterations (0: the start).
    pub fn pose(&self, k: usize) -> &[f64] {
        if k == 0 {
            self.start
        } else {
            &self.iterations[k - 1].angles
        }
    }
}

/// Positions of `chain`'s joints in the pose `angles` (`n + 1`).
fn posed(chain: &Skeleton, angles: &[f64], out: &mut Vec<DVec2>) {
    out.clear();
    out.push(chain.base());
    let segments = chain
        .joints()
        .iter()
        .zip(angles)
        .map(|(j, &a)| (j.length, a));
    crate::model::walk(chain.base(), segments, f64::sin_cos, |p| out.push(p));
}

impl Renderer {
    /// Under the body: the ghosts of the poses before the one shown, older ones fainter,
    /// bone by bone (a chain's as one line).
    pub(super) fn draw_ghosts(
        &mut self,
        body: &Skeleton,
        look: super::body::Look,
        view: &ExplainView,
        super::Frame { ts, px, .. }: super::Frame,
        pixmap: &mut PixmapMut,
    ) {
        if !view.ghosts || view.shown == 0 {
            return;
        }
        for k in view.ghosts() {
            let pose = view.pose(k);
            if pose.len() != body.len() {
                continue;
            }
            let (start, tip) = body.positions_of(pose);
            self.bones_path(body, look, (&start, &tip));
            self.stroke(pixmap, GHOST.color(view.ghost_alpha(k)), 1.5 * px, ts);
        }
    }

    pub(super) fn polyline(&mut self, pos: &[DVec2]) {
        if let Some(p) = pos.first() {
            self.pb.move_to(p.x as f32, p.y as f32);
            for p in &pos[1..] {
                self.pb.line_to(p.x as f32, p.y as f32);
            }
        }
    }

    /// An arc about `c` of radius `r` from angle `a0` turning by `turn` (radians), with an
    /// arrowhead at its end.
    pub(super) fn arc_arrow(&mut self, c: DVec2, r: f64, a0: f64, turn: f64, px: f32) {
        let steps = ((turn.abs() / 0.08).ceil() as usize).clamp(2, 64);
        let at = |a: f64| c + r * DVec2::new(a.cos(), a.sin());
        let p0 = at(a0);
        self.pb.move_to(p0.x as f32, p0.y as f32);
        for k in 1..=steps {
            let p = at(a0 + turn * k as f64 / steps as f64);
            self.pb.line_to(p.x as f32, p.y as f32);
        }
        // Arrowhead: two short strokes back from the tip, along the tangent.
        let a1 = a0 + turn;
        let tip = at(a1);
        let tangent = DVec2::new(-a1.sin(), a1.cos()) * turn.signum();
        let normal = DVec2::new(a1.cos(), a1.sin());
        let h = 6.0 * px as f64;
        for side in [1.0, -1.0] {
            let q = tip - h * tangent + 0.6 * h * side * normal;
            self.pb.move_to(tip.x as f32, tip.y as f32);
            self.pb.line_to(q.x as f32, q.y as f32);
        }
    }

    pub(super) fn arrow(&mut self, from: DVec2, to: DVec2, px: f32) {
        self.pb.move_to(from.x as f32, from.y as f32);
        self.pb.line_to(to.x as f32, to.y as f32);
        let d = to - from;
        let len = d.length();
        if len < 1e-9 {
            return;
        }
        let u = d / len;
        let n = DVec2::new(-u.y, u.x);
        let h = (6.0 * px as f64).min(0.5 * len);
        for side in [1.0, -1.0] {
            let q = to - h * u + 0.6 * h * side * n;
            self.pb.move_to(to.x as f32, to.y as f32);
            self.pb.line_to(q.x as f32, q.y as f32);
        }
    }

    /// Over the chain: the solver's view of the iteration shown, drawn on the pose before it.
    pub(super) fn draw_explain(
        &mut self,
        chain: &Skeleton,
        target: DVec2,
        view: &ExplainView,
        frame: super::Frame,
        pixmap: &mut PixmapMut,
    ) {
        if !view.explain || view.shown == 0 || view.shown > view.iterations.len() {
            return;
        }
        let super::Frame { ts, px, .. } = frame;
        let it = &view.iterations[view.shown - 1];
        if self.draw_method_explain(chain, view.pose(view.shown - 1), &it.detail, frame, pixmap) {
            return;
        }
        let mut pos = Vec::new();
        posed(chain, view.pose(view.shown - 1), &mut pos);
        let n = chain.len();
        let joints = chain.joints();
        // Arc radius per joint: in proportion to its segment, within 10 .. 40 output pixels.
        let radius = |i: usize| (0.4 * joints[i].length).clamp(10.0 * px as f64, 40.0 * px as f64);
        let mut abs = Vec::with_capacity(n);
        let mut a = 0.0;
        for &x in view.pose(view.shown - 1) {
            a += x;
            abs.push(a);
        }
        match &it.detail {
            Detail::Gradient(g) => {
                // Arc arrows: the turn the step gives each joint (against the gradient),
                // the largest a quarter turn.
                let gmax = g.gradient.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                if gmax > 0.0 {
                    for (i, &gi) in g.gradient.iter().enumerate() {
                        let turn = -gi / gmax * std::f64::consts::FRAC_PI_2;
                        if turn.abs() > 1e-3 {
                            self.arc_arrow(pos[i], radius(i), abs[i], turn, px);
                        }
                    }
                    self.stroke(pixmap, ARROW.color(0.95), 2.0 * px, ts);
                }
                // The selected joint's two probe poses, thin.
                let s = view.selected.filter(|&s| s < n).unwrap_or(0);
                for (sign, color) in [(1.0, PLUS), (-1.0, MINUS)] {
                    let mut probed = view.pose(view.shown - 1).to_vec();
                    probed[s] += sign * g.probe;
                    let mut pp = Vec::new();
                    posed(chain, &probed, &mut pp);
                    self.polyline(&pp);
                    self.stroke(pixmap, color.color(0.8), 1.0 * px, ts);
                }
            }
            Detail::Ccd(c) => {
                // Every joint's turn as a small arc; the largest with its lines to the
                // effector and the target.
                let big = c
                    .turns
                    .iter()
                    .max_by(|a, b| a.turn.abs().total_cmp(&b.turn.abs()));
                for t in &c.turns {
                    if t.turn.abs() > 1e-4 && t.joint < n {
                        let u = t.effector - t.pivot;
                        self.arc_arrow(t.pivot, radius(t.joint), u.y.atan2(u.x), t.turn, px);
                    }
                }
                self.stroke(pixmap, TURN.color(0.6), 1.5 * px, ts);
                if let Some(t) = big {
                    self.pb.move_to(t.pivot.x as f32, t.pivot.y as f32);
                    self.pb.line_to(t.effector.x as f32, t.effector.y as f32);
                    self.stroke(pixmap, super::EFFECTOR.color(0.9), 1.2 * px, ts);
                    self.pb.move_to(t.pivot.x as f32, t.pivot.y as f32);
                    self.pb.line_to(target.x as f32, target.y as f32);
                    self.stroke(pixmap, super::TARGET.color(0.9), 1.2 * px, ts);
                    let u = t.effector - t.pivot;
                    let r = (0.5 * u.length()).clamp(12.0 * px as f64, 60.0 * px as f64);
                    self.arc_arrow(t.pivot, r, u.y.atan2(u.x), t.turn, px);
                    self.stroke(pixmap, TURN.color(1.0), 2.5 * px, ts);
                    self.pb
                        .push_circle(t.pivot.x as f32, t.pivot.y as f32, 6.0 * px);
                    self.stroke(pixmap, TURN.color(1.0), 2.0 * px, ts);
                }
            }
            Detail::Fabrik(f) => {
                let (forward, backward) = f.joints_of_chain(chain.base());
                for (pts, color) in [(&forward, FORWARD), (&backward, BACKWARD)] {
                    self.polyline(pts);
                    self.stroke(pixmap, color.color(0.85), 1.5 * px, ts);
                    for p in pts.iter() {
                        self.pb.push_circle(p.x as f32, p.y as f32, 4.0 * px);
                    }
                    self.fill(pixmap, color.color(0.95), ts);
                }
            }
            Detail::JacobianTranspose(_)
            | Detail::PseudoInverse(_)
            | Detail::Sdls(_)
            | Detail::Genetic(_)
            | Detail::Slide(_)
            | Detail::Restart(_) => {}
            Detail::Dls(d) => {
                // Each joint's column as an arrow at the effector: where a turn of that joint
                // moves it; the longest 80 output pixels.
                let e = pos[n];
                if let Some((_, cols)) = d.columns.first() {
                    let cmax = cols.iter().fold(0.0f64, |m, c| m.max(c.length()));
                    if cmax > 0.0 {
                        let scale = 80.0 * px as f64 / cmax;
                        for c in cols {
                            self.arrow(e, e + *c * scale, px);
                        }
                        self.stroke(pixmap, ARROW.color(0.85), 1.5 * px, ts);
                    }
                }
            }
        }
    }
}

/// The landscape panel (with the solve's path up to the iteration shown) and the caption,
/// under the HUD panel (whose bottom edge is `below`; 0 without it).
pub(super) fn draw_overlay_panels(
    r: &mut Renderer,
    v: &ExplainView,
    below: i32,
    pixmap: &mut PixmapMut,
) {
    if let Some(l) = v.landscape {
        let path: Vec<(f64, f64)> = (0..=v.shown.min(v.iterations.len()))
            .map(|k| v.pose(k))
            .filter(|p| p.len() > l.joints.1)
            .map(|p| (p[l.joints.0], p[l.joints.1]))
            .collect();
        draw_landscape(r, l, &path, pixmap);
    }
    let lines = caption(v);
    super::text::text_panel(pixmap, 4, below + 6, &lines, 6, 0, 0, super::panel_color());
}

/// The caption of the iteration shown: which, `err`, the distance and the solver's numbers.
fn caption(view: &ExplainView) -> Vec<(Rgb, String)> {
    let total = view.iterations.len();
    let mut lines = vec![(
        TEXT,
        format!(
            "{}  iteration {} of {}",
            view.kind.name(),
            view.shown,
            total
        ),
    )];
    if view.shown == 0 || view.shown > total {
        lines.push((DIM, "the pose before the solve".into()));
        return lines;
    }
    let it = &view.iterations[view.shown - 1];
    // A joint's turn within half a turn: a recorded step of a whole turn and more (the last
    // one, onto the result's reduced angle) turns the joint the other way round.
    let step = it
        .step
        .iter()
        .fold(0.0f64, |m, s| m.max(crate::model::wrap(*s).abs()));
    lines.push((
        TEXT,
        format!(
            "err {}  error {} px  largest turn {} deg",
            short(it.err),
            short(it.error_px),
            short(step.to_degrees())
        ),
    ));
    let own = match &it.detail {
        Detail::Gradient(g) => match (g.how, g.step_scale) {
            (GradientMove::None, _) => "no step lowers err: the solve ends here".to_string(),
            (GradientMove::Hop, _) => {
                "hop: stuck near the targets, a seeded kick, then a new descent".to_string()
            }
            (GradientMove::Back, _) => "back to the best pose the hops found".to_string(),
            (how, Some(t)) => format!("{}  t {}  (arrows: -gradient)", how.name(), short(t)),
            (how, None) => how.name().to_string(),
        },
        Detail::Ccd(c) => {
            let big = c
                .turns
                .iter()
                .max_by(|a, b| a.turn.abs().total_cmp(&b.turn.abs()));
            match big {
                Some(t) => format!(
                    "sweep from the tip; joint {} turned most, {} deg",
                    t.joint,
                    short(t.turn.to_degrees())
                ),
                None => "sweep".into(),
            }
        }
        Detail::Fabrik(f) => format!(
            "forward pass (orange), backward pass (blue){}",
            if f.accepted { "" } else { "; not kept" }
        ),
        Detail::Dls(d) => format!(
            "Jacobian columns at the effector; damping {} px",
            short(d.damping)
        ),
        Detail::JacobianTranspose(t) => format!(
            "arcs: each joint's step  alpha {}  taken {}",
            short(t.alpha),
            short(t.scale)
        ),
        Detail::PseudoInverse(d) => format!(
            "singular directions at the effector: {} of {} used  taken {}",
            d.singular.iter().filter(|s| s.used).count(),
            d.singular.len(),
            short(d.scale)
        ),
        Detail::Sdls(d) => format!(
            "singular directions, each clamped on its own; taken {}",
            short(d.scale)
        ),
        Detail::Genetic(g) => format!(
            "generation of {}: best err {}  mutation {} deg",
            g.population.len(),
            g.errs.first().map_or("-".into(), |e| short(*e)),
            short(g.sigma.to_degrees())
        ),
        Detail::Slide(d) => {
            let big = d.step.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            format!(
                "the lengths' step: the angles held, the sliding bones' lengths by up to {} px",
                short(big)
            )
        }
        Detail::Restart(r) if r.back => format!(
            "back to the best pose found: the end of {}",
            if r.restart == 0 {
                "the first run".to_string()
            } else {
                format!("restart {}", r.restart)
            }
        ),
        Detail::Restart(r) => format!(
            "restart {}: a new start from a pose drawn within the limits",
            r.restart
        ),
    };
    lines.push((DIM, own));
    lines
}
