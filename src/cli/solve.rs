//! `ikchain solve`: a chain toward one target or a CSV of targets, or a skeleton's effectors
//! toward theirs, through one loop; one JSON object per frame on stdout.

use std::io::Write;
use std::time::Instant;

use anyhow::anyhow;
use ikchain::{Solver, wrap_degrees};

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
    angle: Option<AngleLine>,
    /// With `--stretch`: the factor the path took.
    #[serde(skip_serializing_if = "Option::is_none")]
    stretch: Option<f64>,
    /// When a segment slides: every segment's solved length.
    #[serde(skip_serializing_if = "Option::is_none")]
    lengths: Option<Vec<f64>>,
    #[serde(flatten)]
    outcome: Outcome,
}

/// A chain's angle goal on its line: the goal, the effector bone's direction and their
/// difference, degrees in (-180, 180].
#[derive(serde::Serialize)]
struct AngleLine {
    target_angle_deg: f64,
    effector_angle_deg: f64,
    angle_error_deg: f64,
}

/// An angle in radians as the lines write it: degrees in (-180, 180].
fn degrees(a: f64) -> f64 {
    ikchain::wrap_angle(a).to_degrees()
}

/// What every line ends with: the solve's error, iterations, whether it converged, and its
/// time.
#[derive(serde::Serialize)]
struct Outcome {
    error: f64,
    iterations: usize,
    converged: bool,
    micros: f64,
    /// The restarts used, when restarts are on.
    #[serde(skip_serializing_if = "Option::is_none")]
    restarts: Option<usize>,
}

impl Outcome {
    fn of(r: &ikchain::SolveReport, micros: f64, params: &ikchain::SolveParams) -> Self {
        Self {
            error: r.error,
            iterations: r.iterations,
            converged: r.converged,
            micros: ikchain::bench::micros3(micros),
            restarts: (params.restarts > 0).then_some(r.restarts),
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
    /// A targets CSV (a skeleton's, whose effectors name its columns, or a chain's), checked
    /// whole once and read again frame by frame as they are solved: a file at the input bound
    /// is never all in memory.
    File {
        path: std::path::PathBuf,
        skeleton: Option<Box<ikchain::Skeleton>>,
        frames: usize,
    },
    /// The one frame given by `--target`.
    One(ikchain::script::TargetFrame),
}

impl Frames {
    /// A targets file, read through once now: a bad row is an error before any solve.
    fn file(path: &std::path::Path, body: Option<&ikchain::Skeleton>) -> Result<Self, Failure> {
        let mut rows = ikchain::script::open_target_frames(path, body).map_err(input)?;
        for frame in rows.by_ref() {
            frame.map_err(input)?;
        }
        Ok(Frames::File {
            path: path.to_path_buf(),
            skeleton: body.cloned().map(Box::new),
            frames: rows.frames(),
        })
    }

    /// Calls `each` with every frame in turn (from 0).
    fn each(
        &self,
        mut each: impl FnMut(usize, ikchain::script::TargetFrame) -> Result<(), Failure>,
    ) -> Result<(), Failure> {
        let (path, skeleton, frames) = match self {
            Frames::One(f) => return each(0, f.clone()),
            Frames::File {
                path,
                skeleton,
                frames,
            } => (path, skeleton.as_deref(), *frames),
        };
        let changed = || {
            input(anyhow!(
                "--targets {}: the file changed while it was being solved",
                path.display()
            ))
        };
        let rows = ikchain::script::open_target_frames(path, skeleton).map_err(|_| changed())?;
        let mut k = 0;
        for frame in rows {
            if k == frames {
                return Err(changed());
            }
            each(k, frame.map_err(|_| changed())?)?;
            k += 1;
        }
        if k == frames { Ok(()) } else { Err(changed()) }
    }
}

pub(super) fn solve(args: SolveArgs) -> Result<(), Failure> {
    let mut job = match &args.skeleton {
        Some(path) => skeleton_job(path, &args)?,
        None => chain_job(&args)?,
    };
    // A rest weight without a rest pose pulls toward the start angles of the file or flags.
    if job.params.rest_weight > 0.0 {
        job.body.rest_from_start();
    }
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
        [t] if t.name.is_none() => Some(t),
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
    let (mut body, kind, params) = settings(&args.chain, &args.solver)?;
    super::settings::set_poles(&mut body, &args.pole)?;
    let frames = match (target, &args.targets) {
        (Some(t), _) => Frames::One(ikchain::script::TargetFrame {
            targets: vec![Some(t.point)],
            angles: t.angle.map(|a| vec![Some(a)]).unwrap_or_default(),
        }),
        (None, Some(path)) => Frames::file(path, None)?,
        (None, None) => return Err(input(anyhow!("give --target X,Y or --targets FILE.csv"))),
    };
    Ok(Job {
        body,
        kind,
        params,
        frames,
        named: false,
    })
}

/// Solves every frame in turn, one JSON line each.
fn run(job: Job, args: &SolveArgs) -> Result<(), Failure> {
    super::settings::warn_soft_limits(job.kind, &job.params);
    let mut solver = Solver::new(job.kind);
    super::stop_on_signals();
    let mut trace = IterationFile::create(args, &job.body, job.kind)?;
    solver.set_recording(trace.is_some());
    solver.set_spill(trace.as_ref().map(IterationFile::spill));
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let Job {
        mut body,
        kind: _,
        params,
        frames,
        named,
    } = job;
    frames.each(|k, frame| {
        if ikchain::export::interrupted() {
            return Err(Failure::Interrupted);
        }
        if let Some(t) = &mut trace {
            t.solve(k)?;
        }
        let ikchain::script::TargetFrame { targets, angles } = frame;
        let radians: Vec<Option<f64>> = angles.iter().map(|a| a.map(f64::to_radians)).collect();
        let start = Instant::now();
        let report = solver
            .solve_goals(&mut body, &targets, &radians, &params)
            .map_err(|e| input(anyhow!(e)))?;
        let outcome = Outcome::of(&report, start.elapsed().as_secs_f64() * 1e6, &params);
        if named {
            let line = named_line(&body, &targets, &angles, &report, outcome);
            json_line(&mut out, &line)?;
        } else {
            let degrees: Vec<f64> = body.joints().iter().map(|j| j.angle.to_degrees()).collect();
            let (t, e) = (targets[0].unwrap_or_default(), body.effector());
            let bone = body.effectors()[0].bone;
            let angle = match (angles.first(), report.angle_errors.first()) {
                (Some(&Some(goal)), Some(&Some(off))) => Some(AngleLine {
                    target_angle_deg: wrap_degrees(goal),
                    effector_angle_deg: self::degrees(body.absolute_angle(bone)),
                    angle_error_deg: off.to_degrees(),
                }),
                _ => None,
            };
            let line = SolveLine {
                target: [t.x, t.y],
                angles_deg: &degrees,
                effector: [e.x, e.y],
                angle,
                stretch: report.stretch.first().copied().flatten(),
                lengths: body.slides().then(|| body.lengths()),
                outcome,
            };
            json_line(&mut out, &line)?;
        }
        Ok(())
    })?;
    out.flush().map_err(stdout_error)?;
    IterationFile::finish(trace)
}

#[derive(serde::Serialize)]
pub(super) struct SkeletonLine<'a> {
    targets: ByName<'a, [f64; 2]>,
    angles_deg: Vec<f64>,
    effectors: ByName<'a, [f64; 2]>,
    errors: ByName<'a, f64>,
    /// By effector name, for the effectors with an angle goal (absent without any).
    #[serde(skip_serializing_if = "Option::is_none")]
    target_angles_deg: Option<ByName<'a, f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    effector_angles_deg: Option<ByName<'a, f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    angle_errors_deg: Option<ByName<'a, f64>>,
    /// With `--stretch`: by effector name, the factor each targeted path asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    stretch: Option<ByName<'a, f64>>,
    /// When a bone slides: every bone's solved length, in the order of `angles_deg`.
    #[serde(skip_serializing_if = "Option::is_none")]
    lengths: Option<Vec<f64>>,
    #[serde(flatten)]
    outcome: Outcome,
}

/// Values by effector name, a JSON object in the order given (the names borrowed: a line
/// per frame clones none).
pub(super) struct ByName<'a, T>(Vec<(&'a str, T)>);

impl<T> Default for ByName<'_, T> {
    fn default() -> Self {
        Self(Vec::new())
    }
}

impl<T: serde::Serialize> serde::Serialize for ByName<'_, T> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_map(self.0.iter().map(|(k, v)| (k, v)))
    }
}

/// `ikchain solve --skeleton FILE`: the skeleton of the file, its effectors' targets by name.
fn skeleton_job(path: &std::path::Path, args: &SolveArgs) -> Result<Job, Failure> {
    use ikchain::script::skeleton::read_skeleton_anywhere;
    if let Some(flag) = args.chain.first_given() {
        return Err(input(anyhow!(
            "{flag} does not apply to --skeleton (bones, base and limits are in the skeleton file)"
        )));
    }
    // Any file that holds a skeleton: a skeleton file, or a script of one (its [canvas] and
    // paths are not read here; a note says so).
    let (mut sk, file_solver, _) =
        read_skeleton_anywhere(path, ikchain::DVec2::ZERO).map_err(input)?;
    let script = ikchain::settings::read_input(path, "skeleton file").is_ok_and(|t| {
        matches!(
            ikchain::script::kind_of(&t),
            ikchain::script::FileKind::Script { .. }
        )
    });
    if script {
        eprintln!(
            "ikchain: note: {} is a script: its [skeleton] and [solver] are solved, its [canvas] and [[path]] tables ignored",
            path.display()
        );
    }
    let ss = (args.chain.world).overlay(file_solver.overlaid(args.solver.settings()));
    let params = ss.params().map_err(input)?;
    args.chain.world.set_on(&mut sk);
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
    super::settings::set_poles(&mut sk, &args.pole)?;
    super::settings::set_rest(&mut sk, args.chain.rest.as_deref())?;
    let frames = match &args.targets {
        Some(csv) => Frames::file(csv, Some(&sk))?,
        None => {
            let mut row = vec![None; sk.effectors().len()];
            let mut angles = Vec::new();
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
                if let Some(a) = t.angle {
                    angles.resize(row.len(), None);
                    angles[e] = Some(a);
                }
            }
            Frames::One(ikchain::script::TargetFrame {
                targets: row,
                angles,
            })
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
fn named_line<'a>(
    sk: &'a ikchain::Skeleton,
    targets: &[Option<ikchain::DVec2>],
    angles: &[Option<f64>],
    report: &ikchain::SolveReport,
    outcome: Outcome,
) -> SkeletonLine<'a> {
    let pair = |p: ikchain::DVec2| [p.x, p.y];
    let tips = sk.effector_positions();
    let (mut t_map, mut e_map, mut err_map) = <(ByName<_>, ByName<_>, ByName<_>)>::default();
    let any_angle = angles.iter().any(Option::is_some);
    let (mut ta, mut ea, mut aerr) = <(ByName<_>, ByName<_>, ByName<_>)>::default();
    let mut stretch = ByName::default();
    for &e in sk.user_order() {
        let eff = &sk.effectors()[e];
        let name = eff.name.as_str();
        if let (Some(&Some(goal)), Some(&Some(off))) = (angles.get(e), report.angle_errors.get(e)) {
            ta.0.push((name, wrap_degrees(goal)));
            ea.0.push((name, degrees(sk.absolute_angle(eff.bone))));
            aerr.0.push((name, off.to_degrees()));
        }
        if let Some(t) = targets[e] {
            t_map.0.push((name, pair(t)));
        }
        e_map.0.push((name, pair(tips[e])));
        if let Some(&Some(f)) = report.stretch.get(e) {
            stretch.0.push((name, f));
        }
        if let Some(d) = report.errors[e] {
            err_map.0.push((name, d));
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
        target_angles_deg: any_angle.then_some(ta),
        effector_angles_deg: any_angle.then_some(ea),
        angle_errors_deg: any_angle.then_some(aerr),
        stretch: (!report.stretch.is_empty()).then_some(stretch),
        lengths: sk.slides().then(|| sk.lengths_in_file_order()),
        outcome,
    }
}
