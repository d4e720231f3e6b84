//! Angle goals: a target with a direction for the effector's bone, in every method. Reachable
//! pose goals (the tip and tip-bone direction of a pose within 0.5 rad per joint of the start)
//! on chains of 3 to 12 joints and two-effector skeletons, each re-solved 10 frames.

use glam::DVec2;
use ikchain::{BoneSpec, Joint, Skeleton, SolveParams, Solver, SolverKind};

/// Frames a pose goal may take, re-solved from the previous pose as in the window.
const FRAMES: usize = 10;

/// A small seeded generator (SplitMix64), so that every run draws the same cases.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn within(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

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
