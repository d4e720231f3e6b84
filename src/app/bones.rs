//! The bones added and removed live (`+`, `-`): the body rebuilt by the model (a chain at its
//! end, any other body at the selected bone), the pose and the targets kept by name, in every
//! scene of the comparison.

use super::{Action, App, MAX_LIVE_SEGMENTS};
use crate::model::Skeleton;
use crate::scene::Scene;

impl App {
    /// `+` and `-`. False if `action` is neither.
    pub(super) fn edit_bones(&mut self, action: Action) -> bool {
        let add = match action {
            Action::AddSegment => true,
            Action::RemoveSegment => false,
            _ => return false,
        };
        // The pose shown is the one edited (in the comparison: the first solver's).
        let body = self.shown().body();
        let n = body.len();
        let sel = self.selected.filter(|&c| c < n);
        let list = self.effectors.as_deref();
        let edited = if add {
            if n >= MAX_LIVE_SEGMENTS {
                self.say(format!("at most {MAX_LIVE_SEGMENTS} bones live"));
                return true;
            }
            body.with_bone_added(sel, list).map(|(b, h)| (b, h, None))
        } else {
            body.with_bone_removed(sel, list)
                .map(|(b, h, gone)| (b, h, Some(gone)))
        };
        match edited {
            Ok((new, handover, gone)) => {
                if gone.is_some() && self.selected == gone {
                    self.selected = None;
                }
                self.rebuild(new, handover);
            }
            Err(e) => self.say(e.to_string()),
        }
        true
    }

    /// The body replaced by `new` (bones added or removed), the pose kept. `handover` `(from,
    /// to)`: when the effector `from` is gone and `to` is one (a bone added at `from`'s tip,
    /// or the leaf `from` removed from `to`), `to` takes its target and, if `from` was the
    /// active effector, follows the pointer in its place. A scene whose effectors keep their
    /// number keeps its history.
    fn rebuild(&mut self, new: Skeleton, handover: Option<(String, String)>) {
        self.stop_recording_because("the bones changed");
        let names = new.effector_names();
        let handover = handover.filter(|(from, to)| !names.contains(from) && names.contains(to));
        // Targets by name: kept for effectors that stay, free for new ones.
        self.targets = names
            .iter()
            .map(|n| match &handover {
                Some((from, to)) if to == n => (n.clone(), self.target_of(from)),
                _ => (n.clone(), self.target_of(n)),
            })
            .collect();
        if let Some((from, to)) = &handover
            && self.active.as_ref() == Some(from)
        {
            self.active = Some(to.clone());
        }
        if self.active.as_ref().is_some_and(|a| !names.contains(a)) {
            self.active = None;
        }
        if new.effectors().len() == self.scene.body().effectors().len() {
            *self.scene.body_mut() = new;
        } else {
            self.scene = Scene::new(new, self.scene.solver_kind(), self.scene.params());
        }
        if !self.compare.is_empty() {
            self.start_compare();
        }
    }

    /// The parameters into every scene of the comparison (each keeps its solver).
    pub(super) fn spread_params(&mut self) {
        let p = self.scene.params();
        for s in &mut self.compare {
            let _ = s.set_params(p);
        }
    }
}
