//! `ikchain bench` end to end: the JSON fields, the CSV, the plot, and bad options.

use crate::util::ikchain;

#[test]
fn json_has_a_row_per_solver_and_set() {
    let d = tempfile::tempdir().unwrap();
    let o = ikchain(d.path(), &["bench", "--targets", "40", "--format", "json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows: Vec<serde_json::Value> = serde_json::from_slice(&o.stdout).unwrap();
    // Two sets (reachable, unreachable) for each of the eight solvers.
    assert_eq!(rows.len(), 2 * ::ikchain::SolverKind::ALL.len());
    assert_eq!(rows.len(), 16);
    for r in &rows {
        for k in [
            "solver",
            "set",
            "success_rate",
            "mean_iterations",
            "median_iterations",
            "median_micros",
            "p99_micros",
            "worst_error",
        ] {
            assert!(r.get(k).is_some(), "{k} missing in {r}");
        }
        let set = r["set"].as_str().unwrap();
        assert!(set == "reachable" || set == "unreachable");
        let rate = r["success_rate"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&rate));
    }
    // What the protocol asks, on a small sample: DLS reaches everything in few iterations,
    // and CCD, FABRIK and DLS settle on every unreachable target.
    let row = |s: &str, set: &str| {
        rows.iter()
            .find(|r| r["solver"] == s && r["set"] == set)
            .unwrap()
            .clone()
    };
    assert_eq!(row("dls", "reachable")["success_rate"], 1.0);
    assert!(row("dls", "reachable")["mean_iterations"].as_f64().unwrap() <= 10.0);
    for s in ["ccd", "fabrik", "dls"] {
        assert_eq!(row(s, "unreachable")["success_rate"], 1.0, "{s}");
    }
    assert!(
        row("gradient", "reachable")["success_rate"]
            .as_f64()
            .unwrap()
            >= 0.99
    );
}

#[test]
fn same_seed_same_targets_and_iterations() {
    let d = tempfile::tempdir().unwrap();
    let run = || {
        let o = ikchain(
            d.path(),
            &[
                "bench",
                "--targets",
                "30",
                "--format",
                "csv",
                "--solver",
                "fabrik,ccd",
            ],
        );
        assert!(o.status.success());
        String::from_utf8(o.stdout).unwrap()
    };
    let strip = |s: String| -> Vec<String> {
        // Drop the timing columns, which vary.
        s.lines()
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                format!("{},{},{},{},{},{}", f[0], f[1], f[2], f[3], f[4], f[7])
            })
            .collect()
    };
    let a = strip(run());
    assert_eq!(
        a[0],
        "solver,set,success_rate,mean_iterations,median_iterations,worst_error"
    );
    assert_eq!(a.len(), 5);
    assert_eq!(a, strip(run()));
}

#[test]
fn plot_is_written_and_not_overwritten_without_force() {
    let d = tempfile::tempdir().unwrap();
    let o = ikchain(d.path(), &["bench", "--targets", "20", "--plot", "p.png"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let png = std::fs::read(d.path().join("p.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let o = ikchain(d.path(), &["bench", "--targets", "20", "--plot", "p.png"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
}

#[test]
fn bad_options_are_named() {
    let d = tempfile::tempdir().unwrap();
    for (args, needle) in [
        (vec!["--solver", "magic"], "--solver"),
        (vec!["--segments", "0"], "--segments"),
        (vec!["--format", "xml"], "--format"),
        (vec!["--limits", "10:-10"], "--limits"),
        (vec!["--targets", "0"], "--targets"),
        (vec!["--tolerance", "-1"], "tolerance"),
    ] {
        let mut a = vec!["bench"];
        a.extend(args);
        let o = ikchain(d.path(), &a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{a:?}: {err}");
        assert!(err.contains(needle), "{a:?}: {err}");
        assert!(!err.contains("panicked"));
    }
}

#[test]
fn paper_lines_up_table_1_with_our_five() {
    let d = tempfile::tempdir().unwrap();
    let o = ikchain(
        d.path(),
        &[
            "bench",
            "--paper",
            "--targets",
            "30",
            "--seed",
            "3",
            "--format",
            "json",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows: Vec<serde_json::Value> = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(rows.len(), 5);
    let expect = [
        ("FABRIK", 15.5, 0.86, 13.3, "fabrik"),
        ("CCD", 26.3, 4.69, 123.6, "ccd"),
        (
            "Jacobian transpose",
            1311.2,
            9.9,
            12990.0,
            "jacobian-transpose",
        ),
        ("DLS", 998.6, 10.49, 10480.0, "dls"),
        ("SVD-DLS", 808.8, 11.5, 9300.0, "sdls"),
    ];
    for (r, (method, it, ms_it, ms, solver)) in rows.iter().zip(expect) {
        let o = r.as_object().unwrap();
        let mut keys: Vec<&str> = o.keys().map(|k| k.as_str()).collect();
        keys.sort();
        assert_eq!(
            keys,
            [
                "mean_iterations",
                "paper_iterations",
                "paper_method",
                "paper_ms_per_iteration",
                "paper_ms_total",
                "solver",
                "time_vs_fabrik"
            ]
        );
        assert_eq!(r["paper_method"], method);
        assert_eq!(r["paper_iterations"].as_f64(), Some(it));
        assert_eq!(r["paper_ms_per_iteration"].as_f64(), Some(ms_it));
        assert_eq!(r["paper_ms_total"].as_f64(), Some(ms));
        assert_eq!(r["solver"], solver);
        assert!(r["mean_iterations"].as_f64().unwrap() > 0.0);
        assert!(r["time_vs_fabrik"].as_f64().unwrap() > 0.0);
    }
    assert_eq!(rows[0]["time_vs_fabrik"].as_f64(), Some(1.0));
    // The table writes the paper's iterations as the paper does.
    let t = ikchain(d.path(), &["bench", "--paper", "--targets", "30"]);
    assert!(t.status.success());
    let text = String::from_utf8_lossy(&t.stdout);
    for n in [
        "15.5", "26.3", "1311.2", "998.6", "808.8", "0.86", "4.69", "9.90", "10.49", "11.50",
        "13.3", "123.6", "12990.0", "10480.0", "9300.0",
    ] {
        assert!(text.contains(n), "{n} missing from:\n{text}");
    }
    // Bad input names the flag.
    let bad = ikchain(d.path(), &["bench", "--paper", "--targets", "0"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--targets"));
}

/// The plot's curves start at the start pose's distance (the straight chain's effector to
/// the target), the median over the traced targets, for every solver.
#[test]
fn the_plots_first_point_is_the_start_poses_distance() {
    use ikchain::DVec2;
    use ikchain::bench::{BenchConfig, run, targets};
    let cfg = BenchConfig {
        targets: 41,
        traces: 41,
        solvers: ikchain::SolverKind::ALL.to_vec(),
        ..BenchConfig::default()
    };
    let result = run(&cfg).unwrap();
    let reach = cfg.segments as f64 * cfg.length;
    let mut start: Vec<f64> = targets(cfg.seed, cfg.targets, reach, 0.1, 0.95)
        .iter()
        .map(|t| (*t - DVec2::new(reach, 0.0)).length())
        .collect();
    start.sort_by(f64::total_cmp);
    let median = start[start.len() / 2];
    assert_eq!(result.median_traces.len(), ikchain::SolverKind::ALL.len());
    for (kind, trace) in &result.median_traces {
        assert!(
            (trace[0] - median).abs() < 1e-9,
            "{kind:?}: starts at {} not {median}",
            trace[0]
        );
        assert!(
            trace[1] <= trace[0],
            "{kind:?}: rises from {} to {}",
            trace[0],
            trace[1]
        );
    }
}
