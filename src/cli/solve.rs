//! `ikchain solve`: a chain toward one target or a CSV of targets, or a skeleton's effectors
//! toward theirs, through one loop; one JSON object per frame on stdout.

use std::io::Write;
use std::time::Instant;

use anyhow::anyhow;
use ikchain::Solver;

use super::flags::SolveArgs;
use super::iterations::IterationFile;
use super::settings::settings;
use super::{Failure, input, json_line, stdout_error};

#[derive(serde::Serialize)]
pub(super) struct SolveLine<'a> {
    target: [f64; 2],
    angles_deg: &'a [f64],
    effector: [f64; 2],
    #[serde(flatten)]
    outcome: Outcome,
}

/// What every line ends with: the solve's error, iterations, whether it converged, and its
/// time.
#[derive(serde::Serialize)]
struct Outcome {
    error: f64,
    iterations: usize,
    converged: bool,
    micros: f64,
}

impl Outcome {
    fn of(r: &ikchain::SolveReport, micros: f64) -> Self {
        Self {
            error: r.error,
            iterations: r.iterations,
            converged: r.converged,
            micros: ikchain::bench::micros3(micros),
        }
    }
}

/// What a solve reads: the body, how to solve it, its frames of targets, and which lines it
/// writes (a skeleton file's effectors by name, or a chain's one effector).
struct Job {
    body: ikchain::Skeleton,
    kind: ikchain::SolverKind,
    params: ikchain::SolveParams,
    frames: Frames,
    named: bool,
}

/// The frames of targets, one target per effector in [`ikchain::Skeleton::effectors`] order.
enum Frames {
    /// A chain's one target per frame.
    Points(Vec<ikchain::DVec2>),
    /// A skeleton's targets CSV, kept compact and turned into rows one at a time.
    Rows(ikchain::script::skeleton::SkeletonTargets),
    /// The one frame given by `--target`.
    One(Vec<Option<ikchain::DVec2>>),
}

impl Frames {
    fn len(&self) -> usize {
        match self {
            Frames::Points(p) => p.len(),
            Frames::Rows(r) => r.len(),
            Frames::One(_) => 1,
        }
    }

    fn frame(&self, k: usize) -> Vec<Option<ikchain::DVec2>> {
        match self {
            Frames::Points(p) => vec![Some(p[k])],
            Frames::Rows(r) => r.frame(k),
            Frames::One(row) => row.clone(),
        }
    }
}

pub(super) fn solve(args: SolveArgs) -> Result<(), Failure> {
    let job = match &args.skeleton {
        Some(path) => skeleton_job(path, &args)?,
        None => chain_job(&args)?,
    };
    run(job, &args)
}

/// `ikchain solve` without `--skeleton`: the chain of the flags (or `--chain`), one target.
fn chain_job(args: &SolveArgs) -> Result<Job, Failure> {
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
    let (body, kind, params) = settings(&args.chain, &args.solver)?;
    let points = match (target, &args.targets) {
        (Some(t), _) => vec![t],
        (None, Some(path)) => ikchain::script::read_targets(path).map_err(input)?,
        (None, None) => return Err(input(anyhow!("give --target X,Y or --targets FILE.csv"))),
    };
    Ok(Job {
        body,
        kind,
        params,
        frames: Frames::Points(points),
        named: false,
    })
}

/// Solves every frame in turn, one JSON line each.
fn run(mut job: Job, args: &SolveArgs) -> Result<(), Failure> {
    let mut solver = Solver::new(job.kind);
    super::stop_on_signals();
    let mut trace = IterationFile::create(args, &job.body, job.kind)?;
    solver.set_recording(trace.is_some());
    solver.set_spill(trace.as_ref().map(IterationFile::spill));
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    for k in 0..job.frames.len() {
        if ikchain::export::interrupted() {
            return Err(Failure::Interrupted);
        }
        if let Some(t) = &mut trace {
            t.solve(k)?;
        }
        let targets = job.frames.frame(k);
        let start = Instant::now();
        let report = solver
            .solve_all(&mut job.body, &targets, &job.params)
            .map_err(|e| input(anyhow!(e)))?;
        let outcome = Outcome::of(&report, start.elapsed().as_secs_f64() * 1e6);
        if job.named {
            json_line(&mut out, &named_line(&job.body, &targets, &report, outcome))?;
        } else {
            let degrees: Vec<f64> = job
                .body
                .joints()
                .iter()
                .map(|j| j.angle.to_degrees())
                .collect();
            let (t, e) = (targets[0].unwrap_or_default(), job.body.effector());
            let line = SolveLine {
                target: [t.x, t.y],
                angles_deg: &degrees,
                effector: [e.x, e.y],
                outcome,
            };
            json_line(&mut out, &line)?;
        }
    }
    out.flush().map_err(stdout_error)?;
    IterationFile::finish(trace)
}

#[derive(serde::Serialize)]
pub(super) struct SkeletonLine {
    targets: serde_json::Map<String, serde_json::Value>,
    angles_deg: Vec<f64>,
    effectors: serde_json::Map<String, serde_json::Value>,
    errors: serde_json::Map<String, serde_json::Value>,
    #[serde(flatten)]
    outcome: Outcome,
}

/// `ikchain solve --skeleton FILE`: the skeleton of the file, its effectors' targets by name.
fn skeleton_job(path: &std::path::Path, args: &SolveArgs) -> Result<Job, Failure> {
    use ikchain::script::skeleton::{read_skeleton_file, read_skeleton_targets};
    if let Some(flag) = args.chain.first_given() {
        return Err(input(anyhow!(
            "{flag} does not apply to --skeleton (bones, base and limits are in the skeleton file)"
        )));
    }
    let (mut sk, file_solver) = read_skeleton_file(path).map_err(input)?;
    let ss = file_solver.overlaid(args.solver.settings());
    let params = ss.params().map_err(input)?;
    for (i, (name, w)) in args.weight.iter().enumerate() {
        if args.weight[..i].iter().any(|(n, _)| n == name) {
            return Err(input(anyhow!(
                "--weight {name}={w}: given twice for one effector"
            )));
        }
        let e = sk.effector_index(name).ok_or_else(|| {
            input(anyhow!(
                "--weight {name}={w}: {name} is no effector (the effectors: {})",
                ikchain::name_list(&sk.effector_names())
            ))
        })?;
        sk.set_weight(e, *w).map_err(input)?;
    }
    let frames = match &args.targets {
        Some(csv) => Frames::Rows(read_skeleton_targets(csv, &sk).map_err(input)?),
        None => {
            let mut row = vec![None; sk.effectors().len()];
            for t in &args.target {
                let e = match &t.name {
                    Some(name) => sk.effector_index(name).ok_or_else(|| {
                        input(anyhow!(
                            "--target {name}=...: {name} is no effector (the effectors: {})",
                            ikchain::name_list(&sk.effector_names())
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
            Frames::One(row)
        }
    };
    Ok(Job {
        body: sk,
        kind: ss.kind(),
        params,
        frames,
        named: true,
    })
}

/// A skeleton file's line: targets, effectors and errors by name in the file's order, the
/// angles in the file's bone order.
fn named_line(
    sk: &ikchain::Skeleton,
    targets: &[Option<ikchain::DVec2>],
    report: &ikchain::SolveReport,
    outcome: Outcome,
) -> SkeletonLine {
    use serde_json::{Map, Value};
    let pair = |p: ikchain::DVec2| Value::from(vec![p.x, p.y]);
    let tips = sk.effector_positions();
    let (mut t_map, mut e_map, mut err_map) = (Map::new(), Map::new(), Map::new());
    for &e in sk.user_order() {
        let name = sk.effectors()[e].name.clone();
        if let Some(t) = targets[e] {
            t_map.insert(name.clone(), pair(t));
        }
        e_map.insert(name.clone(), pair(tips[e]));
        if let Some(d) = report.errors[e] {
            err_map.insert(name, Value::from(d));
        }
    }
    let degrees = sk
        .angles_in_file_order()
        .iter()
        .map(|a| a.to_degrees())
        .collect();
    SkeletonLine {
        targets: t_map,
        angles_deg: degrees,
        effectors: e_map,
        errors: err_map,
        outcome,
    }
}
