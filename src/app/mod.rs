//! The interactive app without its window: input arrives as plain data ([`Input`]: the mouse in
//! canvas pixels, its buttons, the keys pressed this frame), [`App::update`] applies it to the
//! scene (edit, solve, record), and [`App::draw`] paints through the one renderer. The minifb
//! window in `window.rs` is glue around this, so tests drive the whole app without a display.
//!
//! A recording starts a fresh scene (frame 0, empty plot) from the current pose and writes a
//! script with per-frame `samples` and the exact start pose; `ikchain render` on it draws the
//! same scene layer, pixel for pixel, as the window drew.

mod edits;
mod keys;
mod record;
mod stepping;
pub mod tree;

use std::path::PathBuf;

use glam::DVec2;
use tiny_skia::PixmapMut;

pub use keys::{Action, BINDINGS, Input, Key, MOUSE_HELP, action_for};
pub use record::{Download, SaveResult};
pub use tree::{TreeApp, TreeConfig};

use crate::Error;
use crate::config::{ChainSettings, SolverSettings, Val};
use crate::model::{Chain, Joint, Limits, shown_degrees};
use crate::render::{self, Renderer, Style};
use crate::scene::Scene;
use crate::solve::{SolveParams, SolverKind};
use record::Recording;

/// Most segments the window lets you add.
pub const MAX_LIVE_SEGMENTS: usize = 5000;
/// Frames per second of the live loop (and of recordings).
pub const FPS: f64 = 60.0;
/// A click this close (canvas pixels) to a joint selects it.
pub const PICK_RADIUS: f64 = 14.0;

/// How the app starts.
#[derive(Debug, Clone)]
pub struct AppConfig {
    /// The chain.
    pub chain: Chain,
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
            chain: built,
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

/// The interactive app: scene, selection, live settings, recording.
pub struct App {
    scene: Scene,
    renderer: Renderer,
    canvas: (u32, u32),
    target: DVec2,
    selected: Option<usize>,
    paused: bool,
    help: bool,
    quit: bool,
    prev_left: bool,
    recording: Option<Recording>,
    outbox: record::Outbox,
    message: Option<(String, u32)>,
    fps: f64,
    solve_micros: f64,
    saved: Vec<PathBuf>,
    last_input: Input,
    idle: bool,
    /// The comparison mode's scenes, one per solver (empty when off).
    compare: Vec<Scene>,
    compare_micros: Vec<f64>,
    /// Messages not yet taken by the shell (see [`App::take_log`]).
    log: Vec<String>,
    /// The step mode and the landscape panel.
    watch: stepping::Watch,
    /// The shell's clock and the last input's time.
    clock: ShellClock,
}

/// What the app knows of time, all of it from the shell: the clock it may hand over (for the
/// solve's timing) and the last input's time (for the frames per second). Shared by both apps.
#[derive(Debug, Default, Clone, Copy)]
pub(super) struct ShellClock {
    shell: Option<fn() -> f64>,
    last_time: f64,
}

impl ShellClock {
    pub(super) fn set(&mut self, clock: fn() -> f64) {
        self.shell = Some(clock);
    }

    /// Seconds on the shell's clock (0 without one).
    pub(super) fn now(&self) -> f64 {
        self.shell.map_or(0.0, |c| c())
    }

    /// A frame's input time: `fps` smoothed from the time since the last, when both carry one.
    pub(super) fn frame(&mut self, time: f64, fps: &mut f64) {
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
    /// A new app at frame 0; the target starts at the effector.
    pub fn new(config: AppConfig) -> Self {
        let scene = Scene::new(config.chain, config.kind, config.params);
        let target = scene.body().effector();
        let mut app = Self {
            scene,
            renderer: Renderer::new(config.style),
            canvas: config.canvas,
            target,
            selected: None,
            paused: false,
            help: false,
            quit: false,
            prev_left: false,
            recording: None,
            outbox: record::Outbox::new(config.out_dir),
            message: None,
            fps: 0.0,
            solve_micros: 0.0,
            saved: Vec::new(),
            last_input: Input::default(),
            idle: false,
            compare: Vec::new(),
            compare_micros: Vec::new(),
            log: Vec::new(),
            watch: stepping::Watch::default(),
            clock: ShellClock::default(),
        };
        if config.compare {
            app.start_compare();
        }
        app
    }

    /// From now on screenshots and recordings are kept as downloads for the shell (a web
    /// page), not written to the folder.
    pub fn keep_downloads(&mut self) {
        self.outbox.keep_downloads();
    }

    /// The downloads made since the last call.
    pub fn take_downloads(&mut self) -> Vec<Download> {
        self.outbox.take_downloads()
    }

    /// The comparison mode's scenes (empty when it is off).
    pub fn compare_scenes(&self) -> &[Scene] {
        &self.compare
    }

    /// One scene per solver, all from the current chain and parameters.
    fn start_compare(&mut self) {
        self.compare = SolverKind::ALL
            .iter()
            .map(|&k| Scene::new(self.scene.body().clone(), k, self.scene.params()))
            .collect();
        self.compare_micros = vec![0.0; self.compare.len()];
    }

    /// The scene (chain, solver, last report).
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The canvas size.
    pub fn canvas(&self) -> (u32, u32) {
        self.canvas
    }

    /// The selected joint.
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

    /// The limits of each joint in degrees (the chain's radians, shown to 1e-9 degree).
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

    /// The current target.
    pub fn target(&self) -> DVec2 {
        self.target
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

    /// One frame: keys, mouse, then (unless paused) one solve toward the target.
    pub fn update(&mut self, input: &Input) {
        let was_messaging = self.message.is_some();
        for &key in &input.keys {
            if let Some(a) = action_for(key, input.shift) {
                self.apply(a);
            }
        }
        // Left press near a joint selects it; elsewhere it clears the selection.
        if input.left
            && !self.prev_left
            && let Some(m) = input.mouse
        {
            self.selected = self.pick(m);
        }
        self.prev_left = input.left;
        if input.right {
            if let Some(m) = input.mouse
                && m != self.scene.body().base()
            {
                self.stop_recording_because("the base moved");
                let _ = self.scene.body_mut().set_base(m);
            }
        } else if let Some(m) = input.mouse
            && !self.watch.frozen()
        {
            self.target = m;
        }
        if !self.paused && !self.watch.frozen() {
            let start = self.clock.now();
            let stepped = if self.compare.is_empty() {
                self.scene.step(self.target).is_ok()
            } else {
                let mut ok = true;
                let clock = self.clock;
                for (s, t) in self.compare.iter_mut().zip(&mut self.compare_micros) {
                    let t0 = clock.now();
                    ok &= s.step(self.target).is_ok();
                    *t = (clock.now() - t0) * 1e6;
                }
                ok
            };
            if stepped && let Some(r) = &mut self.recording {
                r.samples.push(self.target);
            }
            self.solve_micros = (self.clock.now() - start) * 1e6;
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

    fn pick(&self, m: DVec2) -> Option<usize> {
        let chain = &self.compare.first().unwrap_or(&self.scene).body();
        let pos = chain.positions();
        pos[..chain.len()]
            .iter()
            .enumerate()
            .map(|(i, p)| (i, (*p - m).length()))
            .filter(|(_, d)| *d <= PICK_RADIUS)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
    }

    fn stop_recording_because(&mut self, why: &str) {
        if self.recording.is_some() {
            let r = self.finish_recording();
            match r {
                Some(Ok(p)) => self.say(format!(
                    "recording stopped ({why}) and saved to {}",
                    p.display()
                )),
                Some(Err(e)) => self.say(format!("recording stopped ({why}); saving failed: {e}")),
                None => {}
            }
        }
    }

    fn edit_joint(&mut self, i: usize, f: impl FnOnce(&mut Joint, &mut Option<(f64, f64)>)) {
        self.stop_recording_because("the chain changed");
        let mut j = self.scene.body().joints()[i];
        let mut lim = self.joint_limits_deg(i);
        f(&mut j, &mut lim);
        // Limits beyond -360..360 degrees or wider than a turn are refused, as from a file.
        j.limits = match lim.map(|(a, b)| Limits::from_degrees(a, b)) {
            None => None,
            Some(Ok(l)) => Some(l),
            Some(Err(e)) => return self.say(e.at_index(i).to_string()),
        };
        match self.scene.body_mut().set_joint(i, j) {
            Ok(()) => {}
            Err(e) => self.say(e.at_index(i).to_string()),
        }
    }

    fn solver_changed(&mut self) {
        self.stop_recording_because("the solver changed");
    }

    /// Applies one action. In the comparison mode an edit of the chain or the solver starts
    /// the comparison again from the first solver's pose.
    pub fn apply(&mut self, action: Action) {
        if self.step_keys(action) {
            return;
        }
        let comparing = !self.compare.is_empty();
        if comparing {
            *self.scene.body_mut() = self.compare[0].body().clone();
        }
        // Only the comparison needs to know whether the action changed anything.
        let before = comparing.then(|| (self.scene.body().clone(), self.scene.params()));
        self.apply_inner(action);
        if let Some((chain, params)) = before
            && !self.compare.is_empty()
            && (*self.scene.body() != chain || self.scene.params() != params)
        {
            self.start_compare();
        }
    }

    /// The scene layer: exactly what `ikchain render` draws for the same frame.
    pub fn draw_scene(&mut self, pixmap: &mut PixmapMut) {
        if self.draw_watched(pixmap) {
            return;
        }
        if self.compare.is_empty() {
            self.renderer.render(&self.scene, self.canvas, pixmap);
        } else {
            self.renderer
                .render_scenes(&self.compare, self.canvas, pixmap);
        }
    }

    /// The whole window: the scene layer, then what only the live window shows (selection,
    /// frames per second and solve time, recording, messages, help).
    pub fn draw(&mut self, pixmap: &mut PixmapMut) {
        self.draw_scene(pixmap);
        let shown = self.compare.first().unwrap_or(&self.scene);
        let selected = self
            .selected
            .filter(|&i| i < shown.body().len() && i < self.scene.body().len())
            .map(|i| render::SelectedJoint {
                index: i,
                position: shown.body().positions()[i],
                joint: self.scene.body().joints()[i],
                limits_deg: self.joint_limits_deg(i),
            });
        let help = self.help.then(|| {
            BINDINGS
                .iter()
                .map(|b| b.3)
                .filter(|s| !s.is_empty())
                .chain(std::iter::once(""))
                .chain(MOUSE_HELP.iter().copied())
                .collect()
        });
        let view = render::LiveView {
            canvas: self.canvas,
            selected,
            fps: self.fps,
            solve_micros: self.solve_micros,
            compare_micros: self
                .compare
                .iter()
                .map(|s| s.solver_kind())
                .zip(self.compare_micros.iter().copied())
                .collect(),
            params: self.scene.params(),
            probe_deg: self.probe_deg(),
            recording: self.recording.as_ref().map(|r| r.samples.len()),
            paused: self.paused,
            message: self.message(),
            help,
        };
        render::draw_live(pixmap, &view);
    }
}
