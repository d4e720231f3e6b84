//! Goals beyond a point: the active effector's angle goal (`A` sets or clears it, `Q`/`W` and
//! the mouse wheel turn it), kept by effector name as the targets are, solved in every scene
//! and kept by a recording; and its pole (`B` at the pointer, `Shift+B` off), which belongs to
//! the body.

use super::App;
use crate::model::wrap_degrees;

/// Degrees one press of `Q`/`W` or one notch of the wheel turns an angle goal.
pub const ANGLE_STEP_DEG: f64 = 5.0;

impl App {
    /// The angle goals per effector in [`crate::Skeleton::effectors`] order, degrees (`None`:
    /// none); empty when no effector has one.
    pub(super) fn angle_list(&self) -> Vec<Option<f64>> {
        if self.angles.is_empty() {
            return Vec::new();
        }
        let sk = self.scene.body();
        let mut v = vec![None; sk.effectors().len()];
        for (name, a) in &self.angles {
            if let Some(e) = sk.effector_index(name) {
                v[e] = Some(*a);
            }
        }
        v
    }

    /// The angle goals by effector name, degrees.
    pub fn angle_goals(&self) -> &[(String, f64)] {
        &self.angles
    }

    /// The active effector's angle goal, degrees.
    pub fn active_angle(&self) -> Option<f64> {
        let a = self.active.as_ref()?;
        self.angles.iter().find(|(n, _)| n == a).map(|(_, d)| *d)
    }

    /// Sets (`Some`) or clears the active effector's angle goal, degrees; a non-finite angle
    /// is refused (and said).
    pub fn set_active_angle(&mut self, degrees: Option<f64>) {
        let Some(a) = self.active.clone() else {
            self.say("no active effector to give an angle goal");
            return;
        };
        if let Some(d) = degrees.filter(|d| !d.is_finite()) {
            self.say(format!(
                "an angle goal must be a finite number of degrees (got {d})"
            ));
            return;
        }
        self.angles.retain(|(n, _)| *n != a);
        if let Some(d) = degrees {
            self.angles.push((a, wrap_degrees(d)));
        }
    }

    /// `A`: the active effector's angle goal on (its bone's direction now, so nothing jumps)
    /// or off.
    pub(super) fn toggle_angle(&mut self) {
        if self.active_angle().is_some() {
            self.set_active_angle(None);
            self.say("angle goal off");
            return;
        }
        let sk = self.shown().body();
        let here = self
            .active
            .as_ref()
            .and_then(|a| sk.effector_index(a))
            .map(|e| sk.absolute_angle(sk.effectors()[e].bone).to_degrees());
        if let Some(d) = here {
            self.set_active_angle(Some(d.round()));
            self.say("angle goal on: Q / W or the wheel turn it");
        }
    }

    /// `Q`/`W`, the wheel: the active effector's angle goal turned by `degrees` (clockwise on
    /// screen for positive); without one, says how to set it.
    pub(super) fn turn_angle(&mut self, degrees: f64) {
        match self.active_angle() {
            Some(d) => self.set_active_angle(Some(d + degrees)),
            None => self.say("no angle goal: A sets one on the active effector"),
        }
    }

    /// The active effector's pole, pixels.
    pub fn active_pole(&self) -> Option<glam::DVec2> {
        let sk = self.scene.body();
        let e = sk.effector_index(self.active.as_ref()?)?;
        sk.effectors()[e].pole
    }

    /// Sets (`Some`) or clears the active effector's pole in every scene; a bad point is
    /// refused (and said). A running recording stops (its replay would differ).
    pub fn set_active_pole(&mut self, pole: Option<glam::DVec2>) {
        let Some(e) = self
            .active
            .as_ref()
            .and_then(|a| self.scene.body().effector_index(a))
        else {
            self.say("no active effector to give a pole");
            return;
        };
        if let Some(p) = pole
            && let Err(err) = crate::model::check_point("the pole", p)
        {
            self.say(err.to_string());
            return;
        }
        self.stop_recording_because("the pole changed");
        for s in self.every_scene_mut() {
            let _ = s.body_mut().set_pole(e, pole);
        }
    }

    /// `B`: the pole at the pointer (the last one inside the canvas).
    pub(super) fn pole_at_pointer(&mut self) {
        match self.pointer {
            Some(m) => {
                self.set_active_pole(Some(m));
                self.say("pole set: the path bends toward it (Shift+B: off)");
            }
            None => self.say("move the pointer into the window to place the pole"),
        }
    }
}
