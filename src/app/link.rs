//! A link that reproduces the scene: [`App::link`] writes what the scene layer draws (the
//! body and its pose, each scene's solver, parameters, frame, last report, error history and
//! targets, the style's switches, the example playing and its frame) as `ik1.` and the
//! URL-safe base64 of a compact binary record (postcard); [`Link::parse`] reads one back and
//! [`App::open_link`] puts it in place, paused. The history is kept as the scene keeps it
//! (`f32`, runs of equal values counted once), so the scene layer comes back byte for byte.
//!
//! A body that is an example's (its bones as the example gave them; only the pose changed)
//! is written as its pose alone, the page supplying the example; any other in full.

use base64::Engine;
use base64::engine::general_purpose::URL_SAFE_NO_PAD;
use glam::DVec2;
use serde::{Deserialize, Serialize};

use super::App;
use super::link_extra::{self, Extra};
use crate::Error;
use crate::model::{BoneSpec, Joint, Limits, PlainBody, Skeleton};
use crate::scene::{HISTORY, Scene};
use crate::solve::{Errors, GradientMode, LimitMode, SolveParams, SolveReport, SolverKind};

/// The longest link [`Link::parse`] reads, characters.
pub const MAX_LINK: usize = 64 * 1024;
/// The format this build writes and reads.
pub const LINK_FORMAT: u32 = 1;

/// A parsed link (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Link(Record, Vec<Extra>);

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Record {
    /// The example playing and its next frame.
    example: Option<(String, u64)>,
    /// The bones in full, unless they are the example's.
    bones: Option<Bones>,
    canvas: (u32, u32),
    /// hud, plot, reach, limits, ghosts, explain, landscape: bits 0 to 6.
    style: u8,
    target: (f64, f64),
    targets: Vec<(String, Option<(f64, f64)>)>,
    active: Option<String>,
    /// The scene, then in the comparison mode one per solver.
    scenes: Vec<SceneRecord>,
    comparing: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Bones {
    base: (f64, f64),
    /// Built as a chain (its bones numbered: names and parents are not read back).
    chain: bool,
    /// name, parent, length, angle, limits (min, max), stiffness, weight.
    bones: Vec<BoneRecord>,
    effectors: Option<Vec<String>>,
}

type BoneRecord = (
    String,
    Option<String>,
    f64,
    f64,
    Option<(f64, f64)>,
    f64,
    Option<f64>,
);

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct SceneRecord {
    solver: String,
    /// tolerance, probe, max iterations, classic mode, soft limits, population.
    params: (f64, f64, u64, bool, bool, u64),
    angles: Vec<f64>,
    frame: u64,
    /// iterations, error, converged, per effector.
    report: (u64, f64, bool, Vec<Option<f64>>),
    /// The error history: its values with each run of equal ones written once, and the runs
    /// as (index in the values, further frames of it).
    history: (Vec<f32>, Vec<(u16, u16)>),
    target: (f64, f64),
    targets: Vec<Option<(f64, f64)>>,
    active: Option<u32>,
}

fn pair(p: DVec2) -> (f64, f64) {
    (p.x, p.y)
}

fn point(what: &str, (x, y): (f64, f64)) -> Result<DVec2, Error> {
    let p = DVec2::new(x, y);
    crate::model::check_point(what, p)?;
    Ok(p)
}

fn bad(message: String) -> Error {
    Error::Input(format!("the link is damaged: {message}"))
}

impl SceneRecord {
    fn of(scene: &Scene) -> Self {
        let p = scene.params();
        let r = scene.last_report();
        let (mut values, mut runs): (Vec<f32>, Vec<(u16, u16)>) = (Vec::new(), Vec::new());
        for &e in scene.history() {
            if values.last().is_some_and(|v| v.to_bits() == e.to_bits()) {
                let at = (values.len() - 1) as u16;
                match runs.last_mut() {
                    Some((i, n)) if *i == at => *n += 1,
                    _ => runs.push((at, 1)),
                }
            } else {
                values.push(e);
            }
        }
        let history = (values, runs);
        SceneRecord {
            solver: scene.solver_kind().name().to_string(),
            params: (
                p.tolerance,
                p.probe,
                p.max_iterations as u64,
                p.mode == GradientMode::Classic,
                p.limits == LimitMode::Soft,
                p.population as u64,
            ),
            angles: scene.body().angles(),
            frame: scene.frames_stepped(),
            report: (r.iterations as u64, r.error, r.converged, r.errors.to_vec()),
            history,
            target: pair(scene.target()),
            targets: scene.targets().iter().map(|t| t.map(pair)).collect(),
            active: scene.active().map(|a| a as u32),
        }
    }

    /// The scene on `structure` (its angles replaced by this record's).
    fn scene(&self, structure: &Skeleton) -> Result<Scene, Error> {
        let kind = SolverKind::ALL
            .iter()
            .copied()
            .find(|k| k.name() == self.solver)
            .ok_or_else(|| bad(format!("no solver is called {:?}", self.solver)))?;
        let (tolerance, probe, max_iterations, classic, soft, population) = self.params;
        let params = SolveParams {
            tolerance,
            probe,
            max_iterations: max_iterations as usize,
            mode: if classic {
                GradientMode::Classic
            } else {
                GradientMode::Default
            },
            limits: if soft {
                LimitMode::Soft
            } else {
                LimitMode::Hard
            },
            population: population as usize,
            ..SolveParams::default()
        };
        params.validate()?;
        let mut body = structure.clone();
        body.set_angles(&self.angles)?;
        let effectors = body.effectors().len();
        let (iterations, error, converged, errors) = &self.report;
        if errors.len() != effectors || self.targets.len() != effectors {
            return Err(bad(format!(
                "{} errors and {} targets for {effectors} effectors",
                errors.len(),
                self.targets.len()
            )));
        }
        let finite = |v: f64| v.is_finite() && v >= 0.0;
        if !finite(*error) || errors.iter().flatten().any(|e| !finite(*e)) {
            return Err(bad("an error that is not a finite number >= 0".into()));
        }
        let (values, runs) = &self.history;
        let mut history = Vec::new();
        let mut runs = runs.iter().peekable();
        for (i, &v) in values.iter().enumerate() {
            let mut n = 1;
            while let Some(&&(at, extra)) = runs.peek() {
                if at as usize != i {
                    break;
                }
                n += extra as usize;
                runs.next();
            }
            if !(v.is_finite() && v >= 0.0) || history.len() + n > HISTORY {
                return Err(bad(format!(
                    "the error history holds {v} or more than {HISTORY} frames"
                )));
            }
            history.extend(std::iter::repeat_n(v, n));
        }
        if runs.next().is_some() {
            return Err(bad("a run of the error history has no value".into()));
        }
        let targets = self
            .targets
            .iter()
            .map(|t| t.map(|t| point("a target", t)).transpose())
            .collect::<Result<Vec<_>, _>>()?;
        if self.active.is_some_and(|a| a as usize >= effectors) {
            return Err(bad("the active effector is no effector".into()));
        }
        let mut scene = Scene::new(body, kind, params);
        scene.restore_shown(
            self.frame,
            SolveReport {
                iterations: *iterations as usize,
                error: *error,
                converged: *converged,
                errors: if errors.len() == 1 {
                    Errors::one(errors[0])
                } else {
                    Errors::from(errors.clone())
                },
                angle_errors: Vec::new(),
                stretch: Vec::new(),
                restarts: 0,
            },
            &history,
            point("the target", self.target)?,
            targets,
        );
        scene.set_active(self.active.map(|a| a as usize));
        Ok(scene)
    }
}

impl Bones {
    /// The body as the model describes it (see [`crate::model::PlainBody`]).
    fn of(body: &Skeleton) -> Self {
        let plain = body.to_plain();
        Bones {
            base: pair(plain.base),
            chain: plain.numbered,
            bones: plain
                .bones
                .into_iter()
                .map(|b| {
                    let j = b.joint;
                    (
                        b.name,
                        b.parent,
                        j.length,
                        j.angle,
                        j.limits.map(|l| (l.min, l.max)),
                        j.stiffness,
                        b.weight,
                    )
                })
                .collect(),
            effectors: plain.effectors,
        }
    }

    /// The body again (a chain's bones' names and parents, which links before this build
    /// left empty, are not read).
    fn skeleton(&self) -> Result<Skeleton, Error> {
        let bones = self
            .bones
            .iter()
            .map(|(name, parent, length, angle, limits, stiffness, weight)| {
                let mut b = BoneSpec::new(name, parent.as_deref(), *length, *angle);
                b.joint = Joint {
                    length: *length,
                    angle: *angle,
                    limits: limits.map(|(min, max)| Limits { min, max }),
                    stiffness: *stiffness,
                    slide: None,
                };
                b.weight = *weight;
                b
            })
            .collect();
        Skeleton::from_plain(PlainBody {
            base: point("the base", self.base)?,
            numbered: self.chain,
            bones,
            effectors: self.effectors.clone(),
        })
    }
}

/// The bones of `a` and `b` alike but for their angles.
fn same_bones(a: &Skeleton, b: &Skeleton) -> bool {
    let strip = |s: &Skeleton| {
        let mut b = Bones::of(s);
        for bone in &mut b.bones {
            bone.3 = 0.0;
        }
        b
    };
    strip(a) == strip(b)
}

impl Link {
    /// Reads a link (a URL fragment without its `#`): `ik1.` and the record. A link longer
    /// than [`MAX_LINK`], of a newer format, damaged or describing an invalid scene is an
    /// error that says which.
    pub fn parse(text: &str) -> Result<Link, Error> {
        if text.len() > MAX_LINK {
            return Err(Error::Input(format!(
                "the link is too long ({} characters; at most {MAX_LINK})",
                text.len()
            )));
        }
        let rest = text.strip_prefix("ik").ok_or_else(|| {
            Error::Input("this is no ikchain link (it must start with ik1.)".into())
        })?;
        let (version, data) = rest
            .split_once('.')
            .ok_or_else(|| bad("no '.' after its format number".into()))?;
        let version: u32 = version
            .parse()
            .map_err(|_| bad(format!("its format {version:?} is no number")))?;
        if version > LINK_FORMAT {
            return Err(Error::Input(format!(
                "the link is from a newer ikchain (format {version}; this page reads format {LINK_FORMAT})"
            )));
        }
        if version != LINK_FORMAT {
            return Err(bad(format!("format {version} does not exist")));
        }
        let bytes = URL_SAFE_NO_PAD
            .decode(data)
            .map_err(|e| bad(format!("not base64 ({e})")))?;
        let (record, rest): (Record, _) = postcard::take_from_bytes(&bytes)
            .map_err(|e| bad(format!("not a scene record ({e})")))?;
        let mut extras = Vec::new();
        if !rest.is_empty() {
            let (more, rest): (Vec<Extra>, _) = postcard::take_from_bytes(rest)
                .map_err(|e| bad(format!("not a scene record after its record ({e})")))?;
            if !rest.is_empty() {
                return Err(bad(format!("{} bytes after its record", rest.len())));
            }
            extras = more;
        }
        if record.scenes.is_empty() {
            return Err(bad("it holds no scene".into()));
        }
        let (w, h) = record.canvas;
        if w == 0 || h == 0 || w > crate::MAX_SIDE || h > crate::MAX_SIDE {
            return Err(bad(format!("a canvas of {w}x{h}")));
        }
        Ok(Link(record, extras))
    }

    /// The example the link's scene plays, and the frame it goes on from.
    pub fn example(&self) -> Option<(&str, u64)> {
        self.0.example.as_ref().map(|(n, k)| (n.as_str(), *k))
    }

    /// The canvas, app pixels.
    pub fn canvas(&self) -> (u32, u32) {
        self.0.canvas
    }

    /// The body written in full (`None`: the example's).
    pub fn body(&self) -> Result<Option<Skeleton>, Error> {
        self.0.bones.as_ref().map(Bones::skeleton).transpose()
    }
}

impl App {
    /// The link that reproduces the scene layer (see the module docs).
    pub fn link(&self) -> String {
        let body = self.scene.body();
        let example = self
            .playing
            .as_ref()
            .map(|p| (p.name().to_string(), p.frame()));
        let of_example = self
            .playing
            .as_ref()
            .is_some_and(|p| same_bones(p.start(), body));
        let s = &self.renderer.style;
        let style = [
            s.hud,
            s.plot,
            s.reach,
            s.limits,
            s.ghosts,
            s.explain,
            s.landscape,
        ]
        .iter()
        .enumerate()
        .fold(0u8, |b, (i, &on)| b | (u8::from(on) << i));
        let mut scenes = vec![SceneRecord::of(&self.scene)];
        scenes.extend(self.compare.iter().map(SceneRecord::of));
        let record = Record {
            example,
            bones: (!of_example).then(|| Bones::of(body)),
            canvas: self.canvas,
            style,
            target: pair(self.target()),
            targets: self
                .targets
                .iter()
                .map(|(n, t)| (n.clone(), t.map(pair)))
                .collect(),
            active: self.active.clone(),
            scenes,
            comparing: !self.compare.is_empty(),
        };
        let mut bytes = postcard::to_allocvec(&record).unwrap_or_default();
        let extras = link_extra::written(self);
        if !extras.is_empty() {
            bytes.extend(postcard::to_allocvec(&extras).unwrap_or_default());
        }
        format!("ik{LINK_FORMAT}.{}", URL_SAFE_NO_PAD.encode(bytes))
    }

    /// Puts `link`'s scene in place, paused: its body (in full, or this app's own when the link
    /// names the example this app plays), each scene, the targets and the style's switches.
    /// On an error nothing changes.
    pub fn open_link(&mut self, link: &Link) -> Result<(), Error> {
        let r = &link.0;
        let structure = match link.body()? {
            Some(b) => b,
            None => {
                let Some(p) = &self.playing else {
                    return Err(bad("it names an example, and none is playing".into()));
                };
                p.start().clone()
            }
        };
        let scenes = r
            .scenes
            .iter()
            .map(|s| s.scene(&structure))
            .collect::<Result<Vec<_>, _>>()?;
        let names = structure.effector_names();
        // A link of a chain written before the app kept one list of targets for every body
        // has none: its one target is `target`, and its effector follows the mouse.
        let old = r.targets.is_empty() && names.len() == 1;
        if (r.targets.len() != names.len() && !old)
            || r.targets.iter().any(|(n, _)| !names.contains(n))
            || r.active.as_ref().is_some_and(|a| !names.contains(a))
            || (r.comparing && scenes.len() != SolverKind::ALL.len() + 1)
            || (!r.comparing && scenes.len() != 1)
        {
            return Err(bad("its targets or scenes do not fit its body".into()));
        }
        let target = point("the target", r.target)?;
        let (targets, active) = if old {
            (
                vec![(names[0].clone(), Some(target))],
                Some(names[0].clone()),
            )
        } else {
            let targets = r
                .targets
                .iter()
                .map(|(n, t)| Ok((n.clone(), t.map(|t| point("a target", t)).transpose()?)))
                .collect::<Result<Vec<_>, Error>>()?;
            (targets, r.active.clone())
        };
        let mut scenes = scenes;
        let angles = link_extra::put(&link.1, &mut scenes, &structure)?;
        let mut scenes = scenes.into_iter();
        self.scene = scenes.next().expect("one scene at least");
        self.angles = angles;
        self.compare = scenes.collect();
        self.compare_micros = vec![super::timing::Recent::default(); self.compare.len()];
        self.canvas = r.canvas;
        self.targets = targets;
        self.active = active;
        self.selected = None;
        self.dragging = None;
        self.paused = true;
        let s = &mut self.renderer.style;
        let bit = |i: u32| r.style & (1 << i) != 0;
        (s.hud, s.plot, s.reach, s.limits) = (bit(0), bit(1), bit(2), bit(3));
        (s.ghosts, s.explain, s.landscape) = (bit(4), bit(5), bit(6));
        if let (Some(p), Some((_, k))) = (&mut self.playing, &r.example) {
            p.go_to(*k);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::{AppConfig, Input};

    /// A link of a chain as builds before the one list of targets wrote it: no `targets`, its
    /// one target in `target`, no active effector.
    #[test]
    fn a_chain_link_without_a_list_of_targets_opens_and_its_effector_follows() {
        let chain = Skeleton::straight(DVec2::new(200.0, 150.0), 3, 40.0).unwrap();
        let config = AppConfig {
            body: chain.clone(),
            effectors: None,
            kind: SolverKind::Ccd,
            params: SolveParams::default(),
            canvas: (400, 300),
            out_dir: std::path::PathBuf::new(),
            style: crate::render::Style::default(),
            compare: false,
        };
        let scene = Scene::new(chain.clone(), SolverKind::Ccd, SolveParams::default());
        let record = Record {
            example: None,
            bones: Some(Bones::of(&chain)),
            canvas: (400, 300),
            style: 0,
            target: (250.0, 120.0),
            targets: Vec::new(),
            active: None,
            scenes: vec![SceneRecord::of(&scene)],
            comparing: false,
        };
        let text = format!(
            "ik{LINK_FORMAT}.{}",
            URL_SAFE_NO_PAD.encode(postcard::to_allocvec(&record).unwrap())
        );
        let mut app = App::new(config);
        app.open_link(&Link::parse(&text).unwrap()).unwrap();
        let name = chain.effector_names()[0].clone();
        assert_eq!(
            app.targets(),
            &[(name.clone(), Some(DVec2::new(250.0, 120.0)))]
        );
        assert_eq!(app.active(), Some(name.as_str()));
        app.update(&Input {
            keys: vec![crate::app::Key::Space],
            mouse: Some(DVec2::new(260.0, 110.0)),
            ..Input::default()
        });
        assert_eq!(app.target(), DVec2::new(260.0, 110.0));
    }
}
