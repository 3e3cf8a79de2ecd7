//! libFuzzer entry point of `fuzzing::ktx2` (the body and what it covers are there).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzzing::ktx2(data));
