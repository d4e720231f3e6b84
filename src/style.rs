//! What a scene looks like, as plain data: colours and which pieces are drawn. Scripts and
//! recordings read and write it, the renderer reads it; nothing here draws.

/// An opaque colour, 8 bits per channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// Parses `#rrggbb` (or `rrggbb`).
    pub fn parse(s: &str) -> Option<Self> {
        let h = s.strip_prefix('#').unwrap_or(s);
        if h.len() != 6 || !h.chars().all(|c| c.is_ascii_hexdigit()) {
            return None;
        }
        let v = u32::from_str_radix(h, 16).ok()?;
        Some(Rgb((v >> 16) as u8, (v >> 8) as u8, v as u8))
    }
}

/// What to draw. Every piece can be switched off for clean exports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Style {
    /// Canvas background.
    pub background: Rgb,
    /// The text panel (solver, segments, iterations, error, frame).
    pub hud: bool,
    /// The plot of the error over the last frames.
    pub plot: bool,
    /// The faint circle of the chain's reach.
    pub reach: bool,
    /// The limit wedges and limit markers.
    pub limits: bool,
    /// Watching a solve: the earlier poses of each frame's solve as fading ghosts.
    pub ghosts: bool,
    /// The solver's own picture of the iteration shown (gradient arrows, CCD's turn, FABRIK's
    /// passes, DLS's columns), with a caption.
    pub explain: bool,
    /// The error landscape panel of the joints chosen for it.
    pub landscape: bool,
    /// Each effector's manipulability ellipse, and its panel of `s_min`, `s_max` and the
    /// condition number.
    pub manipulability: bool,
}

impl Style {
    /// Whether any of the views of a solve's iterations is on.
    pub fn watches_solves(&self) -> bool {
        self.ghosts || self.explain || self.landscape
    }
}

impl Default for Style {
    fn default() -> Self {
        Self {
            background: Rgb(0x1c, 0x1e, 0x26),
            hud: true,
            plot: true,
            reach: true,
            limits: true,
            ghosts: false,
            explain: false,
            landscape: false,
            manipulability: false,
        }
    }
}
