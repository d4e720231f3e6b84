//! Target-path scripts: a TOML file that describes a whole replay. `[canvas]` (size, background,
//! fps), `[chain]` and `[solver]` (the fields of `solve --chain`), `[style]` (what to draw), and
//! `[path]`: keyframes, a shape, or per-frame samples (what a recording from the window writes).
//! [`Script::target_at`] gives the target of frame `k`; every error names the file, line and field.

use std::f64::consts::TAU;
use std::path::Path;

use glam::DVec2;
use serde::Deserialize;
use toml::Spanned;

mod kind;
mod samples;
pub mod skeleton;
pub mod write;

pub use kind::{FileKind, kind_of};

use crate::error::{Error, Num};
use crate::limits::{MAX_COORD, MAX_SIDE};
use crate::settings::{
    ChainSettings, Numbers, Origin, RawChain, RawSolver, SolverSettings, Source,
};
use crate::style::{Rgb, Style};
use skeleton::RawSkeleton;

/// The canvas of a script: the scene's own coordinate space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Canvas {
    /// Width, scene pixels.
    pub width: u32,
    /// Height, scene pixels.
    pub height: u32,
    /// Background colour.
    pub background: Rgb,
    /// Frames per second.
    pub fps: f64,
    /// One frame per solve, or one per iteration of each solve.
    pub timeline: Timeline,
}

/// What one frame of a replay is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Timeline {
    /// One frame per solve (per step of the target path), the pose it ends in.
    #[default]
    Solves,
    /// One frame per iteration of each solve, the pose after it (a solve of no iterations:
    /// one frame); `[style]`'s ghosts, explain and landscape show each iteration.
    Iterations,
}

impl Default for Canvas {
    fn default() -> Self {
        Self {
            width: 640,
            height: 480,
            background: Style::default().background,
            fps: 30.0,
            timeline: Timeline::Solves,
        }
    }
}

/// How keyframes are joined.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolation {
    /// Straight lines, constant speed between keys.
    Linear,
    /// Catmull-Rom through the keys (passes every key, smooth velocity).
    Smooth,
}

/// A parametric shape traced over `duration` seconds, then repeated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// A circle around `center`.
    Circle {
        /// Centre.
        center: DVec2,
        /// Radius.
        radius: f64,
    },
    /// An axis-aligned ellipse.
    Ellipse {
        /// Centre.
        center: DVec2,
        /// Radii along x and y.
        radii: DVec2,
    },
    /// `center + radii * (sin(a t + phase), sin(b t))`, t over one period.
    Lissajous {
        /// Centre.
        center: DVec2,
        /// Amplitudes along x and y.
        radii: DVec2,
        /// Frequencies a and b (whole numbers close the figure; 1, 2 is a figure eight).
        frequencies: (f64, f64),
        /// Phase of x, radians.
        phase: f64,
    },
    /// From `from` to `to` and back.
    Line {
        /// One end.
        from: DVec2,
        /// The other end.
        to: DVec2,
    },
}

/// Where the target goes.
#[derive(Debug, Clone, PartialEq)]
pub enum TargetPath {
    /// Keys `(t seconds, point)`, strictly increasing in time, joined by `interpolation`.
    Keyframes {
        /// The keys.
        points: Vec<(f64, DVec2)>,
        /// How they are joined.
        interpolation: Interpolation,
    },
    /// A shape traced once per `duration`, `loops` times.
    Shape {
        /// The shape.
        shape: Shape,
        /// Seconds per loop.
        duration: f64,
        /// How many loops.
        loops: f64,
    },
    /// One target per frame.
    Samples(Vec<DVec2>),
}

/// A whole replay.
#[derive(Debug, Clone)]
pub struct Script {
    /// The canvas.
    pub canvas: Canvas,
    /// The chain, unvalidated (build with [`ChainSettings::build`]).
    pub chain: ChainSettings,
    /// The solver.
    pub solver: SolverSettings,
    /// What to draw.
    pub style: Style,
    /// The target path (of a skeleton script: its first effector's, see `skeleton`).
    pub path: TargetPath,
    /// A skeleton script: the skeleton and each effector's path (`[skeleton]` replaces
    /// `[chain]`; `None` for a chain).
    pub skeleton: Option<SkeletonScript>,
    /// The file it was read from (for messages).
    pub file: std::path::PathBuf,
}

/// The skeleton of a script and a path per effector.
#[derive(Debug, Clone, PartialEq)]
pub struct SkeletonScript {
    /// The skeleton at frame 0.
    pub skeleton: crate::model::Skeleton,
    /// Per effector (in [`crate::Skeleton::effectors`] order): its path, `None` if free.
    pub paths: Vec<Option<TargetPath>>,
}

impl SkeletonScript {
    /// The targets of frame `k` at `fps`: each effector's path at that frame, a path that has
    /// ended holding its last target; `None` for a free effector.
    pub fn targets_at(&self, k: u64, fps: f64) -> Vec<Option<DVec2>> {
        self.paths
            .iter()
            .map(|p| {
                let p = p.as_ref()?;
                let last = p.frame_count_at(fps).saturating_sub(1);
                // A sample `[]` is a frame without a target.
                p.target_at(k.min(last), fps)
                    .filter(|t| !samples::is_free(*t))
            })
            .collect()
    }
}

impl Script {
    /// Frames in the replay at the canvas fps (samples: one per sample; a skeleton's: its
    /// longest path's).
    pub fn frame_count(&self) -> u64 {
        self.frame_count_at(self.canvas.fps)
    }

    /// Frames at `fps`.
    pub fn frame_count_at(&self, fps: f64) -> u64 {
        match &self.skeleton {
            Some(sk) => sk
                .paths
                .iter()
                .flatten()
                .map(|p| p.frame_count_at(fps))
                .max()
                .unwrap_or(1),
            None => self.path.frame_count_at(fps),
        }
    }

    /// The target of frame `k` at `fps` (`k / fps` seconds in); `None` for a path without a
    /// single key or sample (a parsed script always has one).
    pub fn target_at(&self, k: u64, fps: f64) -> Option<DVec2> {
        self.path.target_at(k, fps)
    }
}

impl TargetPath {
    /// Frames of this path at `fps` (samples: one per sample).
    pub fn frame_count_at(&self, fps: f64) -> u64 {
        match self {
            TargetPath::Samples(s) => s.len() as u64,
            TargetPath::Keyframes { points, .. } => {
                let last = points.last().map_or(0.0, |p| p.0);
                (last * fps).floor() as u64 + 1
            }
            TargetPath::Shape {
                duration, loops, ..
            } => ((duration * loops * fps).round() as u64).max(1),
        }
    }

    /// The target of frame `k` at `fps`; `None` for a path without a single key or sample.
    pub fn target_at(&self, k: u64, fps: f64) -> Option<DVec2> {
        Some(match self {
            TargetPath::Samples(s) => *s.get((k as usize).min(s.len().checked_sub(1)?))?,
            TargetPath::Keyframes {
                points,
                interpolation,
            } => {
                if points.is_empty() {
                    return None;
                }
                keyframe_at(points, *interpolation, k as f64 / fps)
            }
            TargetPath::Shape {
                shape, duration, ..
            } => {
                let u = (k as f64 / fps / duration).fract();
                shape_at(shape, u)
            }
        })
    }
}

fn keyframe_at(points: &[(f64, DVec2)], interp: Interpolation, t: f64) -> DVec2 {
    if t <= points[0].0 || points.len() == 1 {
        return points[0].1;
    }
    let last = points.len() - 1;
    if t >= points[last].0 {
        return points[last].1;
    }
    let i = points.partition_point(|p| p.0 <= t) - 1;
    let (t0, p1) = points[i];
    let (t1, p2) = points[i + 1];
    let u = (t - t0) / (t1 - t0);
    match interp {
        Interpolation::Linear => p1 + (p2 - p1) * u,
        Interpolation::Smooth => {
            // Catmull-Rom with the end keys repeated.
            let p0 = if i == 0 { p1 } else { points[i - 1].1 };
            let p3 = if i + 2 > last { p2 } else { points[i + 2].1 };
            let u2 = u * u;
            let u3 = u2 * u;
            0.5 * ((2.0 * p1)
                + (p2 - p0) * u
                + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * u2
                + (3.0 * p1 - p0 - 3.0 * p2 + p3) * u3)
        }
    }
}

fn shape_at(shape: &Shape, u: f64) -> DVec2 {
    let a = u * TAU;
    match *shape {
        Shape::Circle { center, radius } => center + radius * DVec2::new(a.cos(), a.sin()),
        Shape::Ellipse { center, radii } => center + radii * DVec2::new(a.cos(), a.sin()),
        Shape::Lissajous {
            center,
            radii,
            frequencies: (fa, fb),
            phase,
        } => center + radii * DVec2::new((fa * a + phase).sin(), (fb * a).sin()),
        Shape::Line { from, to } => {
            // There in the first half, back in the second.
            let s = if u < 0.5 { 2.0 * u } else { 2.0 - 2.0 * u };
            from + (to - from) * s
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Parsing.

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScript<P> {
    #[serde(default)]
    canvas: RawCanvas,
    chain: Option<Spanned<RawChain>>,
    skeleton: Option<Spanned<RawSkeleton>>,
    #[serde(default)]
    solver: RawSolver,
    #[serde(default)]
    style: RawStyle,
    /// `[path]` (`P` one table) or `[[path]]` (`P` a list of them): which one is read is
    /// decided before, from the file's shape (the TOML crate's spans do not survive serde's
    /// untagged enums).
    path: Option<P>,
}

impl<P> RawScript<P> {
    /// The paths apart from the rest.
    fn split(
        self,
        paths: impl FnOnce(Option<P>) -> Vec<Spanned<RawPath>>,
    ) -> (RawScript<()>, Vec<Spanned<RawPath>>) {
        let list = paths(self.path);
        (
            RawScript {
                canvas: self.canvas,
                chain: self.chain,
                skeleton: self.skeleton,
                solver: self.solver,
                style: self.style,
                path: None,
            },
            list,
        )
    }
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawCanvas {
    width: Option<Spanned<i64>>,
    height: Option<Spanned<i64>>,
    background: Option<Spanned<String>>,
    fps: Option<Spanned<f64>>,
    timeline: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawStyle {
    hud: Option<bool>,
    plot: Option<bool>,
    reach: Option<bool>,
    limits: Option<bool>,
    ghosts: Option<bool>,
    explain: Option<bool>,
    landscape: Option<bool>,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawPath {
    /// The effector this path moves (a skeleton's; a chain's one path names none).
    effector: Option<Spanned<String>>,
    // keyframes
    points: Option<Spanned<Vec<Numbers<3>>>>,
    interpolation: Option<Spanned<String>>,
    // shapes
    shape: Option<Spanned<String>>,
    center: Option<Spanned<Numbers<2>>>,
    radius: Option<Spanned<f64>>,
    radii: Option<Spanned<Numbers<2>>>,
    frequencies: Option<Spanned<Numbers<2>>>,
    phase: Option<Spanned<f64>>,
    from: Option<Spanned<Numbers<2>>>,
    to: Option<Spanned<Numbers<2>>>,
    duration: Option<Spanned<f64>>,
    loops: Option<Spanned<f64>>,
    // samples (read ahead compactly, see `samples.rs`; what is left here is blanked)
    samples: Option<Spanned<Vec<Numbers<2>>>>,
}

impl RawPath {
    /// Every field given, with its name and where it starts.
    fn given(&self) -> Vec<(&'static str, usize)> {
        fn at<T>(v: &Option<Spanned<T>>) -> Option<usize> {
            v.as_ref().map(|s| s.span().start)
        }
        [
            ("points", at(&self.points)),
            ("interpolation", at(&self.interpolation)),
            ("shape", at(&self.shape)),
            ("center", at(&self.center)),
            ("radius", at(&self.radius)),
            ("radii", at(&self.radii)),
            ("frequencies", at(&self.frequencies)),
            ("phase", at(&self.phase)),
            ("from", at(&self.from)),
            ("to", at(&self.to)),
            ("duration", at(&self.duration)),
            ("loops", at(&self.loops)),
            ("samples", at(&self.samples)),
        ]
        .into_iter()
        .filter_map(|(name, at)| at.map(|a| (name, a)))
        .collect()
    }
}

struct Ctx<'a> {
    src: &'a Source<'a>,
    /// The `[path]` table's samples, read ahead (the TOML crate saw an empty list).
    samples: Option<Vec<DVec2>>,
}

impl Ctx<'_> {
    fn origin<T>(&self, s: &Spanned<T>, key: &str) -> Origin {
        self.src.origin(s.span(), key)
    }

    fn err<T>(&self, s: &Spanned<T>, key: &str, msg: impl Into<String>) -> Error {
        Error::at(&self.origin(s, key), msg)
    }

    fn finite(&self, s: &Spanned<f64>, key: &str) -> Result<f64, Error> {
        let v = *s.get_ref();
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(s, key, format!("must be a finite number (got {})", Num(v))))
        }
    }

    fn positive(&self, s: &Spanned<f64>, key: &str) -> Result<f64, Error> {
        let v = self.finite(s, key)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(s, key, format!("must be > 0 (got {})", Num(v))))
        }
    }

    /// A point or a pair of pixel sizes: two finite numbers, at most 1e12 in magnitude.
    fn point(&self, s: &Spanned<Numbers<2>>, key: &str) -> Result<DVec2, Error> {
        let Numbers([x, y]) = *s.get_ref();
        if !(x.is_finite() && y.is_finite()) {
            return Err(self.err(
                s,
                key,
                format!("must be two finite numbers (got [{}, {}])", Num(x), Num(y)),
            ));
        }
        if x.abs().max(y.abs()) > MAX_COORD {
            return Err(self.err(
                s,
                key,
                format!(
                    "must be at most 1e12 pixels in magnitude (got [{}, {}])",
                    Num(x),
                    Num(y)
                ),
            ));
        }
        Ok(DVec2::new(x, y))
    }

    /// A length in pixels: finite, > 0, at most 1e12.
    fn length(&self, s: &Spanned<f64>, key: &str) -> Result<f64, Error> {
        let v = self.positive(s, key)?;
        if v > MAX_COORD {
            return Err(self.err(
                s,
                key,
                format!("must be at most 1e12 pixels (got {})", Num(v)),
            ));
        }
        Ok(v)
    }

    fn need<'b, T>(
        &self,
        v: &'b Option<Spanned<T>>,
        path: &Spanned<RawPath>,
        key: &str,
        what: &str,
    ) -> Result<&'b Spanned<T>, Error> {
        v.as_ref()
            .ok_or_else(|| self.err(path, "path", format!("{what} needs `{key}`")))
    }
}

/// Parses a script's text; `src.path` names the file in errors.
pub fn parse_script(src: &Source) -> Result<Script, Error> {
    let (text, mut found) = samples::extract(src.text)
        .map_err(|m| Error::at(&src.origin(m.at..m.at, "path.samples"), m.message))?;
    // `[[path]]` tables make `path` a list.
    let many = toml::from_str::<toml::Table>(&text)
        .ok()
        .is_some_and(|t| matches!(t.get("path"), Some(toml::Value::Array(_))));
    let (raw, paths) = if many {
        src.deserialize::<RawScript<Vec<Spanned<RawPath>>>>(&text)?
            .split(|p| p.unwrap_or_default())
    } else {
        src.deserialize::<RawScript<Spanned<RawPath>>>(&text)?
            .split(|p| p.into_iter().collect())
    };
    drop(text);
    let cx = Ctx { src, samples: None };
    let mut canvas = Canvas::default();
    if let Some(w) = &raw.canvas.width {
        canvas.width = dimension(&cx, w, "canvas.width")?;
    }
    if let Some(h) = &raw.canvas.height {
        canvas.height = dimension(&cx, h, "canvas.height")?;
    }
    if let Some(b) = &raw.canvas.background {
        canvas.background = Rgb::parse(b.get_ref()).ok_or_else(|| {
            cx.err(
                b,
                "canvas.background",
                format!("expected a colour like \"#1c1e26\", got {:?}", b.get_ref()),
            )
        })?;
    }
    if let Some(f) = &raw.canvas.fps {
        let v = cx.positive(f, "canvas.fps")?;
        if v > 1000.0 {
            return Err(cx.err(f, "canvas.fps", format!("must be at most 1000 (got {v})")));
        }
        canvas.fps = v;
    }
    if let Some(t) = &raw.canvas.timeline {
        canvas.timeline = match t.get_ref().as_str() {
            "solves" => Timeline::Solves,
            "iterations" => Timeline::Iterations,
            other => {
                return Err(cx.err(
                    t,
                    "canvas.timeline",
                    format!("expected \"solves\" or \"iterations\", got {other:?}"),
                ));
            }
        };
    }
    let mut style = Style {
        background: canvas.background,
        ..Style::default()
    };
    let rs = &raw.style;
    style.hud = rs.hud.unwrap_or(style.hud);
    style.plot = rs.plot.unwrap_or(style.plot);
    style.reach = rs.reach.unwrap_or(style.reach);
    style.limits = rs.limits.unwrap_or(style.limits);
    style.ghosts = rs.ghosts.unwrap_or(style.ghosts);
    style.explain = rs.explain.unwrap_or(style.explain);
    style.landscape = rs.landscape.unwrap_or(style.landscape);

    let solver = raw.solver.settings(src, "solver")?;
    solver.params()?;
    if paths.is_empty() {
        return Err(Error::Setting {
            origin: None,
            message: format!(
                "{}: missing [path] (keyframes `points`, a `shape`, or per-frame `samples`; a skeleton's [[path]] tables name their `effector`)",
                src.path.display()
            ),
        });
    }
    // The samples read ahead, by the index of their [path] table.
    let mut samples_of: Vec<Option<Vec<DVec2>>> = vec![None; paths.len()];
    for f in found.drain(..) {
        if let Some(slot) = samples_of.get_mut(f.table) {
            *slot = Some(f.samples);
        }
    }
    let ctx = |k: usize, samples_of: &mut Vec<Option<Vec<DVec2>>>| Ctx {
        src,
        samples: samples_of.get_mut(k).and_then(Option::take),
    };

    if let Some(sk) = &raw.skeleton {
        if let Some(c) = &raw.chain {
            return Err(Error::at(
                &src.origin(c.span(), "chain"),
                "a script has [chain] or [skeleton], not both",
            ));
        }
        let canvas_centre = DVec2::new(canvas.width as f64 / 2.0, canvas.height as f64 / 2.0);
        let skeleton = sk
            .get_ref()
            .build(src, "skeleton", sk.span(), canvas_centre)?;
        let mut per: Vec<Option<TargetPath>> = vec![None; skeleton.effectors().len()];
        let many = paths.len() > 1;
        for (k, p) in paths.iter().enumerate() {
            let key = if many {
                format!("path[{k}]")
            } else {
                "path".to_string()
            };
            let e = match &p.get_ref().effector {
                Some(name) => skeleton.effector_index(name.get_ref()).ok_or_else(|| {
                    Error::at(
                        &src.origin(name.span(), &format!("{key}.effector")),
                        format!(
                            "{:?} is no effector (the effectors: {})",
                            name.get_ref(),
                            skeleton.effector_names().join(", ")
                        ),
                    )
                })?,
                None if skeleton.effectors().len() == 1 && !many => 0,
                None => {
                    return Err(Error::at(
                        &src.origin(p.span(), &key),
                        format!(
                            "name the effector this path moves (`effector = \"...\"`; the effectors: {})",
                            skeleton.effector_names().join(", ")
                        ),
                    ));
                }
            };
            if per[e].is_some() {
                let at = p.get_ref().effector.as_ref().map_or(p.span(), |n| n.span());
                return Err(Error::at(
                    &src.origin(at, &format!("{key}.effector")),
                    format!("two paths for effector {}", skeleton.effectors()[e].name),
                ));
            }
            per[e] = Some(parse_path(ctx(k, &mut samples_of), p)?);
        }
        let first = per
            .iter()
            .flatten()
            .next()
            .cloned()
            .ok_or_else(|| Error::Setting {
                origin: None,
                message: format!("{}: no path", src.path.display()),
            })?;
        return Ok(Script {
            canvas,
            chain: ChainSettings::default(),
            solver,
            style,
            path: first,
            skeleton: Some(SkeletonScript {
                skeleton,
                paths: per,
            }),
            file: src.path.to_path_buf(),
        });
    }

    let chain = raw
        .chain
        .map(|c| c.into_inner().settings(src, "chain"))
        .unwrap_or_default();
    // Validate the chain now, so a bad script fails before any rendering.
    chain.build()?;
    if paths.len() > 1 {
        return Err(Error::at(
            &src.origin(paths[1].span(), "path[1]"),
            "a chain has one effector: give one [path] (several [[path]] tables are for a [skeleton])",
        ));
    }
    if let Some(e) = &paths[0].get_ref().effector {
        return Err(Error::at(
            &src.origin(e.span(), "path.effector"),
            "a chain's path names no effector (effectors belong to a [skeleton])",
        ));
    }
    let path = parse_path(ctx(0, &mut samples_of), &paths[0])?;
    if let TargetPath::Samples(v) = &path
        && let Some(k) = v.iter().position(|p| samples::is_free(*p))
    {
        return Err(Error::at(
            &src.origin(paths[0].span(), "path.samples"),
            format!(
                "sample {k} is [] (no target): only a skeleton's effector may be free in a frame"
            ),
        ));
    }
    Ok(Script {
        canvas,
        chain,
        solver,
        style,
        path,
        skeleton: None,
        file: src.path.to_path_buf(),
    })
}

fn dimension(cx: &Ctx, s: &Spanned<i64>, key: &str) -> Result<u32, Error> {
    let v = *s.get_ref();
    if (1..=i64::from(MAX_SIDE)).contains(&v) {
        Ok(v as u32)
    } else {
        Err(cx.err(
            s,
            key,
            format!("must be between 1 and {MAX_SIDE} pixels (got {v})"),
        ))
    }
}

fn parse_path(mut cx: Ctx, p: &Spanned<RawPath>) -> Result<TargetPath, Error> {
    let r = p.get_ref();
    let kinds = [r.points.is_some(), r.shape.is_some(), r.samples.is_some()];
    let given = kinds.iter().filter(|k| **k).count();
    if given != 1 {
        return Err(cx.err(
            p,
            "path",
            format!(
                "give exactly one of `points` (keyframes), `shape`, or `samples` (got {given})"
            ),
        ));
    }
    // Every other field must belong to the kind of path given.
    let (kind, allowed): (String, &[&str]) = if r.points.is_some() {
        ("keyframes (`points`)".into(), &["points", "interpolation"])
    } else if r.samples.is_some() {
        ("`samples`".into(), &["samples"])
    } else {
        let shape = r.shape.as_ref().map_or("", |s| s.get_ref().as_str());
        let fields: &[&str] = match shape {
            "circle" => &["shape", "center", "radius", "duration", "loops"],
            "ellipse" => &["shape", "center", "radii", "duration", "loops"],
            "lissajous" => &[
                "shape",
                "center",
                "radii",
                "frequencies",
                "phase",
                "duration",
                "loops",
            ],
            "line" => &["shape", "from", "to", "duration", "loops"],
            // An unknown shape is reported below, by name.
            _ => &[
                "shape",
                "center",
                "radius",
                "radii",
                "frequencies",
                "phase",
                "from",
                "to",
                "duration",
                "loops",
            ],
        };
        (format!("shape {shape:?}"), fields)
    };
    if let Some((name, at)) = r.given().into_iter().find(|(n, _)| !allowed.contains(n)) {
        return Err(Error::at(
            &cx.src.origin(at..at, &format!("path.{name}")),
            format!(
                "does not apply to {kind}; it takes only {}",
                allowed
                    .iter()
                    .map(|a| format!("`{a}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ));
    }
    if let Some(points) = &r.points {
        let key = "path.points";
        let list = points.get_ref();
        if list.is_empty() {
            return Err(cx.err(points, key, "needs at least one [t, x, y] key"));
        }
        let mut out = Vec::with_capacity(list.len());
        for (i, &Numbers([t, x, y])) in list.iter().enumerate() {
            if !(t.is_finite() && x.is_finite() && y.is_finite()) {
                return Err(cx.err(
                    points,
                    key,
                    format!(
                        "key {i}: [{}, {}, {}] must be finite numbers",
                        Num(t),
                        Num(x),
                        Num(y)
                    ),
                ));
            }
            if x.abs().max(y.abs()) > MAX_COORD {
                return Err(cx.err(
                    points,
                    key,
                    format!(
                        "key {i}: the point [{}, {}] must be at most 1e12 pixels in magnitude",
                        Num(x),
                        Num(y)
                    ),
                ));
            }
            if t < 0.0 {
                return Err(cx.err(points, key, format!("key {i}: time {t} is negative")));
            }
            if let Some(&(prev, _)) = out.last()
                && t <= prev
            {
                return Err(cx.err(
                    points,
                    key,
                    format!("key {i}: time {t} is not after the previous key's {prev}"),
                ));
            }
            if t > 3600.0 {
                return Err(cx.err(points, key, format!("key {i}: time {t} s is over an hour")));
            }
            out.push((t, DVec2::new(x, y)));
        }
        let interpolation = match &r.interpolation {
            None => Interpolation::Linear,
            Some(s) => match s.get_ref().as_str() {
                "linear" => Interpolation::Linear,
                "smooth" => Interpolation::Smooth,
                other => {
                    return Err(cx.err(
                        s,
                        "path.interpolation",
                        format!("unknown interpolation {other:?} (expected linear or smooth)"),
                    ));
                }
            },
        };
        return Ok(TargetPath::Keyframes {
            points: out,
            interpolation,
        });
    }
    if let Some(samples) = &r.samples {
        let out = match cx.samples.take() {
            Some(read_ahead) => read_ahead,
            None => samples
                .get_ref()
                .iter()
                .map(|&Numbers([x, y])| DVec2::new(x, y))
                .collect(),
        };
        if out.is_empty() {
            return Err(cx.err(samples, "path.samples", "needs at least one [x, y] sample"));
        }
        for (i, p) in out.iter().enumerate() {
            let given = !samples::is_free(*p);
            if given && !p.is_finite() {
                return Err(cx.err(
                    samples,
                    "path.samples",
                    format!(
                        "sample {i}: [{}, {}] must be finite numbers",
                        Num(p.x),
                        Num(p.y)
                    ),
                ));
            }
            if p.x.abs().max(p.y.abs()) > MAX_COORD {
                return Err(cx.err(
                    samples,
                    "path.samples",
                    format!(
                        "sample {i}: [{}, {}] must be at most 1e12 pixels in magnitude",
                        Num(p.x),
                        Num(p.y)
                    ),
                ));
            }
        }
        return Ok(TargetPath::Samples(out));
    }
    let shape_s = r.shape.as_ref().expect("checked above");
    let dur = cx.need(&r.duration, p, "duration", "a shape")?;
    let duration = cx.positive(dur, "path.duration")?;
    let loops = match &r.loops {
        Some(l) => cx.positive(l, "path.loops")?,
        None => 1.0,
    };
    if duration * loops > 3600.0 {
        return Err(cx.err(dur, "path.duration", "duration x loops is over an hour"));
    }
    let what = format!("shape {:?}", shape_s.get_ref());
    let center = || -> Result<DVec2, Error> {
        cx.point(cx.need(&r.center, p, "center", &what)?, "path.center")
    };
    let radii = || -> Result<DVec2, Error> {
        let s = cx.need(&r.radii, p, "radii", &what)?;
        let v = cx.point(s, "path.radii")?;
        if v.x < 0.0 || v.y < 0.0 {
            return Err(cx.err(s, "path.radii", "must not be negative"));
        }
        Ok(v)
    };
    let shape = match shape_s.get_ref().as_str() {
        "circle" => {
            let rs = cx.need(&r.radius, p, "radius", &what)?;
            Shape::Circle {
                center: center()?,
                radius: cx.length(rs, "path.radius")?,
            }
        }
        "ellipse" => Shape::Ellipse {
            center: center()?,
            radii: radii()?,
        },
        "lissajous" => {
            let f = match &r.frequencies {
                Some(f) => cx.point(f, "path.frequencies")?,
                None => DVec2::new(1.0, 2.0),
            };
            let phase = match &r.phase {
                Some(ph) => cx.finite(ph, "path.phase")?.to_radians(),
                None => 0.0,
            };
            Shape::Lissajous {
                center: center()?,
                radii: radii()?,
                frequencies: (f.x, f.y),
                phase,
            }
        }
        "line" => Shape::Line {
            from: cx.point(cx.need(&r.from, p, "from", &what)?, "path.from")?,
            to: cx.point(cx.need(&r.to, p, "to", &what)?, "path.to")?,
        },
        other => {
            return Err(cx.err(
                shape_s,
                "path.shape",
                format!("unknown shape {other:?} (expected circle, ellipse, lissajous or line)"),
            ));
        }
    };
    Ok(TargetPath::Shape {
        shape,
        duration,
        loops,
    })
}

/// Reads and parses a script file; a missing file names its path.
pub fn read_script(path: &Path) -> Result<Script, Error> {
    let text = crate::settings::read_input(path, "script")?;
    parse_script(&Source { path, text: &text })
}

/// Reads a targets CSV file (see [`parse_targets`]).
pub fn read_targets(path: &Path) -> Result<Vec<DVec2>, Error> {
    let text = crate::settings::read_input(path, "targets file")?;
    parse_targets(&Source { path, text: &text })
}

/// Parses `x,y` lines: an optional `x,y` header, `#` comments and blank lines allowed. Every
/// number must be finite and at most 1e12 pixels in magnitude; errors name file:line.
pub fn parse_targets(src: &Source) -> Result<Vec<DVec2>, Error> {
    let path = src.path;
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(src.text.as_bytes());
    let fail = |message: String| Error::Setting {
        origin: None,
        message,
    };
    let mut targets = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let record = record.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            fail(format!("{}:{line}: malformed CSV: {e}", path.display()))
        })?;
        let line = record.position().map_or(0, |p| p.line());
        let at = || format!("{}:{line}", path.display());
        if record.len() != 2 {
            return Err(fail(format!(
                "{}: expected two fields x,y, got {}",
                at(),
                record.len()
            )));
        }
        if i == 0 && record[0].eq_ignore_ascii_case("x") && record[1].eq_ignore_ascii_case("y") {
            continue;
        }
        let num = |s: &str, name: &str| -> Result<f64, Error> {
            let v: f64 = s
                .parse()
                .map_err(|_| fail(format!("{}: {name} {s:?} is not a number", at())))?;
            if !v.is_finite() {
                return Err(fail(format!(
                    "{}: {name} {s:?} is not a finite number",
                    at()
                )));
            }
            if v.abs() > MAX_COORD {
                return Err(fail(format!(
                    "{}: {name} {} must be at most 1e12 pixels in magnitude",
                    at(),
                    Num(v)
                )));
            }
            Ok(v)
        };
        targets.push(DVec2::new(num(&record[0], "x")?, num(&record[1], "y")?));
    }
    if targets.is_empty() {
        return Err(fail(format!("{}: no targets in the file", path.display())));
    }
    Ok(targets)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Script, Error> {
        parse_script(&Source {
            path: Path::new("s.toml"),
            text,
        })
    }

    #[test]
    fn keyframes_linear_and_frame_count() {
        let s = parse("[canvas]\nfps = 10\n[path]\npoints = [[0, 0, 0], [1, 10, 20]]\n").unwrap();
        assert_eq!(s.frame_count(), 11);
        assert_eq!(s.target_at(5, 10.0).unwrap(), DVec2::new(5.0, 10.0));
        assert_eq!(s.target_at(10, 10.0).unwrap(), DVec2::new(10.0, 20.0));
        assert_eq!(s.target_at(99, 10.0).unwrap(), DVec2::new(10.0, 20.0));
    }

    #[test]
    fn smooth_keyframes_pass_through_keys() {
        let s = parse("[path]\ninterpolation = \"smooth\"\npoints = [[0, 0, 0], [1, 10, 0], [2, 10, 10], [3, 0, 10]]\n").unwrap();
        for (k, p) in [
            (0, (0.0, 0.0)),
            (30, (10.0, 0.0)),
            (60, (10.0, 10.0)),
            (90, (0.0, 10.0)),
        ] {
            let t = s.target_at(k, 30.0).unwrap();
            assert!((t - DVec2::new(p.0, p.1)).length() < 1e-9, "{k}: {t}");
        }
    }

    #[test]
    fn shapes() {
        let s =
            parse("[path]\nshape = \"circle\"\ncenter = [100, 100]\nradius = 50\nduration = 2\n")
                .unwrap();
        assert_eq!(s.frame_count(), 60);
        assert!((s.target_at(0, 30.0).unwrap() - DVec2::new(150.0, 100.0)).length() < 1e-9);
        assert!((s.target_at(15, 30.0).unwrap() - DVec2::new(100.0, 150.0)).length() < 1e-9);
        let l = parse(
            "[path]\nshape = \"line\"\nfrom = [0, 0]\nto = [100, 0]\nduration = 2\nloops = 3\n",
        )
        .unwrap();
        assert_eq!(l.frame_count(), 180);
        assert!((l.target_at(30, 30.0).unwrap() - DVec2::new(100.0, 0.0)).length() < 1e-9);
        assert!((l.target_at(60, 30.0).unwrap() - DVec2::new(0.0, 0.0)).length() < 1e-9);
    }

    #[test]
    fn errors_name_line_and_field() {
        let e = parse("[path]\nshape = \"circle\"\ncenter = [1, 2]\nradius = -5\nduration = 1\n")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("s.toml:4:10: path.radius"), "{e}");
        let e = parse("[path]\npoints = [[0, 0, 0], [0, 1, 1]]\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("s.toml:2") && e.contains("key 1"), "{e}");
        let e = parse("[canvas]\nwidth = 0\n[path]\nsamples = [[1, 1]]\n")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("s.toml:2:9: canvas.width"), "{e}");
        let e = parse("[path]\nshape = \"square\"\nduration = 1\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("path.shape") && e.contains("square"), "{e}");
        let e = parse("[canvas]\nwidth = 100\n").unwrap_err().to_string();
        assert!(e.contains("missing [path]"), "{e}");
        let e = parse("[chain]\nlength = 0\n[path]\nsamples = [[1, 1]]\n")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("s.toml:2:10: chain.length"), "{e}");
        let e = parse("[path]\nsamples = [[1, 1]]\npoints = [[0, 1, 1]]\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("exactly one"), "{e}");
        let e = parse("[path]\nshape = \"circle\"\nradius = 3\nduration = 1\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("needs `center`"), "{e}");
    }
}

#[cfg(test)]
mod empty_paths {
    use super::*;

    #[test]
    fn an_empty_path_has_no_target_and_does_not_panic() {
        let mut s = parse_script(&Source {
            path: Path::new("s.toml"),
            text: "[path]\nsamples = [[1, 2]]\n",
        })
        .unwrap();
        assert_eq!(s.target_at(3, 30.0), Some(DVec2::new(1.0, 2.0)));
        s.path = TargetPath::Samples(Vec::new());
        assert_eq!(s.target_at(0, 30.0), None);
        s.path = TargetPath::Keyframes {
            points: Vec::new(),
            interpolation: Interpolation::Linear,
        };
        assert_eq!(s.target_at(0, 30.0), None);
    }
}
