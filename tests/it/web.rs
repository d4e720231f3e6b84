//! The web page in headless Chromium: `web/build.sh` builds it, python's static server serves
//! `web/dist` on 127.0.0.1, and `web/test/browser.mjs` (playwright-core driving Debian's
//! `/usr/bin/chromium`) moves the pointer to four points and finds the effector under each,
//! presses V, + and P, and plays a fixed input sequence whose scene layer must match the
//! native app's, written here. Outside CI, a browser, Node.js, playwright-core or wasm target
//! missing when the tests are built makes `cargo test` list the test as ignored with the reason
//! (build.rs); under CI (`CI` set) it runs, and a missing one fails.

use std::path::Path;
use std::process::{Child, Command, Stdio};

use ikchain::DVec2;
use ikchain::app::{App, AppConfig, Input, Key};
use ikchain::settings::{ChainSettings, SolverSettings};

use crate::util::root;

/// The canvas of the comparison (the page's default).
const SIZE: (u32, u32) = (1280, 720);

/// The fixed inputs: the pointer on a path, a few keys (a segment added, the next solver, a
/// joint selected and lengthened, the next solver again), time steps of 1/60 s.
fn inputs() -> Vec<Input> {
    let c = DVec2::new(SIZE.0 as f64 / 2.0, SIZE.1 as f64 / 2.0);
    (0..120)
        .map(|k| {
            let a = k as f64 * 0.05;
            let keys = match k {
                20 => vec![Key::Char('+')],
                40 => vec![Key::Char('v')],
                60 => vec![Key::Tab, Key::Tab],
                61 => vec![Key::Up],
                90 => vec![Key::Char('v')],
                _ => Vec::new(),
            };
            Input {
                mouse: Some(c + DVec2::new(260.0 * a.cos(), 180.0 * (1.3 * a).sin())),
                keys,
                time: 1.0 + k as f64 / 60.0,
                ..Input::default()
            }
        })
        .collect()
}

/// A key as the page passes it (web/src/lib.rs, `key_of`).
fn page_code(k: Key) -> u32 {
    match k {
        Key::Tab => 1,
        Key::Up => 2,
        Key::Down => 3,
        Key::Left => 4,
        Key::Right => 5,
        Key::Space => 6,
        Key::Escape => 7,
        Key::F1 => 8,
        Key::Backspace => 9,
        Key::Delete => 10,
        Key::Char(c) => 256 + c as u32,
    }
}

/// The native app the page starts (the window's default chain), driven by the inputs: its
/// scene layer.
fn native_scene(dir: &Path) -> Vec<u8> {
    let config = AppConfig::from_settings(
        ChainSettings::default(),
        &SolverSettings::default(),
        SIZE,
        dir.to_path_buf(),
        true,
        false,
    )
    .unwrap();
    // Without a place for files, as on the page: every file is a download.
    let mut app = App::new(config);
    for input in inputs() {
        app.update(&input);
    }
    let mut rgba = vec![0u8; (SIZE.0 * SIZE.1 * 4) as usize];
    let mut pm = ikchain::render::PixmapMut::from_bytes(&mut rgba, SIZE.0, SIZE.1).unwrap();
    app.draw_scene(&mut pm);
    rgba
}

/// What is missing to run the page's test, if anything.
fn missing() -> Option<String> {
    let ok = |cmd: &str, args: &[&str]| {
        Command::new(cmd)
            .args(args)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success())
    };
    if !Path::new("/usr/bin/chromium").exists() {
        return Some("/usr/bin/chromium (apt-get install chromium)".into());
    }
    if !ok("node", &["--version"]) {
        return Some("node".into());
    }
    if !root()
        .join("web/test/node_modules/playwright-core")
        .exists()
    {
        return Some("playwright-core (npm ci --prefix web/test)".into());
    }
    let targets = Command::new("rustup")
        .args(["target", "list", "--installed"])
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
        .unwrap_or_default();
    if !targets
        .lines()
        .any(|l| l.trim() == "wasm32-unknown-unknown")
    {
        return Some(
            "the wasm32-unknown-unknown target (rustup target add wasm32-unknown-unknown)".into(),
        );
    }
    None
}

struct Server(Child);

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
#[cfg_attr(
    not(ikchain_web_tests),
    ignore = "needs /usr/bin/chromium, node, `npm ci --prefix web/test` and `rustup target add wasm32-unknown-unknown` when the tests are built"
)]
fn the_page_runs_the_app_in_headless_chromium() {
    if let Some(what) = missing() {
        assert!(
            std::env::var_os("CI").is_none(),
            "web: under CI, and {what} is missing"
        );
        eprintln!("web: skipped: {what} is missing (under CI this fails)");
        return;
    }
    let web = root().join("web");
    let status = Command::new(web.join("build.sh")).status().unwrap();
    assert!(status.success(), "web/build.sh failed");

    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("scene.rgba");
    std::fs::write(&reference, native_scene(dir.path())).unwrap();
    let frames: Vec<serde_json::Value> = inputs()
        .iter()
        .map(|i| {
            let m = i.mouse.unwrap();
            serde_json::json!({
                "x": m.x, "y": m.y, "time": i.time,
                "keys": i.keys.iter().map(|&k| page_code(k)).collect::<Vec<_>>(),
            })
        })
        .collect();
    let inputs_file = dir.path().join("inputs.json");
    std::fs::write(&inputs_file, serde_json::to_string(&frames).unwrap()).unwrap();

    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let _server = Server(
        Command::new("python3")
            .args([
                "-m",
                "http.server",
                &port.to_string(),
                "--bind",
                "127.0.0.1",
                "-d",
            ])
            .arg(web.join("dist"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("python3 -m http.server"),
    );
    // Up when it answers.
    let url = format!("http://127.0.0.1:{port}/");
    for _ in 0..100 {
        if std::net::TcpStream::connect(("127.0.0.1", port)).is_ok() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    // A chain file with an error, for the drop: the page must say what the command line says.
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[chain]\nsegments = 3\nlength = -4\n").unwrap();
    let cli = crate::util::ikchain(
        dir.path(),
        &["solve", "--chain", "bad.toml", "--target", "1,1"],
    );
    let cli_message = crate::util::stderr(&cli)
        .trim()
        .trim_start_matches("ikchain: error: ")
        .to_string();
    assert!(
        cli_message.starts_with("bad.toml:3:10: chain.length"),
        "{cli_message}"
    );

    // Every file under examples/, as the page's menu must list them (sorted paths below it).
    let mut examples = Vec::new();
    for e in std::fs::read_dir(root().join("examples"))
        .unwrap()
        .flatten()
    {
        let name = e.file_name().to_string_lossy().into_owned();
        if e.path().is_dir() {
            for f in std::fs::read_dir(e.path()).unwrap().flatten() {
                examples.push(format!("{name}/{}", f.file_name().to_string_lossy()));
            }
        } else if name.ends_with(".toml") {
            examples.push(name);
        }
    }
    examples.sort();
    let out = Command::new("node")
        .arg(web.join("test/browser.mjs"))
        .env(
            "IKCHAIN_EXAMPLES",
            serde_json::to_string(&examples).unwrap(),
        )
        .current_dir(web.join("test"))
        .env("IKCHAIN_URL", &url)
        .env("IKCHAIN_INPUTS", &inputs_file)
        .env("IKCHAIN_REFERENCE", &reference)
        .env("IKCHAIN_OUT", dir.path())
        .env("IKCHAIN_MAX_DIFF", MAX_DIFF.to_string())
        .env("IKCHAIN_BAD_FILE", &bad)
        .env(
            "IKCHAIN_SKELETON_FILE",
            root().join("examples/skeletons/y.toml"),
        )
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    eprintln!("web: {stdout}");
    eprintln!("web: steps:\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        out.status.success(),
        "the browser test failed: {stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let results: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    // The page's screenshots (devicePixelRatio 1 and 2) stay for a look, and for docs/web.png.
    let shots = std::env::temp_dir().join("ikchain-web-screenshots");
    if std::fs::create_dir_all(&shots).is_ok() {
        for name in [
            "page.png",
            "page-dpr2.png",
            "skeleton.png",
            "page-slide.png",
            "page-manipulability.png",
            "page-obstacle.png",
        ] {
            let _ = std::fs::copy(dir.path().join(name), shots.join(name));
        }
        eprintln!("web: screenshots in {}", shots.display());
    }
    assert_eq!(
        results["drop_message"],
        cli_message.as_str(),
        "the page's error is the CLI's"
    );
    assert_eq!(results["dropped_joints"], 7);
    // The module's size limit (1.5 MiB), met with Binaryen's wasm-opt (web/build.sh), which CI
    // installs; a build without it is only told.
    let wasm = results["wasm_bytes"].as_u64().unwrap_or(u64::MAX);
    let optimised = std::env::var_os("CI").is_some()
        || Command::new("wasm-opt").arg("--version").output().is_ok();
    if optimised {
        assert!(
            wasm <= 1_572_864,
            "the page's module is {wasm} bytes (at most 1,572,864)"
        );
    } else if wasm > 1_572_864 {
        eprintln!("web: the module is {wasm} bytes: install binaryen (wasm-opt) to meet 1,572,864");
    }
    assert_eq!(
        results["skeleton_bones"], 3,
        "a dropped skeleton file runs the skeleton app"
    );

    // The page's GIF of examples/figure-eight.toml is `ikchain render`'s, byte for byte (so its
    // 120 frames decode to the same pixels).
    let native = dir.path().join("native.gif");
    let script = ikchain::script::read_script(&root().join("examples/figure-eight.toml")).unwrap();
    let gif_opts = ikchain::export::RenderOptions {
        output: native.clone(),
        format: Some(ikchain::export::Format::Gif),
        size: None,
        fps: None,
        frames: None,
        trace: None,
        hud: true,
        force: false,
    };
    ikchain::export::render_script(&script, &gif_opts, |_, _| {}).unwrap();
    let page_gif = std::fs::read(dir.path().join("page.gif")).unwrap();
    let native_gif = std::fs::read(&native).unwrap();
    let mut decoder = gif::DecodeOptions::new()
        .read_info(page_gif.as_slice())
        .unwrap();
    let mut gif_frames = 0;
    while decoder.read_next_frame().unwrap().is_some() {
        gif_frames += 1;
    }
    assert_eq!(gif_frames, 120, "the page's GIF has {gif_frames} frames");
    assert!(
        page_gif == native_gif,
        "the page's GIF ({} bytes) is not ikchain render's ({} bytes)",
        page_gif.len(),
        native_gif.len()
    );

    // The page's recording (C) replays in `ikchain render` to the scene layer the page drew at
    // its last recorded frame, byte for byte.
    let script = ikchain::script::read_script(&dir.path().join("recording.toml")).unwrap();
    let last = script.frame_count() - 1;
    let frames = dir.path().join("replay");
    let opts = ikchain::export::RenderOptions {
        output: frames.clone(),
        format: Some(ikchain::export::Format::Png),
        size: None,
        fps: None,
        frames: Some((last, last + 1)),
        trace: None,
        hud: true,
        force: false,
    };
    ikchain::export::render_script(&script, &opts, |_, _| {}).unwrap();
    let (w, h, replayed) = crate::util::decode_png(&frames.join(format!("frame_{last:05}.png")));
    assert_eq!((w, h), SIZE);
    let page = std::fs::read(dir.path().join("recorded.rgba")).unwrap();
    assert!(
        replayed == page,
        "the page's recording replays to other pixels"
    );
}

/// The largest difference of a channel between the page's scene layer and the native one.
const MAX_DIFF: u8 = 0;
