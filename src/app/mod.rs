//! The interactive app without its window: input arrives as plain data ([`Input`]: the mouse in
//! canvas pixels, its buttons, the keys pressed this frame), [`App::update`] applies it to the
//! scene (edit, solve, record), and [`App::draw`] paints through the one renderer. The minifb
//! window in `window.rs` and the web page are glue around this one type, so tests drive the
//! whole app without a display.
//!
//! Every body has one list of targets, one per effector, and one **active** effector that
//! follows the mouse: at first the first effector, on its own tip. A body of one effector (a
//! chain) has no other to choose, so its one effector always follows the mouse and a press
//! selects a joint. With several, a left press within [`GRAB_RADIUS`] of an effector drags
//! that one (the one active before is pinned where its target was), and releasing pins it
//! where it is: then none follows the mouse until one is chosen; a press elsewhere selects a
//! bone's joint. `1`-`9` make effector N active (in `effectors` order), following the mouse
//! without a press, pinning the previous one the same way. `Backspace` frees the active
//! effector (it just follows, and no effector follows the mouse until one is chosen);
//! `Shift`+press on an effector pins it where it is now. The live edits work on the selected
//! bone; `+` adds a bone (a chain grows at its end, any other body at the selected bone's
//! tip), `-` removes one (a chain's last, another body's selected leaf).
//!
//! A recording starts a fresh scene (frame 0, empty plot) from the current pose and writes a
//! script with per-frame targets and the exact start pose; `ikchain render` on it draws the
//! same scene layer, pixel for pixel, as the window drew.

mod bones;
mod draw;
mod edits;
mod follow;
mod goals;
mod keys;
mod link;
mod link_extra;
mod obstacles;
mod panel;
mod play;
mod record;
mod stepping;
mod timing;

use std::path::PathBuf;

use glam::DVec2;

pub use draw::help_lines;
pub use follow::SKELETON_HELP;
pub use keys::{Action, BINDINGS, Input, Key, MOUSE_HELP, action_for};
pub use link::{LINK_FORMAT, Link, MAX_LINK};
pub use panel::NO_QUIT_HELP;
pub use record::{Download, Files, SaveResult};

use crate::Error;
use crate::model::{Skeleton, shown_degrees};
use crate::render::{Renderer, Style};
use crate::scene::Scene;
use crate::settings::{ChainSettings, SolverSettings, Val};
use crate::solve::{SolveParams, SolverKind};
use record::Recording;

/// Most segments the window lets you add.
pub const MAX_LIVE_SEGMENTS: usize = 5000;
/// Frames per second of the live loop (and of recordings).
pub const FPS: f64 = 60.0;
/// A click this close (canvas pixels) to a joint selects it.
pub const PICK_RADIUS: f64 = 14.0;
/// A press this close (canvas pixels) to a skeleton's effector grabs it.
pub const GRAB_RADIUS: f64 = 20.0;

/// How the app starts.
#[derive(Debug, Clone)]
pub struct AppConfig {
    /// The body: a chain (its effector follows the mouse) or a skeleton.
    pub body: Skeleton,
    /// A skeleton's `effectors` list as its file gave it (None: every leaf), kept when bones
    /// are added; None for a chain.
    pub effectors: Option<Vec<String>>,
    /// The solver.
    pub kind: SolverKind,
    /// Its parameters.
    pub params: SolveParams,
    /// Canvas (window) size.
    pub canvas: (u32, u32),
    /// Where screenshots and recordings go.
    pub out_dir: PathBuf,
    /// The drawing style.
    pub style: Style,
    /// Start in the comparison mode.
    pub compare: bool,
}

impl AppConfig {
    /// The window's start from chain and solver settings (flags over a chain file): the base
    /// defaults to the canvas centre.
    pub fn from_settings(
        mut chain: ChainSettings,
        solver: &SolverSettings,
        canvas: (u32, u32),
        out_dir: PathBuf,
        hud: bool,
        compare: bool,
    ) -> Result<Self, Error> {
        if chain.base.is_none() {
            chain.base = Some(Val::flag(
                DVec2::new(canvas.0 as f64 / 2.0, canvas.1 as f64 / 2.0),
                "the window's centre",
            ));
        }
        let built = chain.build()?;
        let params = solver.params()?;
        Ok(Self {
            body: built,
            effectors: None,
            kind: solver.kind(),
            params,
            canvas,
            out_dir,
            compare: compare || solver.compare(),
            style: Style {
                hud,
                plot: hud,
                ..Style::default()
            },
        })
    }
}

/// The interactive app: scene, targets, selection, live settings, recording.
pub struct App {
    scene: Scene,
    renderer: Renderer,
    canvas: (u32, u32),
    /// The targets by effector name, in `effectors` order (None: free), the active effector,
    /// and the `effectors` list a skeleton's file gave.
    targets: Vec<(String, Option<DVec2>)>,
    /// The angle goals by effector name, degrees (see `goals.rs`).
    angles: Vec<(String, f64)>,
    /// The pointer this frame (the last inside the canvas), where `B` puts a pole.
    pointer: Option<DVec2>,
    active: Option<String>,
    effectors: Option<Vec<String>>,
    selected: Option<usize>,
    paused: bool,
    help: bool,
    quit: bool,
    prev_left: bool,
    /// The effector a left press grabbed (a skeleton's), pinned where it is on release.
    dragging: Option<String>,
    /// The obstacle a left press grabbed, moved or resized while the button is down.
    grab: Option<obstacles::Grab>,
    recording: Option<Recording>,
    outbox: record::Outbox,
    message: Option<(String, u32)>,
    fps: f64,
    solve_micros: timing::Recent,
    /// The shell's clock resolution, µs (0: fine), see `timing.rs`.
    clock_us: f64,
    saved: Vec<PathBuf>,
    last_input: Input,
    idle: bool,
    /// The comparison mode's scenes, one per solver (empty when off).
    compare: Vec<Scene>,
    compare_micros: Vec<timing::Recent>,
    /// Messages not yet taken by the shell (see [`App::take_log`]).
    log: Vec<String>,
    /// The step mode and the landscape panel.
    watch: stepping::Watch,
    /// The shell's clock and the last input's time.
    clock: ShellClock,
    /// A script playing (see `play.rs`).
    playing: Option<play::Playing>,
    /// `Esc` outside the step mode quits (see `panel.rs`).
    quits: bool,
}

/// What the app knows of time, all of it from the shell: the clock it may hand over (for the
/// solve's timing) and the last input's time (for the frames per second).
#[derive(Debug, Default, Clone, Copy)]
struct ShellClock {
    shell: Option<fn() -> f64>,
    last_time: f64,
}

impl ShellClock {
    fn set(&mut self, clock: fn() -> f64) {
        self.shell = Some(clock);
    }

    /// Seconds on the shell's clock (0 without one).
    fn now(&self) -> f64 {
        self.shell.map_or(0.0, |c| c())
    }

    /// A frame's input time: `fps` smoothed from the time since the last, when both carry one.
    fn frame(&mut self, time: f64, fps: &mut f64) {
        let dt = time - self.last_time;
        if self.last_time > 0.0 && dt > 0.0 && dt.is_finite() {
            *fps = if *fps > 0.0 {
                0.9 * *fps + 0.1 / dt
            } else {
                1.0 / dt
            };
        }
        if time > 0.0 {
            self.last_time = time;
        }
    }
}

impl App {
    /// A new app at frame 0: the first effector active, on its own tip, the others free.
    pub fn new(config: AppConfig) -> Self {
        let scene = Scene::new(config.body, config.kind, config.params);
        let (targets, active) = follow::first_targets(scene.body());
        let mut app = Self {
            scene,
            renderer: Renderer::new(config.style),
            canvas: config.canvas,
            targets,
            angles: Vec::new(),
            pointer: None,
            active,
            effectors: config.effectors,
            selected: None,
            paused: false,
            help: false,
            quit: false,
            prev_left: false,
            dragging: None,
            grab: None,
            recording: None,
            outbox: record::Outbox::new(config.out_dir),
            message: None,
            // Nothing measured yet: the live panel shows no rate until the shell's clock or
            // [`App::set_fps`] gives one.
            fps: 0.0,
            solve_micros: timing::Recent::default(),
            clock_us: 0.0,
            saved: Vec::new(),
            last_input: Input::default(),
            idle: false,
            compare: Vec::new(),
            compare_micros: Vec::new(),
            log: Vec::new(),
            watch: stepping::Watch::default(),
            clock: ShellClock::default(),
            playing: None,
            quits: true,
        };
        if config.compare {
            app.start_compare();
        }
        app
    }

    /// The app with a place for its files (screenshots and recordings in the folder of
    /// [`AppConfig::out_dir`]); without one, as on the web page, each is a download for the
    /// shell ([`App::take_downloads`]).
    pub fn with_files(mut self, files: Box<dyn Files>) -> Self {
        self.outbox.set_files(files);
        self
    }

    /// The downloads made since the last call.
    pub fn take_downloads(&mut self) -> Vec<Download> {
        self.outbox.take_downloads()
    }

    /// The comparison mode's scenes (empty when it is off).
    pub fn compare_scenes(&self) -> &[Scene] {
        &self.compare
    }

    /// One scene per solver: copies of the scene (history and targets kept), each with its
    /// solver, each timed on its own.
    fn start_compare(&mut self) {
        self.compare = crate::scene::one_per_solver(&self.scene, Scene::set_solver);
        self.compare_micros = vec![timing::Recent::default(); self.compare.len()];
    }

    /// The scene and every scene of the comparison: where an edit of the body lands.
    fn every_scene_mut(&mut self) -> impl Iterator<Item = &mut Scene> {
        std::iter::once(&mut self.scene).chain(self.compare.iter_mut())
    }

    /// Leaves the comparison: the scene of the solver chosen before goes on where it is.
    fn end_compare(&mut self) {
        let kind = self.scene.solver_kind();
        if let Some(s) = self.compare.iter().find(|s| s.solver_kind() == kind) {
            self.scene = s.clone();
        }
        self.compare.clear();
        self.compare_micros.clear();
    }

    /// The scene (body, solver, last report; the first solver's in the comparison mode is
    /// [`App::compare_scenes`]).
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The scene drawn: the first solver's in the comparison mode.
    fn shown(&self) -> &Scene {
        self.compare.first().unwrap_or(&self.scene)
    }

    /// The canvas size.
    pub fn canvas(&self) -> (u32, u32) {
        self.canvas
    }

    /// The selected joint (a skeleton's bone, canonical index).
    pub fn selected(&self) -> Option<usize> {
        self.selected
    }

    /// Whether solving is paused.
    pub fn paused(&self) -> bool {
        self.paused
    }

    /// Whether a recording is running.
    pub fn recording(&self) -> bool {
        self.recording.is_some()
    }

    /// Whether the help overlay is shown.
    pub fn help_shown(&self) -> bool {
        self.help
    }

    /// The limits of each joint in degrees (the body's radians, shown to 1e-9 degree).
    pub fn limits_deg(&self) -> Vec<Option<(f64, f64)>> {
        (0..self.scene.body().len())
            .map(|i| self.joint_limits_deg(i))
            .collect()
    }

    fn joint_limits_deg(&self, i: usize) -> Option<(f64, f64)> {
        self.scene.body().joints()[i]
            .limits
            .map(|l| (shown_degrees(l.min), shown_degrees(l.max)))
    }

    /// The probe in degrees (the parameters' radians, shown to 1e-9 degree).
    pub fn probe_deg(&self) -> f64 {
        shown_degrees(self.scene.params().probe)
    }

    /// Quit was asked for.
    pub fn quit_requested(&self) -> bool {
        self.quit
    }

    /// The first effector's target (a chain's one), or where it is while it is free.
    pub fn target(&self) -> DVec2 {
        self.targets
            .first()
            .and_then(|(_, t)| *t)
            .unwrap_or_else(|| self.shown().body().effector())
    }

    /// The active effector's name.
    pub fn active(&self) -> Option<&str> {
        self.active.as_deref()
    }

    /// The targets by effector name, in `effectors` order (None: free).
    pub fn targets(&self) -> &[(String, Option<DVec2>)] {
        &self.targets
    }

    /// The status line, if one is showing.
    pub fn message(&self) -> Option<&str> {
        self.message.as_ref().map(|(m, _)| m.as_str())
    }

    /// Files written so far (screenshots, recordings), in order.
    pub fn saved(&self) -> &[PathBuf] {
        &self.saved
    }

    /// Tells the app the measured frame rate (for the live panel).
    pub fn set_fps(&mut self, fps: f64) {
        self.fps = fps;
    }

    /// The shell's clock (seconds, monotonic): the solve's time in the live panel is measured
    /// with it. The app reads no clock of its own (a page has none it could read).
    pub fn set_clock(&mut self, clock: fn() -> f64) {
        self.clock.set(clock);
    }

    fn say(&mut self, m: impl Into<String>) {
        let m = m.into();
        self.log.push(m.clone());
        self.message = Some((m, (3.0 * FPS) as u32));
    }

    /// What the app has said since the last call (saved files, failures, modes), oldest
    /// first; the shell prints it. The library prints nothing itself.
    pub fn take_log(&mut self) -> Vec<String> {
        std::mem::take(&mut self.log)
    }

    /// True when the last frame changed nothing on screen but the live timings: same input, no
    /// keys, a solve that took no iteration, no message counting down. The window then skips
    /// drawing (an idle window costs next to nothing).
    pub fn idle(&self) -> bool {
        self.idle
    }

    /// One frame: keys, mouse, then (unless paused) one solve toward the target(s).
    pub fn update(&mut self, input: &Input) {
        let was_messaging = self.message.is_some();
        self.input(input);
        if !self.paused && !self.watch.frozen() {
            self.play_targets();
            self.solve_frame();
            self.play_advance();
        }
        if let Some((_, left)) = &mut self.message {
            *left = left.saturating_sub(1);
            if *left == 0 {
                self.message = None;
            }
        }
        self.idle = input.keys.is_empty()
            && input.same_as(&self.last_input)
            && !was_messaging
            && self.message.is_none()
            && (self.paused
                || self.watch.frozen()
                || self
                    .compare
                    .iter()
                    .chain(std::iter::once(&self.scene))
                    .all(|s| s.last_report().iterations == 0));
        self.clock.frame(input.time, &mut self.fps);
        if self.last_input != *input {
            self.last_input = input.clone();
        }
    }

    /// The bone whose joint lies within [`PICK_RADIUS`] of `m`, nearest first.
    fn pick(&self, m: DVec2) -> Option<usize> {
        let (start, _) = self.shown().body().bone_positions();
        start
            .iter()
            .enumerate()
            .map(|(i, p)| (i, (*p - m).length()))
            .filter(|(_, d)| *d <= PICK_RADIUS)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
    }

    fn stop_recording_because(&mut self, why: &str) {
        match self.finish_recording() {
            Some(Ok(p)) => self.say(format!(
                "recording stopped ({why}) and saved to {}",
                p.display()
            )),
            Some(Err(e)) => self.say(format!("recording stopped ({why}); saving failed: {e}")),
            None => {}
        }
    }

    fn solver_changed(&mut self) {
        self.stop_recording_because("the solver changed");
    }
}
