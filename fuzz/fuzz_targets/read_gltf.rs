//! Fuzz the GLTF reader (+ SPEC §1 cleaning and `info`): any bytes give a mesh or a
//! one-line error naming the file, never a panic or a huge allocation.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| sidm_fuzz::read(sidm_io::Format::Gltf, data));
