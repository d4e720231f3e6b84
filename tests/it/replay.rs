//! Replay equals live: a scripted mouse path drives the app loop while it records; the frames
//! the app loop drew (its scene layer, what `draw` paints before the live-only panel) are kept;
//! `ikchain render` on the saved recording must give the same frames, byte for byte.

use std::process::Command;

use crate::util::{BIN, assert_same_frames};
use ikchain::Style;
use ikchain::app::{App, AppConfig, Input, Key};
use ikchain::{DVec2, Joint, Limits, Skeleton, SolveParams, SolverKind};

#[test]
fn replayed_recording_draws_the_frames_the_app_drew() {
    replay_equals_live(false);
}

#[test]
fn replayed_comparison_draws_the_frames_the_app_drew() {
    replay_equals_live(true);
}

fn replay_equals_live(compare: bool) {
    let dir = tempfile::tempdir().unwrap();
    let (w, h) = (320u32, 240u32);
    // A chain with a limit and a stiff joint, so the replay has something to get wrong.
    let joints = vec![
        Joint::new(50.0, 0.3),
        Joint {
            limits: Some(Limits::from_degrees(-70.0, 70.0).unwrap()),
            ..Joint::new(40.0, 0.2)
        },
        Joint {
            stiffness: 2.0,
            ..Joint::new(30.0, -0.4)
        },
        Joint::new(20.0, 0.1),
    ];
    let chain = Skeleton::from_joints(DVec2::new(150.0, 130.0), joints).unwrap();
    let mut app = App::new(AppConfig {
        body: chain,
        effectors: None,
        kind: SolverKind::Gradient,
        params: SolveParams::default(),
        canvas: (w, h),
        out_dir: dir.path().to_path_buf(),
        style: Style::default(),
        compare,
    })
    .with_files(Box::new(ikchain::export::Folder));
    // Some frames before the recording: it must not matter.
    for k in 0..10 {
        app.update(&Input {
            mouse: Some(DVec2::new(200.0 + k as f64, 80.0)),
            ..Input::default()
        });
    }
    let mut live = Vec::new();
    let mut buf = vec![0u8; (w * h * 4) as usize];
    for k in 0..45 {
        let t = k as f64 * 0.15;
        let input = Input {
            mouse: Some(DVec2::new(
                160.0 + 90.0 * t.cos(),
                120.0 + 70.0 * (2.0 * t).sin(),
            )),
            keys: if k == 0 { vec![Key::Char('c')] } else { vec![] },
            ..Input::default()
        };
        app.update(&input);
        let mut pm = tiny_skia::PixmapMut::from_bytes(&mut buf, w, h).unwrap();
        app.draw_scene(&mut pm);
        live.push(buf.clone());
    }
    let saved = app.shutdown().expect("recording").unwrap();
    let text = std::fs::read_to_string(&saved).unwrap();
    assert_eq!(text.contains("compare = true"), compare, "{text}");
    // New recordings keep the limits in radians, bit for bit; recordings made before kept
    // them in degrees, and still replay identically.
    assert!(text.contains("\nlimits_rad = "), "{text}");
    let old: String = text
        .lines()
        .map(|l| {
            if l.starts_with("limits_rad = ") {
                "limits = [\"none\", [-70.0, 70.0], \"none\", \"none\"]".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let before = dir.path().join("recorded-before.toml");
    std::fs::write(&before, old).unwrap();
    for (name, script) in [("frames", &saved), ("frames-before", &before)] {
        let out = dir.path().join(name);
        let o = Command::new(BIN)
            .args([
                "render",
                script.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert_same_frames(&out, &live, name);
    }
}
