//! One whole frame for a skeleton at 1280x720: the solve (the gradient method, defaults), the
//! render (scene and HUD) and the conversion to minifb's 0RGB buffer, on a 300-bone plant
//! (L-system `X -> F[+X][X][-X]`, 6 iterations, 364 bones, the last 64 tips cut) with 100
//! effectors whose targets move about 2 px per frame (the tips of a swaying pose).
//!
//! Run: `cargo bench --bench skeleton_frame`.

use criterion::{Criterion, criterion_group, criterion_main};
use ikchain::LSystem;
use ikchain::Style;
use ikchain::render::{Renderer, to_0rgb};
use ikchain::{DVec2, Scene, Skeleton, SolveParams, SolverKind};
use std::hint::black_box;

fn plant() -> Skeleton {
    let bones = LSystem {
        axiom: "X".into(),
        rules: vec![('X', "F[+X][X][-X]".into())],
        iterations: 6,
        angle: 22.0,
        length: 130.0,
        length_scale: 0.62,
        limits: vec![],
        stiffness: vec![2.0, 1.0, 0.5, 0.25],
    }
    .bones()
    .unwrap();
    let probe = Skeleton::new(DVec2::new(640.0, 710.0), bones.clone(), None).unwrap();
    // The first 100 tips (in file order) are the effectors; the last 64 other tips are cut,
    // leaving 300 bones.
    let leaves = probe.effector_names();
    let tips: Vec<String> = leaves.iter().take(100).cloned().collect();
    let cut: Vec<&String> = leaves.iter().rev().take(64).collect();
    let bones: Vec<_> = bones
        .into_iter()
        .filter(|b| !cut.contains(&&b.name))
        .collect();
    Skeleton::new(DVec2::new(640.0, 710.0), bones, Some(&tips)).unwrap()
}

/// The targets of frame `k`: the effector tips of the rest pose swayed by a small sine per joint.
fn targets(rest: &Skeleton, k: u64) -> Vec<Option<DVec2>> {
    let mut pose = rest.clone();
    let t = k as f64 * 0.2;
    let a: Vec<f64> = rest
        .angles()
        .iter()
        .enumerate()
        .map(|(j, a)| a + 0.08 * (t + j as f64 * 0.7).sin())
        .collect();
    pose.set_angles(&a).unwrap();
    pose.effector_positions().into_iter().map(Some).collect()
}

fn frame(c: &mut Criterion) {
    let (w, h) = (1280u32, 720u32);
    let rest = plant();
    assert_eq!(rest.len(), 300);
    assert_eq!(rest.effectors().len(), 100);
    // How far the targets move per frame (printed once).
    let (a, b) = (targets(&rest, 100), targets(&rest, 101));
    let speed: f64 = a
        .iter()
        .zip(&b)
        .map(|(p, q)| (p.unwrap() - q.unwrap()).length())
        .sum::<f64>()
        / a.len() as f64;
    eprintln!("targets move {speed:.2} px per frame on average");
    let frames: Vec<Vec<Option<DVec2>>> = (0..2000).map(|k| targets(&rest, k)).collect();
    let mut scene = Scene::new(rest.clone(), SolverKind::Gradient, SolveParams::default());
    let mut renderer = Renderer::new(Style::default());
    let mut rgba = vec![0u8; (w * h * 4) as usize];
    let mut out = vec![0u32; (w * h) as usize];
    let mut k = 0usize;
    c.bench_function(
        "skeleton_frame_1280x720/300_bones_100_effectors_gradient",
        |bch| {
            bch.iter(|| {
                k += 1;
                scene.step_all(&frames[k % frames.len()]).unwrap();
                {
                    let mut pm = tiny_skia::PixmapMut::from_bytes(&mut rgba, w, h).unwrap();
                    renderer.render(&scene, (w, h), &mut pm);
                }
                to_0rgb(&rgba, &mut out);
                black_box(out[0])
            })
        },
    );
}

/// The parts apart: the solve alone and the render alone (for finding where the time goes).
fn parts(c: &mut Criterion) {
    let (w, h) = (1280u32, 720u32);
    let rest = plant();
    let frames: Vec<Vec<Option<DVec2>>> = (0..2000).map(|k| targets(&rest, k)).collect();
    let mut scene = Scene::new(rest.clone(), SolverKind::Gradient, SolveParams::default());
    let mut k = 0usize;
    c.bench_function("skeleton_frame_parts/solve", |bch| {
        bch.iter(|| {
            k += 1;
            black_box(
                scene
                    .step_all(&frames[k % frames.len()])
                    .unwrap()
                    .iterations,
            )
        })
    });
    let mut renderer = Renderer::new(Style::default());
    let mut rgba = vec![0u8; (w * h * 4) as usize];
    c.bench_function("skeleton_frame_parts/render", |bch| {
        bch.iter(|| {
            let mut pm = tiny_skia::PixmapMut::from_bytes(&mut rgba, w, h).unwrap();
            renderer.render(&scene, (w, h), &mut pm);
            black_box(rgba[0])
        })
    });
}

criterion_group!(benches, frame, parts);
criterion_main!(benches);
