//! Sliding bones: a bone's length a variable within its slide range, in every method. Reachable
//! sets from random poses with random lengths in range (chains of 2 to 8 joints, some of them
//! sliding, and two-effector skeletons), each re-solved 10 frames; the ranges never left; the
//! flags, files, outputs, window keys, recordings and links.

use glam::DVec2;
use ikchain::{BoneSpec, Joint, Skeleton, Slide, SolveParams, Solver, SolverKind};

use crate::util::{Rng, assert_fails, ikchain, json_lines};

/// Frames a target may take, re-solved from the previous pose as in the window.
const FRAMES: usize = 10;

/// A joint of a random length, angle within 1 rad, sliding (a range about its length) with
/// probability `p`.
fn joint(rng: &mut Rng, p: f64) -> Joint {
    let mut j = Joint::new(rng.within(30.0, 120.0), rng.within(-1.0, 1.0));
    if rng.next() < p {
        let (min, max) = (rng.within(10.0, 60.0), rng.within(60.0, 200.0));
        j.slide = Some(Slide { min, max });
        j.length = rng.within(min, max);
    }
    j
}

/// `body` with every sliding bone at a random length in its range and every joint at a
/// random angle within 1.5 rad of its own.
fn shaken(body: &Skeleton, rng: &mut Rng) -> Skeleton {
    let mut b = body.clone();
    let lengths: Vec<f64> = (b.joints().iter())
        .map(|j| j.slide.map_or(j.length, |s| rng.within(s.min, s.max)))
        .collect();
    assert!(b.set_slid_lengths(&lengths));
    let a: Vec<f64> = (b.angles().iter())
        .map(|a| a + rng.within(-1.5, 1.5))
        .collect();
    b.set_angles(&a).unwrap();
    b
}

/// `body` nearly straight (every joint within 0.2 rad of 0) with every sliding bone in the top
/// fifth of its range: tips that only a slide out reaches.
fn far_out(body: &Skeleton, rng: &mut Rng) -> Skeleton {
    let mut b = body.clone();
    let lengths: Vec<f64> = (b.joints().iter())
        .map(|j| {
            j.slide
                .map_or(j.length, |s| s.max - 0.2 * rng.next() * (s.max - s.min))
        })
        .collect();
    assert!(b.set_slid_lengths(&lengths));
    let a: Vec<f64> = (0..b.len()).map(|_| rng.within(-0.2, 0.2)).collect();
    b.set_angles(&a).unwrap();
    b
}

/// `n` chains and `n` two-effector skeletons with sliding bones, each in a random start pose
/// and with targets at the tips of another pose (random lengths in range): a random one, or
/// every other case one nearly straight with the slides far out.
fn cases(n: usize, seed: u64) -> Vec<(Skeleton, Vec<Option<DVec2>>)> {
    let mut rng = Rng(seed);
    let mut out = Vec::new();
    for _ in 0..n {
        let k = 2 + (rng.next() * 7.0) as usize;
        let mut joints: Vec<Joint> = (0..k).map(|_| joint(&mut rng, 0.4)).collect();
        if joints.iter().all(|j| j.slide.is_none()) {
            let last = joints.len() - 1;
            joints[last].slide = Some(Slide {
                min: 0.5 * joints[last].length,
                max: 1.5 * joints[last].length,
            });
        }
        let body = Skeleton::from_joints(DVec2::new(400.0, 300.0), joints).unwrap();
        let goal = if out.len() % 2 == 0 {
            shaken(&body, &mut rng)
        } else {
            far_out(&body, &mut rng)
        };
        let targets = goal.effector_positions();
        out.push((
            shaken(&body, &mut rng),
            targets.into_iter().map(Some).collect(),
        ));
    }
    for _ in 0..n {
        let mut bones = Vec::new();
        let spec = |name: &str, parent: Option<&str>, j: Joint| BoneSpec {
            joint: j,
            ..BoneSpec::new(name, parent, j.length, j.angle)
        };
        bones.push(spec("t0", None, joint(&mut rng, 0.5)));
        for arm in ["l", "r"] {
            let mut p = "t0".to_string();
            for i in 0..2 + (rng.next() * 3.0) as usize {
                let name = format!("{arm}{i}");
                bones.push(spec(&name, Some(&p), joint(&mut rng, 0.3)));
                p = name;
            }
        }
        let body = Skeleton::new(DVec2::new(400.0, 300.0), bones, None).unwrap();
        let goal = if out.len() % 2 == 0 {
            shaken(&body, &mut rng)
        } else {
            far_out(&body, &mut rng)
        };
        let targets = goal.effector_positions();
        out.push((
            shaken(&body, &mut rng),
            targets.into_iter().map(Some).collect(),
        ));
    }
    out
}

/// The share of `cases` that `kind` reaches (every tip within 0.1 px) within [`FRAMES`]
/// solves; every length within its range after every solve.
fn share_met(kind: SolverKind, cases: &[(Skeleton, Vec<Option<DVec2>>)]) -> f64 {
    let params = SolveParams::default();
    let mut met = 0;
    for (body, targets) in cases {
        let mut body = body.clone();
        let mut s = Solver::new(kind);
        for _ in 0..FRAMES {
            let r = s.solve_all(&mut body, targets, &params).unwrap();
            for j in body.joints() {
                if let Some(sl) = j.slide {
                    assert!(
                        sl.contains(j.length),
                        "{kind:?}: {} outside {sl:?}",
                        j.length
                    );
                }
            }
            if r.converged {
                met += 1;
                break;
            }
        }
    }
    met as f64 / cases.len() as f64
}

#[test]
fn reachable_sets_with_sliding_bones_are_met_by_every_method() {
    let cases = cases(crate::util::cases(100) as usize, 31);
    let mut failed = Vec::new();
    for &kind in SolverKind::ALL {
        let share = share_met(kind, &cases);
        eprintln!("{:>18} {:.1}%", kind.name(), 100.0 * share);
        let bar = match kind {
            SolverKind::JacobianTranspose | SolverKind::Genetic => 0.90,
            _ => 0.95,
        };
        if share < bar {
            failed.push(format!("{} {:.1}%", kind.name(), 100.0 * share));
        }
    }
    assert!(failed.is_empty(), "below the bar: {failed:?}");
}

#[test]
fn a_telescope_reaches_beyond_its_start_length_and_within_its_range_only() {
    for &kind in SolverKind::ALL {
        // Two fixed links and a last one sliding 50 to 200: 350 out of 400 px only by sliding.
        let mut j = vec![Joint::new(100.0, 0.0); 3];
        j[2].slide = Some(Slide::new(50.0, 200.0).unwrap());
        let mut body = Skeleton::from_joints(DVec2::ZERO, j).unwrap();
        let mut s = Solver::new(kind);
        let far = [Some(DVec2::new(0.0, 350.0))];
        let r = s
            .solve_all(&mut body, &far, &SolveParams::default())
            .unwrap();
        assert!(r.converged, "{kind:?}: {r:?}");
        assert!(body.joints()[2].length > 100.0, "{kind:?} slid out");
        assert_eq!(
            body.joints()[0].length,
            100.0,
            "{kind:?}: a fixed bone keeps its length"
        );
        // Beyond even the longest: the slide stops at its end.
        let beyond = [Some(DVec2::new(0.0, 900.0))];
        s.solve_all(&mut body, &beyond, &SolveParams::default())
            .unwrap();
        assert_eq!(body.joints()[2].length, 200.0, "{kind:?}");
    }
}

#[test]
fn stiffness_resists_sliding() {
    // One lengths' step: a free telescope takes all of it, one of stiffness 1 half.
    let step = |stiffness: f64| {
        let mut j = vec![Joint::new(100.0, 0.0); 2];
        j[1].slide = Some(Slide::new(50.0, 200.0).unwrap());
        j[1].stiffness = stiffness;
        let mut body = Skeleton::from_joints(DVec2::ZERO, j).unwrap();
        let mut s = Solver::new(SolverKind::Dls);
        s.set_recording(true);
        let t = [Some(DVec2::new(260.0, 0.0))];
        s.solve_all(&mut body, &t, &SolveParams::default()).unwrap();
        let first = s.iterations().iter().find_map(|it| match &it.detail {
            ikchain::iterations::Detail::Slide(d) => Some(d.step[1]),
            _ => None,
        });
        first.expect("a lengths' step")
    };
    let (free, stiff) = (step(0.0), step(1.0));
    assert!((free - 60.0).abs() < 1e-6, "{free}");
    assert!((stiff - 30.0).abs() < 1e-6, "{stiff}");
}

#[test]
fn recorded_iterations_carry_the_lengths_and_replay_to_the_solved_body() {
    let mut j = vec![Joint::new(100.0, 0.3); 3];
    j[2].slide = Some(Slide::new(20.0, 180.0).unwrap());
    for &kind in SolverKind::ALL {
        let mut body = Skeleton::from_joints(DVec2::ZERO, j.clone()).unwrap();
        let mut s = Solver::new(kind);
        s.set_recording(true);
        let t = [Some(DVec2::new(330.0, 60.0))];
        s.solve_all(&mut body, &t, &SolveParams::default()).unwrap();
        let last = s.iterations().last().unwrap();
        assert_eq!(last.lengths, body.lengths(), "{kind:?}");
        assert!(s.iterations().iter().all(|it| it.lengths.len() == 3));
    }
}

// ---- the interfaces

fn solve(args: &[&str]) -> std::process::Output {
    let mut a = vec!["solve"];
    a.extend_from_slice(args);
    ikchain(&crate::util::root(), &a)
}

#[test]
fn the_json_line_gains_every_segments_length_when_one_slides() {
    let out = solve(&[
        "--segments",
        "3",
        "--slides",
        "none,none,50:200",
        "--target",
        "320,100",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let line = &json_lines(&out)[0];
    let l = line["lengths"].as_array().expect("lengths");
    assert_eq!(l.len(), 3);
    assert_eq!(l[0], 100.0);
    let slid = l[2].as_f64().unwrap();
    assert!(slid > 100.0 && slid <= 200.0, "{slid}");
    assert_eq!(line["converged"], true);
    // Without a slide, no lengths.
    let plain = solve(&["--segments", "3", "--target", "220,100"]);
    assert!(json_lines(&plain)[0].get("lengths").is_none());
    // Every segment sliding, from a file.
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("c.toml");
    std::fs::write(&f, "[chain]\nlengths = [80, 80]\nslides = [40, 160]\n").unwrap();
    let out = solve(&["--chain", f.to_str().unwrap(), "--target", "290,0"]);
    let line = &json_lines(&out)[0];
    assert_eq!(line["converged"], true, "{line}");
    let sum: f64 = (line["lengths"].as_array().unwrap().iter())
        .map(|v| v.as_f64().unwrap())
        .sum();
    assert!((sum - 290.0).abs() < 0.2, "{sum}");
}

#[test]
fn a_skeleton_bone_slides_and_its_line_lists_lengths_in_file_order() {
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("s.toml");
    std::fs::write(
        &f,
        "[skeleton]\nbase = [0, 0]\n\
         [[skeleton.bone]]\nname = \"arm\"\nlength = 100\nslide = [50, 250]\n\
         [[skeleton.bone]]\nname = \"hand\"\nparent = \"arm\"\nlength = 40\n",
    )
    .unwrap();
    let out = solve(&["--skeleton", f.to_str().unwrap(), "--target", "hand=260,0"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let line = &json_lines(&out)[0];
    let l = line["lengths"].as_array().unwrap();
    assert!((l[0].as_f64().unwrap() - 220.0).abs() < 0.2, "{line}");
    assert_eq!(l[1], 40.0);
}

#[test]
fn bad_slides_exit_2_naming_the_input() {
    let d = tempfile::tempdir().unwrap();
    for (args, says) in [
        (vec!["--slides", "5:3"], "--slides"),
        (vec!["--slides", "0:5"], "0 < min"),
        (vec!["--slides", "-5:5"], "0 < min"),
        (vec!["--slides", "nan:5"], "--slides"),
        (vec!["--slides", "10:50"], "outside the slide range"),
        (vec!["--slides", "10:50,none"], "2 slide ranges"),
        (vec!["--slides", "1:1e13"], "1e12"),
    ] {
        let mut a = vec!["--target", "100,0"];
        a.extend(args.iter().copied());
        let out = solve(&a);
        assert_fails(&out, 2, &[says]);
        let err = String::from_utf8_lossy(&out.stderr);
        // One range for every segment names no segment.
        if args.len() == 2 && !args[1].contains(',') {
            assert!(!err.contains("joint 0"), "{args:?}: {err}");
        }
    }
    let f = d.path().join("c.toml");
    std::fs::write(
        &f,
        "[chain]\nsegments = 2\nslides = [[150, 200], \"none\"]\n",
    )
    .unwrap();
    let out = solve(&["--chain", f.to_str().unwrap(), "--target", "100,0"]);
    assert_fails(&out, 2, &["c.toml", "chain.slides"]);
    std::fs::write(&f, "[chain]\nslides = [[1, 2], \"sometimes\"]\n").unwrap();
    let out = solve(&["--chain", f.to_str().unwrap(), "--target", "100,0"]);
    assert_fails(&out, 2, &["c.toml:2"]);
    let s = d.path().join("s.toml");
    std::fs::write(
        &s,
        "[skeleton]\n[[skeleton.bone]]\nname = \"arm\"\nlength = 100\nslide = [120, 150]\n",
    )
    .unwrap();
    let out = solve(&["--skeleton", s.to_str().unwrap(), "--target", "arm=100,0"]);
    assert_fails(&out, 2, &["bone[0].slide", "arm"]);
}

#[test]
fn the_trace_has_a_length_column_per_sliding_segment() {
    let d = tempfile::tempdir().unwrap();
    let trace = d.path().join("t.csv");
    let gif = d.path().join("o.gif");
    let (gif, t) = (gif.to_str().unwrap(), trace.to_str().unwrap());
    let out = ikchain(
        &crate::util::root(),
        &["render", "examples/slider.toml", "-o", gif, "--trace", t],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&trace).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    assert_eq!(header.last(), Some(&"length_2"));
    assert!(!header.contains(&"length_0"));
    for row in text.lines().skip(1) {
        let l: f64 = row.rsplit(',').next().unwrap().parse().unwrap();
        assert!((30.0..=150.0).contains(&l), "{row}");
    }
}

#[test]
fn the_slider_golden_is_the_example() {
    let root = crate::util::root();
    assert_eq!(
        std::fs::read_to_string(root.join("examples/slider.toml")).unwrap(),
        std::fs::read_to_string(root.join("golden/slider.toml")).unwrap()
    );
}

// ---- the window: D, Up/Down, recordings, links

use ikchain::app::{App, Input, Key};

fn at(x: f64, y: f64, keys: Vec<Key>) -> Input {
    Input {
        mouse: Some(DVec2::new(x, y)),
        keys,
        ..Input::default()
    }
}

fn selected_last(app: &mut App) {
    let n = app.scene().body().len();
    app.select(Some(n - 1));
}

#[test]
fn d_toggles_a_slide_range_and_up_down_stay_within_it() {
    let d = tempfile::tempdir().unwrap();
    let mut app = crate::app::app_in(d.path(), 3, 100.0);
    selected_last(&mut app);
    app.update(&at(320.0, 240.0, vec![Key::Char('d')]));
    let j = app.scene().body().joints()[2];
    assert_eq!(
        j.slide,
        Some(Slide {
            min: 50.0,
            max: 150.0
        })
    );
    for _ in 0..10 {
        app.update(&at(320.0, 240.0, vec![Key::Up]));
    }
    assert_eq!(app.scene().body().joints()[2].length, 150.0);
    for _ in 0..20 {
        app.update(&at(320.0, 240.0, vec![Key::Down]));
    }
    assert_eq!(app.scene().body().joints()[2].length, 50.0);
    let help = ikchain::app::help_lines(false);
    assert!(
        help.iter()
            .any(|l| l.starts_with("D       selected segment: slide range"))
    );
    app.update(&at(320.0, 240.0, vec![Key::Char('d')]));
    assert_eq!(app.scene().body().joints()[2].slide, None);
}

#[test]
fn a_recording_and_a_link_keep_the_slides() {
    let d = tempfile::tempdir().unwrap();
    let mut app = crate::app::app_in(d.path(), 3, 60.0);
    selected_last(&mut app);
    app.update(&at(320.0, 240.0, vec![Key::Char('d')]));
    let (w, h) = (640, 480);
    let mut live = Vec::new();
    let mut buf = vec![0u8; (w * h * 4) as usize];
    let base = app.scene().body().base();
    for k in 0..20 {
        let keys = if k == 0 { vec![Key::Char('c')] } else { vec![] };
        // Out to 200 px from the base and back: beyond the fixed reach of 180.
        let r = 120.0 + 5.0 * (k as f64).min(16.0);
        app.update(&at(base.x + r, base.y - 10.0, keys));
        let mut pm = tiny_skia::PixmapMut::from_bytes(&mut buf, w, h).unwrap();
        app.draw_scene(&mut pm);
        live.push(buf.clone());
    }
    assert!(app.scene().body().joints()[2].length > 60.0, "it slid");
    let link = app.link();
    let mut other = crate::app::app_in(d.path(), 3, 60.0);
    other
        .open_link(&ikchain::app::Link::parse(&link).unwrap())
        .unwrap();
    assert_eq!(other.scene().body().joints(), app.scene().body().joints());
    assert_eq!(other.link(), link);
    let saved = app.shutdown().expect("a recording").unwrap();
    let text = std::fs::read_to_string(&saved).unwrap();
    assert!(text.contains("slides"), "{text}");
    crate::util::assert_replays_live(&saved, d.path(), &live, "recording with a slide");
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(crate::util::cases(60)))]

    /// Any chain (limits, stiffness) with sliding segments, any target, every method: no NaN,
    /// hard limits and slide ranges hold.
    #[test]
    fn slide_ranges_and_limits_are_never_left(
        c in crate::util::chain(),
        slides in proptest::collection::vec(proptest::option::weighted(0.5, (0.2f64..1.0, 1.0f64..3.0)), 12),
        t in (-900.0f64..900.0, -900.0f64..900.0),
        k in 0usize..8,
    ) {
        let kind = SolverKind::ALL[k];
        let mut joints = c.joints().to_vec();
        for (j, s) in joints.iter_mut().zip(&slides) {
            j.slide = s.map(|(lo, hi)| Slide { min: lo * j.length, max: hi * j.length });
        }
        let mut body = Skeleton::from_joints(c.base(), joints).unwrap();
        let mut s = Solver::new(kind);
        let target = [Some(c.base() + DVec2::new(t.0, t.1))];
        for _ in 0..3 {
            let r = s.solve_all(&mut body, &target, &SolveParams::default()).unwrap();
            proptest::prop_assert!(r.error.is_finite());
            for j in body.joints() {
                proptest::prop_assert!(j.angle.is_finite() && j.length.is_finite());
                if let Some(l) = j.limits {
                    proptest::prop_assert!(l.contains(j.angle), "{kind:?} {j:?}");
                }
                if let Some(sl) = j.slide {
                    proptest::prop_assert!(sl.contains(j.length), "{kind:?} {j:?}");
                }
            }
        }
    }
}
