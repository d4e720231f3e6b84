//! A link reproduces the scene: the scene layer drawn after opening it in a fresh app is the
//! one drawn when it was made, byte for byte; it is compact for the default chain and for a
//! playing example; a damaged, newer or too long link is refused with a plain message and
//! changes nothing.

use ikchain::DVec2;
use ikchain::app::{App, AppConfig, Input, Key, Link, MAX_LINK};
use ikchain::settings::{ChainSettings, SolverSettings};

use crate::util::playing_example as example_app;

/// The page's default: the window's chain on a 1280x720 canvas.
fn default_app() -> App {
    let config = AppConfig::from_settings(
        ChainSettings::default(),
        &SolverSettings::default(),
        (1280, 720),
        std::env::temp_dir(),
        true,
        false,
    )
    .unwrap();
    App::new(config)
}

fn scene_layer(app: &mut App) -> Vec<u8> {
    let (w, h) = app.canvas();
    let mut buf = vec![0u8; (w * h * 4) as usize];
    app.draw_scene(&mut tiny_skia::PixmapMut::from_bytes(&mut buf, w, h).unwrap());
    buf
}

/// The two pictures byte for byte (the count of differing bytes when not).
fn assert_same(a: &[u8], b: &[u8], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: sizes");
    let differing = a.iter().zip(b).filter(|(x, y)| x != y).count();
    assert_eq!(differing, 0, "{what}: {differing} bytes differ");
}

/// A pointer that never rests: every frame a new target, so every history entry differs.
fn wander(app: &mut App, frames: u64) {
    for k in 0..frames {
        let t = k as f64 * 0.37;
        app.update(&Input {
            mouse: Some(DVec2::new(
                640.0 + 300.0 * t.cos(),
                360.0 + 200.0 * (1.3 * t).sin(),
            )),
            ..Input::default()
        });
    }
}

#[test]
fn the_default_chain_comes_back_byte_for_byte_from_a_short_link() {
    let mut a = default_app();
    wander(&mut a, 300);
    let link = a.link();
    eprintln!(
        "the default chain's link after 300 frames: {} characters",
        link.len()
    );
    assert!(link.len() <= 2000, "{} characters", link.len());
    let mut b = default_app();
    b.open_link(&Link::parse(&link).unwrap()).unwrap();
    assert!(b.paused());
    assert_same(&scene_layer(&mut a), &scene_layer(&mut b), "scene layer");
    assert_eq!(a.scene().body().angles(), b.scene().body().angles());
}

#[test]
fn a_playing_example_comes_back_at_its_frame() {
    let name = "two-arms.toml";
    let mut a = example_app(name);
    for _ in 0..100 {
        a.update(&Input::default());
    }
    let link = a.link();
    eprintln!("{name}'s link at frame 100: {} characters", link.len());
    assert!(link.len() <= 2000, "{} characters", link.len());
    let parsed = Link::parse(&link).unwrap();
    assert_eq!(parsed.example(), Some((name, 100)));
    let mut b = example_app(name);
    b.open_link(&parsed).unwrap();
    assert_same(&scene_layer(&mut a), &scene_layer(&mut b), "scene layer");
    assert_eq!(b.playing(), Some((name, 100)));
    // Unpaused, both go on alike.
    b.update(&Input {
        keys: vec![Key::Space],
        ..Input::default()
    });
    a.update(&Input::default());
    assert_eq!(a.scene().body().angles(), b.scene().body().angles());
}

#[test]
fn an_edited_body_the_comparison_and_the_style_come_back() {
    let mut a = default_app();
    for k in [
        Key::Char('+'),
        Key::Char('+'),
        Key::Char('x'),
        Key::Char('h'),
    ] {
        a.update(&Input {
            keys: vec![k],
            ..Input::default()
        });
    }
    wander(&mut a, 30);
    assert_eq!(a.compare_scenes().len(), ikchain::SolverKind::ALL.len());
    let link = a.link();
    let mut b = default_app();
    b.open_link(&Link::parse(&link).unwrap()).unwrap();
    assert_eq!(b.scene().body().len(), 7);
    assert_same(&scene_layer(&mut a), &scene_layer(&mut b), "scene layer");
    // A skeleton played and then edited is written in full.
    let mut c = example_app("y-tree.toml");
    wander(&mut c, 5);
    c.update(&Input {
        keys: vec![Key::Char(']')],
        ..Input::default()
    });
    wander(&mut c, 5);
    let parsed = Link::parse(&c.link()).unwrap();
    assert!(parsed.body().unwrap().is_some());
    let mut d = default_app();
    d.open_link(&parsed).unwrap();
    assert_same(
        &scene_layer(&mut c),
        &scene_layer(&mut d),
        "edited skeleton",
    );
}

#[test]
fn bad_links_are_refused_with_what_is_wrong_and_change_nothing() {
    let mut a = default_app();
    wander(&mut a, 20);
    let good = a.link();
    let cut = &good[..good.len() / 2];
    let newer = good.replacen("ik1.", "ik2.", 1);
    let long = "ik1.".to_string() + &"A".repeat(MAX_LINK);
    let cases: [(&str, &str); 5] = [
        ("hello", "no ikchain link"),
        (&newer, "newer ikchain (format 2"),
        (cut, "damaged"),
        (&long, "too long"),
        ("ik1.!!!", "not base64"),
    ];
    for (text, says) in cases {
        let e = Link::parse(text).unwrap_err().to_string();
        assert!(e.contains(says), "{text:.40}: {e}");
    }
    // A record that decodes but does not fit: a link of a playing example opened where none plays.
    let mut played = example_app("figure-eight.toml");
    wander(&mut played, 3);
    let mut b = default_app();
    let before = scene_layer(&mut b);
    let e = b
        .open_link(&Link::parse(&played.link()).unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.contains("example"), "{e}");
    assert_same(&scene_layer(&mut b), &before, "unchanged");
}

#[test]
fn obstacles_their_clearance_and_self_collision_come_back_from_a_link() {
    let mut a = default_app();
    wander(&mut a, 30);
    a.set_clearance(4.0);
    a.update(&Input {
        mouse: Some(DVec2::new(200.0, 120.0)),
        keys: vec![Key::Char('o')],
        ..Input::default()
    });
    assert_eq!(a.obstacles().len(), 1, "{:?}", a.message());
    wander(&mut a, 20);
    let link = a.link();
    let mut b = default_app();
    b.open_link(&Link::parse(&link).unwrap()).unwrap();
    assert_eq!(b.obstacles(), a.obstacles());
    assert_eq!(b.scene().params().clearance, 4.0);
    assert_same(&scene_layer(&mut a), &scene_layer(&mut b), "scene layer");
    // A link of a scene without obstacles is the link it was (no trailing extra).
    let plain = default_app();
    assert!(!plain.link().is_empty());
    let mut c = default_app();
    c.open_link(&Link::parse(&plain.link()).unwrap()).unwrap();
    assert!(c.obstacles().is_empty());
}
