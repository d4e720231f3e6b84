//! End-to-end tests of the `ikchain` binary: run it in a temporary folder, compare what it
//! prints, and check that bad input exits 2 with a message naming the flag or file, never a panic.

use std::process::Output;

use crate::util::{ikchain, text};

/// Asserts a bad-input failure: exit code 2, no panic, stderr containing every `needle`.
fn assert_bad_input(out: &Output, needles: &[&str]) {
    let err = text(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(2),
        "expected exit 2\nstdout: {}\nstderr: {err}",
        text(&out.stdout)
    );
    assert!(!err.contains("panicked"), "panic: {err}");
    for n in needles {
        assert!(err.contains(n), "expected {n:?} in stderr\nactual: {err}");
    }
}

fn lines(out: &Output) -> Vec<serde_json::Value> {
    text(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("bad JSON {l:?}: {e}")))
        .collect()
}

#[test]
fn solve_one_target_prints_one_json_object() {
    let dir = tempfile::tempdir().unwrap();
    let out = ikchain(dir.path(), &["solve", "--target", "200,150"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v = lines(&out);
    assert_eq!(v.len(), 1);
    let o = &v[0];
    for key in [
        "target",
        "angles_deg",
        "effector",
        "error",
        "iterations",
        "converged",
        "micros",
    ] {
        assert!(o.get(key).is_some(), "missing {key} in {o}");
    }
    assert_eq!(o["target"], serde_json::json!([200.0, 150.0]));
    assert_eq!(o["angles_deg"].as_array().unwrap().len(), 5);
    assert!(o["error"].as_f64().unwrap() <= 0.1);
    let e = o["effector"].as_array().unwrap();
    assert!((e[0].as_f64().unwrap() - 200.0).abs() <= 0.1);
    assert!((e[1].as_f64().unwrap() - 150.0).abs() <= 0.1);
}

#[test]
fn targets_file_solves_in_order_from_previous_pose() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("path.csv"),
        "x,y\n# a comment\n300,100\n\n310,105\n320,110\n",
    )
    .unwrap();
    let out = ikchain(
        dir.path(),
        &["solve", "--targets", "path.csv", "--segments", "4"],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v = lines(&out);
    assert_eq!(v.len(), 3);
    assert_eq!(v[2]["target"], serde_json::json!([320.0, 110.0]));
    // From the previous pose a small move needs few iterations; from straight the first needs more.
    let it: Vec<u64> = v
        .iter()
        .map(|o| o["iterations"].as_u64().unwrap())
        .collect();
    assert!(it[1] < it[0] && it[2] < it[0], "iterations {it:?}");
}

#[test]
fn chain_file_with_flags_overriding() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("arm.toml"),
        "[chain]\nlengths = [50, 40, 30]\nbase = [10, 10]\n[solver]\ntolerance = 0.5\n",
    )
    .unwrap();
    let out = ikchain(
        dir.path(),
        &[
            "solve", "--chain", "arm.toml", "--base", "-5,0", "--target", "40,40",
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let o = &lines(&out)[0];
    assert_eq!(o["angles_deg"].as_array().unwrap().len(), 3);
    assert!(o["error"].as_f64().unwrap() <= 0.5);
}

#[test]
fn contradicting_flags_are_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let out = ikchain(
        dir.path(),
        &[
            "solve",
            "--segments",
            "3",
            "--lengths",
            "10,20",
            "--target",
            "1,1",
        ],
    );
    assert_bad_input(&out, &["--lengths", "--segments"]);
    // `--angles` against `--segments` is among the bad inputs (`bad_inputs.rs`).
}

#[test]
fn bad_numbers_name_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    for (args, needle) in [
        (vec!["--length", "-5"], "--length"),
        (vec!["--lengths", "10,0,5"], "segment 1"),
        (vec!["--segments", "0"], "--segments"),
        (vec!["--probe", "0"], "--probe"),
        (vec!["--tolerance", "nan"], "--tolerance"),
        (vec!["--stiffness", "-1"], "--stiffness"),
        (vec!["--limits", "30:-30"], "--limits"),
        (vec!["--base", "1"], "--base"),
        (vec!["--mode", "fast"], "--mode"),
        (vec!["--solver", "magic"], "--solver"),
    ] {
        let mut a = vec!["solve", "--target", "10,10"];
        a.extend(args);
        assert_bad_input(&ikchain(dir.path(), &a), &[needle]);
    }
    assert_bad_input(
        &ikchain(dir.path(), &["solve", "--target", "inf,0"]),
        &["--target"],
    );
    assert_bad_input(&ikchain(dir.path(), &["solve"]), &["--target"]);
    // A flag that sets every segment is not reported as segment 0's.
    for (flag, value, needle) in [
        ("--length", "-5", "--length: the length of every segment"),
        (
            "--stiffness",
            "-1",
            "--stiffness: the stiffness of every joint",
        ),
    ] {
        let o = ikchain(dir.path(), &["solve", "--target", "10,10", flag, value]);
        assert_bad_input(&o, &[needle]);
        let e = text(&o.stderr);
        assert!(!e.contains("segment 0") && !e.contains("joint 0"), "{e}");
    }
}

#[test]
fn malformed_targets_file_names_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("t.csv"), "1,2\n3,4\n5,oops\n").unwrap();
    let out = ikchain(dir.path(), &["solve", "--targets", "t.csv"]);
    assert_bad_input(&out, &["t.csv:3", "oops"]);
    std::fs::write(dir.path().join("u.csv"), "1,2,3,4\n").unwrap();
    let out = ikchain(dir.path(), &["solve", "--targets", "u.csv"]);
    assert_bad_input(&out, &["u.csv:1", "two fields"]);
    std::fs::write(dir.path().join("empty.csv"), "# nothing\n").unwrap();
    let out = ikchain(dir.path(), &["solve", "--targets", "empty.csv"]);
    assert_bad_input(&out, &["empty.csv", "no targets"]);
    let out = ikchain(dir.path(), &["solve", "--targets", "missing.csv"]);
    assert_bad_input(&out, &["missing.csv"]);
}

#[test]
fn bad_chain_file_names_file_line_and_field() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("arm.toml"),
        "[chain]\nsegments = 2\nlengths = [10, -4]\n",
    )
    .unwrap();
    let out = ikchain(
        dir.path(),
        &["solve", "--chain", "arm.toml", "--target", "1,1"],
    );
    assert_bad_input(&out, &["arm.toml:3", "chain.lengths", "-4"]);
    std::fs::write(dir.path().join("syntax.toml"), "[chain\nsegments = 2\n").unwrap();
    let out = ikchain(
        dir.path(),
        &["solve", "--chain", "syntax.toml", "--target", "1,1"],
    );
    assert_bad_input(&out, &["syntax.toml:1"]);
    let out = ikchain(
        dir.path(),
        &["solve", "--chain", "nope.toml", "--target", "1,1"],
    );
    assert_bad_input(&out, &["nope.toml"]);
}

#[test]
fn huge_start_angles_in_degrees_are_reduced_exactly() {
    let d = tempfile::tempdir().unwrap();
    // 1e300 degrees is a whole number of degrees: its remainder by 360 is exact, so the pose
    // is what that remainder says, and the solve points the segment at the target.
    let out = ikchain(
        d.path(),
        &[
            "solve",
            "--segments",
            "1",
            "--angles",
            "1e300",
            "--target",
            "0,500",
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v = &lines(&out)[0];
    let a = v["angles_deg"][0].as_f64().unwrap();
    assert!((a - 90.0).abs() < 1e-6, "{a}");
    // Unlimited start angles come back within one turn.
    let out = ikchain(
        d.path(),
        &[
            "solve",
            "--angles",
            "725,-1080,540,0,360.5",
            "--target",
            "500,0",
            "--max-iterations",
            "0",
        ],
    );
    let v = &lines(&out)[0];
    let got: Vec<f64> = v["angles_deg"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a.as_f64().unwrap())
        .collect();
    for (g, e) in got.iter().zip([5.0, 0.0, 180.0, 0.0, 0.5]) {
        assert!((g - e).abs() < 1e-9, "{got:?}");
    }
}

/// Every number after `"key":` in `out` (JSON) has at most three decimals.
fn three_decimals(out: &str, key: &str) -> usize {
    let pat = format!("\"{key}\":");
    let mut seen = 0;
    for (i, _) in out.match_indices(&pat) {
        let num: String = out[i + pat.len()..]
            .chars()
            .take_while(|c| c.is_ascii_digit() || *c == '.' || *c == 'e' || *c == '-')
            .collect();
        let decimals = num.split_once('.').map_or(0, |(_, d)| d.len());
        assert!(decimals <= 3 && !num.contains('e'), "{key}: {num} in {out}");
        seen += 1;
    }
    seen
}

#[test]
fn times_are_written_with_at_most_three_decimals() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("t.csv"), "100,50\n-80,120\n3,4\n").unwrap();
    let o = ikchain(d.path(), &["solve", "--targets", "t.csv"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(three_decimals(&text(&o.stdout), "micros"), 3);
    let o = ikchain(d.path(), &["bench", "--targets", "20", "--format", "json"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let t = text(&o.stdout);
    assert!(three_decimals(&t, "median_micros") >= 8);
    assert!(three_decimals(&t, "p99_micros") >= 8);
    let o = ikchain(d.path(), &["bench", "--targets", "20", "--format", "csv"]);
    let t = text(&o.stdout);
    let header: Vec<&str> = t.lines().next().unwrap().split(',').collect();
    let cols: Vec<usize> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| h.ends_with("micros"))
        .map(|(i, _)| i)
        .collect();
    assert_eq!(cols.len(), 2, "{header:?}");
    for row in t.lines().skip(1) {
        let cells: Vec<&str> = row.split(',').collect();
        for &c in &cols {
            let decimals = cells[c].split_once('.').map_or(0, |(_, d)| d.len());
            assert!(decimals <= 3, "{row}");
        }
    }
}

#[test]
fn the_help_says_where_the_base_is() {
    let d = tempfile::tempdir().unwrap();
    let help = text(&ikchain(d.path(), &["--help"]).stdout);
    let base = help
        .lines()
        .skip_while(|l| !l.contains("--base"))
        .nth(1)
        .unwrap_or("");
    assert!(
        base.contains("the window's centre") && base.contains("0,0 for solve"),
        "{base}"
    );
}
