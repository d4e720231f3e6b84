//! A script playing in the app (the web page's examples, a dropped script): frame `k`'s target
//! (a chain's) or targets and active effector (a skeleton's) come from the script's paths at the
//! script's fps, one script frame per app frame, as `ikchain render` steps them; the mouse does
//! not move them meanwhile. At its end the script starts again from its start pose (frame 0,
//! an empty plot); a script of one frame holds its target. Pausing holds the frame; a change
//! to the number of bones stops the play.

use crate::Error;
use crate::model::Skeleton;
use crate::scene::Scene;
use crate::script::Script;

use super::App;

/// The script being played and where it is.
#[derive(Debug, Clone)]
pub(super) struct Playing {
    /// Its name as the shell knows it (the example's file name).
    name: String,
    script: Script,
    /// The next frame to solve.
    frame: u64,
    /// Frames in one pass.
    frames: u64,
    /// The body at frame 0.
    start: Skeleton,
}

impl Playing {
    pub(super) fn name(&self) -> &str {
        &self.name
    }

    pub(super) fn frame(&self) -> u64 {
        self.frame
    }

    /// The body at frame 0.
    pub(super) fn start(&self) -> &Skeleton {
        &self.start
    }

    /// Goes on from frame `k` (of one pass).
    pub(super) fn go_to(&mut self, k: u64) {
        self.frame = k % self.frames;
    }
}

impl App {
    /// Plays `script` from frame 0 on the current body, which must be the script's own (the
    /// shell builds the app from the script first); `name` is what [`App::playing`] reports.
    pub fn play(&mut self, script: Script, name: &str) -> Result<(), Error> {
        let body = self.scene.body();
        let bones = script.body.len();
        if bones != body.len() {
            return Err(Error::Input(format!(
                "{name}: the app's body has {} bones, the script's {bones}",
                body.len()
            )));
        }
        self.playing = Some(Playing {
            name: name.to_string(),
            frames: script.frame_count().max(1),
            script,
            frame: 0,
            start: body.clone(),
        });
        Ok(())
    }

    /// The script playing, by name, and the next frame it solves.
    pub fn playing(&self) -> Option<(&str, u64)> {
        self.playing.as_ref().map(|p| (p.name.as_str(), p.frame))
    }

    /// Stops the play; the targets follow the mouse again.
    pub fn stop_playing(&mut self) {
        self.playing = None;
    }

    /// Before a frame's solve: the play's targets for its frame (nothing without a play).
    pub(super) fn play_targets(&mut self) {
        let Some(p) = &self.playing else { return };
        if p.start.len() != self.scene.body().len() {
            self.playing = None;
            return;
        }
        let (fps, k) = (p.script.canvas.fps, p.frame);
        if let Some(o) = p.script.obstacles_at(k).map(<[_]>::to_vec)
            && o != self.scene.body().obstacles()
        {
            for s in self.every_scene_mut() {
                s.body_mut().set_obstacles(o.clone());
            }
        }
        let Some(p) = &self.playing else { return };
        let names = self.scene.body().effector_names();
        self.active = p.script.active_at(k).and_then(|e| names.get(e).cloned());
        let angles = p.script.angles_at(k, fps);
        self.angles = names
            .iter()
            .zip(&angles)
            .filter_map(|(n, a)| a.map(|a| (n.clone(), a)))
            .collect();
        self.targets = names.into_iter().zip(p.script.targets_at(k, fps)).collect();
    }

    /// After a frame's solve: the next frame, or frame 0 from the start pose after the last.
    pub(super) fn play_advance(&mut self) {
        let Some(p) = &mut self.playing else { return };
        p.frame += 1;
        if p.frame < p.frames {
            return;
        }
        if p.frames == 1 {
            // One target: it stays, and the body keeps solving toward it.
            p.frame = 0;
            return;
        }
        p.frame = 0;
        let start = p.start.clone();
        let (kind, params) = (self.scene.solver_kind(), self.scene.params());
        self.scene = Scene::new(start, kind, params);
        if !self.compare.is_empty() {
            self.start_compare();
        }
    }
}
