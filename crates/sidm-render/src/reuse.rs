//! Reuse across the probes of one source (issue 22): a stop rule compares many states of
//! one decimation against one source, and consecutive states share most faces (between
//! two 5 % checkpoints of DamagedHelmet, 84 % of the faces are bit-identical). A pixel
//! whose nearest face is one the previous probe also showed there looks exactly as it did
//! then, so its shading and its normal difference against the source are copied, not
//! computed again; an 8 x 8 window whose gray values all equal the previous probe's keeps
//! its SSIM score.
//!
//! ```text
//! key(face) = 128-bit hash of everything the shading pass reads of it: its corners in
//!             framing units, its face normal and (interpolated normals) its corner
//!             normals, all as f32 bits, in corner order
//! per view, cache = the last probe's face per pixel, gray, flags, normal angle, scores
//! pixel k of a probe, nearest face f:  key(f) == key(cache.face[k])  =>  copy pixel k
//! ```
//!
//! The visibility pass always runs in full, so which face shows at a pixel never comes
//! from the cache; only what a face looks like there does. So a probe's result is the same
//! bits with or without the cache, whichever probe came before: determinism holds and the
//! cache may be dropped, shared out or bypassed at any time. A key collision (2^-128) is
//! the only way a copy could be wrong.

use crate::samples::Samples;

/// A face's identity for the shading pass.
pub(crate) type FaceKey = [u64; 2];

/// The key of the shading words of one face (see the module doc): two independent 64-bit
/// multiply-rotate hashes, finished with a 64-bit avalanche (the murmur3 finaliser).
pub(crate) fn face_key(words: impl Iterator<Item = u32>) -> FaceKey {
    let (mut a, mut b) = (0x9e37_79b9_7f4a_7c15u64, 0xc2b2_ae3d_27d4_eb4fu64);
    for w in words {
        a = (a ^ u64::from(w)).wrapping_mul(0xff51_afd7_ed55_8ccd).rotate_left(29);
        b = (b ^ u64::from(w)).wrapping_mul(0xc4ce_b9fe_1a85_ec53).rotate_left(37);
    }
    let fmix = |mut h: u64| {
        h ^= h >> 33;
        h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
        h ^= h >> 33;
        h = h.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
        h ^ (h >> 33)
    };
    [fmix(a), fmix(b ^ 0x5851_f42d_4c95_7f2d)]
}

/// What one view of the last probe showed.
#[derive(Default)]
pub(crate) struct ViewCache {
    /// The nearest face per pixel (`u32::MAX`: background), index into [`ProbeCache::keys`].
    pub(crate) face: Vec<u32>,
    /// The probe's samples of the view (gray, flags, angle).
    pub(crate) samples: Samples,
    /// The view's SSIM window scores.
    pub(crate) scores: Vec<f64>,
}

/// The last probe of a [`crate::PreparedSource`]: its face keys and, per view, what it
/// showed. Empty (every pixel a miss) before the first probe.
pub(crate) struct ProbeCache {
    pub(crate) keys: Vec<FaceKey>,
    pub(crate) views: Vec<ViewCache>,
}

impl ProbeCache {
    pub(crate) fn empty(views: usize) -> ProbeCache {
        ProbeCache { keys: Vec::new(), views: (0..views).map(|_| ViewCache::default()).collect() }
    }
}

/// Whether pixel `k`, whose nearest face in this probe has key `key`, shows what it showed
/// in the last probe.
#[inline]
pub(crate) fn unchanged(cache: &ViewCache, keys: &[FaceKey], k: usize, key: &FaceKey) -> bool {
    match cache.face.get(k) {
        Some(&g) if g != u32::MAX => keys.get(g as usize) == Some(key),
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_separate_single_bit_changes() {
        let base = [0x3f80_0000u32; 21];
        let k0 = face_key(base.into_iter());
        let mut seen = std::collections::HashSet::new();
        seen.insert(k0);
        for i in 0..21 {
            for bit in 0..32 {
                let mut w = base;
                w[i] ^= 1 << bit;
                assert!(seen.insert(face_key(w.into_iter())), "word {i} bit {bit}");
            }
        }
    }
}
