//! Replays the committed fuzz corpus (`fuzz/corpus/TARGET/*`) through the fuzz targets' own
//! bodies (`ikchain::fuzzing`): seconds under plain `cargo test`, no nightly, no cargo-fuzz.
//! A crash the fuzzer found stays here as a file of its corpus once fixed.

use crate::util::root;

fn replay(target: &str, run: fn(&[u8])) {
    let dir = root().join("fuzz/corpus").join(target);
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.unwrap().path();
        let data = std::fs::read(&path).unwrap();
        let result = std::panic::catch_unwind(|| run(&data));
        assert!(result.is_ok(), "{target}: {} fails", path.display());
        n += 1;
    }
    assert!(
        n >= 10,
        "{target}: only {n} corpus files in {}",
        dir.display()
    );
}

#[test]
fn script_corpus() {
    replay("script", ikchain::fuzzing::script);
}

#[test]
fn chain_file_corpus() {
    replay("chain_file", ikchain::fuzzing::chain_file);
}

#[test]
fn targets_csv_corpus() {
    replay("targets_csv", ikchain::fuzzing::targets_csv);
}

#[test]
fn solvers_corpus() {
    replay("solvers", ikchain::fuzzing::solvers);
}

#[test]
fn skeleton_file_corpus() {
    replay("skeleton_file", ikchain::fuzzing::skeleton_file);
}
