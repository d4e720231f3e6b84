//! Scripts written: a recording from the window becomes a script that `ikchain render`
//! replays frame for frame. The reader (`mod.rs`) and this writer are the script format's one
//! home, both ways.

use std::path::Path;

use glam::DVec2;
use serde::Serialize;

use crate::model::Skeleton;
use crate::solve::{LimitMode, SolveParams, SolverKind};
use crate::style::Style;

/// A recording as the window holds it: the body at frame 0 (exact radians), the solver
/// settings, the style and, per frame, each effector's target (`None`: free in that frame). A
/// chain's is written with `[chain]` and one `[path]`, a skeleton's with `[skeleton]` and one
/// `[[path]]` per effector.
#[derive(Debug, Clone, Copy)]
pub struct Recording<'a> {
    /// The canvas size.
    pub canvas: (u32, u32),
    /// Frames per second.
    pub fps: f64,
    /// The body at frame 0.
    pub start: &'a Skeleton,
    /// The solver.
    pub kind: SolverKind,
    /// Its parameters.
    pub params: SolveParams,
    /// What is drawn.
    pub style: Style,
    /// The comparison mode.
    pub compare: bool,
    /// Per frame, per effector in [`crate::Skeleton::effectors`] order (a chain's: its one).
    pub frames: &'a [Vec<Option<DVec2>>],
    /// Per frame, the angle goals in degrees in the same order (an empty list: none that
    /// frame); may be empty.
    pub angles: &'a [Vec<Option<f64>>],
    /// Per frame, a skeleton's active effector (in the same order); may be empty.
    pub active: &'a [Option<usize>],
    /// The obstacles from a frame on, when they changed during the recording (before the
    /// first: the start body's); may be empty.
    pub obstacles: &'a [(u64, Vec<crate::model::Obstacle>)],
    /// Where it will be saved (named in the header comment).
    pub path: &'a Path,
}

impl Recording<'_> {
    /// Frame `k`'s sample of effector `e` at `p`: `[x, y]`, or `[x, y, angle]` with an angle
    /// goal that frame.
    fn sample(&self, k: usize, e: usize, p: DVec2) -> Vec<f64> {
        let angle = self.angles.get(k).and_then(|a| a.get(e)).copied().flatten();
        match angle {
            Some(a) => vec![p.x, p.y, a],
            None => vec![p.x, p.y],
        }
    }

    /// The script's text (see [`Recording`]).
    pub fn to_toml(&self) -> Result<String, toml::ser::Error> {
        // One of the three places that ask whether a body is a chain: a chain's recording is a
        // `[chain]` script (its joints numbered, `angles_rad`), which replays it as a chain.
        let text = if self.start.is_chain() {
            toml::to_string(&self.chain_file())?
        } else {
            toml::to_string(&self.skeleton_file())?
        };
        Ok(format!(
            "# ikchain recording; replay with `ikchain render {} -o OUT`\n{text}",
            self.path.display()
        ))
    }

    /// A chain's: `[canvas]`, `[chain]` with `angles_rad`, `[solver]`, `[style]` and `[path]`
    /// with per-frame `samples`; limits as `limits_rad`.
    fn chain_file(&self) -> RecFile {
        let joints = self.start.joints();
        // The chain's own radians, bit for bit, as the angles.
        let limits_rad = joints.iter().any(|j| j.limits.is_some()).then(|| {
            joints
                .iter()
                .map(|j| match j.limits {
                    Some(l) => toml::Value::Array(vec![l.min.into(), l.max.into()]),
                    None => toml::Value::String("none".into()),
                })
                .collect()
        });
        let mut samples: Vec<Vec<f64>> = Vec::with_capacity(self.frames.len());
        for (k, f) in self.frames.iter().enumerate() {
            if let Some(p) = f.first().copied().flatten() {
                samples.push(self.sample(k, 0, p));
            }
        }
        if samples.is_empty() {
            // A recording stopped before its first frame still replays: one sample, the
            // effector where it stood.
            let e = self.start.effector();
            samples.push(vec![e.x, e.y]);
        }
        RecFile {
            canvas: RecCanvas::new(self.canvas, self.style.background, self.fps),
            chain: RecChain {
                lengths: (0..joints.len())
                    .map(|c| self.start.rest_length(c))
                    .collect(),
                base: [self.start.base().x, self.start.base().y],
                angles_rad: joints.iter().map(|j| j.angle).collect(),
                limits_rad,
                stiffness: joints.iter().map(|j| j.stiffness).collect(),
                pole: self.start.effectors()[0].pole.map(|p| [p.x, p.y]),
                rest_rad: (self.params.rest_weight > 0.0).then(|| {
                    let s = self.start;
                    s.rest_pose().map_or_else(|| s.angles(), <[f64]>::to_vec)
                }),
                slides: joints.iter().any(|j| j.slide.is_some()).then(|| {
                    joints
                        .iter()
                        .map(|j| match j.slide {
                            Some(s) => toml::Value::Array(vec![s.min.into(), s.max.into()]),
                            None => toml::Value::String("none".into()),
                        })
                        .collect()
                }),
                self_collision: self.start.self_collision(),
            },
            solver: RecSolver::new(self.kind, &self.params, self.compare),
            style: RecStyle::new(&self.style),
            path: RecPath { samples },
            obstacle: rec_obstacles(self.start.obstacles()),
            obstacles_at: self.obstacles_at(),
        }
    }

    /// The changes of the obstacles, as `[[obstacles_at]]` tables.
    fn obstacles_at(&self) -> Vec<RecObstaclesAt> {
        (self.obstacles.iter())
            .map(|(frame, list)| RecObstaclesAt {
                frame: *frame,
                obstacle: rec_obstacles(list),
            })
            .collect()
    }
}

/// Obstacles as `[[obstacle]]` tables.
fn rec_obstacles(list: &[crate::model::Obstacle]) -> Vec<RecObstacle> {
    use crate::model::Obstacle;
    (list.iter())
        .map(|o| match *o {
            Obstacle::Circle { center, radius } => RecObstacle {
                circle: Some([center.x, center.y, radius]),
                segment: None,
            },
            Obstacle::Segment { a, b } => RecObstacle {
                circle: None,
                segment: Some([a.x, a.y, b.x, b.y]),
            },
        })
        .collect()
}

#[derive(Serialize)]
struct RecObstacle {
    #[serde(skip_serializing_if = "Option::is_none")]
    circle: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    segment: Option<[f64; 4]>,
}

#[derive(Serialize)]
struct RecObstaclesAt {
    frame: u64,
    obstacle: Vec<RecObstacle>,
}

#[derive(Serialize)]
struct RecFile {
    canvas: RecCanvas,
    chain: RecChain,
    solver: RecSolver,
    style: RecStyle,
    path: RecPath,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    obstacle: Vec<RecObstacle>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    obstacles_at: Vec<RecObstaclesAt>,
}

#[derive(Serialize)]
struct RecCanvas {
    width: u32,
    height: u32,
    background: String,
    fps: f64,
}

#[derive(Serialize)]
struct RecChain {
    lengths: Vec<f64>,
    base: [f64; 2],
    angles_rad: Vec<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    limits_rad: Option<Vec<toml::Value>>,
    stiffness: Vec<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pole: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rest_rad: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    slides: Option<Vec<toml::Value>>,
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    self_collision: bool,
}

#[derive(Serialize)]
struct RecSolver {
    solver: String,
    mode: String,
    tolerance: f64,
    probe: f64,
    max_iterations: usize,
    limits: String,
    compare: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    angle_weight: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    angle_tolerance: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    softness: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    stretch: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rest_weight: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    clearance: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    restarts: Option<usize>,
}

impl RecCanvas {
    fn new((width, height): (u32, u32), bg: crate::style::Rgb, fps: f64) -> Self {
        Self {
            width,
            height,
            background: format!("#{:02x}{:02x}{:02x}", bg.0, bg.1, bg.2),
            fps,
        }
    }
}

impl RecSolver {
    fn new(kind: SolverKind, p: &SolveParams, compare: bool) -> Self {
        Self {
            solver: kind.name().into(),
            mode: p.mode.name().into(),
            tolerance: p.tolerance,
            probe: crate::model::shown_degrees(p.probe),
            max_iterations: p.max_iterations,
            limits: match p.limits {
                LimitMode::Hard => "hard".into(),
                LimitMode::Soft => "soft".into(),
            },
            compare,
            angle_weight: p.angle_weight,
            angle_tolerance: (p.angle_tolerance != SolveParams::default().angle_tolerance)
                .then(|| crate::model::shown_degrees(p.angle_tolerance)),
            softness: (p.softness > 0.0).then_some(p.softness),
            stretch: (p.stretch > 1.0).then_some(p.stretch),
            rest_weight: (p.rest_weight > 0.0).then_some(p.rest_weight),
            clearance: (p.clearance > 0.0).then_some(p.clearance),
            restarts: (p.restarts > 0).then_some(p.restarts),
        }
    }
}

impl RecStyle {
    fn new(s: &Style) -> Self {
        Self {
            hud: s.hud,
            plot: s.plot,
            reach: s.reach,
            limits: s.limits,
            manipulability: s.manipulability,
        }
    }
}

#[derive(Serialize)]
struct RecStyle {
    hud: bool,
    plot: bool,
    reach: bool,
    limits: bool,
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    manipulability: bool,
}

#[derive(Serialize)]
struct RecPath {
    samples: Vec<Vec<f64>>,
}

#[derive(Serialize)]
struct SkRecFile {
    /// The active effector from a frame on, `[[frame, "name"], ...]` (`""`: none); only
    /// where it changes, left out when none ever was.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    active: Vec<(u64, String)>,
    canvas: RecCanvas,
    skeleton: SkRecSkeleton,
    solver: RecSolver,
    style: RecStyle,
    path: Vec<SkRecPath>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    obstacle: Vec<RecObstacle>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    obstacles_at: Vec<RecObstaclesAt>,
}

#[derive(Serialize)]
struct SkRecSkeleton {
    base: [f64; 2],
    effectors: Vec<String>,
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    self_collision: bool,
    bone: Vec<SkRecBone>,
}

#[derive(Serialize)]
struct SkRecBone {
    name: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    parent: Option<String>,
    length: f64,
    angle_rad: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    limits_rad: Option<[f64; 2]>,
    stiffness: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    weight: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pole: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    slide: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rest_rad: Option<f64>,
}

#[derive(Serialize)]
struct SkRecPath {
    effector: String,
    samples: Vec<Vec<f64>>,
}

impl Recording<'_> {
    /// A skeleton's: `[canvas]`, `[skeleton]` with every bone in exact radians, `[solver]`,
    /// `[style]` and one `[[path]]` per effector with per-frame `samples` (`[]` where it was
    /// free).
    fn skeleton_file(&self) -> SkRecFile {
        let sk = self.start;
        let bg = self.style.background;
        let bone = sk
            .to_specs()
            .into_iter()
            .map(|b| SkRecBone {
                name: b.name,
                parent: b.parent,
                length: b.joint.length,
                angle_rad: b.joint.angle,
                limits_rad: b.joint.limits.map(|l| [l.min, l.max]),
                stiffness: b.joint.stiffness,
                weight: b.weight,
                pole: b.pole.map(|p| [p.x, p.y]),
                slide: b.joint.slide.map(|s| [s.min, s.max]),
                rest_rad: b.rest.filter(|_| self.params.rest_weight > 0.0),
            })
            .collect();
        // A recording stopped before its first frame still replays: one frame, every effector
        // on its own tip.
        let tips: Vec<Option<DVec2>>;
        let frames: &[Vec<Option<DVec2>>] = if self.frames.is_empty() {
            tips = sk.effector_positions().into_iter().map(Some).collect();
            std::slice::from_ref(&tips)
        } else {
            self.frames
        };
        let path = sk
            .user_order()
            .iter()
            .map(|&e| SkRecPath {
                effector: sk.effectors()[e].name.clone(),
                samples: frames
                    .iter()
                    .enumerate()
                    .map(|(k, f)| match f.get(e).copied().flatten() {
                        Some(p) => self.sample(k, e, p),
                        None => Vec::new(),
                    })
                    .collect(),
            })
            .collect();
        let mut active = Vec::new();
        let mut was = None;
        for (k, &a) in self.active.iter().enumerate() {
            if a != was {
                let name = a
                    .and_then(|e| sk.effectors().get(e))
                    .map(|e| e.name.clone());
                active.push((k as u64, name.unwrap_or_default()));
                was = a;
            }
        }
        SkRecFile {
            active,
            canvas: RecCanvas::new(self.canvas, bg, self.fps),
            skeleton: SkRecSkeleton {
                base: [sk.base().x, sk.base().y],
                effectors: sk.effector_names(),
                self_collision: sk.self_collision(),
                bone,
            },
            solver: RecSolver::new(self.kind, &self.params, self.compare),
            style: RecStyle::new(&self.style),
            path,
            obstacle: rec_obstacles(sk.obstacles()),
            obstacles_at: self.obstacles_at(),
        }
    }
}
