//! The interactive app for skeletons, beside [`super::App`] for chains: plain data in
//! ([`Input`]), pixels out, the same renderer and keys.
//!
//! One effector is **active**: it follows the mouse. A left press within [`GRAB_RADIUS`] of
//! another effector makes that one active and pins the one left behind where its target was;
//! a press elsewhere selects a bone's joint. `1`-`9` make effector N active (in `effectors`
//! order), pinning the previous one the same way. `Backspace` frees the active effector (it just
//! follows, and no effector follows the mouse until one is chosen); `Shift`+press on an
//! effector pins it where it is now. `Tab` selects bones; the live edits of a chain work on the
//! selected bone; `+` adds a bone at the selected bone's tip, `-` removes the selected leaf.
//! `C` records: the skeleton and every effector's target per frame (pinned ones included, `[]`
//! where free), a script that `ikchain render` replays to the same pixels.

use std::path::PathBuf;

use glam::DVec2;
use tiny_skia::PixmapMut;

use super::edits::edit_joint_by;
use super::keys::{Action, BINDINGS, Input, Key, MOUSE_HELP, action_for};
use super::record::SaveResult;
use super::{FPS, PICK_RADIUS};
use crate::model::{BoneSpec, Skeleton};
use crate::model::{Joint, Limits, shown_degrees};
use crate::render::{self, Renderer, Style};
use crate::scene::Scene;
use crate::solve::{SolveParams, SolverKind};

/// A press this close (canvas pixels) to an effector grabs it.
pub const GRAB_RADIUS: f64 = 20.0;

/// How the skeleton app starts.
#[derive(Debug, Clone)]
pub struct TreeConfig {
    /// The skeleton.
    pub skeleton: Skeleton,
    /// The `effectors` list it was built with (None: every leaf), kept when bones are added.
    pub effectors: Option<Vec<String>>,
    /// The solver.
    pub kind: SolverKind,
    /// Its parameters.
    pub params: SolveParams,
    /// Canvas (window) size.
    pub canvas: (u32, u32),
    /// Where screenshots go.
    pub out_dir: PathBuf,
    /// The drawing style.
    pub style: Style,
    /// Start in the comparison mode.
    pub compare: bool,
}

/// The interactive skeleton app.
pub struct TreeApp {
    scene: Scene,
    compare: Vec<Scene>,
    effectors: Option<Vec<String>>,
    renderer: Renderer,
    canvas: (u32, u32),
    /// Each effector's target, by name (None: free).
    targets: Vec<(String, Option<DVec2>)>,
    active: Option<String>,
    selected: Option<usize>,
    paused: bool,
    help: bool,
    quit: bool,
    prev_left: bool,
    outbox: super::record::Outbox,
    message: Option<(String, u32)>,
    fps: f64,
    solve_micros: f64,
    saved: Vec<PathBuf>,
    log: Vec<String>,
    last_input: Input,
    idle: bool,
    recording: Option<TreeRecording>,
    /// The step mode and the landscape panel.
    watch: super::stepping::Watch,
    /// The shell's clock and the last input's time.
    clock: super::ShellClock,
}

/// A running recording: the skeleton at its frame 0 and every frame's targets.
struct TreeRecording {
    path: PathBuf,
    start: Skeleton,
    kind: SolverKind,
    params: SolveParams,
    style: Style,
    compare: bool,
    frames: Vec<Vec<Option<DVec2>>>,
}

impl TreeApp {
    /// A new app at frame 0: the first effector active, on its own tip; the others free.
    pub fn new(config: TreeConfig) -> Self {
        let scene = Scene::new(config.skeleton, config.kind, config.params);
        let sk = scene.body();
        let tips = sk.effector_positions();
        let names = sk.effector_names();
        let active = names.first().cloned();
        let targets = names
            .iter()
            .map(|n| {
                let t = (Some(n) == active.as_ref())
                    .then(|| sk.effector_index(n).map(|e| tips[e]))
                    .flatten();
                (n.clone(), t)
            })
            .collect();
        let mut app = Self {
            scene,
            compare: Vec::new(),
            effectors: config.effectors,
            renderer: Renderer::new(config.style),
            canvas: config.canvas,
            targets,
            active,
            selected: None,
            paused: false,
            help: false,
            quit: false,
            prev_left: false,
            outbox: super::record::Outbox::new(config.out_dir),
            message: None,
            fps: FPS,
            solve_micros: 0.0,
            saved: Vec::new(),
            log: Vec::new(),
            watch: super::stepping::Watch::default(),
            clock: super::ShellClock::default(),
            last_input: Input::default(),
            idle: false,
            recording: None,
        };
        if config.compare {
            app.start_compare();
        }
        app
    }

    /// The scene (the first solver's in the comparison mode is [`TreeApp::compare_scenes`]).
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The comparison mode's scenes (empty when off).
    pub fn compare_scenes(&self) -> &[Scene] {
        &self.compare
    }

    /// The active effector's name.
    pub fn active(&self) -> Option<&str> {
        self.active.as_deref()
    }

    /// Each effector's target by name, in `effectors` order (None: free).
    pub fn targets(&self) -> &[(String, Option<DVec2>)] {
        &self.targets
    }

    /// The selected bone (canonical index).
    pub fn selected(&self) -> Option<usize> {
        self.selected
    }

    /// Quit was asked for.
    pub fn quit_requested(&self) -> bool {
        self.quit
    }

    /// Files saved so far.
    pub fn saved(&self) -> &[PathBuf] {
        &self.saved
    }

    /// The window's frames per second, for the live panel.
    pub fn set_fps(&mut self, fps: f64) {
        self.fps = fps;
    }

    /// Messages for the shell to print.
    pub fn take_log(&mut self) -> Vec<String> {
        std::mem::take(&mut self.log)
    }

    /// Nothing changed in the last frame (the window may skip drawing).
    pub fn idle(&self) -> bool {
        self.idle
    }

    /// Called when the window closes: a running recording is saved (and said in the log).
    pub fn shutdown(&mut self) -> Option<SaveResult> {
        let r = self.finish_recording();
        if let Some(Ok(p)) = &r {
            self.log.push(format!("recording saved to {}", p.display()));
        }
        r
    }

    /// Whether a recording is running.
    pub fn recording(&self) -> bool {
        self.recording.is_some()
    }

    /// From now on screenshots and recordings are downloads for the shell (a web page).
    pub fn keep_downloads(&mut self) {
        self.outbox.keep_downloads();
    }

    /// The downloads made since the last call.
    pub fn take_downloads(&mut self) -> Vec<super::Download> {
        self.outbox.take_downloads()
    }

    fn start_recording(&mut self) {
        let path = self.outbox.next_free("ikchain-recording", "toml");
        // A fresh scene from the current pose: frame 0 and an empty plot, as the replay starts.
        let skeleton = self.shown().body().clone();
        let (kind, params) = (self.scene.solver_kind(), self.scene.params());
        let comparing = !self.compare.is_empty();
        self.scene = Scene::new(skeleton.clone(), kind, params);
        if comparing {
            self.start_compare();
        }
        self.recording = Some(TreeRecording {
            path: path.clone(),
            start: skeleton,
            kind,
            params,
            style: self.renderer.style,
            compare: comparing,
            frames: Vec::new(),
        });
        self.say(format!("recording to {}", path.display()));
    }

    /// Stops a running recording and saves it (None when none was running).
    pub fn finish_recording(&mut self) -> Option<SaveResult> {
        let r = self.recording.take()?;
        let text = crate::script::write::SkeletonRecording {
            canvas: self.canvas,
            fps: FPS,
            start: &r.start,
            kind: r.kind,
            params: r.params,
            style: r.style,
            compare: r.compare,
            frames: &r.frames,
            path: &r.path,
        }
        .to_toml()
        .map_err(|e| crate::Error::Encode(format!("recording: {e}")));
        let result = text
            .and_then(|t| self.outbox.write(&r.path, t.as_bytes()))
            .map(|()| r.path.clone());
        if let Ok(p) = &result {
            self.saved.push(p.clone());
        }
        Some(result)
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

    fn say(&mut self, m: String) {
        self.log.push(m.clone());
        self.message = Some((m, (3.0 * FPS) as u32));
    }

    fn shown(&self) -> &Scene {
        self.compare.first().unwrap_or(&self.scene)
    }

    /// The targets in the skeleton's effector order.
    fn target_list(&self) -> Vec<Option<DVec2>> {
        let sk = self.scene.body();
        let mut v = vec![None; sk.effectors().len()];
        for (name, t) in &self.targets {
            if let Some(e) = sk.effector_index(name) {
                v[e] = *t;
            }
        }
        v
    }

    fn set_target(&mut self, name: &str, t: Option<DVec2>) {
        if let Some(slot) = self.targets.iter_mut().find(|(n, _)| n == name) {
            slot.1 = t;
        }
    }

    fn target_of(&self, name: &str) -> Option<DVec2> {
        self.targets
            .iter()
            .find(|(n, _)| n == name)
            .and_then(|(_, t)| *t)
    }

    /// Makes `name` active; the one left behind keeps (is pinned at) its target.
    fn activate(&mut self, name: String) {
        if self.target_of(&name).is_none() {
            // A free effector starts where it is.
            let sk = self.shown().body();
            if let Some(e) = sk.effector_index(&name) {
                let tip = sk.effector_positions()[e];
                self.set_target(&name, Some(tip));
            }
        }
        self.active = Some(name);
    }

    /// The effector (name) within [`GRAB_RADIUS`] of `m`, nearest first.
    fn effector_near(&self, m: DVec2) -> Option<String> {
        let sk = self.shown().body();
        let tips = sk.effector_positions();
        sk.effectors()
            .iter()
            .zip(&tips)
            .map(|(e, p)| (e.name.clone(), (*p - m).length()))
            .filter(|(_, d)| *d <= GRAB_RADIUS)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(n, _)| n)
    }

    fn pick_bone(&self, m: DVec2) -> Option<usize> {
        let (start, _) = self.shown().body().bone_positions();
        start
            .iter()
            .enumerate()
            .map(|(i, p)| (i, (*p - m).length()))
            .filter(|(_, d)| *d <= PICK_RADIUS)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
    }

    /// One frame: keys, mouse, then (unless paused) one solve toward the targets.
    pub fn update(&mut self, input: &Input) {
        let was_messaging = self.message.is_some();
        for &key in &input.keys {
            match key {
                Key::Char(c @ '1'..='9') => {
                    let n = c as usize - '1' as usize;
                    if let Some((name, _)) = self.targets.get(n) {
                        let name = name.clone();
                        self.activate(name);
                    }
                }
                Key::Backspace => {
                    if let Some(a) = self.active.take() {
                        self.set_target(&a, None);
                    }
                }
                _ => {
                    if let Some(a) = action_for(key, input.shift)
                        && !self.step_key(a)
                    {
                        self.apply(a);
                    }
                }
            }
        }
        if input.left
            && !self.prev_left
            && let Some(m) = input.mouse
        {
            match self.effector_near(m) {
                Some(name) if input.shift => {
                    // Pin it where it is now.
                    let sk = self.shown().body();
                    if let Some(e) = sk.effector_index(&name) {
                        let tip = sk.effector_positions()[e];
                        self.set_target(&name, Some(tip));
                        if self.active.as_deref() == Some(name.as_str()) {
                            self.active = None;
                        }
                    }
                }
                Some(name) if self.active.as_deref() != Some(name.as_str()) => self.activate(name),
                Some(_) => {}
                None => self.selected = self.pick_bone(m),
            }
        }
        self.prev_left = input.left;
        if input.right {
            if let Some(m) = input.mouse
                && m != self.scene.body().base()
            {
                self.stop_recording_because("the base moved");
                let _ = self.scene.body_mut().set_base(m);
                for s in &mut self.compare {
                    let _ = s.body_mut().set_base(m);
                }
            }
        } else if let (Some(m), Some(a)) = (input.mouse, self.active.clone())
            && !self.watch.frozen()
        {
            self.set_target(&a, Some(m));
        }
        if !self.paused && !self.watch.frozen() {
            let targets = self.target_list();
            let start = self.clock.now();
            let mut ok = true;
            if self.compare.is_empty() {
                ok = self.scene.step_all(&targets).is_ok();
            } else {
                for s in &mut self.compare {
                    ok &= s.step_all(&targets).is_ok();
                }
            }
            if ok && let Some(r) = &mut self.recording {
                r.frames.push(targets);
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

    fn start_compare(&mut self) {
        self.compare = crate::scene::one_per_solver(&self.scene, Scene::set_solver);
    }

    /// The skeleton rebuilt from edited specs (bones added or removed), keeping the pose.
    fn rebuild(&mut self, specs: Vec<BoneSpec>) {
        self.stop_recording_because("the skeleton changed");
        let sk = self.scene.body();
        let list = self.effectors.as_ref().map(|l| {
            l.iter()
                .filter(|n| specs.iter().any(|b| &b.name == *n))
                .cloned()
                .collect::<Vec<_>>()
        });
        match Skeleton::new(sk.base(), specs, list.as_deref()) {
            Ok(new) => {
                let kind = self.scene.solver_kind();
                let params = self.scene.params();
                let names = new.effector_names();
                // Targets by name: kept for effectors that stay, free for new ones.
                self.targets = names
                    .iter()
                    .map(|n| (n.clone(), self.target_of(n)))
                    .collect();
                if self.active.as_ref().is_some_and(|a| !names.contains(a)) {
                    self.active = None;
                }
                self.scene = Scene::new(new, kind, params);
                if !self.compare.is_empty() {
                    self.start_compare();
                }
            }
            Err(e) => self.say(e.to_string()),
        }
    }

    fn edit_bone(&mut self, c: usize, f: impl FnOnce(&mut Joint, &mut Option<(f64, f64)>)) {
        self.stop_recording_because("the skeleton changed");
        let sk = self.scene.body();
        let mut j = sk.joints()[c];
        let mut lim = j
            .limits
            .map(|l| (shown_degrees(l.min), shown_degrees(l.max)));
        f(&mut j, &mut lim);
        j.limits = match lim.map(|(a, b)| Limits::from_degrees(a, b)) {
            None => None,
            Some(Ok(l)) => Some(l),
            Some(Err(e)) => return self.say(e.to_string()),
        };
        if let Err(e) = self.scene.body_mut().set_joint(c, j) {
            return self.say(e.to_string());
        }
        for s in &mut self.compare {
            let _ = s.body_mut().set_joint(c, j);
        }
    }

    /// Applies one action (the chain app's keys, on the selected bone).
    pub fn apply(&mut self, action: Action) {
        let n = self.scene.body().len();
        let sel = self.selected.filter(|&c| c < n);
        match action {
            Action::AddSegment => {
                let sk = self.scene.body();
                // At the selected bone's tip, or at the first effector's.
                let at = sel.or_else(|| sk.effectors().first().map(|e| e.bone));
                if let Some(c) = at {
                    let mut specs = sk.to_specs();
                    let parent = sk.names()[c].clone();
                    let name = (0..)
                        .map(|k| format!("{parent}_{k}"))
                        .find(|n| specs.iter().all(|b| &b.name != n))
                        .unwrap_or_default();
                    let len = sk.joints()[c].length;
                    specs.push(BoneSpec::new(&name, Some(&parent), len, 0.0));
                    self.rebuild(specs);
                }
            }
            Action::RemoveSegment => {
                let sk = self.scene.body();
                match sel {
                    Some(c) if sk.subtree_ends()[c] == c + 1 && n > 1 => {
                        let name = sk.names()[c].clone();
                        let specs: Vec<BoneSpec> = sk
                            .to_specs()
                            .into_iter()
                            .filter(|b| b.name != name)
                            .collect();
                        self.selected = None;
                        self.rebuild(specs);
                    }
                    Some(_) => self.say("select a leaf bone to remove it".into()),
                    None => self.say("select a bone (Tab, or click its joint) first".into()),
                }
            }
            Action::SelectNext => self.selected = Some(sel.map_or(0, |c| (c + 1) % n)),
            Action::SelectPrev => self.selected = Some(sel.map_or(n - 1, |c| (c + n - 1) % n)),
            Action::LongerAll | Action::ShorterAll => {
                let each = if action == Action::LongerAll {
                    Action::Longer
                } else {
                    Action::Shorter
                };
                for c in 0..n {
                    self.edit_bone(c, |j, l| {
                        edit_joint_by(each, j, l);
                    });
                }
            }
            Action::Longer
            | Action::Shorter
            | Action::ToggleLimits
            | Action::WidenLimits
            | Action::NarrowLimits
            | Action::ShiftLimitsLeft
            | Action::ShiftLimitsRight
            | Action::Stiffer
            | Action::Softer => {
                if let Some(c) = sel {
                    self.edit_bone(c, |j, l| {
                        edit_joint_by(action, j, l);
                    });
                }
            }
            Action::NextSolver => {
                self.stop_recording_because("the solver changed");
                let kinds = SolverKind::ALL;
                let i = kinds
                    .iter()
                    .position(|&k| k == self.scene.solver_kind())
                    .unwrap_or(0);
                let next = kinds[(i + 1) % kinds.len()];
                self.scene.set_solver(next);
                self.say(format!("solver: {}", next.name()));
            }
            Action::ToggleCompare => {
                self.stop_recording_because("the comparison mode changed");
                if self.compare.is_empty() {
                    self.start_compare();
                } else {
                    self.scene = self.compare[0].clone();
                    self.compare.clear();
                }
            }
            Action::Pause => self.paused = !self.paused,
            Action::ToggleHud => {
                let s = &mut self.renderer.style;
                s.hud = !s.hud;
                s.plot = s.hud;
            }
            Action::ToggleHelp => self.help = !self.help,
            Action::Screenshot => match self.screenshot() {
                Ok(p) => {
                    self.say(format!("screenshot saved to {}", p.display()));
                    self.saved.push(p);
                }
                Err(e) => self.say(format!("screenshot failed: {e}")),
            },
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
            _ => {}
        }
    }

    fn screenshot(&mut self) -> SaveResult {
        let path = self.outbox.next_free("ikchain-screenshot", "png");
        let (w, h) = self.canvas;
        let mut buf = vec![0u8; (w * h * 4) as usize];
        if let Some(mut pm) = PixmapMut::from_bytes(&mut buf, w, h) {
            self.draw_scene(&mut pm);
        }
        let png = super::record::png_bytes(w, h, &buf)?;
        self.outbox.write(&path, &png)?;
        Ok(path)
    }

    /// The shell's clock (seconds), for the solve's time; the app reads none of its own.
    pub fn set_clock(&mut self, clock: fn() -> f64) {
        self.clock.set(clock);
    }

    /// The step mode's keys (as the chain app's): true if `action` was one of them.
    fn step_key(&mut self, action: Action) -> bool {
        let scene = &self.scene;
        let (done, said) = self
            .watch
            .key(action, !self.compare.is_empty(), || scene.explain_last());
        if let Some(m) = said {
            self.say(m);
        }
        done
    }

    /// `(iteration shown, iterations)` in step mode.
    pub fn stepping(&self) -> Option<(usize, usize)> {
        self.watch.position()
    }

    /// The landscape being shown (after a draw), for tests.
    pub fn landscape(&self) -> Option<&crate::landscape::Landscape> {
        self.watch.landscape.as_ref()
    }

    /// Step mode or the landscape: the skeleton in the iteration shown, with the views.
    fn draw_watched(&mut self, pixmap: &mut PixmapMut) -> bool {
        if !self.compare.is_empty() {
            return false;
        }
        let sk = self.scene.body();
        let pair =
            crate::landscape::pair_for(sk.parents(), self.selected.filter(|&c| c < sk.len()));
        let key = pair.map(|p| (self.scene.frames_stepped(), p));
        let scene = &self.scene;
        self.watch.refresh(
            key,
            || scene.explain_last(),
            |pair| {
                scene
                    .landscape(pair, super::stepping::LANDSCAPE_SAMPLES)
                    .ok()
            },
        );
        let Some((view, pose)) = self.watch.view(self.selected) else {
            return false;
        };
        let posed = self.scene.posed(pose);
        self.renderer
            .render_skeleton_explained(&posed, &view, self.canvas, pixmap);
        true
    }

    /// The scene layer: exactly what `ikchain render` draws for the same frame.
    pub fn draw_scene(&mut self, pixmap: &mut PixmapMut) {
        if self.draw_watched(pixmap) {
            return;
        }
        if self.compare.is_empty() {
            self.renderer
                .render_skeletons(std::slice::from_ref(&self.scene), self.canvas, pixmap);
        } else {
            self.renderer
                .render_skeletons(&self.compare, self.canvas, pixmap);
        }
    }

    /// The whole window: the scene layer and the live panel.
    pub fn draw(&mut self, pixmap: &mut PixmapMut) {
        self.draw_scene(pixmap);
        let shown = self.shown();
        let sk = shown.body();
        let selected = self.selected.filter(|&c| c < sk.len()).map(|c| {
            let (start, _) = sk.bone_positions();
            let j = sk.joints()[c];
            render::SelectedJoint {
                index: c,
                position: start[c],
                joint: j,
                limits_deg: j
                    .limits
                    .map(|l| (shown_degrees(l.min), shown_degrees(l.max))),
            }
        });
        let help = self.help.then(|| {
            BINDINGS
                .iter()
                .map(|b| b.3)
                .filter(|s| !s.is_empty())
                .chain(std::iter::once(""))
                .chain(MOUSE_HELP.iter().copied())
                .chain(SKELETON_HELP.iter().copied())
                .collect()
        });
        let params = self.scene.params();
        let view = render::LiveView {
            canvas: self.canvas,
            selected,
            fps: self.fps,
            solve_micros: self.solve_micros,
            compare_micros: Vec::new(),
            params,
            probe_deg: shown_degrees(params.probe),
            recording: self.recording.as_ref().map(|r| r.frames.len()),
            paused: self.paused,
            message: self.message.as_ref().map(|(m, _)| m.as_str()),
            help,
        };
        render::draw_live(pixmap, &view);
    }
}

/// The skeleton's own keys, added to the help.
pub const SKELETON_HELP: &[&str] = &[
    "1-9     make effector N active (it follows the mouse)",
    "click   near an effector: make it active, pin the last",
    "Shift+click an effector: pin it where it is",
    "Bksp    free the active effector",
];
