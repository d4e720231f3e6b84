//! The step mode: `N` freezes the live solve and shows the last solve iteration by iteration
//! (`Shift+N` back one, `N` past the last or `Esc` leaves), with the earlier poses as ghosts
//! and the solver's own picture of each iteration; `E` adds the error landscape of the
//! selected joint and its parent (or the first two), in step mode and live.

use super::{Action, App};
use crate::landscape::{Landscape, pair_for};
use crate::render::ExplainView;
use crate::scene::Explained;

/// Samples per side of the window's landscape panel.
const LANDSCAPE_SAMPLES: usize = 128;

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

impl App {
    /// The step mode's keys: true if `action` was one of them (or was swallowed by it).
    pub(super) fn step_keys(&mut self, action: Action) -> bool {
        match action {
            Action::StepNext => {
                match &mut self.watch.stepping {
                    Some(s) => {
                        s.shown += 1;
                        if s.shown > s.ex.iterations.len() {
                            self.leave_stepping();
                        }
                    }
                    None => self.enter_stepping(),
                }
                true
            }
            Action::StepBack => {
                match &mut self.watch.stepping {
                    Some(s) => s.shown = s.shown.saturating_sub(1),
                    None => {
                        // Shift+N outside step mode: into it at the last iteration.
                        self.enter_stepping();
                        if let Some(s) = &mut self.watch.stepping {
                            s.shown = s.ex.iterations.len();
                        }
                    }
                }
                true
            }
            Action::ToggleLandscape => {
                self.watch.landscape_on = !self.watch.landscape_on;
                self.watch.landscape_key = None;
                if !self.watch.landscape_on {
                    self.watch.landscape = None;
                    self.watch.live = None;
                }
                true
            }
            Action::Quit if self.watch.stepping.is_some() => {
                self.leave_stepping();
                true
            }
            // These work on the frozen picture.
            Action::SelectNext
            | Action::SelectPrev
            | Action::ToggleHelp
            | Action::ToggleHud
            | Action::Screenshot => false,
            _ => {
                // Anything else leaves step mode first, then does what it does.
                if self.watch.stepping.is_some() {
                    self.leave_stepping();
                }
                false
            }
        }
    }

    fn enter_stepping(&mut self) {
        if !self.compare.is_empty() {
            return self.say("step mode shows one solver's solve (X to leave the comparison)");
        }
        match self.scene.explain_last() {
            None => self.say("no solve to step through yet"),
            Some(ex) if ex.iterations.is_empty() => {
                self.say("the last solve took no iterations (the effector was there)")
            }
            Some(ex) => {
                self.watch.stepping = Some(Stepping { ex, shown: 1 });
                self.watch.landscape_key = None;
                self.say("step mode: N next, Shift+N back, Esc leaves");
            }
        }
    }

    fn leave_stepping(&mut self) {
        self.watch.stepping = None;
        self.watch.landscape_key = None;
        self.say("step mode off");
    }

    /// Whether the live solve is frozen.
    pub fn stepping(&self) -> Option<(usize, usize)> {
        self.watch
            .stepping
            .as_ref()
            .map(|s| (s.shown, s.ex.iterations.len()))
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
        let n = self.scene.chain().len();
        let parents: Vec<Option<usize>> = (0..n).map(|i| i.checked_sub(1)).collect();
        pair_for(&parents, self.selected.filter(|&s| s < n))
    }

    /// After a frame's solve: the live explanation and landscape, if the panel is on.
    pub(super) fn refresh_watch(&mut self) {
        if !self.watch.landscape_on || !self.compare.is_empty() {
            return;
        }
        let Some(pair) = self.landscape_pair() else {
            self.watch.landscape = None;
            return;
        };
        let key = (self.scene.frame(), pair);
        if self.watch.landscape_key == Some(key) && self.watch.landscape.is_some() {
            return;
        }
        if self.watch.stepping.is_none() {
            self.watch.live = self.scene.explain_last();
        }
        self.watch.landscape = self.scene.landscape(pair, LANDSCAPE_SAMPLES).ok();
        self.watch.landscape_key = Some(key);
    }

    /// Draws the scene in step mode or with the landscape; false if neither is on.
    pub(super) fn draw_watched(&mut self, pixmap: &mut tiny_skia::PixmapMut) -> bool {
        if !self.compare.is_empty() {
            return false;
        }
        self.refresh_watch();
        let landscape = self
            .watch
            .landscape
            .as_ref()
            .filter(|_| self.watch.landscape_on);
        let (ex, shown, watching) = match (&self.watch.stepping, &self.watch.live) {
            (Some(s), _) => (&s.ex, s.shown, true),
            (None, Some(ex)) if landscape.is_some() => (ex, ex.iterations.len(), false),
            _ => return false,
        };
        let view = ExplainView {
            start: &ex.start,
            iterations: &ex.iterations,
            shown,
            kind: ex.kind,
            selected: self.selected,
            ghosts: watching,
            explain: watching,
            landscape,
        };
        let posed = self.scene.posed(ex.pose(shown));
        self.renderer
            .render_explained(&posed, &view, self.canvas, pixmap);
        true
    }
}
