//! `ikchain bench --paper`: the FABRIK paper's Table 1 (Aristidou and Lasenby 2011, reachable
//! targets of a 10-joint chain, MATLAB on a 2.2 GHz Pentium) row by row, beside the solver of
//! ours that stands for each method, measured now on our protocol ([`super::run`]): its mean
//! iterations on the reachable set and its median time relative to our FABRIK's (absolute
//! milliseconds of 2011 compare to nothing).
//!
//! The paper's numbers are written as the paper gives them: mean iterations, milliseconds per
//! iteration and in total (its Jacobian rows' totals are given in seconds, here in
//! milliseconds). The timing columns were taken from a transcription of Table 1 (a report
//! citing the paper, found in a public repository), which gives the iterations exactly as the
//! paper does and whose columns agree with each other: iterations times milliseconds per
//! iteration is the total within its rounding, on every row.

use serde::Serialize;

use super::{BenchConfig, OutputFormat};
use crate::error::Error;
use crate::solve::SolverKind;

/// One row of Table 1 and ours beside it.
#[derive(Debug, Clone, Serialize)]
pub struct PaperRow {
    /// The paper's method.
    pub paper_method: &'static str,
    /// The paper's mean iterations.
    pub paper_iterations: f64,
    /// The paper's milliseconds per iteration.
    pub paper_ms_per_iteration: f64,
    /// The paper's milliseconds per solve, in total.
    pub paper_ms_total: f64,
    /// Our solver that stands for the method.
    pub solver: &'static str,
    /// Its mean iterations on our reachable set.
    pub mean_iterations: f64,
    /// Its median time per solve over our FABRIK's.
    pub time_vs_fabrik: f64,
}

/// One method of Table 1: its name, the paper's mean iterations, milliseconds per iteration
/// and in total, and our solver for it.
pub struct PaperMethod {
    /// The paper's name for it.
    pub method: &'static str,
    /// Mean iterations.
    pub iterations: f64,
    /// Milliseconds per iteration.
    pub ms_per_iteration: f64,
    /// Milliseconds per solve.
    pub ms_total: f64,
    /// Ours.
    pub solver: SolverKind,
}

const fn row(
    method: &'static str,
    iterations: f64,
    ms_per_iteration: f64,
    ms_total: f64,
    solver: SolverKind,
) -> PaperMethod {
    PaperMethod {
        method,
        iterations,
        ms_per_iteration,
        ms_total,
        solver,
    }
}

/// Table 1, row by row, and ours for each.
pub const TABLE_1: [PaperMethod; 5] = [
    row("FABRIK", 15.5, 0.86, 13.3, SolverKind::Fabrik),
    row("CCD", 26.3, 4.69, 123.6, SolverKind::Ccd),
    row(
        "Jacobian transpose",
        1311.2,
        9.90,
        12990.0,
        SolverKind::JacobianTranspose,
    ),
    row("DLS", 998.6, 10.49, 10480.0, SolverKind::Dls),
    row("SVD-DLS", 808.8, 11.50, 9300.0, SolverKind::Sdls),
];

/// The protocol for Table 1: our five solvers, `targets` per set from `seed`, the other settings
/// the bench's defaults (check it with [`BenchConfig::check`]).
pub fn config(targets: usize, seed: u64) -> BenchConfig {
    BenchConfig {
        targets,
        seed,
        solvers: TABLE_1.iter().map(|r| r.solver).collect(),
        traces: 0,
        ..BenchConfig::default()
    }
}

/// Runs [`config`]'s protocol and lines our five up with Table 1.
pub fn run(cfg: &BenchConfig) -> Result<Vec<PaperRow>, Error> {
    let result = super::run(cfg)?;
    let reachable = |kind: SolverKind| {
        result
            .rows
            .iter()
            .find(|r| r.solver == kind.name() && r.set == "reachable")
    };
    let fabrik = reachable(SolverKind::Fabrik).map_or(f64::NAN, |r| r.median_micros);
    Ok(TABLE_1
        .iter()
        .map(|paper| {
            let kind = paper.solver;
            let ours = reachable(kind);
            PaperRow {
                paper_method: paper.method,
                paper_iterations: paper.iterations,
                paper_ms_per_iteration: paper.ms_per_iteration,
                paper_ms_total: paper.ms_total,
                solver: kind.name(),
                mean_iterations: ours.map_or(f64::NAN, |r| r.mean_iterations),
                time_vs_fabrik: ours.map_or(f64::NAN, |r| r.median_micros / fabrik),
            }
        })
        .collect())
}

/// Writes the rows in `format`.
pub fn write(
    rows: &[PaperRow],
    targets: usize,
    seed: u64,
    format: OutputFormat,
    out: &mut impl std::io::Write,
) -> std::io::Result<()> {
    if format != OutputFormat::Table {
        return super::write_rows(rows, format, out);
    }
    writeln!(
        out,
        "FABRIK paper, Table 1 (MATLAB, 2.2 GHz Pentium) beside ours: 10 joints of 90 px, \
         {targets} reachable targets, seed {seed}"
    )?;
    writeln!(
        out,
        "{:<19} {:>9} {:>11} {:>9}   {:<w$} {:>9} {:>14}",
        "paper method",
        "paper it",
        "paper ms/it",
        "paper ms",
        "ours",
        "mean it",
        "time vs fabrik",
        w = SolverKind::NAME_WIDTH
    )?;
    for r in rows {
        writeln!(
            out,
            "{:<19} {:>9} {:>11.2} {:>9.1}   {:<w$} {:>9.1} {:>13.2}x",
            r.paper_method,
            r.paper_iterations,
            r.paper_ms_per_iteration,
            r.paper_ms_total,
            r.solver,
            r.mean_iterations,
            r.time_vs_fabrik,
            w = SolverKind::NAME_WIDTH
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The timing columns agree with each other on every row: the range of iterations times
    /// milliseconds per iteration that their rounding allows holds the total (its Jacobian
    /// rows given to 10 ms, as seconds with two decimals), so a mistyped digit shows.
    #[test]
    fn the_papers_columns_agree_within_their_rounding() {
        for r in &TABLE_1 {
            // Iterations with one decimal, milliseconds per iteration with two.
            let (di, dm) = (0.05, 0.005);
            let dt = if r.ms_total >= 1000.0 { 5.0 } else { 0.05 };
            let lo = (r.iterations - di) * (r.ms_per_iteration - dm);
            let hi = (r.iterations + di) * (r.ms_per_iteration + dm);
            assert!(
                r.ms_total + dt >= lo && r.ms_total - dt <= hi,
                "{}: {} x {} is {lo}..{hi}, the total {}",
                r.method,
                r.iterations,
                r.ms_per_iteration,
                r.ms_total
            );
        }
    }
}
