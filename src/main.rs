//! The `ikchain` binary: parse flags, validate them into settings, call the library, and map
//! every failure to one exit-code policy (0 ok, 1 failed while running, 2 bad input).

mod cli;
mod iterations_json;

use std::io::Write;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::anyhow;
use clap::Parser;
use ikchain::config::{ChainSettings, SolverSettings, read_chain_file};
use ikchain::{Chain, SolveParams, Solver, SolverKind};

use cli::{BenchArgs, ChainArgs, Cli, Command, RenderArgs, SolveArgs, SolverArgs, WindowArgs};

/// Why the program stops early.
enum Failure {
    /// The user's input is wrong (exit 2).
    Input(anyhow::Error),
    /// Something failed while doing valid work (exit 1).
    Runtime(anyhow::Error),
    /// Ctrl-C or SIGTERM stopped a render; its temporaries are gone (exit 130).
    Interrupted,
    /// The reader of stdout went away (`ikchain solve ... | head -1`): stop quietly (exit 0).
    StdoutClosed,
}

/// A failure writing to stdout: a closed pipe ends the program quietly.
fn stdout_error(e: std::io::Error) -> Failure {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        Failure::StdoutClosed
    } else {
        Failure::Runtime(anyhow!("writing to stdout: {e}"))
    }
}

/// One JSON object and a newline to stdout; a closed pipe ends the program quietly.
fn json_line(out: &mut impl Write, value: &impl serde::Serialize) -> Result<(), Failure> {
    serde_json::to_writer(&mut *out, value)
        .map_err(|e| match e.io_error_kind() {
            Some(kind) => stdout_error(kind.into()),
            None => Failure::Runtime(e.into()),
        })
        .and_then(|()| writeln!(out).map_err(stdout_error))
}

fn input(e: impl Into<anyhow::Error>) -> Failure {
    Failure::Input(e.into())
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            // clap prints help and version to stdout (exit 0), usage errors to stderr (exit 2).
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    match run(cli) {
        Ok(()) | Err(Failure::StdoutClosed) => ExitCode::SUCCESS,
        Err(Failure::Interrupted) => {
            eprintln!("ikchain: interrupted; nothing was written");
            ExitCode::from(130)
        }
        Err(Failure::Input(e)) => {
            eprintln!("ikchain: error: {e:#}");
            ExitCode::from(2)
        }
        Err(Failure::Runtime(e)) => {
            eprintln!("ikchain: error: {e:#}");
            ExitCode::from(1)
        }
    }
}

fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Some(Command::Solve(args)) => solve(args),
        Some(Command::Render(args)) => render(args),
        Some(Command::Window(args)) => window(args),
        Some(Command::Bench(args)) => bench(args),
        None => window(cli.window),
    }
}

/// The settings from `--chain FILE` overlaid by the flags.
fn merged(
    chain: &ChainArgs,
    solver: &SolverArgs,
) -> Result<(ChainSettings, SolverSettings), Failure> {
    let (file_chain, file_solver) = match &chain.chain {
        Some(path) => read_chain_file(path).map_err(input)?,
        None => (ChainSettings::default(), SolverSettings::default()),
    };
    Ok((
        file_chain.overlaid(chain.settings()),
        file_solver.overlaid(solver.settings()),
    ))
}

/// The chain, solver kind and parameters from `--chain FILE` overlaid by the flags.
fn settings(
    chain: &ChainArgs,
    solver: &SolverArgs,
) -> Result<(Chain, SolverKind, SolveParams), Failure> {
    let (cs, ss) = merged(chain, solver)?;
    let built = cs.build().map_err(input)?;
    let params = ss.params().map_err(input)?;
    Ok((built, ss.kind(), params))
}

/// The window's starting configuration (the base defaults to the canvas centre).
fn app_config(args: &WindowArgs) -> Result<ikchain::app::AppConfig, Failure> {
    let (cs, ss) = merged(&args.chain, &args.solver)?;
    ikchain::app::AppConfig::from_settings(
        cs,
        &ss,
        args.size.unwrap_or((1280, 720)),
        args.out_dir.clone().unwrap_or_else(|| ".".into()),
        !args.no_hud,
        args.compare,
    )
    .map_err(input)
}

/// The window's skeleton, when `--skeleton FILE` is given or `--chain FILE` holds `[skeleton]`.
fn tree_config(args: &WindowArgs) -> Result<Option<ikchain::app::TreeConfig>, Failure> {
    use ikchain::script::skeleton::{has_skeleton_table, read_skeleton_anywhere};
    let path = match (&args.skeleton, &args.chain.chain) {
        (Some(p), _) => p.clone(),
        (None, Some(p)) if has_skeleton_table(p) => p.clone(),
        _ => return Ok(None),
    };
    if let Some(flag) = args.chain.first_given().filter(|f| *f != "--chain") {
        return Err(input(anyhow!(
            "{flag} does not apply to a skeleton (bones, base and limits are in its file)"
        )));
    }
    let canvas = args.size.unwrap_or((1280, 720));
    let centre = ikchain::DVec2::new(canvas.0 as f64 / 2.0, canvas.1 as f64 / 2.0);
    let (skeleton, file_solver) = read_skeleton_anywhere(&path, centre).map_err(input)?;
    let ss = file_solver.overlaid(args.solver.settings());
    let params = ss.params().map_err(input)?;
    // An explicit `effectors` list is kept when bones are added: every leaf otherwise.
    let names = skeleton.effector_names();
    let leaves = (0..skeleton.len())
        .filter(|&c| skeleton.subtree_ends()[c] == c + 1)
        .count();
    let all_leaves = names.len() == leaves
        && skeleton
            .effectors()
            .iter()
            .all(|e| skeleton.subtree_ends()[e.bone] == e.bone + 1);
    Ok(Some(ikchain::app::TreeConfig {
        effectors: (!all_leaves).then_some(names),
        skeleton,
        kind: ss.kind(),
        params,
        canvas,
        out_dir: args.out_dir.clone().unwrap_or_else(|| ".".into()),
        style: ikchain::render::Style {
            hud: !args.no_hud,
            plot: !args.no_hud,
            ..ikchain::render::Style::default()
        },
        compare: args.compare || ss.compare(),
    }))
}

#[cfg(feature = "window")]
fn window(args: WindowArgs) -> Result<(), Failure> {
    if let Some(config) = tree_config(&args)? {
        if !config.out_dir.is_dir() {
            return Err(input(anyhow!(
                "--out-dir {}: not a folder",
                config.out_dir.display()
            )));
        }
        return match ikchain::window::run_skeleton(config, |m| eprintln!("ikchain: {m}")) {
            Ok(Some(Err(e))) => Err(Failure::Runtime(anyhow!(
                "saving the recording failed: {e}"
            ))),
            Ok(_) => Ok(()),
            Err(e) => Err(Failure::Runtime(anyhow!(e))),
        };
    }
    let config = app_config(&args)?;
    if !config.out_dir.is_dir() {
        return Err(input(anyhow!(
            "--out-dir {}: not a folder",
            config.out_dir.display()
        )));
    }
    match ikchain::window::run(config, |m| eprintln!("ikchain: {m}")) {
        Ok(Some(Err(e))) => Err(Failure::Runtime(anyhow!(
            "saving the recording failed: {e}"
        ))),
        Ok(_) => Ok(()),
        Err(e) => Err(Failure::Runtime(anyhow!(e))),
    }
}

#[cfg(not(feature = "window"))]
fn window(args: WindowArgs) -> Result<(), Failure> {
    if tree_config(&args)?.is_none() {
        let _ = app_config(&args)?;
    }
    Err(input(anyhow!(
        "this ikchain was built without the `window` feature; use `ikchain render` or `ikchain solve`"
    )))
}

#[derive(serde::Serialize)]
struct SolveLine<'a> {
    target: [f64; 2],
    angles_deg: &'a [f64],
    effector: [f64; 2],
    error: f64,
    iterations: usize,
    converged: bool,
    micros: f64,
}

fn solve(args: SolveArgs) -> Result<(), Failure> {
    if let Some(path) = &args.skeleton {
        return solve_skeleton(path, &args);
    }
    if let Some(w) = args.weight.first() {
        return Err(input(anyhow!(
            "--weight {}: weights are for the effectors of a --skeleton",
            w.0
        )));
    }
    let target = match &args.target[..] {
        [] => None,
        [t] if t.name.is_none() => Some(t.point),
        [t] => {
            return Err(input(anyhow!(
                "--target {}=...: a chain's one effector has no name; give --target X,Y (or use --skeleton)",
                t.name.as_deref().unwrap_or_default()
            )));
        }
        _ => {
            return Err(input(anyhow!(
                "--target is given {} times; a chain has one effector (use --targets FILE.csv for several frames)",
                args.target.len()
            )));
        }
    };
    let (mut chain, kind, params) = settings(&args.chain, &args.solver)?;
    let targets = match (target, &args.targets) {
        (Some(t), _) => vec![t],
        (None, Some(path)) => ikchain::script::read_targets(path).map_err(input)?,
        (None, None) => return Err(input(anyhow!("give --target X,Y or --targets FILE.csv"))),
    };
    let mut solver = Solver::new(kind);
    let mut trace = IterationFile::create(&args)?;
    solver.set_recording(trace.is_some());
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let mut degrees = Vec::with_capacity(chain.len());
    for (k, target) in targets.into_iter().enumerate() {
        let start = Instant::now();
        let report = solver
            .solve(&mut chain, target, &params)
            .map_err(|e| input(anyhow!(e)))?;
        let micros = start.elapsed().as_secs_f64() * 1e6;
        if let Some(t) = &mut trace {
            t.write(&iterations_json::Body::Chain, k, kind, solver.iterations())?;
        }
        degrees.clear();
        degrees.extend(chain.joints().iter().map(|j| j.angle.to_degrees()));
        let e = chain.effector();
        let line = SolveLine {
            target: [target.x, target.y],
            angles_deg: &degrees,
            effector: [e.x, e.y],
            error: report.error,
            iterations: report.iterations,
            converged: report.converged,
            micros,
        };
        json_line(&mut out, &line)?;
    }
    out.flush().map_err(stdout_error)?;
    IterationFile::finish(trace)
}

/// A failure creating or landing the `--iterations` file, said with the flag.
fn iterations_failure(e: ikchain::Error) -> Failure {
    match export_failure(e) {
        Failure::Input(a) => input(anyhow!("--iterations: {a}")),
        Failure::Runtime(a) => Failure::Runtime(anyhow!("--iterations: {a}")),
        f => f,
    }
}

/// The `--iterations` file being written: a temporary beside it, moved into place when every
/// solve is done (an error on the way leaves no file, and an existing one as it was).
struct IterationFile {
    file: ikchain::export::AtomicFile,
    out: std::io::BufWriter<std::fs::File>,
}

impl IterationFile {
    fn create(args: &SolveArgs) -> Result<Option<Self>, Failure> {
        let Some(path) = &args.iterations else {
            return Ok(None);
        };
        let (file, f) =
            ikchain::export::AtomicFile::create(path, args.force).map_err(iterations_failure)?;
        Ok(Some(Self {
            file,
            out: std::io::BufWriter::new(f),
        }))
    }

    fn write(
        &mut self,
        body: &iterations_json::Body,
        solve: usize,
        kind: SolverKind,
        its: &[ikchain::Iteration],
    ) -> Result<(), Failure> {
        for (i, it) in its.iter().enumerate() {
            let v = iterations_json::iteration(body, solve, i + 1, kind, it);
            serde_json::to_writer(&mut self.out, &v)
                .map_err(std::io::Error::from)
                .and_then(|()| writeln!(self.out))
                .map_err(|e| self.failed(e))?;
        }
        Ok(())
    }

    fn failed(&self, e: std::io::Error) -> Failure {
        Failure::Runtime(anyhow!("--iterations {}: {e}", self.file.path().display()))
    }

    fn finish(this: Option<Self>) -> Result<(), Failure> {
        let Some(mut t) = this else {
            return Ok(());
        };
        t.out.flush().map_err(|e| t.failed(e))?;
        t.out.get_ref().sync_all().map_err(|e| t.failed(e))?;
        t.file.commit().map_err(iterations_failure)
    }
}

#[derive(serde::Serialize)]
struct SkeletonLine<'a> {
    targets: serde_json::Map<String, serde_json::Value>,
    angles_deg: &'a [f64],
    effectors: serde_json::Map<String, serde_json::Value>,
    errors: serde_json::Map<String, serde_json::Value>,
    error: f64,
    iterations: usize,
    converged: bool,
    micros: f64,
}

/// `ikchain solve --skeleton FILE`: one JSON object per frame, effectors in the user's order.
fn solve_skeleton(path: &std::path::Path, args: &SolveArgs) -> Result<(), Failure> {
    use ikchain::script::skeleton::{read_skeleton_file, read_skeleton_targets};
    use serde_json::{Map, Value};
    if let Some(flag) = args.chain.first_given() {
        return Err(input(anyhow!(
            "{flag} does not apply to --skeleton (bones, base and limits are in the skeleton file)"
        )));
    }
    let (mut sk, file_solver) = read_skeleton_file(path).map_err(input)?;
    let ss = file_solver.overlaid(args.solver.settings());
    let params = ss.params().map_err(input)?;
    for (name, w) in &args.weight {
        let e = sk.effector_index(name).ok_or_else(|| {
            input(anyhow!(
                "--weight {name}={w}: {name} is no effector (the effectors: {})",
                sk.effector_names().join(", ")
            ))
        })?;
        sk.set_weight(e, *w).map_err(input)?;
    }
    let frames: Vec<Vec<Option<ikchain::DVec2>>> = match &args.targets {
        Some(csv) => read_skeleton_targets(csv, &sk).map_err(input)?,
        None => {
            let mut row = vec![None; sk.effectors().len()];
            for t in &args.target {
                let e = match &t.name {
                    Some(name) => sk.effector_index(name).ok_or_else(|| {
                        input(anyhow!(
                            "--target {name}=...: {name} is no effector (the effectors: {})",
                            sk.effector_names().join(", ")
                        ))
                    })?,
                    None if sk.effectors().len() == 1 => 0,
                    None => {
                        return Err(input(anyhow!(
                            "--target X,Y without a name: this skeleton has {} effectors; give --target NAME=X,Y",
                            sk.effectors().len()
                        )));
                    }
                };
                if row[e].is_some() {
                    return Err(input(anyhow!(
                        "--target {}: given twice for one effector",
                        sk.effectors()[e].name
                    )));
                }
                row[e] = Some(t.point);
            }
            vec![row]
        }
    };
    let mut solver = ikchain::Solver::new(ss.kind());
    let mut trace = IterationFile::create(args)?;
    solver.set_recording(trace.is_some());
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let pair = |p: ikchain::DVec2| Value::from(vec![p.x, p.y]);
    let order: Vec<usize> = sk.user_order().to_vec();
    for (k, targets) in frames.into_iter().enumerate() {
        let start = Instant::now();
        let report = solver
            .solve_all(&mut sk, &targets, &params)
            .map_err(|e| input(anyhow!(e)))?;
        let micros = start.elapsed().as_secs_f64() * 1e6;
        if let Some(t) = &mut trace {
            let body = iterations_json::Body::skeleton(&sk);
            t.write(&body, k, ss.kind(), solver.iterations())?;
        }
        let tips = sk.effector_positions();
        let (mut t_map, mut e_map, mut err_map) = (Map::new(), Map::new(), Map::new());
        for &e in &order {
            let name = sk.effectors()[e].name.clone();
            if let Some(t) = targets[e] {
                t_map.insert(name.clone(), pair(t));
            }
            e_map.insert(name.clone(), pair(tips[e]));
            if let Some(d) = report.errors[e] {
                err_map.insert(name, Value::from(d));
            }
        }
        let degrees: Vec<f64> = sk
            .angles_in_file_order()
            .iter()
            .map(|a| a.to_degrees())
            .collect();
        let line = SkeletonLine {
            targets: t_map,
            angles_deg: &degrees,
            effectors: e_map,
            errors: err_map,
            error: report.error,
            iterations: report.iterations,
            converged: report.converged,
            micros,
        };
        json_line(&mut out, &line)?;
    }
    out.flush().map_err(stdout_error)?;
    IterationFile::finish(trace)
}

/// An export's failure in the command line's words: the library names its options, the
/// binary names its flags; bad input exits 2, the rest 1.
fn export_failure(e: ikchain::Error) -> Failure {
    use ikchain::Error as E;
    match e {
        E::RenderOption { option, message } => input(anyhow!("--{option}: {message}")),
        E::Exists(p) => input(anyhow!(
            "{} exists; use --force to overwrite it",
            p.display()
        )),
        E::NotEmpty(p) => input(anyhow!(
            "{} is not empty; use --force to write frames into it",
            p.display()
        )),
        E::Appeared(p) => Failure::Runtime(anyhow!(
            "{} appeared while rendering; it was not replaced (use --force to overwrite)",
            p.display()
        )),
        E::Interrupted => Failure::Interrupted,
        e if e.is_bad_input() => input(anyhow!(e)),
        e => Failure::Runtime(anyhow!(e)),
    }
}

fn render(args: RenderArgs) -> Result<(), Failure> {
    use ikchain::export::{RenderOptions, render_script};
    use std::io::IsTerminal;
    let script = ikchain::script::read_script(&args.script).map_err(input)?;
    // Ctrl-C and SIGTERM stop the render between frames; its temporaries are removed.
    let _ = ctrlc::set_handler(ikchain::export::interrupt);
    let opts = RenderOptions {
        output: args.output.clone(),
        format: args.format,
        size: args.size,
        fps: args.fps,
        frames: args.frames,
        trace: args.trace.clone(),
        hud: !args.no_hud,
        force: args.force,
    };
    let bar = if std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new(0);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} frames  {elapsed} elapsed, eta {eta}",
            )
            .expect("valid template"),
        );
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let result = render_script(&script, &opts, |done, total| {
        bar.set_length(total);
        bar.set_position(done);
    });
    bar.finish_and_clear();
    match result {
        Ok(summary) => {
            eprintln!("ikchain: wrote {}: {summary}", args.output.display());
            Ok(())
        }
        Err(e) => Err(export_failure(e)),
    }
}

fn bench(args: BenchArgs) -> Result<(), Failure> {
    use ikchain::bench::{BenchConfig, run};
    let solvers = if args.solver == "all" {
        SolverKind::ALL.to_vec()
    } else {
        args.solver
            .split(',')
            .map(|s| s.trim().parse::<SolverKind>())
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| input(anyhow!("--solver: {e}")))?
    };
    if let Some(tree) = args.skeleton {
        let rows = ikchain::bench::skeleton::run(tree, &solvers).map_err(|e| input(anyhow!(e)))?;
        return ikchain::bench::skeleton::write(&rows, args.format, &mut std::io::stdout().lock())
            .map_err(stdout_error);
    }
    let limits = match &args.limits {
        None => None,
        Some(l) if l.len() == 1 => l[0],
        Some(_) => {
            return Err(input(anyhow!("--limits: give one MIN:MAX for every joint")));
        }
    };
    if let Some(p) = &args.plot
        && p.exists()
        && !args.force
    {
        return Err(input(anyhow!(
            "{} exists; use --force to overwrite it",
            p.display()
        )));
    }
    let cfg = BenchConfig {
        segments: args.segments,
        length: args.length,
        targets: args.targets,
        seed: args.seed,
        tolerance: args.tolerance,
        solvers,
        limits,
        max_iterations: args.max_iterations,
        traces: if args.plot.is_some() { 200 } else { 0 },
    };
    // The library names its fields; the command line names its flags.
    cfg.check()
        .map_err(|e| input(anyhow!("--{}: {}", e.field.replace('_', "-"), e.message)))?;
    let result = run(&cfg).map_err(|e| input(anyhow!(e)))?;
    result
        .write(&cfg, args.format, &mut std::io::stdout().lock())
        .map_err(stdout_error)?;
    if let Some(p) = &args.plot {
        ikchain::bench::plot(&result, cfg.tolerance, p, args.force).map_err(export_failure)?;
        eprintln!("ikchain: wrote {}", p.display());
    }
    Ok(())
}
