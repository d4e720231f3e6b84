//! Watching a solve: the poses of one solve's earlier iterations as fading ghosts, what the
//! solver computed in the iteration shown (the gradient's arc arrows and probe poses, CCD's
//! turn, FABRIK's two passes, DLS's Jacobian columns and damping), and the error landscape of
//! two joints as a heatmap with the solve's path and the slice's minimum.
//!
//! The scene drawn underneath holds the chain in the shown iteration's pose; the overlays are
//! drawn on the pose before it, where the solver computed them.

use glam::DVec2;
use tiny_skia::{Color, FilterQuality, Pixmap, PixmapMut, PixmapPaint, Transform};

use super::hud::{char_width, fill_rect, short, text};
use super::{Renderer, Rgb, ToColor};
use crate::landscape::Landscape;
use crate::model::Chain;
use crate::model::Skeleton;
use crate::solve::SolverKind;
use crate::solve::iterations::{Detail, GradientMove, Iteration};

const GHOST: Rgb = Rgb(0xc8, 0xcc, 0xd8);
const ARROW: Rgb = Rgb(0xff, 0xc4, 0x3d);
const PLUS: Rgb = Rgb(0x5a, 0xe0, 0x9a);
const MINUS: Rgb = Rgb(0xff, 0x7a, 0x7a);
const FORWARD: Rgb = Rgb(0xff, 0x9e, 0x3d);
const BACKWARD: Rgb = Rgb(0x5a, 0xc8, 0xff);
const TURN: Rgb = Rgb(0xff, 0xd0, 0x60);
const TEXT: Rgb = Rgb(0xe8, 0xea, 0xf0);
const DIM: Rgb = Rgb(0x9a, 0xa0, 0xb0);
const WHITE: Rgb = Rgb(0xff, 0xff, 0xff);
/// Side of the landscape panel's heatmap, output pixels.
pub const LANDSCAPE_SIDE: u32 = 256;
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
    fn ghosts(&self) -> std::ops::Range<usize> {
        self.shown.saturating_sub(MAX_GHOSTS)..self.shown
    }

    /// The opacity of the ghost of pose `k`: the newest (the pose before the shown one) the
    /// most opaque.
    fn ghost_alpha(&self, k: usize) -> f32 {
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
fn posed(chain: &Chain, angles: &[f64], out: &mut Vec<DVec2>) {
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
    /// Under the chain: the ghosts of the poses before the one shown, older ones fainter.
    pub(super) fn draw_ghosts(
        &mut self,
        chain: &Chain,
        view: &ExplainView,
        px: f32,
        ts: Transform,
        pixmap: &mut PixmapMut,
    ) {
        if !view.ghosts || view.shown == 0 {
            return;
        }
        let mut pos = Vec::new();
        for k in view.ghosts() {
            posed(chain, view.pose(k), &mut pos);
            self.polyline(&pos);
            self.stroke(pixmap, GHOST.color(view.ghost_alpha(k)), 1.5 * px, ts);
        }
    }

    fn polyline(&mut self, pos: &[DVec2]) {
        if let Some(p) = pos.first() {
            self.pb.move_to(p.x as f32, p.y as f32);
            for p in &pos[1..] {
                self.pb.line_to(p.x as f32, p.y as f32);
            }
        }
    }

    /// An arc about `c` of radius `r` from angle `a0` turning by `turn` (radians), with an
    /// arrowhead at its end.
    fn arc_arrow(&mut self, c: DVec2, r: f64, a0: f64, turn: f64, px: f32) {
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

    fn arrow(&mut self, from: DVec2, to: DVec2, px: f32) {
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
        chain: &Chain,
        target: DVec2,
        view: &ExplainView,
        px: f32,
        ts: Transform,
        pixmap: &mut PixmapMut,
    ) {
        if !view.explain || view.shown == 0 || view.shown > view.iterations.len() {
            return;
        }
        let it = &view.iterations[view.shown - 1];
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
                for (pts, color) in [(&f.forward, FORWARD), (&f.backward, BACKWARD)] {
                    self.polyline(pts);
                    self.stroke(pixmap, color.color(0.85), 1.5 * px, ts);
                    for p in pts.iter() {
                        self.pb.push_circle(p.x as f32, p.y as f32, 4.0 * px);
                    }
                    self.fill(pixmap, color.color(0.95), ts);
                }
            }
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
    super::hud::text_panel(pixmap, 4, below + 6, &lines, 6, 0, 0, super::panel_color());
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
    let step = it.step.iter().fold(0.0f64, |m, s| m.max(s.abs()));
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
    };
    lines.push((DIM, own));
    lines
}

/// The landscape panel: the heatmap (viridis, forbidden cells hatched), axis names and
/// ranges, a colour legend, the solve's path up to the iteration shown, the held pose ringed
/// and the slice's minimum marked. Bottom right of the output.
fn draw_landscape(r: &mut Renderer, l: &Landscape, path: &[(f64, f64)], pixmap: &mut PixmapMut) {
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
    // The held pose ringed, the minimum as a cross.
    let at = to_px(l.at.0, l.at.1);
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
        "ring: the pose  cross: lowest allowed",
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
            if !l.allowed[i] {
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

/// The colour of effector `e` (its index in [`Skeleton::effectors`]): its place in the
/// user's order picks it, as everywhere else.
fn colour_of(sk: &Skeleton, e: usize) -> Rgb {
    let k = sk.user_order().iter().position(|&x| x == e).unwrap_or(e);
    super::effector_color(k)
}

impl Renderer {
    /// A skeleton's ghosts: the poses before the one shown, older ones fainter.
    pub(super) fn draw_tree_ghosts(
        &mut self,
        sk: &Skeleton,
        view: &ExplainView,
        px: f32,
        ts: Transform,
        pixmap: &mut PixmapMut,
    ) {
        if !view.ghosts || view.shown == 0 {
            return;
        }
        for k in view.ghosts() {
            let pose = view.pose(k);
            if pose.len() != sk.len() {
                continue;
            }
            let (start, tip) = sk.positions_of(pose);
            for (s, t) in start.iter().zip(&tip) {
                self.pb.move_to(s.x as f32, s.y as f32);
                self.pb.line_to(t.x as f32, t.y as f32);
            }
            self.stroke(pixmap, GHOST.color(view.ghost_alpha(k)), 1.5 * px, ts);
        }
    }

    /// A skeleton's view of the iteration shown, on the pose before it: at a joint several
    /// effectors pull on, each effector's part in its colour and the combination in white.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn draw_tree_explain(
        &mut self,
        sk: &Skeleton,
        targets: &[Option<DVec2>],
        view: &ExplainView,
        px: f32,
        ts: Transform,
        pixmap: &mut PixmapMut,
    ) {
        if !view.explain || view.shown == 0 || view.shown > view.iterations.len() {
            return;
        }
        let before = view.pose(view.shown - 1);
        if before.len() != sk.len() {
            return;
        }
        let it = &view.iterations[view.shown - 1];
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
