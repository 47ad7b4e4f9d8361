//! Fuzz the EXT_meshopt_compression decoders and filters (issue 20) through the glTF
//! reader: any stream and parameters give a mesh or a one-line error, never a panic, an
//! abort in the C decoder or a huge allocation.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| sidm_fuzz::decode_meshopt(data));
