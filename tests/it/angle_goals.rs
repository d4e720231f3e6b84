//! Angle goals: a target with a direction for the effector's bone, in every method. Reachable
//! pose goals (the tip and tip-bone direction of a pose within 0.5 rad per joint of the start)
//! on chains of 3 to 12 joints and two-effector skeletons, each re-solved 10 frames.

use glam::DVec2;
use ikchain::{BoneSpec, Joint, Skeleton, SolveParams, Solver, SolverKind};

/// Frames a pose goal may take, re-solved from the previous pose as in the window.
const FRAMES: usize = 10;

use crate::util::{Rng, json_lines};

/// One case: a body in its start pose, and per effector a target point and direction.
pub struct Case {
    pub body: Skeleton,
    pub targets: Vec<Option<DVec2>>,
    pub angles: Vec<Option<f64>>,
}

/// The effectors' tips and bone directions of `body` with every joint moved by up to 0.5 rad.
fn goals_of_nearby_pose(body: &Skeleton, rng: &mut Rng) -> (Vec<Option<DVec2>>, Vec<Option<f64>>) {
    let mut moved = body.clone();
    let a: Vec<f64> = body
        .angles()
        .iter()
        .map(|a| a + rng.within(-0.5, 0.5))
        .collect();
    moved.set_angles(&a).unwrap();
    let targets = moved.effector_positions().into_iter().map(Some).collect();
    let angles = moved
        .effectors()
        .iter()
        .map(|e| Some(moved.absolute_angle(e.bone)))
        .collect();
    (targets, angles)
}

/// `n` chains of 3 to 12 joints (lengths 30 to 120 px, start angles within 1 rad) and `n`
/// two-effector skeletons (a trunk of 1 to 4 bones, two arms of 2 to 5), with goals.
pub fn cases(n: usize, seed: u64) -> Vec<Case> {
    let mut rng = Rng(seed);
    let mut out = Vec::new();
    for _ in 0..n {
        let k = 3 + (rng.next() * 10.0) as usize;
        let joints = (0..k)
            .map(|_| Joint::new(rng.within(30.0, 120.0), rng.within(-1.0, 1.0)))
            .collect();
        let body = Skeleton::from_joints(DVec2::new(400.0, 300.0), joints).unwrap();
        let (targets, angles) = goals_of_nearby_pose(&body, &mut rng);
        out.push(Case {
            body,
            targets,
            angles,
        });
    }
    for _ in 0..n {
        let mut bones = Vec::new();
        let trunk = 1 + (rng.next() * 4.0) as usize;
        let mut parent: Option<String> = None;
        for i in 0..trunk {
            let name = format!("t{i}");
            let (l, a) = (rng.within(30.0, 100.0), rng.within(-0.6, 0.6));
            bones.push(BoneSpec::new(&name, parent.as_deref(), l, a));
            parent = Some(name);
        }
        for arm in ["l", "r"] {
            let mut p = parent.clone();
            let side = if arm == "l" { -0.8 } else { 0.8 };
            for i in 0..2 + (rng.next() * 4.0) as usize {
                let name = format!("{arm}{i}");
                let a = if i == 0 { side } else { rng.within(-0.6, 0.6) };
                bones.push(BoneSpec::new(
                    &name,
                    p.as_deref(),
                    rng.within(30.0, 100.0),
                    a,
                ));
                p = Some(name);
            }
        }
        let body = Skeleton::new(DVec2::new(400.0, 300.0), bones, None).unwrap();
        assert_eq!(body.effectors().len(), 2);
        let (targets, angles) = goals_of_nearby_pose(&body, &mut rng);
        out.push(Case {
            body,
            targets,
            angles,
        });
    }
    out
}

/// The share of `cases` that `kind` meets (every tip within 0.1 px and every direction within
/// 0.1 degrees, the defaults) within [`FRAMES`] solves.
pub fn share_met(kind: SolverKind, cases: &[Case]) -> f64 {
    let params = SolveParams::default();
    let mut met = 0;
    for c in cases {
        let mut body = c.body.clone();
        let mut s = Solver::new(kind);
        for _ in 0..FRAMES {
            let r = if std::env::var("NOANG").is_ok() {
                s.solve_all(&mut body, &c.targets, &params).unwrap()
            } else {
                s.solve_goals(&mut body, &c.targets, &c.angles, &params)
                    .unwrap()
            };
            if r.converged {
                met += 1;
                break;
            }
        }
    }
    met as f64 / cases.len() as f64
}

/// The least share of reachable pose goals each method must meet: 95%, the Jacobian
/// transpose and the genetic algorithm 90%.
fn least_share(kind: SolverKind) -> f64 {
    match kind {
        SolverKind::JacobianTranspose | SolverKind::Genetic => 0.90,
        _ => 0.95,
    }
}

#[test]
fn reachable_pose_goals_are_met_by_every_method() {
    let cases = cases(crate::util::cases(100) as usize, 29);
    let mut failed = Vec::new();
    for &kind in SolverKind::ALL {
        let share = share_met(kind, &cases);
        eprintln!("{:>18} {:.1}%", kind.name(), 100.0 * share);
        if share < least_share(kind) {
            failed.push(format!("{} {:.1}%", kind.name(), 100.0 * share));
        }
    }
    assert!(failed.is_empty(), "below the bar: {failed:?}");
}

// ---- the interfaces: flags, files, scripts, the window's keys, recordings, links

use crate::util::ikchain;
use ikchain::app::{App, Input, Key};

#[test]
fn a_chain_target_with_an_angle_is_met_and_reported_in_degrees() {
    let d = tempfile::tempdir().unwrap();
    for solver in ["gradient", "ccd", "fabrik", "dls", "sdls"] {
        let out = ikchain(
            d.path(),
            &["solve", "--target", "150,120,390", "--solver", solver],
        );
        let line = &json_lines(&out)[0];
        assert_eq!(
            line["target"],
            serde_json::json!([150.0, 120.0]),
            "{solver}"
        );
        // 390 degrees is 30, as every angle on the line is in (-180, 180].
        assert_eq!(line["target_angle_deg"], 30.0, "{solver}");
        let dir = line["effector_angle_deg"].as_f64().unwrap();
        let off = line["angle_error_deg"].as_f64().unwrap();
        assert!(
            (dir - 30.0).abs() <= 0.1 && off.abs() <= 0.1,
            "{solver}: {line}"
        );
        assert!((dir - 30.0 - off).abs() < 1e-9, "{solver}: {line}");
        assert_eq!(line["converged"], true, "{solver}: {line}");
    }
    // Without an angle the line is what it was.
    let out = ikchain(d.path(), &["solve", "--target", "150,120"]);
    let line = &json_lines(&out)[0];
    assert!(line.get("target_angle_deg").is_none(), "{line}");
    assert!(line.get("angle_error_deg").is_none(), "{line}");
}

#[test]
fn the_angle_tolerance_and_weight_are_honoured_from_flags_and_files() {
    let d = tempfile::tempdir().unwrap();
    // Out of reach with an angle: the weight decides how much of the angle the pose keeps.
    let off = |extra: &[&str]| {
        let mut args = vec![
            "solve",
            "--segments",
            "3",
            "--length",
            "50",
            "--target",
            "400,0,90",
        ];
        args.extend_from_slice(extra);
        let line = &json_lines(&ikchain(d.path(), &args))[0];
        line["angle_error_deg"].as_f64().unwrap().abs()
    };
    let (light, heavy) = (
        off(&["--angle-weight", "1"]),
        off(&["--angle-weight", "1000"]),
    );
    assert!(
        heavy < 0.5 * light,
        "weight 1000: {heavy} deg, weight 1: {light} deg"
    );
    std::fs::write(
        d.path().join("c.toml"),
        "[chain]\nsegments = 3\nlength = 50\n[solver]\nangle_weight = 1000\n",
    )
    .unwrap();
    assert_eq!(off(&["--chain", "c.toml"]), heavy);
    // A wide angle tolerance ends the solve as soon as the angle is within it.
    std::fs::write(
        d.path().join("t.toml"),
        "[chain]\nsegments = 4\nlength = 60\n[solver]\nangle_tolerance = 20\n",
    )
    .unwrap();
    let line = &json_lines(&ikchain(
        d.path(),
        &["solve", "--chain", "t.toml", "--target", "100,100,60"],
    ))[0];
    let e = line["angle_error_deg"].as_f64().unwrap().abs();
    assert!(e <= 20.0 && line["converged"] == true, "{line}");
    std::fs::write(d.path().join("z.toml"), "[solver]\nangle_tolerance = 0\n").unwrap();
    let out = ikchain(
        d.path(),
        &["solve", "--chain", "z.toml", "--target", "1,1,3"],
    );
    crate::util::assert_fails(&out, 2, &["z.toml:2", "angle_tolerance", "> 0"]);
}

#[test]
fn a_skeleton_target_with_an_angle_is_reported_by_name() {
    let d = tempfile::tempdir().unwrap();
    let y = crate::util::root().join("examples/skeletons/y.toml");
    let y = y.to_str().unwrap();
    let out = ikchain(
        d.path(),
        &[
            "solve",
            "--skeleton",
            y,
            "--solver",
            "dls",
            "--target",
            "left=380,330,-130",
            "--target",
            "right=470,360",
        ],
    );
    let line = &json_lines(&out)[0];
    assert_eq!(
        line["target_angles_deg"],
        serde_json::json!({"left": -130.0})
    );
    let dir = line["effector_angles_deg"]["left"].as_f64().unwrap();
    let off = line["angle_errors_deg"]["left"].as_f64().unwrap();
    assert!((dir + 130.0 - off).abs() < 1e-9, "{line}");
    assert!(line["angle_errors_deg"].get("right").is_none(), "{line}");
    // A name that is no effector, and an angle without its point, are errors.
    let out = ikchain(
        d.path(),
        &["solve", "--skeleton", y, "--target", "foot=1,2,3"],
    );
    crate::util::assert_fails(&out, 2, &["foot", "no effector"]);
}

#[test]
fn targets_files_carry_angles_an_empty_cell_none() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("t.csv"), "x,y,angle\n150,120,30\n160,120,\n").unwrap();
    std::fs::write(d.path().join("h.csv"), "200,150,30\n200,150\n").unwrap();
    let lines = json_lines(&ikchain(d.path(), &["solve", "--targets", "t.csv"]));
    assert_eq!(lines[0]["target_angle_deg"], 30.0);
    assert!(lines[1].get("target_angle_deg").is_none(), "{}", lines[1]);
    let lines = json_lines(&ikchain(d.path(), &["solve", "--targets", "h.csv"]));
    assert_eq!(lines[0]["target_angle_deg"], 30.0);
    assert!(lines[0]["angle_error_deg"].as_f64().unwrap().abs() <= 0.1);
    assert!(lines[1].get("target_angle_deg").is_none());
    let y = crate::util::root().join("examples/skeletons/y.toml");
    std::fs::write(
        d.path().join("s.csv"),
        "left.x,left.y,left.angle,right.x,right.y\n380,330,-130,470,360\n380,330,,470,360\n",
    )
    .unwrap();
    let lines = json_lines(&ikchain(
        d.path(),
        &[
            "solve",
            "--skeleton",
            y.to_str().unwrap(),
            "--targets",
            "s.csv",
        ],
    ));
    assert_eq!(lines[0]["target_angles_deg"]["left"], -130.0);
    assert!(lines[1].get("target_angles_deg").is_none(), "{}", lines[1]);
}

#[test]
fn bad_angle_columns_exit_2_naming_the_line() {
    let d = tempfile::tempdir().unwrap();
    let y = crate::util::root().join("examples/skeletons/y.toml");
    for (name, body, needles) in [
        (
            "angle.csv",
            "left.x,left.y,foot.angle\n1,2,3\n",
            &["angle.csv:1", "\"foot.angle\" names no effector"][..],
        ),
        (
            "alone.csv",
            "left.angle\n3\n",
            &["alone.csv:1", "left.angle needs left.x and left.y"][..],
        ),
        (
            "nan.csv",
            "left.x,left.y,left.angle\n1,2,nan\n",
            &["nan.csv:2", "left.angle", "finite"][..],
        ),
    ] {
        std::fs::write(d.path().join(name), body).unwrap();
        let args = [
            "solve",
            "--skeleton",
            y.to_str().unwrap(),
            "--targets",
            name,
        ];
        crate::util::assert_fails(&ikchain(d.path(), &args), 2, needles);
    }
}

#[test]
fn keyframe_angles_turn_the_shorter_way_and_samples_keep_theirs() {
    let d = tempfile::tempdir().unwrap();
    let file = d.path().join("s.toml");
    std::fs::write(
        &file,
        "[canvas]\nfps = 10\n[path]\npoints = [[0, 100, 100, 170], [1, 120, 100, -170], [2, 150, 100]]\n",
    )
    .unwrap();
    let s = ikchain::script::read_script(&file).unwrap();
    let at = |k| s.angles_at(k, 10.0)[0];
    assert_eq!(at(0), Some(170.0));
    // Half way from 170 to -170 the shorter way is 180, not 0.
    let mid = at(5).unwrap();
    assert!((ikchain::wrap_degrees(mid) - 180.0).abs() < 1e-9, "{mid}");
    assert_eq!(at(10), Some(-170.0), "on a key, its own angle");
    assert_eq!(at(15), None, "toward a key without an angle: none");
    std::fs::write(
        &file,
        "[path]\nsamples = [[1, 2, 30], [3, 4], [5, 6, -45]]\n",
    )
    .unwrap();
    let s = ikchain::script::read_script(&file).unwrap();
    let got: Vec<_> = (0..3).map(|k| s.angles_at(k, 30.0)[0]).collect();
    assert_eq!(got, [Some(30.0), None, Some(-45.0)]);
}

fn chain_app(dir: &std::path::Path) -> App {
    crate::app::app_in(dir, 4, 60.0)
}

fn at(x: f64, y: f64, keys: Vec<Key>, wheel: f64) -> Input {
    Input {
        mouse: Some(DVec2::new(x, y)),
        keys,
        wheel,
        ..Input::default()
    }
}

#[test]
fn a_sets_the_angle_goal_q_w_and_the_wheel_turn_it_and_the_bone_follows() {
    let d = tempfile::tempdir().unwrap();
    let mut app = chain_app(d.path());
    for _ in 0..3 {
        app.update(&at(420.0, 160.0, vec![], 0.0));
    }
    assert_eq!(app.active_angle(), None);
    // Q without a goal turns nothing.
    app.update(&at(420.0, 160.0, vec![Key::Char('q')], 0.0));
    assert_eq!(app.active_angle(), None);
    app.update(&at(420.0, 160.0, vec![Key::Char('a')], 0.0));
    let start = app.active_angle().expect("A sets a goal");
    app.update(&at(420.0, 160.0, vec![Key::Char('w'), Key::Char('w')], 0.0));
    app.update(&at(420.0, 160.0, vec![Key::Char('q')], 0.0));
    assert_eq!(app.active_angle(), Some(start + 5.0));
    // The wheel away from the user turns it counter-clockwise on screen.
    app.update(&at(420.0, 160.0, vec![], 1.0));
    assert_eq!(app.active_angle(), Some(start));
    for _ in 0..5 {
        app.update(&at(420.0, 160.0, vec![Key::Char('w')], 0.0));
    }
    let goal = app.active_angle().unwrap();
    for _ in 0..10 {
        app.update(&at(420.0, 160.0, vec![], 0.0));
    }
    let body = app.scene().body();
    let dir = body.absolute_angle(body.len() - 1).to_degrees();
    assert!(
        (ikchain::wrap_degrees(dir - goal)).abs() <= 0.1,
        "{dir} vs {goal}"
    );
    assert_eq!(app.scene().angles(), &[Some(goal)]);
    app.update(&at(420.0, 160.0, vec![Key::Char('a')], 0.0));
    assert_eq!(app.active_angle(), None);
    app.update(&at(420.0, 160.0, vec![], 0.0));
    assert!(app.scene().angles().is_empty());
}

#[test]
fn a_recording_keeps_the_angle_goals_and_replays_frame_for_frame() {
    let d = tempfile::tempdir().unwrap();
    let mut app = chain_app(d.path());
    app.update(&at(400.0, 150.0, vec![Key::Char('a')], 0.0));
    let (w, h) = (640, 480);
    let mut live = Vec::new();
    let mut buf = vec![0u8; (w * h * 4) as usize];
    for k in 0..20 {
        let keys = match k {
            0 => vec![Key::Char('c')],
            5..=9 => vec![Key::Char('w')],
            15 => vec![Key::Char('a')],
            _ => vec![],
        };
        app.update(&at(
            400.0 - 3.0 * k as f64,
            150.0 + 2.0 * k as f64,
            keys,
            0.0,
        ));
        let mut pm = tiny_skia::PixmapMut::from_bytes(&mut buf, w, h).unwrap();
        app.draw_scene(&mut pm);
        live.push(buf.clone());
    }
    let saved = app.shutdown().expect("a recording").unwrap();
    let script = ikchain::script::read_script(&saved).unwrap();
    assert!(script.angles_at(3, 60.0)[0].is_some());
    assert_eq!(script.angles_at(16, 60.0), [None]);
    crate::util::assert_replays_live(&saved, d.path(), &live, "recording with angle goals");
}

#[test]
fn a_link_keeps_the_angle_goals() {
    let d = tempfile::tempdir().unwrap();
    let mut app = chain_app(d.path());
    app.update(&at(400.0, 150.0, vec![Key::Char('a')], 0.0));
    app.update(&at(400.0, 150.0, vec![Key::Char('w')], 0.0));
    let goal = app.active_angle().unwrap();
    let link = app.link();
    let mut other = chain_app(d.path());
    other
        .open_link(&ikchain::app::Link::parse(&link).unwrap())
        .unwrap();
    assert_eq!(other.active_angle(), Some(goal));
    assert_eq!(other.scene().angles(), app.scene().angles());
    assert_eq!(other.link(), link);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(crate::util::cases(60)))]

    /// Any chain (limits, stiffness), any target with any angle, every method: no NaN, hard
    /// limits hold, and the reported angle error is the wrapped difference of the pose's.
    #[test]
    fn angle_goals_keep_poses_finite_and_within_limits(
        c in crate::util::chain(),
        t in (-600.0f64..600.0, -600.0f64..600.0),
        a in -720.0f64..720.0,
        k in 0usize..8,
    ) {
        let kind = SolverKind::ALL[k];
        let mut body = c.clone();
        let mut s = Solver::new(kind);
        let goal = a.to_radians();
        let r = s
            .solve_goals(&mut body, &[Some(DVec2::new(t.0, t.1))], &[Some(goal)], &SolveParams::default())
            .unwrap();
        proptest::prop_assert!(body.angles().iter().all(|a| a.is_finite()), "{}", kind.name());
        proptest::prop_assert!(
            body.joints().iter().all(|j| j.limits.is_none_or(|l| l.contains(j.angle))),
            "{}", kind.name()
        );
        let off = r.angle_errors[0].unwrap();
        let dir = body.absolute_angle(body.len() - 1);
        proptest::prop_assert!(off.abs() <= std::f64::consts::PI);
        proptest::prop_assert!(
            ikchain::wrap_angle(dir - goal - off).abs() < 1e-9,
            "{}: {off} vs {}", kind.name(), dir - goal
        );
    }
}
