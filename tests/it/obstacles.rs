//! Obstacles: circles and walls no bone enters, and self-collision, in every method. Random
//! chains and trees among random obstacles, every iteration's pose and the way between two
//! (sampled finely) checked free; limits kept; no NaN; the flags, files and errors.

use glam::DVec2;
use ikchain::{BoneSpec, Joint, Limits, Obstacle, Skeleton, SolveParams, Solver, SolverKind};

use crate::util::{Rng, assert_fails, ikchain};

/// Sub-steps per motion between two iterations that the test samples.
const SAMPLES: usize = 24;

/// The smallest gap of `body` at `angles` (canonical) less `clearance`.
pub(crate) fn margin(body: &Skeleton, angles: &[f64], clearance: f64) -> f64 {
    let mut b = body.clone();
    b.set_angles(angles).unwrap();
    let (start, tip) = b.bone_positions();
    let mut m = f64::INFINITY;
    for o in body.obstacles() {
        for c in 0..b.len() {
            m = m.min(o.gap(start[c], tip[c]).distance);
        }
    }
    if body.self_collision() {
        let p = body.parents();
        for i in 0..b.len() {
            for j in i + 1..b.len() {
                if p[j] == Some(i) || p[i] == p[j] {
                    continue;
                }
                m = m.min(ikchain::segment_gap(start[i], tip[i], start[j], tip[j]).distance);
            }
        }
    }
    m - clearance
}

/// A random body: a chain of 3 to 8 joints, or a two-branch tree, some joints limited.
fn body(rng: &mut Rng, tree: bool) -> Skeleton {
    let joint = |rng: &mut Rng| {
        let mut j = Joint::new(rng.within(30.0, 90.0), rng.within(-0.3, 0.3));
        if rng.next() < 0.3 {
            j.limits = Some(Limits::new(-1.5, 1.5).unwrap());
        }
        j
    };
    if !tree {
        let n = 3 + (rng.next() * 6.0) as usize;
        let joints = (0..n).map(|_| joint(rng)).collect();
        return Skeleton::from_joints(DVec2::ZERO, joints).unwrap();
    }
    let mut bones = vec![BoneSpec::new("trunk", None, rng.within(40.0, 90.0), 0.0)];
    for (side, sign) in [("a", 1.0), ("b", -1.0)] {
        let mut parent = "trunk".to_string();
        for k in 0..3 {
            let name = format!("{side}{k}");
            let angle = if k == 0 { sign * 0.6 } else { 0.0 };
            bones.push(BoneSpec::new(
                &name,
                Some(&parent),
                rng.within(30.0, 70.0),
                angle,
            ));
            parent = name;
        }
    }
    Skeleton::new(DVec2::ZERO, bones, None).unwrap()
}

/// `body` among 1 to 4 random circles and walls that leave its start pose free (with
/// `clearance`), self-collision on half the time.
fn among_obstacles(mut body: Skeleton, rng: &mut Rng, clearance: f64) -> Skeleton {
    let reach = body.reach();
    let want = 1 + (rng.next() * 4.0) as usize;
    let mut obstacles = Vec::new();
    for _ in 0..200 {
        if obstacles.len() == want {
            break;
        }
        let at = DVec2::new(rng.within(-reach, reach), rng.within(-reach, reach));
        let o = if rng.next() < 0.6 {
            Obstacle::circle(at.x, at.y, rng.within(10.0, 50.0)).unwrap()
        } else {
            let d = DVec2::new(rng.within(-80.0, 80.0), rng.within(-80.0, 80.0));
            Obstacle::segment(at.x, at.y, at.x + d.x, at.y + d.y).unwrap()
        };
        let mut trial = obstacles.clone();
        trial.push(o);
        body.set_obstacles(trial.clone());
        if body.check_free(clearance).is_ok() {
            obstacles = trial;
        }
    }
    body.set_obstacles(obstacles);
    body.set_self_collision(rng.next() < 0.5);
    if body.check_free(clearance).is_err() {
        body.set_self_collision(false);
    }
    body
}

#[test]
fn no_iteration_of_any_method_enters_an_obstacle_or_passes_through_one() {
    let n = crate::util::cases(24) as usize;
    let mut rng = Rng(0x0b57ac1e);
    let mut failures = Vec::new();
    let mut cut = 0usize;
    for case in 0..n {
        let clearance = if case % 3 == 0 { 5.0 } else { 0.0 };
        let b = among_obstacles(body(&mut rng, case % 2 == 1), &mut rng, clearance);
        let reach = b.reach();
        let targets: Vec<Option<DVec2>> = (0..b.effectors().len())
            .map(|_| {
                Some(DVec2::new(
                    rng.within(-reach, reach),
                    rng.within(-reach, reach),
                ))
            })
            .collect();
        for &kind in SolverKind::ALL {
            let params = SolveParams {
                clearance,
                max_iterations: 60,
                population: 24,
                ..SolveParams::default()
            };
            let mut body = b.clone();
            let mut solver = Solver::new(kind);
            solver.set_recording(true);
            let report = solver.solve_all(&mut body, &targets, &params).unwrap();
            let mut last = b.angles();
            for (k, it) in solver.iterations().iter().enumerate() {
                assert!(it.angles.iter().all(|a| a.is_finite()), "NaN");
                for (j, a) in b.joints().iter().zip(&it.angles) {
                    if let Some(l) = j.limits {
                        assert!(*a >= l.min - 1e-12 && *a <= l.max + 1e-12, "limit left");
                    }
                }
                // A limited joint turns within its limits; any other the short way round.
                let dq: Vec<f64> = (it.angles.iter().zip(&last).zip(b.joints()))
                    .map(|((a, l), j)| match j.limits {
                        Some(_) => a - l,
                        None => ikchain::wrap_angle(a - l),
                    })
                    .collect();
                let worst = (1..=SAMPLES)
                    .map(|s| {
                        let f = s as f64 / SAMPLES as f64;
                        let q: Vec<f64> = last.iter().zip(&dq).map(|(a, d)| a + f * d).collect();
                        margin(&b, &q, clearance)
                    })
                    .fold(f64::INFINITY, f64::min);
                if worst < -1e-9 {
                    failures.push(format!(
                        "case {case} {} iteration {k}: {worst:.3e} px in",
                        kind.name()
                    ));
                    break;
                }
                last.clone_from(&it.angles);
            }
            assert!(margin(&b, &body.angles(), clearance) >= -1e-9, "final pose");
            cut += usize::from(!report.converged);
        }
    }
    eprintln!("{} solves short of their targets", cut);
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn a_start_pose_that_is_not_free_is_an_error_naming_the_bone_and_the_obstacle() {
    let mut body = Skeleton::straight(DVec2::ZERO, 4, 50.0).unwrap();
    body.set_obstacles(vec![Obstacle::circle(120.0, 0.0, 10.0).unwrap()]);
    for &kind in SolverKind::ALL {
        let e = Solver::new(kind)
            .solve(
                &mut body.clone(),
                DVec2::new(0.0, 150.0),
                &SolveParams::default(),
            )
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("joint 2") && e.contains("obstacle 1 (circle at 120,0 radius 10)"),
            "{e}"
        );
    }
}

#[test]
fn a_wall_in_the_way_is_gone_around_not_through() {
    // A wall between the straight chain and a target above it: every method keeps to its
    // side, and the gradient gets round it.
    let mut body = Skeleton::straight(DVec2::ZERO, 6, 50.0).unwrap();
    body.set_obstacles(vec![
        Obstacle::segment(150.0, -40.0, 150.0, -200.0).unwrap(),
    ]);
    let target = DVec2::new(250.0, -120.0);
    for &kind in SolverKind::ALL {
        let mut b = body.clone();
        let mut solver = Solver::new(kind);
        let params = SolveParams {
            max_iterations: 2000,
            ..SolveParams::default()
        };
        for _ in 0..10 {
            solver.solve(&mut b, target, &params).unwrap();
        }
        assert!(b.check_free(0.0).is_ok(), "{}", kind.name());
        eprintln!(
            "{:>18}: {:.2} px",
            kind.name(),
            (b.effector() - target).length()
        );
    }
}

#[test]
fn bad_obstacles_and_clearances_exit_2_naming_the_input() {
    let root = crate::util::root();
    for (args, says) in [
        (vec!["--obstacle", "circle:10,0,-5"], "--obstacle"),
        (vec!["--obstacle", "segment:0,0,NaN,1"], "finite"),
        (vec!["--obstacle", "blob:1,2"], "unknown obstacle"),
        (vec!["--clearance", "-1"], "--clearance"),
        (
            vec!["--obstacle", "circle:150,0,20"],
            "obstacle 1 (circle at 150,0 radius 20)",
        ),
    ] {
        let mut a = vec!["solve", "--target", "100,100"];
        a.extend_from_slice(&args);
        let out = ikchain(&root, &a);
        assert_fails(&out, 2, &[says]);
    }
}

#[test]
fn the_obstacle_bench_counts_no_entered_iteration_and_writes_its_fields() {
    let out = ikchain(
        &crate::util::root(),
        &[
            "bench",
            "--random-obstacles",
            "3",
            "--targets",
            "40",
            "--seed",
            "7",
            "--format",
            "json",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: Vec<serde_json::Value> = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(rows.len(), SolverKind::ALL.len());
    for r in &rows {
        for field in [
            "solver",
            "success_rate",
            "mean_iterations",
            "median_micros",
            "entered",
        ] {
            assert!(r.get(field).is_some(), "{field} missing in {r}");
        }
        assert_eq!(r["entered"], 0, "{r}");
    }
    let best = rows
        .iter()
        .map(|r| r["success_rate"].as_f64().unwrap())
        .fold(0.0, f64::max);
    assert!(best >= 0.9, "best {best}");
    // The same seed, the same cases: the success rates again (times aside).
    let again = ikchain(
        &crate::util::root(),
        &[
            "bench",
            "--random-obstacles",
            "3",
            "--targets",
            "40",
            "--seed",
            "7",
            "--format",
            "json",
        ],
    );
    let rows2: Vec<serde_json::Value> = serde_json::from_slice(&again.stdout).unwrap();
    for (a, b) in rows.iter().zip(&rows2) {
        assert_eq!(a["success_rate"], b["success_rate"]);
        assert_eq!(a["mean_iterations"], b["mean_iterations"]);
    }
    for (args, says) in [
        (vec!["--random-obstacles", "0"], "--random-obstacles"),
        (
            vec!["--random-obstacles", "3", "--clearance", "-2"],
            "--clearance",
        ),
        (
            vec!["--obstacle", "circle:300,0,10"],
            "obstacle 1 (circle at 300,0 radius 10)",
        ),
    ] {
        let mut a = vec!["bench", "--targets", "5"];
        a.extend_from_slice(&args);
        assert_fails(&ikchain(&crate::util::root(), &a), 2, &[says]);
    }
}

/// A press of the left button at the first point, a drag through the others, and a release
/// at the last.
fn drag(app: &mut ikchain::app::App, path: &[(f64, f64)]) {
    use ikchain::app::Input;
    let at = |&(x, y): &(f64, f64), left| Input {
        mouse: Some(DVec2::new(x, y)),
        left,
        ..Input::default()
    };
    for p in path {
        app.update(&at(p, true));
    }
    app.update(&at(path.last().unwrap(), false));
}

#[test]
fn o_adds_a_circle_at_the_pointer_a_drag_moves_it_its_rim_resizes_it_delete_removes_it() {
    use crate::app::{app_in, key, mouse};
    use ikchain::app::Key;
    let d = tempfile::tempdir().unwrap();
    // A chain of 4 x 50 px from (320, 240) along +x; the pointer well above it.
    let mut app = app_in(d.path(), 4, 50.0);
    // The effector follows the pointer: the circle O drops there is pushed off it, to touch.
    app.update(&mouse(330.0, 100.0));
    app.update(&key(Key::Char('o')));
    assert_eq!(app.obstacles().len(), 1, "{:?}", app.message());
    let Obstacle::Circle { center, radius } = app.obstacles()[0] else {
        panic!("a circle");
    };
    assert_eq!(radius, 30.0);
    assert!(
        (center - DVec2::new(330.0, 100.0)).length() <= 31.0,
        "{center}"
    );
    assert!(app.scene().body().check_free(0.0).is_ok());
    // Out of the chain's reach, it lands on the pointer itself.
    app = app_in(d.path(), 4, 50.0);
    app.update(&mouse(600.0, 420.0));
    app.update(&mouse(150.0, 60.0));
    app.update(&key(Key::Char('o')));
    assert_eq!(
        app.obstacles(),
        &[Obstacle::circle(150.0, 60.0, 30.0).unwrap()][..]
    );
    assert_eq!(app.obstacles().len(), 1, "{:?}", app.message());
    let before = app.scene().body().angles();
    let held = |x: f64, y: f64| ikchain::app::Input {
        mouse: Some(DVec2::new(x, y)),
        left: true,
        ..ikchain::app::Input::default()
    };
    app.update(&held(150.0, 60.0));
    app.update(&held(130.0, 65.0));
    assert_eq!(
        app.scene().body().angles(),
        before,
        "the chain holds during the drag"
    );
    drag(&mut app, &[(130.0, 65.0), (120.0, 70.0)]);
    let Obstacle::Circle { center, radius } = app.obstacles()[0] else {
        panic!("a circle");
    };
    assert_eq!((center, radius), (DVec2::new(120.0, 70.0), 30.0));
    // Its rim: a resize.
    drag(&mut app, &[(150.0, 70.0), (160.0, 70.0), (165.0, 70.0)]);
    let Obstacle::Circle { radius, .. } = app.obstacles()[0] else {
        panic!("a circle");
    };
    assert!((radius - 45.0).abs() < 1e-9, "{radius}");
    // Dragged onto the chain: it stops at contact, and the message says which bone.
    drag(&mut app, &[(120.0, 70.0), (300.0, 200.0), (420.0, 240.0)]);
    assert!(app.scene().body().check_free(0.0).is_ok());
    let m = app.message().unwrap_or_default().to_string();
    assert!(m.contains("stops at joint"), "{m}");
    let Obstacle::Circle { center, .. } = app.obstacles()[0] else {
        panic!("a circle");
    };
    assert!(
        center != DVec2::new(120.0, 70.0),
        "it moved as far as it could"
    );
    // Delete over it removes it; over nothing it says so.
    app.update(&mouse(center.x, center.y));
    app.update(&key(Key::Delete));
    assert!(app.obstacles().is_empty(), "{:?}", app.message());
    app.update(&key(Key::Delete));
    assert!(app.message().unwrap_or_default().contains("no obstacle"));
}

#[test]
fn an_edit_that_would_put_a_bone_into_an_obstacle_is_undone_and_said() {
    use crate::app::{app_in, key, mouse};
    use ikchain::app::Key;
    let d = tempfile::tempdir().unwrap();
    let mut app = app_in(d.path(), 3, 50.0);
    // The chain ends at (470, 240); a circle just beyond its tip.
    app.update(&mouse(560.0, 240.0));
    app.update(&mouse(505.0, 240.0));
    app.update(&key(Key::Char('o')));
    assert_eq!(app.obstacles().len(), 1);
    let lengths = app.scene().body().lengths();
    // `]` makes every segment 10% longer: the tip would enter the circle.
    app.update(&key(Key::Char(']')));
    assert_eq!(app.scene().body().lengths(), lengths);
    assert!(
        app.message().unwrap_or_default().contains("not done"),
        "{:?}",
        app.message()
    );
}

#[test]
fn a_recording_keeps_every_frame_s_obstacles_and_replays_them() {
    use crate::app::{app_in, key, mouse};
    use ikchain::app::Key;
    let d = tempfile::tempdir().unwrap();
    let mut app = app_in(d.path(), 4, 50.0);
    app.update(&mouse(200.0, 100.0));
    app.update(&key(Key::Char('o')));
    app.update(&key(Key::Char('c')));
    for k in 0..5 {
        app.update(&mouse(450.0, 200.0 + 5.0 * k as f64));
    }
    // A second circle, mid-recording.
    app.update(&mouse(560.0, 420.0));
    app.update(&key(Key::Char('o')));
    for k in 0..5 {
        app.update(&mouse(450.0, 230.0 - 5.0 * k as f64));
    }
    app.update(&key(Key::Char('c')));
    let file = app.saved()[0].clone();
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(
        text.contains("[[obstacle]]") && text.contains("[[obstacles_at]]"),
        "{text}"
    );
    let script = ikchain::script::read_script(&file).unwrap();
    assert_eq!(script.body.obstacles().len(), 1);
    let last = script.frame_count() - 1;
    assert_eq!(script.obstacles_at(last).map(<[_]>::len), Some(2));
    assert_eq!(script.obstacles_at(0), None);
    // The replay ends in the pose the window ended in, bit for bit.
    let out = d.path().join("replay.png");
    let r = ikchain(
        d.path(),
        &[
            "render",
            file.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--trace",
            "t.csv",
        ],
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let trace = std::fs::read_to_string(d.path().join("t.csv")).unwrap();
    let row = trace.lines().last().unwrap().to_string();
    let angles: Vec<f64> = row.split(',').skip(8).map(|v| v.parse().unwrap()).collect();
    let window: Vec<f64> = (app.scene().body().angles().iter())
        .map(|a| ikchain::wrap_angle(*a).to_degrees())
        .collect();
    for (a, b) in angles.iter().zip(&window) {
        assert!((a - b).abs() < 1e-9, "{angles:?} vs {window:?}");
    }
}

#[test]
fn the_landscape_forbids_the_poses_that_collide_and_only_those() {
    let mut body = Skeleton::straight(DVec2::ZERO, 2, 100.0).unwrap();
    body.set_obstacles(vec![Obstacle::circle(150.0, 80.0, 30.0).unwrap()]);
    let start = body.angles();
    let l = ikchain::error_landscape_among(
        &body,
        &start,
        &[Some(DVec2::new(0.0, 150.0))],
        (0, 1),
        48,
        0.0,
    )
    .unwrap();
    assert_eq!(l.forbidden.len(), 48 * 48);
    let n = l.forbidden.iter().filter(|f| **f).count();
    assert!(n > 0 && n < 48 * 48 / 2, "{n} forbidden");
    for row in 0..48 {
        for col in 0..48 {
            let (a, b) = l.angles_at(col, row);
            let mut pose = body.clone();
            pose.set_angles(&[a, b]).unwrap();
            let i = row * 48 + col;
            assert_eq!(l.forbidden[i], pose.check_free(0.0).is_err(), "{a} {b}");
            assert!(!(l.forbidden[i] && l.allowed[i]));
        }
    }
    // Without obstacles, nothing is forbidden.
    let plain = Skeleton::straight(DVec2::ZERO, 2, 100.0).unwrap();
    let l = ikchain::error_landscape(&plain, &start, &[Some(DVec2::new(0.0, 150.0))], (0, 1), 48)
        .unwrap();
    assert!(l.forbidden.is_empty());
}

#[test]
fn chain_files_skeleton_files_and_scripts_take_obstacle_tables_and_name_a_bad_one() {
    let d = tempfile::tempdir().unwrap();
    let w = |name: &str, text: &str| {
        let p = d.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    // A chain file: the wall is in the way of the start pose, so the solve says so.
    let chain = w(
        "chain.toml",
        "[chain]\nsegments = 3\nlength = 50\n\n[solver]\nclearance = 2\n\n[[obstacle]]\nsegment = [120, -20, 120, 20]\n",
    );
    let out = ikchain(d.path(), &["solve", "--chain", &chain, "--target", "50,50"]);
    assert_fails(
        &out,
        2,
        &["joint 2", "obstacle 1 (segment 120,-20 to 120,20)"],
    );
    // Flags replace the file's obstacles: a free pose then solves.
    let out = ikchain(
        d.path(),
        &[
            "solve",
            "--chain",
            &chain,
            "--target",
            "50,50",
            "--obstacle",
            "circle:0,200,20",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // A skeleton file with a circle and self-collision.
    let sk = w(
        "tree.toml",
        "[skeleton]\nself_collision = true\n\n[[skeleton.bone]]\nname = \"a\"\nlength = 60\n\n[[skeleton.bone]]\nname = \"b\"\nparent = \"a\"\nlength = 60\nangle = 170\n\n[[skeleton.bone]]\nname = \"c\"\nparent = \"b\"\nlength = 60\nangle = 170\n\n[[obstacle]]\ncircle = [0, 100, 10]\n",
    );
    let out = ikchain(
        d.path(),
        &["solve", "--skeleton", &sk, "--target", "c=50,60"],
    );
    assert_fails(&out, 2, &["bone a", "bone c"]);
    // A bad table names its file, its line and its field.
    let bad = w(
        "bad.toml",
        "[canvas]\nwidth = 200\nheight = 200\n\n[[obstacle]]\ncircle = [10, 10, 5]\n\n[[obstacle]]\ncircle = [50, 50, -5]\n\n[path]\npoints = [[0, 10, 10], [1, 20, 20]]\n",
    );
    let out = ikchain(d.path(), &["render", &bad, "-o", "x.gif"]);
    assert_fails(
        &out,
        2,
        &["bad.toml:8", "obstacle[1]", "radius must be > 0"],
    );
    let unknown = w(
        "u.toml",
        "[chain]\nsegments = 2\n\n[[obstacle]]\nsquare = [1, 2]\n",
    );
    let out = ikchain(d.path(), &["solve", "--chain", &unknown, "--target", "1,1"]);
    assert_fails(&out, 2, &["u.toml:4", "unknown field `square`"]);
    assert!(!d.path().join("x.gif").exists());
}

#[test]
fn an_obstacle_s_flag_form_reads_back_as_the_same_obstacle() {
    for o in [
        Obstacle::circle(1.5, -2.25, 3.0).unwrap(),
        Obstacle::segment(0.1, 0.2, 300.0, -4e3).unwrap(),
    ] {
        assert_eq!(Obstacle::parse(&o.to_flag()).unwrap(), o);
    }
}
