//! Seeded restarts (`SolveParams::restarts`, `--restarts`, `bench --feasible`): every method
//! leaves a local minimum the limits make, the draws are the same for the same input, the
//! jumps replay, no restart starts toward a target out of reach or after the deadline, and
//! among obstacles every restart's pose is free.

use ikchain::bench::BenchConfig;
use ikchain::bench::feasible;
use ikchain::iterations::Detail;
use ikchain::{DVec2, Joint, Limits, Obstacle, Skeleton, SolveParams, Solver, SolverKind};

use crate::util::{assert_fails, ikchain, json_lines, text};

/// The feasible bench's chain and targets (10 joints of 90 px within -60:60 degrees).
fn bench(targets: usize) -> (Skeleton, Vec<DVec2>) {
    let cfg = BenchConfig {
        targets,
        ..BenchConfig::default()
    };
    (
        feasible::start_chain(&cfg).unwrap(),
        feasible::targets(&cfg).unwrap(),
    )
}

fn params(restarts: usize) -> SolveParams {
    SolveParams {
        tolerance: 1e-3,
        max_iterations: 10_000,
        restarts,
        ..SolveParams::default()
    }
}

/// For every method, each of the first targets it misses without restarts (up to three) is
/// met with 8, within that many restarts; at least five methods miss some target of 300, so
/// the test has something to show.
#[test]
fn every_method_leaves_the_minima_the_limits_make() {
    let (start, targets) = bench(300);
    let mut missing = 0;
    for &kind in SolverKind::ALL {
        let mut solver = Solver::new(kind);
        let missed: Vec<DVec2> = targets
            .iter()
            .copied()
            .filter(|&t| {
                let mut body = start.clone();
                !solver.solve(&mut body, t, &params(0)).unwrap().converged
            })
            .take(3)
            .collect();
        missing += usize::from(!missed.is_empty());
        for t in missed {
            let mut body = start.clone();
            let r = solver.solve(&mut body, t, &params(8)).unwrap();
            assert!(
                r.converged,
                "{}: {t} missed with 8 restarts ({} px)",
                kind.name(),
                r.error
            );
            assert!(
                (1..=8).contains(&r.restarts),
                "{}: {}",
                kind.name(),
                r.restarts
            );
            for (j, a) in body.joints().iter().zip(body.angles()) {
                assert!(j.limits.unwrap().contains(a), "{}: {a} beyond", kind.name());
            }
        }
    }
    assert!(missing >= 5, "only {missing} methods missed a target");
}

/// The same body, target and start give the same pose bit for bit, with recording or
/// without; another start pose draws other restarts.
#[test]
fn the_draws_are_seeded_by_the_target_and_the_start_pose() {
    let (start, targets) = bench(300);
    let mut solver = Solver::new(SolverKind::Ccd);
    let t = *targets
        .iter()
        .find(|&&t| {
            let mut body = start.clone();
            !solver.solve(&mut body, t, &params(0)).unwrap().converged
        })
        .expect("CCD misses one of 300");
    let bits = |b: &Skeleton| b.angles().iter().map(|a| a.to_bits()).collect::<Vec<_>>();
    let mut a = start.clone();
    let ra = solver.solve(&mut a, t, &params(8)).unwrap();
    let mut other = Solver::new(SolverKind::Ccd);
    other.set_recording(true);
    let mut b = start.clone();
    let rb = other.solve(&mut b, t, &params(8)).unwrap();
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(ra, rb);
    // The first restart's drawn pose depends on the start pose.
    let first_draw = |s: &mut Solver| {
        s.iterations()
            .iter()
            .find(|it| matches!(it.detail, Detail::Restart(_)))
            .map(|it| it.angles.clone())
            .expect("a restart")
    };
    let drawn = first_draw(&mut other);
    let mut moved = start.clone();
    let mut angles = moved.angles();
    angles[9] += 1e-3;
    moved.set_angles(&angles).unwrap();
    let r = other.solve(&mut moved, t, &params(8)).unwrap();
    if r.restarts > 0 {
        assert_ne!(
            first_draw(&mut other),
            drawn,
            "the start pose is in the seed"
        );
    }
}

/// The restarts' records: numbered 1, 2, ... in order, each one iteration, and a `back` only
/// as the last record, to a run before it; the steps replay to the final pose.
#[test]
fn restart_records_replay_and_count() {
    let (start, targets) = bench(300);
    let mut seen = 0;
    for kind in [SolverKind::Ccd, SolverKind::Fabrik, SolverKind::Dls] {
        let mut solver = Solver::new(kind);
        solver.set_recording(true);
        for &t in targets.iter().take(100) {
            let mut body = start.clone();
            let r = solver.solve(&mut body, t, &params(3)).unwrap();
            let its = solver.iterations();
            assert_eq!(its.len(), r.iterations);
            let mut a = start.angles();
            let mut numbers = Vec::new();
            for (k, it) in its.iter().enumerate() {
                it.replay(body.joints(), true, &mut a);
                assert_eq!(a, it.angles, "{}: record {}", kind.name(), k + 1);
                if let Detail::Restart(d) = it.detail {
                    if d.back {
                        assert_eq!(k + 1, its.len(), "a back is the last record");
                        assert!(d.restart < r.restarts);
                    } else {
                        numbers.push(d.restart);
                    }
                }
            }
            assert_eq!(a, body.angles());
            assert_eq!(numbers, (1..=r.restarts).collect::<Vec<_>>());
            seen += r.restarts;
        }
    }
    assert!(seen > 0, "no restart in 300 solves");
}

/// Toward a target beyond the reach the chain settles straight: no restart, however many are
/// allowed; nor after the deadline.
#[test]
fn no_restart_out_of_reach_or_after_the_deadline() {
    let (start, targets) = bench(300);
    let mut solver = Solver::new(SolverKind::Ccd);
    for far in [DVec2::new(2000.0, 50.0), DVec2::new(0.0, -901.0)] {
        let mut body = start.clone();
        let r = solver.solve(&mut body, far, &params(8)).unwrap();
        assert_eq!(r.restarts, 0, "toward {far}");
    }
    let missed = *targets
        .iter()
        .find(|&&t| {
            !solver
                .solve(&mut start.clone(), t, &params(0))
                .unwrap()
                .converged
        })
        .unwrap();
    solver.set_deadline(Some(std::time::Instant::now()));
    let r = solver
        .solve(&mut start.clone(), missed, &params(8))
        .unwrap();
    assert_eq!(r.restarts, 0, "the deadline has passed");
    solver.set_deadline(None);
    let r = solver
        .solve(&mut start.clone(), missed, &params(8))
        .unwrap();
    assert!(r.restarts > 0);
}

/// Among obstacles every recorded pose of a solve with restarts is free, the drawn ones too.
#[test]
fn among_obstacles_every_restart_is_free() {
    let limits = Limits::from_degrees(-90.0, 90.0).unwrap();
    let joint = Joint {
        limits: Some(limits),
        ..Joint::new(60.0, 0.0)
    };
    let mut body = Skeleton::from_joints(DVec2::ZERO, vec![joint; 6]).unwrap();
    body.set_obstacles(vec![
        Obstacle::circle(150.0, 90.0, 40.0).unwrap(),
        Obstacle::circle(60.0, -100.0, 30.0).unwrap(),
    ]);
    let mut restarted = 0;
    for kind in [
        SolverKind::Ccd,
        SolverKind::Fabrik,
        SolverKind::PseudoInverse,
    ] {
        let mut solver = Solver::new(kind);
        solver.set_recording(true);
        for t in [
            (150.0, 180.0),
            (-100.0, 200.0),
            (100.0, -200.0),
            (250.0, 60.0),
        ] {
            let mut b = body.clone();
            let r = solver
                .solve(&mut b, DVec2::new(t.0, t.1), &params(6))
                .unwrap();
            restarted += r.restarts;
            for it in solver.iterations() {
                let mut at = body.clone();
                at.set_angles(&it.angles).unwrap();
                assert!(
                    at.collision(-1e-9).is_none(),
                    "{}: {:?}",
                    kind.name(),
                    it.angles
                );
            }
        }
    }
    assert!(restarted > 0, "no solve restarted");
}

/// `solve --restarts N`: the line gains `restarts` (the number used) only with N > 0; a file's
/// `[solver] restarts` does the same; bad values exit 2 naming them.
#[test]
fn solve_lines_say_the_restarts_used() {
    let dir = tempfile::tempdir().unwrap();
    let base = [
        "solve",
        "--segments",
        "10",
        "--length",
        "90",
        "--limits",
        "-60:60",
        "--solver",
        "ccd",
        "--tolerance",
        "0.001",
        "--max-iterations",
        "10000",
        "--target",
        "-500,-300",
    ];
    let with = |extra: &[&str]| {
        let mut a = base.to_vec();
        a.extend_from_slice(extra);
        ikchain(dir.path(), &a)
    };
    let none = json_lines(&with(&[]));
    assert!(none[0].get("restarts").is_none());
    assert_eq!(none[0]["converged"], false);
    let eight = json_lines(&with(&["--restarts", "8"]));
    let used = eight[0]["restarts"].as_u64().unwrap();
    assert!((1..=8).contains(&used), "{used}");
    assert_eq!(eight[0]["converged"], true);
    std::fs::write(
        dir.path().join("c.toml"),
        "[chain]\nsegments = 10\nlength = 90\nlimits = [-60, 60]\n[solver]\nrestarts = 8\n",
    )
    .unwrap();
    let file = with(&["--chain", "c.toml"]);
    assert_eq!(
        json_lines(&file)[0]["restarts"],
        eight[0]["restarts"],
        "{}",
        text(&file.stderr)
    );
    assert_fails(&with(&["--restarts", "-1"]), 2, &["--restarts", "negative"]);
    assert_fails(&with(&["--restarts", "10001"]), 2, &["--restarts", "10000"]);
    std::fs::write(dir.path().join("bad.toml"), "[solver]\nrestarts = -2\n").unwrap();
    assert_fails(
        &with(&["--chain", "bad.toml"]),
        2,
        &["bad.toml:2", "restarts"],
    );
}
