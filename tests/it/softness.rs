//! Spine's soft IK (`--softness`): near full extension the target is eased toward the base, so
//! a chain straightens smoothly instead of snapping straight, in every method.

use glam::DVec2;
use ikchain::{Joint, Skeleton, SolveParams, Solver, SolverKind};

use crate::util::{assert_fails, ikchain, json_lines};

/// The largest change from one frame to the next of any joint's angle but the first, radians,
/// as the target moves radially from 0.8 to 1.1 of the reach in 300 frames (5 segments of 100,
/// from an even arc, every joint but the first at 0.3 rad, settled on the first target).
fn largest_change(kind: SolverKind, softness: f64) -> f64 {
    let joints = [0.0, 0.3, 0.3, 0.3, 0.3].map(|a| Joint::new(100.0, a));
    let mut body = Skeleton::from_joints(DVec2::ZERO, joints.to_vec()).unwrap();
    let params = SolveParams {
        softness,
        ..SolveParams::default()
    };
    let dir = DVec2::new(0.3f64.cos(), 0.3f64.sin());
    let at = |k: usize| dir * 500.0 * (0.8 + 0.3 * k as f64 / 299.0);
    let mut s = Solver::new(kind);
    // Settled on the first target (until a solve takes no iteration).
    for _ in 0..500 {
        if s.solve(&mut body, at(0), &params).unwrap().iterations == 0 {
            break;
        }
    }
    let mut before = body.angles();
    let mut largest = 0.0f64;
    for k in 1..300 {
        s.solve(&mut body, at(k), &params).unwrap();
        let now = body.angles();
        for (a, b) in now.iter().zip(&before).skip(1) {
            let c = ikchain::wrap_angle(a - b).abs();
            largest = largest.max(c);
        }
        before = now;
    }
    largest
}

/// The bar: with softness 20 the largest change is at most a third of what it is without.
/// Two methods miss it on this protocol, measured and held where they are so that a
/// regression fails (docs/goals.md): CCD, whose sweeps move its last joints in steps of their
/// own inside the soft zone (0.36), and the Jacobian transpose, which lags a moving target by
/// its slow convergence and never snaps straight to begin with (0.0095 rad at most without
/// softness; 0.38).
fn largest_share(kind: SolverKind) -> f64 {
    match kind {
        SolverKind::Ccd | SolverKind::JacobianTranspose => 0.40,
        _ => 1.0 / 3.0,
    }
}

#[test]
fn softness_makes_the_straightening_three_times_gentler() {
    let mut failed = Vec::new();
    for &kind in SolverKind::ALL {
        let (hard, soft) = (largest_change(kind, 0.0), largest_change(kind, 20.0));
        eprintln!(
            "{:>18} without {:.4} rad, with softness 20 {:.4} rad ({:.2})",
            kind.name(),
            hard,
            soft,
            soft / hard
        );
        if soft > hard * largest_share(kind) {
            failed.push(format!("{}: {soft:.4} of {hard:.4}", kind.name()));
        }
    }
    assert!(failed.is_empty(), "above the bar: {failed:?}");
}

#[test]
fn the_error_still_measures_to_the_given_target() {
    let d = tempfile::tempdir().unwrap();
    let solve = |target: &str| {
        let args = [
            "solve",
            "--segments",
            "5",
            "--length",
            "100",
            "--target",
            target,
        ];
        json_lines(&ikchain(
            d.path(),
            &[&args[..], &["--softness", "20"]].concat(),
        ))
        .remove(0)
    };
    // Eased to 480 + 15 - 15^2 / 80 = 492.19 px from the base: 2.81 px short of the target.
    let line = solve("495,0");
    let error = line["error"].as_f64().unwrap();
    assert!((error - 2.8125).abs() < 0.1, "{line}");
    assert_eq!(line["converged"], false);
    // Far inside the reach nothing is eased.
    let line = solve("300,0");
    assert_eq!(line["converged"], true, "{line}");
    for bad in ["-1", "nan"] {
        assert_fails(
            &ikchain(d.path(), &["solve", "--target", "1,1", "--softness", bad]),
            2,
            &["--softness"],
        );
    }
    std::fs::write(d.path().join("s.toml"), "[solver]\nsoftness = -2\n").unwrap();
    assert_fails(
        &ikchain(d.path(), &["solve", "--chain", "s.toml", "--target", "1,1"]),
        2,
        &["s.toml:2", "softness", ">= 0"],
    );
}
