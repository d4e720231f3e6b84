//! The step mode: `N` freezes the live solve and shows the last solve iteration by iteration
//! (`Shift+N` back one, `N` past the last or `Esc` leaves), with the earlier poses as ghosts
//! and the solver's own picture of each iteration; `E` adds the error landscape of the
//! selected joint and its parent (or the first two), in step mode and live.

use super::{Action, App};
use crate::landscape::{Landscape, pair_for};
use crate::render::{ExplainView, LANDSCAPE_SAMPLES};
use crate::scene::Explained;

/// A pose to draw the body in: its angles and its sliding bones' lengths (empty: as they are).
type Posed<'a> = (&'a [f64], &'a [f64]);

/// One solve being stepped through.
pub(super) struct Stepping {
    pub(super) ex: Explained,
    /// Iterations applied in the pose shown (0: the pose before the solve).
    pub(super) shown: usize,
}

/// What the window draws of a solve: the explanation and its landscape (cached; redone when
/// the solve, the selection or the toggle changes).
#[derive(Default)]
pub(super) struct Watch {
    pub(super) stepping: Option<Stepping>,
    pub(super) landscape_on: bool,
    /// The live solve's explanation, when the landscape is on outside step mode.
    pub(super) live: Option<Explained>,
    pub(super) landscape: Option<Landscape>,
    /// What `landscape` was computed for: the frame and the pair of joints.
    pub(super) landscape_key: Option<(u64, (usize, usize))>,
}

impl Watch {
    /// The step mode's keys, shared by the chain and the skeleton app (`comparing`: the
    /// comparison mode is on; `explain`: the last solve that took iterations). Whether the
    /// key was one of them (if not, the app goes on with it, step mode left first), and what
    /// to say.
    pub(super) fn key(
        &mut self,
        action: Action,
        comparing: bool,
        explain: impl FnOnce() -> Option<Explained>,
    ) -> (bool, Option<String>) {
        match action {
            Action::StepNext | Action::StepBack => {
                let back = action == Action::StepBack;
                match &mut self.stepping {
                    Some(s) if back => s.shown = s.shown.saturating_sub(1),
                    Some(s) => {
                        s.shown += 1;
                        if s.shown > s.ex.iterations.len() {
                            return (true, Some(self.leave()));
                        }
                    }
                    None if comparing => {
                        let why = "step mode shows one solver's solve (X to leave the comparison)";
                        return (true, Some(why.into()));
                    }
                    None => return (true, Some(self.enter(explain(), back))),
                }
                (true, None)
            }
            Action::ToggleLandscape => {
                self.landscape_on = !self.landscape_on;
                self.landscape_key = None;
                if !self.landscape_on {
                    self.landscape = None;
                    self.live = None;
                }
                (true, None)
            }
            Action::Quit if self.stepping.is_some() => (true, Some(self.leave())),
            // These work on the frozen picture.
            Action::SelectNext
            | Action::SelectPrev
            | Action::ToggleHelp
            | Action::ToggleHud
            | Action::Screenshot => (false, None),
            _ => {
                // Anything else leaves step mode first, then does what it does.
                if self.stepping.is_some() {
                    self.leave();
                }
                (false, None)
            }
        }
    }

    /// Into step mode at the first iteration (`at_end`: the last); what to say.
    fn enter(&mut self, ex: Option<Explained>, at_end: bool) -> String {
        match ex {
            None => "no solve to step through yet".into(),
            Some(ex) if ex.iterations.is_empty() => {
                "the last solve took no iterations (the effector was there)".into()
            }
            Some(ex) => {
                let shown = if at_end { ex.iterations.len() } else { 1 };
                self.stepping = Some(Stepping { ex, shown });
                self.landscape_key = None;
                "step mode: N next, Shift+N back, Esc leaves".into()
            }
        }
    }

    fn leave(&mut self) -> String {
        self.stepping = None;
        self.landscape_key = None;
        "step mode off".into()
    }

    /// Whether the live solve is frozen.
    pub(super) fn frozen(&self) -> bool {
        self.stepping.is_some()
    }

    /// `(shown, iterations)` in step mode.
    pub(super) fn position(&self) -> Option<(usize, usize)> {
        self.stepping
            .as_ref()
            .map(|s| (s.shown, s.ex.iterations.len()))
    }

    /// What to draw, if step mode or the landscape is on: the view of the solve (the ghosts and
    /// the solver's picture in step mode only; `selected` the joint whose probe poses are
    /// drawn) and the pose to draw the body in.
    pub(super) fn view(&self, selected: Option<usize>) -> Option<(ExplainView<'_>, Posed<'_>)> {
        let landscape = self.landscape.as_ref().filter(|_| self.landscape_on);
        let (ex, shown, watching) = match (&self.stepping, &self.live) {
            (Some(s), _) => (&s.ex, s.shown, true),
            (None, Some(ex)) if landscape.is_some() => (ex, ex.iterations.len(), false),
            _ => return None,
        };
        let view = ExplainView {
            start: &ex.start,
            iterations: &ex.iterations,
            shown,
            kind: ex.kind,
            selected,
            ghosts: watching,
            explain: watching,
            landscape,
        };
        Some((view, (ex.pose(shown), ex.lengths(shown))))
    }

    /// Keeps the landscape (and, outside step mode, the live explanation) for `key` (the
    /// frame and the pair of joints), computing them only when it changed.
    pub(super) fn refresh(
        &mut self,
        key: Option<(u64, (usize, usize))>,
        explain: impl FnOnce() -> Option<Explained>,
        landscape: impl FnOnce((usize, usize)) -> Option<Landscape>,
    ) {
        if !self.landscape_on {
            return;
        }
        let Some(key) = key else {
            self.landscape = None;
            return;
        };
        if self.landscape_key == Some(key) && self.landscape.is_some() {
            return;
        }
        if self.stepping.is_none() {
            self.live = explain();
        }
        self.landscape = landscape(key.1);
        self.landscape_key = Some(key);
    }
}

impl App {
    /// The step mode's keys: true if `action` was one of them.
    pub(super) fn step_keys(&mut self, action: Action) -> bool {
        let scene = &self.scene;
        let (done, said) = self
            .watch
            .key(action, !self.compare.is_empty(), || scene.explain_last());
        if let Some(m) = said {
            self.say(m);
        }
        done
    }

    /// Whether the live solve is frozen.
    pub fn stepping(&self) -> Option<(usize, usize)> {
        self.watch.position()
    }

    /// Whether the landscape panel is on.
    pub fn landscape_shown(&self) -> bool {
        self.watch.landscape_on
    }

    /// The landscape being shown (after a draw), for tests.
    pub fn landscape(&self) -> Option<&Landscape> {
        self.watch.landscape.as_ref()
    }

    /// The pair of joints the landscape shows.
    fn landscape_pair(&self) -> Option<(usize, usize)> {
        let body = self.scene.body();
        pair_for(body.parents(), self.selected.filter(|&s| s < body.len()))
    }

    /// Draws the scene in step mode or with the landscape; false if neither is on.
    pub(super) fn draw_watched(&mut self, pixmap: &mut tiny_skia::PixmapMut) -> bool {
        if !self.compare.is_empty() {
            return false;
        }
        // The frames stepped, not the last frame's index: that is 0 both before the first step
        // and after it.
        let frame = self.scene.frames_stepped();
        let key = self.landscape_pair().map(|p| (frame, p));
        let scene = &self.scene;
        self.watch.refresh(
            key,
            || scene.explain_last(),
            |pair| scene.landscape(pair, LANDSCAPE_SAMPLES).ok(),
        );
        let Some((view, (pose, lengths))) = self.watch.view(self.selected) else {
            return false;
        };
        let posed = self.scene.posed(pose, lengths);
        self.renderer
            .render_explained(&posed, &view, self.canvas, pixmap);
        true
    }
}
