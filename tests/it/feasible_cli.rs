//! `ikchain bench --feasible` end to end: the JSON's exact fields, the CSV, the table's word on
//! the budget, restarts that never lose a target, the plot, and the new flags' bad values.

use crate::util::{assert_fails, decode_png, ikchain, text};

/// The rows of a feasible run (a budget no machine misses, so the rates are the solvers').
fn rows(dir: &std::path::Path, extra: &[&str]) -> Vec<serde_json::Value> {
    let mut a = vec![
        "bench",
        "--feasible",
        "--targets",
        "150",
        "--budget-ms",
        "60000",
        "--format",
        "json",
    ];
    a.extend_from_slice(extra);
    let o = ikchain(dir, &a);
    assert!(o.status.success(), "{}", text(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn json_rows_have_exactly_the_fields_and_restarts_never_lose() {
    let d = tempfile::tempdir().unwrap();
    let solvers = ["--solver", "gradient,ccd,fabrik,dls,pseudo-inverse,sdls"];
    let with = rows(d.path(), &solvers);
    let without = rows(d.path(), &[&solvers[..], &["--restarts", "0"]].concat());
    assert_eq!(with.len(), 6);
    let fields = [
        "mean_iterations",
        "mean_restarts",
        "median_micros",
        "p99_micros",
        "restarts",
        "solver",
        "success_rate",
        "worst_error",
    ];
    let mut some_restarted = false;
    for (a, b) in with.iter().zip(&without) {
        let mut keys: Vec<&str> = a.as_object().unwrap().keys().map(|k| k.as_str()).collect();
        keys.sort_unstable();
        assert_eq!(keys, fields);
        assert_eq!(a["solver"], b["solver"]);
        assert_eq!(a["restarts"], 8, "the default under --feasible");
        assert_eq!(b["restarts"], 0);
        assert_eq!(b["mean_restarts"], 0.0);
        let (ra, rb) = (
            a["success_rate"].as_f64().unwrap(),
            b["success_rate"].as_f64().unwrap(),
        );
        assert!(
            ra >= rb,
            "{}: {ra} with restarts, {rb} without",
            a["solver"]
        );
        if rb < 1.0 {
            assert!(ra > rb, "{}: restarts gained nothing", a["solver"]);
            some_restarted |= a["mean_restarts"].as_f64().unwrap() > 0.0;
        }
    }
    assert!(some_restarted, "no method missed a target without restarts");
    // CCD is the one the limits trap most (72.5% on the measure): well below 100%.
    let ccd = without.iter().find(|r| r["solver"] == "ccd").unwrap();
    assert!(ccd["success_rate"].as_f64().unwrap() < 0.9);
    // The same seed: the same rates and iterations.
    assert_eq!(
        rows(d.path(), &solvers)
            .iter()
            .map(|r| (r["success_rate"].clone(), r["mean_iterations"].clone()))
            .collect::<Vec<_>>(),
        with.iter()
            .map(|r| (r["success_rate"].clone(), r["mean_iterations"].clone()))
            .collect::<Vec<_>>()
    );
}

#[test]
fn the_table_says_the_budget_is_the_machines_and_the_csv_has_the_fields() {
    let d = tempfile::tempdir().unwrap();
    let o = ikchain(
        d.path(),
        &["bench", "--feasible", "--targets", "30", "--solver", "dls"],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert!(out.contains("inside 5 ms"), "{out}");
    assert!(out.contains("depends on the machine"), "{out}");
    assert!(out.contains("-60:60 degrees"), "{out}");
    assert!(out.lines().any(|l| l.starts_with("dls ")), "{out}");
    let o = ikchain(
        d.path(),
        &[
            "bench",
            "--feasible",
            "--targets",
            "30",
            "--solver",
            "dls",
            "--format",
            "csv",
        ],
    );
    let csv = text(&o.stdout);
    assert_eq!(
        csv.lines().next().unwrap(),
        "solver,restarts,success_rate,mean_iterations,median_micros,p99_micros,mean_restarts,worst_error"
    );
    assert!(csv.lines().nth(1).unwrap().starts_with("dls,8,"), "{csv}");
}

/// `--plot`: the rows without restarts join the table, and the PNG holds each method's bars
/// in its colour, the one with restarts (full colour) at least as tall.
#[test]
fn the_plot_sets_restarts_beside_none() {
    let d = tempfile::tempdir().unwrap();
    let all = rows(d.path(), &["--solver", "ccd,dls", "--plot", "f.png"]);
    let restarts: Vec<u64> = all
        .iter()
        .map(|r| r["restarts"].as_u64().unwrap())
        .collect();
    assert_eq!(restarts, [8, 8, 0, 0]);
    let (w, h, rgba) = decode_png(&d.path().join("f.png"));
    assert_eq!((w, h), (960, 600));
    let ikchain::Rgb(r, g, b) = ikchain::render::solver_color(ikchain::SolverKind::Ccd);
    let top = (0..h as usize)
        .find(|&y| (0..w as usize).any(|x| rgba[(y * w as usize + x) * 4..][..3] == [r, g, b]))
        .expect("CCD's bar with restarts is drawn");
    // A 100% bar's top is near the plot's top (0 to 100% over most of the height).
    assert!(top < h as usize / 6, "CCD's bar starts at row {top}");
    let o = ikchain(
        d.path(),
        &["bench", "--feasible", "--targets", "5", "--plot", "f.png"],
    );
    assert_fails(&o, 2, &["--force"]);
}

#[test]
fn bad_values_of_the_new_flags_are_named() {
    let d = tempfile::tempdir().unwrap();
    for (args, needles) in [
        (
            vec!["--feasible", "--restarts", "-1"],
            vec!["--restarts", "negative"],
        ),
        (vec!["--restarts", "-1"], vec!["--restarts"]),
        (
            vec!["--feasible", "--budget-ms", "0"],
            vec!["--budget-ms", "above 0"],
        ),
        (vec!["--feasible", "--budget-ms", "-3"], vec!["--budget-ms"]),
        (
            vec!["--feasible", "--budget-ms", "inf"],
            vec!["--budget-ms"],
        ),
        (vec!["--budget-ms", "5"], vec!["--feasible"]),
        (
            vec!["--feasible", "--skeleton", "y"],
            vec!["--feasible", "--skeleton"],
        ),
        (vec!["--feasible", "--paper"], vec!["--feasible", "--paper"]),
        (vec!["--feasible", "--limits", "none"], vec!["--limits"]),
        (
            vec!["--feasible", "--restarts", "10001"],
            vec!["--restarts", "10000"],
        ),
        (
            vec!["--feasible", "--random-obstacles", "2"],
            vec!["--feasible", "--random-obstacles"],
        ),
    ] {
        let mut a = vec!["bench", "--targets", "5"];
        a.extend(args);
        assert_fails(&ikchain(d.path(), &a), 2, &needles);
    }
}
