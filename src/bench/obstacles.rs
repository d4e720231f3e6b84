//! `ikchain bench --random-obstacles N`: the chain of the protocol (10 joints of 90 px by
//! default, base at the origin, straight along +x) among N random circles, every solve from
//! the straight pose. For each target its own circles, of radius 20 to 60 px, centred within
//! the reach and placed so that the straight pose keeps the clearance from them; the target is
//! the tip of a pose reached from straight by a random walk of [`WALK`] small steps, each
//! taken only if the fence proves its motion free, so a free path to the target exists.
//!
//! Per method: success (within the tolerance), mean iterations, median and p99 time, and the
//! iterations that entered an obstacle, counted by the bench from each recorded iteration's
//! pose (its own check, with the standard library's trigonometry), which must be 0. The times
//! come from a solve without recording; the count from the same solve recorded (the two must
//! agree in iterations, or the bench stops with an error).

use std::time::Instant;

use glam::DVec2;
use serde::Serialize;

use super::{BenchConfig, OutputFormat, micros3, percentile, write_rows};
use crate::error::Error;
use crate::model::{Joint, Limits, Obstacle, Skeleton};
use crate::solve::{SolveParams, Solver, SolverKind, SplitMix64, motion_is_free};

/// Steps of the random walk to each target.
pub const WALK: usize = 40;
/// The largest turn of a joint in one step of the walk, radians.
pub const WALK_STEP: f64 = 0.12;
/// Smallest and largest radius of a random circle, pixels.
pub const RADII: (f64, f64) = (20.0, 60.0);
/// Draws per target asked for, at most: a draw whose walk cannot move is drawn again.
pub const DRAWS: usize = 4;
/// Fewest targets the bench measures (or as many as asked, if fewer).
pub const MIN_TARGETS: usize = 10;

/// What the obstacle bench measured: a row per method, and how many targets it drew in how
/// many draws.
#[derive(Debug, Clone)]
pub struct ObstacleRun {
    /// One row per method.
    pub rows: Vec<ObstacleRow>,
    /// Targets drawn (each one a walk could reach).
    pub targets: usize,
    /// Draws it took.
    pub draws: usize,
}

/// One line of the obstacle bench's table.
#[derive(Debug, Clone, Serialize)]
pub struct ObstacleRow {
    /// Solver name.
    pub solver: String,
    /// Circles per target.
    pub obstacles: usize,
    /// Fraction of targets reached within the tolerance, 0 to 1.
    pub success_rate: f64,
    /// Mean iterations per solve.
    pub mean_iterations: f64,
    /// Median time per solve, microseconds.
    pub median_micros: f64,
    /// 99th percentile time per solve, microseconds.
    pub p99_micros: f64,
    /// Iterations whose pose entered an obstacle, over every solve (must be 0).
    pub entered: usize,
    /// Worst final distance, pixels.
    pub worst_error: f64,
}

/// One case: the circles and the target.
#[derive(Debug, Clone)]
pub struct ObstacleCase {
    /// The circles (and any fixed obstacles given, after them).
    pub obstacles: Vec<Obstacle>,
    /// The target.
    pub target: DVec2,
}

/// A number in `[lo, hi)` from the crate's seeded generator.
fn within(rng: &mut SplitMix64, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * rng.unit()
}

/// The straight chain of `cfg` with its limits.
fn chain(cfg: &BenchConfig) -> Result<Skeleton, Error> {
    let limits = match cfg.limits {
        Some((a, b)) => Some(Limits::from_degrees(a, b)?),
        None => None,
    };
    let joint = Joint {
        limits,
        ..Joint::new(cfg.length, 0.0)
    };
    Skeleton::from_joints(DVec2::ZERO, vec![joint; cfg.segments])
}

/// The cases of `cfg` with `count` circles each, besides `fixed` obstacles (see the module
/// docs), from `cfg.seed`, and the draws it took: a draw whose walk could not move the
/// effector past the tolerance is drawn again. Fewer than [`MIN_TARGETS`] (or than asked,
/// if fewer were) is an error naming `--random-obstacles`.
pub fn cases(
    cfg: &BenchConfig,
    count: usize,
    fixed: &[Obstacle],
    clearance: f64,
) -> Result<(Vec<ObstacleCase>, usize), Error> {
    let mut body = chain(cfg)?;
    let reach = body.reach();
    let straight = body.angles();
    body.set_obstacles(fixed.to_vec());
    body.check_free(clearance)?;
    let mut rng = SplitMix64::new(cfg.seed ^ 0x6f62_7374_6163_6c65);
    let mut out = Vec::with_capacity(cfg.targets);
    let start = body.effector();
    let mut draws = 0;
    // A draw whose walk cannot move (circles all round the chain) is no target: it would be
    // met in 0 iterations. Drawn again, up to DRAWS times the targets asked for.
    while out.len() < cfg.targets && draws < DRAWS * cfg.targets {
        draws += 1;
        let mut obstacles = fixed.to_vec();
        let mut tries = 0;
        while obstacles.len() < fixed.len() + count {
            tries += 1;
            if tries > 10_000 {
                return Err(Error::Input(format!(
                    "--random-obstacles {count}: no room for {count} circles that leave the straight chain free"
                )));
            }
            let (r, a) = (
                rng.unit().sqrt() * reach,
                within(&mut rng, -1.0, 1.0) * std::f64::consts::PI,
            );
            let radius = within(&mut rng, RADII.0, RADII.1);
            let c = Obstacle::circle(r * a.cos(), r * a.sin(), radius).map_err(Error::Input)?;
            obstacles.push(c);
            body.set_obstacles(obstacles.clone());
            if body.collision(clearance).is_some() {
                obstacles.pop();
            }
        }
        body.set_obstacles(obstacles.clone());
        let mut pose = straight.clone();
        let mut next = pose.clone();
        for _ in 0..WALK {
            for (c, (n, &p)) in next.iter_mut().zip(&pose).enumerate() {
                let j = &body.joints()[c];
                *n = crate::solve::clamp_joint(j, p + within(&mut rng, -WALK_STEP, WALK_STEP));
            }
            if motion_is_free(&body, &pose, &next, clearance) {
                pose.clone_from(&next);
            }
        }
        let mut walked = body.clone();
        walked.set_angles(&pose)?;
        let target = walked.effector();
        if (target - start).length() > cfg.tolerance {
            out.push(ObstacleCase { obstacles, target });
        }
    }
    let enough = MIN_TARGETS.min(cfg.targets);
    if out.len() < enough {
        return Err(Error::Input(format!(
            "--random-obstacles {count}: the random walk toward a target moved the chain in {} of {draws} draws, too few to measure (at least {enough}); give fewer circles",
            out.len()
        )));
    }
    Ok((out, draws))
}

/// Whether the pose `angles` of `body` enters an obstacle (a gap below the clearance, less a
/// rounding's worth).
fn enters(body: &Skeleton, angles: &[f64], clearance: f64) -> bool {
    let mut b = body.clone();
    b.set_angles(angles).is_err() || b.collision(clearance - 1e-9).is_some()
}

/// Runs the obstacle bench: `count` random circles per target (see the module docs).
pub fn run(
    cfg: &BenchConfig,
    count: usize,
    fixed: &[Obstacle],
    clearance: f64,
) -> Result<ObstacleRun, Error> {
    let params = SolveParams {
        tolerance: cfg.tolerance,
        max_iterations: cfg.max_iterations,
        clearance,
        rest_weight: cfg.rest_weight,
        restarts: cfg.restarts,
        ..SolveParams::default()
    };
    params.validate()?;
    let (list, draws) = cases(cfg, count, fixed, clearance)?;
    let mut straight = chain(cfg)?;
    if cfg.rest_weight > 0.0 {
        straight.rest_from_start();
    }
    let mut rows = Vec::new();
    for &kind in &cfg.solvers {
        let mut solver = Solver::new(kind);
        let mut recorded = Solver::new(kind);
        recorded.set_recording(true);
        let (mut ok, mut entered, mut worst) = (0usize, 0usize, 0.0f64);
        let mut iters = Vec::with_capacity(list.len());
        let mut micros = Vec::with_capacity(list.len());
        for case in &list {
            let mut body = straight.clone();
            body.set_obstacles(case.obstacles.clone());
            let mut timed = body.clone();
            let start = Instant::now();
            let r = solver.solve(&mut timed, case.target, &params)?;
            micros.push(start.elapsed().as_secs_f64() * 1e6);
            iters.push(r.iterations as f64);
            ok += usize::from(r.converged);
            worst = worst.max(r.error);
            let mut again = body.clone();
            let r2 = recorded.solve(&mut again, case.target, &params)?;
            if r2.iterations != r.iterations {
                return Err(Error::Input(format!(
                    "{}: a recorded solve took {} iterations, the timed one {}",
                    kind.name(),
                    r2.iterations,
                    r.iterations
                )));
            }
            entered += (recorded.iterations().iter())
                .filter(|it| enters(&body, &it.angles, clearance))
                .count();
        }
        let mean = iters.iter().sum::<f64>() / iters.len().max(1) as f64;
        micros.sort_by(f64::total_cmp);
        rows.push(ObstacleRow {
            solver: kind.name().into(),
            obstacles: count,
            success_rate: ok as f64 / list.len().max(1) as f64,
            mean_iterations: mean,
            median_micros: micros3(percentile(&micros, 0.5)),
            p99_micros: micros3(percentile(&micros, 0.99)),
            entered,
            worst_error: worst,
        });
    }
    Ok(ObstacleRun {
        rows,
        targets: list.len(),
        draws,
    })
}

/// Writes the rows in `format` (the table with a line saying what was run).
pub fn write(
    run: &ObstacleRun,
    cfg: &BenchConfig,
    count: usize,
    format: OutputFormat,
    out: &mut impl std::io::Write,
) -> std::io::Result<()> {
    let rows = &run.rows;
    if format != OutputFormat::Table {
        return write_rows(rows, format, out);
    }
    // Every target asked for, or how many a walk could reach in how many draws.
    let targets = if run.targets == cfg.targets && run.draws == cfg.targets {
        format!("{} targets", cfg.targets)
    } else {
        format!(
            "{} of {} targets drawn in {} draws (the random walk of the others could not move)",
            run.targets, cfg.targets, run.draws
        )
    };
    writeln!(
        out,
        "{} joints of {} px among {count} random circles (radius {} to {} px) per target, {targets}, seed {}, tolerance {} px{}",
        cfg.segments,
        cfg.length,
        RADII.0,
        RADII.1,
        cfg.seed,
        cfg.tolerance,
        match cfg.limits {
            Some((a, b)) => format!(", limits {a}:{b} degrees"),
            None => String::new(),
        }
    )?;
    writeln!(
        out,
        "{:<w$} {:>8} {:>10} {:>11} {:>10} {:>8} {:>12}",
        "solver",
        "success",
        "mean it",
        "median us",
        "p99 us",
        "entered",
        "worst px",
        w = SolverKind::NAME_WIDTH
    )?;
    for r in rows {
        writeln!(
            out,
            "{:<w$} {:>7.1}% {:>10.1} {:>11.2} {:>10.2} {:>8} {:>12.3e}",
            r.solver,
            100.0 * r.success_rate,
            r.mean_iterations,
            r.median_micros,
            r.p99_micros,
            r.entered,
            r.worst_error,
            w = SolverKind::NAME_WIDTH
        )?;
    }
    Ok(())
}
