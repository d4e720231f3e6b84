//! Skeleton and solver settings from `--chain FILE` overlaid by the flags.

use super::flags::{ChainArgs, SolverArgs};
use super::{Failure, input};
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
        file_solver.overlaid(solver.settings()),
    ))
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
