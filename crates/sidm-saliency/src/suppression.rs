//! Lee et al.'s centre-surround maps and non-linear suppression (SPEC §3).
//!
//! ```text
//! for scale i in 0..5 (sigma = (2,3,4,5,6)[i] eps):
//!     S_i(v) := |G(v, sigma) - G(v, 2 sigma)|
//!     N_i    := (S_i - min S_i) / (max S_i - min S_i)     (0 if S_i is constant)
//!     M_i    := max N_i
//!     local maxima: N_i(v) >=~ N_i(u) for every 1-ring u, and >~ for at least one
//!     m_i    := mean of the local-maximum values below~ M_i   (0 if none)
//!     S(v)  += N_i(v) (M_i - m_i)^2
//! ```
//!
//! `~` is the tie rule: values closer than 1e-9 are equal (`a >= b` means
//! `a >= b - 1e-9`, `a > b` means `a > b + 1e-9`, below means `a < M - 1e-9`). The
//! 1-ring is the edges of the faces used for curvature (non-zero area), read off the
//! vertex's face list (curvature.rs) without a table of its own: a neighbour met twice
//! changes neither test.

use crate::face_ring::FaceRing;
use rayon::prelude::*;

/// The tie tolerance of SPEC §3.
pub(crate) const TIE: f64 = 1e-9;

/// `(sigma, 2 sigma)` as indices into `SIGMA_MULTIPLES`.
const PAIRS: [(usize, usize); 5] = [(0, 2), (1, 4), (2, 5), (3, 6), (4, 7)];

/// Final saliency per vertex from the Gaussians `G(v, sigma_s)` (rows of `NaN` for
/// unused vertices, which get `NaN`). All five scales go through each pass together, one
/// walk of the 1-rings for all of them; the passes run over vertex blocks in parallel.
/// What depends on an order stays sequential and in vertex order: the sums of the
/// local-maximum values (from per-vertex flags) and, per vertex, the terms in scale order.
/// Minima and maxima do not depend on the order, so the result is bit-identical to one
/// sequential loop per scale.
pub(crate) fn suppress(gaussians: &[[f64; 8]], ring: &FaceRing, faces: &[[u32; 3]]) -> Vec<f64> {
    const MIN: usize = 2048;
    let s = |v: usize| -> [f64; 5] {
        let g = &gaussians[v];
        std::array::from_fn(|i| (g[PAIRS[i].0] - g[PAIRS[i].1]).abs())
    };
    let used: Vec<u32> = (0..gaussians.len() as u32)
        .into_par_iter()
        .with_min_len(MIN)
        .filter(|&v| gaussians[v as usize][0].is_finite())
        .collect();
    let min_max = |a: ([f64; 5], [f64; 5]), b: ([f64; 5], [f64; 5])| {
        (std::array::from_fn(|i| a.0[i].min(b.0[i])), std::array::from_fn(|i| a.1[i].max(b.1[i])))
    };
    let none = || ([f64::INFINITY; 5], [f64::NEG_INFINITY; 5]);
    let (lo, hi) =
        used.par_iter().with_min_len(MIN).map(|&v| (s(v as usize), s(v as usize))).reduce(none, min_max);
    // N_i per vertex (NaN for unused ones) and M_i.
    let norm: Vec<[f64; 5]> = (0..gaussians.len())
        .into_par_iter()
        .with_min_len(MIN)
        .map(|v| {
            if gaussians[v][0].is_finite() {
                let x = s(v);
                std::array::from_fn(|i| if hi[i] > lo[i] { (x[i] - lo[i]) / (hi[i] - lo[i]) } else { 0.0 })
            } else {
                [f64::NAN; 5]
            }
        })
        .collect();
    let big_m = used
        .par_iter()
        .with_min_len(MIN)
        .map(|&v| norm[v as usize])
        .reduce(|| [f64::NEG_INFINITY; 5], |a, b| std::array::from_fn(|i| a[i].max(b[i])));
    // Local maxima (an unused neighbour would keep its NaN and fail `>=`), one bit per
    // scale.
    let maxima: Vec<u8> =
        used.par_iter().with_min_len(MIN).map(|&v| local_maxima(v, &norm, &big_m, ring, faces)).collect();
    let (mut sum, mut count) = ([0.0; 5], [0usize; 5]);
    for (&v, &m) in used.iter().zip(&maxima) {
        for i in (0..5).filter(|&i| m & 1 << i != 0) {
            sum[i] += norm[v as usize][i];
            count[i] += 1;
        }
    }
    let factor: [f64; 5] = std::array::from_fn(|i| {
        let small_m = if count[i] > 0 { sum[i] / count[i] as f64 } else { 0.0 };
        (big_m[i] - small_m) * (big_m[i] - small_m)
    });
    norm.par_iter()
        .zip(gaussians)
        .with_min_len(MIN)
        .map(
            |(x, g)| {
                if g[0].is_finite() {
                    (0..5).fold(0.0, |acc, i| acc + x[i] * factor[i])
                } else {
                    f64::NAN
                }
            },
        )
        .collect()
}

/// The scales at which `v` is a local maximum below `M_i` (bit i), by the tie rule. The
/// 1-ring is read off the vertex's faces: a neighbour seen twice changes neither "all" nor
/// "any". Plain loops over the face list (not a flat_map): the five tests vectorise.
#[inline]
fn local_maxima(v: u32, norm: &[[f64; 5]], big_m: &[f64; 5], ring: &FaceRing, faces: &[[u32; 3]]) -> u8 {
    let x = norm[v as usize];
    let (mut ge_all, mut gt_one) = ([true; 5], [false; 5]);
    for &f in ring.faces_of(v as usize) {
        for &u in &faces[f as usize] {
            if u == v {
                continue;
            }
            let y = &norm[u as usize];
            for i in 0..5 {
                ge_all[i] &= x[i] >= y[i] - TIE;
                gt_one[i] |= x[i] > y[i] + TIE;
            }
        }
    }
    (0..5).filter(|&i| ge_all[i] && gt_one[i] && x[i] < big_m[i] - TIE).fold(0u8, |m, i| m | 1 << i)
}
