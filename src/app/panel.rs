//! What the web page's panel sets by value (a number typed in where a key steps it): the probe
//! `g`, the iteration limit, and the selected joint's length, limits and stiffness; and a shell
//! that cannot quit (a page: `Esc` only leaves the step mode, and its help says so). Each goes
//! the way the key's action goes: the same ranges, the same messages, the comparison restarted
//! when a chain's edit changes it.

use super::App;
use super::edits::{MAX_LIVE_ITERATIONS, MAX_STIFFNESS, PROBE_RANGE_DEG};

/// The help overlay's line for `Esc` where the shell does not quit.
pub const NO_QUIT_HELP: &str = "Esc     leave the step mode";

impl App {
    /// Whether `Esc` outside the step mode quits (the window's) or does nothing (a page's).
    pub fn set_quits(&mut self, quits: bool) {
        self.quits = quits;
    }

    /// Whether the HUD (and its plot) is drawn.
    pub fn hud_shown(&self) -> bool {
        self.renderer.style.hud
    }

    /// Whether the manipulability ellipses are drawn (`Y`).
    pub fn manipulability_shown(&self) -> bool {
        self.renderer.style.manipulability
    }

    /// The probe `g`, degrees (within the range `G` keeps).
    pub fn set_probe_deg(&mut self, deg: f64) {
        if !deg.is_finite() {
            return self.say(format!("probe: {deg} is not a number of degrees"));
        }
        let mut p = self.scene.params();
        p.probe = deg.clamp(PROBE_RANGE_DEG.0, PROBE_RANGE_DEG.1).to_radians();
        self.set_params_by_value(p);
    }

    /// The iteration limit (1 to what `I` reaches).
    pub fn set_max_iterations(&mut self, n: usize) {
        let mut p = self.scene.params();
        p.max_iterations = n.clamp(1, MAX_LIVE_ITERATIONS);
        self.set_params_by_value(p);
    }

    /// New parameters, as a key's step would set them (the comparison follows).
    pub(super) fn set_params_by_value(&mut self, p: crate::solve::SolveParams) {
        if p == self.scene.params() {
            return;
        }
        self.solver_changed();
        if let Err(e) = self.scene.set_params(p) {
            self.say(e.to_string());
        }
        self.spread_params();
    }

    /// Selects joint `i` (a chain's segment, a skeleton's bone), or none.
    pub fn select(&mut self, i: Option<usize>) {
        self.selected = i.filter(|&i| i < self.scene.body().len());
    }

    /// Joint `i`'s length, pixels (a sliding one's start length, kept within its range); a
    /// bad one is said, as from a file.
    pub fn set_joint_length(&mut self, i: usize, px: f64) {
        self.by_value(i, |j, _| {
            j.length = match j.slide {
                Some(s) if px.is_finite() => s.clamp(px),
                _ => px,
            }
        });
    }

    /// Joint `i`'s slide range, pixels (`None`: a fixed length); a bad one is said.
    pub fn set_joint_slide(&mut self, i: usize, range: Option<(f64, f64)>) {
        self.by_value(i, |j, _| {
            j.slide = range.map(|(min, max)| crate::model::Slide { min, max });
            if let Some(s) = j.slide.filter(|s| s.min <= s.max) {
                j.length = s.clamp(j.length);
            }
        });
    }

    /// Joint `i`'s limits in degrees (`None`: unlimited); bad ones are said.
    pub fn set_joint_limits(&mut self, i: usize, limits_deg: Option<(f64, f64)>) {
        self.by_value(i, |_, lim| *lim = limits_deg);
    }

    /// Joint `i`'s stiffness (0 to what `K` reaches).
    pub fn set_joint_stiffness(&mut self, i: usize, s: f64) {
        let s = if s.is_finite() {
            s.clamp(0.0, MAX_STIFFNESS)
        } else {
            s
        };
        self.by_value(i, |j, _| j.stiffness = s);
    }

    fn by_value(
        &mut self,
        i: usize,
        f: impl FnOnce(&mut crate::model::Joint, &mut Option<(f64, f64)>),
    ) {
        if i >= self.scene.body().len() {
            return;
        }
        self.edit_joint(i, f);
    }
}
