#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| ikchain::fuzzing::skeleton_file(data));
