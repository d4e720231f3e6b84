//! What follows the mouse: the active effector among pinned and free ones (a chain's one
//! effector, always); the keys and presses that choose it, and the frame's solve toward the
//! targets.

use glam::DVec2;

use super::keys::{Input, Key, action_for};
use super::{App, GRAB_RADIUS};
use crate::model::Skeleton;

/// The keys that choose among several effectors, added to the help of a body that has them.
pub const SKELETON_HELP: &[&str] = &[
    "1-9     make effector N active (it follows the mouse)",
    "drag    an effector: move it, release to pin it there",
    "Shift+click an effector: pin it where it is",
    "Bksp    free the active effector",
];

/// The targets at the start: the first effector active, on its own tip; the others free.
pub(super) fn first_targets(sk: &Skeleton) -> (Vec<(String, Option<DVec2>)>, Option<String>) {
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
    (targets, active)
}

impl App {
    /// Whether there are effectors to choose among: with one, it always follows the mouse.
    pub(super) fn chooses(&self) -> bool {
        self.targets.len() > 1
    }

    /// The keys and mouse (see the module docs of `app`).
    pub(super) fn input(&mut self, input: &Input) {
        let choose = self.chooses();
        self.pointer = input.mouse.or(self.pointer);
        // The wheel turns an angle goal (away from the user: counter-clockwise on screen).
        if input.wheel != 0.0 && input.wheel.is_finite() && self.active_angle().is_some() {
            self.turn_angle(-input.wheel * super::goals::ANGLE_STEP_DEG);
        }
        for &key in &input.keys {
            match key {
                Key::Char(c @ '1'..='9') if choose => {
                    let n = c as usize - '1' as usize;
                    if let Some((name, _)) = self.targets.get(n) {
                        let name = name.clone();
                        self.activate(name);
                    }
                }
                // Over an obstacle, Backspace removes it (as Delete does).
                Key::Backspace if self.remove_obstacle_at_pointer() => {}
                Key::Backspace if choose => {
                    if let Some(a) = self.active.take() {
                        self.set_target(&a, None);
                    }
                }
                _ => {
                    if let Some(a) = action_for(key, input.shift) {
                        self.apply(a);
                    }
                }
            }
        }
        if input.left
            && !self.prev_left
            && let Some(m) = input.mouse
        {
            if self.grab_obstacle(m) {
                // Held: the targets stay while an obstacle is dragged.
            } else {
                match self.effector_near(m).filter(|_| choose) {
                    Some(name) if input.shift => self.pin_where_it_is(&name),
                    Some(name) => {
                        // Dragged while the button is down, pinned where it is on release.
                        if self.active.as_deref() != Some(name.as_str()) {
                            self.activate(name.clone());
                        }
                        self.dragging = Some(name);
                    }
                    None => self.selected = self.pick(m),
                }
            }
        }
        if input.left
            && self.grab.is_some()
            && let Some(m) = input.mouse
        {
            self.drag_obstacle(m);
        }
        if !input.left {
            self.grab = None;
        }
        if !input.left
            && let Some(name) = self.dragging.take()
        {
            self.pin_where_it_is(&name);
        }
        self.prev_left = input.left;
        if input.right {
            self.move_base(input.mouse);
        } else if let (Some(m), Some(a)) = (input.mouse, self.active.clone())
            && !self.watch.frozen()
            && self.grab.is_none()
        {
            self.set_target(&a, Some(m));
        }
    }

    /// The right button's drag: the base to the pointer, in every scene of the comparison too.
    fn move_base(&mut self, mouse: Option<DVec2>) {
        let Some(m) = mouse.filter(|&m| m != self.scene.body().base()) else {
            return;
        };
        let before = self.bodies_if_world();
        self.stop_recording_because("the base moved");
        for s in self.every_scene_mut() {
            let _ = s.body_mut().set_base(m);
        }
        self.undo_if_not_free(before);
    }

    /// One solve of every scene toward the targets (timed on the shell's clock), kept by a
    /// running recording.
    pub(super) fn solve_frame(&mut self) {
        let start = self.clock.now();
        let targets = self.target_list();
        let angles = self.angle_list();
        // Drawn so it stands out among several; one effector (a chain's) has none to stand
        // out from.
        let active = self
            .active
            .as_ref()
            .filter(|_| self.chooses())
            .and_then(|a| self.scene.body().effector_index(a));
        let mut ok = true;
        if self.compare.is_empty() {
            self.scene.set_active(active);
            ok = self.scene.step_goals(&targets, &angles).is_ok();
        } else {
            let clock = self.clock;
            for (s, t) in self.compare.iter_mut().zip(&mut self.compare_micros) {
                let t0 = clock.now();
                s.set_active(active);
                ok &= s.step_goals(&targets, &angles).is_ok();
                t.push((clock.now() - t0) * 1e6);
            }
        }
        if ok && let Some(r) = &mut self.recording {
            r.frames.push(targets);
            r.angles.push(angles);
            r.active.push(active);
        }
        let micros = (self.clock.now() - start) * 1e6;
        self.solve_micros.push(micros);
    }

    /// The targets in the body's effector order.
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

    pub(super) fn target_of(&self, name: &str) -> Option<DVec2> {
        self.targets
            .iter()
            .find(|(n, _)| n == name)
            .and_then(|(_, t)| *t)
    }

    /// Makes `name` active; the one left behind keeps (is pinned at) its target.
    fn activate(&mut self, name: String) {
        if self.target_of(&name).is_none() {
            // A free effector starts where it is.
            let tip = self.tip_of(&name);
            self.set_target(&name, tip);
        }
        self.active = Some(name);
    }

    /// Effector `name`'s tip in the pose shown.
    fn tip_of(&self, name: &str) -> Option<DVec2> {
        let sk = self.shown().body();
        sk.effector_index(name).map(|e| sk.effector_positions()[e])
    }

    /// Pins `name` where its tip is now (a Shift+press, the end of a drag); if it was the
    /// active one, none follows the mouse any more.
    fn pin_where_it_is(&mut self, name: &str) {
        if let Some(tip) = self.tip_of(name) {
            self.set_target(name, Some(tip));
        }
        if self.active.as_deref() == Some(name) {
            self.active = None;
        }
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
}
