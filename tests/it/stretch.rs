//! Stretch (`--stretch F`): toward a target beyond the reach, the bones of the effector's path
//! lengthen by one common factor up to F, in every method; within the reach nothing stretches.

use glam::DVec2;
use ikchain::app::{Input, Key};
use ikchain::{Skeleton, SolveParams, Solver, SolverKind};

use crate::util::{assert_fails, ikchain, json_lines};

fn params(stretch: f64) -> SolveParams {
    SolveParams {
        stretch,
        ..SolveParams::default()
    }
}

/// A chain of 5 bones of 100 px, bent, at the origin.
fn bent() -> Skeleton {
    let mut c = Skeleton::straight(DVec2::ZERO, 5, 100.0).unwrap();
    c.set_angles(&[0.4, -0.3, 0.5, -0.4, 0.3]).unwrap();
    c
}

#[test]
fn every_method_stretches_to_a_target_within_f_times_the_reach_and_back() {
    for &kind in SolverKind::ALL {
        let mut body = bent();
        let rest: Vec<f64> = body.joints().iter().map(|j| j.length).collect();
        let mut s = Solver::new(kind);
        let target = DVec2::new(420.0, 450.0); // 615 px: 1.23 of the reach
        let mut r = s.solve(&mut body, target, &params(1.5)).unwrap();
        for _ in 0..10 {
            if r.converged {
                break;
            }
            r = s.solve(&mut body, target, &params(1.5)).unwrap();
        }
        assert!(r.converged, "{}: {} px short", kind.name(), r.error);
        let f = r.stretch[0].unwrap();
        assert!(
            (f - 615.1828e-2 / 5.0).abs() < 1e-3,
            "{}: factor {f}",
            kind.name()
        );
        // One common factor: every bone at f times its rest length.
        for (j, l) in body.joints().iter().zip(&rest) {
            assert!(
                (j.length - f * l).abs() < 1e-9,
                "{}: {} of {l}",
                kind.name(),
                j.length
            );
        }
        // Within the reach again: every bone back at its rest length, exactly.
        let r = s
            .solve(&mut body, DVec2::new(200.0, 150.0), &params(1.5))
            .unwrap();
        assert_eq!(r.stretch, [Some(1.0)], "{}", kind.name());
        let now: Vec<f64> = body.joints().iter().map(|j| j.length).collect();
        assert_eq!(now, rest, "{}", kind.name());
    }
}

#[test]
fn beyond_f_times_the_reach_the_path_stretches_by_f_and_points_at_it() {
    let mut body = bent();
    let mut s = Solver::new(SolverKind::Dls);
    for _ in 0..20 {
        s.solve(&mut body, DVec2::new(900.0, 0.0), &params(1.5))
            .unwrap();
    }
    let r = s
        .solve(&mut body, DVec2::new(900.0, 0.0), &params(1.5))
        .unwrap();
    assert_eq!(r.stretch, [Some(1.5)]);
    assert!((r.error - 150.0).abs() < 1e-3, "{}", r.error);
    // Stretch off: rest lengths, and no factor reported.
    let r = s
        .solve(&mut body, DVec2::new(900.0, 0.0), &params(1.0))
        .unwrap();
    assert!(r.stretch.is_empty());
    assert!(body.joints().iter().all(|j| j.length == 100.0));
}

#[test]
fn the_json_line_reports_the_factor_and_bad_factors_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let line = |args: &[&str]| json_lines(&ikchain(d.path(), args)).remove(0);
    let l = line(&[
        "solve",
        "--length",
        "100",
        "--target",
        "0,600",
        "--stretch",
        "1.5",
    ]);
    assert!((l["stretch"].as_f64().unwrap() - 1.2).abs() < 1e-3, "{l}");
    assert_eq!(l["converged"], true, "{l}");
    assert!(
        line(&["solve", "--target", "0,600"])
            .get("stretch")
            .is_none()
    );
    let y = crate::util::root().join("examples/skeletons/y.toml");
    let y = y.to_str().unwrap();
    let l = line(&[
        "solve",
        "--skeleton",
        y,
        "--target",
        "left=250,200",
        "--target",
        "right=450,420",
        "--stretch",
        "2",
    ]);
    let s = &l["stretch"];
    assert!(
        s["left"].as_f64().unwrap() > 1.0 && s["right"] == 1.0,
        "{l}"
    );
    for bad in ["0.5", "nan", "2000"] {
        assert_fails(
            &ikchain(d.path(), &["solve", "--target", "1,1", "--stretch", bad]),
            2,
            &["--stretch"],
        );
    }
    std::fs::write(d.path().join("s.toml"), "[solver]\nstretch = 0.5\n").unwrap();
    assert_fails(
        &ikchain(d.path(), &["solve", "--chain", "s.toml", "--target", "1,1"]),
        2,
        &["s.toml:2", "stretch", "from 1"],
    );
}

#[test]
fn a_stretched_recording_replays_and_a_link_keeps_the_stretch() {
    let d = tempfile::tempdir().unwrap();
    let app_with = |stretch: f64| {
        ikchain::app::App::new(ikchain::app::AppConfig {
            body: Skeleton::straight(DVec2::new(320.0, 240.0), 3, 60.0).unwrap(),
            effectors: None,
            kind: SolverKind::Gradient,
            params: params(stretch),
            canvas: (640, 480),
            out_dir: d.path().to_path_buf(),
            style: ikchain::Style::default(),
            compare: false,
        })
        .with_files(Box::new(ikchain::export::Folder))
    };
    let mut app = app_with(2.0);
    let at = |x: f64, y: f64, keys: Vec<Key>| Input {
        mouse: Some(DVec2::new(x, y)),
        keys,
        ..Input::default()
    };
    let (w, h) = (640, 480);
    let mut live = Vec::new();
    let mut buf = vec![0u8; (w * h * 4) as usize];
    for k in 0..20 {
        let keys = if k == 0 { vec![Key::Char('c')] } else { vec![] };
        // From inside the reach (180 px) out to 300 px from the base.
        app.update(&at(320.0 + 150.0 + 8.0 * k as f64, 240.0, keys));
        let mut pm = tiny_skia::PixmapMut::from_bytes(&mut buf, w, h).unwrap();
        app.draw_scene(&mut pm);
        live.push(buf.clone());
    }
    assert!(app.scene().body().reach() > 250.0, "the chain stretched");
    let link = app.link();
    let saved = app.shutdown().expect("a recording").unwrap();
    let text = std::fs::read_to_string(&saved).unwrap();
    assert!(
        text.contains("stretch = 2.0") && text.contains("lengths = [60.0, 60.0, 60.0]"),
        "{text}"
    );
    crate::util::assert_replays_live(&saved, d.path(), &live, "a stretched recording");
    let mut other = app_with(1.0);
    other
        .open_link(&ikchain::app::Link::parse(&link).unwrap())
        .unwrap();
    assert_eq!(other.scene().body(), app.scene().body());
    assert_eq!(other.link(), link);
}
