//! `ikchain solve --iterations` end to end: one JSONL line per iteration that replays, the
//! skeleton's trace, and an iterations file that is never an input or standard output.

/// The lines of a JSONL file.
fn jsonl(path: &std::path::Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// `ikchain solve --iterations`: one line per iteration of every solve with the documented
/// fields; per solve as many lines as its `iterations`; the steps, applied from the chain's
/// start pose and then projected into the limits, give each solve's angles exactly.
#[test]
fn solve_writes_one_line_per_iteration_that_replays() {
    use crate::util::{ikchain, stderr, text};
    let d = tempfile::tempdir().unwrap();
    std::fs::write(
        d.path().join("t.csv"),
        "x,y\n100,50\n-120,80\n900,0\n30,-40\n",
    )
    .unwrap();
    for solver in ["gradient", "ccd", "fabrik", "dls"] {
        let out = d.path().join(format!("{solver}.jsonl"));
        let o = ikchain(
            d.path(),
            &[
                "solve",
                "--solver",
                solver,
                "--lengths",
                "100,80,60",
                "--angles",
                "10,20,30",
                "--limits",
                "-170:170,-100:100,-100:100",
                "--targets",
                "t.csv",
                "--iterations",
                out.to_str().unwrap(),
            ],
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let solves: Vec<serde_json::Value> = text(&o.stdout)
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        let its = jsonl(&out);
        let limits = [(-170f64, 170f64), (-100.0, 100.0), (-100.0, 100.0)];
        let mut angles: Vec<f64> = [10f64, 20.0, 30.0].iter().map(|a| a.to_radians()).collect();
        let mut k = 0;
        for (s, line) in solves.iter().enumerate() {
            let n = line["iterations"].as_u64().unwrap() as usize;
            for i in 0..n {
                let it = &its[k];
                k += 1;
                let keys: Vec<&str> = it.as_object().unwrap().keys().map(|k| k.as_str()).collect();
                assert_eq!(
                    keys[..7],
                    [
                        "solve",
                        "iteration",
                        "solver",
                        "angles_rad",
                        "err",
                        "error_px",
                        "step_rad"
                    ]
                );
                assert_eq!(it["solve"], s);
                assert_eq!(it["iteration"], i + 1);
                assert_eq!(it["solver"], solver);
                let own = match solver {
                    "gradient" => &["gradient", "probes"][..],
                    "ccd" => &["turns"][..],
                    "fabrik" => &["forward", "backward"][..],
                    _ => &["columns", "damping"][..],
                };
                for f in own {
                    assert!(it.get(f).is_some(), "{solver}: no {f} in {it}");
                }
                for ((a, st), (lo, hi)) in
                    angles.iter_mut().zip(floats(&it["step_rad"])).zip(limits)
                {
                    *a = (*a + st).clamp(lo.to_radians(), hi.to_radians());
                }
                assert_eq!(
                    angles,
                    floats(&it["angles_rad"]),
                    "{solver} solve {s} iteration {}",
                    i + 1
                );
            }
            let degrees: Vec<f64> = angles.iter().map(|a| a.to_degrees()).collect();
            assert_eq!(degrees, floats(&line["angles_deg"]), "{solver} solve {s}");
        }
        assert_eq!(
            k,
            its.len(),
            "{solver}: lines beyond the solves' iterations"
        );
    }
}

/// A skeleton's trace names its bones and effectors; an existing file is kept without
/// --force, a missing folder is named, and neither leaves a file behind.
#[test]
fn skeleton_trace_and_bad_outputs() {
    use crate::util::{assert_fails, ikchain, listing, root, stderr};
    let d = tempfile::tempdir().unwrap();
    let sk = root().join("examples/skeletons/y.toml");
    let sk = sk.to_str().unwrap();
    for solver in ["gradient", "ccd", "fabrik", "dls"] {
        let o = ikchain(
            d.path(),
            &[
                "solve",
                "--skeleton",
                sk,
                "--solver",
                solver,
                "--target",
                "left=330,330",
                "--target",
                "right=480,340",
                "--iterations",
                "y.jsonl",
                "--force",
            ],
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let its = jsonl(&d.path().join("y.jsonl"));
        assert!(!its.is_empty());
        let first = &its[0];
        assert_eq!(first["angles_rad"].as_array().unwrap().len(), 3);
        match solver {
            "gradient" => {
                let c = first["contributions"].as_object().unwrap();
                assert_eq!(c.keys().collect::<Vec<_>>(), ["left", "right"]);
            }
            "ccd" => {
                let trunk = first["turns"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .find(|t| t["bone"] == "trunk")
                    .unwrap();
                assert_eq!(trunk["joint"], 0, "joints are numbered in the file's order");
                assert!(
                    trunk["contributions"]["left"].is_f64()
                        && trunk["contributions"]["right"].is_f64()
                );
            }
            "fabrik" => {
                let sub = &first["sub_bases"][0];
                assert_eq!(sub["bone"], "trunk");
                assert_eq!(sub["proposals"].as_array().unwrap().len(), 2);
            }
            _ => {
                let c = first["columns"].as_object().unwrap();
                assert_eq!(c.keys().collect::<Vec<_>>(), ["left", "right"]);
                assert_eq!(c["left"].as_array().unwrap().len(), 3);
            }
        }
    }
    let before = std::fs::read(d.path().join("y.jsonl")).unwrap();
    let o = ikchain(
        d.path(),
        &["solve", "--target", "10,10", "--iterations", "y.jsonl"],
    );
    assert_fails(&o, 2, &["--iterations", "y.jsonl exists", "--force"]);
    assert_eq!(std::fs::read(d.path().join("y.jsonl")).unwrap(), before);
    let o = ikchain(
        d.path(),
        &[
            "solve",
            "--target",
            "10,10",
            "--iterations",
            "no/such/x.jsonl",
        ],
    );
    assert_fails(&o, 2, &["--iterations", "no/such"]);
    // A bad target on the way: nothing lands, the old file stays.
    std::fs::write(d.path().join("bad.csv"), "x,y\n1,2\nnan,3\n").unwrap();
    let o = ikchain(
        d.path(),
        &[
            "solve",
            "--targets",
            "bad.csv",
            "--iterations",
            "y.jsonl",
            "--force",
        ],
    );
    assert!(!o.status.success());
    assert_eq!(std::fs::read(d.path().join("y.jsonl")).unwrap(), before);
    assert_eq!(listing(d.path()), ["bad.csv", "y.jsonl"]);
}

/// `--iterations` never lands on an input or on the file standard output goes to, even with
/// `--force`; the input is left as it was.
#[test]
fn the_iterations_file_is_never_an_input_or_stdout() {
    let d = tempfile::tempdir().unwrap();
    let sk = d.path().join("y.toml");
    std::fs::copy(crate::util::root().join("examples/skeletons/y.toml"), &sk).unwrap();
    let before = std::fs::read(&sk).unwrap();
    let o = crate::util::ikchain(
        d.path(),
        &[
            "solve",
            "--skeleton",
            "y.toml",
            "--target",
            "left=1,1",
            "--iterations",
            "y.toml",
            "--force",
        ],
    );
    crate::util::assert_fails(&o, 2, &["--iterations y.toml", "--skeleton file"]);
    assert_eq!(std::fs::read(&sk).unwrap(), before);
    std::fs::write(d.path().join("t.csv"), "1,1\n2,2\n").unwrap();
    let o = crate::util::ikchain(
        d.path(),
        &[
            "solve",
            "--targets",
            "t.csv",
            "--iterations",
            "./t.csv",
            "--force",
        ],
    );
    crate::util::assert_fails(&o, 2, &["--iterations ./t.csv", "--targets file"]);
    assert_eq!(
        std::fs::read_to_string(d.path().join("t.csv")).unwrap(),
        "1,1\n2,2\n"
    );
    // Standard output into the same file.
    let out = std::fs::File::create(d.path().join("out.jsonl")).unwrap();
    let o = std::process::Command::new(crate::util::BIN)
        .current_dir(d.path())
        .args([
            "solve",
            "--target",
            "10,10",
            "--iterations",
            "out.jsonl",
            "--force",
        ])
        .stdout(out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(crate::util::stderr(&o).contains("standard output already goes to that file"));
}

/// Every method's last record is the result's pose exactly, in radians as the result gives it
/// in degrees, where the solve takes an unlimited joint past half a turn (DLS ends the 12
/// segments toward (-200, 300) with one joint at 165 degrees, reached from the far side).
#[test]
fn the_last_record_holds_the_result_in_every_method() {
    use crate::util::{ikchain, stderr, text};
    let d = tempfile::tempdir().unwrap();
    for solver in ikchain::SolverKind::ALL.iter().map(|k| k.name()) {
        let out = d.path().join(format!("{solver}.jsonl"));
        let args = format!("solve --solver {solver} --segments 12 --target=-200,300 --iterations");
        let mut args: Vec<&str> = args.split(' ').collect();
        args.push(out.to_str().unwrap());
        let o = ikchain(d.path(), &args);
        assert!(o.status.success(), "{solver}: {}", stderr(&o));
        let result: serde_json::Value = serde_json::from_str(text(&o.stdout).trim()).unwrap();
        let degrees = floats(&result["angles_deg"]);
        let its = jsonl(&out);
        let last = floats(&its.last().unwrap()["angles_rad"]);
        for (i, (r, l)) in degrees.iter().zip(&last).enumerate() {
            assert_eq!(
                *r,
                l.to_degrees(),
                "{solver}: joint {i} ends at {} deg in the last record, {r} in the result",
                l.to_degrees()
            );
        }
    }
}
