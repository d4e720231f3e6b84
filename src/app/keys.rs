//! Key bindings: the keys the window reports, turned into the [`Action`]s the app applies
//! (input as plain data, as simple-invaders' `Controls`), and the help text of each.

use glam::DVec2;

/// A key, as the window reports it (already mapped from the windowing library).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Key {
    /// A printable key, lowercase (`'+'`, `']'`, `'l'`, ...).
    Char(char),
    /// Tab.
    Tab,
    /// Arrow up.
    Up,
    /// Arrow down.
    Down,
    /// Arrow left.
    Left,
    /// Arrow right.
    Right,
    /// Space bar.
    Space,
    /// Escape.
    Escape,
    /// F1.
    F1,
    /// Backspace.
    Backspace,
    /// Delete.
    Delete,
}

/// What happened this frame, as plain data.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Input {
    /// The mouse in canvas pixels, or None when it is outside the window.
    pub mouse: Option<DVec2>,
    /// Left button held.
    pub left: bool,
    /// Right button held.
    pub right: bool,
    /// Shift held.
    pub shift: bool,
    /// Keys pressed this frame (with key repeat), in order.
    pub keys: Vec<Key>,
    /// Mouse-wheel notches this frame (positive: away from the user), 0 for none.
    pub wheel: f64,
    /// Seconds on the shell's clock at this frame (minifb's loop, a page's
    /// `requestAnimationFrame`), for the frames-per-second figure; 0 for none. The app reads
    /// no clock itself.
    pub time: f64,
}

impl Input {
    /// The same input but for the time: what decides whether a frame is idle.
    pub fn same_as(&self, other: &Input) -> bool {
        self.mouse == other.mouse
            && self.left == other.left
            && self.right == other.right
            && self.shift == other.shift
            && self.keys == other.keys
            && self.wheel == other.wheel
    }
}

/// Everything a key can do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// Add a segment at the end.
    AddSegment,
    /// Remove the last segment.
    RemoveSegment,
    /// Every segment 10% longer.
    LongerAll,
    /// Every segment 10% shorter.
    ShorterAll,
    /// Select the next joint.
    SelectNext,
    /// Select the previous joint.
    SelectPrev,
    /// The selected segment 10% longer.
    Longer,
    /// The selected segment 10% shorter.
    Shorter,
    /// Limits of the selected joint on or off.
    ToggleLimits,
    /// Widen the selected joint's limits by 5 degrees each side.
    WidenLimits,
    /// Narrow them by 5 degrees each side.
    NarrowLimits,
    /// Shift them 5 degrees counter-clockwise.
    ShiftLimitsLeft,
    /// Shift them 5 degrees clockwise.
    ShiftLimitsRight,
    /// Double the selected joint's stiffness.
    Stiffer,
    /// Halve it.
    Softer,
    /// A slide range on the selected segment (half to one and a half its length), or off.
    ToggleSlide,
    /// Each effector's manipulability ellipse, with its numbers, on or off.
    ToggleManipulability,
    /// A circle obstacle at the pointer.
    AddObstacle,
    /// The obstacle under the pointer removed.
    RemoveObstacle,
    /// Every angle back to 0 (within limits).
    ResetPose,
    /// Double the tolerance d.
    ToleranceUp,
    /// Halve it.
    ToleranceDown,
    /// Double the probe g.
    ProbeUp,
    /// Halve it.
    ProbeDown,
    /// Double the iteration limit.
    IterationsUp,
    /// Halve it.
    IterationsDown,
    /// Classic or default mode.
    ToggleMode,
    /// Hard or soft limits.
    ToggleLimitMode,
    /// The next solver.
    NextSolver,
    /// The comparison mode on or off: every solver follows the same target.
    ToggleCompare,
    /// Pause or resume solving.
    Pause,
    /// Save a screenshot.
    Screenshot,
    /// HUD on or off.
    ToggleHud,
    /// The help overlay on or off.
    ToggleHelp,
    /// Start or stop recording.
    Record,
    /// Step mode: freeze and show the next iteration of the last solve.
    StepNext,
    /// Step mode: back one iteration.
    StepBack,
    /// The error landscape panel on or off.
    ToggleLandscape,
    /// The active effector's angle goal on or off.
    ToggleAngle,
    /// Turn the angle goal counter-clockwise on screen.
    TurnAngleLeft,
    /// Turn it clockwise.
    TurnAngleRight,
    /// The active effector's pole at the pointer.
    SetPole,
    /// The active effector's pole off.
    ClearPole,
    /// Quit (in step mode: leave it).
    Quit,
}

/// One key binding: key, Shift, action, help text, and the page's control (id, label).
pub type Binding = (
    Key,
    bool,
    Action,
    &'static str,
    Option<(&'static str, &'static str)>,
);

/// The key bindings, the one table of what the keys and the page's panel do: key, whether
/// Shift is held, action, what the help overlay says, and the id of the page's control that
/// does the same with its label (`index.html`'s element, or a button the page makes).
pub const BINDINGS: &[Binding] = &[
    (
        Key::Char('+'),
        false,
        Action::AddSegment,
        "+ / =   add a segment",
        Some(("segments", "segments")),
    ),
    (Key::Char('='), false, Action::AddSegment, "", None),
    (
        Key::Char('-'),
        false,
        Action::RemoveSegment,
        "-       remove a segment",
        None,
    ),
    (
        Key::Char(']'),
        false,
        Action::LongerAll,
        "] / [   all segments longer / shorter",
        None,
    ),
    (Key::Char('['), false, Action::ShorterAll, "", None),
    (
        Key::Tab,
        false,
        Action::SelectNext,
        "Tab     select next joint (Shift: previous); or click one",
        Some(("joint-next", "next joint")),
    ),
    (
        Key::Tab,
        true,
        Action::SelectPrev,
        "",
        Some(("joint-prev", "previous joint")),
    ),
    (
        Key::Up,
        false,
        Action::Longer,
        "Up/Down selected segment longer / shorter",
        Some(("joint-length", "length, px")),
    ),
    (Key::Down, false, Action::Shorter, "", None),
    (
        Key::Char('l'),
        false,
        Action::ToggleLimits,
        "L       selected joint: limits on / off",
        Some(("joint-limits", "limits")),
    ),
    (
        Key::Char('.'),
        false,
        Action::WidenLimits,
        ". / ,   widen / narrow its limits",
        Some(("joint-min", "min, deg")),
    ),
    (Key::Char(','), false, Action::NarrowLimits, "", None),
    (
        Key::Left,
        false,
        Action::ShiftLimitsLeft,
        "Left/Right shift its limits",
        Some(("joint-max", "max, deg")),
    ),
    (Key::Right, false, Action::ShiftLimitsRight, "", None),
    (
        Key::Char('k'),
        false,
        Action::Stiffer,
        "K / J   its stiffness up / down",
        Some(("joint-stiffness", "stiffness")),
    ),
    (Key::Char('j'), false, Action::Softer, "", None),
    (
        Key::Char('d'),
        false,
        Action::ToggleSlide,
        "D       selected segment: slide range on / off (a telescope)",
        Some(("joint-slide", "slide")),
    ),
    (
        Key::Char('y'),
        false,
        Action::ToggleManipulability,
        "Y       manipulability ellipse at each effector (sigma min, max, cond)",
        Some(("manipulability", "manipulability")),
    ),
    (
        Key::Char('o'),
        false,
        Action::AddObstacle,
        "O       obstacle at the pointer (drag it to move, its rim to resize; Delete removes)",
        Some(("obstacle", "obstacle at pointer")),
    ),
    (
        Key::Delete,
        false,
        Action::RemoveObstacle,
        "",
        Some(("obstacle-remove", "remove obstacle at pointer")),
    ),
    (
        Key::Char('r'),
        false,
        Action::ResetPose,
        "R       reset the pose",
        Some(("reset", "reset pose")),
    ),
    (
        Key::Char('t'),
        false,
        Action::ToleranceUp,
        "T       tolerance d x2 (Shift: /2)",
        Some(("tolerance", "tolerance d, px")),
    ),
    (Key::Char('t'), true, Action::ToleranceDown, "", None),
    (
        Key::Char('g'),
        false,
        Action::ProbeUp,
        "G       probe g x2 (Shift: /2)",
        Some(("probe", "probe g, deg")),
    ),
    (Key::Char('g'), true, Action::ProbeDown, "", None),
    (
        Key::Char('i'),
        false,
        Action::IterationsUp,
        "I       max iterations x2 (Shift: /2)",
        Some(("max-iterations", "max iterations")),
    ),
    (Key::Char('i'), true, Action::IterationsDown, "", None),
    (
        Key::Char('m'),
        false,
        Action::ToggleMode,
        "M       mode classic / default",
        Some(("mode", "mode")),
    ),
    (
        Key::Char('s'),
        false,
        Action::ToggleLimitMode,
        "S       limits hard / soft",
        Some(("limit-mode", "limits")),
    ),
    (
        Key::Char('v'),
        false,
        Action::NextSolver,
        "V       next solver",
        Some(("solver", "solver")),
    ),
    (
        Key::Char('x'),
        false,
        Action::ToggleCompare,
        "X       compare every solver on the same target",
        Some(("compare", "every solver at once")),
    ),
    (
        Key::Space,
        false,
        Action::Pause,
        "Space   pause",
        Some(("pause", "pause")),
    ),
    (
        Key::Char('p'),
        false,
        Action::Screenshot,
        "P       screenshot (PNG)",
        Some(("screenshot", "screenshot")),
    ),
    (
        Key::Char('u'),
        false,
        Action::ToggleHud,
        "U       HUD on / off",
        Some(("hud", "HUD")),
    ),
    (
        Key::Char('c'),
        false,
        Action::Record,
        "C       start / stop recording",
        Some(("record", "record / stop")),
    ),
    (
        Key::Char('h'),
        false,
        Action::ToggleHelp,
        "H / F1  this help",
        Some(("help", "help")),
    ),
    (Key::F1, false, Action::ToggleHelp, "", None),
    (
        Key::Char('n'),
        false,
        Action::StepNext,
        "N       step through the last solve (Shift: back)",
        Some(("step-next", "step: next")),
    ),
    (
        Key::Char('n'),
        true,
        Action::StepBack,
        "",
        Some(("step-prev", "step: back")),
    ),
    (
        Key::Char('e'),
        false,
        Action::ToggleLandscape,
        "E       error landscape: selected joint and parent",
        Some(("landscape", "landscape")),
    ),
    (
        Key::Char('a'),
        false,
        Action::ToggleAngle,
        "A       angle goal of the active effector on / off",
        Some(("angle", "angle goal")),
    ),
    (
        Key::Char('q'),
        false,
        Action::TurnAngleLeft,
        "Q / W   turn the angle goal (or the mouse wheel)",
        Some(("angle-left", "angle -5")),
    ),
    (
        Key::Char('w'),
        false,
        Action::TurnAngleRight,
        "",
        Some(("angle-right", "angle +5")),
    ),
    (
        Key::Char('b'),
        false,
        Action::SetPole,
        "B       pole of the active effector at the pointer (Shift: off)",
        Some(("pole", "pole at pointer")),
    ),
    (
        Key::Char('b'),
        true,
        Action::ClearPole,
        "",
        Some(("pole-off", "pole off")),
    ),
    (
        Key::Escape,
        false,
        Action::Quit,
        "Esc     quit (in step mode: leave it)",
        Some(("step-leave", "step: leave")),
    ),
];

/// Right mouse button: drag the base. Printed under the key list.
pub const MOUSE_HELP: &[&str] = &[
    "mouse   the target: the effector follows it",
    "left    click near a joint to select it",
    "right   drag to move the base",
];

/// The action bound to a key with or without Shift.
pub fn action_for(key: Key, shift: bool) -> Option<Action> {
    BINDINGS
        .iter()
        .find(|(k, s, ..)| *k == key && *s == shift)
        .or_else(|| BINDINGS.iter().find(|(k, s, ..)| *k == key && !*s))
        .map(|(_, _, a, ..)| *a)
}
