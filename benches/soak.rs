//! Soak: a million random targets through `Scene::step` for each solver, as a window would
//! see them over hours. Every step is checked: no NaN, lengths exact, hard limits hold,
//! unlimited angles within (-180, 180] degrees. Memory must stay flat: the resident set is
//! sampled as the run goes and the peak (VmHWM) printed.
//!
//!     cargo bench --bench soak                  # 10^6 targets per solver
//!     SOAK_TARGETS=100000 cargo bench --bench soak

use std::f64::consts::PI;
use std::time::Instant;

use ikchain::{DVec2, Joint, Limits, Scene, Skeleton, SolveParams, SolverKind};
use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};

fn uniform(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// A status line of `/proc/self/status` in kB (0 where there is none).
fn status_kb(key: &str) -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with(key))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}

fn chain() -> Skeleton {
    // Ten joints: some limited, some stiff, lengths 20 to 110 px.
    let joints = (0..10)
        .map(|i| Joint {
            length: 20.0 + 10.0 * i as f64,
            angle: 0.1 * i as f64,
            limits: (i % 3 == 1).then(|| Limits::from_degrees(-70.0, 70.0).unwrap()),
            stiffness: if i % 4 == 2 { 1.5 } else { 0.0 },
            slide: None,
        })
        .collect();
    Skeleton::from_joints(DVec2::new(640.0, 360.0), joints).unwrap()
}

fn main() {
    // `cargo bench` passes `--bench`; nothing else is read from the command line.
    let n: u64 = std::env::var("SOAK_TARGETS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1_000_000);
    println!("soak: {n} random targets per solver through Scene::step");
    println!(
        "{:<9} {:>10} {:>12} {:>12} {:>14} {:>17}",
        "solver", "seconds", "mean us", "RSS start", "RSS end (kB)", "worst 1-frame px"
    );
    for &kind in SolverKind::ALL {
        let start_chain = chain();
        let lengths: Vec<f64> = start_chain.joints().iter().map(|j| j.length).collect();
        let reach = start_chain.reach();
        let base = start_chain.base();
        let mut scene = Scene::new(start_chain, kind, SolveParams::default());
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let t0 = Instant::now();
        let mut rss_start = 0;
        let mut worst: f64 = 0.0;
        for k in 0..n {
            // Mostly within 1.5 reaches; one in a hundred far out, one in a thousand at the
            // coordinate bound.
            let a = uniform(&mut rng) * std::f64::consts::TAU;
            let r = match k % 1000 {
                0 => 1e12,
                _ if k % 100 == 0 => reach * (2.0 + 50.0 * uniform(&mut rng)),
                _ => reach * 1.5 * uniform(&mut rng),
            };
            let target = (base + r * DVec2::new(a.cos(), a.sin()))
                .clamp(DVec2::splat(-1e12), DVec2::splat(1e12));
            let report = scene.step(target).expect("a valid target");
            assert!(report.error.is_finite(), "{kind:?} step {k}: error NaN");
            if r < reach {
                worst = worst.max(report.error);
            }
            for (i, (j, &l)) in scene.body().joints().iter().zip(&lengths).enumerate() {
                assert!(j.angle.is_finite(), "{kind:?} step {k}: angle_{i} NaN");
                assert_eq!(j.length, l, "{kind:?} step {k}: length_{i} changed");
                match j.limits {
                    Some(lim) => assert!(
                        lim.contains(j.angle),
                        "{kind:?} step {k}: angle_{i} {} outside its limits",
                        j.angle
                    ),
                    None => assert!(
                        j.angle > -PI && j.angle <= PI,
                        "{kind:?} step {k}: angle_{i} {} beyond one turn",
                        j.angle
                    ),
                }
            }
            if k == n / 10 {
                rss_start = status_kb("VmRSS:");
            }
        }
        let secs = t0.elapsed().as_secs_f64();
        let rss_end = status_kb("VmRSS:");
        println!(
            "{:<9} {:>10.1} {:>12.2} {:>12} {:>14} {:>17.3e}",
            kind.name(),
            secs,
            secs * 1e6 / n as f64,
            rss_start,
            rss_end,
            worst
        );
        assert!(
            rss_end <= rss_start + 1024,
            "{kind:?}: memory grew from {rss_start} kB to {rss_end} kB"
        );
    }
    println!("peak RSS (VmHWM): {} kB", status_kb("VmHWM:"));
}
