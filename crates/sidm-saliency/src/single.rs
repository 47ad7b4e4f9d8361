//! The Gaussian sums of SPEC §3 in single precision ([`crate::SaliencyMode::Single`] and
//! the exact part of [`crate::SaliencyMode::Estimate`]): the exact pass's grid, pairs,
//! radii and weight chain, with f32 coordinates, weights and lane / slab sums; each
//! vertex's total in f64.
//!
//! ```text
//! coordinates: (x - grid origin) / eps as f32, in the grid's sorted order (Lanes32)
//! radii^2 = (2 k_s)^2,  y = -d2 / 1152:  B^25 = exp(y),  B^36 = exp(y 1152 / 800)
//! p25, p36 = expm1 series of degree 8 (|y| <= 1/2), Estrin
//! w_12 = 1 + sq(sq(p25)),  w_10 = 1 + sq(sq(p36)),  w_8 = 1 + mul(sq(p100), p25)
//! w_6, w_5, w_4, w_3, w_2 = (w_12, w_10, w_8, w_6, w_4)^4      (as kernel.rs, in f32)
//! short kernel (<= 3 scales): B = exp(-d2 / 1152), degree 4, B^36, B^64, B^144
//! 8 lanes = one __m256 (single256.rs) or [f32; 8] (here); sums in f32 per lane and
//! per slab entry, reduced and merged in f64
//! ```
//!
//! The portable kernels are `kernel.rs`'s, generic over the precision (`real.rs`); this
//! module holds what f32 adds: the kernel in units of eps and the f32 lanes. One f32
//! register (`single256.rs`) holds a whole chunk of 8 sorted vertices: half the
//! operations of the f64 kernel. The weights are within ~1e-6 of `f64::exp` and
//! a vertex's sums within ~1e-5 (f32 sums of up to a few thousand terms): an estimate,
//! measured against exact mode in `docs/decisions/031-estimator.md`. A pair within ~1e-6
//! of a scale's radius may fall on the other side than in exact mode. Lane order and
//! reductions are fixed, so the sums are bit-identical for any thread count, and the AVX2
//! build equals the fused portable one bit for bit.

use crate::grid::Grid;
use crate::kernel::{Coords, Kernel, Radii, LANES};

/// The f32 kernel: everything in units of eps (squared radii `(2 k_s)^2`, `c25 = 1 /
/// 1152`, `c36 = 1 / 800`).
pub(crate) type Kernel32 = Radii<f32>;

impl Radii<f32> {
    /// The f32 form of `k` (eps its scale unit).
    pub(crate) fn of(k: &Kernel, eps: f64) -> Kernel32 {
        Radii {
            r2: k.r2.map(|r| (r / (eps * eps)) as f32),
            c25: (k.c25 * eps * eps) as f32,
            c36: (k.c36 * eps * eps) as f32,
            scales: k.scales,
        }
    }
}

/// f32 coordinates (grid axes, `(x - origin) / eps`) and values of a grid's sorted
/// vertices, padded with `LANES` zeros.
pub(crate) struct Lanes32 {
    pub(crate) xs: Vec<f32>,
    pub(crate) ys: Vec<f32>,
    pub(crate) zs: Vec<f32>,
    pub(crate) cs: Vec<f32>,
    origin: [f64; 3],
    inv_eps: f64,
}

impl Lanes32 {
    pub(crate) fn new(g: &Grid, eps: f64) -> Lanes32 {
        let (origin, inv_eps) = (g.origin(), 1.0 / eps);
        let n = g.len();
        let lane = |v: &[f64], o: f64, scale: f64| -> Vec<f32> {
            let mut out: Vec<f32> = v[..n].iter().map(|&x| ((x - o) * scale) as f32).collect();
            out.resize(n + LANES, 0.0);
            out
        };
        Lanes32 {
            xs: lane(&g.xs, origin[0], inv_eps),
            ys: lane(&g.ys, origin[1], inv_eps),
            zs: lane(&g.zs, origin[2], inv_eps),
            cs: lane(&g.cs, 0.0, 1.0),
            origin,
            inv_eps,
        }
    }

    /// A point in grid axes in these units.
    pub(crate) fn point(&self, q: [f64; 3]) -> [f32; 3] {
        std::array::from_fn(|k| ((q[k] - self.origin[k]) * self.inv_eps) as f32)
    }
}

impl Coords<f32> for Lanes32 {
    #[inline(always)]
    fn lanes(&self) -> [&[f32]; 4] {
        [&self.xs, &self.ys, &self.zs, &self.cs]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f32_weights_are_close_to_exp() {
        let eps = 0.013;
        for k in [Kernel::new(eps), Kernel::truncated(eps, 3), Kernel::truncated(eps, 5)] {
            let k32 = Kernel32::of(&k, eps);
            let mut worst = 0.0f64;
            for call in 0..4000 {
                let d2: [f32; LANES] = std::array::from_fn(|j| {
                    let u = ((call * LANES + j) as f64 * 0.618_033_988_749_895).fract();
                    (u * u * 1.05 * k32.r2[7] as f64) as f32
                });
                let Some((w, first)) = k32.weights::<true, LANES>(d2) else { continue };
                for (s, &m) in crate::SIGMA_MULTIPLES.iter().enumerate().take(k.scales).skip(first) {
                    for j in 0..LANES {
                        let want =
                            if d2[j] < k32.r2[s] { (-(d2[j] as f64) / (2.0 * m * m)).exp() } else { 0.0 };
                        if want > 0.0 {
                            worst = worst.max((w[s][j] as f64 - want).abs() / want);
                        } else {
                            assert_eq!(w[s][j], 0.0);
                        }
                    }
                }
            }
            eprintln!("{} scales: f32 worst relative error {worst:e}", k.scales);
            assert!(worst < 3e-6, "{} scales: {worst:e}", k.scales);
            #[cfg(target_arch = "x86_64")]
            {
                if crate::kernel256::available() {
                    for call in 0..2000 {
                        let d2: [f32; LANES] = std::array::from_fn(|j| {
                            let u = ((call * LANES + j) as f64 * 0.414_213_562_373_095).fract();
                            (u * 1.1 * k32.r2[7] as f64) as f32
                        });
                        let bits = |w: Option<([[f32; LANES]; 8], usize)>| {
                            w.map(|(w, f)| (w.map(|r| r.map(f32::to_bits)), f))
                        };
                        // SAFETY: checked above.
                        let simd = unsafe { crate::single256::weights_lanes(&k32, d2) };
                        assert_eq!(bits(simd), bits(k32.weights::<true, LANES>(d2)), "{} scales", k.scales);
                    }
                }
            }
        }
    }
}
