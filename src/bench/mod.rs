//! The comparison protocol behind `ikchain bench`, after Table 1 of the FABRIK paper as we read
//! it: one chain (10 joints of 90 px by default), base at the origin, every solve from the
//! straight pose, targets drawn from a seed. Reachable targets are uniform in direction and in
//! distance 0.1 to 0.95 of the reach; unreachable ones 1.05 to 2 times the reach.
//!
//! Success: on a reachable target, ending within the tolerance; on an unreachable one, settling
//! (stopping before the iteration limit) with the error within the tolerance of
//! `distance - reach`, i.e. straight and pointing at it.

pub mod feasible;
pub mod obstacles;
pub mod paper;
pub mod skeleton;

use std::time::Instant;

use glam::DVec2;
use serde::Serialize;

use crate::error::Error;
use crate::model::{Joint, Limits, Skeleton};
use crate::solve::{SolveParams, Solver, SolverKind};

/// What to run.
#[derive(Debug, Clone)]
pub struct BenchConfig {
    /// Joints in the chain.
    pub segments: usize,
    /// Length of each, pixels.
    pub length: f64,
    /// Targets per set.
    pub targets: usize,
    /// Seed of the targets.
    pub seed: u64,
    /// Tolerance, pixels.
    pub tolerance: f64,
    /// Solvers to compare.
    pub solvers: Vec<SolverKind>,
    /// The same limits on every joint, degrees.
    pub limits: Option<(f64, f64)>,
    /// Iteration limit per solve.
    pub max_iterations: usize,
    /// Keep per-iteration traces of the first this-many reachable solves (for the plot).
    pub traces: usize,
    /// Obstacles the chain moves among (`--obstacle`; none by default).
    pub obstacles: Vec<crate::model::Obstacle>,
    /// Pixels the bones keep from them.
    pub clearance: f64,
    /// The rest pose's weight (the straight start is the rest pose; 0: off).
    pub rest_weight: f64,
    /// Seeded restarts per solve (0: none).
    pub restarts: usize,
}

impl Default for BenchConfig {
    fn default() -> Self {
        Self {
            segments: 10,
            length: 90.0,
            targets: 1000,
            seed: 1,
            tolerance: 1e-3,
            solvers: SolverKind::ALL.to_vec(),
            limits: None,
            max_iterations: 10_000,
            traces: 200,
            obstacles: Vec::new(),
            clearance: 0.0,
            rest_weight: 0.0,
            restarts: 0,
        }
    }
}

/// A setting of [`BenchConfig`] out of its range: the field (as named in the struct) and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct BadSetting {
    /// The field, as [`BenchConfig`] names it (`segments`, `max_iterations`, ...).
    pub field: &'static str,
    /// What is wrong with its value.
    pub message: String,
}

impl BenchConfig {
    /// Checks every field against the bounds of the `MAX_*` constants: 1 to `MAX_SEGMENTS`
    /// segments, a length > 0 with the reach at most `MAX_COORD`, 1 to `MAX_BENCH_TARGETS`
    /// targets, a finite tolerance >= 0, limits that [`Limits::new`] accepts, at most
    /// `MAX_ITERATIONS` iterations, at least one solver.
    pub fn check(&self) -> Result<(), BadSetting> {
        use crate::limits::{MAX_BENCH_TARGETS, MAX_COORD, MAX_ITERATIONS, MAX_SEGMENTS};
        let bad = |field, message: String| Err(BadSetting { field, message });
        if self.segments == 0 || self.segments > MAX_SEGMENTS {
            return bad(
                "segments",
                format!("must be 1 to {MAX_SEGMENTS} (got {})", self.segments),
            );
        }
        if !(self.length > 0.0 && self.length * self.segments as f64 <= MAX_COORD) {
            return bad(
                "length",
                format!(
                    "must be > 0 with the reach (segments x length) at most {} pixels (got {})",
                    crate::Num(crate::limits::MAX_COORD),
                    crate::Num(self.length)
                ),
            );
        }
        if self.targets == 0 || self.targets > MAX_BENCH_TARGETS {
            return bad(
                "targets",
                format!(
                    "must be 1 to {MAX_BENCH_TARGETS} per set (got {})",
                    self.targets
                ),
            );
        }
        if !(self.tolerance.is_finite() && self.tolerance >= 0.0) {
            return bad(
                "tolerance",
                format!(
                    "must be a finite number >= 0 pixels (got {})",
                    crate::Num(self.tolerance)
                ),
            );
        }
        if let Some((a, b)) = self.limits
            && let Err(e) = Limits::from_degrees(a, b)
        {
            return bad("limits", e.to_string());
        }
        if self.max_iterations > MAX_ITERATIONS {
            return bad(
                "max_iterations",
                format!(
                    "must be at most {MAX_ITERATIONS} (got {})",
                    self.max_iterations
                ),
            );
        }
        if self.solvers.is_empty() {
            return bad("solvers", "name at least one solver".into());
        }
        Ok(())
    }
}

/// How `ikchain bench` prints its rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OutputFormat {
    /// An aligned text table with a heading line.
    #[default]
    Table,
    /// A JSON array of row objects.
    Json,
    /// CSV with a header.
    Csv,
}

/// One line of the table.
#[derive(Debug, Clone, Serialize)]
pub struct BenchRow {
    /// Solver name.
    pub solver: String,
    /// `reachable` or `unreachable`.
    pub set: String,
    /// Fraction of successes, 0 to 1.
    pub success_rate: f64,
    /// Mean iterations per solve.
    pub mean_iterations: f64,
    /// Median iterations per solve.
    pub median_iterations: f64,
    /// Median time per solve, microseconds.
    pub median_micros: f64,
    /// 99th percentile time per solve, microseconds.
    pub p99_micros: f64,
    /// Worst final error, pixels (unreachable: worst excess over `distance - reach`).
    pub worst_error: f64,
}

/// A whole run: the table and, per solver, the median distance after each iteration.
#[derive(Debug, Clone)]
pub struct BenchResult {
    /// One row per solver and set.
    pub rows: Vec<BenchRow>,
    /// Per solver: median over the traced reachable solves of the distance after iteration
    /// k (a finished solve keeps its last distance).
    pub median_traces: Vec<(SolverKind, Vec<f64>)>,
}

pub use crate::protocol::targets;

/// A time in microseconds as every JSON and CSV output writes it: to the nanosecond (at most
/// three decimals; the clock resolves no finer, and `50.013999999999996` helps no one).
pub fn micros3(us: f64) -> f64 {
    (us * 1000.0).round() / 1000.0
}

pub(crate) fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[i]
}

/// Runs the protocol.
pub fn run(cfg: &BenchConfig) -> Result<BenchResult, Error> {
    let limits = match cfg.limits {
        Some((a, b)) => Some(Limits::from_degrees(a, b)?),
        None => None,
    };
    let joint = Joint {
        limits,
        ..Joint::new(cfg.length, 0.0)
    };
    let mut straight = Skeleton::from_joints(DVec2::ZERO, vec![joint; cfg.segments])?;
    straight.set_obstacles(cfg.obstacles.clone());
    straight.check_free(cfg.clearance)?;
    if cfg.rest_weight > 0.0 {
        straight.rest_from_start();
    }
    let reach = straight.reach();
    let params = SolveParams {
        tolerance: cfg.tolerance,
        max_iterations: cfg.max_iterations,
        clearance: cfg.clearance,
        rest_weight: cfg.rest_weight,
        restarts: cfg.restarts,
        ..SolveParams::default()
    };
    params.validate()?;
    let sets = [
        (
            "reachable",
            targets(cfg.seed, cfg.targets, reach, 0.1, 0.95),
        ),
        (
            "unreachable",
            targets(cfg.seed.wrapping_add(1), cfg.targets, reach, 1.05, 2.0),
        ),
    ];
    let mut rows = Vec::new();
    let mut median_traces = Vec::new();
    for &kind in &cfg.solvers {
        let mut solver = Solver::new(kind);
        for (set, list) in &sets {
            let reachable = *set == "reachable";
            let mut iters = Vec::with_capacity(list.len());
            let mut micros = Vec::with_capacity(list.len());
            let mut ok = 0usize;
            let mut worst = 0.0f64;
            let mut traces: Vec<Vec<f64>> = Vec::new();
            for (k, &t) in list.iter().enumerate() {
                let tracing = reachable && k < cfg.traces;
                solver.set_tracing(tracing);
                let mut chain = straight.clone();
                let start = Instant::now();
                let r = solver.solve(&mut chain, t, &params)?;
                micros.push(start.elapsed().as_secs_f64() * 1e6);
                iters.push(r.iterations as f64);
                if tracing {
                    // Iteration 0: the start pose's distance (the straight chain's effector
                    // to the target), not the target's distance from the base.
                    let mut tr = vec![(straight.effector() - t).length()];
                    tr.extend_from_slice(solver.trace());
                    traces.push(tr);
                }
                let (success, err) = if reachable {
                    (r.converged, r.error)
                } else {
                    let excess = r.error - (t.length() - reach);
                    (
                        r.iterations < cfg.max_iterations && excess <= cfg.tolerance,
                        excess,
                    )
                };
                ok += success as usize;
                worst = worst.max(err);
            }
            let mean = iters.iter().sum::<f64>() / iters.len().max(1) as f64;
            iters.sort_by(f64::total_cmp);
            micros.sort_by(f64::total_cmp);
            rows.push(BenchRow {
                solver: kind.name().into(),
                set: set.to_string(),
                success_rate: ok as f64 / list.len().max(1) as f64,
                mean_iterations: mean,
                median_iterations: percentile(&iters, 0.5),
                median_micros: micros3(percentile(&micros, 0.5)),
                p99_micros: micros3(percentile(&micros, 0.99)),
                worst_error: worst,
            });
            if reachable && !traces.is_empty() {
                let longest = traces.iter().map(|t| t.len()).max().unwrap_or(0);
                let mut med = Vec::with_capacity(longest);
                let mut column = Vec::with_capacity(traces.len());
                for k in 0..longest {
                    column.clear();
                    column.extend(traces.iter().map(|t| t[k.min(t.len() - 1)]));
                    column.sort_by(f64::total_cmp);
                    med.push(percentile(&column, 0.5));
                }
                median_traces.push((kind, med));
            }
        }
        solver.set_tracing(false);
    }
    Ok(BenchResult {
        rows,
        median_traces,
    })
}

impl BenchResult {
    /// Writes the rows in `format` (the table with a line saying what was run).
    pub fn write(
        &self,
        cfg: &BenchConfig,
        format: OutputFormat,
        out: &mut impl std::io::Write,
    ) -> std::io::Result<()> {
        match format {
            OutputFormat::Json | OutputFormat::Csv => write_rows(&self.rows, format, out),
            OutputFormat::Table => self.write_table(cfg, out),
        }
    }

    fn write_table(&self, cfg: &BenchConfig, out: &mut impl std::io::Write) -> std::io::Result<()> {
        writeln!(
            out,
            "{} joints of {} px, {} targets per set, seed {}, tolerance {} px{}",
            cfg.segments,
            cfg.length,
            cfg.targets,
            cfg.seed,
            cfg.tolerance,
            match cfg.limits {
                Some((a, b)) => format!(", limits {a}:{b} degrees"),
                None => String::new(),
            }
        )?;
        writeln!(
            out,
            "{:<w$} {:<12} {:>8} {:>10} {:>8} {:>11} {:>10} {:>12}",
            "solver",
            "set",
            "success",
            "mean it",
            "med it",
            "median us",
            "p99 us",
            "worst px",
            w = SolverKind::NAME_WIDTH
        )?;
        for r in &self.rows {
            writeln!(
                out,
                "{:<w$} {:<12} {:>7.1}% {:>10.1} {:>8.0} {:>11.2} {:>10.2} {:>12.3e}",
                r.solver,
                r.set,
                100.0 * r.success_rate,
                r.mean_iterations,
                r.median_iterations,
                r.median_micros,
                r.p99_micros,
                r.worst_error,
                w = SolverKind::NAME_WIDTH
            )?;
        }
        Ok(())
    }
}

/// Rows as a pretty JSON array or as CSV with a header (`format` one of those two).
pub(crate) fn write_rows<T: Serialize>(
    rows: &[T],
    format: OutputFormat,
    out: &mut impl std::io::Write,
) -> std::io::Result<()> {
    if format == OutputFormat::Json {
        serde_json::to_writer_pretty(&mut *out, rows)?;
        return writeln!(out);
    }
    let mut w = csv::Writer::from_writer(&mut *out);
    for r in rows {
        w.serialize(r)?;
    }
    w.flush()
}

/// Draws the median distance against the iteration for each solver (log scale) into a PNG:
/// the one convergence plot ([`crate::render::draw_convergence`], the web page's too), up to
/// where the slowest median has settled (at most 200 iterations).
pub fn plot(
    result: &BenchResult,
    tolerance: f64,
    path: &std::path::Path,
    force: bool,
) -> Result<(), crate::Error> {
    let last = result
        .median_traces
        .iter()
        .map(|(_, t)| {
            let end = *t.last().unwrap_or(&0.0);
            t.iter()
                .position(|v| *v <= end * 1.000_001)
                .unwrap_or(t.len())
        })
        .max()
        .unwrap_or(1)
        .clamp(2, 200);
    let (w, h) = (960u32, 600u32);
    let mut rgba = vec![0u8; (w * h * 4) as usize];
    let mut pm = crate::render::PixmapMut::from_bytes(&mut rgba, w, h)
        .ok_or_else(|| crate::Error::Encode("plot: no pixmap".into()))?;
    crate::render::draw_convergence(&mut pm, &result.median_traces, tolerance, last);
    crate::export::write_png(path, w, h, &rgba, force)
}
