//! Fuzz the glTF scene reader (issue 20: every stream, skins, morph targets, meshopt,
//! quantization) on GLB bytes: a scene or a one-line error naming the file, never a panic.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| sidm_fuzz::read_scene(data));
