//! `ikchain render` end to end: every format, the trace, `--frames` and `--size`, and the rules
//! that keep files safe (no overwrite without `--force`, no half file after an error).

use crate::util::{assert_fails, ikchain, ikchain_env, listing, stderr};
use std::os::unix::fs::PermissionsExt;
use std::path::Path;
use std::process::{Command, Output};

const SCRIPT: &str = r#"
[canvas]
width = 160
height = 120
fps = 20
[chain]
segments = 4
length = 20
base = [80, 60]
[path]
shape = "circle"
center = [90, 60]
radius = 30
duration = 1
"#;

fn setup() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.toml"), SCRIPT).unwrap();
    dir
}

fn assert_ok(o: &Output) {
    assert!(o.status.success(), "failed: {}", stderr(o));
    assert!(!stderr(o).contains("panicked"));
}

#[test]
fn png_sequence_into_a_new_folder() {
    let d = setup();
    let o = ikchain(d.path(), &["render", "s.toml", "-o", "frames"]);
    assert_ok(&o);
    let files = listing(&d.path().join("frames"));
    assert_eq!(files.len(), 20);
    assert_eq!(files[0], "frame_00000.png");
    assert_eq!(files[19], "frame_00019.png");
    // Not a terminal: no progress bar, one summary line.
    assert_eq!(stderr(&o).lines().count(), 1, "{}", stderr(&o));
    assert_eq!(listing(d.path()), vec!["frames", "s.toml"]);
}

#[test]
fn an_unknown_extension_is_refused_unless_the_format_is_given() {
    let d = setup();
    for name in ["out.avi", "clip.MOV", "frames.v2"] {
        let o = ikchain(d.path(), &["render", "s.toml", "-o", name]);
        let ext = name.rsplit_once('.').unwrap().1.to_ascii_lowercase();
        assert_fails(
            &o,
            2,
            &[
                "--output",
                name,
                &format!(".{ext} is no format"),
                ".gif",
                ".webm",
                "--format",
            ],
        );
    }
    assert_eq!(listing(d.path()), vec!["s.toml"]);
    // A folder: no extension, a name ending in /, or any name with --format png.
    assert_ok(&ikchain(
        d.path(),
        &["render", "s.toml", "-o", "dir.d/", "--frames", "0..2"],
    ));
    assert_ok(&ikchain(
        d.path(),
        &[
            "render", "s.toml", "-o", "out.avi", "--format", "png", "--frames", "0..2",
        ],
    ));
    assert_eq!(listing(&d.path().join("out.avi")).len(), 2);
    assert_eq!(listing(&d.path().join("dir.d")).len(), 2);
}

#[test]
fn frames_range_names_files_by_frame_number() {
    let d = setup();
    assert_ok(&ikchain(
        d.path(),
        &["render", "s.toml", "-o", "f", "--frames", "5..8"],
    ));
    assert_eq!(
        listing(&d.path().join("f")),
        vec!["frame_00005.png", "frame_00006.png", "frame_00007.png"]
    );
}

#[test]
fn trace_has_header_and_a_row_per_frame_and_size_does_not_change_motion() {
    let d = setup();
    assert_ok(&ikchain(
        d.path(),
        &["render", "s.toml", "-o", "a", "--trace", "a.csv"],
    ));
    assert_ok(&ikchain(
        d.path(),
        &[
            "render", "s.toml", "-o", "b", "--trace", "b.csv", "--size", "333x101",
        ],
    ));
    let a = std::fs::read_to_string(d.path().join("a.csv")).unwrap();
    let b = std::fs::read_to_string(d.path().join("b.csv")).unwrap();
    let lines: Vec<&str> = a.lines().collect();
    assert_eq!(
        lines[0],
        "frame,target_x,target_y,effector_x,effector_y,error,iterations,converged,angle_0,angle_1,angle_2,angle_3"
    );
    assert_eq!(lines.len(), 21);
    assert_eq!(a, b, "the solves must not depend on the output size");
    let png = std::fs::read(d.path().join("b/frame_00000.png")).unwrap();
    // IHDR width and height.
    assert_eq!(u32::from_be_bytes(png[16..20].try_into().unwrap()), 333);
    assert_eq!(u32::from_be_bytes(png[20..24].try_into().unwrap()), 101);
    // The trace is consistent with itself: the effector is within `error` of the target.
    let row: Vec<f64> = lines[10]
        .split(',')
        .take(6)
        .map(|v| v.parse().unwrap())
        .collect();
    let dist = ((row[1] - row[3]).powi(2) + (row[2] - row[4]).powi(2)).sqrt();
    assert!((dist - row[5]).abs() < 1e-9, "{row:?}");
}

#[test]
fn gif_and_apng_have_every_frame() {
    let d = setup();
    assert_ok(&ikchain(d.path(), &["render", "s.toml", "-o", "a.gif"]));
    let f = std::fs::File::open(d.path().join("a.gif")).unwrap();
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts.read_info(f).unwrap();
    let mut n = 0;
    while dec.read_next_frame().unwrap().is_some() {
        n += 1;
    }
    assert_eq!(n, 20);
    assert_eq!((dec.width(), dec.height()), (160, 120));

    assert_ok(&ikchain(d.path(), &["render", "s.toml", "-o", "a.png"]));
    let dec = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(d.path().join("a.png")).unwrap(),
    ));
    let reader = dec.read_info().unwrap();
    let actl = reader.info().animation_control().expect("APNG");
    assert_eq!(actl.num_frames, 20);
    // One frame: a plain PNG.
    assert_ok(&ikchain(
        d.path(),
        &["render", "s.toml", "-o", "one.png", "--frames", "3..4"],
    ));
    let dec = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(d.path().join("one.png")).unwrap(),
    ));
    assert!(
        dec.read_info()
            .unwrap()
            .info()
            .animation_control()
            .is_none()
    );
}

fn have_ffmpeg() -> bool {
    Command::new("ffmpeg").arg("-version").output().is_ok()
}

#[test]
fn mp4_and_webm_through_ffmpeg() {
    if !have_ffmpeg() {
        assert!(
            std::env::var_os("CI").is_none(),
            "ffmpeg must be installed under CI"
        );
        eprintln!("skipped: ffmpeg is not installed");
        return;
    }
    let d = setup();
    // 161x121 is odd: the video is grown to even sizes.
    for out in ["a.mp4", "a.webm"] {
        let o = ikchain(
            d.path(),
            &["render", "s.toml", "-o", out, "--size", "161x121"],
        );
        assert_ok(&o);
        let probe = Command::new("ffprobe")
            .args(["-v", "error", "-count_frames", "-select_streams", "v:0"])
            .args([
                "-show_entries",
                "stream=nb_read_frames,width,height",
                "-of",
                "csv=p=0",
            ])
            .arg(d.path().join(out))
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&probe.stdout).trim().to_string();
        assert_eq!(text, "162,122,20", "{out}: {text}");
    }
}

#[test]
fn missing_ffmpeg_says_how_to_install_it() {
    let d = setup();
    let o = ikchain_env(d.path(), &["render", "s.toml", "-o", "a.mp4"], Some(""));
    assert_fails(&o, 1, &["ffmpeg", "apt-get install ffmpeg", ".gif"]);
    assert_eq!(listing(d.path()), vec!["s.toml"]);
}

#[test]
fn ffmpeg_failing_halfway_leaves_no_file_and_shows_what_it_said() {
    let d = setup();
    let bin = d.path().join("bin");
    std::fs::create_dir(&bin).unwrap();
    let fake = bin.join("ffmpeg");
    // Reads a little, complains and exits: as a broken codec would.
    std::fs::write(
        &fake,
        "#!/bin/sh\nhead -c 1000 >/dev/null\necho 'codec exploded' >&2\nexit 3\n",
    )
    .unwrap();
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let path = format!("{}:/usr/bin:/bin", bin.display());
    let o = ikchain_env(d.path(), &["render", "s.toml", "-o", "a.mp4"], Some(&path));
    assert_fails(&o, 1, &["codec exploded"]);
    assert_eq!(listing(d.path()), vec!["bin", "s.toml"]);
}

#[test]
fn existing_file_needs_force_and_is_untouched_without_it() {
    let d = setup();
    std::fs::write(d.path().join("a.gif"), b"precious").unwrap();
    let o = ikchain(d.path(), &["render", "s.toml", "-o", "a.gif"]);
    assert_fails(&o, 2, &["a.gif", "--force"]);
    assert_eq!(std::fs::read(d.path().join("a.gif")).unwrap(), b"precious");
    assert_ok(&ikchain(
        d.path(),
        &["render", "s.toml", "-o", "a.gif", "--force"],
    ));
    assert_ne!(std::fs::read(d.path().join("a.gif")).unwrap(), b"precious");
    assert_eq!(listing(d.path()), vec!["a.gif", "s.toml"]);
}

#[test]
fn non_empty_folder_needs_force_and_keeps_other_files() {
    let d = setup();
    let f = d.path().join("f");
    std::fs::create_dir(&f).unwrap();
    std::fs::write(f.join("notes.txt"), b"mine").unwrap();
    std::fs::write(f.join("frame_00099.png"), b"old frame").unwrap();
    let o = ikchain(d.path(), &["render", "s.toml", "-o", "f"]);
    assert_fails(&o, 2, &["not empty", "--force"]);
    assert_eq!(listing(&f), vec!["frame_00099.png", "notes.txt"]);
    assert_ok(&ikchain(
        d.path(),
        &["render", "s.toml", "-o", "f", "--force"],
    ));
    let files = listing(&f);
    assert_eq!(files.len(), 21, "{files:?}");
    assert!(files.contains(&"notes.txt".to_string()));
    assert!(
        !files.contains(&"frame_00099.png".to_string()),
        "stale frame kept"
    );
    assert_eq!(std::fs::read(f.join("notes.txt")).unwrap(), b"mine");
}

#[test]
fn unwritable_or_missing_folder_is_a_clear_error() {
    let d = setup();
    let o = ikchain(d.path(), &["render", "s.toml", "-o", "no/such/dir/a.gif"]);
    assert_fails(&o, 2, &["no/such/dir", "does not exist"]);
    let o = ikchain(
        d.path(),
        &["render", "s.toml", "-o", "/proc/ikchain-test.gif"],
    );
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("/proc/ikchain-test.gif"),
        "{}",
        stderr(&o)
    );
    assert!(!stderr(&o).contains("panicked"));
}

#[test]
fn bad_scripts_and_options_name_what_is_wrong() {
    let d = setup();
    std::fs::write(
        d.path().join("bad.toml"),
        "[canvas]\nfps = 30\n[path]\nshape = \"circle\"\ncenter = [1, 2]\nradius = -4\nduration = 1\n",
    )
    .unwrap();
    assert_fails(
        &ikchain(d.path(), &["render", "bad.toml", "-o", "x"]),
        2,
        &["bad.toml:6:10", "path.radius"],
    );
    // A table or key given twice is named.
    for (name, body, needle) in [
        (
            "twotables.toml",
            "[chain]\nsegments = 3\n[chain]\nsegments = 4\n[path]\npoints = [[0, 1, 1]]\n",
            "twotables.toml:3:2: duplicate key `chain`",
        ),
        (
            "twokeys.toml",
            "[chain]\nsegments = 3\nsegments = 4\n[path]\npoints = [[0, 1, 1]]\n",
            "twokeys.toml:3:1: duplicate key `segments`",
        ),
    ] {
        std::fs::write(d.path().join(name), body).unwrap();
        assert_fails(
            &ikchain(d.path(), &["render", name, "-o", "x"]),
            2,
            &[needle],
        );
    }
    std::fs::write(d.path().join("syntax.toml"), "[path\n").unwrap();
    assert_fails(
        &ikchain(d.path(), &["render", "syntax.toml", "-o", "x"]),
        2,
        &["syntax.toml:1"],
    );
    assert_fails(
        &ikchain(d.path(), &["render", "missing.toml", "-o", "x"]),
        2,
        &["missing.toml"],
    );
    assert_fails(
        &ikchain(d.path(), &["render", "s.toml", "-o", "x", "--size", "0x10"]),
        2,
        &["--size"],
    );
    assert_fails(
        &ikchain(
            d.path(),
            &["render", "s.toml", "-o", "x", "--frames", "9..3"],
        ),
        2,
        &["--frames"],
    );
    assert_fails(
        &ikchain(
            d.path(),
            &["render", "s.toml", "-o", "x", "--frames", "50..60"],
        ),
        2,
        &["--frames", "20 frames"],
    );
    assert_fails(
        &ikchain(d.path(), &["render", "s.toml", "-o", "x", "--fps", "-3"]),
        2,
        &["--fps"],
    );
    // Coordinates beyond 1e12 px: refused when the script is read, naming file, line and field.
    std::fs::write(
        d.path().join("huge.toml"),
        "[path]\npoints = [[0, 1e308, -1e308], [1, -1e308, 1e308]]\n",
    )
    .unwrap();
    assert_fails(
        &ikchain(d.path(), &["render", "huge.toml", "-o", "x"]),
        2,
        &["huge.toml:2:10: path.points", "at most 1e12"],
    );
    assert_eq!(
        listing(d.path()),
        vec![
            "bad.toml",
            "huge.toml",
            "s.toml",
            "syntax.toml",
            "twokeys.toml",
            "twotables.toml"
        ]
    );
}

#[test]
fn examples_all_render() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let d = tempfile::tempdir().unwrap();
    let mut n = 0;
    for e in std::fs::read_dir(&root).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            let out = d.path().join(p.file_stem().unwrap());
            let o = ikchain(
                d.path(),
                &[
                    "render",
                    p.to_str().unwrap(),
                    "-o",
                    out.to_str().unwrap(),
                    "--frames",
                    "0..3",
                ],
            );
            assert_ok(&o);
            n += 1;
        }
    }
    assert!(n >= 6, "only {n} examples");
}

/// A PNG's size and RGBA bytes.
fn rgba(path: &Path) -> (u32, u32, Vec<u8>) {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgba);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

#[test]
fn the_hud_keeps_its_size_up_to_the_canvas_and_scales_with_the_picture_above_it() {
    let d = tempfile::tempdir().unwrap();
    let script = crate::util::root().join("golden/hud.toml");
    let script = script.to_str().unwrap();
    for (out, size) in [
        ("one.png", None),
        ("two.png", Some("640x480")),
        ("half.png", Some("160x120")),
    ] {
        let mut args = vec!["render", script, "-o", out, "--frames", "40..41"];
        if let Some(s) = size {
            args.extend(["--size", s]);
        }
        assert_ok(&ikchain(d.path(), &args));
    }
    let (w1, _, one) = rgba(&d.path().join("one.png"));
    let (w2, h2, two) = rgba(&d.path().join("two.png"));
    let (wh, _, half) = rgba(&d.path().join("half.png"));
    assert_eq!((w1, w2, h2, wh), (320, 640, 480, 160));
    let px = |img: &[u8], w: u32, x: u32, y: u32| {
        let o = ((y * w + x) * 4) as usize;
        [img[o], img[o + 1], img[o + 2]]
    };
    // The HUD's text panel, top left: at twice the canvas every pixel of it is a 2x2 block
    // of the canvas-sized frame's; at half the canvas it is drawn at the font's size, the
    // same pixels at the same places.
    let (mut twice, mut same, mut n) = (0, 0, 0);
    for y in 4..60 {
        for x in 4..150 {
            let p = px(&one, w1, x, y);
            n += 1;
            let block = [(0, 0), (1, 0), (0, 1), (1, 1)];
            if block
                .iter()
                .all(|&(i, j)| px(&two, w2, 2 * x + i, 2 * y + j) == p)
            {
                twice += 1;
            }
            if x < wh && px(&half, wh, x, y) == p {
                same += 1;
            }
        }
    }
    eprintln!("HUD pixels: {twice} of {n} doubled at 640x480, {same} the same at 160x120");
    assert!(
        twice * 100 >= n * 97,
        "{twice} of {n} HUD pixels doubled at twice the canvas"
    );
    assert!(
        same * 100 >= n * 97,
        "{same} of {n} HUD pixels kept at half the canvas"
    );
}
