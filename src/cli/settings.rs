//! Skeleton and solver settings from `--chain FILE` overlaid by the flags.

use super::flags::{ChainArgs, NamedPoint, SolverArgs};
use super::{Failure, input};
use anyhow::anyhow;
use ikchain::settings::{ChainSettings, SolverSettings, read_chain_file};
use ikchain::{Skeleton, SolveParams, SolverKind};

/// The settings from `--chain FILE` overlaid by the flags.
pub(super) fn merged(
    chain: &ChainArgs,
    solver: &SolverArgs,
) -> Result<(ChainSettings, SolverSettings), Failure> {
    let (file_chain, file_solver) = match &chain.chain {
        Some(path) => read_chain_file(path).map_err(input)?,
        None => (ChainSettings::default(), SolverSettings::default()),
    };
    Ok((
        file_chain.overlaid(chain.settings()),
        chain.world.overlay(file_solver.overlaid(solver.settings())),
    ))
}

/// Sets each `--pole` on `body`'s effector: by name, or a body's only one without a name. An
/// unknown name, a pole given twice, or an unnamed one on a body of several effectors is an
/// error naming the flag.
pub(super) fn set_poles(body: &mut Skeleton, poles: &[NamedPoint]) -> Result<(), Failure> {
    let mut seen = Vec::new();
    for p in poles {
        let e = match &p.name {
            Some(name) => body.effector_index(name).ok_or_else(|| {
                input(anyhow!(
                    "--pole {name}=...: {name} is no effector (the effectors: {})",
                    ikchain::name_list(&body.effector_names())
                ))
            })?,
            None if body.effectors().len() == 1 => 0,
            None => {
                return Err(input(anyhow!(
                    "--pole X,Y without a name: this skeleton has {} effectors; give --pole NAME=X,Y",
                    body.effectors().len()
                )));
            }
        };
        if seen.contains(&e) {
            return Err(input(anyhow!(
                "--pole {}: given twice for one effector",
                body.effectors()[e].name
            )));
        }
        seen.push(e);
        body.set_pole(e, Some(p.point))
            .map_err(|err| input(anyhow!("--pole: {err}")))?;
    }
    Ok(())
}

/// Sets `--rest` (degrees, in the order of `angles_deg`) as `body`'s rest pose; a list of
/// another length or a non-finite angle is an error naming the flag.
pub(super) fn set_rest(body: &mut Skeleton, rest: Option<&[f64]>) -> Result<(), Failure> {
    let Some(deg) = rest else { return Ok(()) };
    if deg.len() != body.len() {
        return Err(input(anyhow!(
            "--rest: {} rest angles given, but the body has {} joints; give one per joint",
            deg.len(),
            body.len()
        )));
    }
    let rad: Vec<f64> = deg.iter().map(|d| (d % 360.0).to_radians()).collect();
    body.set_rest_pose(&rad)
        .map_err(|e| input(anyhow!("--rest: {e}")))
}

/// The chain, solver kind and parameters from `--chain FILE` overlaid by the flags.
pub(super) fn settings(
    chain: &ChainArgs,
    solver: &SolverArgs,
) -> Result<(Skeleton, SolverKind, SolveParams), Failure> {
    let (cs, ss) = merged(chain, solver)?;
    let built = cs.build().map_err(input)?;
    let params = ss.params().map_err(input)?;
    Ok((built, ss.kind(), params))
}

/// One line on stderr when soft limits are asked of a method that has none (only the
/// gradient's penalty can be soft; every other method keeps its limits hard).
pub(super) fn warn_soft_limits(kind: SolverKind, params: &SolveParams) {
    if params.limits == ikchain::LimitMode::Soft && kind != SolverKind::Gradient {
        eprintln!(
            "ikchain: warning: soft limits are the gradient method's alone; {} keeps the limits hard",
            kind.name()
        );
    }
}
