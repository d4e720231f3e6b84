//! The flags of `ikchain bench`.

use std::path::PathBuf;

use clap::Args;

use super::enums::{SkeletonArg, TableArg};
use super::flags::{parse_count, parse_f64, parse_limits, parse_seed};
use super::world::WorldArgs;
use ikchain::settings::LimitList;

/// `ikchain bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Joints in the chain.
    #[arg(long, default_value_t = 10, allow_hyphen_values = true, value_parser = parse_count)]
    pub segments: usize,
    /// Length of each, pixels.
    #[arg(long, default_value_t = 90.0, allow_hyphen_values = true, value_parser = parse_f64)]
    pub length: f64,
    /// Targets per set (reachable and unreachable), at most 1000000.
    #[arg(long, default_value_t = 1000, allow_hyphen_values = true, value_parser = parse_count)]
    pub targets: usize,
    /// Seed of the targets.
    #[arg(long, default_value_t = 1, allow_hyphen_values = true, value_parser = parse_seed)]
    pub seed: u64,
    /// Tolerance, pixels [default: 0.001; with --skeleton 0.1, the solve defaults].
    #[arg(long, allow_hyphen_values = true, value_parser = parse_f64)]
    pub tolerance: Option<f64>,
    /// `all` or a list of names: gradient, ccd, fabrik, dls, jacobian-transpose,
    /// pseudo-inverse, sdls, genetic (comma-separated).
    #[arg(long, default_value = "all", value_name = "all|NAME,...")]
    pub solver: String,
    /// The same limits on every joint, degrees.
    #[arg(long, value_name = "MIN:MAX", allow_hyphen_values = true, value_parser = parse_limits)]
    pub limits: Option<LimitList>,
    /// Iteration limit per solve [default: 10000; with --skeleton 200, the solve defaults].
    #[arg(long, allow_hyphen_values = true, value_parser = parse_count)]
    pub max_iterations: Option<usize>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = TableArg::Table)]
    pub format: TableArg,
    /// Draw the median error against the iteration per solver (log scale) into a PNG.
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
    /// Overwrite an existing plot file.
    #[arg(long)]
    pub force: bool,
    /// Run the multi-effector protocol on one of its trees instead (Buss and Kim's Y and
    /// double Y, and a 31-bone plant): its bones and targets are fixed, so it takes
    /// --solver, --tolerance, --max-iterations and --format; see docs/solvers.md.
    #[arg(
        long,
        value_enum,
        value_name = "TREE",
        conflicts_with_all = ["plot", "limits", "targets", "seed", "segments", "length"]
    )]
    pub skeleton: Option<SkeletonArg>,
    /// The FABRIK paper's Table 1 row by row, beside the solver of ours that stands for each
    /// method, measured on this protocol (takes --targets, --seed and --format).
    #[arg(long, conflicts_with_all = ["plot", "limits", "skeleton", "solver"])]
    pub paper: bool,
    /// N random circles (radius 20 to 60 px) per target, each target reached from straight
    /// by a free random walk; per method success, iterations, time and the iterations that
    /// entered an obstacle (see docs/solvers.md).
    #[arg(long, value_name = "N", allow_hyphen_values = true, value_parser = parse_count, conflicts_with_all = ["plot", "skeleton", "paper"])]
    pub random_obstacles: Option<usize>,
    /// Pull the joints toward the straight start pose with this weight, a secondary goal that
    /// never costs reach (default 0: off; see docs/goals.md).
    #[arg(long, value_name = "W", allow_hyphen_values = true, value_parser = parse_f64, conflicts_with_all = ["skeleton", "paper"])]
    pub rest_weight: Option<f64>,
    /// Targets every pose within the limits can reach, after TRAC-IK's benchmark: each the
    /// tip of a pose drawn within --limits (default -60:60), every solve from the middle of
    /// the limits, success within the tolerance inside --budget-ms, with --restarts (default
    /// 8); see docs/solvers.md.
    #[arg(long, conflicts_with_all = ["skeleton", "paper", "random_obstacles", "rest_weight", "obstacle", "clearance", "self_collision"])]
    pub feasible: bool,
    /// The feasible bench's time budget per target, milliseconds (default 5): no restart
    /// starts once it has passed, and a solve that ends after it fails.
    #[arg(long, value_name = "MS", allow_hyphen_values = true, value_parser = parse_f64, requires = "feasible")]
    pub budget_ms: Option<f64>,
    /// Seeded restarts per solve: a solve that ends off a target that may be reachable starts
    /// again from a pose drawn within the limits, up to N times (default 0; 8 with
    /// --feasible).
    #[arg(long, value_name = "N", allow_hyphen_values = true, value_parser = parse_count, conflicts_with = "paper")]
    pub restarts: Option<usize>,
    #[command(flatten)]
    pub world: WorldArgs,
}
