//! The interactive app without its window: input arrives as plain data ([`Input`]: the mouse in
//! canvas pixels, its buttons, the keys pressed this frame), [`App::update`] applies it to the
//! scene (edit, solve, record), and [`App::draw`] paints through the one renderer. The minifb
//! window in `window.rs` is glue around this, so tests drive the whole app without a display.
//!
//! A recording starts a fresh scene (frame 0, empty plot) from the current pose and writes a
//! script with per-frame `samples` and the exact start pose; `ikchain render` on it draws the
//! same scene layer, pixel for pixel, as the window drew.

use std::path::{Path, PathBuf};
use std::time::Instant;

use glam::DVec2;
use serde::Serialize;
use tiny_skia::PixmapMut;

use crate::chain::{Chain, Joint, Limits};
use crate::export::{AtomicFile, ExportError, write_png};
use crate::render::{self, Renderer, Rgb, Style, ToColor};
use crate::scene::Scene;
use crate::solve::{GradientMode, LimitMode, SolveParams, SolverKind};

/// Most segments the window lets you add.
pub const MAX_LIVE_SEGMENTS: usize = 5000;
/// Frames per second of the live loop (and of recordings).
pub const FPS: f64 = 60.0;
/// A click this close (canvas pixels) to a joint selects it.
pub const PICK_RADIUS: f64 = 14.0;

/// A key, as the window reports it (already mapped from the windowing library).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Key {
    /// A printable key, lowercase (`'+'`, `']'`, `'l'`, ...).
    Char(char),
    /// Tab.
    Tab,
    /// Arrow up.
    Up,
    /// Arrow down.
    Down,
    /// Arrow left.
    Left,
    /// Arrow right.
    Right,
    /// Space bar.
    Space,
    /// Escape.
    Escape,
    /// F1.
    F1,
}

/// What happened this frame, as plain data.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Input {
    /// The mouse in canvas pixels, or None when it is outside the window.
    pub mouse: Option<DVec2>,
    /// Left button held.
    pub left: bool,
    /// Right button held.
    pub right: bool,
    /// Shift held.
    pub shift: bool,
    /// Keys pressed this frame (with key repeat), in order.
    pub keys: Vec<Key>,
}

/// Everything a key can do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// Add a segment at the end.
    AddSegment,
    /// Remove the last segment.
    RemoveSegment,
    /// Every segment 10% longer.
    LongerAll,
    /// Every segment 10% shorter.
    ShorterAll,
    /// Select the next joint.
    SelectNext,
    /// Select the previous joint.
    SelectPrev,
    /// The selected segment 10% longer.
    Longer,
    /// The selected segment 10% shorter.
    Shorter,
    /// Limits of the selected joint on or off.
    ToggleLimits,
    /// Widen the selected joint's limits by 5 degrees each side.
    WidenLimits,
    /// Narrow them by 5 degrees each side.
    NarrowLimits,
    /// Shift them 5 degrees counter-clockwise.
    ShiftLimitsLeft,
    /// Shift them 5 degrees clockwise.
    ShiftLimitsRight,
    /// Double the selected joint's stiffness.
    Stiffer,
    /// Halve it.
    Softer,
    /// Every angle back to 0 (within limits).
    ResetPose,
    /// Double the tolerance d.
    ToleranceUp,
    /// Halve it.
    ToleranceDown,
    /// Double the probe g.
    ProbeUp,
    /// Halve it.
    ProbeDown,
    /// Double the iteration limit.
    IterationsUp,
    /// Halve it.
    IterationsDown,
    /// Classic or default mode.
    ToggleMode,
    /// Hard or soft limits.
    ToggleLimitMode,
    /// The next solver.
    NextSolver,
    /// The comparison mode on or off: every solver follows the same target.
    ToggleCompare,
    /// Pause or resume solving.
    Pause,
    /// Save a screenshot.
    Screenshot,
    /// HUD on or off.
    ToggleHud,
    /// The help overlay on or off.
    ToggleHelp,
    /// Start or stop recording.
    Record,
    /// Quit.
    Quit,
}

/// The key bindings: key, whether Shift is held, action, and what the help overlay says.
pub const BINDINGS: &[(Key, bool, Action, &str)] = &[
    (
        Key::Char('+'),
        false,
        Action::AddSegment,
        "+ / =   add a segment",
    ),
    (Key::Char('='), false, Action::AddSegment, ""),
    (
        Key::Char('-'),
        false,
        Action::RemoveSegment,
        "-       remove a segment",
    ),
    (
        Key::Char(']'),
        false,
        Action::LongerAll,
        "] / [   all segments longer / shorter",
    ),
    (Key::Char('['), false, Action::ShorterAll, ""),
    (
        Key::Tab,
        false,
        Action::SelectNext,
        "Tab     select next joint (Shift: previous); or click one",
    ),
    (Key::Tab, true, Action::SelectPrev, ""),
    (
        Key::Up,
        false,
        Action::Longer,
        "Up/Down selected segment longer / shorter",
    ),
    (Key::Down, false, Action::Shorter, ""),
    (
        Key::Char('l'),
        false,
        Action::ToggleLimits,
        "L       selected joint: limits on / off",
    ),
    (
        Key::Char('.'),
        false,
        Action::WidenLimits,
        ". / ,   widen / narrow its limits",
    ),
    (Key::Char(','), false, Action::NarrowLimits, ""),
    (
        Key::Left,
        false,
        Action::ShiftLimitsLeft,
        "Left/Right shift its limits",
    ),
    (Key::Right, false, Action::ShiftLimitsRight, ""),
    (
        Key::Char('k'),
        false,
        Action::Stiffer,
        "K / J   its stiffness up / down",
    ),
    (Key::Char('j'), false, Action::Softer, ""),
    (
        Key::Char('r'),
        false,
        Action::ResetPose,
        "R       reset the pose",
    ),
    (
        Key::Char('t'),
        false,
        Action::ToleranceUp,
        "T       tolerance d x2 (Shift: /2)",
    ),
    (Key::Char('t'), true, Action::ToleranceDown, ""),
    (
        Key::Char('g'),
        false,
        Action::ProbeUp,
        "G       probe g x2 (Shift: /2)",
    ),
    (Key::Char('g'), true, Action::ProbeDown, ""),
    (
        Key::Char('i'),
        false,
        Action::IterationsUp,
        "I       max iterations x2 (Shift: /2)",
    ),
    (Key::Char('i'), true, Action::IterationsDown, ""),
    (
        Key::Char('m'),
        false,
        Action::ToggleMode,
        "M       mode classic / default",
    ),
    (
        Key::Char('s'),
        false,
        Action::ToggleLimitMode,
        "S       limits hard / soft",
    ),
    (
        Key::Char('v'),
        false,
        Action::NextSolver,
        "V       next solver",
    ),
    (
        Key::Char('x'),
        false,
        Action::ToggleCompare,
        "X       compare every solver on the same target",
    ),
    (Key::Space, false, Action::Pause, "Space   pause"),
    (
        Key::Char('p'),
        false,
        Action::Screenshot,
        "P       screenshot (PNG)",
    ),
    (
        Key::Char('u'),
        false,
        Action::ToggleHud,
        "U       HUD on / off",
    ),
    (
        Key::Char('c'),
        false,
        Action::Record,
        "C       start / stop recording",
    ),
    (
        Key::Char('h'),
        false,
        Action::ToggleHelp,
        "H / F1  this help",
    ),
    (Key::F1, false, Action::ToggleHelp, ""),
    (Key::Escape, false, Action::Quit, "Esc     quit"),
];

/// Right mouse button: drag the base. Printed under the key list.
pub const MOUSE_HELP: &[&str] = &[
    "mouse   the target: the effector follows it",
    "left    click near a joint to select it",
    "right   drag to move the base",
];

/// The action bound to a key with or without Shift.
pub fn action_for(key: Key, shift: bool) -> Option<Action> {
    BINDINGS
        .iter()
        .find(|(k, s, _, _)| *k == key && *s == shift)
        .or_else(|| BINDINGS.iter().find(|(k, s, _, _)| *k == key && !*s))
        .map(|(_, _, a, _)| *a)
}

/// How the app starts.
#[derive(Debug, Clone)]
pub struct AppConfig {
    /// The chain.
    pub chain: Chain,
    /// Per-joint limits in degrees, as given (kept in degrees so recordings round-trip).
    pub limits_deg: Vec<Option<(f64, f64)>>,
    /// The solver.
    pub kind: SolverKind,
    /// Its parameters.
    pub params: SolveParams,
    /// The probe in degrees, as given.
    pub probe_deg: f64,
    /// Canvas (window) size.
    pub canvas: (u32, u32),
    /// Where screenshots and recordings go.
    pub out_dir: PathBuf,
    /// The drawing style.
    pub style: Style,
    /// Start in the comparison mode.
    pub compare: bool,
}

struct Recording {
    path: PathBuf,
    start: Chain,
    limits_deg: Vec<Option<(f64, f64)>>,
    kind: SolverKind,
    params: SolveParams,
    probe_deg: f64,
    style: Style,
    compare: bool,
    samples: Vec<DVec2>,
}

/// The interactive app: scene, selection, live settings, recording.
pub struct App {
    scene: Scene,
    renderer: Renderer,
    canvas: (u32, u32),
    target: DVec2,
    limits_deg: Vec<Option<(f64, f64)>>,
    probe_deg: f64,
    selected: Option<usize>,
    paused: bool,
    help: bool,
    quit: bool,
    prev_left: bool,
    recording: Option<Recording>,
    out_dir: PathBuf,
    message: Option<(String, u32)>,
    fps: f64,
    solve_micros: f64,
    saved: Vec<PathBuf>,
    last_input: Input,
    idle: bool,
    /// The comparison mode's scenes, one per solver (empty when off).
    compare: Vec<Scene>,
    compare_micros: Vec<f64>,
}

/// A file the app wrote (screenshot or recording), or failed to.
pub type SaveResult = Result<PathBuf, ExportError>;

impl App {
    /// A new app at frame 0; the target starts at the effector.
    pub fn new(config: AppConfig) -> Self {
        let mut params = config.params;
        params.probe = config.probe_deg.to_radians();
        let scene = Scene::new(config.chain, config.kind, params);
        let target = scene.chain.effector();
        let mut app = Self {
            scene,
            renderer: Renderer::new(config.style),
            canvas: config.canvas,
            target,
            limits_deg: config.limits_deg,
            probe_deg: config.probe_deg,
            selected: None,
            paused: false,
            help: false,
            quit: false,
            prev_left: false,
            recording: None,
            out_dir: config.out_dir,
            message: None,
            fps: 0.0,
            solve_micros: 0.0,
            saved: Vec::new(),
            last_input: Input::default(),
            idle: false,
            compare: Vec::new(),
            compare_micros: Vec::new(),
        };
        if config.compare {
            app.start_compare();
        }
        app
    }

    /// The comparison mode's scenes (empty when it is off).
    pub fn compare_scenes(&self) -> &[Scene] {
        &self.compare
    }

    /// One scene per solver, all from the current chain and parameters.
    fn start_compare(&mut self) {
        self.compare = SolverKind::ALL
            .iter()
            .map(|&k| Scene::new(self.scene.chain.clone(), k, self.scene.params))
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

    /// The limits of each joint in degrees.
    pub fn limits_deg(&self) -> &[Option<(f64, f64)>] {
        &self.limits_deg
    }

    /// The probe in degrees.
    pub fn probe_deg(&self) -> f64 {
        self.probe_deg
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

    fn say(&mut self, m: impl Into<String>) {
        let m = m.into();
        eprintln!("ikchain: {m}");
        self.message = Some((m, (3.0 * FPS) as u32));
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
                && m != self.scene.chain.base()
            {
                self.stop_recording_because("the base moved");
                let _ = self.scene.chain.set_base(m);
            }
        } else if let Some(m) = input.mouse {
            self.target = m;
        }
        if !self.paused {
            let start = Instant::now();
            let stepped = if self.compare.is_empty() {
                self.scene.step(self.target).is_ok()
            } else {
                let mut ok = true;
                for (s, t) in self.compare.iter_mut().zip(&mut self.compare_micros) {
                    let t0 = Instant::now();
                    ok &= s.step(self.target).is_ok();
                    *t = t0.elapsed().as_secs_f64() * 1e6;
                }
                ok
            };
            if stepped && let Some(r) = &mut self.recording {
                r.samples.push(self.target);
            }
            self.solve_micros = start.elapsed().as_secs_f64() * 1e6;
        }
        if let Some((_, left)) = &mut self.message {
            *left = left.saturating_sub(1);
            if *left == 0 {
                self.message = None;
            }
        }
        self.idle = input.keys.is_empty()
            && *input == self.last_input
            && !was_messaging
            && self.message.is_none()
            && (self.paused
                || self
                    .compare
                    .iter()
                    .chain(std::iter::once(&self.scene))
                    .all(|s| s.last_report().iterations == 0));
        if self.last_input != *input {
            self.last_input = input.clone();
        }
    }

    fn pick(&self, m: DVec2) -> Option<usize> {
        let chain = &self.compare.first().unwrap_or(&self.scene).chain;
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
        let mut j = self.scene.chain.joints()[i];
        let mut lim = self.limits_deg[i];
        f(&mut j, &mut lim);
        // Limits beyond -360..360 degrees or wider than a turn are refused, as from a file.
        j.limits = match lim.map(|(a, b)| Limits::from_degrees(a, b)) {
            None => None,
            Some(Ok(l)) => Some(l),
            Some(Err(e)) => return self.say(e.at_index(i).to_string()),
        };
        match self.scene.chain.set_joint(i, j) {
            Ok(()) => self.limits_deg[i] = lim,
            Err(e) => self.say(e.at_index(i).to_string()),
        }
    }

    fn solver_changed(&mut self) {
        self.stop_recording_because("the solver changed");
    }

    /// Applies one action. In the comparison mode an edit of the chain or the solver starts
    /// the comparison again from the first solver's pose.
    pub fn apply(&mut self, action: Action) {
        let comparing = !self.compare.is_empty();
        if comparing {
            self.scene.chain = self.compare[0].chain.clone();
        }
        // Only the comparison needs to know whether the action changed anything.
        let before = comparing.then(|| (self.scene.chain.clone(), self.scene.params));
        self.apply_inner(action);
        if let Some((chain, params)) = before
            && !self.compare.is_empty()
            && (self.scene.chain != chain || self.scene.params != params)
        {
            self.start_compare();
        }
    }

    fn apply_inner(&mut self, action: Action) {
        let n = self.scene.chain.len();
        let sel = self.selected.filter(|&i| i < n);
        match action {
            Action::AddSegment => {
                if n < MAX_LIVE_SEGMENTS {
                    self.stop_recording_because("the chain changed");
                    let len = self.scene.chain.joints()[n - 1].length;
                    if self.scene.chain.push(Joint::new(len, 0.0)).is_ok() {
                        self.limits_deg.push(None);
                    }
                }
            }
            Action::RemoveSegment => {
                if n > 1 {
                    self.stop_recording_because("the chain changed");
                    self.scene.chain.pop();
                    self.limits_deg.pop();
                    if self.selected == Some(n - 1) {
                        self.selected = None;
                    }
                }
            }
            Action::LongerAll | Action::ShorterAll => {
                let f = if action == Action::LongerAll {
                    1.1
                } else {
                    1.0 / 1.1
                };
                for i in 0..n {
                    self.edit_joint(i, |j, _| j.length = (j.length * f).clamp(0.5, 1e5));
                }
            }
            Action::SelectNext => {
                self.selected = Some(sel.map_or(0, |i| (i + 1) % n));
            }
            Action::SelectPrev => {
                self.selected = Some(sel.map_or(n - 1, |i| (i + n - 1) % n));
            }
            Action::Longer | Action::Shorter => {
                if let Some(i) = sel {
                    let f = if action == Action::Longer {
                        1.1
                    } else {
                        1.0 / 1.1
                    };
                    self.edit_joint(i, |j, _| j.length = (j.length * f).clamp(0.5, 1e5));
                }
            }
            Action::ToggleLimits => {
                if let Some(i) = sel {
                    self.edit_joint(i, |j, lim| {
                        *lim = match lim {
                            Some(_) => None,
                            None => {
                                let a = j.angle.to_degrees().clamp(-180.0, 180.0).round();
                                Some((a - 45.0, a + 45.0))
                            }
                        }
                    });
                }
            }
            Action::WidenLimits | Action::NarrowLimits => {
                if let Some(i) = sel {
                    let d = if action == Action::WidenLimits {
                        5.0
                    } else {
                        -5.0
                    };
                    self.edit_joint(i, |_, lim| {
                        if let Some((a, b)) = lim {
                            let (na, nb) = (*a - d, *b + d);
                            if nb - na >= 0.0 && nb - na <= 360.0 {
                                *lim = Some((na, nb));
                            }
                        }
                    });
                }
            }
            Action::ShiftLimitsLeft | Action::ShiftLimitsRight => {
                if let Some(i) = sel {
                    let d = if action == Action::ShiftLimitsRight {
                        5.0
                    } else {
                        -5.0
                    };
                    self.edit_joint(i, |_, lim| {
                        if let Some((a, b)) = lim {
                            *lim = Some((*a + d, *b + d));
                        }
                    });
                }
            }
            Action::Stiffer | Action::Softer => {
                if let Some(i) = sel {
                    self.edit_joint(i, |j, _| {
                        j.stiffness = if action == Action::Stiffer {
                            if j.stiffness == 0.0 {
                                0.5
                            } else {
                                (j.stiffness * 2.0).min(1024.0)
                            }
                        } else if j.stiffness <= 0.5 {
                            0.0
                        } else {
                            j.stiffness / 2.0
                        };
                    });
                }
            }
            Action::ResetPose => {
                self.stop_recording_because("the pose was reset");
                let zeros = vec![0.0; n];
                let _ = self.scene.chain.set_angles(&zeros);
            }
            Action::ToleranceUp | Action::ToleranceDown => {
                self.solver_changed();
                let f = if action == Action::ToleranceUp {
                    2.0
                } else {
                    0.5
                };
                let p = &mut self.scene.params;
                p.tolerance = (p.tolerance * f).clamp(1e-4, 100.0);
            }
            Action::ProbeUp | Action::ProbeDown => {
                self.solver_changed();
                let f = if action == Action::ProbeUp { 2.0 } else { 0.5 };
                self.probe_deg = (self.probe_deg * f).clamp(1e-3, 45.0);
                self.scene.params.probe = self.probe_deg.to_radians();
            }
            Action::IterationsUp | Action::IterationsDown => {
                self.solver_changed();
                let p = &mut self.scene.params;
                p.max_iterations = if action == Action::IterationsUp {
                    (p.max_iterations * 2).clamp(1, 100_000)
                } else {
                    (p.max_iterations / 2).max(1)
                };
            }
            Action::ToggleMode => {
                self.solver_changed();
                let p = &mut self.scene.params;
                p.mode = match p.mode {
                    GradientMode::Default => GradientMode::Classic,
                    GradientMode::Classic => GradientMode::Default,
                };
            }
            Action::ToggleLimitMode => {
                self.solver_changed();
                let p = &mut self.scene.params;
                p.limits = match p.limits {
                    LimitMode::Hard => LimitMode::Soft,
                    LimitMode::Soft => LimitMode::Hard,
                };
            }
            Action::ToggleCompare => {
                self.stop_recording_because("the comparison mode changed");
                if self.compare.is_empty() {
                    self.start_compare();
                    self.say("comparison: every solver follows the target (X to leave)");
                } else {
                    self.compare.clear();
                    self.say("comparison off");
                }
            }
            Action::NextSolver if !self.compare.is_empty() => {
                self.say("the comparison runs every solver (X to leave it)");
            }
            Action::NextSolver => {
                let all = SolverKind::ALL;
                let k = all
                    .iter()
                    .position(|k| *k == self.scene.solver_kind())
                    .unwrap_or(0);
                let next = all[(k + 1) % all.len()];
                if next != self.scene.solver_kind() {
                    self.solver_changed();
                    self.scene.set_solver(next);
                }
                self.say(format!("solver: {}", next.name()));
            }
            Action::Pause => self.paused = !self.paused,
            Action::Screenshot => match self.screenshot() {
                Ok(p) => {
                    self.say(format!("screenshot saved to {}", p.display()));
                    self.saved.push(p);
                }
                Err(e) => self.say(format!("screenshot failed: {e}")),
            },
            Action::ToggleHud => {
                let s = &mut self.renderer.style;
                s.hud = !s.hud;
                s.plot = s.hud;
            }
            Action::ToggleHelp => self.help = !self.help,
            Action::Record => {
                if self.recording.is_some() {
                    match self.finish_recording() {
                        Some(Ok(p)) => self.say(format!("recording saved to {}", p.display())),
                        Some(Err(e)) => self.say(format!("saving the recording failed: {e}")),
                        None => {}
                    }
                } else {
                    self.start_recording();
                }
            }
            Action::Quit => self.quit = true,
        }
    }

    fn next_free(&self, stem: &str, ext: &str) -> PathBuf {
        (1..)
            .map(|k| self.out_dir.join(format!("{stem}-{k:03}.{ext}")))
            .find(|p| !p.exists())
            .expect("a free name")
    }

    fn start_recording(&mut self) {
        let path = self.next_free("ikchain-recording", "toml");
        // A fresh scene from the current pose: frame 0 and an empty plot, as the replay starts.
        let kind = self.scene.solver_kind();
        let params = self.scene.params;
        let comparing = !self.compare.is_empty();
        if comparing {
            self.scene.chain = self.compare[0].chain.clone();
        }
        self.scene = Scene::new(self.scene.chain.clone(), kind, params);
        if comparing {
            self.start_compare();
        }
        self.recording = Some(Recording {
            path: path.clone(),
            start: self.scene.chain.clone(),
            limits_deg: self.limits_deg.clone(),
            kind,
            params,
            probe_deg: self.probe_deg,
            style: self.renderer.style,
            compare: comparing,
            samples: Vec::new(),
        });
        self.say(format!("recording to {}", path.display()));
    }

    /// Stops a running recording and saves it (None when none was running).
    pub fn finish_recording(&mut self) -> Option<SaveResult> {
        let r = self.recording.take()?;
        let result = save_recording(&r, self.canvas);
        if let Ok(p) = &result {
            self.saved.push(p.clone());
        }
        Some(result)
    }

    /// Called when the window closes: a running recording is saved.
    pub fn shutdown(&mut self) -> Option<SaveResult> {
        let r = self.finish_recording();
        if let Some(Ok(p)) = &r {
            eprintln!("ikchain: recording saved to {}", p.display());
        }
        r
    }

    fn screenshot(&mut self) -> SaveResult {
        let path = self.next_free("ikchain-screenshot", "png");
        let (w, h) = self.canvas;
        let mut buf = vec![0u8; (w * h * 4) as usize];
        {
            let mut pm = PixmapMut::from_bytes(&mut buf, w, h).expect("canvas size");
            self.draw_scene(&mut pm);
        }
        write_png(&path, w, h, &buf, false)?;
        Ok(path)
    }

    /// The scene layer: exactly what `ikchain render` draws for the same frame.
    pub fn draw_scene(&mut self, pixmap: &mut PixmapMut) {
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
        self.draw_live(pixmap);
    }

    fn draw_live(&mut self, pixmap: &mut PixmapMut) {
        let fit = render::Fit::new(self.canvas, (pixmap.width(), pixmap.height()));
        let shown = self.compare.first().unwrap_or(&self.scene);
        if let Some(i) = self.selected.filter(|&i| i < shown.chain.len()) {
            let p = fit.to_out(shown.chain.positions()[i]);
            ring(pixmap, p, 10.0, Rgb(0xff, 0xd0, 0x60));
        }
        let mut lines: Vec<(Rgb, String)> = Vec::new();
        let dim = Rgb(0x9a, 0xa0, 0xb0);
        lines.push((
            dim,
            format!("{:.0} fps  solve {:.0} us", self.fps, self.solve_micros),
        ));
        for (sc, t) in self.compare.iter().zip(&self.compare_micros) {
            lines.push((
                render::solver_color(sc.solver_kind()),
                format!("{:<8} {:>7.0} us", sc.solver_kind().name(), t),
            ));
        }
        let p = self.scene.params;
        lines.push((
            dim,
            format!(
                "d {} px  g {} deg  max {}",
                p.tolerance, self.probe_deg, p.max_iterations
            ),
        ));
        if let Some(r) = &self.recording {
            lines.push((
                Rgb(0xff, 0x4f, 0x4f),
                format!("REC {} frames", r.samples.len()),
            ));
        }
        if self.paused {
            lines.push((Rgb(0xff, 0xd0, 0x60), "paused (Space)".into()));
        }
        if let Some(i) = self.selected.filter(|&i| i < self.scene.chain.len()) {
            let j = self.scene.chain.joints()[i];
            let lim = match self.limits_deg[i] {
                Some((a, b)) => format!("{a:.0}..{b:.0}"),
                None => "free".into(),
            };
            lines.push((
                Rgb(0xff, 0xd0, 0x60),
                format!(
                    "joint {i}: {:.1} px  {lim}  stiff {}",
                    j.length, j.stiffness
                ),
            ));
        }
        if let Some(m) = self.message() {
            lines.push((Rgb(0xe8, 0xea, 0xf0), m.to_string()));
        }
        lines.push((dim, "H: help".into()));
        let (w, _) = render::panel_size(&lines, 6, 0, 0);
        let x = pixmap.width() as i32 - w - 4;
        render::text_panel(pixmap, x, 4, &lines, 6, 0, 0, render::panel_color());
        if self.help {
            let text = Rgb(0xe8, 0xea, 0xf0);
            let help: Vec<(Rgb, String)> = BINDINGS
                .iter()
                .map(|b| b.3)
                .filter(|s| !s.is_empty())
                .chain(std::iter::once(""))
                .chain(MOUSE_HELP.iter().copied())
                .map(|s| (text, s.to_string()))
                .collect();
            let (w, h) = render::panel_size(&help, 12, 0, 0);
            let x = (pixmap.width() as i32 - w) / 2;
            let y = ((pixmap.height() as i32 - h) / 2).max(0);
            let dark = tiny_skia::Color::from_rgba8(0x0c, 0x0d, 0x12, 0xe8);
            render::text_panel(pixmap, x, y, &help, 12, 0, 0, dark);
        }
    }
}

fn ring(pixmap: &mut PixmapMut, c: DVec2, r: f32, color: Rgb) {
    let Some(path) = tiny_skia::PathBuilder::from_circle(c.x as f32, c.y as f32, r) else {
        return;
    };
    let mut paint = tiny_skia::Paint::default();
    paint.set_color(color.color(1.0));
    paint.anti_alias = true;
    let stroke = tiny_skia::Stroke {
        width: 2.0,
        ..Default::default()
    };
    pixmap.stroke_path(
        &path,
        &paint,
        &stroke,
        tiny_skia::Transform::identity(),
        None,
    );
}

// ---------------------------------------------------------------------------------------------
// Recordings: a script with the start pose (exact radians) and one sample per frame.

#[derive(Serialize)]
struct RecFile {
    canvas: RecCanvas,
    chain: RecChain,
    solver: RecSolver,
    style: RecStyle,
    path: RecPath,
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
    limits: Option<Vec<toml::Value>>,
    stiffness: Vec<f64>,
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
}

#[derive(Serialize)]
struct RecStyle {
    hud: bool,
    plot: bool,
    reach: bool,
    limits: bool,
}

#[derive(Serialize)]
struct RecPath {
    samples: Vec<[f64; 2]>,
}

fn save_recording(r: &Recording, canvas: (u32, u32)) -> SaveResult {
    let joints = r.start.joints();
    let limits = r.limits_deg.iter().any(|l| l.is_some()).then(|| {
        r.limits_deg
            .iter()
            .map(|l| match l {
                Some((a, b)) => toml::Value::Array(vec![(*a).into(), (*b).into()]),
                None => toml::Value::String("none".into()),
            })
            .collect()
    });
    let bg = r.style.background;
    let file = RecFile {
        canvas: RecCanvas {
            width: canvas.0,
            height: canvas.1,
            background: format!("#{:02x}{:02x}{:02x}", bg.0, bg.1, bg.2),
            fps: FPS,
        },
        chain: RecChain {
            lengths: joints.iter().map(|j| j.length).collect(),
            base: [r.start.base().x, r.start.base().y],
            angles_rad: joints.iter().map(|j| j.angle).collect(),
            limits,
            stiffness: joints.iter().map(|j| j.stiffness).collect(),
        },
        solver: RecSolver {
            solver: r.kind.name().into(),
            mode: r.params.mode.name().into(),
            tolerance: r.params.tolerance,
            probe: r.probe_deg,
            max_iterations: r.params.max_iterations,
            limits: match r.params.limits {
                LimitMode::Hard => "hard".into(),
                LimitMode::Soft => "soft".into(),
            },
            compare: r.compare,
        },
        style: RecStyle {
            hud: r.style.hud,
            plot: r.style.plot,
            reach: r.style.reach,
            limits: r.style.limits,
        },
        path: RecPath {
            // A recording stopped before its first frame still replays: one sample, the
            // effector where it stood.
            samples: if r.samples.is_empty() {
                vec![[r.start.effector().x, r.start.effector().y]]
            } else {
                r.samples.iter().map(|p| [p.x, p.y]).collect()
            },
        },
    };
    let text =
        toml::to_string(&file).map_err(|e| ExportError::Encode(format!("recording: {e}")))?;
    write_text(
        &r.path,
        &format!(
            "# ikchain recording; replay with `ikchain render {} -o OUT`\n{text}",
            r.path.display()
        ),
    )?;
    Ok(r.path.clone())
}

fn write_text(path: &Path, text: &str) -> Result<(), ExportError> {
    use std::io::Write;
    let (file, mut f) = AtomicFile::create(path, false)?;
    f.write_all(text.as_bytes())
        .and_then(|_| f.sync_all())
        .map_err(|e| ExportError::Io {
            path: path.to_path_buf(),
            error: e,
        })?;
    file.commit()
}
