//! A script's frames, one by one, as `ikchain render` draws them: the scenes at frame 0, the
//! plan of output frames (one per solve, or one per iteration with `timeline = "iterations"`),
//! each solve stepped once and in order, each frame drawn by the one renderer (a watched solve
//! with its explanation, ghosts and landscape). The headless export ([`crate::export`]) sends
//! these frames to its sinks; the web page renders its GIF from them.

use std::borrow::Borrow;

use glam::DVec2;
use tiny_skia::PixmapMut;

use crate::Error;
use crate::landscape::{Landscape, pair_for};
use crate::render::{ExplainView, LANDSCAPE_SAMPLES, Renderer};
use crate::scene::{Explained, Scene};
use crate::script::{Script, Timeline};
use crate::style::Style;

/// The scenes of a script at frame 0: one, or one per solver in the comparison mode.
pub fn scenes_of(script: &Script) -> Result<Vec<Scene>, Error> {
    let first = scene_of(script)?;
    Ok(if script.solver.compare() {
        crate::scene::one_per_solver(&first, Scene::set_solver)
    } else {
        vec![first]
    })
}

/// The scene of a script at frame 0: its body, solver and parameters.
pub fn scene_of(script: &Script) -> Result<Scene, Error> {
    let params = script
        .solver
        .params()
        .map_err(|e| Error::Input(e.to_string()))?;
    Ok(Scene::new(
        script.body.clone(),
        script.solver.kind(),
        params,
    ))
}

/// A frame's view of its solve in a script: the iteration `shown` (None: the last) with the
/// style's ghosts, explanation and landscape; and the pose to draw the body in.
fn script_view<'a>(
    ex: &'a Explained,
    landscape: Option<&'a Landscape>,
    shown: Option<usize>,
    style: &Style,
) -> (ExplainView<'a>, (&'a [f64], &'a [f64])) {
    let n = shown.unwrap_or(ex.iterations.len());
    let view = ExplainView {
        start: &ex.start,
        iterations: &ex.iterations,
        shown: n,
        kind: ex.kind,
        selected: None,
        ghosts: style.ghosts,
        explain: style.explain,
        landscape,
    };
    (view, (ex.pose(n), ex.lengths(n)))
}

/// Steps every scene to solve `k` of `script`: each effector toward its path's target.
fn step_solve(script: &Script, scenes: &mut [Scene], k: u64, fps: f64) -> Result<(), Error> {
    let frame_err = |e: Error| Error::Input(format!("{}: frame {k}: {e}", script.file.display()));
    let targets = script.targets_at(k, fps);
    for t in targets.iter().flatten() {
        check_target(script, k, *t)?;
    }
    let angles = script.angles_at(k, fps);
    let active = script.active_at(k);
    let obstacles = script.obstacles_at(k);
    for scene in scenes.iter_mut() {
        if let Some(o) = obstacles.filter(|o| *o != scene.body().obstacles()) {
            scene.body_mut().set_obstacles(o.to_vec());
        }
        scene.set_active(active);
        scene.step_goals(&targets, &angles).map_err(frame_err)?;
    }
    Ok(())
}

fn check_target(script: &Script, k: u64, target: DVec2) -> Result<(), Error> {
    if target.is_finite() {
        return Ok(());
    }
    Err(Error::Input(format!(
        "{}: [path]: the target of frame {k} is not a finite point ({}, {}); the path's numbers overflow",
        script.file.display(),
        target.x,
        target.y
    )))
}

/// A script's output frames (see the module docs), of a script borrowed (`&Script`) or owned.
pub struct Playback<S: Borrow<Script>> {
    script: S,
    fps: f64,
    scenes: Vec<Scene>,
    /// Per output frame: its solve, and the iteration shown (`None`: the pose the solve ends
    /// in).
    plan: Vec<(u64, Option<usize>)>,
    style: Style,
    renderer: Renderer,
    canvas: (u32, u32),
    watch: bool,
    stepped: Option<u64>,
    explained: Option<(Explained, Option<Landscape>)>,
}

impl<S: Borrow<Script>> Playback<S> {
    /// The frames of `script` at `fps`, with the HUD and plot as the style says unless `hud`
    /// is false. `check` is called between the solves that plan a timeline of iterations (an
    /// interrupt's error ends it).
    pub fn new(
        owner: S,
        fps: f64,
        hud: bool,
        check: &dyn Fn() -> Result<(), Error>,
    ) -> Result<Self, Error> {
        let script = owner.borrow();
        let solves = script.frame_count_at(fps);
        let scenes = scenes_of(script)?;
        let by_iteration = script.canvas.timeline == Timeline::Iterations;
        if by_iteration && scenes.len() != 1 {
            return Err(Error::Input(format!(
                "{}: [canvas] timeline = \"iterations\" shows one solver's iterations; it does not combine with compare",
                script.file.display()
            )));
        }
        let plan: Vec<(u64, Option<usize>)> = if by_iteration {
            let mut copy = scenes.clone();
            let mut plan = Vec::new();
            for k in 0..solves {
                check()?;
                step_solve(script, &mut copy, k, fps)?;
                let n = copy[0].last_report().iterations;
                plan.extend((0..n.max(1)).map(|i| (k, Some((i + 1).min(n)))));
            }
            plan
        } else {
            (0..solves).map(|k| (k, None)).collect()
        };
        let mut style = script.style;
        if !hud {
            style.hud = false;
            style.plot = false;
        }
        let canvas = (script.canvas.width, script.canvas.height);
        Ok(Self {
            script: owner,
            fps,
            scenes,
            plan,
            style,
            renderer: Renderer::new(style),
            canvas,
            watch: style.watches_solves() || by_iteration,
            stepped: None,
            explained: None,
        })
    }

    /// The script.
    pub fn script(&self) -> &Script {
        self.script.borrow()
    }

    /// Output frames in all.
    pub fn len(&self) -> u64 {
        self.plan.len() as u64
    }

    /// Whether there are none (a parsed script always has one).
    pub fn is_empty(&self) -> bool {
        self.plan.is_empty()
    }

    /// The scenes (after [`Playback::step_to`]: at that frame's solve).
    pub fn scenes(&self) -> &[Scene] {
        &self.scenes
    }

    /// Steps the solve output frame `o` shows, if it is not the last one stepped (frames are
    /// taken in order); returns that solve's index when it was stepped now.
    pub fn step_to(&mut self, o: u64) -> Result<Option<u64>, Error> {
        let (k, _) = self.plan[o as usize];
        if self.stepped == Some(k) {
            return Ok(None);
        }
        self.stepped = Some(k);
        self.explained = None;
        step_solve(self.script.borrow(), &mut self.scenes, k, self.fps)?;
        Ok(Some(k))
    }

    /// Draws output frame `o` (its solve stepped) into `pm`, scaled to fit.
    pub fn draw(&mut self, o: u64, pm: &mut PixmapMut) {
        let (_, shown) = self.plan[o as usize];
        let (canvas, style) = (self.canvas, self.style);
        if self.watch && self.scenes.len() == 1 {
            let scene = &self.scenes[0];
            if self.explained.is_none() {
                self.explained = scene.explain_last().map(|ex| {
                    let parents = scene.body().parents();
                    let l = style
                        .landscape
                        .then(|| pair_for(parents, None))
                        .flatten()
                        .and_then(|pair| scene.landscape(pair, LANDSCAPE_SAMPLES).ok());
                    (ex, l)
                });
            }
            match &self.explained {
                // The solve of this frame took iterations: it is the one shown.
                Some((ex, l)) if scene.last_report().iterations > 0 => {
                    let (view, (pose, lengths)) = script_view(ex, l.as_ref(), shown, &style);
                    let posed = scene.posed(pose, lengths);
                    self.renderer.render_explained(&posed, &view, canvas, pm);
                }
                _ => self.renderer.render_scenes(&self.scenes, canvas, pm),
            }
        } else {
            self.renderer.render_scenes(&self.scenes, canvas, pm);
        }
    }
}
