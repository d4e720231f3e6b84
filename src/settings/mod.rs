//! Skeleton and solver settings as users give them: in degrees, from command-line flags or from the
//! `[chain]` and `[solver]` tables of a TOML file. Every value remembers where it came from, so a
//! bad one is reported as `--lengths: ...` or `arm.toml:4:11: chain.lengths: ...`.
//!
//! Flags override a file field by field. Settings that contradict each other (three lengths for
//! five segments) are an error, never a silent choice.

mod chain;
mod file;
mod solver;
#[cfg(test)]
mod tests;

pub use crate::error::Origin;
pub use chain::{ChainSettings, DEFAULT_LENGTH, DEFAULT_SEGMENTS, LimitList};
pub(crate) use file::{Numbers, RawChain, RawSolver, header_line, obstacle_list};
pub use file::{Source, open_input, parse_chain_file, read_chain_file, read_input};
pub use solver::SolverSettings;

/// A value and where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Val<T> {
    /// The value.
    pub value: T,
    /// Where it was given.
    pub origin: Origin,
}

impl<T> Val<T> {
    /// A value given by a flag.
    pub fn flag(value: T, name: &'static str) -> Self {
        Self {
            value,
            origin: Origin::Flag(name),
        }
    }
}

/// `top`'s value where it has one, else `base`'s.
fn overlay<T>(base: &mut Option<T>, top: Option<T>) {
    if top.is_some() {
        *base = top;
    }
}
