//! The bodies of the fuzz targets (`fuzz/`, run with `cargo fuzz`), kept in the library so
//! that a plain `#[test]` replays the committed corpus through the very same code without
//! nightly Rust or cargo-fuzz. Each takes arbitrary bytes and panics only on a real fault: a
//! parser that panics, or a solver that leaves NaN, a broken limit, a changed length or an
//! angle beyond one turn.

use std::path::Path;

use glam::DVec2;

use crate::model::{Joint, Limits, Skeleton};
use crate::scene::Scene;
use crate::settings::{Source, parse_chain_file};
use crate::solve::{GradientMode, LimitMode, SolveParams, Solver, SolverKind};

fn text(data: &[u8]) -> Option<&str> {
    std::str::from_utf8(data).ok()
}

/// A script's text: parse it, and if it parses, build its scene and step a few frames.
pub fn script(data: &[u8]) {
    let Some(text) = text(data) else { return };
    let src = Source {
        path: Path::new("fuzz.toml"),
        text,
    };
    let Ok(script) = crate::script::parse_script(&src) else {
        return;
    };
    let Ok(params) = script.solver.params() else {
        panic!("a parsed script's solver settings must be valid");
    };
    // Keep a run short: a few frames, few iterations.
    let params = SolveParams {
        max_iterations: params.max_iterations.min(50),
        ..params
    };
    let mut scene = Scene::new(script.body.clone(), script.solver.kind(), params);
    for k in 0..script.frame_count().min(4) {
        let targets = script.targets_at(k, script.canvas.fps);
        for t in targets.iter().flatten() {
            assert!(t.is_finite(), "frame {k}: target {t}");
        }
        // A smooth path may overshoot the coordinate bound a little: an error, not a panic.
        let _ = scene.step_all(&targets);
        check_skeleton(scene.body(), &script.body, params.limits == LimitMode::Hard);
    }
}

/// A chain file's text: parse it and build what it describes.
pub fn chain_file(data: &[u8]) {
    let Some(text) = text(data) else { return };
    let src = Source {
        path: Path::new("fuzz.toml"),
        text,
    };
    if let Ok((chain, solver)) = parse_chain_file(&src) {
        if let Ok(c) = chain.build() {
            check_chain(&c);
        }
        let _ = solver.params();
    }
}

/// A skeleton file's text (`[skeleton]`, `[[skeleton.bone]]` or `[skeleton.lsystem]`): parse
/// it, and if it parses, solve toward targets near its tips with every solver, checking that
/// nothing breaks (NaN, a limit, a length, the topology). Then a targets CSV of the rest of
/// the bytes, read against it.
pub fn skeleton_file(data: &[u8]) {
    let (head, tail) = data.split_at(
        data.len()
            .min(data.iter().position(|&b| b == 0).unwrap_or(data.len())),
    );
    let Some(toml_text) = text(head) else { return };
    let src = Source {
        path: Path::new("fuzz.toml"),
        text: toml_text,
    };
    let Ok((sk, solver)) = crate::script::skeleton::parse_skeleton_file(&src) else {
        return;
    };
    if sk.len() > 2000 {
        return;
    }
    let Ok(params) = solver.params() else { return };
    let params = SolveParams {
        max_iterations: params.max_iterations.min(30),
        ..params
    };
    let tips = sk.effector_positions();
    let targets: Vec<Option<DVec2>> = tips
        .iter()
        .enumerate()
        .map(|(i, t)| (i % 3 != 2).then(|| *t + DVec2::new(7.0 * i as f64, -5.0)))
        .collect();
    for &kind in SolverKind::ALL {
        let mut s = crate::solve::Solver::new(kind);
        let mut moved = sk.clone();
        for _ in 0..2 {
            let r = s
                .solve_all(&mut moved, &targets, &params)
                .unwrap_or_else(|e| panic!("{kind:?}: a valid skeleton solve failed: {e}"));
            assert!(r.error.is_finite(), "{kind:?}: error {}", r.error);
            check_skeleton(&moved, &sk, params.limits == LimitMode::Hard);
        }
    }
    if let Some(csv) = text(tail.get(1..).unwrap_or(&[])) {
        let src = Source {
            path: Path::new("fuzz.csv"),
            text: csv,
        };
        if let Ok(frames) = crate::script::skeleton::parse_skeleton_targets(&src, &sk) {
            for f in frames.frames() {
                assert_eq!(f.len(), sk.effectors().len());
                for t in f.iter().flatten() {
                    assert!(
                        t.is_finite() && t.x.abs() <= 1e12 && t.y.abs() <= 1e12,
                        "{t}"
                    );
                }
            }
        }
    }
}

/// A solved skeleton: finite angles within one turn or their limits, lengths and the tree as
/// they were.
/// A solved body against the one it started as: the same bones and lengths, finite angles,
/// unlimited ones reduced, limited ones within their limits when `hard` (soft limits may be
/// passed a little).
fn check_skeleton(s: &crate::model::Skeleton, before: &crate::model::Skeleton, hard: bool) {
    assert_eq!(s.len(), before.len());
    assert_eq!(s.parents(), before.parents());
    for (j, j0) in s.joints().iter().zip(before.joints()) {
        assert!(j.angle.is_finite(), "angle {}", j.angle);
        assert_eq!(j.length, j0.length, "a length changed");
        match j.limits {
            Some(l) => assert!(!hard || l.contains(j.angle), "{} outside {l:?}", j.angle),
            None => assert!(
                j.angle.abs() <= std::f64::consts::PI + 1e-12,
                "angle {}",
                j.angle
            ),
        }
    }
}

/// A targets CSV's text: every target read is finite and within the coordinate bound.
pub fn targets_csv(data: &[u8]) {
    let Some(text) = text(data) else { return };
    let src = Source {
        path: Path::new("fuzz.csv"),
        text,
    };
    if let Ok(targets) = crate::script::parse_targets(&src) {
        assert!(!targets.points.is_empty());
        assert!(targets.angles.is_empty() || targets.angles.len() == targets.points.len());
        for t in targets.points {
            assert!(
                t.is_finite() && t.x.abs() <= 1e12 && t.y.abs() <= 1e12,
                "{t}"
            );
        }
        for a in targets.angles.into_iter().flatten() {
            assert!(a.is_finite(), "{a}");
        }
    }
}

/// Reads little-endian `f64`s from bytes, 8 at a time.
struct Reader<'a>(&'a [u8]);

impl Reader<'_> {
    fn byte(&mut self) -> u8 {
        let (b, rest) = self.0.split_first().unwrap_or((&0, &[]));
        self.0 = rest;
        *b
    }

    fn f64(&mut self) -> f64 {
        let mut b = [0u8; 8];
        for x in &mut b {
            *x = self.byte();
        }
        f64::from_le_bytes(b)
    }

    /// A finite number, some of them huge or tiny.
    fn finite(&mut self) -> f64 {
        let v = self.f64();
        if v.is_finite() { v } else { 0.0 }
    }

    /// A number in `[lo, hi]` from one byte's worth of precision and a raw `f64`'s fraction.
    fn within(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.f64().to_bits() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

/// Arbitrary bytes as a chain (any finite lengths, angles, limits, stiffness and base that
/// the chain accepts), solver settings and targets: every solver, every target, no fault.
pub fn solvers(data: &[u8]) {
    let mut r = Reader(data);
    let n = 1 + (r.byte() % 12) as usize;
    let mut joints = Vec::with_capacity(n);
    for _ in 0..n {
        let raw_length = r.finite();
        let length = if r.byte() % 4 == 0 {
            raw_length.abs()
        } else {
            r.within(0.01, 300.0)
        };
        let angle = if r.byte() % 4 == 0 {
            r.finite().clamp(-1e7, 1e7)
        } else {
            r.within(-4.0, 4.0)
        };
        let limits = match r.byte() % 3 {
            0 => {
                let lo = r.within(-6.3, 6.3);
                Limits::new(lo, lo + r.within(0.0, 6.0)).ok()
            }
            _ => None,
        };
        let stiffness = if r.byte() % 2 == 0 {
            0.0
        } else {
            r.within(0.0, 20.0)
        };
        joints.push(Joint {
            length,
            angle,
            limits,
            stiffness,
            slide: None,
        });
    }
    let base = DVec2::new(r.within(-1e4, 1e4), r.within(-1e4, 1e4));
    let Ok(chain) = Skeleton::from_joints(base, joints) else {
        return;
    };
    check_chain(&chain);
    let params = SolveParams {
        tolerance: r.within(0.0, 5.0),
        probe: r.within(1e-6, 20.0).to_radians(),
        max_iterations: (r.byte() as usize) * 2,
        mode: if r.byte() % 4 == 0 {
            GradientMode::Classic
        } else {
            GradientMode::Default
        },
        limits: if r.byte() % 4 == 0 {
            LimitMode::Soft
        } else {
            LimitMode::Hard
        },
        population: 4 + r.byte() as usize % 61,
        ..SolveParams::default()
    };
    let targets: Vec<DVec2> = (0..1 + r.byte() % 4)
        .map(|_| {
            if r.byte() % 3 == 0 {
                DVec2::new(r.finite(), r.finite()).clamp(DVec2::splat(-1e12), DVec2::splat(1e12))
            } else {
                base + DVec2::new(r.within(-2e3, 2e3), r.within(-2e3, 2e3))
            }
        })
        .collect();
    for &kind in SolverKind::ALL {
        let mut c = chain.clone();
        let mut s = Solver::new(kind);
        for &t in &targets {
            let report = s
                .solve(&mut c, t, &params)
                .unwrap_or_else(|e| panic!("{kind:?}: a valid solve failed: {e}"));
            assert!(report.error.is_finite(), "{kind:?}: error {}", report.error);
            check_chain(&c);
            for (j, j0) in c.joints().iter().zip(chain.joints()) {
                assert_eq!(j.length, j0.length, "{kind:?}: a length changed");
                if let Some(l) = j.limits
                    && params.limits == LimitMode::Hard
                {
                    assert!(l.contains(j.angle), "{kind:?}: {} outside {l:?}", j.angle);
                }
            }
            assert_eq!(c.base(), chain.base());
        }
    }
}

/// What every chain keeps: finite numbers, unlimited angles within (-pi, pi].
fn check_chain(c: &Skeleton) {
    assert!(c.base().is_finite());
    assert!(c.effector().is_finite(), "effector {}", c.effector());
    for j in c.joints() {
        assert!(j.length.is_finite() && j.length > 0.0);
        assert!(j.angle.is_finite());
        if j.limits.is_none() {
            let pi = std::f64::consts::PI;
            assert!(j.angle > -pi && j.angle <= pi, "angle {}", j.angle);
        }
    }
}
