//! `ikchain bench --feasible`: targets every pose within the limits can be told apart by,
//! after TRAC-IK's benchmark (Beeson and Ames 2015). Each target is the tip of a pose drawn
//! uniformly within the limits (every joint on its own, from the seed), so every target is
//! reachable within them; every solve starts from the middle of the limits; a solve succeeds
//! when it ends within the tolerance inside the time budget. The budget stops the restarts
//! (no restart starts once it has passed, [`crate::Solver::set_deadline`]), so it is the one
//! part of the bench that depends on the machine.
//!
//! Per method: success rate, mean iterations (every run's, restarts' jumps counted), median
//! and p99 time, the mean restarts used and the worst final distance.

use std::time::{Duration, Instant};

use glam::DVec2;
use serde::Serialize;

use super::{BenchConfig, OutputFormat, micros3, percentile, write_rows};
use crate::error::Error;
use crate::model::{Joint, Limits, Skeleton};
use crate::solve::{SolveParams, Solver, SolverKind, SplitMix64};

/// The limits of `--feasible` when `--limits` is not given, degrees.
pub const DEFAULT_LIMITS: (f64, f64) = (-60.0, 60.0);
/// The restarts of `--feasible` when `--restarts` is not given.
pub const DEFAULT_RESTARTS: usize = 8;
/// The time budget of `--feasible` when `--budget-ms` is not given, milliseconds.
pub const DEFAULT_BUDGET_MS: f64 = 5.0;

/// The targets' stream is the seed mixed with this, so that `--seed 1` here draws other
/// numbers than the other benches' seed 1.
const STREAM: u64 = 0x6665_6173_6962_6c65;

/// One line of the feasible bench's table.
#[derive(Debug, Clone, Serialize)]
pub struct FeasibleRow {
    /// Solver name.
    pub solver: String,
    /// The restarts each solve may take.
    pub restarts: usize,
    /// Fraction of targets reached within the tolerance inside the budget, 0 to 1.
    pub success_rate: f64,
    /// Mean iterations per solve.
    pub mean_iterations: f64,
    /// Median time per solve, microseconds.
    pub median_micros: f64,
    /// 99th percentile time per solve, microseconds.
    pub p99_micros: f64,
    /// Mean restarts used per solve.
    pub mean_restarts: f64,
    /// Worst final distance, pixels.
    pub worst_error: f64,
}

/// The bench's limits: `cfg.limits`, or [`DEFAULT_LIMITS`].
fn limits(cfg: &BenchConfig) -> Result<Limits, Error> {
    let (a, b) = cfg.limits.unwrap_or(DEFAULT_LIMITS);
    Limits::from_degrees(a, b)
}

/// The chain of `cfg` with every joint in the middle of its limits, the start of every solve.
pub fn start_chain(cfg: &BenchConfig) -> Result<Skeleton, Error> {
    let l = limits(cfg)?;
    let joint = Joint {
        limits: Some(l),
        ..Joint::new(cfg.length, 0.5 * (l.min + l.max))
    };
    Skeleton::from_joints(DVec2::ZERO, vec![joint; cfg.segments])
}

/// The targets of `cfg`: each the tip of a pose whose every joint is uniform within the
/// limits, from `cfg.seed`.
pub fn targets(cfg: &BenchConfig) -> Result<Vec<DVec2>, Error> {
    let l = limits(cfg)?;
    let mut body = start_chain(cfg)?;
    let mut rng = SplitMix64::new(cfg.seed ^ STREAM);
    let mut pose = vec![0.0; cfg.segments];
    let mut out = Vec::with_capacity(cfg.targets);
    for _ in 0..cfg.targets {
        for a in &mut pose {
            *a = l.clamp(l.min + (l.max - l.min) * rng.unit());
        }
        body.set_angles(&pose)?;
        out.push(body.effector());
    }
    Ok(out)
}

/// Runs the feasible bench with `restarts` per solve and the budget `budget`.
pub fn run(
    cfg: &BenchConfig,
    restarts: usize,
    budget: Duration,
) -> Result<Vec<FeasibleRow>, Error> {
    let params = SolveParams {
        tolerance: cfg.tolerance,
        max_iterations: cfg.max_iterations,
        restarts,
        ..SolveParams::default()
    };
    params.validate()?;
    let list = targets(cfg)?;
    let start = start_chain(cfg)?;
    let mut rows = Vec::new();
    for &kind in &cfg.solvers {
        let mut solver = Solver::new(kind);
        let (mut ok, mut used, mut worst) = (0usize, 0usize, 0.0f64);
        let mut iters = 0usize;
        let mut micros = Vec::with_capacity(list.len());
        for &t in &list {
            let mut body = start.clone();
            let began = Instant::now();
            solver.set_deadline(Some(began + budget));
            let r = solver.solve(&mut body, t, &params)?;
            let took = began.elapsed();
            micros.push(took.as_secs_f64() * 1e6);
            iters += r.iterations;
            used += r.restarts;
            ok += usize::from(r.converged && took <= budget);
            worst = worst.max(r.error);
        }
        let n = list.len().max(1) as f64;
        micros.sort_by(f64::total_cmp);
        rows.push(FeasibleRow {
            solver: kind.name().into(),
            restarts,
            success_rate: ok as f64 / n,
            mean_iterations: iters as f64 / n,
            median_micros: micros3(percentile(&micros, 0.5)),
            p99_micros: micros3(percentile(&micros, 0.99)),
            mean_restarts: used as f64 / n,
            worst_error: worst,
        });
    }
    Ok(rows)
}

/// Writes the rows in `format` (the table with a line saying what was run, and that the
/// budget depends on the machine).
pub fn write(
    rows: &[FeasibleRow],
    cfg: &BenchConfig,
    budget_ms: f64,
    format: OutputFormat,
    out: &mut impl std::io::Write,
) -> std::io::Result<()> {
    if format != OutputFormat::Table {
        return write_rows(rows, format, out);
    }
    let (a, b) = cfg.limits.unwrap_or(DEFAULT_LIMITS);
    writeln!(
        out,
        "{} joints of {} px within {a}:{b} degrees, {} targets each the tip of a pose drawn within the limits, seed {}, from the middle of the limits, tolerance {} px, at most {} iterations per run",
        cfg.segments, cfg.length, cfg.targets, cfg.seed, cfg.tolerance, cfg.max_iterations,
    )?;
    writeln!(
        out,
        "success: within the tolerance inside {budget_ms} ms; the budget stops the restarts, so it is the one part of this table that depends on the machine"
    )?;
    writeln!(
        out,
        "{:<w$} {:>8} {:>8} {:>10} {:>11} {:>10} {:>9} {:>12}",
        "solver",
        "restarts",
        "success",
        "mean it",
        "median us",
        "p99 us",
        "restarts",
        "worst px",
        w = SolverKind::NAME_WIDTH
    )?;
    writeln!(
        out,
        "{:<w$} {:>8} {:>8} {:>10} {:>11} {:>10} {:>9} {:>12}",
        "",
        "allowed",
        "",
        "",
        "",
        "",
        "used",
        "",
        w = SolverKind::NAME_WIDTH
    )?;
    for r in rows {
        writeln!(
            out,
            "{:<w$} {:>8} {:>7.2}% {:>10.1} {:>11.2} {:>10.2} {:>9.3} {:>12.3e}",
            r.solver,
            r.restarts,
            100.0 * r.success_rate,
            r.mean_iterations,
            r.median_micros,
            r.p99_micros,
            r.mean_restarts,
            r.worst_error,
            w = SolverKind::NAME_WIDTH
        )?;
    }
    Ok(())
}

/// Draws the success rate per method with and without restarts into a PNG (`with` and
/// `without` the rows of the two runs, in the same order of solvers).
pub fn plot(
    with: &[FeasibleRow],
    without: &[FeasibleRow],
    cfg: &BenchConfig,
    budget_ms: f64,
    path: &std::path::Path,
    force: bool,
) -> Result<(), Error> {
    let bars: Vec<(SolverKind, f64, f64)> = with
        .iter()
        .zip(without)
        .filter_map(|(a, b)| {
            let kind = a.solver.parse::<SolverKind>().ok()?;
            Some((kind, b.success_rate, a.success_rate))
        })
        .collect();
    let restarts = with.first().map_or(0, |r| r.restarts);
    let (w, h) = (960u32, 600u32);
    let mut rgba = vec![0u8; (w * h * 4) as usize];
    let mut pm = crate::render::PixmapMut::from_bytes(&mut rgba, w, h)
        .ok_or_else(|| Error::Encode("plot: no pixmap".into()))?;
    let (a, b) = cfg.limits.unwrap_or(DEFAULT_LIMITS);
    let title = format!(
        "success within {} px inside {budget_ms} ms: {} targets drawn within {a}:{b} degrees, {} joints of {} px, seed {}",
        cfg.tolerance, cfg.targets, cfg.segments, cfg.length, cfg.seed
    );
    crate::render::draw_success_bars(&mut pm, &bars, restarts, &title);
    crate::export::write_png(path, w, h, &rgba, force)
}
