//! Target-path scripts: a TOML file that describes a whole replay. `[canvas]` (size, background,
//! fps), `[chain]` and `[solver]` (the fields of `solve --chain`), `[style]` (what to draw), and
//! `[path]`: keyframes, a shape, or per-frame samples (what a recording from the window writes).
//! [`Script::target_at`] gives the target of frame `k`; every error names the file, line and field.

use std::f64::consts::TAU;

use glam::DVec2;

mod kind;
mod parse;
mod samples;
pub mod skeleton;
mod targets;
#[cfg(test)]
mod tests;
pub mod write;

pub use kind::{FileKind, kind_of};
pub use parse::{parse_script, read_script};
pub use targets::{
    ChainTargets, TargetFrame, TargetFrames, open_target_frames, parse_targets, read_targets,
};

use crate::settings::SolverSettings;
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
        /// Each key's angle goal, degrees (NaN: none), turning along the shorter arc between
        /// two keys that have one; empty when no key has one.
        angles: Vec<f64>,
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
    /// One target per frame, and each frame's angle goal, degrees (NaN: none; empty when no
    /// sample has one).
    Samples(Vec<DVec2>, Vec<f64>),
}

/// A whole replay.
#[derive(Debug, Clone)]
pub struct Script {
    /// The canvas.
    pub canvas: Canvas,
    /// The body at frame 0: `[skeleton]`'s, or `[chain]`'s (a chain is the skeleton with one
    /// branch).
    pub body: crate::model::Skeleton,
    /// The solver.
    pub solver: SolverSettings,
    /// What to draw.
    pub style: Style,
    /// Per effector (in [`crate::Skeleton::effectors`] order): its path, `None` if free; a
    /// parsed script has at least one.
    pub paths: Vec<Option<TargetPath>>,
    /// The active effector (drawn so it stands out) from a frame on: `(frame, effector)`,
    /// frames increasing; none before the first.
    pub active: Vec<(u64, Option<usize>)>,
    /// A recording's obstacles from a frame on: `(frame, the whole set)`, frames increasing;
    /// before the first, the body's own.
    pub obstacles: Vec<(u64, Vec<crate::model::Obstacle>)>,
    /// The file it was read from (for messages).
    pub file: std::path::PathBuf,
}

impl Script {
    /// Frames in the replay at the canvas fps (samples: one per sample; several paths: the
    /// longest's).
    pub fn frame_count(&self) -> u64 {
        self.frame_count_at(self.canvas.fps)
    }

    /// Frames at `fps`.
    pub fn frame_count_at(&self, fps: f64) -> u64 {
        self.paths
            .iter()
            .flatten()
            .map(|p| p.frame_count_at(fps))
            .max()
            .unwrap_or(1)
    }

    /// The first path (a chain's one path).
    pub fn path(&self) -> Option<&TargetPath> {
        self.paths.iter().flatten().next()
    }

    /// The first path's target of frame `k` at `fps` (`k / fps` seconds in); `None` for a
    /// path without a single key or sample (a parsed script always has one).
    pub fn target_at(&self, k: u64, fps: f64) -> Option<DVec2> {
        self.path()?.target_at(k, fps)
    }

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

    /// The angle goals of frame `k` at `fps`, degrees, one per effector (`None`: none), a
    /// path that has ended holding its last; empty when no path has an angle.
    pub fn angles_at(&self, k: u64, fps: f64) -> Vec<Option<f64>> {
        if !self.paths.iter().flatten().any(TargetPath::has_angles) {
            return Vec::new();
        }
        self.paths
            .iter()
            .map(|p| {
                let p = p.as_ref()?;
                let last = p.frame_count_at(fps).saturating_sub(1);
                p.angle_at(k.min(last), fps)
            })
            .collect()
    }

    /// The obstacles from frame `k` on, when a recording changed them by then (`None`: the
    /// body's own).
    pub fn obstacles_at(&self, k: u64) -> Option<&[crate::model::Obstacle]> {
        let i = self.obstacles.partition_point(|(f, _)| *f <= k);
        i.checked_sub(1).map(|i| self.obstacles[i].1.as_slice())
    }

    /// The active effector at frame `k`.
    pub fn active_at(&self, k: u64) -> Option<usize> {
        let i = self.active.partition_point(|(f, _)| *f <= k);
        i.checked_sub(1).and_then(|i| self.active[i].1)
    }
}

impl TargetPath {
    /// Frames of this path at `fps` (samples: one per sample).
    pub fn frame_count_at(&self, fps: f64) -> u64 {
        match self {
            TargetPath::Samples(s, _) => s.len() as u64,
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
            TargetPath::Samples(s, _) => *s.get((k as usize).min(s.len().checked_sub(1)?))?,
            TargetPath::Keyframes {
                points,
                interpolation,
                ..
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

impl TargetPath {
    /// Whether some key or sample has an angle goal.
    pub fn has_angles(&self) -> bool {
        match self {
            TargetPath::Keyframes { angles, .. } | TargetPath::Samples(_, angles) => {
                angles.iter().any(|a| a.is_finite())
            }
            TargetPath::Shape { .. } => false,
        }
    }

    /// The angle goal of frame `k` at `fps`, degrees; `None` where there is none (between
    /// keyframes, unless both keys have one: then it turns along the shorter arc).
    pub fn angle_at(&self, k: u64, fps: f64) -> Option<f64> {
        let a = match self {
            TargetPath::Samples(s, angles) => {
                let last = s.len().checked_sub(1)?;
                *angles.get((k as usize).min(last))?
            }
            TargetPath::Keyframes { points, angles, .. } => {
                if angles.is_empty() || points.is_empty() {
                    return None;
                }
                let t = k as f64 / fps;
                let last = points.len() - 1;
                if t <= points[0].0 || last == 0 {
                    angles[0]
                } else if t >= points[last].0 {
                    angles[last]
                } else {
                    let i = points.partition_point(|p| p.0 <= t) - 1;
                    let u = (t - points[i].0) / (points[i + 1].0 - points[i].0);
                    let (a0, a1) = (angles[i], angles[i + 1]);
                    // On a key, its own angle (the next key may have none).
                    if u == 0.0 {
                        a0
                    } else {
                        a0 + shorter_arc(a1 - a0) * u
                    }
                }
            }
            TargetPath::Shape { .. } => return None,
        };
        a.is_finite().then_some(a)
    }
}

/// A turn of `d` degrees the shorter way: into [-180, 180).
fn shorter_arc(d: f64) -> f64 {
    (d + 180.0).rem_euclid(360.0) - 180.0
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
