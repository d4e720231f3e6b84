//! The page's bench (run in its Web Worker) and its convergence plot.

use super::*;

/// The page's bench, as `ikchain bench`'s reachable set: 10 joints of 90 px, every solve from
/// straight along +x, tolerance 0.001 px, at most 10,000 iterations, `count` targets of the
/// bench's seed 1. Runs solver `SolverKind::ALL[i]` (in the page's Web Worker) and writes its
/// row as JSON into the text: `solver`, `success` (0 to 1), `mean_iterations`, `median_us`
/// (each solve repeated until 2 ms have passed: the worker's clock is coarse), `trace` (the
/// median distance after each iteration over the first 50 targets). 0 for no such solver.
#[unsafe(no_mangle)]
pub extern "C" fn ik_bench_solver(i: u32, count: u32) -> u32 {
    with_page(0, |p| match bench_solver(i, count) {
        Some(json) => {
            p.text = json.into_bytes();
            1
        }
        None => 0,
    })
}

fn bench_solver(i: u32, count: u32) -> Option<String> {
    use ikchain::{Skeleton, SolveParams, Solver};
    const TRACED: usize = 50;
    let &kind = SolverKind::ALL.get(i as usize)?;
    let straight = Skeleton::straight(DVec2::ZERO, 10, 90.0).ok()?;
    let targets = ikchain::protocol::targets(1, count as usize, straight.reach(), 0.1, 0.95);
    let params = SolveParams {
        tolerance: 1e-3,
        max_iterations: 10_000,
        ..SolveParams::default()
    };
    let mut solver = Solver::new(kind);
    let (mut ok, mut iterations) = (0usize, 0usize);
    let mut micros = Vec::with_capacity(targets.len());
    let mut traces: Vec<Vec<f64>> = Vec::new();
    for (k, &t) in targets.iter().enumerate() {
        solver.set_tracing(k < TRACED);
        let mut chain = straight.clone();
        let r = solver.solve(&mut chain, t, &params).ok()?;
        ok += r.converged as usize;
        iterations += r.iterations;
        if k < TRACED {
            let mut tr = vec![(straight.effector() - t).length()];
            tr.extend_from_slice(solver.trace());
            traces.push(tr);
        }
        solver.set_tracing(false);
        // Timed: the same solve repeated until 2 ms have passed.
        let mut reps = 1usize;
        loop {
            let mut chains = vec![straight.clone(); reps];
            let t0 = clock();
            for c in &mut chains {
                let _ = solver.solve(c, t, &params);
            }
            let dt = clock() - t0;
            if dt >= 2e-3 || reps >= 1 << 16 {
                micros.push(dt * 1e6 / reps as f64);
                break;
            }
            reps *= 4;
        }
    }
    let median = middle(&micros).unwrap_or(0.0);
    let longest = traces.iter().map(Vec::len).max().unwrap_or(0);
    let trace: Vec<String> = (0..longest)
        .map(|k| {
            let col: Vec<f64> = traces.iter().map(|t| t[k.min(t.len() - 1)]).collect();
            format!("{}", middle(&col).unwrap_or(0.0))
        })
        .collect();
    let n = targets.len().max(1) as f64;
    Some(format!(
        "{{\"solver\":\"{}\",\"success\":{},\"mean_iterations\":{},\"median_us\":{},\"trace\":[{}]}}",
        kind.name(),
        ok as f64 / n,
        iterations as f64 / n,
        (median * 1000.0).round() / 1000.0,
        trace.join(",")
    ))
}

/// Room for solver `i`'s bench trace of `len` distances (the page writes them in, as the
/// worker gave them); its address.
#[unsafe(no_mangle)]
pub extern "C" fn ik_bench_trace_in(i: u32, len: u32) -> usize {
    with_page(0, |p| {
        let Some(&kind) = SolverKind::ALL.get(i as usize) else {
            return 0;
        };
        p.bench_traces.retain(|(k, _)| *k != kind);
        p.bench_traces.push((kind, vec![0.0; len as usize]));
        p.bench_traces
            .last()
            .map_or(0, |(_, t)| t.as_ptr() as usize)
    })
}

/// Draws the bench's convergence plot of the traces handed in, `w` x `h`, with the renderer
/// and the HUD's font; the address of its RGBA pixels (0 for a bad size).
#[unsafe(no_mangle)]
pub extern "C" fn ik_bench_plot(w: u32, h: u32) -> usize {
    with_page(0, |p| {
        if w == 0 || h == 0 || w > 4096 || h > 4096 {
            return 0;
        }
        p.plot_rgba = vec![0; (w * h * 4) as usize];
        // In the solvers' order.
        let traces: Vec<(SolverKind, Vec<f64>)> = (SolverKind::ALL.iter())
            .filter_map(|k| p.bench_traces.iter().find(|(t, _)| t == k).cloned())
            .collect();
        let longest = traces.iter().map(|(_, t)| t.len()).max().unwrap_or(1);
        match ikchain::render::PixmapMut::from_bytes(&mut p.plot_rgba, w, h) {
            Some(mut pm) => {
                ikchain::render::draw_convergence(&mut pm, &traces, 1e-3, longest.clamp(2, 60) - 1);
                p.plot_rgba.as_ptr() as usize
            }
            None => 0,
        }
    })
}

/// The middle value of `v` (the upper of the two middles for an even count), ranked by the
/// library's one sort; `None` for none.
fn middle(v: &[f64]) -> Option<f64> {
    let mut idx: Vec<usize> = (0..v.len()).collect();
    ikchain::rank_by(&mut idx, v);
    idx.get(v.len() / 2).map(|&k| v[k])
}
