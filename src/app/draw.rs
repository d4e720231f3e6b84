//! What the app draws: the scene layer (exactly what `ikchain render` draws for the same frame)
//! and, over it, what only the live window shows (selection, timings, recording, messages,
//! help).

use tiny_skia::PixmapMut;

use super::App;
use super::follow::SKELETON_HELP;
use super::keys::{BINDINGS, MOUSE_HELP};
use crate::model::shown_degrees;
use crate::render;

/// The help overlay's lines: every key's, the mouse's, and those that choose among several
/// effectors when `several`.
pub fn help_lines(several: bool) -> Vec<&'static str> {
    let own = if several { SKELETON_HELP } else { &[][..] };
    BINDINGS
        .iter()
        .map(|b| b.3)
        .filter(|s| !s.is_empty())
        .chain(std::iter::once(""))
        .chain(MOUSE_HELP.iter().copied())
        .chain(own.iter().copied())
        .collect()
}

impl App {
    /// The scene layer: exactly what `ikchain render` draws for the same frame.
    pub fn draw_scene(&mut self, pixmap: &mut PixmapMut) {
        if self.draw_watched(pixmap) {
            return;
        }
        let scenes = if self.compare.is_empty() {
            std::slice::from_ref(&self.scene)
        } else {
            &self.compare[..]
        };
        self.renderer.render_scenes(scenes, self.canvas, pixmap);
    }

    /// The whole window: the scene layer, then what only the live window shows (selection,
    /// frames per second and solve time, recording, messages, help).
    pub fn draw(&mut self, pixmap: &mut PixmapMut) {
        self.draw_scene(pixmap);
        let shown = self.shown();
        let selected = self
            .selected
            .filter(|&i| i < shown.body().len() && i < self.scene.body().len())
            .map(|i| {
                let (start, _) = shown.body().bone_positions();
                let joint = shown.body().joints()[i];
                render::SelectedJoint {
                    index: i,
                    position: start[i],
                    joint,
                    limits_deg: joint
                        .limits
                        .map(|l| (shown_degrees(l.min), shown_degrees(l.max))),
                }
            });
        let quits = self.quits;
        let help = self.help.then(|| {
            let quit = BINDINGS
                .iter()
                .find(|b| b.2 == super::Action::Quit)
                .map(|b| b.3);
            help_lines(self.chooses())
                .into_iter()
                .map(|l| {
                    if !quits && Some(l) == quit {
                        super::NO_QUIT_HELP
                    } else {
                        l
                    }
                })
                .collect()
        });
        let compare_micros = self
            .compare
            .iter()
            .map(|s| s.solver_kind())
            .zip(self.compare_micros.iter().map(|t| t.shown(self.clock_us)))
            .collect();
        let message = self.message().map(str::to_owned);
        let view = render::LiveView {
            canvas: self.canvas,
            hud: self.renderer.hud_box(),
            selected,
            fps: self.fps,
            solve_micros: self.solve_micros.shown(self.clock_us),
            clock_us: self.clock_us,
            mean_frames: super::timing::RECENT,
            compare_micros,
            params: self.scene.params(),
            probe_deg: self.probe_deg(),
            recording: self.recording.as_ref().map(|r| r.frames.len()),
            paused: self.paused,
            message: message.as_deref(),
            help,
        };
        self.renderer
            .overlay(self.canvas, pixmap, |_, pm| render::draw_live(pm, &view));
    }
}

#[cfg(test)]
mod tests {
    /// Every line of the help overlay, with one effector and with several, puts its key in a column of
    /// its own (see the renderer's `help_line`).
    #[test]
    fn every_help_line_has_its_key_column() {
        for line in super::help_lines(false)
            .iter()
            .chain(&super::help_lines(true))
        {
            let l = crate::render::help_line(line);
            if !l.is_empty() {
                assert!(l.len() > 13 && l.as_bytes()[12] == b' ', "{l:?}");
            }
        }
    }
}
