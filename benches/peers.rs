//! ikchain beside a peer crate, in one process: `k` (openrr's kinematics crate, a
//! dev-dependency of this bench only, never of the library or the binary) and every ikchain
//! solver run the bench's 10-joint protocol on the same reachable targets: 10 revolute joints of
//! 90 (units are k's metres and our pixels alike), every solve from straight along +x,
//! tolerance 1e-3, at most 10,000 iterations; `k`'s `JacobianIkSolver` with
//! `jacobian_multiplier` 1.0 and the position in the plane as its only constraints.
//!
//! Timing: medians per solve over rounds, each round every target once per solver, the solvers
//! interleaved round by round (the machine's drift falls on all alike). `k`'s iterations are
//! found in a separate, untimed pass (the fewest `num_max_try` that succeeds).
//!
//! Run: `cargo bench --bench peers` (`-- --targets N --rounds R` to change the sample: 200
//! targets and 20 rounds by default, 4,000 timed solves per solver).

use std::hint::black_box;
use std::time::Instant;

use ikchain::{DVec2, Skeleton, SolveParams, Solver, SolverKind};
use k::nalgebra as na;
use k::prelude::*;

const JOINTS: usize = 10;
const LENGTH: f64 = 90.0;
const TOLERANCE: f64 = 1e-3;
const MAX_ITERATIONS: usize = 10_000;

fn k_arm() -> k::SerialChain<f64> {
    let z = na::Vector3::z_axis();
    let mut nodes: Vec<k::Node<f64>> = (0..JOINTS)
        .map(|i| {
            k::NodeBuilder::new()
                .name(&format!("j{i}"))
                .joint_type(k::JointType::Rotational { axis: z })
                .translation(na::Translation3::new(
                    if i == 0 { 0.0 } else { LENGTH },
                    0.0,
                    0.0,
                ))
                .into_node()
        })
        .collect();
    nodes.push(
        k::NodeBuilder::new()
            .name("tip")
            .translation(na::Translation3::new(LENGTH, 0.0, 0.0))
            .into_node(),
    );
    for w in nodes.windows(2) {
        w[1].set_parent(&w[0]);
    }
    let chain = k::Chain::from_root(nodes[0].clone());
    let tip = chain.find("tip").expect("the tip node").clone();
    k::SerialChain::from_end(&tip)
}

fn planar() -> k::Constraints {
    k::Constraints {
        position_z: false,
        rotation_x: false,
        rotation_y: false,
        rotation_z: false,
        ..Default::default()
    }
}

fn pose(t: DVec2) -> na::Isometry3<f64> {
    na::Isometry3::translation(t.x, t.y, 0.0)
}

/// Bends `c` toward `t` (one DLS solve), so that the timed forward kinematics is of a pose
/// like the solvers'.
fn bend_toward(c: &mut Skeleton, t: DVec2) {
    let mut s = Solver::new(SolverKind::Dls);
    let _ = s.solve(c, t, &SolveParams::default());
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let flag = |name: &str, default: usize| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .and_then(|v| v.parse().ok())
            .unwrap_or(default)
    };
    let (count, rounds) = (flag("--targets", 200), flag("--rounds", 20));
    let reach = JOINTS as f64 * LENGTH;
    let targets = ikchain::bench::targets(1, count, reach, 0.1, 0.95);
    let straight = Skeleton::straight(DVec2::ZERO, JOINTS, LENGTH).unwrap();
    let params = SolveParams {
        tolerance: TOLERANCE,
        max_iterations: MAX_ITERATIONS,
        ..SolveParams::default()
    };
    let arm = k_arm();
    let constraints = planar();
    let k_solver = k::JacobianIkSolver::new(TOLERANCE, f64::INFINITY, 1.0, MAX_ITERATIONS);

    // Success and iterations, untimed.
    let mut rows: Vec<(String, f64, f64)> = Vec::new();
    for &kind in SolverKind::ALL {
        let mut s = Solver::new(kind);
        let (mut ok, mut its) = (0usize, 0usize);
        for &t in &targets {
            let mut c = straight.clone();
            let r = s.solve(&mut c, t, &params).unwrap();
            ok += r.converged as usize;
            its += r.iterations;
        }
        rows.push((
            kind.name().into(),
            ok as f64 / count as f64,
            its as f64 / count as f64,
        ));
    }
    // k's iterations: the fewest `num_max_try` that succeeds, found by bisection (its loop is
    // deterministic and returns as soon as it is within the tolerance, so success is
    // monotone in `num_max_try`); a failure restores its start pose, so every try is from
    // straight.
    let reaches = |t: DVec2, tries: usize| {
        arm.set_joint_positions(&[0.0; JOINTS]).unwrap();
        k::JacobianIkSolver::new(TOLERANCE, f64::INFINITY, 1.0, tries)
            .solve_with_constraints(&arm, &pose(t), &constraints)
            .is_ok()
    };
    let (mut ok, mut its) = (0usize, 0usize);
    for &t in &targets {
        if !reaches(t, MAX_ITERATIONS) {
            its += MAX_ITERATIONS;
            continue;
        }
        ok += 1;
        let (mut lo, mut hi) = (1usize, MAX_ITERATIONS);
        while lo < hi {
            let mid = (lo + hi) / 2;
            if reaches(t, mid) {
                hi = mid;
            } else {
                lo = mid + 1;
            }
        }
        its += lo;
    }
    let k_row = (
        "k JacobianIkSolver".to_string(),
        ok as f64 / count as f64,
        its as f64 / count as f64,
    );

    // Time, interleaved round by round: each solve's, and its time per iteration; the floor,
    // one forward kinematics of the chain (its ten `sin_cos` and sums, `positions_into`), timed
    // a thousand at once.
    let mut ours: Vec<Vec<f64>> = vec![Vec::new(); SolverKind::ALL.len()];
    let mut per_it: Vec<Vec<f64>> = vec![Vec::new(); SolverKind::ALL.len()];
    let mut floor: Vec<f64> = Vec::new();
    let mut points = Vec::new();
    let mut peer: Vec<f64> = Vec::new();
    let mut solvers: Vec<Solver> = SolverKind::ALL.iter().map(|&k| Solver::new(k)).collect();
    for _ in 0..rounds {
        for (i, s) in solvers.iter_mut().enumerate() {
            for &t in &targets {
                let mut c = straight.clone();
                let start = Instant::now();
                let r = black_box(s.solve(&mut c, t, &params).unwrap());
                let us = start.elapsed().as_secs_f64() * 1e6;
                ours[i].push(us);
                per_it[i].push(us / r.iterations.max(1) as f64);
            }
        }
        for &t in targets.iter().take(8) {
            let mut c = straight.clone();
            bend_toward(&mut c, t);
            let start = Instant::now();
            for _ in 0..1000 {
                black_box(&c).positions_into(&mut points);
                black_box(&points);
            }
            // Nanoseconds per one of the thousand.
            floor.push(start.elapsed().as_secs_f64() * 1e6);
        }
        for &t in &targets {
            arm.set_joint_positions(&[0.0; JOINTS]).unwrap();
            let start = Instant::now();
            let _ = black_box(k_solver.solve_with_constraints(&arm, &pose(t), &constraints));
            peer.push(start.elapsed().as_secs_f64() * 1e6);
        }
    }
    let k_median = median(&mut peer);
    let floor_ns = median(&mut floor);
    println!(
        "{JOINTS} joints of {LENGTH}, {count} reachable targets, tolerance {TOLERANCE}, {rounds} rounds interleaved"
    );
    println!(
        "floor: one forward kinematics of the chain ({JOINTS} sin_cos of the summed angles) {floor_ns:.0} ns"
    );
    println!(
        "{:<20} {:>8} {:>9} {:>11} {:>12} {:>12} {:>8}",
        "solver", "success", "mean it", "median us", "k / this", "ns / it", "floors"
    );
    let mut fastest: Option<(String, f64)> = None;
    for (((name, success, mean_it), times), its) in
        rows.iter().zip(ours.iter_mut()).zip(per_it.iter_mut())
    {
        let m = median(times);
        let per = 1e3 * median(its);
        println!(
            "{:<20} {:>7.1}% {:>9.1} {:>11.2} {:>11.1}x {:>12.0} {:>8.1}",
            name,
            100.0 * success,
            mean_it,
            m,
            k_median / m,
            per,
            per / floor_ns
        );
        if *success >= 1.0 && fastest.as_ref().is_none_or(|f| m < f.1) {
            fastest = Some((name.clone(), m));
        }
    }
    println!(
        "{:<20} {:>7.1}% {:>9.1} {:>11.2} {:>11.1}x",
        k_row.0,
        100.0 * k_row.1,
        k_row.2,
        k_median,
        1.0
    );
    if let Some((name, m)) = fastest {
        println!(
            "fastest of ours at 100% success: {name}, {m:.2} us median, {:.1}x below k's {k_median:.2} us",
            k_median / m
        );
    }
}
