//! The skeleton app without a window: the active effector, number keys, presses that grab or
//! pin, Backspace, and the bone edits.

use ikchain::BoneSpec;
use ikchain::Style;
use ikchain::app::{App, AppConfig, Input, Key};
use ikchain::{DVec2, Skeleton, SolveParams, SolverKind};

fn app(dir: &std::path::Path) -> App {
    // Two bones per branch: both hands can reach their targets together.
    let bones = vec![
        BoneSpec::new("trunk", None, 90.0, (-90f64).to_radians()),
        BoneSpec::new("left_arm", Some("trunk"), 45.0, (-45f64).to_radians()),
        BoneSpec::new("left", Some("left_arm"), 45.0, (-20f64).to_radians()),
        BoneSpec::new("right_arm", Some("trunk"), 45.0, 45f64.to_radians()),
        BoneSpec::new("right", Some("right_arm"), 45.0, 20f64.to_radians()),
    ];
    let skeleton = Skeleton::new(DVec2::new(200.0, 290.0), bones, None).unwrap();
    App::new(AppConfig {
        body: skeleton,
        effectors: None,
        kind: SolverKind::Dls,
        params: SolveParams::default(),
        canvas: (400, 300),
        out_dir: dir.to_path_buf(),
        style: Style::default(),
        compare: false,
    })
    .with_files(Box::new(ikchain::export::Folder))
}

fn at(x: f64, y: f64) -> Input {
    Input {
        mouse: Some(DVec2::new(x, y)),
        ..Input::default()
    }
}

fn tip(app: &App, name: &str) -> DVec2 {
    let sk = app.scene().body();
    sk.effector_positions()[sk.effector_index(name).unwrap()]
}

fn target(app: &App, name: &str) -> Option<DVec2> {
    app.targets()
        .iter()
        .find(|(n, _)| n == name)
        .and_then(|(_, t)| *t)
}

/// Tab until the bone `name` is selected, the pointer held at `pointer`.
fn select(app: &mut App, name: &str, pointer: DVec2) {
    let i = app
        .scene()
        .body()
        .names()
        .iter()
        .position(|n| n == name)
        .unwrap();
    for _ in 0..12 {
        if app.selected() == Some(i) {
            return;
        }
        app.update(&Input {
            keys: vec![Key::Tab],
            ..at(pointer.x, pointer.y)
        });
    }
    panic!("could not select {name}");
}

#[test]
fn number_keys_choose_the_active_effector_and_pin_the_last() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app(d.path());
    assert_eq!(app.active(), Some("left"));
    let a = DVec2::new(250.0, 150.0);
    let b = DVec2::new(130.0, 160.0);
    app.update(&Input {
        keys: vec![Key::Char('2')],
        ..at(20.0, 280.0)
    });
    assert_eq!(app.active(), Some("right"));
    for _ in 0..30 {
        app.update(&at(a.x, a.y));
    }
    app.update(&Input {
        keys: vec![Key::Char('1')],
        ..at(a.x, a.y)
    });
    assert_eq!(app.active(), Some("left"));
    for _ in 0..30 {
        app.update(&at(b.x, b.y));
    }
    assert_eq!(target(&app, "right"), Some(a), "right stays pinned at A");
    assert!((tip(&app, "right") - a).length() < 0.5);
    assert!((tip(&app, "left") - b).length() < 0.5);
    // Backspace frees the active one: no effector follows the mouse any more.
    app.update(&Input {
        keys: vec![Key::Backspace],
        ..at(b.x, b.y)
    });
    assert_eq!(app.active(), None);
    assert_eq!(target(&app, "left"), None);
    app.update(&at(300.0, 100.0));
    assert_eq!(target(&app, "left"), None);
    assert_eq!(target(&app, "right"), Some(a));
}

#[test]
fn a_press_drags_an_effector_and_release_pins_it_or_shift_pins_it() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app(d.path());
    app.update(&at(150.0, 200.0));
    // A press on the right tip drags it; left is pinned where its target was.
    let r = tip(&app, "right");
    let left_target = target(&app, "left");
    app.update(&Input {
        left: true,
        ..at(r.x + 5.0, r.y)
    });
    let goal = DVec2::new(260.0, 190.0);
    for _ in 0..30 {
        app.update(&Input {
            left: true,
            ..at(goal.x, goal.y)
        });
    }
    assert_eq!(app.active(), Some("right"));
    assert_eq!(target(&app, "left"), left_target);
    assert!(
        (tip(&app, "right") - goal).length() < 3.0,
        "{}",
        tip(&app, "right")
    );
    // Release: pinned where it is, and nothing follows the mouse any more.
    app.update(&at(goal.x, goal.y));
    assert_eq!(app.active(), None);
    let pinned = tip(&app, "right");
    assert_eq!(target(&app, "right"), Some(pinned));
    for _ in 0..10 {
        app.update(&at(50.0, 50.0));
    }
    assert_eq!(target(&app, "right"), Some(pinned));
    assert_eq!(target(&app, "left"), left_target);
    assert!((tip(&app, "right") - goal).length() < 3.0);
    // Shift+press on the left tip pins it where it is now.
    let l = tip(&app, "left");
    app.update(&Input {
        left: true,
        shift: true,
        ..at(l.x, l.y)
    });
    assert_eq!(target(&app, "left"), Some(l));
    // A press away from the effectors selects a joint (the trunk's, at the base).
    app.update(&at(0.0, 0.0));
    app.update(&Input {
        left: true,
        ..at(202.0, 290.0)
    });
    assert_eq!(app.selected(), Some(0));
    assert_eq!(app.active(), None);
    // The number keys still choose one that follows without a press.
    app.update(&Input {
        keys: vec![Key::Char('2')],
        ..at(240.0, 200.0)
    });
    for _ in 0..20 {
        app.update(&at(240.0, 200.0));
    }
    assert_eq!(app.active(), Some("right"));
    assert!((tip(&app, "right") - DVec2::new(240.0, 200.0)).length() < 3.0);
}

#[test]
fn bones_are_added_at_the_selected_tip_and_leaves_removed() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app(d.path());
    select(&mut app, "right", DVec2::new(150.0, 200.0));
    app.update(&Input {
        keys: vec![Key::Char('+')],
        ..at(150.0, 200.0)
    });
    let sk = app.scene().body();
    assert_eq!(sk.len(), 6);
    assert_eq!(sk.effector_names(), ["left", "right_0"]);
    // Remove the new leaf: back to five bones; a bone with children is not removed.
    select(&mut app, "right_0", DVec2::new(150.0, 200.0));
    app.update(&Input {
        keys: vec![Key::Char('-')],
        ..at(150.0, 200.0)
    });
    assert_eq!(app.scene().body().len(), 5);
    select(&mut app, "trunk", DVec2::new(150.0, 200.0));
    app.update(&Input {
        keys: vec![Key::Char('-')],
        ..at(150.0, 200.0)
    });
    assert_eq!(app.scene().body().len(), 5);
    // The selected bone 10% longer.
    let before = app.scene().body().joints()[0].length;
    app.update(&Input {
        keys: vec![Key::Up],
        ..at(150.0, 200.0)
    });
    let after = app.scene().body().joints()[0].length;
    assert!(after > before, "{before} -> {after}");
}

/// A bone added at an effector's tip takes over that effector: the pointer it followed, or the
/// pin it held; removing the leaf again hands both back to its parent.
#[test]
fn an_added_tip_takes_over_its_effector_and_a_removed_one_hands_it_back() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app(d.path());
    let (a, b) = (DVec2::new(250.0, 150.0), DVec2::new(120.0, 150.0));
    // Right pinned at A, left following the pointer.
    app.update(&Input {
        keys: vec![Key::Char('2')],
        ..at(a.x, a.y)
    });
    for _ in 0..30 {
        app.update(&at(a.x, a.y));
    }
    app.update(&Input {
        keys: vec![Key::Char('1')],
        ..at(b.x, b.y)
    });
    assert_eq!(app.active(), Some("left"));
    // `+` with nothing selected grows the first effector, the active one: the new tip follows.
    app.update(&Input {
        keys: vec![Key::Char('+')],
        ..at(b.x, b.y)
    });
    let mut names = app.scene().body().effector_names();
    names.sort();
    assert_eq!(names, ["left_0", "right"]);
    assert_eq!(app.active(), Some("left_0"));
    let c = DVec2::new(110.0, 120.0);
    for _ in 0..30 {
        app.update(&at(c.x, c.y));
    }
    assert_eq!(target(&app, "left_0"), Some(c));
    assert!(
        (tip(&app, "left_0") - c).length() < 0.5,
        "{}",
        tip(&app, "left_0")
    );
    assert_eq!(target(&app, "right"), Some(a), "right stays pinned");
    // Grown at the pinned right: the new tip holds the pin.
    select(&mut app, "right", c);
    app.update(&Input {
        keys: vec![Key::Char('+')],
        ..at(c.x, c.y)
    });
    assert_eq!(target(&app, "right_0"), Some(a));
    assert_eq!(app.active(), Some("left_0"));
    // Removing the active tip hands the pointer back to its parent.
    select(&mut app, "left_0", c);
    app.update(&Input {
        keys: vec![Key::Char('-')],
        ..at(c.x, c.y)
    });
    assert_eq!(app.active(), Some("left"));
    assert_eq!(target(&app, "left"), Some(c));
}

/// A recording of a skeleton with three effectors, one pinned, one freed and one free all
/// along, replays through `ikchain render` to the same pixels, frame for frame.
#[test]
fn a_skeleton_recording_replays_identically() {
    let d = tempfile::tempdir().unwrap();
    let bones = vec![
        BoneSpec::new("trunk", None, 70.0, (-90f64).to_radians()),
        BoneSpec::new("l1", Some("trunk"), 40.0, (-50f64).to_radians()),
        BoneSpec::new("left", Some("l1"), 40.0, (-10f64).to_radians()),
        BoneSpec::new("m1", Some("trunk"), 40.0, 0.0),
        BoneSpec::new("mid", Some("m1"), 40.0, 0.1),
        BoneSpec::new("r1", Some("trunk"), 40.0, 50f64.to_radians()),
        BoneSpec::new("right", Some("r1"), 40.0, 10f64.to_radians()),
    ];
    let mut bones = bones;
    bones[1].joint.limits = Some(ikchain::Limits::from_degrees(-80.0, -20.0).unwrap());
    bones[4].joint.stiffness = 1.5;
    let (w, h) = (320u32, 240u32);
    let skeleton = Skeleton::new(DVec2::new(160.0, 220.0), bones, None).unwrap();
    let mut app = App::new(AppConfig {
        body: skeleton,
        effectors: None,
        kind: SolverKind::Gradient,
        params: SolveParams::default(),
        canvas: (w, h),
        out_dir: d.path().to_path_buf(),
        style: Style::default(),
        compare: false,
    })
    .with_files(Box::new(ikchain::export::Folder));
    for k in 0..8 {
        app.update(&at(110.0 + k as f64, 90.0));
    }
    let mut live = Vec::new();
    let mut buf = vec![0u8; (w * h * 4) as usize];
    for k in 0..45 {
        let t = k as f64 * 0.12;
        let keys = match k {
            0 => vec![Key::Char('c')],
            15 => vec![Key::Char('2')],
            30 => vec![Key::Backspace],
            _ => vec![],
        };
        let input = Input {
            keys,
            ..at(150.0 + 40.0 * t.cos(), 80.0 + 25.0 * t.sin())
        };
        app.update(&input);
        let mut pm = tiny_skia::PixmapMut::from_bytes(&mut buf, w, h).unwrap();
        app.draw_scene(&mut pm);
        live.push(buf.clone());
    }
    assert!(app.recording());
    let saved = app.shutdown().expect("a recording").unwrap();
    let text = std::fs::read_to_string(&saved).unwrap();
    assert!(
        text.contains("[skeleton]") && text.contains("angle_rad"),
        "{text}"
    );
    assert!(text.contains("effector = \"right\""), "{text}");
    assert!(text.contains("[]"), "free frames are written as []: {text}");
    crate::util::assert_replays_live(&saved, d.path(), &live, "skeleton recording");
}

#[test]
fn the_comparison_mode_runs_every_solver_on_the_same_targets() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app(d.path());
    app.update(&Input {
        keys: vec![Key::Char('x')],
        ..at(150.0, 180.0)
    });
    assert_eq!(app.compare_scenes().len(), SolverKind::ALL.len());
    for _ in 0..40 {
        app.update(&at(150.0, 180.0));
    }
    for s in app.compare_scenes() {
        let sk = s.body();
        let left = sk.effector_positions()[sk.effector_index("left").unwrap()];
        assert!(
            (left - DVec2::new(150.0, 180.0)).length() < 0.5,
            "{:?}: {left}",
            s.solver_kind()
        );
        assert_eq!(s.targets(), app.compare_scenes()[0].targets());
    }
    app.update(&Input {
        keys: vec![Key::Char('x')],
        ..at(150.0, 180.0)
    });
    assert!(app.compare_scenes().is_empty());
}

fn with_key(k: Key, shift: bool, x: f64, y: f64) -> Input {
    Input {
        mouse: Some(DVec2::new(x, y)),
        shift,
        keys: vec![k],
        ..Input::default()
    }
}

fn picture(app: &mut App) -> Vec<u8> {
    let mut px = tiny_skia::Pixmap::new(400, 300).unwrap();
    app.draw(&mut px.as_mut());
    px.data().to_vec()
}

/// The skeleton window's step mode: N freezes and steps through the last solve that moved,
/// Shift+N goes back, Esc leaves without quitting; E shows the landscape of the selected bone
/// and its parent.
#[test]
fn step_mode_and_landscape_on_a_skeleton() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app(d.path());
    // The first effector (left) is active and follows the mouse.
    for _ in 0..3 {
        app.update(&at(140.0, 150.0));
    }
    let frozen = app.scene().body().angles();
    let n = app.scene().explain_last().unwrap().iterations.len();
    assert!(n >= 1);
    app.update(&with_key(Key::Char('n'), false, 250.0, 200.0));
    assert_eq!(app.stepping(), Some((1, n)));
    let one = picture(&mut app);
    app.update(&at(260.0, 210.0));
    assert_eq!(app.scene().body().angles(), frozen, "frozen in step mode");
    app.update(&with_key(Key::Char('n'), true, 260.0, 210.0));
    assert_eq!(app.stepping(), Some((0, n)));
    assert_ne!(
        picture(&mut app),
        one,
        "the pose before the solve differs from iteration 1"
    );
    app.update(&with_key(Key::Char('e'), false, 260.0, 210.0));
    picture(&mut app);
    let l = app.landscape().expect("a landscape");
    assert_eq!(
        l.joints,
        (0, 1),
        "the first bone with a parent, and that parent"
    );
    app.update(&with_key(Key::Escape, false, 260.0, 210.0));
    assert_eq!(app.stepping(), None);
    assert!(!app.quit_requested());
    app.update(&at(260.0, 210.0));
    assert_ne!(app.scene().body().angles(), frozen, "live again");
}

/// The solver's keys (T, G, I, M, S) work on a skeleton as on a chain, and in the comparison
/// every scene takes the new parameters; so do the page's values set by number.
#[test]
fn the_solver_keys_and_values_reach_a_skeleton_and_its_comparison() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app(d.path());
    let before = app.scene().params();
    for (k, shift) in [
        ('t', false),
        ('g', false),
        ('i', false),
        ('m', false),
        ('s', false),
    ] {
        app.update(&Input {
            keys: vec![Key::Char(k)],
            shift,
            ..Input::default()
        });
    }
    let p = app.scene().params();
    assert_eq!(p.tolerance, before.tolerance * 2.0);
    assert_eq!(p.probe, before.probe * 2.0);
    assert_eq!(p.max_iterations, before.max_iterations * 2);
    assert_ne!(p.mode, before.mode);
    assert_ne!(p.limits, before.limits);
    app.update(&Input {
        keys: vec![Key::Char('x')],
        ..Input::default()
    });
    assert!(!app.compare_scenes().is_empty());
    app.set_tolerance(0.25);
    app.set_probe_deg(2.0);
    app.set_max_iterations(77);
    for s in app.compare_scenes() {
        let q = s.params();
        assert_eq!(
            (q.tolerance, q.max_iterations),
            (0.25, 77),
            "{:?}",
            s.solver_kind()
        );
        assert!((q.probe.to_degrees() - 2.0).abs() < 1e-12);
    }
}

#[test]
fn r_straightens_a_skeleton_in_every_scene_of_the_comparison() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app(d.path());
    app.update(&Input {
        keys: vec![Key::Char('x')],
        ..at(150.0, 150.0)
    });
    for _ in 0..3 {
        app.update(&at(150.0, 150.0));
    }
    assert!(
        app.compare_scenes()
            .iter()
            .all(|s| s.body().angles().iter().any(|a| *a != 0.0))
    );
    app.update(&Input {
        keys: vec![Key::Space],
        ..at(150.0, 150.0)
    });
    app.update(&Input {
        keys: vec![Key::Char('r')],
        ..at(150.0, 150.0)
    });
    for s in app.compare_scenes() {
        assert!(
            s.body().angles().iter().all(|a| *a == 0.0),
            "{:?}",
            s.solver_kind()
        );
    }
}
