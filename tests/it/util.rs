//! What the tests share: running the binary, what it printed, the listing of a folder, PNG
//! decoding, and the property tests' strategies (random joints, some limited, some stiff, and
//! chains) with their case count.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use ikchain::{DVec2, Joint, Limits, Skeleton};
use proptest::prelude::*;

/// Sends `sig` (a name such as `TERM`) to a child with kill(1).
#[cfg(unix)]
pub fn signal(child: &std::process::Child, sig: &str) {
    let ok = Command::new("kill")
        .args([&format!("-{sig}"), &child.id().to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok, "kill -{sig}");
}

/// The `ikchain` binary under test.
pub const BIN: &str = env!("CARGO_BIN_EXE_ikchain");

/// The repository's root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Runs `ikchain ARGS` in `dir`.
pub fn ikchain(dir: &Path, args: &[&str]) -> Output {
    ikchain_env(dir, args, None)
}

/// Runs `ikchain ARGS` in `dir`, with `PATH` replaced when given (fake ffmpegs).
pub fn ikchain_env(dir: &Path, args: &[&str], path_env: Option<&str>) -> Output {
    let mut cmd = Command::new(BIN);
    cmd.args(args).current_dir(dir);
    if let Some(p) = path_env {
        cmd.env("PATH", p);
    }
    cmd.output().expect("run ikchain")
}

/// Bytes as text, lossily.
pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// What a run printed on stderr.
pub fn stderr(o: &Output) -> String {
    text(&o.stderr)
}

/// Asserts a failure with exit `code`, no panic, and every needle in stderr.
pub fn assert_fails(o: &Output, code: i32, needles: &[&str]) {
    let err = stderr(o);
    assert_eq!(
        o.status.code(),
        Some(code),
        "stdout: {}\nstderr: {err}",
        text(&o.stdout)
    );
    assert!(!err.contains("panicked"), "panic: {err}");
    for n in needles {
        assert!(err.contains(n), "expected {n:?} in stderr\nactual: {err}");
    }
}

/// A PNG file as width, height and RGBA bytes.
pub fn decode_png(path: &Path) -> (u32, u32, Vec<u8>) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut dec = png::Decoder::new(std::io::BufReader::new(file));
    dec.set_transformations(png::Transformations::EXPAND | png::Transformations::ALPHA);
    let mut reader = dec.read_info().expect("png header");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("png frame");
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// A joint: length 1..200 px, any angle, limits 40% of the time, stiffness half the time.
pub fn joint() -> impl Strategy<Value = Joint> {
    (
        1.0f64..200.0,
        -3.2f64..3.2,
        prop::option::weighted(0.4, (-2.5f64..2.5, 0.0f64..2.0)),
        prop_oneof![Just(0.0), 0.0f64..5.0],
    )
        .prop_map(|(length, angle, lim, stiffness)| Joint {
            length,
            angle,
            limits: lim.map(|(lo, w)| Limits::new(lo, lo + w).unwrap()),
            stiffness,
            slide: None,
        })
}

/// A chain of 1 to 11 such joints with its base anywhere in ±500 px.
pub fn chain() -> impl Strategy<Value = Skeleton> {
    (
        prop::collection::vec(joint(), 1..12),
        -500.0f64..500.0,
        -500.0f64..500.0,
    )
        .prop_map(|(j, x, y)| Skeleton::from_joints(DVec2::new(x, y), j).unwrap())
}

/// Cases per property: `default` (what CI runs), or `PROPTEST_CASES` from the environment for
/// a long run (`PROPTEST_CASES=100000 cargo test --release`).
pub fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// The names in `dir`, sorted (to check that nothing else was written).
pub fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Asserts that the PNG frames in `dir` (in name order) are `live`'s RGBA buffers, byte for
/// byte: a replay equals what the app drew.
/// Renders the recording `saved` into PNG frames in `dir/frames` and checks them against the
/// window's frames `live`, pixel for pixel.
pub fn assert_replays_live(saved: &Path, dir: &Path, live: &[Vec<u8>], name: &str) {
    let out = dir.join("frames");
    let o = Command::new(BIN)
        .args([
            "render",
            saved.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_same_frames(&out, live, name);
}

pub fn assert_same_frames(dir: &Path, live: &[Vec<u8>], name: &str) {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert_eq!(files.len(), live.len(), "{name}: frame count");
    for (k, (file, expected)) in files.iter().zip(live).enumerate() {
        let replayed = decode_png(file).2;
        let differing = replayed
            .chunks_exact(4)
            .zip(expected.chunks_exact(4))
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(differing, 0, "{name} frame {k}: {differing} pixels differ");
    }
}

/// The app a shell builds for `examples/NAME`: the script's body, solver and canvas (what the
/// web page does), playing it from frame 0.
pub fn playing_example(name: &str) -> ikchain::app::App {
    let s = ikchain::script::read_script(&root().join("examples").join(name)).unwrap();
    let mut app = app_for_script(&s);
    app.play(s, name).unwrap();
    app
}

/// The app a shell builds for a script, not yet playing it.
pub fn app_for_script(s: &ikchain::script::Script) -> ikchain::app::App {
    let scene = ikchain::playback::scene_of(s).unwrap();
    ikchain::app::App::new(ikchain::app::AppConfig {
        body: scene.body().clone(),
        effectors: None,
        kind: scene.solver_kind(),
        params: scene.params(),
        canvas: (s.canvas.width, s.canvas.height),
        out_dir: std::env::temp_dir(),
        style: ikchain::Style::default(),
        compare: false,
    })
}

/// A small seeded generator (SplitMix64), so that every run draws the same cases.
pub struct Rng(pub u64);

impl Rng {
    /// The next number in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The next number in [lo, hi).
    pub fn within(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// The JSON lines of a successful `ikchain solve`, parsed.
pub fn json_lines(out: &Output) -> Vec<serde_json::Value> {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}
