//! ikchain: a 2D inverse-kinematics chain whose effector follows a target, solved by our own
//! methods (first the finite-difference gradient method of Hugo Elias), with joint limits and
//! stiffness inside the objective.
//!
//! The math (`chain`, `solve`) depends on nothing that draws pixels.
//!
//! ```
//! use ikchain::{Skeleton, DVec2, SolveParams, Solver, SolverKind};
//!
//! let mut chain = Skeleton::straight(DVec2::ZERO, 5, 100.0)?;
//! let mut solver = Solver::new(SolverKind::Gradient);
//! let params = SolveParams::default();
//! let target = DVec2::new(200.0, 150.0);
//! // Each solve starts from the current pose, as the window does frame after frame.
//! for _ in 0..5 {
//!     solver.solve(&mut chain, target, &params)?;
//! }
//! assert!((chain.effector() - target).length() <= params.tolerance);
//! # Ok::<(), ikchain::Error>(())
//! ```
#![warn(missing_docs)]
#![forbid(unsafe_code)]

// The math: no feature, no dependency beyond glam and thiserror. Private modules; their
// public items are the one `pub use` block below.
mod error;
#[cfg(feature = "gif")]
pub mod gif_core;
mod landscape;
mod limits;
mod lsystem;
mod model;
#[cfg(feature = "app")]
pub mod playback;
#[cfg(feature = "app")]
mod png;
#[cfg(feature = "protocol")]
pub mod protocol;
mod scene;
mod solve;
mod style;

// The parts behind features (see Cargo.toml), each its own face.
#[cfg(feature = "app")]
pub mod app;
#[cfg(feature = "bench")]
pub mod bench;
#[cfg(feature = "export")]
pub mod export;
#[cfg(feature = "fuzzing")]
pub mod fuzzing;
#[cfg(feature = "render")]
pub mod render;
#[cfg(feature = "scripts")]
pub mod script;
#[cfg(feature = "scripts")]
pub mod settings;
#[cfg(feature = "window")]
pub mod window;

/// The iteration trace of a solve (see [`Solver::set_recording`]): one [`Iteration`](crate::iterations::Iteration) per
/// iteration with each solver's own [`Detail`](crate::iterations::Detail).
pub mod iterations {
    pub use crate::solve::iterations::{
        CcdDetail, CcdTurn, Detail, DlsDetail, FabrikDetail, GradientDetail, GradientMove,
        Iteration, SlideDetail, Spill, SubBase,
    };
}

pub use error::{Error, Num};
pub use glam::DVec2;
pub use landscape::{
    Landscape, MAX_SAMPLES, error_landscape, error_landscape_among, local_minimum, pair_for,
};
pub use limits::{
    DEFAULT_POPULATION, MAX_ANGLE_DEG, MAX_BENCH_TARGETS, MAX_COORD, MAX_INPUT_BYTES,
    MAX_ITERATIONS, MAX_POPULATION, MAX_SEGMENTS, MAX_SIDE, MAX_WEIGHT, MIN_POPULATION,
    MIN_PROBE_DEG,
};
pub use lsystem::{LSystem, MAX_REWRITES, MAX_SYMBOLS};
pub use model::{
    Against, BoneSpec, Collision, Effector, Gap, Joint, Limits, Manipulability, Obstacle,
    PlainBody, Skeleton, Slide, check_weight, effector_of, name_list, rank_by, segment_gap,
    valid_name, wrap_angle, wrap_degrees,
};
pub use scene::{Explained, HISTORY, Scene};
pub use solve::{
    Errors, GradientMode, LIMIT_WEIGHT, LimitMode, SolveParams, SolveReport, Solver, SolverKind,
};
/// The reference gradient and objective, for the tests and benches (the `hooks` feature).
#[cfg(feature = "hooks")]
pub use solve::{objective_of, reference_skeleton_gradient, skeleton_objective};
pub use style::{Rgb, Style};
