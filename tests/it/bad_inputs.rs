//! A table of bad inputs across `solve`, `render`, `bench`, chain files, scripts and target
//! CSVs. Each case runs the binary in a fresh folder holding only the case's files and must
//! exit 2, print no panic, name the flag or the file:line:col and field (every needle in
//! stderr), print nothing on stdout, and write nothing (the folder holds what it held).

use crate::util::{BIN, listing};
use std::process::Command;

/// A valid script, for the cases that break a flag rather than the file.
const SCRIPT: &str = "[canvas]\nwidth = 64\nheight = 48\n[chain]\nsegments = 3\nlength = 8\nbase = [32, 24]\n[path]\nshape = \"circle\"\ncenter = [32, 24]\nradius = 10\nduration = 1\n";

pub(crate) struct Case {
    args: &'static [&'static str],
    files: &'static [(&'static str, &'static str)],
    needles: &'static [&'static str],
}

pub(crate) const fn case(
    args: &'static [&'static str],
    files: &'static [(&'static str, &'static str)],
    needles: &'static [&'static str],
) -> Case {
    Case {
        args,
        files,
        needles,
    }
}

const S: &[(&str, &str)] = &[("s.toml", SCRIPT)];
const NONE: &[(&str, &str)] = &[];

const P: &str = "[path]\nsamples = [[1, 2]]\n";

fn cases() -> Vec<Case> {
    let mut all = vec![
        // ---- solve: chain flags
        case(
            &["solve", "--segments", "-1", "--target", "1,1"],
            NONE,
            &["--segments", "negative"],
        ),
        case(
            &["solve", "--segments", "0", "--target", "1,1"],
            NONE,
            &["--segments", "at least one segment"],
        ),
        case(
            &["solve", "--segments", "100001", "--target", "1,1"],
            NONE,
            &["--segments", "at most 100000"],
        ),
        case(
            &["solve", "--segments", "100000000", "--target", "1,1"],
            NONE,
            &["--segments", "at most 100000"],
        ),
        case(
            &["solve", "--segments", "abc", "--target", "1,1"],
            NONE,
            &["--segments", "not a whole number"],
        ),
        case(
            &["solve", "--length", "-3", "--target", "1,1"],
            NONE,
            &["--length", "> 0"],
        ),
        case(
            &["solve", "--length", "0", "--target", "1,1"],
            NONE,
            &["--length", "> 0"],
        ),
        case(
            &["solve", "--length", "nan", "--target", "1,1"],
            NONE,
            &["--length", "finite"],
        ),
        case(
            &["solve", "--length", "inf", "--target", "1,1"],
            NONE,
            &["--length", "finite"],
        ),
        case(
            &["solve", "--length", "1e13", "--target", "1,1"],
            NONE,
            &["--length", "1e12"],
        ),
        case(
            &["solve", "--lengths", "10,-1", "--target", "1,1"],
            NONE,
            &["--lengths", "segment 1"],
        ),
        case(
            &["solve", "--lengths", "10,,20", "--target", "1,1"],
            NONE,
            &["--lengths", "entry 2"],
        ),
        case(
            &["solve", "--lengths", "1e12,1e12", "--target", "1,1"],
            NONE,
            &["--lengths", "reach", "1e12"],
        ),
        case(
            &["solve", "--lengths", "1e308,1e308", "--target", "1,1"],
            NONE,
            &["--lengths", "1e308"],
        ),
        case(
            &[
                "solve",
                "--segments",
                "3",
                "--lengths",
                "1,2",
                "--target",
                "1,1",
            ],
            NONE,
            &["--lengths", "--segments"],
        ),
        case(
            &[
                "solve",
                "--length",
                "5",
                "--lengths",
                "1,2",
                "--target",
                "1,1",
            ],
            NONE,
            &["--length"],
        ),
        case(
            &["solve", "--base", "1", "--target", "1,1"],
            NONE,
            &["--base", "X,Y"],
        ),
        case(
            &["solve", "--base", "1,2,3", "--target", "1,1"],
            NONE,
            &["--base", "X,Y"],
        ),
        case(
            &["solve", "--target", "1,2,nan"],
            NONE,
            &["--target", "finite"],
        ),
        case(
            &["solve", "--target", "1,2,3,4"],
            NONE,
            &["--target", "X,Y or X,Y,A", "got 4 values"],
        ),
        case(
            &["solve", "--target", "1,2,3", "--angle-weight", "0"],
            NONE,
            &["--angle-weight", "angle_weight", "> 0"],
        ),
        case(
            &["solve", "--target", "1,2,3", "--angle-tolerance", "0"],
            NONE,
            &["--angle-tolerance", "angle_tolerance", "> 0"],
        ),
        case(
            &["solve", "--target", "1,2,3", "--angle-tolerance", "nan"],
            NONE,
            &["--angle-tolerance", "finite"],
        ),
        case(
            &["solve", "--base", "nan,0", "--target", "1,1"],
            NONE,
            &["--base", "finite"],
        ),
        case(
            &["solve", "--base", "-1e308,0", "--target", "1,1"],
            NONE,
            &["--base", "1e12"],
        ),
        case(
            &[
                "solve",
                "--segments",
                "3",
                "--angles",
                "1,2",
                "--target",
                "1,1",
            ],
            NONE,
            &["--angles", "--segments"],
        ),
        case(
            &["solve", "--angles", "1,nan", "--target", "1,1"],
            NONE,
            &["--angles", "finite"],
        ),
        case(
            &["solve", "--limits", "10:-10", "--target", "1,1"],
            NONE,
            &["--limits", "above max"],
        ),
        case(
            &["solve", "--limits", "1:2,3:4", "--target", "1,1"],
            NONE,
            &["--limits", "5 segments"],
        ),
        case(
            &["solve", "--limits", "a:b", "--target", "1,1"],
            NONE,
            &["--limits", "not a number"],
        ),
        case(
            &["solve", "--limits", "5", "--target", "1,1"],
            NONE,
            &["--limits", "MIN:MAX"],
        ),
        case(
            &["solve", "--limits", "-400:400", "--target", "1,1"],
            NONE,
            &["--limits", "one turn"],
        ),
        case(
            &["solve", "--limits", "-10:400", "--target", "1,1"],
            NONE,
            &["--limits", "one turn"],
        ),
        case(
            &["solve", "--stiffness", "-1", "--target", "1,1"],
            NONE,
            &["--stiffness", ">= 0"],
        ),
        case(
            &["solve", "--stiffness", "1,2", "--target", "1,1"],
            NONE,
            &["--stiffness", "5 segments"],
        ),
        case(
            &["solve", "--stiffness", "x", "--target", "1,1"],
            NONE,
            &["--stiffness", "not a number"],
        ),
        // ---- solve: solver flags and targets
        case(
            &["solve", "--solver", "magic", "--target", "1,1"],
            NONE,
            &["--solver", "magic"],
        ),
        case(
            &["solve", "--mode", "fast", "--target", "1,1"],
            NONE,
            &["--mode", "fast"],
        ),
        case(
            &["solve", "--tolerance", "-1", "--target", "1,1"],
            NONE,
            &["--tolerance", ">= 0"],
        ),
        case(
            &["solve", "--tolerance", "nan", "--target", "1,1"],
            NONE,
            &["--tolerance", "finite"],
        ),
        case(
            &["solve", "--probe", "0", "--target", "1,1"],
            NONE,
            &["--probe", "1e-6"],
        ),
        case(
            &["solve", "--probe", "1e-300", "--target", "1,1"],
            NONE,
            &["--probe", "1e-300"],
        ),
        case(
            &["solve", "--probe", "5e-324", "--target", "1,1"],
            NONE,
            &["--probe", "5e-324"],
        ),
        case(
            &["solve", "--probe", "91", "--target", "1,1"],
            NONE,
            &["--probe", "90"],
        ),
        case(
            &["solve", "--max-iterations", "-1", "--target", "1,1"],
            NONE,
            &["--max-iterations", "negative"],
        ),
        case(
            &["solve", "--max-iterations", "1000001", "--target", "1,1"],
            NONE,
            &["--max-iterations", "1000000"],
        ),
        case(&["solve", "--target", "1"], NONE, &["--target", "X,Y"]),
        case(
            &["solve", "--target", "1e300,1e300"],
            NONE,
            &["--target", "1e12"],
        ),
        case(
            &["solve", "--target", "1.7e308,-1.7e308"],
            NONE,
            &["--target", "1e12"],
        ),
        case(
            &["solve", "--target", "nan,0"],
            NONE,
            &["--target", "finite"],
        ),
        case(&["solve"], NONE, &["--target"]),
        case(
            &["solve", "--target", "1,1", "--targets", "t.csv"],
            &[("t.csv", "1,1\n")],
            &["--target"],
        ),
        case(
            &["solve", "--targets", "missing.csv"],
            NONE,
            &["missing.csv", "No such file"],
        ),
        case(
            &["solve", "--targets", "/dev/zero"],
            NONE,
            &["/dev/zero", "not a regular file"],
        ),
        case(&["solve", "--targets", "."], NONE, &["folder"]),
        case(
            &["solve", "--chain", "missing.toml", "--target", "1,1"],
            NONE,
            &["missing.toml", "No such file"],
        ),
        case(
            &["solve", "--chain", "/dev/zero", "--target", "1,1"],
            NONE,
            &["/dev/zero", "not a regular file"],
        ),
        case(
            &["solve", "--chain", "/dev/null", "--target", "1,1"],
            NONE,
            &["/dev/null", "not a regular file"],
        ),
        // ---- target CSVs, chain files and scripts: bad_inputs_files.rs
        // ---- render flags
        case(
            &["render", "s.toml", "-o", "o.gif", "--size", "-5x5"],
            S,
            &["--size", "-5"],
        ),
        case(
            &["render", "s.toml", "-o", "o.gif", "--size", "0x10"],
            S,
            &["--size", "16384"],
        ),
        case(
            &["render", "s.toml", "-o", "o.gif", "--size", "20000x10"],
            S,
            &["--size", "16384"],
        ),
        case(
            &["render", "s.toml", "-o", "o.gif", "--frames", "-1..5"],
            S,
            &["--frames", "-1"],
        ),
        case(
            &["render", "s.toml", "-o", "o.gif", "--frames", "5..5"],
            S,
            &["--frames", "empty"],
        ),
        case(
            &["render", "s.toml", "-o", "o.gif", "--frames", "1000..2000"],
            S,
            &["--frames", "after the last frame"],
        ),
        case(
            &["render", "s.toml", "-o", "o.gif", "--fps", "0"],
            S,
            &["--fps"],
        ),
        case(
            &["render", "s.toml", "-o", "o.gif", "--fps", "-3"],
            S,
            &["--fps"],
        ),
        case(
            &["render", "s.toml", "-o", "o.gif", "--format", "bmp"],
            S,
            &["--format", "bmp"],
        ),
        case(
            &["render", "s.toml", "-o", "o.gif", "--trace", "o.gif"],
            S,
            &["--trace", "the output itself"],
        ),
        case(
            &["render", "s.toml", "-o", "o.gif", "--trace", "./o.gif"],
            S,
            &["--trace", "the output itself"],
        ),
        case(
            &["render", "nope.toml", "-o", "o.gif"],
            NONE,
            &["nope.toml", "No such file"],
        ),
        case(
            &["render", "/dev/zero", "-o", "o.gif"],
            NONE,
            &["/dev/zero", "not a regular file"],
        ),
        case(&["render", ".", "-o", "o.gif"], NONE, &["folder"]),
        case(
            &["render", "s.toml", "-o", "o.gif"],
            &[("s.toml", SCRIPT), ("o.gif", "mine")],
            &["o.gif", "--force"],
        ),
        case(
            &[
                "render",
                "s.toml",
                "-o",
                "/dev/full",
                "--format",
                "gif",
                "--force",
            ],
            S,
            &["/dev/full", "not a regular file"],
        ),
        case(
            &["render", "s.toml", "-o", "/dev/full", "--force"],
            S,
            &["/dev/full", "not a folder"],
        ),
        case(
            &["render", "s.toml", "-o", "nodir/o.gif"],
            S,
            &["nodir", "does not exist"],
        ),
        // ---- bench
        case(&["bench", "--seed", "-1"], NONE, &["--seed"]),
        case(&["bench", "--segments", "0"], NONE, &["--segments"]),
        case(
            &["bench", "--segments", "-2"],
            NONE,
            &["--segments", "negative"],
        ),
        case(&["bench", "--targets", "0"], NONE, &["--targets"]),
        case(
            &["bench", "--targets", "1000000000"],
            NONE,
            &["--targets", "1000000"],
        ),
        case(&["bench", "--length", "-1"], NONE, &["--length"]),
        case(&["bench", "--length", "1e12"], NONE, &["--length", "1e12"]),
        case(&["bench", "--tolerance", "-1"], NONE, &["--tolerance"]),
        case(&["bench", "--limits", "10:-10"], NONE, &["--limits"]),
        case(&["bench", "--limits", "1:2,3:4"], NONE, &["--limits"]),
        case(
            &["bench", "--limits", "-400:400"],
            NONE,
            &["--limits", "one turn"],
        ),
        case(&["bench", "--format", "xml"], NONE, &["--format", "xml"]),
        case(
            &["bench", "--solver", "magic"],
            NONE,
            &["--solver", "magic"],
        ),
        case(
            &["bench", "--max-iterations", "2000000"],
            NONE,
            &["--max-iterations"],
        ),
        case(
            &["bench", "--max-iterations", "-5"],
            NONE,
            &["--max-iterations", "negative"],
        ),
        case(
            &["bench", "--plot", "p.png"],
            &[("p.png", "mine")],
            &["p.png", "--force"],
        ),
    ];
    all.extend(super::bad_inputs_files::file_cases());
    all
}

#[test]
fn every_bad_input_exits_2_names_the_place_and_writes_nothing() {
    let cases = cases();
    assert!(cases.len() >= 100, "only {} cases", cases.len());
    let mut failures = Vec::new();
    for c in &cases {
        let dir = tempfile::tempdir().unwrap();
        for (name, text) in c.files {
            std::fs::write(dir.path().join(name), text).unwrap();
        }
        let before = listing(dir.path());
        let out = Command::new(BIN)
            .args(c.args)
            .current_dir(dir.path())
            .output()
            .expect("run ikchain");
        let err = String::from_utf8_lossy(&out.stderr);
        let mut why = Vec::new();
        if out.status.code() != Some(2) {
            why.push(format!("exit {:?}", out.status.code()));
        }
        if err.contains("panicked") {
            why.push("panic".into());
        }
        for n in c.needles {
            if !err.contains(n) {
                why.push(format!("no {n:?}"));
            }
        }
        if !out.stdout.is_empty() {
            why.push("stdout not empty".into());
        }
        if listing(dir.path()) != before {
            why.push(format!("wrote {:?}", listing(dir.path())));
        }
        if !why.is_empty() {
            failures.push(format!(
                "{:?} {:?}: {}\n    stderr: {}",
                c.args,
                c.files.iter().map(|f| f.1).collect::<Vec<_>>(),
                why.join(", "),
                err.trim()
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

#[test]
fn the_table_harness_fails_on_a_valid_input() {
    // The same checks on a valid script must not pass: it exits 0 and writes o.gif.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.toml"), P).unwrap();
    let out = Command::new(BIN)
        .args(["render", "s.toml", "-o", "o.gif"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert_eq!(listing(dir.path()), vec!["o.gif", "s.toml"]);
}
