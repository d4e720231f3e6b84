//! Golden-image tests, after resvg's harness: each case is a script under `golden/`, rendered
//! through `render` (the same path as the command line) at its last frame and compared with
//! `golden/NAME.png`: a pixel differs when a channel is off by more than `TOLERANCE`, and a case
//! fails when more than `MAX_DIFFERING` pixels differ.
//!
//! On failure `target/golden-failures/NAME.png` holds `expected | diff | actual`.
//! `IKCHAIN_BLESS=1 cargo test --release --test it golden` rewrites the references *and fails*, so a
//! run can never pass by regenerating; look at the new pictures, then run again without it.
//! A missing reference is a failure.

use std::path::Path;

use crate::util::{decode_png, root};
use ikchain::export::{Format, RenderOptions, render_script};
use ikchain::script::read_script;

const TOLERANCE: u8 = 2;
const MAX_DIFFERING: usize = 8;

struct Image {
    w: u32,
    h: u32,
    rgba: Vec<u8>,
}

fn decode(path: &Path) -> Image {
    let (w, h, rgba) = decode_png(path);
    Image { w, h, rgba }
}

fn encode(path: &Path, img: &Image) {
    let file = std::fs::File::create(path).unwrap();
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), img.w, img.h);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    let mut w = enc.write_header().unwrap();
    w.write_image_data(&img.rgba).unwrap();
}

/// Renders the last frame of `golden/NAME.toml` at `size` (default: its canvas).
fn render_last_frame(name: &str, size: Option<(u32, u32)>) -> Image {
    let script = read_script(&root().join("golden").join(format!("{name}.toml")))
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    // One frame per solve: the last solve's. One per iteration: every frame, then the last
    // (the count is known only after solving).
    let by_iteration = script.canvas.timeline == ikchain::script::Timeline::Iterations;
    let last = script.frame_count() - 1;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("frames");
    let opts = RenderOptions {
        output: out.clone(),
        format: Some(Format::Png),
        size,
        fps: None,
        frames: (!by_iteration).then_some((last, last + 1)),
        trace: None,
        hud: true,
        force: false,
    };
    let done = render_script(&script, &opts, |_, _| {}).unwrap_or_else(|e| panic!("{name}: {e}"));
    let last = if by_iteration { done.frames - 1 } else { last };
    decode(&out.join(format!("frame_{last:05}.png")))
}

/// Compares the case with its reference; returns the number of differing pixels.
fn render_case(name: &str, size: Option<(u32, u32)>) -> usize {
    let file = match size {
        Some((w, h)) => format!("{name}@{w}x{h}"),
        None => name.to_string(),
    };
    let actual = render_last_frame(name, size);
    let reference = root().join("golden").join(format!("{file}.png"));
    if std::env::var_os("IKCHAIN_BLESS").is_some() {
        encode(&reference, &actual);
        panic!(
            "{file}: reference rewritten at {}; look at it, then run again without IKCHAIN_BLESS",
            reference.display()
        );
    }
    assert!(
        reference.exists(),
        "{file}: no reference {} (create it with IKCHAIN_BLESS=1, then look at it)",
        reference.display()
    );
    let expected = decode(&reference);
    assert_eq!(
        (expected.w, expected.h),
        (actual.w, actual.h),
        "{file}: size differs"
    );
    let mut diff = Image {
        w: actual.w,
        h: actual.h,
        rgba: vec![0; actual.rgba.len()],
    };
    let mut differing = 0;
    for ((e, a), d) in expected
        .rgba
        .chunks_exact(4)
        .zip(actual.rgba.chunks_exact(4))
        .zip(diff.rgba.chunks_exact_mut(4))
    {
        let off = e.iter().zip(a).any(|(x, y)| x.abs_diff(*y) > TOLERANCE);
        if off {
            differing += 1;
            d.copy_from_slice(&[255, 0, 0, 255]);
        } else {
            d.copy_from_slice(&[a[0] / 4, a[1] / 4, a[2] / 4, 255]);
        }
    }
    if differing > MAX_DIFFERING {
        let dir = root().join("target").join("golden-failures");
        std::fs::create_dir_all(&dir).unwrap();
        let (w, h) = (actual.w, actual.h);
        let mut sheet = Image {
            w: 3 * w,
            h,
            rgba: vec![0; (3 * w * h * 4) as usize],
        };
        for (k, img) in [&expected, &diff, &actual].into_iter().enumerate() {
            for y in 0..h as usize {
                let src = &img.rgba[y * w as usize * 4..(y + 1) * w as usize * 4];
                let start = (y * 3 * w as usize + k * w as usize) * 4;
                sheet.rgba[start..start + src.len()].copy_from_slice(src);
            }
        }
        encode(&dir.join(format!("{file}.png")), &sheet);
    }
    differing
}

fn check(name: &str, size: Option<(u32, u32)>) {
    let n = render_case(name, size);
    assert!(
        n <= MAX_DIFFERING,
        "{name}: {n} pixels differ (allowed {MAX_DIFFERING}); see target/golden-failures/"
    );
}

/// One test per case, and the list of cases, from one table.
macro_rules! cases {
    ($($test:ident => $name:literal),+ $(,)?) => {
        $(
            #[test]
            fn $test() {
                check($name, None);
            }
        )+
        /// Every golden case, once.
        const CASES: &[&str] = &[$($name),+];
    };
}

cases! {
    default_chain => "default-chain",
    limits_wedges => "limits-wedges",
    joint_at_its_limit => "at-limit",
    stiffness_colours_and_legend => "stiffness",
    unreachable_target => "unreachable",
    two_hundred_segments => "segments-200",
    hud_and_plot => "hud",
    late_frame_of_a_replay => "late-frame",
    soft_limits => "soft-limits",
    classic_mode => "classic-mode",
    ccd_solver => "solver-ccd",
    fabrik_solver => "solver-fabrik",
    dls_solver => "solver-dls",
    comparison_of_every_solver => "compare",
    skeleton_y_two_targets => "skeleton-y",
    skeleton_double_y_four_targets => "skeleton-double-y",
    skeleton_conflicting_targets => "skeleton-conflict",
    skeleton_pinned_and_dragged => "skeleton-pinned",
    lsystem_plant_at_rest => "lsystem-rest",
    lsystem_plant_pulled => "lsystem-pulled",
    skeleton_comparison => "skeleton-compare",
    skeleton_limits_and_stiffness => "skeleton-limits",
    watching_gradient_arrows_and_ghosts => "explain-gradient",
    watching_ccd_turn => "explain-ccd",
    watching_fabrik_passes => "explain-fabrik",
    watching_dls_columns => "explain-dls",
    watching_jacobian_transpose_steps => "explain-jacobian-transpose",
    watching_pseudo_inverse_singular_directions => "explain-pseudo-inverse",
    watching_sdls_clamps => "explain-sdls",
    watching_genetic_population => "explain-genetic",
    landscape_of_a_limited_two_joint_chain => "landscape-limits",
    watching_a_skeleton_per_effector => "explain-skeleton",
    angle_goal_arrow_and_its_difference => "angle-goal",
    watching_fabrik_lay_a_bone_along_an_angle_goal => "explain-fabrik-angle",
    a_chain_bending_toward_its_pole => "pole",
    a_chain_stretched_to_a_far_target => "stretch",
    a_scara_arm_with_a_telescoping_last_segment => "slider",
    the_manipulability_ellipse_and_its_numbers => "manipulability",
    a_chain_pulled_toward_its_rest_pose => "rest-pose",
    a_chain_wrapping_round_a_disc_of_an_obstacle_course => "obstacle-course",
    a_chain_looping_without_crossing_itself => "self-collision",
    the_landscape_with_an_obstacle_as_a_forbidden_region => "landscape-obstacles",
}

#[test]
fn default_chain_scaled_to_a_wide_output() {
    // --size changes the resolution only: scaled to fit, centred, same pose.
    check("default-chain", Some((480, 200)));
}

#[test]
fn every_script_in_golden_has_a_test() {
    for entry in std::fs::read_dir(root().join("golden")).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "toml") {
            let stem = p.file_stem().unwrap().to_string_lossy().to_string();
            assert!(
                CASES.contains(&stem.as_str()),
                "golden/{stem}.toml has no test"
            );
        }
    }
    for name in CASES {
        assert!(
            root().join("golden").join(format!("{name}.toml")).is_file(),
            "{name}"
        );
    }
}
