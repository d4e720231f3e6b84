//! What each action does to a skeleton's app: bones added at the selected bone's tip or a leaf
//! removed (the skeleton rebuilt, the pose and targets kept by name), the chain's live edits
//! on the selected bone, and the toggles.

use super::{Action, App};
use crate::model::{BoneSpec, Skeleton};
use crate::scene::Scene;
use crate::solve::SolverKind;

impl App {
    /// The skeleton rebuilt from edited specs (bones added or removed), keeping the pose.
    /// `handover` `(from, to)`: when the effector `from` is gone and `to` is one (a bone added
    /// at `from`'s tip, or the leaf `from` removed from `to`), `to` takes its target and, if
    /// `from` was the active effector, follows the pointer in its place.
    fn rebuild(&mut self, specs: Vec<BoneSpec>, handover: Option<(String, String)>) {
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
                let handover =
                    handover.filter(|(from, to)| !names.contains(from) && names.contains(to));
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
                self.scene = Scene::new(new, kind, params);
                if !self.compare.is_empty() {
                    self.start_compare();
                }
            }
            Err(e) => self.say(e.to_string()),
        }
    }

    /// The parameters into every scene of the comparison (each keeps its solver; a chain's,
    /// just rebuilt with them by [`App::edited`], already has them).
    pub(super) fn spread_params(&mut self) {
        let p = self.scene.params();
        for s in &mut self.compare {
            let _ = s.set_params(p);
        }
    }

    /// Applies one action to a skeleton (the chain's keys, on the selected bone).
    pub(super) fn apply_to_skeleton(&mut self, action: Action) {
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
                    self.rebuild(specs, Some((parent, name)));
                }
            }
            Action::RemoveSegment => {
                let sk = self.scene.body();
                match sel {
                    Some(c) if sk.subtree_ends()[c] == c + 1 && n > 1 => {
                        let name = sk.names()[c].clone();
                        let parent = sk.parents()[c].map(|p| sk.names()[p].clone());
                        let specs: Vec<BoneSpec> = sk
                            .to_specs()
                            .into_iter()
                            .filter(|b| b.name != name)
                            .collect();
                        self.selected = None;
                        self.rebuild(specs, parent.map(|p| (name, p)));
                    }
                    Some(_) => self.say("select a leaf bone to remove it"),
                    None => self.say("select a bone (Tab, or click its joint) first"),
                }
            }
            _ if self.edit_joints(action) => {}
            // The solver's parameters, in every scene of the comparison.
            Action::ToleranceUp
            | Action::ToleranceDown
            | Action::ProbeUp
            | Action::ProbeDown
            | Action::IterationsUp
            | Action::IterationsDown
            | Action::ToggleMode
            | Action::ToggleLimitMode => {
                self.edit_params(action);
                self.spread_params();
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
            Action::Pause
            | Action::ToggleHud
            | Action::ToggleHelp
            | Action::Screenshot
            | Action::Record
            | Action::Quit => {
                self.toggle(action);
            }
            _ => {}
        }
    }
}
