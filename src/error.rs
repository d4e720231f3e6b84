//! The library's one error type. Every variant says what is wrong and where, so the binary can
//! print it as is; nothing in the library panics on bad input. Variants that only the parts
//! behind a feature return exist only with that feature. Messages never spell a command-line
//! flag: the binary adds that context.

#[cfg(feature = "scripts")]
use std::path::PathBuf;

use crate::limits::MAX_SEGMENTS;

/// What went wrong: building a chain, setting solver parameters, reading a file, exporting
/// frames or opening the window.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A chain needs at least one segment.
    #[error("a chain needs at least one segment (got 0)")]
    NoSegments,
    /// A segment length is not a finite number > 0.
    #[error("length of segment {index} must be a finite number > 0 and at most {} pixels (got {})", Num(crate::limits::MAX_COORD), Num(*.value))]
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
    /// A slide range with `min <= 0`, `min > max`, a bound that is not finite or beyond 1e12
    /// pixels.
    #[error("{}a slide range must be finite with 0 < min <= max <= {} pixels (got {}:{})", match .index { Some(i) => format!("joint {i}: "), None => String::new() }, Num(crate::limits::MAX_COORD), Num(*.min), Num(*.max))]
    BadSlide {
        /// Index of the joint, if known.
        index: Option<usize>,
        /// The rejected shortest length, pixels.
        min: f64,
        /// The rejected longest length, pixels.
        max: f64,
    },
    /// A sliding bone's start length lies outside its slide range.
    #[error("{}the start length {} lies outside the slide range {}:{} pixels", match .index { Some(i) => format!("joint {i}: "), None => String::new() }, Num(*.length), Num(*.min), Num(*.max))]
    OutsideSlide {
        /// Index of the joint, if known.
        index: Option<usize>,
        /// The start length, pixels.
        length: f64,
        /// The range's shortest length, pixels.
        min: f64,
        /// The range's longest length, pixels.
        max: f64,
    },
    /// A pose is not free: a bone is nearer an obstacle (or, with self-collision, another
    /// bone) than the clearance.
    #[error("the pose is not free: {bone} {} {with}{}", if *.distance < 0.0 { format!("is {} px into", crate::model::short(-*.distance)) } else if *.distance == 0.0 { "touches".to_string() } else { format!("is {} px from", crate::model::short(*.distance)) }, if *.clearance > 0.0 { format!(" (clearance {} px)", Num(*.clearance)) } else { String::new() })]
    Collides {
        /// The bone (`joint i` or `bone NAME`).
        bone: String,
        /// What it meets.
        with: String,
        /// Their distance, pixels.
        distance: f64,
        /// The clearance asked for, pixels.
        clearance: f64,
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
    /// A number is larger in magnitude than ikchain accepts (see the bounds in the `MAX_*` constants), so that every result stays finite.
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
        reason: String,
    },
    /// A skeleton that cannot be built: `bone` is the index of the offending bone in the order
    /// given (None: the skeleton as a whole), `field` the field at fault.
    #[error("{message}")]
    BadSkeleton {
        /// The bone, in the order given.
        bone: Option<usize>,
        /// `name`, `parent`, `length`, `angle`, `limits`, `stiffness`, `weight`, `effectors`
        /// or `bone` (the list).
        field: &'static str,
        /// What is wrong.
        message: String,
    },

    // Settings read from flags and files.
    /// A bad setting: where it came from and what is wrong with it.
    #[cfg(feature = "scripts")]
    #[error("{}{message}", match .origin { Some(o) => format!("{o}: "), None => String::new() })]
    Setting {
        /// Where the offending value was given (None: no single place, e.g. a missing field).
        origin: Option<Origin>,
        /// What is wrong.
        message: String,
    },

    // Export.
    /// The options or the script cannot be rendered as asked (bad input).
    #[cfg(feature = "scripts")]
    #[error("{0}")]
    Input(String),
    /// A render option is out of range; `option` is the [`crate::export::RenderOptions`] field.
    #[cfg(feature = "export")]
    #[error("{option}: {message}")]
    RenderOption {
        /// The field of [`crate::export::RenderOptions`] (`fps`, `frames`, `size`, `trace`).
        option: &'static str,
        /// What is wrong with it.
        message: String,
    },
    /// The output exists and replacing it was not asked for (`force`).
    #[cfg(feature = "export")]
    #[error("{} exists and is not replaced without force", .0.display())]
    Exists(PathBuf),
    /// The output folder holds files and writing into it was not asked for (`force`).
    #[cfg(feature = "export")]
    #[error("{} is not empty; frames are written into it only with force", .0.display())]
    NotEmpty(PathBuf),
    /// Reading or writing a file failed.
    #[cfg(feature = "app")]
    #[error("{}: {error}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What the system said.
        error: std::io::Error,
    },
    /// A file or folder appeared under the output's name while it was being written; it was
    /// left as it is.
    #[cfg(feature = "export")]
    #[error("{} appeared while rendering; it was not replaced", .0.display())]
    Appeared(PathBuf),
    /// Ctrl-C or SIGTERM arrived; the temporaries were removed and nothing was written.
    #[cfg(feature = "export")]
    #[error("interrupted; nothing was written")]
    Interrupted,
    /// An encoder failed.
    #[cfg(any(feature = "app", feature = "gif"))]
    #[error("{0}")]
    Encode(String),
    /// ffmpeg is not installed.
    #[cfg(feature = "export")]
    #[error(
        "ffmpeg was not found on PATH; install it (Debian/Ubuntu: `apt-get install ffmpeg`, macOS: `brew install ffmpeg`) or render to .gif or .apng instead"
    )]
    FfmpegMissing,
    /// ffmpeg ran and failed.
    #[cfg(feature = "export")]
    #[error("ffmpeg failed ({status}):\n{stderr}")]
    Ffmpeg {
        /// Its exit status.
        status: String,
        /// What it printed.
        stderr: String,
    },

    // The window.
    /// No display, or the windowing system refused.
    #[cfg(feature = "window")]
    #[error(
        "cannot open a window ({0}); is there a display (DISPLAY set)? Without one, export headless with `ikchain render SCRIPT.toml -o OUT`"
    )]
    WindowOpen(String),
    /// Showing a frame failed.
    #[cfg(feature = "window")]
    #[error("the window failed: {0}")]
    WindowUpdate(String),
}

impl Error {
    /// Whether the error is the user's input (a bad value, file, option or an output that may
    /// not be replaced) rather than a failure while doing valid work (a disk, ffmpeg, the
    /// window). The binary exits 2 for the first, 1 for the second.
    pub fn is_bad_input(&self) -> bool {
        match self {
            #[cfg(feature = "app")]
            Error::Io { .. } => false,
            #[cfg(any(feature = "app", feature = "gif"))]
            Error::Encode(_) => false,
            #[cfg(feature = "export")]
            Error::Appeared(_)
            | Error::Interrupted
            | Error::FfmpegMissing
            | Error::Ffmpeg { .. } => false,
            #[cfg(feature = "window")]
            Error::WindowOpen(_) | Error::WindowUpdate(_) => false,
            _ => true,
        }
    }

    /// A bad setting given at `origin`.
    #[cfg(feature = "scripts")]
    pub fn at(origin: &Origin, message: impl Into<String>) -> Self {
        Error::Setting {
            origin: Some(origin.clone()),
            message: message.into(),
        }
    }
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
            Error::BadSlide { min, max, .. } => Error::BadSlide {
                index: Some(index),
                min,
                max,
            },
            Error::OutsideSlide {
                length, min, max, ..
            } => Error::OutsideSlide {
                index: Some(index),
                length,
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

/// Where a setting came from (a flag or a file's field), for messages that name it.
#[cfg(feature = "scripts")]
#[derive(Debug, Clone, PartialEq)]
pub enum Origin {
    /// A command-line flag, spelled as typed (`--lengths`).
    Flag(&'static str),
    /// A field of a file.
    File {
        /// The file.
        path: PathBuf,
        /// Line, from 1.
        line: usize,
        /// Column, from 1.
        column: usize,
        /// The dotted key (`chain.lengths`).
        key: String,
    },
}

#[cfg(feature = "scripts")]
impl std::fmt::Display for Origin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Origin::Flag(name) => write!(f, "{name}"),
            Origin::File {
                path,
                line,
                column,
                key,
            } => write!(f, "{}:{line}:{column}: {key}", path.display()),
        }
    }
}
