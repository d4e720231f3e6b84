//! The library's one error type. Every variant says what is wrong and where, so the binary can
//! print it as is; nothing in the library panics on bad input.

/// What went wrong in building a chain, setting solver parameters or reading a file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A chain needs at least one segment.
    #[error("a chain needs at least one segment (got 0)")]
    NoSegments,
    /// A segment length is not a finite number > 0.
    #[error("length of segment {index} must be a finite number > 0 (got {value})")]
    BadLength {
        /// Index of the segment, from 0 at the base.
        index: usize,
        /// The rejected value, pixels.
        value: f64,
    },
    /// Limits with `min > max` or a bound that is not finite.
    #[error("{}limits must be finite with min <= max (got {min}:{max} degrees)", match .index { Some(i) => format!("joint {i}: "), None => String::new() })]
    BadLimits {
        /// Index of the joint, if known.
        index: Option<usize>,
        /// The rejected lower bound, degrees.
        min: f64,
        /// The rejected upper bound, degrees.
        max: f64,
    },
    /// Stiffness is negative or not finite.
    #[error("stiffness of joint {index} must be a finite number >= 0 (got {value})")]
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
    #[error("{name} {reason} (got {value})")]
    BadParam {
        /// The parameter's name as users spell it.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// What the value must be.
        reason: &'static str,
    },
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
            e => e,
        }
    }
}
