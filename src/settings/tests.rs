//! The settings' own tests.

use std::path::Path;

use glam::DVec2;

use crate::error::Error;
use crate::solve::{GradientMode, LimitMode};

use super::*;

fn parse(text: &str) -> Result<(ChainSettings, SolverSettings), Error> {
    parse_chain_file(&Source {
        path: Path::new("arm.toml"),
        text,
    })
}

#[test]
fn defaults_are_five_by_hundred() {
    let c = ChainSettings::default().build().unwrap();
    assert_eq!(c.len(), 5);
    assert_eq!(c.reach(), 500.0);
}

#[test]
fn file_fields_are_read() {
    let (c, s) = parse(
        "[chain]\nlengths = [10, 20, 30]\nbase = [5, 6]\nlimits = [[-10, 10], \"none\", [0, 45]]\nstiffness = 2\n[solver]\nmode = \"classic\"\ntolerance = 0.5\nlimits = \"soft\"\n",
    )
    .unwrap();
    let chain = c.build().unwrap();
    assert_eq!(chain.len(), 3);
    assert_eq!(chain.base(), DVec2::new(5.0, 6.0));
    assert!(chain.joints()[1].limits.is_none());
    assert!(chain.joints()[2].limits.is_some());
    assert!(chain.joints().iter().all(|j| j.stiffness == 2.0));
    let p = s.params().unwrap();
    assert_eq!(p.mode, GradientMode::Classic);
    assert_eq!(p.tolerance, 0.5);
    assert_eq!(p.limits, LimitMode::Soft);
}

#[test]
fn bad_length_in_file_names_line_and_field() {
    let (c, _) = parse("[chain]\nsegments = 2\n\nlengths = [10, -3]\n").unwrap();
    let e = c.build().unwrap_err().to_string();
    assert!(e.starts_with("arm.toml:4:11: chain.lengths:"), "{e}");
    assert!(e.contains("segment 1") && e.contains("-3"), "{e}");
}

#[test]
fn unknown_field_names_line() {
    let e = parse("[chain]\nsegmnts = 2\n").unwrap_err().to_string();
    assert!(e.starts_with("arm.toml:2:1:"), "{e}");
    assert!(e.contains("segmnts"), "{e}");
}

#[test]
fn segments_contradicting_lengths_is_an_error() {
    let flags = ChainSettings {
        segments: Some(Val::flag(3, "--segments")),
        lengths: Some(Val::flag(vec![10.0, 20.0], "--lengths")),
        ..Default::default()
    };
    let e = flags.build().unwrap_err().to_string();
    assert!(e.contains("--lengths") && e.contains("--segments"), "{e}");
}

#[test]
fn flags_override_file() {
    let (c, _) = parse("[chain]\nlengths = [10, 20, 30]\n").unwrap();
    let flags = ChainSettings {
        length: Some(Val::flag(7.0, "--length")),
        ..Default::default()
    };
    let chain = c.overlaid(flags).build().unwrap();
    // The flag's single length replaces the file's list; the count stays the default.
    assert_eq!(chain.len(), DEFAULT_SEGMENTS);
    assert!(chain.joints().iter().all(|j| j.length == 7.0));
}

#[test]
fn flag_segments_against_file_lengths_names_both() {
    let (c, _) = parse("[chain]\nlengths = [10, 20, 30]\n").unwrap();
    let flags = ChainSettings {
        segments: Some(Val::flag(5, "--segments")),
        ..Default::default()
    };
    let e = c.overlaid(flags).build().unwrap_err().to_string();
    assert!(e.contains("arm.toml:2") && e.contains("--segments"), "{e}");
}

#[test]
fn zero_segments_is_an_error() {
    let s = ChainSettings {
        segments: Some(Val::flag(0, "--segments")),
        ..Default::default()
    };
    assert!(s.build().unwrap_err().to_string().contains("--segments"));
}

#[test]
fn bad_mode_names_field() {
    let e = parse("[solver]\nmode = \"fast\"\n")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("arm.toml:2:8: solver.mode"), "{e}");
}
