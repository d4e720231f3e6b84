//! The library's one error type. Every variant says what is wrong and where, so the binary can
//! print it as is; nothing in the library panics on bad input.

use crate::limits::MAX_SEGMENTS;

/// What went wrong in building a chain, setting solver parameters or reading a file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A chain needs at least one segment.
    #[error("a chain needs at least one segment (got 0)")]
    NoSegments,
    /// A segment length is not a finite number > 0.
    #[error("length of segment {index} must be a finite number > 0 and at most 1e12 pixels (got {})", Num(*.value))]
    BadLength {
        /// Index of the segment, from 0 at the base.
        index: usize,
        /// The rejected value, pixels.
        value: f64,
    },
    /// Limits with `min > max`, a bound that is not finite or outside -360..=360 degrees, or a
    /// range wider than one turn.
    #[error("{}limits must be finite with min <= max, within -360..360 degrees and at most one turn wide (got {}:{} degrees)", match .index { Some(i) => format!("joint {i}: "), None => String::new() }, Num(*.min), Num(*.max))]
    BadLimits {
        /// Index of the joint, if known.
        index: Option<usize>,
        /// The rejected lower bound, degrees.
        min: f64,
        /// The rejected upper bound, degrees.
        max: f64,
    },
    /// Stiffness is negative or not finite.
    #[error("stiffness of joint {index} must be a finite number >= 0 (got {})", Num(*.value))]
    BadStiffness {
        /// Index of the joint.
        index: usize,
        /// The rejected value.
        value: f64,
    },
    /// A number that must be finite is NaN or infinite.
    #[error("{what} must be a finite number")]
    NonFinite {
        /// Which value.
        what: String,
    },
    /// A number is larger in magnitude than ikchain accepts (see the bounds in [`crate::limits`]), so that every result stays finite.
    #[error("{what} must be at most {} in magnitude (got {})", Num(*.max), Num(*.value))]
    TooLarge {
        /// Which value.
        what: String,
        /// The rejected value.
        value: f64,
        /// The largest accepted magnitude.
        max: f64,
    },
    /// More segments than [`MAX_SEGMENTS`].
    #[error("a chain has at most {MAX_SEGMENTS} segments (got {got})")]
    TooManySegments {
        /// The count asked for.
        got: usize,
    },
    /// A list has the wrong number of entries.
    #[error("{what}: expected {expected}, got {got}")]
    CountMismatch {
        /// Which list.
        what: String,
        /// The count that was needed.
        expected: usize,
        /// The count that was given.
        got: usize,
    },
    /// A solver parameter is out of its range.
    #[error("{name} {reason} (got {})", Num(*.value))]
    BadParam {
        /// The parameter's name as users spell it.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// What the value must be.
        reason: &'static str,
    },
}

/// A number as messages print it: plain for ordinary magnitudes, `1e308` rather than 309
/// digits for huge or tiny ones.
#[derive(Debug, Clone, Copy)]
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = self.0;
        let a = v.abs();
        if v.is_finite() && a != 0.0 && !(1e-4..1e7).contains(&a) {
            write!(f, "{v:e}")
        } else {
            write!(f, "{v}")
        }
    }
}

impl Error {
    /// The same error with its joint index replaced by `index` (used when a joint is validated on
    /// its own before it joins a chain).
    pub fn at_index(self, index: usize) -> Self {
        match self {
            Error::BadLength { value, .. } => Error::BadLength { index, value },
            Error::BadStiffness { value, .. } => Error::BadStiffness { index, value },
            Error::BadLimits { min, max, .. } => Error::BadLimits {
                index: Some(index),
                min,
                max,
            },
            Error::NonFinite { what } => Error::NonFinite {
                what: what.replace("joint 0", &format!("joint {index}")),
            },
            Error::TooLarge { what, value, max } => Error::TooLarge {
                what: what.replace("joint 0", &format!("joint {index}")),
                value,
                max,
            },
            e => e,
        }
    }
}
