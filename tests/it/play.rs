//! A script playing in the app (the web page's examples): frame by frame the same solves as
//! `ikchain render`'s replay, whatever the mouse does; paused, it holds; at the end it starts
//! again from the script's start pose.

use ikchain::DVec2;
use ikchain::app::{Input, Key};
use ikchain::playback::scene_of;
use ikchain::script::{Script, read_script};

use crate::util::{app_for_script as app_for, root};

fn script(name: &str) -> Script {
    read_script(&root().join("examples").join(name)).unwrap()
}

/// The mouse somewhere else every frame, pressed now and then: it must not matter.
fn restless(k: u64) -> Input {
    Input {
        mouse: Some(DVec2::new(37.0 + 13.0 * k as f64, 400.0 - 7.0 * k as f64)),
        left: k.is_multiple_of(5),
        ..Input::default()
    }
}

/// The replay's pose after solving frames `0..n`.
fn replayed(s: &Script, n: u64) -> Vec<f64> {
    let mut scene = scene_of(s).unwrap();
    let fps = s.canvas.fps;
    for k in 0..n {
        scene.set_active(s.active_at(k));
        scene.step_all(&s.targets_at(k, fps)).unwrap();
    }
    scene.body().angles()
}

#[test]
fn a_playing_script_solves_what_the_replay_solves() {
    for name in ["figure-eight.toml", "two-arms.toml", "stiffness.toml"] {
        let s = script(name);
        let mut app = app_for(&s);
        app.play(s.clone(), name).unwrap();
        for k in 0..40 {
            assert_eq!(app.playing(), Some((name, k)));
            app.update(&restless(k));
        }
        assert_eq!(app.scene().body().angles(), replayed(&s, 40), "{name}");
    }
}

#[test]
fn a_paused_play_holds_and_the_end_starts_it_again() {
    let name = "figure-eight.toml";
    let s = script(name);
    let frames = s.frame_count();
    let mut app = app_for(&s);
    let start = app.scene().body().angles();
    app.play(s.clone(), name).unwrap();
    for k in 0..10 {
        app.update(&restless(k));
    }
    app.update(&Input {
        keys: vec![Key::Space],
        ..Input::default()
    });
    assert!(app.paused());
    let held = app.scene().body().angles();
    let at = app.playing().unwrap().1;
    for k in 0..5 {
        app.update(&restless(k));
    }
    assert_eq!(app.playing().unwrap().1, at);
    assert_eq!(app.scene().body().angles(), held);
    app.update(&Input {
        keys: vec![Key::Space],
        ..Input::default()
    });
    while app.playing().unwrap().1 != 0 {
        app.update(&Input::default());
    }
    assert_eq!(
        app.scene().body().angles(),
        start,
        "{frames} frames, then frame 0"
    );
    assert_eq!(app.scene().frame(), 0);
}

#[test]
fn a_script_of_another_body_is_refused_and_an_edit_stops_the_play() {
    let mut app = app_for(&script("figure-eight.toml"));
    let e = app
        .play(script("two-arms.toml"), "two-arms.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("two-arms.toml") && e.contains("bones"), "{e}");
    app.play(script("figure-eight.toml"), "figure-eight.toml")
        .unwrap();
    app.update(&Input {
        keys: vec![Key::Char('+')],
        ..Input::default()
    });
    app.update(&Input::default());
    assert_eq!(app.playing(), None);
}
