//! The app's views without a window: step mode (`N`), the landscape (`E`), and values set by
//! number in a shell that does not quit.

use ikchain::DVec2;
use ikchain::app::{App, Input, Key};

use super::app::{app_in, key, mouse};

fn keys_with(k: Key, shift: bool, at: (f64, f64)) -> Input {
    Input {
        mouse: Some(DVec2::new(at.0, at.1)),
        shift,
        keys: vec![k],
        ..Input::default()
    }
}

fn draw(app: &mut App) -> Vec<u8> {
    let mut px = tiny_skia::Pixmap::new(640, 480).unwrap();
    app.draw(&mut px.as_mut());
    px.data().to_vec()
}

/// N freezes the live solve and steps through the last one; Shift+N goes back; N past the
/// last or Esc leaves (Esc then quits only outside step mode); Space + N steps the solve
/// before the pause; each iteration shown is a different picture.
#[test]
fn step_mode_freezes_and_steps_through_the_last_solve() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app_in(d.path(), 5, 60.0);
    app.update(&mouse(420.0, 120.0));
    let frozen = app.scene().body().angles();
    let total = app.scene().last_report().iterations;
    assert!(
        total >= 2,
        "the first solve takes a few iterations ({total})"
    );
    app.update(&keys_with(Key::Char('n'), false, (200.0, 300.0)));
    assert_eq!(app.stepping(), Some((1, total)));
    // Frozen: the mouse moved, nothing was solved.
    app.update(&mouse(150.0, 350.0));
    assert_eq!(app.scene().body().angles(), frozen);
    let first = draw(&mut app);
    app.update(&keys_with(Key::Char('n'), false, (150.0, 350.0)));
    assert_eq!(app.stepping(), Some((2, total)));
    let second = draw(&mut app);
    assert_ne!(first, second, "iteration 2 looks like iteration 1");
    app.update(&keys_with(Key::Char('n'), true, (150.0, 350.0)));
    assert_eq!(app.stepping(), Some((1, total)));
    assert_eq!(draw(&mut app), first, "back one shows iteration 1 again");
    // Esc leaves step mode and does not quit.
    app.update(&keys_with(Key::Escape, false, (150.0, 350.0)));
    assert_eq!(app.stepping(), None);
    assert!(!app.quit_requested());
    // Live again: the chain follows the mouse.
    app.update(&mouse(150.0, 350.0));
    assert_ne!(app.scene().body().angles(), frozen);
    // N past the last iteration leaves.
    app.update(&mouse(430.0, 300.0));
    let n = app.scene().last_report().iterations;
    for k in 1..=n {
        app.update(&keys_with(Key::Char('n'), false, (430.0, 300.0)));
        assert_eq!(app.stepping(), Some((k, n)));
    }
    app.update(&keys_with(Key::Char('n'), false, (430.0, 300.0)));
    assert_eq!(app.stepping(), None);
    // Space, then N: the solve before the pause.
    app.update(&mouse(250.0, 150.0));
    let n = app.scene().last_report().iterations;
    app.update(&key(Key::Space));
    app.update(&keys_with(Key::Char('n'), false, (250.0, 150.0)));
    assert_eq!(app.stepping(), Some((1, n)));
    app.update(&key(Key::Escape));
    app.update(&key(Key::Escape));
    assert!(app.quit_requested(), "Esc outside step mode quits");
}

/// E shows the landscape of the selected joint and its parent (the first two without a
/// selection), live and in step mode, and the picture changes with it.
#[test]
fn e_shows_the_landscape_of_the_selected_joint_and_its_parent() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app_in(d.path(), 4, 60.0);
    app.update(&mouse(420.0, 160.0));
    let plain = draw(&mut app);
    app.update(&keys_with(Key::Char('e'), false, (420.0, 160.0)));
    assert!(app.landscape_shown());
    let with = draw(&mut app);
    assert_ne!(plain, with);
    assert_eq!(app.landscape().unwrap().joints, (0, 1));
    // Select joint 2: its parent is 1.
    app.update(&key(Key::Tab));
    app.update(&key(Key::Tab));
    app.update(&key(Key::Tab));
    assert_eq!(app.selected(), Some(2));
    draw(&mut app);
    assert_eq!(app.landscape().unwrap().joints, (1, 2));
    // The target has not moved for frames, so the last solves took no iterations: N shows
    // the last one that did.
    let moved = app.scene().explain_last().unwrap().iterations.len();
    assert!(moved > 0);
    app.update(&keys_with(Key::Char('n'), false, (420.0, 160.0)));
    assert_eq!(app.stepping(), Some((1, moved)));
    draw(&mut app);
    assert_eq!(app.landscape().unwrap().joints, (1, 2));
    app.update(&keys_with(Key::Char('e'), false, (420.0, 160.0)));
    assert!(!app.landscape_shown());
}

/// The page's values set by number: the selected joint's length, limits and stiffness, the
/// probe and the iteration limit, within the ranges the keys keep; a bad length is said and
/// changes nothing; a shell that does not quit ignores Esc outside the step mode and its help
/// says what Esc does there.
#[test]
fn values_set_by_number_and_a_shell_that_does_not_quit() {
    let d = tempfile::tempdir().unwrap();
    let mut app = app_in(d.path(), 5, 60.0);
    app.select(Some(2));
    app.set_joint_length(2, 75.0);
    app.set_joint_limits(2, Some((-30.0, 40.0)));
    app.set_joint_stiffness(2, 3.0);
    let j = app.scene().body().joints()[2];
    assert_eq!(j.length, 75.0);
    assert_eq!(j.stiffness, 3.0);
    assert_eq!(app.limits_deg()[2], Some((-30.0, 40.0)));
    app.set_joint_length(2, -4.0);
    assert_eq!(app.scene().body().joints()[2].length, 75.0);
    assert!(
        app.message().is_some_and(|m| m.contains("length")),
        "{:?}",
        app.message()
    );
    app.set_joint_limits(2, None);
    assert_eq!(app.limits_deg()[2], None);
    app.set_probe_deg(1000.0);
    assert_eq!(app.probe_deg(), 45.0);
    app.set_max_iterations(0);
    assert_eq!(app.scene().params().max_iterations, 1);
    app.set_quits(false);
    app.update(&key(Key::Escape));
    assert!(!app.quit_requested());
    app.update(&key(Key::Char('h')));
    let px = draw(&mut app);
    assert!(!px.is_empty());
    let help = ikchain::app::help_lines(false);
    assert!(help.iter().any(|l| l.starts_with("Esc     quit")));
    assert!(ikchain::app::NO_QUIT_HELP.starts_with("Esc"));
    app.set_quits(true);
    app.update(&key(Key::Escape));
    assert!(app.quit_requested());
}
