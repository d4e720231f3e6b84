//! What still broke when tried as a new user would, and with hostile input: each case a
//! regression test named after what broke (the cases of docs/testing.md's last section).

use crate::util::{assert_fails, ikchain, root};

#[test]
fn a_genetic_population_too_large_for_memory_is_refused_up_front_naming_both_numbers() {
    let t = std::time::Instant::now();
    let out = ikchain(
        &root(),
        &[
            "solve",
            "--solver",
            "genetic",
            "--segments",
            "100000",
            "--population",
            "10000",
            "--target",
            "1,1",
        ],
    );
    assert_fails(
        &out,
        2,
        &["100000 joints", "population", "100000000", "(got 10000)"],
    );
    assert!(
        t.elapsed().as_secs() < 10,
        "refused at once, not after an allocation"
    );
    // At the bound it is taken (a short solve).
    let out = ikchain(
        &root(),
        &[
            "solve",
            "--solver",
            "genetic",
            "--segments",
            "10",
            "--population",
            "10000",
            "--target",
            "100,100",
            "--max-iterations",
            "2",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
