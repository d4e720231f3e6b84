//! What still broke when tried as a new user would, and with hostile input: each case a
//! regression test named after what broke (the cases of docs/testing.md's last section).

use crate::util::{assert_fails, ikchain, root};

#[test]
fn a_genetic_population_too_large_for_memory_is_refused_up_front_naming_both_numbers() {
    let t = std::time::Instant::now();
    let out = ikchain(
        &root(),
        &[
            "solve",
            "--solver",
            "genetic",
            "--segments",
            "100000",
            "--population",
            "10000",
            "--target",
            "1,1",
        ],
    );
    assert_fails(
        &out,
        2,
        &["100000 joints", "population", "100000000", "(got 10000)"],
    );
    assert!(
        t.elapsed().as_secs() < 10,
        "refused at once, not after an allocation"
    );
    // At the bound it is taken (a short solve).
    let out = ikchain(
        &root(),
        &[
            "solve",
            "--solver",
            "genetic",
            "--segments",
            "10",
            "--population",
            "10000",
            "--target",
            "100,100",
            "--max-iterations",
            "2",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[cfg(unix)]
#[test]
fn iterations_into_a_fifo_is_refused_at_once_and_the_fifo_kept() {
    let d = tempfile::tempdir().unwrap();
    let fifo = d.path().join("pipe");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("skipped: no mkfifo");
        return;
    }
    let sk = d.path().join("tree.toml");
    std::fs::write(
        &sk,
        "[skeleton]\n[[skeleton.bone]]\nname = \"a\"\nlength = 50\n[[skeleton.bone]]\nname = \"b\"\nparent = \"a\"\nlength = 50\n",
    )
    .unwrap();
    let (fifo_s, sk_s) = (fifo.to_str().unwrap(), sk.to_str().unwrap());
    for force in [false, true] {
        for skeleton in [false, true] {
            let mut a = vec!["solve", "--iterations", fifo_s];
            if skeleton {
                a.extend(["--skeleton", sk_s, "--target", "b=60,20"]);
            } else {
                a.extend(["--target", "100,20"]);
            }
            if force {
                a.push("--force");
            }
            // A child that blocked on the FIFO would hang this test: it is killed after 20 s.
            let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_ikchain"))
                .args(&a)
                .current_dir(d.path())
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap();
            let start = std::time::Instant::now();
            while child.try_wait().unwrap().is_none() {
                if start.elapsed().as_secs() > 20 {
                    let _ = child.kill();
                    panic!("{a:?} blocked on the FIFO");
                }
                std::thread::sleep(std::time::Duration::from_millis(20));
            }
            let out = child.wait_with_output().unwrap();
            assert_fails(&out, 2, &["--iterations", "not a regular file"]);
            let meta = std::fs::symlink_metadata(&fifo).unwrap();
            assert!(!meta.is_file(), "the FIFO is kept");
        }
    }
}

#[test]
fn solve_reads_the_skeleton_of_a_script_and_says_it_ignores_the_rest() {
    let out = ikchain(
        &root(),
        &[
            "solve",
            "--skeleton",
            "examples/plant.toml",
            "--target",
            "F381=600,300",
        ],
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("note") && err.contains("[canvas]"), "{err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(String::from_utf8_lossy(&out.stdout).contains("\"F381\""));
    // A skeleton file gets no note.
    let out = ikchain(
        &root(),
        &[
            "solve",
            "--skeleton",
            "examples/skeletons/y.toml",
            "--target",
            "left=100,-200",
        ],
    );
    assert!(out.status.success());
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn soft_limits_on_another_method_say_so_and_a_solver_named_twice_is_an_error() {
    let out = ikchain(
        &root(),
        &[
            "solve",
            "--soft-limits",
            "--solver",
            "dls",
            "--limits",
            "-30:30",
            "--target",
            "100,100",
        ],
    );
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("warning") && err.contains("gradient") && err.contains("dls"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    let out = ikchain(
        &root(),
        &[
            "solve",
            "--soft-limits",
            "--limits",
            "-30:30",
            "--target",
            "100,100",
        ],
    );
    assert!(
        out.status.success() && out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = ikchain(
        &root(),
        &["bench", "--solver", "dls,ccd,dls", "--targets", "3"],
    );
    assert_fails(&out, 2, &["--solver", "dls is given twice"]);
}

#[test]
fn a_genetic_solve_s_iteration_records_keep_the_best_32_members_not_the_population() {
    let d = tempfile::tempdir().unwrap();
    let out = ikchain(
        d.path(),
        &[
            "solve",
            "--solver",
            "genetic",
            "--segments",
            "50",
            "--population",
            "2000",
            "--max-iterations",
            "5",
            "--target",
            "2000,1000",
            "--iterations",
            "it.jsonl",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(d.path().join("it.jsonl")).unwrap();
    let mut records = 0;
    for line in text.lines() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        let pop = v["population"].as_array().unwrap();
        assert_eq!(pop.len(), 32, "best 32 members, not 2000");
        assert_eq!(v["population_err"].as_array().unwrap().len(), 32);
        // Best first.
        let errs: Vec<f64> = (v["population_err"].as_array().unwrap().iter())
            .map(|e| e.as_f64().unwrap())
            .collect();
        assert!(errs.windows(2).all(|w| w[0] <= w[1]), "{errs:?}");
        records += 1;
    }
    assert!(records >= 1);
    assert!(
        text.len() < 200_000 * records,
        "{} bytes for {records} records",
        text.len()
    );
}

/// A running child's peak resident memory so far, kB (Linux's VmHWM).
#[cfg(target_os = "linux")]
fn peak_kb(child: &std::process::Child) -> Option<u64> {
    let s = std::fs::read_to_string(format!("/proc/{}/status", child.id())).ok()?;
    s.lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
}

/// The peak resident memory of a running child, kB, sampled until it exits.
#[cfg(target_os = "linux")]
fn peak_kb_until_exit(child: &mut std::process::Child) -> u64 {
    let mut peak = 0;
    let start = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if let Some(kb) = peak_kb(child) {
            peak = peak.max(kb);
        }
        if start.elapsed().as_secs() > 120 {
            let _ = child.kill();
            panic!("still running after 120 s");
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    peak
}

/// A targets file is checked whole, then read again frame by frame as they are solved: its
/// frames are never all in memory (16 bytes a frame made a file of 134 million empty rows at
/// the 256 MiB input bound grow to 2 GB). Three million frames here, a chain's and a
/// skeleton's: 48 MB held at once before, a few MB now.
#[cfg(target_os = "linux")]
#[test]
fn a_targets_file_s_frames_are_read_as_they_are_solved_not_held() {
    use std::io::Write;
    let d = tempfile::tempdir().unwrap();
    std::fs::write(
        d.path().join("one.toml"),
        "[skeleton]\n[[skeleton.bone]]\nname = \"tip\"\nlength = 10\n",
    )
    .unwrap();
    let rows = 3_000_000;
    for (name, header, row) in [
        ("skeleton.csv", "tip.x,tip.y\n", ",\n"),
        ("chain.csv", "x,y\n", "1,1\n"),
    ] {
        let mut f = std::io::BufWriter::new(std::fs::File::create(d.path().join(name)).unwrap());
        f.write_all(header.as_bytes()).unwrap();
        for _ in 0..rows {
            f.write_all(row.as_bytes()).unwrap();
        }
        f.flush().unwrap();
    }
    for args in [
        &[
            "solve",
            "--skeleton",
            "one.toml",
            "--targets",
            "skeleton.csv",
        ][..],
        &["solve", "--targets", "chain.csv"][..],
    ] {
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_ikchain"))
            .args(args)
            .current_dir(d.path())
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // Count the lines as they come (a pipe that filled would stop the child).
        let out = child.stdout.take().unwrap();
        let counter = std::thread::spawn(move || {
            use std::io::BufRead;
            let mut r = std::io::BufReader::new(out);
            let (mut n, mut last) = (0usize, String::new());
            let mut line = String::new();
            while r.read_line(&mut line).unwrap() > 0 {
                n += 1;
                std::mem::swap(&mut last, &mut line);
                line.clear();
            }
            (n, last)
        });
        let peak = peak_kb_until_exit(&mut child);
        let (lines, last) = counter.join().unwrap();
        let o = child.wait_with_output().unwrap();
        assert!(o.status.success(), "{args:?}: {}", crate::util::stderr(&o));
        assert_eq!(lines, rows, "{args:?}: one line per frame");
        assert!(last.contains("\"converged\":true"), "{args:?}: {last}");
        assert!(
            peak < 32_000,
            "{args:?}: peak {peak} kB for {rows} frames (16 bytes a frame held would be 48 MB)"
        );
    }
}

/// A serial skeleton of 10,000 bones writes about 1 MB of `--iterations` trace an iteration:
/// the trace goes into its temporary as the solve goes (memory stays small), and SIGINT or
/// SIGTERM ends the solve within a second with no temporary left.
#[cfg(unix)]
#[test]
fn a_long_trace_of_a_serial_skeleton_streams_and_a_signal_ends_it_at_once() {
    let d = tempfile::tempdir().unwrap();
    let mut sk = String::from("[skeleton]\nbase = [0, 0]\n");
    for i in 0..10_000 {
        sk += &format!("[[skeleton.bone]]\nname = \"b{i}\"\n");
        if i > 0 {
            sk += &format!("parent = \"b{}\"\n", i - 1);
        }
        sk += "length = 1\n";
    }
    std::fs::write(d.path().join("serial.toml"), sk).unwrap();
    for sig in ["INT", "TERM"] {
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_ikchain"))
            .args([
                "solve",
                "--skeleton",
                "serial.toml",
                "--target",
                "3000,3000",
                "--mode",
                "classic",
                "--tolerance",
                "0",
                "--max-iterations",
                "1000000",
                "--iterations",
                "it.jsonl",
                "--force",
            ])
            .current_dir(d.path())
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // Wait for 20 MB of trace in the temporary.
        let start = std::time::Instant::now();
        let written = || {
            crate::util::listing(d.path())
                .iter()
                .filter(|f| f.starts_with(".it.jsonl.ikchain-"))
                .filter_map(|f| std::fs::metadata(d.path().join(f)).ok())
                .map(|m| m.len())
                .sum::<u64>()
        };
        while written() < 20_000_000 {
            assert!(
                child.try_wait().unwrap().is_none(),
                "SIG{sig}: the solve ended early"
            );
            assert!(
                start.elapsed().as_secs() < 60,
                "SIG{sig}: no trace written as the solve goes"
            );
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        #[cfg(target_os = "linux")]
        {
            let rss = peak_kb(&child).unwrap();
            assert!(rss < 200_000, "SIG{sig}: {rss} kB resident");
        }
        crate::util::signal(&child, sig);
        let t = std::time::Instant::now();
        let o = child.wait_with_output().unwrap();
        let took = t.elapsed();
        assert_fails(&o, 130, &["interrupted"]);
        assert!(
            took <= std::time::Duration::from_secs(1),
            "SIG{sig}: {took:?} to end"
        );
        assert_eq!(
            crate::util::listing(d.path()),
            vec!["serial.toml"],
            "SIG{sig}"
        );
    }
}
