//! Raw command-line flags (clap) and their translation into validated settings. Flags are
//! parsed here into user units; `ikchain::config` validates them and names the flag at fault.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

pub use super::bench_args::BenchArgs;
use super::enums::{FormatArg, ModeArg, SolverArg};
pub use super::world::WorldArgs;
use ikchain::settings::{ChainSettings, LimitList, SolverSettings, Val};
use ikchain::{DVec2, LimitMode};

/// A 2D inverse-kinematics chain whose effector follows the mouse. Without a subcommand it opens
/// the window (the same as `ikchain window`).
#[derive(Debug, Parser)]
#[command(
    name = "ikchain",
    version,
    about,
    args_conflicts_with_subcommands = true
)]
pub struct Cli {
    /// The window's settings (when no subcommand is given).
    #[command(flatten)]
    pub window: WindowArgs,
    /// What to do.
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// `ikchain window` (and `ikchain` alone).
#[derive(Debug, Args, Clone)]
pub struct WindowArgs {
    #[command(flatten)]
    pub chain: ChainArgs,
    #[command(flatten)]
    pub solver: SolverArgs,
    /// Window size (default 1280x720). The base defaults to its centre.
    #[arg(long, value_name = "WxH", allow_hyphen_values = true, value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// Where screenshots and recordings are written (default: the current folder).
    #[arg(long, value_name = "DIR")]
    pub out_dir: Option<PathBuf>,
    /// Start with the HUD and the plot off (U toggles them).
    #[arg(long)]
    pub no_hud: bool,
    /// Start in the comparison mode: every solver follows the mouse at once (X toggles it).
    #[arg(long)]
    pub compare: bool,
    /// A pole, pixels: `X,Y` for a chain, `NAME=X,Y` for an effector of a skeleton
    /// (repeatable): the side its path's joints bend toward (B sets it at the pointer).
    #[arg(long, value_name = "[NAME=]X,Y", allow_hyphen_values = true, value_parser = parse_named_point)]
    pub pole: Vec<NamedPoint>,
    /// A skeleton instead of a chain: a skeleton file, or a script or chain file with a
    /// `[skeleton]` table (`--chain FILE` with one works the same).
    #[arg(long, value_name = "FILE.toml")]
    pub skeleton: Option<PathBuf>,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Open the window: the chain's effector follows the mouse (the default).
    Window(WindowArgs),
    /// Solve the chain toward one target or a list of targets; one JSON object per target.
    Solve(SolveArgs),
    /// Replay a target-path script headless into PNG frames, a GIF, an APNG or a video.
    Render(RenderArgs),
    /// Compare the solvers on the FABRIK paper's protocol: success, iterations and time.
    Bench(BenchArgs),
}

/// `ikchain render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// The script (TOML: [canvas], [chain], [solver], [style], [path]).
    pub script: PathBuf,
    /// Output: a .gif, .png/.apng, .mp4 or .webm file, or a folder of PNG frames (a name
    /// without an extension, or ending in /).
    #[arg(short, long, value_name = "OUT")]
    pub output: PathBuf,
    /// Output format (default: from OUT's extension; another extension is an error). With it,
    /// OUT is taken as given.
    #[arg(long, value_enum)]
    pub format: Option<FormatArg>,
    /// Output size; the scene is scaled to fit, centred (default: the script's canvas).
    #[arg(long, value_name = "WxH", allow_hyphen_values = true, value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// Frames per second (default: the script's canvas fps).
    #[arg(long, value_name = "N", allow_hyphen_values = true, value_parser = parse_f64)]
    pub fps: Option<f64>,
    /// Only frames A to B-1 (the solves still start at frame 0).
    #[arg(long, value_name = "A..B", allow_hyphen_values = true, value_parser = parse_range)]
    pub frames: Option<(u64, u64)>,
    /// Write one CSV row per frame: target, effector, error, iterations, converged, angles.
    #[arg(long, value_name = "FILE.csv")]
    pub trace: Option<PathBuf>,
    /// Leave out the HUD and the error plot.
    #[arg(long)]
    pub no_hud: bool,
    /// Overwrite an existing file, or write into a non-empty folder.
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub world: WorldArgs,
}

/// A count: a whole number >= 0 (the flag's own check says whether 0 is allowed).
pub(super) fn parse_count(s: &str) -> Result<usize, String> {
    let t = s.trim();
    if t.starts_with('-') && t[1..].parse::<f64>().is_ok() {
        return Err(format!(
            "must be a whole number >= 0, not negative (got {t})"
        ));
    }
    t.parse::<usize>()
        .map_err(|_| format!("{t:?} is not a whole number"))
}

/// A seed: a whole number from 0 to 2^64 - 1.
pub(super) fn parse_seed(s: &str) -> Result<u64, String> {
    let t = s.trim();
    t.parse::<u64>()
        .map_err(|_| format!("must be a whole number from 0 to 18446744073709551615 (got {t:?})"))
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WxH like 1280x720, got {s:?}"))?;
    let dim = |v: &str| -> Result<u32, String> {
        let n: i64 = v
            .trim()
            .parse()
            .map_err(|_| format!("{v:?} is not a whole number of pixels"))?;
        let max = ikchain::MAX_SIDE;
        if !(1..=i64::from(max)).contains(&n) {
            return Err(format!("{n} must be between 1 and {max}"));
        }
        Ok(n as u32)
    };
    Ok((dim(w)?, dim(h)?))
}

fn parse_range(s: &str) -> Result<(u64, u64), String> {
    let (a, b) = s
        .split_once("..")
        .ok_or_else(|| format!("expected A..B like 0..100, got {s:?}"))?;
    let frame = |v: &str| -> Result<u64, String> {
        v.trim()
            .parse()
            .map_err(|_| format!("{v:?} is not a frame number (a whole number >= 0)"))
    };
    let (a, b) = (frame(a)?, frame(b)?);
    if a >= b {
        return Err(format!("{a}..{b} is empty (the end is exclusive)"));
    }
    Ok((a, b))
}

/// Skeleton flags shared by every command.
#[derive(Debug, Args, Clone)]
pub struct ChainArgs {
    /// Number of segments (default 5, at most 100000).
    #[arg(long, value_name = "N", allow_hyphen_values = true, value_parser = parse_count)]
    pub segments: Option<usize>,
    /// One length for every segment, pixels (default 100).
    #[arg(long, value_name = "L", conflicts_with = "lengths", allow_hyphen_values = true, value_parser = parse_f64)]
    pub length: Option<f64>,
    /// A length per segment, pixels: L1,L2,...
    #[arg(long, value_name = "L1,L2,...", allow_hyphen_values = true, value_parser = parse_list)]
    pub lengths: Option<::std::vec::Vec<f64>>,
    /// Base point, pixels (default: the window's centre in the window, 0,0 for solve).
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true, value_parser = parse_point)]
    pub base: Option<DVec2>,
    /// Start angles, degrees, each relative to its parent: A1,A2,...
    #[arg(long, value_name = "A1,A2,...", allow_hyphen_values = true, value_parser = parse_list)]
    pub angles: Option<::std::vec::Vec<f64>>,
    /// Joint limits, degrees: MIN:MAX for all joints, or MIN1:MAX1,none,... per joint.
    #[arg(long, value_name = "MIN:MAX[,...]", allow_hyphen_values = true, value_parser = parse_limits)]
    pub limits: Option<LimitList>,
    /// Sliding segments, pixels: MIN:MAX for all segments, or MIN1:MAX1,none,... per
    /// segment; a sliding segment's length is solved within its range (its given length is
    /// its start length and must lie in it).
    #[arg(long, value_name = "MIN:MAX[,...]", allow_hyphen_values = true, value_parser = parse_limits)]
    pub slides: Option<LimitList>,
    /// The rest pose that --rest-weight pulls toward, degrees, relative, in the order of
    /// angles_deg: A1,A2,... (default: the start angles).
    #[arg(long, value_name = "A1,A2,...", allow_hyphen_values = true, value_parser = parse_list)]
    pub rest: Option<::std::vec::Vec<f64>>,
    /// Stiffness >= 0: one for all joints, or S1,S2,... per joint.
    #[arg(long, value_name = "S[,...]", allow_hyphen_values = true, value_parser = parse_list)]
    pub stiffness: Option<::std::vec::Vec<f64>>,
    /// Read chain and solver fields from a TOML file ([chain], [solver]); flags override it.
    #[arg(long, value_name = "FILE.toml")]
    pub chain: Option<PathBuf>,
    #[command(flatten)]
    pub world: WorldArgs,
}

/// Solver flags shared by every command.
#[derive(Debug, Args, Clone)]
pub struct SolverArgs {
    /// Solver.
    #[arg(long, value_enum)]
    pub solver: Option<SolverArg>,
    /// Step rule of the gradient solver: classic (Hugo Elias's listing) or default.
    #[arg(long, value_enum)]
    pub mode: Option<ModeArg>,
    /// `d`: stop within this many pixels of the target (default 0.1).
    #[arg(long, value_name = "D", allow_hyphen_values = true, value_parser = parse_f64)]
    pub tolerance: Option<f64>,
    /// `g`: the finite-difference probe, degrees (default 0.5).
    #[arg(long, value_name = "G", allow_hyphen_values = true, value_parser = parse_f64)]
    pub probe: Option<f64>,
    /// Most iterations per solve (default 200, at most 1000000).
    #[arg(long, value_name = "K", allow_hyphen_values = true, value_parser = parse_count)]
    pub max_iterations: Option<usize>,
    /// The genetic algorithm's population: poses per generation (default 32, 4 to 10000).
    #[arg(long, value_name = "P", allow_hyphen_values = true, value_parser = parse_count)]
    pub population: Option<usize>,
    /// Limits only through the penalty, not enforced after every step.
    #[arg(long)]
    pub soft_limits: bool,
    /// How an angle goal's error weighs against a distance, pixels per radian, times the
    /// effector's weight (default: the effector bone's length; above 0, at most 1e6).
    #[arg(long, value_name = "W", allow_hyphen_values = true, value_parser = parse_f64)]
    pub angle_weight: Option<f64>,
    /// An angle goal is met within this many degrees (default 0.1).
    #[arg(long, value_name = "DEG", allow_hyphen_values = true, value_parser = parse_f64)]
    pub angle_tolerance: Option<f64>,
    /// Spine's soft IK: within PX of full extension the target is eased toward the base, so
    /// the chain straightens smoothly (default 0: off; a softness beyond a path's reach acts
    /// as that reach).
    #[arg(long, value_name = "PX", allow_hyphen_values = true, value_parser = parse_f64)]
    pub softness: Option<f64>,
    /// Toward a target beyond the reach, the bones of the effector's path lengthen by one
    /// common factor up to F (F >= 1; default 1: no stretch).
    #[arg(long, value_name = "F", allow_hyphen_values = true, value_parser = parse_f64)]
    pub stretch: Option<f64>,
    /// Pull the joints toward the rest pose (--rest, or the start angles) with this weight, a
    /// secondary goal that never costs reach (default 0: off).
    #[arg(long, value_name = "W", allow_hyphen_values = true, value_parser = parse_f64)]
    pub rest_weight: Option<f64>,
    /// Seeded restarts: a solve that ends off a target that may be reachable starts again
    /// from a pose drawn within the limits, up to N times, and keeps the best (default 0).
    #[arg(long, value_name = "N", allow_hyphen_values = true, value_parser = parse_count)]
    pub restarts: Option<usize>,
}

/// `ikchain solve`.
#[derive(Debug, Args)]
pub struct SolveArgs {
    #[command(flatten)]
    pub chain: ChainArgs,
    #[command(flatten)]
    pub solver: SolverArgs,
    /// A skeleton file (`[skeleton]` with `[[skeleton.bone]]` tables, and `[solver]`) instead
    /// of a chain; the output is then one JSON object per frame with every effector.
    #[arg(long, value_name = "FILE.toml")]
    pub skeleton: Option<PathBuf>,
    /// One target, pixels: `X,Y` for a chain; `NAME=X,Y` for an effector of a skeleton
    /// (repeatable; an effector without one is free). A third number is an angle goal: the
    /// direction of the effector's bone, degrees from +x, clockwise on screen (`X,Y,A`).
    #[arg(long, value_name = "[NAME=]X,Y[,A]", allow_hyphen_values = true, value_parser = parse_target,
          conflicts_with = "targets", required_unless_present = "targets")]
    pub target: Vec<TargetArg>,
    /// A CSV file solved in order, each from the previous result: `x,y` lines for a chain; a
    /// header of `NAME.x,NAME.y` columns for a skeleton (an empty pair: free in that frame).
    #[arg(long, value_name = "FILE.csv")]
    pub targets: Option<PathBuf>,
    /// A pole, pixels: `X,Y` for a chain, `NAME=X,Y` for an effector of a skeleton
    /// (repeatable): among the poses that reach the target, one whose inner joints lie on the
    /// pole's side of the line from the base to the target.
    #[arg(long, value_name = "[NAME=]X,Y", allow_hyphen_values = true, value_parser = parse_named_point)]
    pub pole: Vec<NamedPoint>,
    /// An effector's weight in the skeleton's weighted least squares (repeatable; W > 0).
    #[arg(long, value_name = "NAME=W", allow_hyphen_values = true, value_parser = parse_weight)]
    pub weight: Vec<(String, f64)>,
    /// Also write every iteration of every solve to FILE, one JSON object per line (the pose,
    /// err, the step, and what the solver computed; see docs/watching.md).
    #[arg(long, value_name = "FILE.jsonl")]
    pub iterations: Option<PathBuf>,
    /// Replace an existing --iterations file.
    #[arg(long)]
    pub force: bool,
}

/// A `--target`: a point, or an effector's name and a point, and perhaps an angle goal.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetArg {
    /// The effector (None: the only effector of a chain).
    pub name: Option<String>,
    /// Where, pixels.
    pub point: DVec2,
    /// The direction of the effector's bone, degrees, if given.
    pub angle: Option<f64>,
}

fn parse_target(s: &str) -> Result<TargetArg, String> {
    match s.split_once('=') {
        Some((name, p)) => {
            let name = name.trim();
            if !ikchain::valid_name(name) {
                return Err(format!(
                    "{name:?} is not an effector name ([A-Za-z_][A-Za-z0-9_-]*)"
                ));
            }
            let (point, angle) = parse_goal(p).map_err(|e| format!("{name}: {e}"))?;
            Ok(TargetArg {
                name: Some(name.to_string()),
                point,
                angle,
            })
        }
        None => {
            let (point, angle) = parse_goal(s)?;
            Ok(TargetArg {
                name: None,
                point,
                angle,
            })
        }
    }
}

/// A `--pole`: a point, or an effector's name and a point.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedPoint {
    /// The effector (None: the only effector of a chain).
    pub name: Option<String>,
    /// Where, pixels.
    pub point: DVec2,
}

fn parse_named_point(s: &str) -> Result<NamedPoint, String> {
    let (name, p) = match s.split_once('=') {
        Some((name, p)) => {
            let name = name.trim();
            if !ikchain::valid_name(name) {
                return Err(format!(
                    "{name:?} is not an effector name ([A-Za-z_][A-Za-z0-9_-]*)"
                ));
            }
            (Some(name.to_string()), p)
        }
        None => (None, s),
    };
    let point = parse_point(p).map_err(|e| match &name {
        Some(n) => format!("{n}: {e}"),
        None => e,
    })?;
    Ok(NamedPoint { name, point })
}

/// `X,Y` or `X,Y,A`: a point and perhaps an angle, degrees.
fn parse_goal(s: &str) -> Result<(DVec2, Option<f64>), String> {
    let v = parse_list(s)?;
    match v[..] {
        [_, _] => Ok((parse_point(s)?, None)),
        // Reduced once, exactly, where it is read: any finite number of degrees.
        [x, y, a] => Ok((
            parse_point(&format!("{x},{y}"))?,
            Some(ikchain::wrap_degrees(a)),
        )),
        _ => Err(format!(
            "expected X,Y or X,Y,A (two numbers, or three with an angle in degrees), got {} values",
            v.len()
        )),
    }
}

fn parse_weight(s: &str) -> Result<(String, f64), String> {
    let Some((name, w)) = s.split_once('=') else {
        return Err(format!("expected NAME=W, got {s:?}"));
    };
    let name = name.trim().to_string();
    let w: f64 = w
        .trim()
        .parse()
        .map_err(|_| format!("{name}: {w:?} is not a number"))?;
    ikchain::check_weight(&name, w)?;
    Ok((name, w))
}

pub(super) fn parse_f64(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("{s:?} is not a number"))?;
    if !v.is_finite() {
        return Err(format!("{s:?} is not a finite number"));
    }
    Ok(v)
}

fn parse_list(s: &str) -> Result<Vec<f64>, String> {
    s.split(',')
        .enumerate()
        .map(|(i, p)| parse_f64(p).map_err(|e| format!("entry {}: {e}", i + 1)))
        .collect()
}

fn parse_point(s: &str) -> Result<DVec2, String> {
    let v = parse_list(s)?;
    match v[..] {
        [x, y] if x.abs().max(y.abs()) > ikchain::MAX_COORD => Err(format!(
            "must be at most {} pixels in magnitude (got {},{})",
            ikchain::Num(ikchain::MAX_COORD),
            ikchain::Num(x),
            ikchain::Num(y)
        )),
        [x, y] => Ok(DVec2::new(x, y)),
        _ => Err(format!(
            "expected X,Y (two numbers), got {} values",
            v.len()
        )),
    }
}

pub(super) fn parse_limits(s: &str) -> Result<LimitList, String> {
    s.split(',')
        .enumerate()
        .map(|(i, p)| {
            let p = p.trim();
            if p == "none" || p == "-" {
                return Ok(None);
            }
            let (a, b) = p
                .split_once(':')
                .ok_or_else(|| format!("entry {}: expected MIN:MAX or none, got {p:?}", i + 1))?;
            let a = parse_f64(a).map_err(|e| format!("entry {}: {e}", i + 1))?;
            let b = parse_f64(b).map_err(|e| format!("entry {}: {e}", i + 1))?;
            if a > b {
                return Err(format!("entry {}: min {a} is above max {b}", i + 1));
            }
            Ok(Some((a, b)))
        })
        .collect()
}

impl ChainArgs {
    /// The first chain flag given, as typed (they do not apply to a skeleton).
    pub fn first_given(&self) -> Option<&'static str> {
        [
            (self.segments.is_some(), "--segments"),
            (self.length.is_some(), "--length"),
            (self.lengths.is_some(), "--lengths"),
            (self.base.is_some(), "--base"),
            (self.angles.is_some(), "--angles"),
            (self.limits.is_some(), "--limits"),
            (self.slides.is_some(), "--slides"),
            (self.stiffness.is_some(), "--stiffness"),
            (self.chain.is_some(), "--chain"),
        ]
        .into_iter()
        .find(|g| g.0)
        .map(|g| g.1)
    }

    /// The flags as settings (only those given).
    pub fn settings(&self) -> ChainSettings {
        ChainSettings {
            segments: self.segments.map(|v| Val::flag(v, "--segments")),
            length: self.length.map(|v| Val::flag(v, "--length")),
            lengths: self.lengths.clone().map(|v| Val::flag(v, "--lengths")),
            base: self.base.map(|v| Val::flag(v, "--base")),
            angles: self.angles.clone().map(|v| Val::flag(v, "--angles")),
            angles_rad: None,
            limits: self.limits.clone().map(|v| Val::flag(v, "--limits")),
            limits_rad: None,
            slides: self.slides.clone().map(|v| Val::flag(v, "--slides")),
            rest: self.rest.clone().map(|v| Val::flag(v, "--rest")),
            rest_rad: None,
            stiffness: self.stiffness.clone().map(|v| Val::flag(v, "--stiffness")),
            pole: None,
            obstacles: (!self.world.obstacle.is_empty())
                .then(|| Val::flag(self.world.obstacle.clone(), "--obstacle")),
            self_collision: self
                .world
                .self_collision
                .then(|| Val::flag(true, "--self-collision")),
        }
    }
}

impl SolverArgs {
    /// The flags as settings (only those given).
    pub fn settings(&self) -> SolverSettings {
        SolverSettings {
            solver: self.solver.map(|v| Val::flag(v.into(), "--solver")),
            mode: self.mode.map(|v| Val::flag(v.into(), "--mode")),
            tolerance: self.tolerance.map(|v| Val::flag(v, "--tolerance")),
            probe: self.probe.map(|v| Val::flag(v, "--probe")),
            max_iterations: self
                .max_iterations
                .map(|v| Val::flag(v, "--max-iterations")),
            population: self.population.map(|v| Val::flag(v, "--population")),
            limit_mode: self
                .soft_limits
                .then(|| Val::flag(LimitMode::Soft, "--soft-limits")),
            compare: None,
            angle_weight: self.angle_weight.map(|v| Val::flag(v, "--angle-weight")),
            angle_tolerance: self
                .angle_tolerance
                .map(|v| Val::flag(v, "--angle-tolerance")),
            softness: self.softness.map(|v| Val::flag(v, "--softness")),
            stretch: self.stretch.map(|v| Val::flag(v, "--stretch")),
            rest_weight: self.rest_weight.map(|v| Val::flag(v, "--rest-weight")),
            clearance: None,
            restarts: self.restarts.map(|v| Val::flag(v, "--restarts")),
        }
    }
}
