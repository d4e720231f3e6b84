//! The command line's own copies of the library's choices, for clap: the library knows no
//! clap, so each value enum here mirrors one of its enums (same names, same help) and turns
//! into it.

use clap::ValueEnum;
use ikchain::bench::OutputFormat;
use ikchain::bench::skeleton::BenchSkeleton;
use ikchain::export::Format;
use ikchain::{GradientMode, SolverKind};

/// Which solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SolverArg {
    /// Hugo Elias's finite-difference gradient descent.
    Gradient,
    /// Cyclic coordinate descent, from the tip.
    Ccd,
    /// FABRIK (Aristidou and Lasenby 2011).
    Fabrik,
    /// Jacobian damped least squares with adaptive damping.
    Dls,
    /// The Jacobian transpose, `dq = alpha J^T e`, with Buss's step size.
    JacobianTranspose,
    /// The Jacobian's pseudo-inverse, `dq = J^+ e`, through our SVD.
    PseudoInverse,
    /// Selectively damped least squares (Buss and Kim 2005).
    Sdls,
    /// A genetic algorithm over poses, seeded (the same input gives the same output).
    Genetic,
}

impl From<SolverArg> for SolverKind {
    fn from(a: SolverArg) -> Self {
        match a {
            SolverArg::Gradient => SolverKind::Gradient,
            SolverArg::Ccd => SolverKind::Ccd,
            SolverArg::Fabrik => SolverKind::Fabrik,
            SolverArg::Dls => SolverKind::Dls,
            SolverArg::JacobianTranspose => SolverKind::JacobianTranspose,
            SolverArg::PseudoInverse => SolverKind::PseudoInverse,
            SolverArg::Sdls => SolverKind::Sdls,
            SolverArg::Genetic => SolverKind::Genetic,
        }
    }
}

/// How the gradient solver takes its step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ModeArg {
    /// Hugo Elias's listing verbatim: `angles -= gradient`, fixed step.
    Classic,
    /// Step control: a line search that never lets the objective grow within a solve, with the
    /// step scaled per joint by `1 / (1 + stiffness)`.
    Default,
}

impl From<ModeArg> for GradientMode {
    fn from(a: ModeArg) -> Self {
        match a {
            ModeArg::Classic => GradientMode::Classic,
            ModeArg::Default => GradientMode::Default,
        }
    }
}

/// Output formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FormatArg {
    /// A folder of `frame_00000.png`, ...
    Png,
    /// An animated GIF.
    Gif,
    /// An animated PNG (a plain PNG when there is one frame).
    Apng,
    /// H.264 in MP4, through ffmpeg.
    Mp4,
    /// VP9 in WebM, through ffmpeg.
    Webm,
}

impl From<FormatArg> for Format {
    fn from(a: FormatArg) -> Self {
        match a {
            FormatArg::Png => Format::Png,
            FormatArg::Gif => Format::Gif,
            FormatArg::Apng => Format::Apng,
            FormatArg::Mp4 => Format::Mp4,
            FormatArg::Webm => Format::Webm,
        }
    }
}

/// How `ikchain bench` prints its rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TableArg {
    /// An aligned text table with a heading line.
    Table,
    /// A JSON array of row objects.
    Json,
    /// CSV with a header.
    Csv,
}

impl From<TableArg> for OutputFormat {
    fn from(a: TableArg) -> Self {
        match a {
            TableArg::Table => OutputFormat::Table,
            TableArg::Json => OutputFormat::Json,
            TableArg::Csv => OutputFormat::Csv,
        }
    }
}

/// The protocol's trees.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SkeletonArg {
    /// Buss and Kim's Y: 7 bones, 2 effectors.
    Y,
    /// Buss and Kim's double Y: 16 bones, 4 effectors.
    DoubleY,
    /// A binary plant of depth 5: 31 bones, 16 effectors.
    Plant,
}

impl From<SkeletonArg> for BenchSkeleton {
    fn from(a: SkeletonArg) -> Self {
        match a {
            SkeletonArg::Y => BenchSkeleton::Y,
            SkeletonArg::DoubleY => BenchSkeleton::DoubleY,
            SkeletonArg::Plant => BenchSkeleton::Plant,
        }
    }
}
