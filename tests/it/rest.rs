//! A rest pose: with a rest weight, after a solve that moved, the joints are pulled toward the
//! body's rest pose in the null space of the task, a secondary goal that never costs reach, in
//! every method; the flags, files, recordings and links.

use glam::DVec2;
use ikchain::{Joint, Skeleton, SolveParams, Solver, SolverKind};

use crate::util::{Rng, assert_fails, ikchain, json_lines};

/// The summed squared difference of `body`'s angles from its rest pose, degrees.
fn from_rest(body: &Skeleton) -> f64 {
    (body.angles().iter().zip(body.rest_pose().unwrap()))
        .map(|(a, r)| ikchain::wrap_angle(a - r).to_degrees().powi(2))
        .sum()
}

/// `n` chains of 8 segments (30 to 90 px) in a random start pose (their rest pose), each with
/// a target at the tip of another pose within 0.8 rad per joint of it.
fn cases(n: usize, seed: u64) -> Vec<(Skeleton, DVec2)> {
    let mut rng = Rng(seed);
    (0..n)
        .map(|_| {
            let joints = (0..8)
                .map(|_| Joint::new(rng.within(30.0, 90.0), rng.within(-0.8, 0.8)))
                .collect();
            let mut body = Skeleton::from_joints(DVec2::ZERO, joints).unwrap();
            body.rest_from_start();
            let mut moved = body.clone();
            let a: Vec<f64> = (body.angles().iter())
                .map(|a| a + rng.within(-0.8, 0.8))
                .collect();
            moved.set_angles(&a).unwrap();
            (body, moved.effector())
        })
        .collect()
}

#[test]
fn the_rest_weight_brings_every_method_nearer_the_rest_pose_and_never_costs_reach() {
    let cases = cases(crate::util::cases(200) as usize, 37);
    let plain = SolveParams::default();
    let rested = SolveParams {
        rest_weight: 1.0,
        ..plain
    };
    let mut failed = Vec::new();
    for &kind in SolverKind::ALL {
        let (mut nearer, mut lost) = (0, 0);
        for (body, target) in &cases {
            let (mut a, mut b) = (body.clone(), body.clone());
            let ra = Solver::new(kind).solve(&mut a, *target, &plain).unwrap();
            let rb = Solver::new(kind).solve(&mut b, *target, &rested).unwrap();
            if from_rest(&b) < from_rest(&a) {
                nearer += 1;
            }
            if ra.converged && !rb.converged {
                lost += 1;
            }
            assert!(b.rest_pose() == body.rest_pose(), "the rest pose stays");
        }
        let share = nearer as f64 / cases.len() as f64;
        eprintln!(
            "{:>18} nearer in {:.1}%, lost {lost}",
            kind.name(),
            100.0 * share
        );
        if share < 0.95 || lost > 0 {
            failed.push(format!("{} {:.1}% lost {lost}", kind.name(), 100.0 * share));
        }
    }
    assert!(failed.is_empty(), "{failed:?}");
}

fn solve(args: &[&str]) -> std::process::Output {
    let mut a = vec!["solve"];
    a.extend_from_slice(args);
    ikchain(&crate::util::root(), &a)
}

#[test]
fn rest_from_flags_and_files_pulls_toward_it() {
    let base = [
        "--segments",
        "6",
        "--length",
        "60",
        "--target",
        "150,180",
        "--solver",
        "dls",
    ];
    let line = |extra: &[&str]| {
        let mut a = base.to_vec();
        a.extend_from_slice(extra);
        json_lines(&solve(&a))[0].clone()
    };
    let angles = |l: &serde_json::Value| -> Vec<f64> {
        (l["angles_deg"].as_array().unwrap().iter())
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    let rest = [30.0, 30.0, 30.0, -10.0, -10.0, -10.0];
    let off = |a: &[f64]| {
        a.iter()
            .zip(&rest)
            .map(|(x, r)| (x - r).powi(2))
            .sum::<f64>()
    };
    let without = line(&["--rest", "30,30,30,-10,-10,-10"]);
    let with = line(&["--rest", "30,30,30,-10,-10,-10", "--rest-weight", "1"]);
    assert_eq!(with["converged"], true);
    assert!(
        off(&angles(&with)) < off(&angles(&without)),
        "{with} vs {without}"
    );
    // The same from a file.
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("c.toml");
    std::fs::write(
        &f,
        "[chain]\nsegments = 6\nlength = 60\nrest = [30, 30, 30, -10, -10, -10]\n\n[solver]\nsolver = \"dls\"\nrest_weight = 1\n",
    )
    .unwrap();
    let out = solve(&["--chain", f.to_str().unwrap(), "--target", "150,180"]);
    assert_eq!(angles(&json_lines(&out)[0]), angles(&with));
}

#[test]
fn bad_rest_values_exit_2_naming_the_input() {
    for (args, says) in [
        (vec!["--rest-weight", "-1"], "--rest-weight"),
        (vec!["--rest-weight", "nan"], "--rest-weight"),
        (vec!["--rest", "1,2", "--rest-weight", "1"], "--rest"),
    ] {
        let mut a = vec!["--target", "100,0"];
        a.extend(args.iter().copied());
        let out = solve(&a);
        assert_fails(&out, 2, &[says]);
    }
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("c.toml");
    std::fs::write(&f, "[chain]\nsegments = 3\nrest = [1, 2]\n").unwrap();
    let out = solve(&["--chain", f.to_str().unwrap(), "--target", "100,0"]);
    assert_fails(&out, 2, &["c.toml", "chain.rest"]);
    let s = d.path().join("s.toml");
    std::fs::write(
        &s,
        "[skeleton]\n[[skeleton.bone]]\nname = \"arm\"\nlength = 100\nrest_rad = 1e12\n",
    )
    .unwrap();
    // Radians past the equivalent of 1e9 degrees (degrees of any size are reduced exactly:
    // tests/it/edges.rs).
    let out = solve(&["--skeleton", s.to_str().unwrap(), "--target", "arm=100,0"]);
    assert_fails(&out, 2, &["bone[0].rest"]);
}

#[test]
fn a_skeleton_bone_has_its_rest_angle_and_rest_applies_in_file_order() {
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("s.toml");
    std::fs::write(
        &f,
        "[skeleton]\nbase = [0, 0]\n\
         [[skeleton.bone]]\nname = \"b\"\nlength = 60\nangle = 20\nrest = 40\n\
         [[skeleton.bone]]\nname = \"a\"\nparent = \"b\"\nlength = 60\nrest = -30\n",
    )
    .unwrap();
    let (sk, _) = ikchain::script::skeleton::read_skeleton_file(&f).unwrap();
    let rest: Vec<f64> = (sk.rest_pose_in_file_order().unwrap().iter())
        .map(|r| r.to_degrees())
        .collect();
    assert!(
        (rest[0] - 40.0).abs() < 1e-9 && (rest[1] + 30.0).abs() < 1e-9,
        "{rest:?}"
    );
    let out = solve(&[
        "--skeleton",
        f.to_str().unwrap(),
        "--target",
        "a=80,40",
        "--rest",
        "10,10",
        "--rest-weight",
        "1",
    ]);
    assert_eq!(json_lines(&out)[0]["converged"], true);
}

// ---- recordings and links

use ikchain::Style;
use ikchain::app::{App, AppConfig, Input};

fn rest_app(dir: &std::path::Path) -> App {
    let chain = Skeleton::straight(DVec2::new(320.0, 240.0), 6, 50.0).unwrap();
    App::new(AppConfig {
        body: chain,
        effectors: None,
        kind: SolverKind::Dls,
        params: SolveParams {
            rest_weight: 2.0,
            ..SolveParams::default()
        },
        canvas: (640, 480),
        out_dir: dir.to_path_buf(),
        style: Style::default(),
        compare: false,
    })
    .with_files(Box::new(ikchain::export::Folder))
}

#[test]
fn a_recording_and_a_link_keep_the_rest_pose_and_its_weight() {
    let d = tempfile::tempdir().unwrap();
    let mut app = rest_app(d.path());
    let (w, h) = (640, 480);
    let mut live = Vec::new();
    let mut buf = vec![0u8; (w * h * 4) as usize];
    for k in 0..20 {
        let keys = if k == 0 {
            vec![ikchain::app::Key::Char('c')]
        } else {
            vec![]
        };
        let t = DVec2::new(420.0 - 4.0 * k as f64, 150.0 + 3.0 * k as f64);
        app.update(&Input {
            mouse: Some(t),
            keys,
            ..Input::default()
        });
        let mut pm = tiny_skia::PixmapMut::from_bytes(&mut buf, w, h).unwrap();
        app.draw_scene(&mut pm);
        live.push(buf.clone());
    }
    let link = app.link();
    let mut other = crate::app::app_in(d.path(), 6, 50.0);
    other
        .open_link(&ikchain::app::Link::parse(&link).unwrap())
        .unwrap();
    assert_eq!(other.scene().params().rest_weight, 2.0);
    assert_eq!(
        other.scene().body().rest_pose(),
        app.scene().body().rest_pose()
    );
    assert_eq!(other.link(), link);
    let saved = app.shutdown().expect("a recording").unwrap();
    let text = std::fs::read_to_string(&saved).unwrap();
    assert!(
        text.contains("rest_weight") && text.contains("rest_rad"),
        "{text}"
    );
    crate::util::assert_replays_live(&saved, d.path(), &live, "recording with a rest pose");
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(crate::util::cases(60)))]

    /// Any chain (limits, stiffness), any target, any rest pose, every method: the rest pull
    /// leaves every effector where the method left it (to a nanometre, so never farther from
    /// its target), keeps the limits, and leaves no NaN.
    #[test]
    fn the_rest_pose_never_costs_reach(
        c in crate::util::chain(),
        rest in proptest::collection::vec(-3.0f64..3.0, 12),
        t in (-600.0f64..600.0, -600.0f64..600.0),
        k in 0usize..8,
    ) {
        let kind = SolverKind::ALL[k];
        let mut body = c.clone();
        body.set_rest_pose(&rest[..c.len()]).unwrap();
        let target = c.base() + DVec2::new(t.0, t.1);
        let mut plain = body.clone();
        let p = SolveParams::default();
        let r0 = Solver::new(kind).solve(&mut plain, target, &p).unwrap();
        let r = Solver::new(kind)
            .solve(&mut body, target, &SolveParams { rest_weight: 1.0, ..p })
            .unwrap();
        proptest::prop_assert!(r.error.is_finite());
        for j in body.joints() {
            proptest::prop_assert!(j.angle.is_finite());
            if let Some(l) = j.limits {
                proptest::prop_assert!(l.contains(j.angle), "{kind:?} {j:?}");
            }
        }
        // The same method's solve, then the pull: never farther than the solve left it.
        proptest::prop_assert!(
            r.error <= r0.error + 1e-8,
            "{kind:?}: {} with the rest pose, {} without", r.error, r0.error
        );
        proptest::prop_assert!((body.effector() - plain.effector()).length() <= 1e-8);
    }
}

// ---- the manipulability ellipse (`Y`)

#[test]
fn y_toggles_the_manipulability_ellipses_and_they_are_drawn() {
    let d = tempfile::tempdir().unwrap();
    let mut app = crate::app::app_in(d.path(), 3, 100.0);
    let (w, h) = (640, 480);
    let draw = |app: &mut App| {
        let mut buf = vec![0u8; (w * h * 4) as usize];
        let mut pm = tiny_skia::PixmapMut::from_bytes(&mut buf, w, h).unwrap();
        app.draw_scene(&mut pm);
        buf
    };
    let at = |keys| Input {
        mouse: Some(DVec2::new(480.0, 160.0)),
        keys,
        ..Input::default()
    };
    for _ in 0..5 {
        app.update(&at(vec![]));
    }
    let plain = draw(&mut app);
    assert!(!app.manipulability_shown());
    app.update(&at(vec![ikchain::app::Key::Char('y')]));
    assert!(app.manipulability_shown());
    let shown = draw(&mut app);
    // The ellipse's colour appears (anywhere but the panels, drawn in the same frame).
    let cyan = |b: &[u8]| {
        b.chunks(4)
            .filter(|p| p[0] < 0x70 && p[1] > 0xc0 && p[2] > 0xd0)
            .count()
    };
    assert!(
        cyan(&shown) > 50 && cyan(&plain) == 0,
        "{} {}",
        cyan(&shown),
        cyan(&plain)
    );
    app.update(&at(vec![ikchain::app::Key::Char('y')]));
    assert!(!app.manipulability_shown());
    assert_eq!(cyan(&draw(&mut app)), 0);
    let help = ikchain::app::help_lines(false);
    assert!(help.iter().any(|l| l.starts_with("Y       manipulability")));
}

#[test]
fn recorded_iterations_end_in_the_pose_the_rest_pull_left() {
    for &kind in SolverKind::ALL {
        let mut body = Skeleton::straight(DVec2::ZERO, 6, 50.0).unwrap();
        body.set_rest_pose(&[0.3, 0.3, 0.3, -0.3, -0.3, -0.3])
            .unwrap();
        let mut s = Solver::new(kind);
        s.set_recording(true);
        let p = SolveParams {
            rest_weight: 1.0,
            ..SolveParams::default()
        };
        s.solve(&mut body, DVec2::new(150.0, 120.0), &p).unwrap();
        let last = s.iterations().last().unwrap();
        assert_eq!(last.angles, body.angles(), "{kind:?}");
        // Replaying the steps from the start gives the same pose.
        let mut a = vec![0.0; 6];
        for it in s.iterations() {
            it.replay(body.joints(), true, &mut a);
        }
        for (x, y) in a.iter().zip(body.angles()) {
            assert!(
                (x - y).abs() < 1e-12,
                "{kind:?}: {a:?} vs {:?}",
                body.angles()
            );
        }
    }
}
