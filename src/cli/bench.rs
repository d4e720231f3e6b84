//! `ikchain bench`: the solvers compared on the FABRIK paper's protocol (chains) or on the
//! plant (skeletons).

use anyhow::anyhow;
use ikchain::SolverKind;

use super::flags::BenchArgs;
use super::{Failure, export_failure, input, stdout_error};

pub(super) fn bench(args: BenchArgs) -> Result<(), Failure> {
    use ikchain::bench::{BenchConfig, run};
    if args.paper {
        let cfg = ikchain::bench::paper::config(args.targets, args.seed);
        check(&cfg)?;
        let rows = ikchain::bench::paper::run(&cfg).map_err(|e| input(anyhow!(e)))?;
        return ikchain::bench::paper::write(
            &rows,
            args.targets,
            args.seed,
            args.format.into(),
            &mut std::io::stdout().lock(),
        )
        .map_err(stdout_error);
    }
    let solvers = if args.solver == "all" {
        SolverKind::ALL.to_vec()
    } else {
        args.solver
            .split(',')
            .map(|s| s.trim().parse::<SolverKind>())
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| input(anyhow!("--solver: {e}")))?
    };
    if let Some((k, s)) = (solvers.iter().enumerate()).find(|(k, s)| solvers[..*k].contains(s)) {
        return Err(input(anyhow!(
            "--solver {}: {} is given twice (name each solver once; solver {} of the list)",
            args.solver,
            s.name(),
            k + 1
        )));
    }
    if let Some(tree) = args.skeleton.map(Into::into) {
        let mut params = ikchain::SolveParams::default();
        if let Some(t) = args.tolerance {
            params.tolerance = t;
        }
        if let Some(m) = args.max_iterations {
            params.max_iterations = m;
        }
        params.restarts = args.restarts.unwrap_or(0);
        params.validate().map_err(|e| match e {
            ikchain::Error::BadParam { name, .. } => {
                input(anyhow!("--{}: {e}", name.replace('_', "-")))
            }
            e => input(anyhow!(e)),
        })?;
        let rows = ikchain::bench::skeleton::run(tree, &solvers, &params)
            .map_err(|e| input(anyhow!(e)))?;
        return ikchain::bench::skeleton::write(
            &rows,
            &params,
            args.format.into(),
            &mut std::io::stdout().lock(),
        )
        .map_err(stdout_error);
    }
    let limits = match &args.limits {
        None => None,
        Some(l) if l.len() == 1 => l[0],
        Some(_) => {
            return Err(input(anyhow!("--limits: give one MIN:MAX for every joint")));
        }
    };
    if args.feasible && args.limits.is_some() && limits.is_none() {
        return Err(input(anyhow!(
            "--limits none: the feasible bench draws its targets within limits; give MIN:MAX (default -60:60)"
        )));
    }
    if let Some(p) = &args.plot
        && p.exists()
        && !args.force
    {
        return Err(input(anyhow!(
            "{} exists; use --force to overwrite it",
            p.display()
        )));
    }
    let mut cfg = BenchConfig {
        segments: args.segments,
        length: args.length,
        targets: args.targets,
        seed: args.seed,
        tolerance: args.tolerance.unwrap_or(0.001),
        solvers,
        limits,
        max_iterations: args.max_iterations.unwrap_or(10_000),
        traces: if args.plot.is_some() && !args.feasible {
            200
        } else {
            0
        },
        ..BenchConfig::default()
    };
    check(&cfg)?;
    let restarts = args.restarts.unwrap_or(if args.feasible {
        ikchain::bench::feasible::DEFAULT_RESTARTS
    } else {
        0
    });
    let asked = ikchain::SolveParams {
        restarts,
        ..ikchain::SolveParams::default()
    };
    asked
        .validate()
        .map_err(|e| input(anyhow!("--restarts: {e}")))?;
    cfg.restarts = restarts;
    if args.feasible {
        return feasible(&args, &cfg);
    }
    if args.world.self_collision {
        return Err(input(anyhow!(
            "--self-collision: the bench's chain is straight and its targets need no fold over itself; give it to solve or the window"
        )));
    }
    let clearance = args.world.clearance.unwrap_or(0.0);
    let rest_weight = args.rest_weight.unwrap_or(0.0);
    let check = ikchain::SolveParams {
        rest_weight,
        ..ikchain::SolveParams::default()
    };
    check
        .validate()
        .map_err(|e| input(anyhow!("--rest-weight: {e}")))?;
    cfg.rest_weight = rest_weight;
    if !(clearance.is_finite() && (0.0..=1e12).contains(&clearance)) {
        return Err(input(anyhow!(
            "--clearance: must be a finite number from 0 to 1e12 pixels (got {clearance})"
        )));
    }
    if let Some(n) = args.random_obstacles {
        if !(1..=1000).contains(&n) {
            return Err(input(anyhow!(
                "--random-obstacles: give 1 to 1000 circles (got {n})"
            )));
        }
        use ikchain::bench::obstacles;
        let run = obstacles::run(&cfg, n, &args.world.obstacle, clearance)
            .map_err(|e| input(anyhow!(e)))?;
        if !matches!(args.format, super::enums::TableArg::Table) && run.targets < cfg.targets {
            eprintln!(
                "ikchain: note: --random-obstacles {n}: {} of {} targets drawn in {} draws (the random walk of the others could not move)",
                run.targets, cfg.targets, run.draws
            );
        }
        return obstacles::write(
            &run,
            &cfg,
            n,
            args.format.into(),
            &mut std::io::stdout().lock(),
        )
        .map_err(stdout_error);
    }
    cfg.obstacles = args.world.obstacle.clone();
    cfg.clearance = clearance;
    let result = run(&cfg).map_err(|e| input(anyhow!(e)))?;
    result
        .write(&cfg, args.format.into(), &mut std::io::stdout().lock())
        .map_err(stdout_error)?;
    if let Some(p) = &args.plot {
        ikchain::bench::plot(&result, cfg.tolerance, p, args.force).map_err(export_failure)?;
        eprintln!("ikchain: wrote {}", p.display());
    }
    Ok(())
}

/// `ikchain bench --feasible`: the table, and with `--plot` the runs without restarts too.
fn feasible(args: &BenchArgs, cfg: &ikchain::bench::BenchConfig) -> Result<(), Failure> {
    use ikchain::bench::feasible;
    let budget_ms = args.budget_ms.unwrap_or(feasible::DEFAULT_BUDGET_MS);
    if !(budget_ms.is_finite() && budget_ms > 0.0 && budget_ms <= 3.6e6) {
        return Err(input(anyhow!(
            "--budget-ms: must be a number of milliseconds above 0 and at most 3600000 (an hour) (got {budget_ms})"
        )));
    }
    let budget = std::time::Duration::from_secs_f64(budget_ms / 1e3);
    let mut rows = feasible::run(cfg, cfg.restarts, budget).map_err(|e| input(anyhow!(e)))?;
    // The plot sets the rates with restarts beside those without: both runs are in the table.
    let plain = match &args.plot {
        Some(_) if cfg.restarts > 0 => {
            Some(feasible::run(cfg, 0, budget).map_err(|e| input(anyhow!(e)))?)
        }
        Some(_) => Some(rows.clone()),
        None => None,
    };
    let with = rows.clone();
    if cfg.restarts > 0
        && let Some(p) = &plain
    {
        rows.extend(p.iter().cloned());
    }
    feasible::write(
        &rows,
        cfg,
        budget_ms,
        args.format.into(),
        &mut std::io::stdout().lock(),
    )
    .map_err(stdout_error)?;
    if let (Some(path), Some(plain)) = (&args.plot, plain) {
        feasible::plot(&with, &plain, cfg, budget_ms, path, args.force).map_err(export_failure)?;
        eprintln!("ikchain: wrote {}", path.display());
    }
    Ok(())
}

/// The settings checked, the library's field names given as the command line's flags.
fn check(cfg: &ikchain::bench::BenchConfig) -> Result<(), Failure> {
    cfg.check()
        .map_err(|e| input(anyhow!("--{}: {}", e.field.replace('_', "-"), e.message)))
}
