//! Every colour ikchain draws with, in one place: the body, the targets, the HUD's text, the
//! live panel, the pictures of a watched solve, each solver's and each effector's colour.

use crate::solve::SolverKind;
use crate::style::Rgb;

/// A free segment (bone).
pub(super) const SEGMENT: Rgb = Rgb(0x8a, 0xb4, 0xf8);
/// A stiff segment (the free colour mixes toward this with stiffness).
pub(super) const STIFF: Rgb = Rgb(0xf5, 0x8a, 0x3c);
/// Joint discs.
pub(super) const JOINT: Rgb = Rgb(0xe8, 0xea, 0xf0);
/// The base square.
pub(super) const BASE: Rgb = Rgb(0x9a, 0xa0, 0xb0);
/// A chain's effector.
pub(super) const EFFECTOR: Rgb = Rgb(0xb8, 0xf0, 0x5a);
/// A chain's target.
pub(super) const TARGET: Rgb = Rgb(0xff, 0x4f, 0x86);
/// A pole's diamond and its line to the path's middle joint (a chain's).
pub(super) const POLE: Rgb = Rgb(0xc0, 0x8c, 0xff);
/// A sliding bone's outer sleeve and its range's marks.
pub(super) const SLEEVE: Rgb = Rgb(0x4a, 0x6f, 0xb0);
/// The manipulability ellipses.
pub(super) const MANIPULABILITY: Rgb = Rgb(0x5a, 0xd8, 0xe8);
/// An obstacle's disc, and its clearance band (faint).
pub(super) const OBSTACLE: Rgb = Rgb(0x4a, 0x52, 0x66);
/// An obstacle's rim, and a wall.
pub(super) const OBSTACLE_EDGE: Rgb = Rgb(0xb4, 0xbc, 0xd0);
/// Limit wedges.
pub(super) const WEDGE: Rgb = Rgb(0x4c, 0xc9, 0x9a);
/// The ring of a joint at a limit.
pub(super) const AT_LIMIT: Rgb = Rgb(0xff, 0x3b, 0x3b);
/// The reach circle.
pub(super) const REACH: Rgb = Rgb(0x7a, 0x80, 0x95);
/// Text.
pub(super) const TEXT: Rgb = Rgb(0xe8, 0xea, 0xf0);
/// Dim text.
pub(super) const DIM: Rgb = Rgb(0x9a, 0xa0, 0xb0);
/// Converged.
pub(super) const GOOD: Rgb = Rgb(0xb8, 0xf0, 0x5a);
/// Not converged.
pub(super) const BAD: Rgb = Rgb(0xff, 0xb0, 0x40);
/// The live panel's highlighted values.
pub(super) const HIGHLIGHT: Rgb = Rgb(0xff, 0xd0, 0x60);
/// A running recording.
pub(super) const RECORDING: Rgb = Rgb(0xff, 0x4f, 0x4f);
/// Ghosts of earlier iterations.
pub(super) const GHOST: Rgb = Rgb(0xc8, 0xcc, 0xd8);
/// The gradient's arc arrows.
pub(super) const ARROW: Rgb = Rgb(0xff, 0xc4, 0x3d);
/// A probe pose with the angle increased.
pub(super) const PLUS: Rgb = Rgb(0x5a, 0xe0, 0x9a);
/// A probe pose with the angle decreased.
pub(super) const MINUS: Rgb = Rgb(0xff, 0x7a, 0x7a);
/// FABRIK's forward pass.
pub(super) const FORWARD: Rgb = Rgb(0xff, 0x9e, 0x3d);
/// FABRIK's backward pass.
pub(super) const BACKWARD: Rgb = Rgb(0x5a, 0xc8, 0xff);
/// CCD's turn.
pub(super) const TURN: Rgb = Rgb(0xff, 0xd0, 0x60);
/// A skeleton's combined step.
pub(super) const WHITE: Rgb = Rgb(0xff, 0xff, 0xff);

/// Each solver's colour in the comparison mode.
pub fn solver_color(kind: SolverKind) -> Rgb {
    match kind {
        SolverKind::Gradient => Rgb(0x6a, 0xa8, 0xff),
        SolverKind::Ccd => Rgb(0xff, 0x9a, 0x3c),
        SolverKind::Fabrik => Rgb(0x4c, 0xd9, 0x8a),
        SolverKind::Dls => Rgb(0xd0, 0x7c, 0xff),
        SolverKind::JacobianTranspose => Rgb(0xff, 0xe0, 0x4a),
        SolverKind::PseudoInverse => Rgb(0x4a, 0xe0, 0xe8),
        SolverKind::Sdls => Rgb(0xff, 0x6e, 0x9c),
        SolverKind::Genetic => Rgb(0xc8, 0xc8, 0xc8),
    }
}

/// The colour of a segment of the given stiffness: blue when free, orange when stiff.
pub fn stiffness_color(stiffness: f64) -> Rgb {
    let t = (stiffness / (1.0 + stiffness)).clamp(0.0, 1.0) as f32;
    let mix = |a: u8, b: u8| (a as f32 + (b as f32 - a as f32) * t).round() as u8;
    Rgb(
        mix(SEGMENT.0, STIFF.0),
        mix(SEGMENT.1, STIFF.1),
        mix(SEGMENT.2, STIFF.2),
    )
}

/// The active effector's ring and its path to the base: what the user moves stands out.
pub const ACTIVE: Rgb = Rgb(0xff, 0xf4, 0xc2);

/// The effectors' colours, cycling in `effectors` order.
pub const EFFECTOR_PALETTE: [Rgb; 8] = [
    Rgb(0xff, 0x4f, 0x86),
    Rgb(0x4f, 0xc3, 0xff),
    Rgb(0xff, 0xc1, 0x4f),
    Rgb(0x9d, 0x7b, 0xff),
    Rgb(0x5a, 0xf0, 0xa8),
    Rgb(0xff, 0x8a, 0x4f),
    Rgb(0xf0, 0x6a, 0xff),
    Rgb(0xc8, 0xf0, 0x5a),
];

/// The colour of the effector shown `k`-th (in `effectors` order).
pub fn effector_color(k: usize) -> Rgb {
    EFFECTOR_PALETTE[k % EFFECTOR_PALETTE.len()]
}
