//! Shared by the tests: the property tests' strategies (random joints, some limited, some
//! stiff, and chains), their case count, and the listing of a folder.
#![allow(dead_code)]

use ikchain::{Chain, DVec2, Joint, Limits};
use proptest::prelude::*;

/// A joint: length 1..200 px, any angle, limits 40% of the time, stiffness half the time.
pub fn joint() -> impl Strategy<Value = Joint> {
    (
        1.0f64..200.0,
        -3.2f64..3.2,
        prop::option::weighted(0.4, (-2.5f64..2.5, 0.0f64..2.0)),
        prop_oneof![Just(0.0), 0.0f64..5.0],
    )
        .prop_map(|(length, angle, lim, stiffness)| Joint {
            length,
            angle,
            limits: lim.map(|(lo, w)| Limits::new(lo, lo + w).unwrap()),
            stiffness,
        })
}

/// A chain of 1 to 11 such joints with its base anywhere in ±500 px.
pub fn chain() -> impl Strategy<Value = Chain> {
    (
        prop::collection::vec(joint(), 1..12),
        -500.0f64..500.0,
        -500.0f64..500.0,
    )
        .prop_map(|(j, x, y)| Chain::new(DVec2::new(x, y), j).unwrap())
}

/// Cases per property: `default` (what CI runs), or `PROPTEST_CASES` from the environment for
/// a long run (`PROPTEST_CASES=100000 cargo test --release`).
pub fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// The names in `dir`, sorted (to check that nothing else was written).
pub fn listing(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}
