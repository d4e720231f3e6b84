//! The world's edge cases, each a regression test named for what broke: a pose that touches
//! an obstacle moves again, a stretch and its release keep out of obstacles, angles of any
//! size are reduced once, exactly, and messages name the input that is wrong.

use crate::util::{assert_fails, ikchain, json_lines};

/// Every method's name, as `--solver` takes it.
fn methods() -> Vec<&'static str> {
    ikchain::SolverKind::ALL.iter().map(|k| k.name()).collect()
}

/// The JSON lines of `ikchain solve ARGS` (which must succeed).
fn solve(dir: &std::path::Path, args: &[&str]) -> Vec<serde_json::Value> {
    let mut all = vec!["solve"];
    all.extend_from_slice(args);
    let out = ikchain(dir, &all);
    assert!(
        out.status.success(),
        "{all:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    json_lines(&out)
}

/// The `--trace` CSV of `ikchain render` of the script `script` (which must succeed).
fn render_trace(dir: &std::path::Path, script: &str) -> String {
    std::fs::write(dir.join("s.toml"), script).unwrap();
    let args = [
        "render", "s.toml", "-o", "s.gif", "--trace", "t.csv", "--force",
    ];
    let out = ikchain(dir, &args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::read_to_string(dir.join("t.csv")).unwrap()
}

fn error(line: &serde_json::Value) -> f64 {
    line["error"].as_f64().unwrap()
}

#[test]
fn a_start_pose_touching_an_obstacle_moves_in_every_method() {
    // The straight chain (0 to 500 px along x) touches each of these at clearance 0: a disc
    // tangent to bone 3, a wall of zero length at the base, a wall through the base. The
    // target, 192 px away on the free side, starts 370 px off.
    let d = tempfile::tempdir().unwrap();
    for obstacle in [
        "circle:250,30,30",
        "segment:0,0,0,0",
        "segment:-1e12,-1e12,1e12,1e12",
    ] {
        for m in methods() {
            let args = [
                "--solver",
                m,
                "--obstacle",
                obstacle,
                "--target",
                "150,-120",
            ];
            let e = error(&solve(d.path(), &args)[0]);
            assert!(
                e < 300.0,
                "{m} with {obstacle}: {e} px (the start is 370 px off)"
            );
        }
    }
    // Where nothing else is in the way, the methods that reach it untouched reach it touching.
    for m in methods() {
        let args = ["--solver", m, "--obstacle", "segment:0,0,0,0"];
        let e = error(&solve(d.path(), &[&args[..], &["--target", "150,-120"]].concat())[0]);
        assert!(e < 0.1, "{m}: {e} px with a point wall at the base");
    }
    // Beside the disc all but the pseudo-inverse and SDLS (24 px, in front of the disc), and
    // beside a wall through the base all but DLS (see docs/obstacles.md, far ends).
    let reach = |obstacle: &str, but: &[&str]| {
        for m in methods().into_iter().filter(|m| !but.contains(m)) {
            let args = [
                "--solver",
                m,
                "--obstacle",
                obstacle,
                "--target",
                "150,-120",
            ];
            let e = error(&solve(d.path(), &args)[0]);
            assert!(e < 0.1, "{m}: {e} px beside {obstacle} it touches");
        }
    };
    reach("circle:250,30,30", &["pseudo-inverse", "sdls"]);
    reach("segment:-1e12,-1e12,1e12,1e12", &["dls"]);
}

#[test]
fn a_chain_left_on_a_rim_follows_the_next_targets_away_from_it() {
    // Row 1 (the disc's centre) leaves the chain on its rim; rows 2 and 3 are free and
    // within reach.
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("t.csv"), "x,y\n300,150\n300,-200\n100,-300\n").unwrap();
    for m in methods() {
        let args = [
            "--solver",
            m,
            "--obstacle",
            "circle:300,150,40",
            "--targets",
            "t.csv",
        ];
        let lines = solve(d.path(), &args);
        assert_eq!(lines.len(), 3, "{m}");
        for (k, l) in lines.iter().enumerate().skip(1) {
            assert!(error(l) < 0.1, "{m} row {}: {} px", k + 1, error(l));
        }
    }
}

#[test]
fn a_scripted_target_leaving_a_disc_is_followed_frame_by_frame() {
    // A 5 x 60 chain, the target at the disc's centre, then moving away in 30 frames: the
    // effector stood still in all 30 (every method, every direction), 70 to 340 px off at
    // the end. FABRIK and the genetic algorithm now follow it out to within a pixel in each
    // direction (the others in some: where the chain wrapped over the disc, no free move
    // brings it nearer, and a descent stays).
    let d = tempfile::tempdir().unwrap();
    for to in ["250, 200", "450, 250", "420, 420"] {
        for m in ["fabrik", "genetic"] {
            let script = format!(
                "[canvas]\nwidth = 640\nheight = 480\nfps = 30\n[chain]\nsegments = 5\n\
                 length = 60\nbase = [320, 240]\n[[obstacle]]\ncircle = [350, 330, 40]\n\
                 [solver]\nsolver = \"{m}\"\n[path]\npoints = [[0, 350, 330], [1, {to}]]\n"
            );
            let trace = render_trace(d.path(), &script);
            let rows: Vec<Vec<String>> = (trace.lines().skip(1))
                .map(|l| l.split(',').map(str::to_string).collect())
                .collect();
            assert_eq!(rows.len(), 31);
            let still = rows.windows(2).filter(|w| w[0][3..5] == w[1][3..5]).count();
            let last: f64 = rows[30][5].parse().unwrap();
            assert!(
                still <= 20,
                "{m} to {to}: the effector stood still in {still} of 30 frames"
            );
            assert!(last < 1.0, "{m} to {to}: {last} px off at the end");
        }
    }
}

#[test]
fn bad_values_still_exit_2() {
    let d = tempfile::tempdir().unwrap();
    let o = ikchain(
        d.path(),
        &["solve", "--obstacle", "circle:10,0,20", "--target", "1,1"],
    );
    assert_fails(&o, 2, &["not free", "joint 0", "obstacle 1"]);
}

#[test]
fn a_stretch_and_its_release_keep_out_of_obstacles() {
    // The straight start (0 to 300 px) is free; stretching toward 1000,0 would push the tip
    // 20 px into the disc. The stretch stops at its rim.
    let d = tempfile::tempdir().unwrap();
    for m in ["dls", "fabrik"] {
        let args = [
            "--solver",
            m,
            "--segments",
            "3",
            "--obstacle",
            "circle:450,0,20",
            "--stretch",
            "2",
            "--target",
            "1000,0",
        ];
        let line = &solve(d.path(), &args)[0];
        let tip = line["effector"][0].as_f64().unwrap();
        assert!(
            (429.0..=430.0 + 1e-6).contains(&tip),
            "{m}: the tip at {tip}"
        );
        assert!(line["stretch"].as_f64().unwrap() > 1.4, "{m}: {line}");
    }
    // A path out of reach and back, stretching and releasing by turns, among a disc, a wall
    // and (with self-collision) the chain's own bones: every row is solved from a free pose
    // (a pose that is not free would end the file with exit 2).
    std::fs::write(
        d.path().join("t.csv"),
        "x,y\n1000,0\n200,250\n1000,100\n150,-60\n600,350\n",
    )
    .unwrap();
    for m in methods() {
        for world in [
            &["--obstacle", "circle:450,0,20"][..],
            &["--obstacle", "circle:250,120,30"],
            &["--obstacle", "segment:100,60,400,60"],
            &["--self-collision", "--segments", "6", "--length", "50"],
        ] {
            let mut args = vec!["--solver", m, "--stretch", "2", "--targets", "t.csv"];
            if !world.contains(&"--segments") {
                args.extend(["--segments", "3"]);
            }
            args.extend_from_slice(world);
            assert_eq!(solve(d.path(), &args).len(), 5, "{m} {world:?}");
        }
    }
}

/// The JSON line of a solve with everything but the time.
fn timeless(mut v: serde_json::Value) -> serde_json::Value {
    v.as_object_mut().unwrap().remove("micros");
    v
}

#[test]
fn an_angle_goal_of_any_size_is_its_remainder_by_360() {
    let d = tempfile::tempdir().unwrap();
    // 1e300 and 1.797e308 are multiples of 360 plus 0 and 40 exactly (the remainder of an
    // f64 by 360 is exact); 1e15 and 1e17 plus 280.
    for (huge, same) in [
        ("1e300", "0"),
        ("1.797e308", "40"),
        ("1e17", "-80"),
        ("1e15", "280"),
    ] {
        for m in ["gradient", "fabrik", "dls", "sdls"] {
            let at = |a: &str| {
                let t = format!("150,120,{a}");
                timeless(solve(d.path(), &["--solver", m, "--target", &t]).remove(0))
            };
            let (big, small) = (at(huge), at(same));
            assert_eq!(big, small, "{m}: {huge} against {same}");
            assert_eq!(big["converged"], true, "{m} {huge}: {big}");
            let (goal, got, err) = (
                big["target_angle_deg"].as_f64().unwrap(),
                big["effector_angle_deg"].as_f64().unwrap(),
                big["angle_error_deg"].as_f64().unwrap(),
            );
            let diff = (got - goal + 180.0).rem_euclid(360.0) - 180.0;
            assert!((diff - err).abs() < 1e-9, "{m} {huge}: {goal} {got} {err}");
        }
    }
    // A CSV row, and a skeleton's named target.
    std::fs::write(d.path().join("big.csv"), "x,y,angle\n150,120,1e300\n").unwrap();
    std::fs::write(d.path().join("zero.csv"), "x,y,angle\n150,120,0\n").unwrap();
    let rows = |f: &str| timeless(solve(d.path(), &["--solver", "dls", "--targets", f]).remove(0));
    assert_eq!(rows("big.csv"), rows("zero.csv"));
    let sk = crate::util::root().join("examples/skeletons/y.toml");
    let sk = sk.to_str().unwrap();
    let named = |a: &str| {
        let t = format!("left=-80,-150,{a}");
        let out = ikchain(d.path(), &["solve", "--skeleton", sk, "--target", &t]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        timeless(json_lines(&out).remove(0))
    };
    assert_eq!(named("1e300"), named("0"));
}

#[test]
fn keyframe_angles_of_any_size_are_reduced_before_they_are_interpolated() {
    let d = tempfile::tempdir().unwrap();
    let trace = |a: &str| {
        let script = format!(
            "[canvas]\nwidth = 320\nheight = 240\nfps = 10\n[chain]\nsegments = 4\n\
             length = 40\nbase = [160, 120]\n[path]\npoints = [[0, 80, 40, {a}], [1, 120, 60, {a}]]\n"
        );
        render_trace(d.path(), &script)
    };
    let (big, zero) = (trace("1e300"), trace("0"));
    assert_eq!(big.lines().count(), 12);
    assert_eq!(big, zero);
}

#[test]
fn a_long_chain_with_self_collision_never_crosses_itself() {
    // Past 48 bones self-collision's pairs come from the broad phase (model/sweep.rs) and the
    // fence's relative speeds: chains of 48 to 90 curled bones, random targets, every method,
    // every recorded iteration's pose and the way to it (sampled) checked by the test's own
    // distances over every pair.
    use ikchain::{DVec2, Joint, Skeleton, SolveParams, Solver, SolverKind};
    let mut rng = crate::util::Rng(0x5e1f);
    let cases = crate::util::cases(4) as usize;
    let mut failures = Vec::new();
    for case in 0..cases {
        let n = 48 + (rng.next() * 43.0) as usize;
        let length = rng.within(4.0, 12.0);
        let curl = rng.within(2.0, 6.0) / n as f64;
        let joints = (0..n).map(|_| Joint::new(length, curl)).collect();
        let mut body = Skeleton::from_joints(DVec2::ZERO, joints).unwrap();
        body.set_self_collision(true);
        let clearance = if case % 2 == 0 { 0.0 } else { 0.5 };
        if body.check_free(clearance).is_err() {
            continue;
        }
        let reach = body.reach();
        let target = DVec2::new(rng.within(-reach, reach), rng.within(-reach, reach)) * 0.7;
        for &kind in SolverKind::ALL {
            let params = SolveParams {
                clearance,
                max_iterations: 30,
                population: 16,
                ..SolveParams::default()
            };
            let mut b = body.clone();
            let mut solver = Solver::new(kind);
            solver.set_recording(true);
            solver.solve(&mut b, target, &params).unwrap();
            let mut last = body.angles();
            for (k, it) in solver.iterations().iter().enumerate() {
                let dq: Vec<f64> = (it.angles.iter().zip(&last))
                    .map(|(a, l)| ikchain::wrap_angle(a - l))
                    .collect();
                let worst = (1..=8)
                    .map(|s| {
                        let f = s as f64 / 8.0;
                        let q: Vec<f64> = last.iter().zip(&dq).map(|(a, d)| a + f * d).collect();
                        crate::obstacles::margin(&body, &q, clearance)
                    })
                    .fold(f64::INFINITY, f64::min);
                if worst < -1e-9 {
                    failures.push(format!(
                        "case {case} ({n} bones) {} iteration {k}: {worst:.3e} px",
                        kind.name()
                    ));
                    break;
                }
                last.clone_from(&it.angles);
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn a_reach_too_long_by_its_slides_names_the_slides() {
    let d = tempfile::tempdir().unwrap();
    for extra in [&[][..], &["--length", "100"]] {
        let mut args = vec!["solve", "--slides", "1:1e12", "--target", "200,100"];
        args.extend_from_slice(extra);
        let o = ikchain(d.path(), &args);
        assert_fails(
            &o,
            2,
            &["--slides:", "sliding segments at their longest", "5e12"],
        );
        assert!(!crate::util::stderr(&o).contains("--length"), "{extra:?}");
    }
    // In a file, at the slides' own line.
    std::fs::write(
        d.path().join("c.toml"),
        "[chain]\nsegments = 5\nlength = 90\nslides = [[1, 1e12]]\n",
    )
    .unwrap();
    let o = ikchain(
        d.path(),
        &["solve", "--chain", "c.toml", "--target", "200,100"],
    );
    assert_fails(&o, 2, &["c.toml:4:", "chain.slides"]);
    // A reach too long by its lengths still names them.
    let o = ikchain(
        d.path(),
        &["solve", "--length", "3e11", "--target", "200,100"],
    );
    assert_fails(&o, 2, &["--length:", "the reach (the sum of the lengths)"]);
}

#[test]
fn an_angle_weight_past_its_bound_exits_2_and_help_says_the_bound() {
    let d = tempfile::tempdir().unwrap();
    let o = ikchain(
        d.path(),
        &["solve", "--angle-weight", "1e300", "--target", "150,120,45"],
    );
    assert_fails(&o, 2, &["--angle-weight", "at most 1000000"]);
    let e = error(
        &solve(
            d.path(),
            &["--angle-weight", "1e6", "--target", "150,120,45"],
        )[0],
    );
    assert!(e < 0.1, "{e}");
    let help = ikchain(d.path(), &["solve", "--help"]);
    assert!(crate::util::text(&help.stdout).contains("at most 1e6"));
}

#[test]
fn a_softness_past_the_reach_acts_as_the_reach() {
    // The default 5 x 100: a reach of 500. A target 141 px away was eased through the base
    // to 641 px away.
    let d = tempfile::tempdir().unwrap();
    let at =
        |s: &str| timeless(solve(d.path(), &["--softness", s, "--target", "100,100"]).remove(0));
    let (huge, reach) = (at("1e6"), at("500"));
    assert_eq!(huge, reach);
    let e = error(&huge);
    assert!(e < 20.0, "eased {e} px from a target 141 px away");
}

#[test]
fn rest_angles_in_degrees_of_any_size_are_reduced_in_flags_chain_files_and_skeletons() {
    let d = tempfile::tempdir().unwrap();
    let line = |args: &[&str]| {
        let mut all = vec!["--rest-weight", "1", "--target", "200,100"];
        all.extend_from_slice(args);
        timeless(solve(d.path(), &all).remove(0))
    };
    assert_eq!(
        line(&["--rest", "1e300,0,0,0,0"]),
        line(&["--rest", "0,0,0,0,0"])
    );
    let bone = |rest: &str| {
        let f = format!(
            "[skeleton]\nbase = [0, 0]\n[[skeleton.bone]]\nname = \"a\"\nlength = 100\n\
             [[skeleton.bone]]\nname = \"b\"\nparent = \"a\"\nlength = 100\nrest = {rest}\n"
        );
        std::fs::write(d.path().join("s.toml"), f).unwrap();
        let o = ikchain(
            d.path(),
            &[
                "solve",
                "--skeleton",
                "s.toml",
                "--rest-weight",
                "1",
                "--target",
                "b=120,80",
            ],
        );
        assert!(o.status.success(), "{}", crate::util::stderr(&o));
        timeless(json_lines(&o).remove(0))
    };
    assert_eq!(bone("1e300"), bone("0"));
    // Radians keep their bound: a rest_rad past 1e9 degrees' worth exits 2.
    std::fs::write(
        d.path().join("r.toml"),
        "[chain]\nsegments = 2\nrest_rad = [1e300, 0]\n",
    )
    .unwrap();
    let o = ikchain(
        d.path(),
        &["solve", "--chain", "r.toml", "--target", "100,50"],
    );
    assert_fails(&o, 2, &["r.toml:3:", "rest"]);
}

#[test]
fn the_obstacle_bench_says_what_it_drew_and_refuses_to_measure_nothing() {
    let d = tempfile::tempdir().unwrap();
    // 1000 circles leave the walk toward a target no room to move: it measured 100% in 0
    // iterations. Now it draws again, and with too few targets exits 2.
    let args = [
        "bench",
        "--random-obstacles",
        "1000",
        "--targets",
        "5",
        "--solver",
        "fabrik",
    ];
    let o = ikchain(d.path(), &args);
    assert_fails(
        &o,
        2,
        &["--random-obstacles 1000", "too few to measure", "draws"],
    );
    // 3 circles: every draw's walk moves; the table says so by saying nothing more.
    let args = [
        "bench",
        "--random-obstacles",
        "3",
        "--targets",
        "20",
        "--solver",
        "fabrik",
    ];
    let o = ikchain(d.path(), &args);
    assert!(o.status.success(), "{}", crate::util::stderr(&o));
    let table = crate::util::text(&o.stdout);
    assert!(table.contains(", 20 targets,"), "{table}");
}
