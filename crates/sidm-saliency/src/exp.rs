//! The SIMD width shared by the saliency kernels (SPEC §3): 8 f64 lanes, one `__m512d`
//! of the AVX-512 kernel, and the chunk of sorted vertices (and the slab block) the
//! symmetric pass works on.
//!
//! (The branch-free `exp` that used to live here served the fast mode's cell sums, which
//! now carry their own f32 `exp` in `fast.rs`.)

/// Lanes processed together by the saliency kernels.
pub(crate) const LANES: usize = 8;
