//! What each action does to the app, in groups: edits of the joints (lengths, limits,
//! stiffness, the pose, the selection; the bones added and removed in `bones.rs`), edits of
//! the solver's parameters, and toggles of the app itself (pause, HUD, help, comparison,
//! screenshot, recording, quit). Every step an edit takes is a named constant.

use super::{Action, App};
use crate::model::{Joint, Limits, Slide};
use crate::solve::{GradientMode, LimitMode, SolverKind};

/// `]`, `[`, Up, Down: a length times or divided by this.
const GROW: f64 = 1.1;
/// Lengths stay within these, pixels.
const MIN_LENGTH: f64 = 0.5;
const MAX_LENGTH: f64 = 1e5;
/// `D`: a new slide range from this much of the segment's length to this much.
const SLIDE_RANGE: (f64, f64) = (0.5, 1.5);
/// `L`: new limits this far each side of the joint's angle, degrees.
const NEW_LIMIT_HALF_DEG: f64 = 45.0;
/// `.`, `,`, Left, Right: limits widened, narrowed or shifted by this, degrees.
const LIMIT_STEP_DEG: f64 = 5.0;
/// `K` on a free joint gives this stiffness; `J` at or below it frees the joint.
const FIRST_STIFFNESS: f64 = 0.5;
/// `K` doubles the stiffness up to this.
pub(super) const MAX_STIFFNESS: f64 = 1024.0;
/// `T`: the tolerance doubles or halves within this range, pixels.
pub(super) const TOLERANCE_RANGE: (f64, f64) = (1e-4, 100.0);
/// `G`: the probe doubles or halves within this range, degrees.
pub(super) const PROBE_RANGE_DEG: (f64, f64) = (1e-3, 45.0);
/// `I`: the iteration limit doubles up to this.
pub(super) const MAX_LIVE_ITERATIONS: usize = 100_000;

/// What `action` does to one joint (a chain's, or a skeleton's bone): its length, its limits
/// in degrees, its stiffness. False if the action edits no single joint.
pub(super) fn edit_joint_by(action: Action, j: &mut Joint, lim: &mut Option<(f64, f64)>) -> bool {
    match action {
        Action::Longer | Action::Shorter => {
            let f = if action == Action::Longer {
                GROW
            } else {
                1.0 / GROW
            };
            j.length = (j.length * f).clamp(MIN_LENGTH, MAX_LENGTH);
            // A sliding segment's start length stays within its range.
            if let Some(s) = j.slide {
                j.length = s.clamp(j.length);
            }
        }
        Action::ToggleSlide => {
            j.slide = match j.slide {
                Some(_) => None,
                None => Some(Slide {
                    min: SLIDE_RANGE.0 * j.length,
                    max: SLIDE_RANGE.1 * j.length,
                }),
            }
        }
        Action::ToggleLimits => {
            *lim = match lim {
                Some(_) => None,
                None => {
                    let a = j.angle.to_degrees().clamp(-180.0, 180.0).round();
                    Some((a - NEW_LIMIT_HALF_DEG, a + NEW_LIMIT_HALF_DEG))
                }
            }
        }
        Action::WidenLimits | Action::NarrowLimits => {
            let d = if action == Action::WidenLimits {
                LIMIT_STEP_DEG
            } else {
                -LIMIT_STEP_DEG
            };
            if let Some((a, b)) = lim {
                let (na, nb) = (*a - d, *b + d);
                if nb - na >= 0.0 && nb - na <= 360.0 {
                    *lim = Some((na, nb));
                }
            }
        }
        Action::ShiftLimitsLeft | Action::ShiftLimitsRight => {
            let d = if action == Action::ShiftLimitsRight {
                LIMIT_STEP_DEG
            } else {
                -LIMIT_STEP_DEG
            };
            if let Some((a, b)) = lim {
                *lim = Some((*a + d, *b + d));
            }
        }
        Action::Stiffer | Action::Softer => {
            j.stiffness = if action == Action::Stiffer {
                if j.stiffness == 0.0 {
                    FIRST_STIFFNESS
                } else {
                    (j.stiffness * 2.0).min(MAX_STIFFNESS)
                }
            } else if j.stiffness <= FIRST_STIFFNESS {
                0.0
            } else {
                j.stiffness / 2.0
            };
        }
        _ => return false,
    }
    true
}

impl App {
    /// Applies one action, as its key does (the step mode first: it takes the keys it uses).
    /// An edit of the bones, a joint or the pose lands in every scene of the comparison (each
    /// in its own pose), and so does a change of the parameters.
    /// Among obstacles, an edit that would put a bone into one (a longer segment, a new one,
    /// the pose reset) is undone, and the message says which bone met which obstacle.
    pub fn apply(&mut self, action: Action) {
        let before = self.bodies_if_world();
        self.apply_action(action);
        self.undo_if_not_free(before);
    }

    /// Every scene's body, when the bodies have obstacles (an edit's undo).
    pub(super) fn bodies_if_world(&self) -> Option<Vec<crate::model::Skeleton>> {
        let scenes = std::iter::once(&self.scene).chain(&self.compare);
        (self.scene.body().has_world()).then(|| scenes.map(|s| s.body().clone()).collect())
    }

    /// Puts `before` back if an edit left some scene's pose not free.
    pub(super) fn undo_if_not_free(&mut self, before: Option<Vec<crate::model::Skeleton>>) {
        let Some(before) = before else { return };
        let hit = std::iter::once(&self.scene)
            .chain(&self.compare)
            .find_map(|s| {
                let c = s.params().clearance;
                s.body()
                    .collision(c)
                    .map(|h| s.body().collision_error(&h, c))
            });
        let Some(e) = hit else { return };
        let same = before.len() == 1 + self.compare.len();
        if same {
            for (s, b) in self.every_scene_mut().zip(before) {
                if s.body() != &b {
                    *s.body_mut() = b;
                }
            }
        }
        self.say(format!("not done: {e}"));
    }

    fn apply_action(&mut self, action: Action) {
        match action {
            Action::ToggleAngle => return self.toggle_angle(),
            Action::TurnAngleLeft => return self.turn_angle(-super::goals::ANGLE_STEP_DEG),
            Action::TurnAngleRight => return self.turn_angle(super::goals::ANGLE_STEP_DEG),
            Action::SetPole => return self.pole_at_pointer(),
            Action::ClearPole => return self.set_active_pole(None),
            Action::AddObstacle => return self.add_obstacle(),
            Action::RemoveObstacle => {
                if !self.remove_obstacle_at_pointer() {
                    self.say("no obstacle under the pointer");
                }
                return;
            }
            _ => {}
        }
        if self.step_keys(action)
            || self.edit_bones(action)
            || self.edit_joints(action)
            || self.reset_pose(action)
        {
            return;
        }
        if self.edit_params(action) {
            self.spread_params();
            return;
        }
        self.toggle(action);
    }

    /// Edits joint `i` (canonical index) through `f` (its joint and its limits in degrees, as
    /// the scene shown has them): its length, limits and stiffness land in every scene, each
    /// keeping its own angle (within the new limits). An error (named as the body names its
    /// bones) is said and changes nothing.
    pub(super) fn edit_joint(
        &mut self,
        i: usize,
        f: impl FnOnce(&mut Joint, &mut Option<(f64, f64)>),
    ) {
        self.stop_recording_because("the bones changed");
        let mut edited = self.shown().body().joints()[i];
        // A stretched bone is edited from its rest length.
        edited.length = self.shown().body().rest_length(i);
        let mut lim = self.joint_limits_deg(i);
        f(&mut edited, &mut lim);
        // Checked with the joint: limits beyond -360..360 degrees or wider than a turn are
        // refused, as from a file.
        edited.limits = lim.map(|(a, b)| Limits {
            min: a.to_radians(),
            max: b.to_radians(),
        });
        let mut said = None;
        for s in self.every_scene_mut() {
            let j = Joint {
                angle: s.body().joints()[i].angle,
                ..edited
            };
            if let Err(e) = s.body_mut().set_joint(i, j) {
                said.get_or_insert(e.to_string());
            }
        }
        if let Some(m) = said {
            self.say(m);
        }
    }

    /// `R`: every joint straight, in every scene. False for any other action.
    fn reset_pose(&mut self, action: Action) -> bool {
        if action != Action::ResetPose {
            return false;
        }
        self.stop_recording_because("the pose was reset");
        for s in self.every_scene_mut() {
            let zeros = vec![0.0; s.body().len()];
            let _ = s.body_mut().set_angles(&zeros);
        }
        true
    }

    /// What both bodies' apps do to joints: every length (`{`, `}`), the selection, and the
    /// selected joint's length, limits and stiffness. False if `action` is not one of them.
    pub(super) fn edit_joints(&mut self, action: Action) -> bool {
        let n = self.scene.body().len();
        let sel = self.selected.filter(|&i| i < n);
        match action {
            Action::LongerAll | Action::ShorterAll => {
                let each = if action == Action::LongerAll {
                    Action::Longer
                } else {
                    Action::Shorter
                };
                for i in 0..n {
                    self.edit_joint(i, |j, lim| {
                        edit_joint_by(each, j, lim);
                    });
                }
            }
            Action::SelectNext => self.selected = Some(sel.map_or(0, |i| (i + 1) % n)),
            Action::SelectPrev => self.selected = Some(sel.map_or(n - 1, |i| (i + n - 1) % n)),
            Action::Longer
            | Action::Shorter
            | Action::ToggleLimits
            | Action::WidenLimits
            | Action::NarrowLimits
            | Action::ShiftLimitsLeft
            | Action::ShiftLimitsRight
            | Action::Stiffer
            | Action::Softer
            | Action::ToggleSlide => {
                if let Some(i) = sel {
                    self.edit_joint(i, |j, lim| {
                        edit_joint_by(action, j, lim);
                    });
                }
            }
            _ => return false,
        }
        true
    }

    /// The tolerance `d` set to `px` (the page's number field; `T` doubles and halves it),
    /// kept within the range `T` keeps it in; a number that is not finite is said and changes
    /// nothing.
    pub fn set_tolerance(&mut self, px: f64) {
        if !px.is_finite() {
            self.say(format!("tolerance: {px} is not a number of pixels"));
            return;
        }
        let mut p = self.scene.params();
        p.tolerance = px.clamp(TOLERANCE_RANGE.0, TOLERANCE_RANGE.1);
        self.set_params_by_value(p);
    }

    /// The solver and its parameters. False if `action` is not one of them.
    pub(super) fn edit_params(&mut self, action: Action) -> bool {
        let mut p = self.scene.params();
        match action {
            Action::ToleranceUp | Action::ToleranceDown => {
                self.solver_changed();
                let f = if action == Action::ToleranceUp {
                    2.0
                } else {
                    0.5
                };
                p.tolerance = (p.tolerance * f).clamp(TOLERANCE_RANGE.0, TOLERANCE_RANGE.1);
            }
            Action::ProbeUp | Action::ProbeDown => {
                self.solver_changed();
                let f = if action == Action::ProbeUp { 2.0 } else { 0.5 };
                let deg = (self.probe_deg() * f).clamp(PROBE_RANGE_DEG.0, PROBE_RANGE_DEG.1);
                p.probe = deg.to_radians();
            }
            Action::IterationsUp | Action::IterationsDown => {
                self.solver_changed();
                p.max_iterations = if action == Action::IterationsUp {
                    (p.max_iterations * 2).clamp(1, MAX_LIVE_ITERATIONS)
                } else {
                    (p.max_iterations / 2).max(1)
                };
            }
            Action::ToggleMode => {
                self.solver_changed();
                p.mode = match p.mode {
                    GradientMode::Default => GradientMode::Classic,
                    GradientMode::Classic => GradientMode::Default,
                };
            }
            Action::ToggleLimitMode => {
                self.solver_changed();
                p.limits = match p.limits {
                    LimitMode::Hard => LimitMode::Soft,
                    LimitMode::Soft => LimitMode::Hard,
                };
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
            _ => return false,
        }
        // The steps keep every parameter in range; were one not, it is said and nothing changes.
        if let Err(e) = self.scene.set_params(p) {
            self.say(e.to_string());
        }
        true
    }

    /// Pause, HUD, help, comparison, screenshot, recording, quit. False if `action` is not one of them.
    pub(super) fn toggle(&mut self, action: Action) -> bool {
        match action {
            Action::ToggleCompare => {
                self.stop_recording_because("the comparison mode changed");
                if self.compare.is_empty() {
                    self.start_compare();
                    self.say("comparison: every solver follows the target (X to leave)");
                } else {
                    self.end_compare();
                    self.say("comparison off");
                }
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
            Action::ToggleManipulability => {
                let s = &mut self.renderer.style;
                s.manipulability = !s.manipulability;
            }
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
            Action::Quit => self.quit = self.quits,
            _ => return false,
        }
        true
    }
}
