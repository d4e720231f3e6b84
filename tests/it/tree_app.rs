//! The skeleton app without a window: the active effector, number keys, presses that grab or
//! pin, Backspace, and the bone edits.

use ikchain::app::{Input, Key, TreeApp, TreeConfig};
use ikchain::render::Style;
use ikchain::skeleton::BoneSpec;
use ikchain::{DVec2, Skeleton, SolveParams, SolverKind};

fn app(dir: &std::path::Path) -> TreeApp {
    // Two bones per branch: both hands can reach their targets together.
    let bones = vec![
        BoneSpec::new("trunk", None, 90.0, (-90f64).to_radians()),
        BoneSpec::new("left_arm", Some("trunk"), 45.0, (-45f64).to_radians()),
        BoneSpec::new("left", Some("left_arm"), 45.0, (-20f64).to_radians()),
        BoneSpec::new("right_arm", Some("trunk"), 45.0, 45f64.to_radians()),
        BoneSpec::new("right", Some("right_arm"), 45.0, 20f64.to_radians()),
    ];
    let skeleton = Skeleton::new(DVec2::new(200.0, 290.0), bones, None).unwrap();
    TreeApp::new(TreeConfig {
        skeleton,
        effectors: None,
        kind: SolverKind::Dls,
        params: SolveParams::default(),
        canvas: (400, 300),
        out_dir: dir.to_path_buf(),
        style: Style::default(),
        compare: false,
    })
}

fn at(x: f64, y: f64) -> Input {
    Input {
        mouse: Some(DVec2::new(x, y)),
        ..Input::default()
    }
}

fn tip(app: &TreeApp, name: &str) -> DVec2 {
    let sk = app.scene().skeleton();
    sk.effector_positions()[sk.effector_index(name).unwrap()]
}

fn target(app: &TreeApp, name: &str) -> Option<DVec2> {
    app.targets()
        .iter()
        .find(|(n, _)| n == name)
        .and_then(|(_, t)| *t)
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
fn presses_grab_an_effector_or_pin_it_with_shift() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app(d.path());
    app.update(&at(150.0, 200.0));
    // A press on the right tip makes it active; left is pinned where its target was.
    let r = tip(&app, "right");
    let left_target = target(&app, "left");
    app.update(&Input {
        left: true,
        ..at(r.x + 5.0, r.y)
    });
    app.update(&at(r.x + 5.0, r.y));
    assert_eq!(app.active(), Some("right"));
    assert_eq!(target(&app, "left"), left_target);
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
    assert_eq!(app.active(), Some("right"));
}

#[test]
fn bones_are_added_at_the_selected_tip_and_leaves_removed() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app(d.path());
    let select = |app: &mut TreeApp, name: &str| {
        let c = app
            .scene()
            .skeleton()
            .names()
            .iter()
            .position(|n| n == name)
            .unwrap();
        for _ in 0..10 {
            if app.selected() == Some(c) {
                return;
            }
            app.update(&Input {
                keys: vec![Key::Tab],
                ..at(150.0, 200.0)
            });
        }
        panic!("could not select {name}");
    };
    select(&mut app, "right");
    app.update(&Input {
        keys: vec![Key::Char('+')],
        ..at(150.0, 200.0)
    });
    let sk = app.scene().skeleton();
    assert_eq!(sk.len(), 6);
    assert_eq!(sk.effector_names(), ["left", "right_0"]);
    // Remove the new leaf: back to five bones; a bone with children is not removed.
    select(&mut app, "right_0");
    app.update(&Input {
        keys: vec![Key::Char('-')],
        ..at(150.0, 200.0)
    });
    assert_eq!(app.scene().skeleton().len(), 5);
    select(&mut app, "trunk");
    app.update(&Input {
        keys: vec![Key::Char('-')],
        ..at(150.0, 200.0)
    });
    assert_eq!(app.scene().skeleton().len(), 5);
    // The selected bone 10% longer.
    let before = app.scene().skeleton().joints()[0].length;
    app.update(&Input {
        keys: vec![Key::Up],
        ..at(150.0, 200.0)
    });
    let after = app.scene().skeleton().joints()[0].length;
    assert!(after > before, "{before} -> {after}");
}
