//! Poles: the side an effector's path bends toward, in every method, never at the cost of
//! reach; from flags, files, scripts, the window's `B`, recordings and links.

use glam::DVec2;
use ikchain::app::{Input, Key};
use ikchain::{Joint, Skeleton, SolveParams, Solver, SolverKind};
use proptest::prelude::*;

use crate::util::{Rng, assert_fails, cases, chain, ikchain, json_lines};

/// The signed distance of `p` from the line from `base` through `target` (positive: the side
/// `perp_dot` calls positive).
fn side(base: DVec2, target: DVec2, p: DVec2) -> f64 {
    (target - base).normalize().perp_dot(p - base)
}

/// The mean signed side of the inner joints (every joint but the base's) of a chain.
fn mean_side(body: &Skeleton, target: DVec2) -> f64 {
    let (start, _) = body.bone_positions();
    let inner = &start[1..];
    inner
        .iter()
        .map(|&p| side(body.base(), target, p))
        .sum::<f64>()
        / inner.len() as f64
}

/// `n` reachable targets of a chain of `lengths` based at the origin, each with a pole off the
/// line to it on a random side, and a start pose bent to a random side.
fn cases_for(lengths: &[f64], n: usize, seed: u64) -> Vec<(Skeleton, DVec2, DVec2)> {
    let mut rng = Rng(seed);
    let reach: f64 = lengths.iter().sum();
    (0..n)
        .map(|_| {
            let bend = if rng.next() < 0.5 { 0.6 } else { -0.6 };
            let joints = lengths
                .iter()
                .enumerate()
                .map(|(i, &l)| Joint::new(l, if i == 0 { rng.next() * 6.0 } else { bend }))
                .collect();
            let body = Skeleton::from_joints(DVec2::ZERO, joints).unwrap();
            let a = rng.next() * std::f64::consts::TAU;
            let d = reach * (0.3 + 0.6 * rng.next());
            let target = d * DVec2::new(a.cos(), a.sin());
            let u = target.normalize();
            let off = if rng.next() < 0.5 { 1.0 } else { -1.0 };
            let pole = 0.5 * target + off * 150.0 * u.perp();
            (body, target, pole)
        })
        .collect()
}

/// Solves `body` toward `target` with `pole`, frame after frame (at most 10), as the window.
fn solved(
    kind: SolverKind,
    body: &Skeleton,
    target: DVec2,
    pole: Option<DVec2>,
) -> (Skeleton, bool) {
    solved_in(kind, body, target, pole, 10)
}

/// [`solved`] in at most `frames` solves.
fn solved_in(
    kind: SolverKind,
    body: &Skeleton,
    target: DVec2,
    pole: Option<DVec2>,
    frames: usize,
) -> (Skeleton, bool) {
    let mut body = body.clone();
    body.set_pole(0, pole).unwrap();
    let mut s = Solver::new(kind);
    let mut converged = false;
    for _ in 0..frames {
        converged = s
            .solve(&mut body, target, &SolveParams::default())
            .unwrap()
            .converged;
        if converged {
            break;
        }
    }
    (body, converged)
}

#[test]
fn a_two_segment_elbow_ends_on_the_poles_side_within_the_tolerance_for_every_method() {
    let cases = cases_for(&[100.0, 80.0], 30, 7);
    for &kind in SolverKind::ALL {
        for (k, (body, target, pole)) in cases.iter().enumerate() {
            let (after, converged) = solved(kind, body, *target, Some(*pole));
            let elbow = after.bone_positions().0[1];
            let (want, got) = (
                side(DVec2::ZERO, *target, *pole),
                side(DVec2::ZERO, *target, elbow),
            );
            assert!(
                converged,
                "{} case {k}: not within the tolerance",
                kind.name()
            );
            assert!(
                want * got > 0.0,
                "{} case {k}: elbow on the other side",
                kind.name()
            );
        }
    }
}

#[test]
fn four_segments_bend_toward_the_pole_for_every_method() {
    let cases = cases_for(&[70.0, 60.0, 50.0, 40.0], 100, 11);
    for &kind in SolverKind::ALL {
        let toward = cases
            .iter()
            .filter(|(body, target, pole)| {
                let (after, _) = solved(kind, body, *target, Some(*pole));
                mean_side(&after, *target) * side(DVec2::ZERO, *target, *pole) > 0.0
            })
            .count();
        eprintln!("{:>18} {toward}%", kind.name());
        assert!(toward >= 95, "{}: {toward}% toward the pole", kind.name());
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(60)))]

    /// The same solve with a pole and without: the same distance (a mirror about the line
    /// through the base and the target keeps it), whatever the body, limits and stiffness.
    /// (Per solve: the next one starts from another pose, and with a target out of reach,
    /// limits or stiffness may end elsewhere.)
    #[test]
    fn a_pole_never_costs_reach(
        c in chain(),
        t in (-600.0f64..600.0, -600.0f64..600.0),
        p in (-600.0f64..600.0, -600.0f64..600.0),
        k in 0usize..8,
    ) {
        let kind = SolverKind::ALL[k];
        let target = DVec2::new(t.0, t.1);
        let (with, _) = solved_in(kind, &c, target, Some(DVec2::new(p.0, p.1)), 1);
        let (without, _) = solved_in(kind, &c, target, None, 1);
        let (a, b) = ((with.effector() - target).length(), (without.effector() - target).length());
        prop_assert!(with.angles().iter().all(|a| a.is_finite()));
        prop_assert!(with.joints().iter().all(|j| j.limits.is_none_or(|l| l.contains(j.angle))));
        prop_assert!(a <= b + 1e-9 * c.reach().max(1.0) + 1e-9, "{}: {a} with the pole, {b} without", kind.name());
    }
}

#[test]
fn poles_from_flags_files_and_skeletons() {
    let d = tempfile::tempdir().unwrap();
    let elbow_side = |args: &[&str]| {
        let line = json_lines(&ikchain(d.path(), args)).remove(0);
        let a = line["angles_deg"][0].as_f64().unwrap().to_radians();
        let elbow = 100.0 * DVec2::new(a.cos(), a.sin());
        side(DVec2::ZERO, DVec2::new(150.0, 50.0), elbow).signum()
    };
    let base = [
        "solve",
        "--segments",
        "2",
        "--length",
        "100",
        "--target",
        "150,50",
    ];
    fn with<'a>(base: &[&'a str], extra: &[&'a str]) -> Vec<&'a str> {
        [base, extra].concat()
    }
    assert_eq!(elbow_side(&with(&base, &["--pole", "0,200"])), 1.0);
    assert_eq!(elbow_side(&with(&base, &["--pole", "200,-200"])), -1.0);
    std::fs::write(d.path().join("c.toml"), "[chain]\npole = [0, 200]\n").unwrap();
    assert_eq!(elbow_side(&with(&base, &["--chain", "c.toml"])), 1.0);
    // The flag overrides the file.
    assert_eq!(
        elbow_side(&with(&base, &["--chain", "c.toml", "--pole", "200,-200"])),
        -1.0
    );
    for (args, needles) in [
        (with(&base, &["--pole", "nan,1"]), &["--pole", "finite"][..]),
        (with(&base, &["--pole", "1,2,3"]), &["--pole", "X,Y"][..]),
        (
            with(&base, &["--pole", "foot=1,2"]),
            &["--pole foot=", "no effector"][..],
        ),
    ] {
        assert_fails(&ikchain(d.path(), &args), 2, needles);
    }
    std::fs::write(d.path().join("bad.toml"), "[chain]\npole = [0, nan]\n").unwrap();
    assert_fails(
        &ikchain(d.path(), &with(&base, &["--chain", "bad.toml"])),
        2,
        &["bad.toml:2", "pole"],
    );
    let y = crate::util::root().join("examples/skeletons/y.toml");
    let text = std::fs::read_to_string(&y).unwrap();
    let on_trunk = text.replacen("stiffness = 2 ", "stiffness = 2\npole = [0, 0] ", 1);
    std::fs::write(d.path().join("y.toml"), on_trunk).unwrap();
    assert_fails(
        &ikchain(
            d.path(),
            &["solve", "--skeleton", "y.toml", "--target", "left=1,2"],
        ),
        2,
        &[
            "y.toml:",
            "bone trunk is no effector, so a pole would do nothing",
        ],
    );
    let y = y.to_str().unwrap();
    assert_fails(
        &ikchain(
            d.path(),
            &[
                "solve",
                "--skeleton",
                y,
                "--target",
                "left=1,2",
                "--pole",
                "1,2",
            ],
        ),
        2,
        &["--pole X,Y without a name", "NAME=X,Y"],
    );
    let out = ikchain(
        d.path(),
        &[
            "solve",
            "--skeleton",
            y,
            "--target",
            "left=380,330",
            "--pole",
            "left=300,500",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn b_puts_the_pole_at_the_pointer_and_a_recording_and_a_link_keep_it() {
    let d = tempfile::tempdir().unwrap();
    let mut app = crate::app::app_in(d.path(), 3, 80.0);
    let at = |x: f64, y: f64, keys: Vec<Key>| Input {
        mouse: Some(DVec2::new(x, y)),
        keys,
        ..Input::default()
    };
    app.update(&at(420.0, 400.0, vec![Key::Char('b')]));
    assert_eq!(app.active_pole(), Some(DVec2::new(420.0, 400.0)));
    let (w, h) = (640, 480);
    let mut live = Vec::new();
    let mut buf = vec![0u8; (w * h * 4) as usize];
    for k in 0..20 {
        let keys = if k == 0 { vec![Key::Char('c')] } else { vec![] };
        let x = 480.0 - 6.0 * k as f64;
        app.update(&at(x, 150.0, keys));
        let mut pm = tiny_skia::PixmapMut::from_bytes(&mut buf, w, h).unwrap();
        app.draw_scene(&mut pm);
        live.push(buf.clone());
        let body = app.scene().body();
        let t = DVec2::new(x, 150.0);
        let pole_side = side(body.base(), t, DVec2::new(420.0, 400.0));
        assert!(
            mean_side(body, t) * pole_side > 0.0,
            "frame {k}: bent away from the pole"
        );
    }
    let link = app.link();
    let saved = app.shutdown().expect("a recording").unwrap();
    let text = std::fs::read_to_string(&saved).unwrap();
    assert!(text.contains("pole = [420.0, 400.0]"), "{text}");
    crate::util::assert_replays_live(&saved, d.path(), &live, "recording with a pole");
    let mut other = crate::app::app_in(d.path(), 3, 80.0);
    other
        .open_link(&ikchain::app::Link::parse(&link).unwrap())
        .unwrap();
    assert_eq!(other.active_pole(), Some(DVec2::new(420.0, 400.0)));
    // Shift+B takes it away.
    other.update(&Input {
        shift: true,
        ..at(1.0, 1.0, vec![Key::Char('b')])
    });
    assert_eq!(other.active_pole(), None);
}
