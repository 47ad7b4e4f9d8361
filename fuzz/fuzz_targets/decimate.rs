//! Fuzz decimation of small meshes: arbitrary bytes -> small mesh -> clean -> decimate to a
//! fuzzed ratio; indices stay valid, nothing panics (see `sidm_fuzz::decimate`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| sidm_fuzz::decimate(data));
