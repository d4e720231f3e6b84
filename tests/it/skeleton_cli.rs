//! `ikchain solve --skeleton` and `ikchain bench --skeleton` end to end: the JSON per frame,
//! targets by flag and by CSV, weights, and every bad skeleton or target exiting 2 with the
//! place named.

use std::path::Path;

use serde_json::Value;

use crate::util::{assert_fails, ikchain, root, stderr, text};

fn example() -> String {
    root()
        .join("examples/skeletons/y.toml")
        .display()
        .to_string()
}

fn lines(stdout: &[u8]) -> Vec<Value> {
    text(stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

#[test]
fn one_frame_by_flags_in_the_documented_form() {
    let d = tempfile::tempdir().unwrap();
    let sk = example();
    let o = ikchain(
        d.path(),
        &[
            "solve",
            "--skeleton",
            &sk,
            "--target",
            "right=496,354",
            "--target",
            "left=407,303",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v = lines(&o.stdout);
    assert_eq!(v.len(), 1);
    let v = &v[0];
    let keys: Vec<&str> = v.as_object().unwrap().keys().map(|k| k.as_str()).collect();
    assert_eq!(
        keys,
        [
            "targets",
            "angles_deg",
            "effectors",
            "errors",
            "error",
            "iterations",
            "converged",
            "micros"
        ]
    );
    // Effectors in the file's `effectors` order, whatever order the flags came in.
    let names: Vec<&str> = v["effectors"]
        .as_object()
        .unwrap()
        .keys()
        .map(|k| k.as_str())
        .collect();
    assert_eq!(names, ["left", "right"]);
    assert_eq!(v["targets"]["left"], serde_json::json!([407.0, 303.0]));
    assert_eq!(v["angles_deg"].as_array().unwrap().len(), 3);
    assert_eq!(v["converged"], true, "{v}");
    let worst = v["errors"]["left"]
        .as_f64()
        .unwrap()
        .max(v["errors"]["right"].as_f64().unwrap());
    assert_eq!(v["error"].as_f64().unwrap(), worst);
    assert!(worst <= 0.1);
}

#[test]
fn free_effectors_are_left_out_and_no_target_converges() {
    let d = tempfile::tempdir().unwrap();
    let sk = example();
    let o = ikchain(
        d.path(),
        &["solve", "--skeleton", &sk, "--target", "left=407,303"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v = &lines(&o.stdout)[0];
    assert!(v["targets"].get("right").is_none());
    assert!(v["errors"].get("right").is_none());
    assert!(v["effectors"].get("right").is_some());
    // A CSV row with every pair empty: no target at all.
    std::fs::write(
        d.path().join("t.csv"),
        "right.x,right.y,left.x,left.y\n,,,\n",
    )
    .unwrap();
    let o = ikchain(
        d.path(),
        &["solve", "--skeleton", &sk, "--targets", "t.csv"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v = &lines(&o.stdout)[0];
    assert_eq!(v["error"], 0.0);
    assert_eq!(v["converged"], true);
    assert_eq!(v["targets"], serde_json::json!({}));
}

#[test]
fn a_csv_is_solved_frame_after_frame() {
    let d = tempfile::tempdir().unwrap();
    let sk = example();
    std::fs::write(
        d.path().join("t.csv"),
        "left.x,left.y,right.x,right.y\n407,303,496,354\n# a comment\n400,310,,\n",
    )
    .unwrap();
    let o = ikchain(
        d.path(),
        &["solve", "--skeleton", &sk, "--targets", "t.csv"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v = lines(&o.stdout);
    assert_eq!(v.len(), 2);
    assert!(v[1]["targets"].get("right").is_none());
    assert_eq!(v[1]["targets"]["left"], serde_json::json!([400.0, 310.0]));
}

#[test]
fn a_weight_pulls_the_compromise_toward_its_effector() {
    // Targets too far apart for the trunk's two branches: the heavier one wins more.
    let d = tempfile::tempdir().unwrap();
    let sk = example();
    let run = |w: &str| {
        let o = ikchain(
            d.path(),
            &[
                "solve",
                "--skeleton",
                &sk,
                "--solver",
                "dls",
                "--target",
                "left=250,300",
                "--target",
                "right=550,300",
                "--weight",
                w,
            ],
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let v = &lines(&o.stdout)[0];
        (
            v["errors"]["left"].as_f64().unwrap(),
            v["errors"]["right"].as_f64().unwrap(),
        )
    };
    let (l1, r1) = run("left=1");
    let (l9, r9) = run("left=9");
    assert!(l9 < l1 && r9 > r1, "left {l1} -> {l9}, right {r1} -> {r9}");
}

fn bad_file(dir: &Path, name: &str, body: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, body).unwrap();
    p.display().to_string()
}

const Y: &str = "[skeleton]\nbase = [400, 500]\n[[skeleton.bone]]\nname = \"trunk\"\nlength = 120\nangle = -90\n[[skeleton.bone]]\nname = \"left\"\nparent = \"trunk\"\nlength = 80\n[[skeleton.bone]]\nname = \"right\"\nparent = \"trunk\"\nlength = 80\n";

#[test]
fn bad_skeletons_exit_2_naming_file_line_column_and_field() {
    let d = tempfile::tempdir().unwrap();
    let cases: &[(&str, String, &[&str])] = &[
        (
            "parent.toml",
            Y.replace(
                "parent = \"trunk\"\nlength = 80\n[[",
                "parent = \"trunc\"\nlength = 80\n[[",
            ),
            &[
                "parent.toml:9:10",
                "skeleton.bone[1].parent",
                "\"trunc\" is no bone",
            ],
        ),
        (
            "cycle.toml",
            Y.replace(
                "name = \"trunk\"\n",
                "name = \"trunk\"\nparent = \"left\"\n",
            ),
            &["cycle.toml:", "skeleton.bone[0].parent", "cycle"],
        ),
        (
            "twice.toml",
            Y.replace("name = \"right\"", "name = \"left\""),
            &[
                "twice.toml:12:8",
                "skeleton.bone[2].name",
                "two bones are named left",
            ],
        ),
        (
            "name.toml",
            Y.replace("name = \"right\"", "name = \"r ight\""),
            &["name.toml:12:8", "skeleton.bone[2].name", "must match"],
        ),
        (
            "eff.toml",
            Y.replace(
                "base = [400, 500]",
                "base = [400, 500]\neffectors = [\"left\", \"hand\"]",
            ),
            &["eff.toml:3:13", "skeleton.effectors", "\"hand\" is no bone"],
        ),
        (
            "none.toml",
            "[skeleton]\nbase = [0, 0]\n".into(),
            &["none.toml:1:1", "at least one bone"],
        ),
        (
            "table.toml",
            "[solver]\nsolver = \"dls\"\n".into(),
            &["no [skeleton] table"],
        ),
        (
            "chain.toml",
            "[chain]\nsegments = 3\n".into(),
            &["chain.toml:1:2", "unknown field `chain`"],
        ),
        (
            "len.toml",
            Y.replace("length = 120", "length = -120"),
            &["len.toml:5:10", "skeleton.bone[0].length", "got -120"],
        ),
        (
            "zero.toml",
            Y.replace("length = 120", "length = 0"),
            &["skeleton.bone[0].length", "got 0"],
        ),
        (
            "nan.toml",
            Y.replace("length = 120", "length = nan"),
            &["skeleton.bone[0].length", "got NaN"],
        ),
        (
            "weight.toml",
            Y.replace("name = \"right\"", "name = \"right\"\nweight = -2"),
            &["weight.toml:13:10", "skeleton.bone[2].weight", "got -2"],
        ),
        (
            "trunkweight.toml",
            Y.replace("length = 120", "length = 120\nweight = 2"),
            &[
                "trunkweight.toml:6:10",
                "skeleton.bone[0].weight",
                "bone trunk is no effector",
            ],
        ),
        (
            "inf.toml",
            Y.replace("name = \"right\"", "name = \"right\"\nweight = inf"),
            &["skeleton.bone[2].weight", "got inf"],
        ),
        (
            "unknown.toml",
            Y.replace("length = 120", "length = 120\nlenght = 3"),
            &["unknown.toml:6:1", "lenght"],
        ),
        (
            "missing.toml",
            Y.replace("length = 120\n", ""),
            &["missing.toml:", "length"],
        ),
        (
            "syntax.toml",
            Y.replace("length = 120", "length = = 120"),
            &["syntax.toml:5:"],
        ),
    ];
    for (name, body, needles) in cases {
        let p = bad_file(d.path(), name, body);
        let o = ikchain(
            d.path(),
            &["solve", "--skeleton", &p, "--target", "left=1,1"],
        );
        assert_fails(&o, 2, needles);
    }
    // More than 100,000 bones.
    let mut big = String::from("[skeleton]\n");
    for k in 0..100_001 {
        big.push_str(&format!("[[skeleton.bone]]\nname = \"b{k}\"\nlength = 1\n"));
    }
    let p = bad_file(d.path(), "big.toml", &big);
    assert_fails(
        &ikchain(d.path(), &["solve", "--skeleton", &p, "--target", "b0=1,1"]),
        2,
        &["at most 100000 bones"],
    );
    // An unknown name among many effectors lists 20 of them and says how many more.
    let mut fan = String::from("[skeleton]\n");
    for k in 0..100 {
        fan.push_str(&format!(
            "[[skeleton.bone]]\nname = \"e{k:03}\"\nlength = 1\n"
        ));
    }
    let p = bad_file(d.path(), "fan.toml", &fan);
    let o = ikchain(
        d.path(),
        &["solve", "--skeleton", &p, "--target", "hand=1,1"],
    );
    assert_fails(&o, 2, &["e000, e001", "e019 and 80 more"]);
    assert!(!stderr(&o).contains("e020"), "{}", stderr(&o));
    // A missing file.
    assert_fails(
        &ikchain(
            d.path(),
            &["solve", "--skeleton", "nope.toml", "--target", "left=1,1"],
        ),
        2,
        &["nope.toml"],
    );
}

#[test]
fn bad_targets_exit_2_naming_the_flag_or_the_line() {
    let d = tempfile::tempdir().unwrap();
    let sk = example();
    let run = |args: &[&str]| {
        let mut all = vec!["solve", "--skeleton", sk.as_str()];
        all.extend_from_slice(args);
        ikchain(d.path(), &all)
    };
    assert_fails(
        &run(&["--target", "hand=1,1"]),
        2,
        &["--target hand", "no effector", "left, right"],
    );
    assert_fails(
        &run(&["--target", "left=1,1", "--target", "left=2,2"]),
        2,
        &["--target left", "twice"],
    );
    assert_fails(&run(&["--target", "1,1"]), 2, &["NAME=X,Y"]);
    assert_fails(&run(&["--target", "left=1"]), 2, &["--target"]);
    assert_fails(&run(&["--target", "left=nan,1"]), 2, &["--target"]);
    assert_fails(
        &run(&["--weight", "left=0", "--target", "left=1,1"]),
        2,
        &["--weight", "got 0"],
    );
    assert_fails(
        &run(&["--weight", "hand=2", "--target", "left=1,1"]),
        2,
        &["--weight hand=2", "no effector"],
    );
    assert_fails(
        &run(&[
            "--weight", "left=2", "--weight", "left=3", "--target", "left=1,1",
        ]),
        2,
        &["--weight left=3", "given twice"],
    );
    assert_fails(
        &run(&["--segments", "3", "--target", "left=1,1"]),
        2,
        &["--segments does not apply"],
    );
    let csv = |name: &str, body: &str| {
        std::fs::write(d.path().join(name), body).unwrap();
        name.to_string()
    };
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "col.csv",
            "left.x,left.y,hand.x,hand.y\n1,2,3,4\n",
            &["col.csv:1", "\"hand.x\" names no effector"],
        ),
        (
            "half.csv",
            "left.x,left.y\n1,\n",
            &["half.csv:2", "both be given or both be empty"],
        ),
        (
            "alone.csv",
            "left.x\n1\n",
            &["alone.csv:1", "come together"],
        ),
        (
            "twice.csv",
            "left.x,left.y,left.x\n1,2,3\n",
            &["twice.csv:1", "twice"],
        ),
        (
            "word.csv",
            "left.x,left.y\n1,two\n",
            &["word.csv:2", "not a number"],
        ),
        (
            "count.csv",
            "left.x,left.y\n1,2,3\n",
            &["count.csv:2", "expected 2 fields"],
        ),
        ("empty.csv", "", &["empty.csv", "header"]),
        ("rows.csv", "left.x,left.y\n", &["rows.csv", "no targets"]),
        (
            "head.csv",
            "x,y\n1,2\n",
            &["head.csv:1", "not NAME.x, NAME.y or NAME.angle"],
        ),
    ];
    for (name, body, needles) in cases {
        let f = csv(name, body);
        assert_fails(&run(&["--targets", &f]), 2, needles);
    }
    // On a chain, named targets and weights are refused.
    assert_fails(
        &ikchain(d.path(), &["solve", "--target", "left=1,1"]),
        2,
        &["no name"],
    );
    assert_fails(
        &ikchain(d.path(), &["solve", "--target", "1,1", "--weight", "a=1"]),
        2,
        &["--skeleton"],
    );
    assert_fails(
        &ikchain(d.path(), &["solve", "--target", "1,1", "--target", "2,2"]),
        2,
        &["one effector"],
    );
}

#[test]
fn bench_skeleton_json_has_the_documented_fields() {
    let d = tempfile::tempdir().unwrap();
    let o = ikchain(
        d.path(),
        &[
            "bench",
            "--skeleton",
            "double-y",
            "--solver",
            "fabrik,dls",
            "--format",
            "json",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let rows: Vec<Value> = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(rows.len(), 2);
    for r in &rows {
        let keys: Vec<&str> = r.as_object().unwrap().keys().map(|k| k.as_str()).collect();
        assert_eq!(
            keys,
            [
                "solver",
                "tree",
                "mean_error",
                "max_error",
                "mean_iterations",
                "median_micros",
                "p99_micros",
                "jitter_rad",
                "order_rad",
                "pin_drift_px"
            ]
        );
        assert_eq!(r["tree"], "double-y");
        assert_eq!(r["order_rad"], 0.0, "{r}");
        assert!(r["jitter_rad"].as_f64().unwrap() <= 1e-6, "{r}");
        assert!(r["pin_drift_px"].as_f64().is_some());
    }
    let o = ikchain(
        d.path(),
        &[
            "bench",
            "--skeleton",
            "y",
            "--solver",
            "ccd",
            "--format",
            "csv",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let t = text(&o.stdout);
    let mut l = t.lines();
    assert_eq!(
        l.next().unwrap(),
        "solver,tree,mean_error,max_error,mean_iterations,median_micros,p99_micros,jitter_rad,order_rad,pin_drift_px"
    );
    let row = l.next().unwrap();
    assert!(row.starts_with("ccd,y,") && row.ends_with(','), "{row}");
    assert_fails(
        &ikchain(d.path(), &["bench", "--skeleton", "tree"]),
        2,
        &["invalid value"],
    );
}

#[test]
fn bench_skeleton_honours_the_solve_flags_and_refuses_the_others() {
    let d = tempfile::tempdir().unwrap();
    let bench = |extra: &[&str]| {
        let mut a = vec!["bench", "--skeleton", "y", "--solver", "dls"];
        a.extend_from_slice(extra);
        ikchain(d.path(), &a)
    };
    let o = bench(&[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        text(&o.stdout)
            .lines()
            .next()
            .unwrap()
            .contains("tolerance 0.1 px, at most 200 iterations")
    );
    let o = bench(&["--tolerance", "5", "--max-iterations", "7"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let t = text(&o.stdout);
    assert!(
        t.lines()
            .next()
            .unwrap()
            .contains("tolerance 5 px, at most 7 iterations"),
        "{t}"
    );
    let row = t.lines().nth(2).unwrap();
    let mean_it: f64 = row.split_whitespace().nth(3).unwrap().parse().unwrap();
    assert!(mean_it <= 7.0, "{row}");
    for flag in ["--targets", "--seed", "--segments", "--length"] {
        assert_fails(&bench(&[flag, "3"]), 2, &[flag, "cannot be used with"]);
    }
    assert_fails(
        &bench(&["--tolerance", "-1"]),
        2,
        &["--tolerance", "got -1"],
    );
}

/// Two far targets that nearly cancel (Y's arms pulled apart): FABRIK's steps stay within
/// its 0.5 rad cap in the iteration trace and it ends on the compromise the others find.
#[test]
fn fabrik_on_conflicting_far_targets_is_capped_and_agrees() {
    let d = tempfile::tempdir().unwrap();
    let sk = example();
    let solve = |solver: &str, extra: &[&str]| {
        let mut a = vec![
            "solve",
            "--skeleton",
            sk.as_str(),
            "--solver",
            solver,
            "--target",
            "left=1e12,1",
            "--target",
            "right=-1e12,5",
        ];
        a.extend_from_slice(extra);
        let o = ikchain(d.path(), &a);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: Value = serde_json::from_slice(&o.stdout).unwrap();
        v["angles_deg"]
            .as_array()
            .unwrap()
            .iter()
            .map(|a| a.as_f64().unwrap())
            .collect::<Vec<f64>>()
    };
    let fabrik = solve("fabrik", &["--iterations", "it.json"]);
    for line in std::fs::read_to_string(d.path().join("it.json"))
        .unwrap()
        .lines()
    {
        let r: Value = serde_json::from_str(line).unwrap();
        for s in r["step_rad"].as_array().unwrap() {
            assert!(s.as_f64().unwrap().abs() <= 0.5 + 1e-12, "{line}");
        }
    }
    for other in ["gradient", "ccd", "dls"] {
        let o = solve(other, &[]);
        for (a, b) in fabrik.iter().zip(&o) {
            assert!((a - b).abs() < 0.01, "fabrik {fabrik:?} vs {other} {o:?}");
        }
    }
}
