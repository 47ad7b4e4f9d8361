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
//! 1-ring is the edges of the faces used for curvature (non-zero area).

use crate::curvature::FaceRing;
use rayon::prelude::*;

/// The tie tolerance of SPEC §3.
pub const TIE: f64 = 1e-9;

/// `(sigma, 2 sigma)` as indices into `SIGMA_MULTIPLES`.
const PAIRS: [(usize, usize); 5] = [(0, 2), (1, 4), (2, 5), (3, 6), (4, 7)];

/// Vertex → 1-ring neighbours over the non-zero-area faces (sorted, unique).
pub(crate) struct Rings {
    start: Vec<u32>,
    list: Vec<u32>,
}

impl Rings {
    pub(crate) fn new(positions: &[[f64; 3]], faces: &[[u32; 3]]) -> Rings {
        let ring = FaceRing::new(positions, faces);
        let per: Vec<Vec<u32>> = (0..positions.len())
            .into_par_iter()
            .with_min_len(512)
            .map(|v| {
                let mut n: Vec<u32> = ring
                    .faces_of(v)
                    .iter()
                    .flat_map(|&f| faces[f as usize])
                    .filter(|&u| u as usize != v)
                    .collect();
                n.sort_unstable();
                n.dedup();
                n
            })
            .collect();
        let mut start = Vec::with_capacity(per.len() + 1);
        start.push(0u32);
        let mut list = Vec::with_capacity(per.iter().map(Vec::len).sum());
        for n in per {
            list.extend_from_slice(&n);
            start.push(list.len() as u32);
        }
        Rings { start, list }
    }

    #[inline]
    pub(crate) fn of(&self, v: usize) -> &[u32] {
        &self.list[self.start[v] as usize..self.start[v + 1] as usize]
    }
}

/// Final saliency per vertex from the Gaussians `G(v, sigma_s)` (rows of `NaN` for
/// unused vertices, which get `NaN`).
pub(crate) fn suppress(gaussians: &[[f64; 8]], rings: &Rings) -> Vec<f64> {
    let used: Vec<bool> = gaussians.iter().map(|g| g[0].is_finite()).collect();
    let mut out: Vec<f64> = used.iter().map(|&u| if u { 0.0 } else { f64::NAN }).collect();
    for &(a, b) in &PAIRS {
        let s: Vec<f64> = gaussians.iter().map(|g| (g[a] - g[b]).abs()).collect();
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (v, &x) in s.iter().enumerate() {
            if used[v] {
                lo = lo.min(x);
                hi = hi.max(x);
            }
        }
        let norm: Vec<f64> = s
            .iter()
            .zip(&used)
            .map(|(&x, &u)| {
                if !u {
                    f64::NAN
                } else if hi > lo {
                    (x - lo) / (hi - lo)
                } else {
                    0.0
                }
            })
            .collect();
        let big_m =
            norm.iter().zip(&used).filter(|(_, &u)| u).map(|(&x, _)| x).fold(f64::NEG_INFINITY, f64::max);
        let is_max: Vec<bool> = (0..norm.len())
            .into_par_iter()
            .with_min_len(1024)
            .map(|v| {
                if !used[v] {
                    return false;
                }
                let x = norm[v];
                let ring = rings.of(v);
                let ge_all = ring.iter().all(|&u| x >= norm[u as usize] - TIE);
                let gt_one = ring.iter().any(|&u| x > norm[u as usize] + TIE);
                ge_all && gt_one
            })
            .collect();
        let (mut sum, mut count) = (0.0, 0usize);
        for v in 0..norm.len() {
            if is_max[v] && norm[v] < big_m - TIE {
                sum += norm[v];
                count += 1;
            }
        }
        let small_m = if count > 0 { sum / count as f64 } else { 0.0 };
        let factor = (big_m - small_m) * (big_m - small_m);
        for v in 0..norm.len() {
            if used[v] {
                out[v] += norm[v] * factor;
            }
        }
    }
    out
}
