//! The app without a window: scripted input (mouse, buttons, keys) drives it frame by frame,
//! and the chain, the selection and the recordings are checked.

use std::path::Path;

use ikchain::Style;
use ikchain::app::{Action, App, AppConfig, Input, Key, MAX_LIVE_SEGMENTS, action_for};
use ikchain::{DVec2, Skeleton, SolveParams, SolverKind};

pub fn app_in(dir: &Path, n: usize, len: f64) -> App {
    let chain = Skeleton::straight(DVec2::new(320.0, 240.0), n, len).unwrap();
    App::new(AppConfig {
        body: chain,
        effectors: None,
        kind: SolverKind::Gradient,
        params: SolveParams::default(),
        canvas: (640, 480),
        out_dir: dir.to_path_buf(),
        style: Style::default(),
        compare: false,
    })
    .with_files(Box::new(ikchain::export::Folder))
}

pub fn mouse(x: f64, y: f64) -> Input {
    Input {
        mouse: Some(DVec2::new(x, y)),
        ..Input::default()
    }
}

pub fn key(k: Key) -> Input {
    Input {
        keys: vec![k],
        ..Input::default()
    }
}

#[test]
fn effector_follows_the_mouse_and_the_whole_chain_moves() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app_in(d.path(), 5, 60.0);
    let before = app.scene().body().angles();
    let path = [
        (450.0, 200.0),
        (430.0, 150.0),
        (380.0, 120.0),
        (300.0, 140.0),
        (260.0, 200.0),
    ];
    for &(x, y) in &path {
        // A few frames per point, as a mouse that pauses.
        for _ in 0..3 {
            app.update(&mouse(x, y));
        }
        let e = app.scene().body().effector();
        assert!(
            (e - DVec2::new(x, y)).length() <= 0.1,
            "effector {e} vs mouse {x},{y}"
        );
    }
    let after = app.scene().body().angles();
    let moved = before
        .iter()
        .zip(&after)
        .filter(|(a, b)| (*a - *b).abs() > 1e-3)
        .count();
    assert!(moved >= 4, "only {moved} joints moved: {after:?}");
}

#[test]
fn mouse_leaving_the_window_keeps_the_last_target() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app_in(d.path(), 4, 50.0);
    app.update(&mouse(400.0, 200.0));
    app.update(&Input::default());
    app.update(&Input::default());
    assert_eq!(app.target(), DVec2::new(400.0, 200.0));
    assert!((app.scene().body().effector() - DVec2::new(400.0, 200.0)).length() <= 0.1);
}

#[test]
fn add_and_remove_segments_up_to_a_thousand_and_down_to_one() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app_in(d.path(), 5, 10.0);
    app.update(&key(Key::Char('+')));
    app.update(&key(Key::Char('=')));
    assert_eq!(app.scene().body().len(), 7);
    for _ in 0..995 {
        app.apply(Action::AddSegment);
    }
    assert_eq!(app.scene().body().len(), 1002);
    assert_eq!(app.limits_deg().len(), 1002);
    app.update(&mouse(500.0, 100.0));
    assert!(app.scene().body().angles().iter().all(|a| a.is_finite()));
    for _ in 0..2000 {
        app.update(&key(Key::Char('-')));
    }
    assert_eq!(app.scene().body().len(), 1);
    for _ in 0..(MAX_LIVE_SEGMENTS + 10) {
        app.apply(Action::AddSegment);
    }
    assert_eq!(app.scene().body().len(), MAX_LIVE_SEGMENTS);
}

#[test]
fn lengthen_and_shorten_all_and_one() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app_in(d.path(), 3, 100.0);
    app.update(&key(Key::Char(']')));
    assert!(
        app.scene()
            .body()
            .joints()
            .iter()
            .all(|j| (j.length - 110.0).abs() < 1e-9)
    );
    app.update(&key(Key::Char('[')));
    assert!(
        app.scene()
            .body()
            .joints()
            .iter()
            .all(|j| (j.length - 100.0).abs() < 1e-9)
    );
    app.update(&key(Key::Tab)); // joint 0
    app.update(&key(Key::Tab)); // joint 1
    assert_eq!(app.selected(), Some(1));
    app.update(&key(Key::Up));
    let l: Vec<f64> = app
        .scene()
        .body()
        .joints()
        .iter()
        .map(|j| j.length)
        .collect();
    assert!((l[1] - 110.0).abs() < 1e-9, "{l:?}");
    assert!(
        (l[0] - 100.0).abs() < 1e-9 && (l[2] - 100.0).abs() < 1e-9,
        "{l:?}"
    );
    app.update(&key(Key::Down));
    app.update(&key(Key::Down));
    assert!(app.scene().body().joints()[1].length < 100.0);
}

#[test]
fn tab_cycles_and_shift_tab_goes_back_and_clicks_select() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app_in(d.path(), 3, 100.0);
    for expect in [0, 1, 2, 0] {
        app.update(&key(Key::Tab));
        assert_eq!(app.selected(), Some(expect));
    }
    let back = Input {
        shift: true,
        keys: vec![Key::Tab],
        ..Input::default()
    };
    app.update(&back);
    assert_eq!(app.selected(), Some(2));
    // Click near joint 1 (straight chain: at base + 100 px), with the target far away.
    let j1 = app.scene().body().positions()[1];
    let click = Input {
        mouse: Some(j1 + DVec2::new(3.0, -4.0)),
        left: true,
        ..Input::default()
    };
    app.update(&click);
    assert_eq!(app.selected(), Some(1));
    // Holding the button is not a new click; releasing and clicking far away clears it.
    app.update(&Input {
        left: true,
        ..mouse(10.0, 10.0)
    });
    assert_eq!(app.selected(), Some(1));
    app.update(&mouse(10.0, 10.0));
    app.update(&Input {
        left: true,
        ..mouse(10.0, 10.0)
    });
    assert_eq!(app.selected(), None);
}

#[test]
fn limits_and_stiffness_of_the_selected_joint() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app_in(d.path(), 3, 100.0);
    app.update(&key(Key::Char('l'))); // nothing selected: nothing happens
    assert!(app.limits_deg().iter().all(|l| l.is_none()));
    app.update(&key(Key::Tab));
    app.update(&key(Key::Tab)); // joint 1
    app.update(&key(Key::Char('l')));
    assert_eq!(app.limits_deg()[1], Some((-45.0, 45.0)));
    assert!(app.scene().body().joints()[1].limits.is_some());
    app.update(&key(Key::Char(',')));
    assert_eq!(app.limits_deg()[1], Some((-40.0, 40.0)));
    app.update(&key(Key::Char('.')));
    app.update(&key(Key::Char('.')));
    assert_eq!(app.limits_deg()[1], Some((-50.0, 50.0)));
    app.update(&key(Key::Right));
    assert_eq!(app.limits_deg()[1], Some((-45.0, 55.0)));
    app.update(&key(Key::Left));
    app.update(&key(Key::Left));
    assert_eq!(app.limits_deg()[1], Some((-55.0, 45.0)));
    // The limit holds while the mouse pulls.
    for _ in 0..30 {
        app.update(&mouse(250.0, 400.0));
    }
    let a = app.scene().body().joints()[1].angle.to_degrees();
    assert!((-55.0 - 1e-9..=45.0 + 1e-9).contains(&a), "{a}");
    app.update(&key(Key::Char('k')));
    app.update(&key(Key::Char('k')));
    assert_eq!(app.scene().body().joints()[1].stiffness, 1.0);
    app.update(&key(Key::Char('j')));
    app.update(&key(Key::Char('j')));
    assert_eq!(app.scene().body().joints()[1].stiffness, 0.0);
    app.update(&key(Key::Char('l')));
    assert_eq!(app.limits_deg()[1], None);
    assert!(app.scene().body().joints()[1].limits.is_none());
}

#[test]
fn right_drag_moves_the_base_and_reset_straightens() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app_in(d.path(), 3, 50.0);
    app.update(&mouse(400.0, 300.0));
    let drag = Input {
        right: true,
        ..mouse(100.0, 100.0)
    };
    app.update(&drag);
    assert_eq!(app.scene().body().base(), DVec2::new(100.0, 100.0));
    // While dragging, the target stays where it was.
    assert_eq!(app.target(), DVec2::new(400.0, 300.0));
    app.update(&key(Key::Char('r')));
    // Reset, then one solve toward the old target: not straight any more, but it was reset.
    app.apply(Action::Pause);
    app.apply(Action::ResetPose);
    assert!(app.scene().body().angles().iter().all(|a| *a == 0.0));
}

#[test]
fn solver_settings_change_live() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app_in(d.path(), 3, 50.0);
    let p0 = app.scene().params();
    app.update(&key(Key::Char('t')));
    assert_eq!(app.scene().params().tolerance, 2.0 * p0.tolerance);
    app.update(&Input {
        shift: true,
        keys: vec![Key::Char('t'), Key::Char('t')],
        ..Input::default()
    });
    assert_eq!(app.scene().params().tolerance, 0.5 * p0.tolerance);
    app.update(&key(Key::Char('g')));
    assert_eq!(app.probe_deg(), 1.0);
    assert!((app.scene().params().probe - 1f64.to_radians()).abs() < 1e-15);
    app.update(&key(Key::Char('i')));
    assert_eq!(app.scene().params().max_iterations, 2 * p0.max_iterations);
    app.update(&key(Key::Char('m')));
    assert_eq!(app.scene().params().mode, ikchain::GradientMode::Classic);
    app.update(&key(Key::Char('s')));
    assert_eq!(app.scene().params().limits, ikchain::LimitMode::Soft);
    // V goes through every solver in display order (today's four, then the new four) and
    // back to the gradient.
    let order = "ccd fabrik dls jacobian-transpose pseudo-inverse sdls genetic gradient";
    for expect in order.split(' ') {
        app.update(&key(Key::Char('v')));
        assert_eq!(app.scene().solver_kind().name(), expect);
    }
}

#[test]
fn pause_stops_solving_and_help_and_quit() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app_in(d.path(), 3, 50.0);
    app.update(&key(Key::Space));
    assert!(app.paused());
    let before = app.scene().body().angles();
    app.update(&mouse(300.0, 400.0));
    assert_eq!(app.scene().body().angles(), before);
    app.update(&key(Key::Space));
    app.update(&mouse(300.0, 400.0));
    assert_ne!(app.scene().body().angles(), before);
    app.update(&key(Key::Char('h')));
    assert!(app.help_shown());
    app.update(&key(Key::F1));
    assert!(!app.help_shown());
    assert!(!app.quit_requested());
    app.update(&key(Key::Escape));
    assert!(app.quit_requested());
}

#[test]
fn every_binding_maps_to_its_action() {
    for (k, shift, a, ..) in ikchain::app::BINDINGS {
        assert_eq!(action_for(*k, *shift), Some(*a), "{k:?} shift={shift}");
    }
    // Shift with a key that has no Shift binding does the plain action.
    assert_eq!(action_for(Key::Char('l'), true), Some(Action::ToggleLimits));
    assert_eq!(action_for(Key::Char('z'), false), None);
}

#[test]
fn recording_saves_samples_and_the_start_pose() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app_in(d.path(), 4, 50.0);
    app.update(&mouse(400.0, 200.0));
    let start_angles = app.scene().body().angles();
    app.update(&key(Key::Char('c')));
    assert!(app.recording());
    // The frame that pressed C already solved once (and was recorded): the start pose is the
    // pose before it.
    for k in 0..9 {
        app.update(&mouse(400.0 - 5.0 * k as f64, 200.0 + 3.0 * k as f64));
    }
    app.update(&key(Key::Char('c')));
    assert!(!app.recording());
    let file = &app.saved()[0];
    assert_eq!(file.parent().unwrap(), d.path());
    let script = ikchain::script::read_script(file).unwrap();
    let Some(ikchain::script::TargetPath::Samples(samples, _)) = script.path() else {
        panic!("samples expected");
    };
    assert_eq!(
        samples.len(),
        10,
        "one sample per solved frame while recording"
    );
    assert_eq!(script.body.angles(), start_angles, "exact start pose");
    assert_eq!((script.canvas.width, script.canvas.height), (640, 480));
    assert_eq!(script.canvas.fps, 60.0);
}

#[test]
fn closing_while_recording_saves_it() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app_in(d.path(), 4, 50.0);
    app.update(&key(Key::Char('c')));
    for k in 0..5 {
        app.update(&mouse(300.0 + k as f64, 100.0));
    }
    let saved = app.shutdown().expect("a recording was running").unwrap();
    assert!(saved.exists());
    assert!(app.shutdown().is_none());
    // A second recording gets a new name, never overwriting the first.
    app.update(&key(Key::Char('c')));
    app.update(&mouse(300.0, 100.0));
    let second = app.shutdown().unwrap().unwrap();
    assert_ne!(saved, second);
}

#[test]
fn changing_the_chain_while_recording_stops_and_saves_it() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app_in(d.path(), 4, 50.0);
    app.update(&key(Key::Char('c')));
    app.update(&mouse(300.0, 100.0));
    app.update(&key(Key::Char('+')));
    assert!(!app.recording());
    assert_eq!(app.saved().len(), 1);
    assert!(app.message().unwrap().contains("recording stopped"));
}

#[test]
fn screenshot_writes_a_png_of_the_canvas() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app_in(d.path(), 4, 50.0);
    app.update(&mouse(300.0, 100.0));
    app.update(&key(Key::Char('p')));
    app.update(&key(Key::Char('p')));
    assert_eq!(app.saved().len(), 2);
    let png = std::fs::read(&app.saved()[0]).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    assert_eq!(u32::from_be_bytes(png[16..20].try_into().unwrap()), 640);
}

#[test]
fn hud_toggle_changes_the_picture() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app_in(d.path(), 4, 50.0);
    app.update(&mouse(300.0, 100.0));
    let mut a = vec![0u8; 640 * 480 * 4];
    let mut b = a.clone();
    app.draw_scene(&mut tiny_skia::PixmapMut::from_bytes(&mut a, 640, 480).unwrap());
    app.update(&key(Key::Char('u')));
    app.draw_scene(&mut tiny_skia::PixmapMut::from_bytes(&mut b, 640, 480).unwrap());
    assert_ne!(a, b);
}

#[test]
fn idle_only_when_nothing_changes() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app_in(d.path(), 4, 50.0);
    app.update(&mouse(300.0, 150.0));
    assert!(!app.idle(), "the mouse moved");
    for _ in 0..5 {
        app.update(&mouse(300.0, 150.0));
    }
    assert!(app.idle(), "converged and the same input");
    app.update(&mouse(301.0, 150.0));
    assert!(!app.idle());
    app.update(&key(Key::Char('u')));
    assert!(!app.idle(), "a key was pressed");
}

#[test]
fn a_right_drag_moves_the_base_of_every_scene_in_the_comparison() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app_in(d.path(), 4, 50.0);
    app.update(&key(Key::Char('x')));
    app.update(&mouse(400.0, 300.0));
    app.update(&Input {
        right: true,
        ..mouse(100.0, 120.0)
    });
    assert_eq!(app.scene().body().base(), DVec2::new(100.0, 120.0));
    for s in app.compare_scenes() {
        assert_eq!(
            s.body().base(),
            DVec2::new(100.0, 120.0),
            "{:?} kept its base",
            s.solver_kind()
        );
    }
}

#[test]
fn comparison_mode_runs_every_solver_on_the_same_target() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app_in(d.path(), 5, 60.0);
    app.update(&key(Key::Char('x')));
    assert_eq!(app.compare_scenes().len(), SolverKind::ALL.len());
    for _ in 0..5 {
        app.update(&mouse(450.0, 200.0));
    }
    for s in app.compare_scenes() {
        assert!(
            (s.body().effector() - DVec2::new(450.0, 200.0)).length() <= 0.1,
            "{:?} did not follow",
            s.solver_kind()
        );
    }
    let kinds: Vec<_> = app
        .compare_scenes()
        .iter()
        .map(|s| s.solver_kind())
        .collect();
    assert_eq!(kinds, SolverKind::ALL);
    // An edit restarts the comparison from the first solver's pose, for every solver.
    app.apply(Action::AddSegment);
    let first = app.compare_scenes()[0].body().clone();
    assert_eq!(first.len(), 6);
    assert!(app.compare_scenes().iter().all(|s| *s.body() == first));
    app.update(&key(Key::Char('v')));
    assert_eq!(
        app.compare_scenes().len(),
        SolverKind::ALL.len(),
        "V does not leave the comparison"
    );
    app.update(&key(Key::Char('x')));
    assert!(app.compare_scenes().is_empty());
    assert_eq!(app.scene().body().len(), 6);
}

#[test]
fn limits_shifted_or_widened_past_a_turn_stop_at_the_bound_and_stay_consistent() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app_in(d.path(), 3, 100.0);
    app.update(&key(Key::Tab));
    app.update(&key(Key::Char('l')));
    // Shifting clockwise 5 degrees at a time: the upper limit may not pass 360.
    for _ in 0..200 {
        app.update(&key(Key::Right));
    }
    let (lo, hi) = app.limits_deg()[0].unwrap();
    assert!(hi <= 360.0 && hi > 350.0, "{lo}:{hi}");
    let l = app.scene().body().joints()[0].limits.unwrap();
    assert!((l.min.to_degrees() - lo).abs() < 1e-9 && (l.max.to_degrees() - hi).abs() < 1e-9);
    // Widening: at most one turn wide.
    for _ in 0..200 {
        app.update(&key(Key::Char('.')));
    }
    let (lo, hi) = app.limits_deg()[0].unwrap();
    assert!(hi - lo <= 360.0, "{lo}:{hi}");
    let l = app.scene().body().joints()[0].limits.unwrap();
    assert!((l.min.to_degrees() - lo).abs() < 1e-9 && (l.max.to_degrees() - hi).abs() < 1e-9);
    assert!(app.message().is_some_and(|m| m.contains("one turn")));
}

#[test]
fn a_chain_has_one_target_in_the_list_and_its_effector_always_follows() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app_in(d.path(), 3, 50.0);
    let name = app.scene().body().effector_names()[0].clone();
    assert_eq!(app.active(), Some(name.as_str()));
    app.update(&mouse(400.0, 260.0));
    assert_eq!(
        app.targets(),
        &[(name.clone(), Some(DVec2::new(400.0, 260.0)))]
    );
    // A press on the tip selects no effector to pin, Backspace frees nothing: it follows on.
    let tip = app.scene().body().effector();
    app.update(&Input {
        left: true,
        ..mouse(tip.x, tip.y)
    });
    app.update(&mouse(tip.x, tip.y));
    app.update(&key(Key::Backspace));
    app.update(&mouse(380.0, 200.0));
    assert_eq!(app.target(), DVec2::new(380.0, 200.0));
    assert_eq!(app.active(), Some(name.as_str()));
    // A segment added: the new effector takes the target over and follows.
    app.update(&key(Key::Char('+')));
    let new = app.scene().body().effector_names()[0].clone();
    assert_ne!(new, name);
    assert_eq!(app.active(), Some(new.as_str()));
    assert_eq!(app.targets(), &[(new, Some(DVec2::new(380.0, 200.0)))]);
}

#[test]
fn an_edit_in_the_comparison_lands_in_every_scene_each_in_its_own_pose() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app_in(d.path(), 4, 50.0);
    app.update(&key(Key::Char('x')));
    for _ in 0..3 {
        app.update(&mouse(330.0, 130.0));
    }
    let poses: Vec<Vec<f64>> = app
        .compare_scenes()
        .iter()
        .map(|s| s.body().angles())
        .collect();
    assert!(poses.iter().any(|p| *p != poses[0]), "the solvers differ");
    app.apply(Action::Pause);
    app.apply(Action::SelectNext);
    app.apply(Action::Longer);
    for (s, before) in app.compare_scenes().iter().zip(&poses) {
        assert_eq!(
            s.body().angles(),
            *before,
            "{:?} lost its pose",
            s.solver_kind()
        );
        let l = s.body().joints()[0].length;
        assert!((l - 55.0).abs() < 1e-9, "{:?}: {l}", s.solver_kind());
    }
    // Leaving the comparison goes on from the chosen solver's own scene.
    let kind = app.scene().solver_kind();
    let own = app
        .compare_scenes()
        .iter()
        .find(|s| s.solver_kind() == kind)
        .unwrap()
        .body()
        .clone();
    app.apply(Action::ToggleCompare);
    assert_eq!(*app.scene().body(), own);
}
