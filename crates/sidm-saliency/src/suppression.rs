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

use crate::curvature::FaceRing;
use rayon::prelude::*;

/// The tie tolerance of SPEC §3.
pub const TIE: f64 = 1e-9;

/// `(sigma, 2 sigma)` as indices into `SIGMA_MULTIPLES`.
const PAIRS: [(usize, usize); 5] = [(0, 2), (1, 4), (2, 5), (3, 6), (4, 7)];

/// Final saliency per vertex from the Gaussians `G(v, sigma_s)` (rows of `NaN` for
/// unused vertices, which get `NaN`). The five scales are independent (rayon, one task
/// each); their terms are added per vertex in scale order, as a sequential loop would.
pub(crate) fn suppress(gaussians: &[[f64; 8]], ring: &FaceRing, faces: &[[u32; 3]]) -> Vec<f64> {
    let used: Vec<u32> =
        (0..gaussians.len() as u32).filter(|&v| gaussians[v as usize][0].is_finite()).collect();
    let terms: Vec<(Vec<f64>, f64)> =
        PAIRS.par_iter().map(|&(a, b)| scale_term(gaussians, ring, faces, &used, a, b)).collect();
    let mut out = vec![f64::NAN; gaussians.len()];
    for &v in &used {
        out[v as usize] = 0.0;
    }
    for (norm, factor) in &terms {
        for &v in &used {
            out[v as usize] += norm[v as usize] * factor;
        }
    }
    out
}

/// One scale pair `(a, b)`: `N_i` per vertex (`NaN` for unused ones) and `(M_i - m_i)^2`.
fn scale_term(
    gaussians: &[[f64; 8]],
    ring: &FaceRing,
    faces: &[[u32; 3]],
    used: &[u32],
    a: usize,
    b: usize,
) -> (Vec<f64>, f64) {
    let mut norm = vec![f64::NAN; gaussians.len()];
    let s = |v: u32| {
        let g = &gaussians[v as usize];
        (g[a] - g[b]).abs()
    };
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &v in used {
        let x = s(v);
        lo = lo.min(x);
        hi = hi.max(x);
    }
    let mut big_m = f64::NEG_INFINITY;
    for &v in used {
        let x = if hi > lo { (s(v) - lo) / (hi - lo) } else { 0.0 };
        norm[v as usize] = x;
        big_m = big_m.max(x);
    }
    // Local maxima (an unused neighbour keeps its NaN and fails `>=`). The 1-ring is read
    // off the vertex's faces: a neighbour seen twice changes neither "all" nor "any".
    let (mut sum, mut count) = (0.0, 0usize);
    for &v in used {
        let x = norm[v as usize];
        let ring =
            || ring.faces_of(v as usize).iter().flat_map(|&f| faces[f as usize]).filter(move |&u| u != v);
        let ge_all = ring().all(|u| x >= norm[u as usize] - TIE);
        let gt_one = ring().any(|u| x > norm[u as usize] + TIE);
        if ge_all && gt_one && x < big_m - TIE {
            sum += x;
            count += 1;
        }
    }
    let small_m = if count > 0 { sum / count as f64 } else { 0.0 };
    (norm, (big_m - small_m) * (big_m - small_m))
}
