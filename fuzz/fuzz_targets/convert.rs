//! libFuzzer entry point of `fuzzing::convert` (the body and what it covers are there).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzzing::convert(data));
