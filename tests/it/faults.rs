//! Faults that must not lose or leave files: ffmpeg that hangs or lies, a full disk, signals in
//! the middle of a render, a file appearing under the output's name, a closed stdout.

use crate::util::{BIN, assert_fails, listing, signal, stderr};
use std::io::{BufRead, BufReader};
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// A script of `seconds` at 30 fps on a `w`x`h` canvas.
fn script(w: u32, h: u32, seconds: u32) -> String {
    format!(
        "[canvas]\nwidth = {w}\nheight = {h}\n[chain]\nsegments = 5\nlength = {l}\nbase = [{cx}, {cy}]\n[path]\nshape = \"circle\"\ncenter = [{cx}, {cy}]\nradius = {r}\nduration = {seconds}\n",
        l = w / 16,
        cx = w / 2,
        cy = h / 2,
        r = w / 6,
    )
}

/// A folder with `s.toml` and a `bin/ffmpeg` that runs `body` (a Python program).
fn with_fake_ffmpeg(body: &str) -> (tempfile::TempDir, String) {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("s.toml"), script(64, 48, 2)).unwrap();
    let bin = d.path().join("bin");
    std::fs::create_dir(&bin).unwrap();
    let fake = bin.join("ffmpeg");
    std::fs::write(&fake, format!("#!/usr/bin/env python3\n{body}")).unwrap();
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let path = format!("{}:/usr/bin:/bin", bin.display());
    (d, path)
}

fn render_with_path(dir: &Path, path: &str, args: &[&str]) -> (Output, Duration) {
    let start = Instant::now();
    let o = Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .env("PATH", path)
        .output()
        .unwrap();
    (o, start.elapsed())
}

#[test]
fn ffmpeg_that_never_reads_is_stopped_after_5_s() {
    let (d, path) = with_fake_ffmpeg("import time\ntime.sleep(120)\n");
    let (o, took) = render_with_path(d.path(), &path, &["render", "s.toml", "-o", "v.mp4"]);
    assert_fails(
        &o,
        1,
        &["ffmpeg made no progress for 5 s", "accepted no frame data"],
    );
    assert!(took < Duration::from_secs(30), "took {took:?}");
    assert_eq!(listing(d.path()), vec!["bin", "s.toml"]);
}

#[test]
fn ffmpeg_that_reads_everything_and_never_exits_is_stopped() {
    let (d, path) =
        with_fake_ffmpeg("import sys, time\nsys.stdin.buffer.read()\ntime.sleep(120)\n");
    let (o, took) = render_with_path(d.path(), &path, &["render", "s.toml", "-o", "v.webm"]);
    assert_fails(
        &o,
        1,
        &["no progress for 5 s", "did not exit after the last frame"],
    );
    assert!(took < Duration::from_secs(30), "took {took:?}");
    assert_eq!(listing(d.path()), vec!["bin", "s.toml"]);
}

#[test]
fn ffmpeg_that_exits_0_with_an_empty_file_is_a_failure() {
    let (d, path) =
        with_fake_ffmpeg("import sys\nsys.stdin.buffer.read()\nopen(sys.argv[-1], 'w').close()\n");
    let (o, _) = render_with_path(d.path(), &path, &["render", "s.toml", "-o", "v.mp4"]);
    assert_fails(
        &o,
        1,
        &["ffmpeg exited successfully but wrote an empty file"],
    );
    assert_eq!(listing(d.path()), vec!["bin", "s.toml"]);
}

/// A 300 KiB tmpfs, when this process may mount one (root); `None` otherwise.
struct SmallDisk(PathBuf, tempfile::TempDir);

impl SmallDisk {
    fn mount() -> Option<Self> {
        let d = tempfile::tempdir().unwrap();
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", "size=300k", "tmpfs"])
            .arg(d.path())
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        ok.then(|| SmallDisk(d.path().to_path_buf(), d))
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
        let _ = &self.1;
    }
}

#[test]
fn a_full_disk_names_the_system_error_and_leaves_nothing() {
    let Some(disk) = SmallDisk::mount() else {
        eprintln!("skipped: cannot mount a tmpfs here (not root); see the RLIMIT_FSIZE test");
        return;
    };
    let dir = &disk.0;
    std::fs::write(dir.join("s.toml"), script(640, 480, 30)).unwrap();
    for out in ["o.gif", "o.apng", "frames"] {
        let o = Command::new(BIN)
            .args(["render", "s.toml", "-o", out])
            .current_dir(dir)
            .output()
            .unwrap();
        assert_fails(&o, 1, &["No space left on device"]);
        assert_eq!(listing(dir), vec!["s.toml"], "{out}");
    }
    // The trace on the full disk, the output elsewhere: neither lands.
    let elsewhere = tempfile::tempdir().unwrap();
    std::fs::write(elsewhere.path().join("s.toml"), script(32, 24, 120)).unwrap();
    let o = Command::new(BIN)
        .args(["render", "s.toml", "-o", "o.gif", "--trace"])
        .arg(dir.join("t.csv"))
        .current_dir(elsewhere.path())
        .output()
        .unwrap();
    assert_fails(&o, 1, &["trace", "t.csv", "No space left on device"]);
    assert_eq!(listing(elsewhere.path()), vec!["s.toml"]);
    assert_eq!(listing(dir), vec!["s.toml"]);
}

#[test]
fn a_file_size_limit_fails_the_render_as_a_whole() {
    // RLIMIT_FSIZE makes every write past 200 KiB fail (EFBIG), as a full disk would, without
    // root. The frames are small; the trace grows past the limit: neither is left.
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("s.toml"), script(32, 24, 120)).unwrap();
    let o = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "trap '' XFSZ; ulimit -f 400; exec {BIN} render s.toml -o frames --trace t.csv"
        ))
        .current_dir(d.path())
        .output()
        .unwrap();
    assert_fails(&o, 1, &["trace", "t.csv", "File too large"]);
    assert_eq!(listing(d.path()), vec!["s.toml"]);
}

/// Starts a long render and waits until its temporary exists.
fn long_render(dir: &Path, out: &str) -> std::process::Child {
    std::fs::write(dir.join("s.toml"), script(640, 480, 600)).unwrap();
    let child = Command::new(BIN)
        .args(["render", "s.toml", "-o", out])
        .current_dir(dir)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !listing(dir).iter().any(|f| f.contains(".ikchain-")) {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "no temporary appeared"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    // A few frames in.
    std::thread::sleep(Duration::from_millis(300));
    child
}

#[test]
fn sigterm_and_sigint_mid_render_remove_the_temporary() {
    for (sig, out) in [("TERM", "o.gif"), ("INT", "frames"), ("TERM", "o.apng")] {
        let d = tempfile::tempdir().unwrap();
        let child = long_render(d.path(), out);
        signal(&child, sig);
        let o = child.wait_with_output().unwrap();
        assert_fails(&o, 130, &["interrupted"]);
        assert_eq!(listing(d.path()), vec!["s.toml"], "SIG{sig} {out}");
    }
}

#[test]
fn a_later_run_removes_temporaries_that_a_killed_render_left() {
    let d = tempfile::tempdir().unwrap();
    let mut child = long_render(d.path(), "o.gif");
    signal(&child, "KILL");
    child.wait().unwrap();
    let left: Vec<String> = listing(d.path())
        .into_iter()
        .filter(|f| f.contains(".ikchain-"))
        .collect();
    assert_eq!(left.len(), 1, "SIGKILL leaves its temporary: {left:?}");
    assert!(left[0].starts_with(".o.gif.ikchain-") && left[0].ends_with(".tmp"));
    // A temporary of a live process (this test) is left alone.
    let mine = format!(".x.gif.ikchain-{}.tmp", std::process::id());
    std::fs::write(d.path().join(&mine), b"in use").unwrap();
    std::fs::write(d.path().join("short.toml"), script(32, 24, 1)).unwrap();
    let o = Command::new(BIN)
        .args(["render", "short.toml", "-o", "short.gif"])
        .current_dir(d.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        listing(d.path()),
        vec![
            mine,
            "s.toml".into(),
            "short.gif".into(),
            "short.toml".into()
        ]
    );
}

#[test]
fn a_file_appearing_under_the_output_name_is_not_replaced() {
    for out in ["o.gif", "frames"] {
        let d = tempfile::tempdir().unwrap();
        std::fs::write(d.path().join("s.toml"), script(320, 240, 4)).unwrap();
        let child = Command::new(BIN)
            .args(["render", "s.toml", "-o", out])
            .current_dir(d.path())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let start = Instant::now();
        while !listing(d.path()).iter().any(|f| f.contains(".ikchain-")) {
            assert!(start.elapsed() < Duration::from_secs(20));
            std::thread::sleep(Duration::from_millis(5));
        }
        if out == "frames" {
            std::fs::create_dir(d.path().join(out)).unwrap();
            std::fs::write(d.path().join(out).join("mine.txt"), b"precious").unwrap();
        } else {
            std::fs::write(d.path().join(out), b"precious").unwrap();
        }
        let o = child.wait_with_output().unwrap();
        assert_fails(&o, 1, &["appeared while rendering", "not replaced"]);
        if out == "frames" {
            assert_eq!(listing(&d.path().join(out)), vec!["mine.txt"]);
        } else {
            assert_eq!(std::fs::read(d.path().join(out)).unwrap(), b"precious");
        }
        assert_eq!(listing(d.path()), vec![out, "s.toml"]);
    }
}

#[test]
fn a_closed_stdout_ends_solve_quietly_with_exit_0() {
    let d = tempfile::tempdir().unwrap();
    let csv: String = (0..20_000)
        .map(|i| format!("{},{}\n", 100 + i % 200, 50 + i % 97))
        .collect();
    std::fs::write(d.path().join("t.csv"), csv).unwrap();
    let mut child = Command::new(BIN)
        .args(["solve", "--targets", "t.csv"])
        .current_dir(d.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    // The reader is gone (as `| head -1` would be).
    assert!(first.starts_with("{\"target\""), "{first}");
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(&o));
    assert_eq!(stderr(&o), "");
}

#[test]
fn a_fifo_as_chain_file_script_or_targets_is_refused_at_once() {
    let d = tempfile::tempdir().unwrap();
    let fifo = d.path().join("f.toml");
    let ok = Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success();
    assert!(ok, "mkfifo");
    for args in [
        &["solve", "--chain", "f.toml", "--target", "1,1"][..],
        &["solve", "--targets", "f.toml"][..],
        &["render", "f.toml", "-o", "o.gif"][..],
    ] {
        let start = Instant::now();
        // Nobody ever writes to the FIFO: opening it to read would block forever.
        let mut child = Command::new(BIN)
            .args(args)
            .current_dir(d.path())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break s;
            }
            if start.elapsed() > Duration::from_secs(10) {
                let _ = child.kill();
                panic!("{args:?} blocked on the FIFO");
            }
            std::thread::sleep(Duration::from_millis(10));
        };
        let o = child.wait_with_output().unwrap();
        assert_eq!(status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains("not a regular file"), "{}", stderr(&o));
    }
}

#[test]
fn an_input_over_256_mib_is_refused_before_it_is_read() {
    let d = tempfile::tempdir().unwrap();
    // Sparse: 300 MiB on paper, nothing on the disk.
    let f = std::fs::File::create(d.path().join("big.toml")).unwrap();
    f.set_len(300 << 20).unwrap();
    let start = Instant::now();
    let o = Command::new(BIN)
        .args(["solve", "--chain", "big.toml", "--target", "1,1"])
        .current_dir(d.path())
        .output()
        .unwrap();
    assert_fails(&o, 2, &["big.toml", "300 MiB", "at most 256 MiB"]);
    assert!(start.elapsed() < Duration::from_secs(5));
}

#[test]
fn a_system_error_is_printed_once() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("s.toml"), script(32, 24, 1)).unwrap();
    // No file can be created in /proc/self: the system says so, once.
    let o = Command::new(BIN)
        .args(["render", "s.toml", "-o", "/proc/self/o.gif"])
        .current_dir(d.path())
        .output()
        .unwrap();
    assert_fails(&o, 1, &["/proc/self/o.gif", "(os error"]);
    assert_eq!(stderr(&o).matches("(os error").count(), 1, "{}", stderr(&o));
}

/// SIGTERM while the main thread is inside one long solve (a 10,000-joint classic solve with
/// its iterations recorded; a render whose frame 0 is such a solve, on the iterations
/// timeline): the process is gone within a second, with exit 130 and no temporary left.
#[test]
fn sigterm_inside_a_long_solve_stops_within_a_second() {
    let long = [
        "--segments",
        "10000",
        "--length",
        "1",
        "--mode",
        "classic",
        "--max-iterations",
        "1000000",
    ];
    let d = tempfile::tempdir().unwrap();
    std::fs::write(
        d.path().join("long.toml"),
        "[canvas]\ntimeline = \"iterations\"\n[chain]\nsegments = 10000\nlength = 1\n\
         [solver]\nmode = \"classic\"\nmax_iterations = 1000000\n[path]\npoints = [[0, 5000, 3000]]\n",
    )
    .unwrap();
    let solve: Vec<&str> = ["solve", "--target", "5000,3000", "--iterations", "it.jsonl"]
        .into_iter()
        .chain(long)
        .collect();
    let render = ["render", "long.toml", "-o", "long.gif"];
    for args in [&solve[..], &render[..]] {
        let child = Command::new(BIN)
            .args(args)
            .current_dir(d.path())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(1500));
        signal(&child, "TERM");
        let start = Instant::now();
        let o = child.wait_with_output().unwrap();
        let took = start.elapsed();
        assert_fails(&o, 130, &["interrupted"]);
        assert!(
            took <= Duration::from_secs(1),
            "{}: {took:?} after SIGTERM",
            args[0]
        );
        assert_eq!(listing(d.path()), vec!["long.toml"], "{}", args[0]);
    }
}
