//! The truncated Gaussian weights of the eight scales and the two pair loops that feed
//! the per-vertex sums (SPEC §3).
//!
//! ```text
//! sigma_s = (2, 3, 4, 5, 6, 8, 10, 12)[s] * eps,    radius_s = 2 sigma_s (strict <)
//! for 8 neighbours j at a time (one SIMD lane each):
//!     d2 = |x_j - x_i|^2;  skip the chunk if every d2 >= radius_7^2
//!     m  = expm1(-d2 / (2 eps^2 14400))       (one short Taylor series, |x| <= 0.02)
//!     exp(-d2 / (2 sigma_s^2)) = B^(14400 / k_s^2),  B = 1 + m   (exponents 3600 ... 100)
//!         B^100 (k = 12), B^144 (k = 10), B^225 (k = 8) by squarings and products
//!         carried in expm1 form:  (1+a)^2 = 1 + (a a + 2a),  (1+a)(1+b) = 1 + (a b + (a + b))
//!         the rest as plain fourth powers:  B^400 = (B^100)^4, B^1600 = (B^400)^4,
//!         B^576 = (B^144)^4, B^900 = (B^225)^4, B^3600 = (B^900)^4
//!         (a scale's chain only when a lane is within its reach)
//!     w_s = weight where d2 < radius_s^2, else 0
//!     i-side lanes += (C_j w_s, w_s);  j-side slab block += (C_i w_s, w_s)   (symmetric)
//! ```
//!
//! One series per pair instead of eight `exp`. Carrying the powers in expm1 form keeps the
//! relative error of `m` (it grows by ~2 ulp per step, not by the exponent); a plain fourth
//! power multiplies a relative error by 4, at most twice, so every weight is within 4e-15
//! of `f64::exp` (unit test) and the sums match a brute force with `f64::exp` to 4e-15
//! (tests/sums.rs). Lane order is fixed and every reduction is written out.
//!
//! These portable kernels are generic over the precision (`real.rs`: f64 for exact mode,
//! f32 for `single.rs`) and over fused multiply-adds (`F`). Fused, they compute what the
//! AVX2 kernels compute (`kernel256.rs`, `single256.rs`) lane for lane, so those give the
//! same bits (tested) and a result does not depend on the CPU; the portable build of
//! x86_64 (CPUs without AVX2 + FMA) does not fuse (`PORTABLE_FUSED`) and equals them to
//! rounding. The AVX-512 kernel (`kernel512.rs`) keeps the chain of eight squarings from
//! one series (equal to rounding).

use crate::grid::Grid;
use crate::real::{fma, series, Real};
use std::ops::Range;

pub(crate) use crate::grid::LANES;

/// The eight distinct Gaussian scales, as multiples of eps.
pub const SIGMA_MULTIPLES: [f64; 8] = [2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.0];

/// Per-vertex accumulators: numerators `0..8`, denominators `8..16`.
pub(crate) type Acc = [[f64; LANES]; 16];

/// A [`Kernel::truncated`] kernel of at most this many scales (sigma = 2, 3, 4 eps) takes
/// the short chain: `exp(-d2 / (2 (k eps)^2)) = B^(576 / k^2)`, exponents 144, 64, 36.
pub(crate) const FINE_SCALES: usize = 3;

/// What the weights need at one precision: the squared radii `(2 sigma_s)^2` and the
/// factors of `-d2` in the arguments of `B^25` and `B^36` (`B = exp(-d2 / (2 eps^2
/// 14400))`): `1 / (2 eps^2 576)`, the short chain's `B` too, and `1 / (2 eps^2 400)`.
#[derive(Clone, Copy)]
pub(crate) struct Radii<T> {
    pub(crate) r2: [T; 8],
    pub(crate) c25: T,
    pub(crate) c36: T,
    /// Scales `0..scales` are computed (8, or fewer for [`Kernel::truncated`]).
    pub(crate) scales: usize,
}

/// The f64 kernel of exact mode.
#[derive(Clone, Copy)]
pub(crate) struct Kernel {
    pub(crate) radii: Radii<f64>,
    /// `1 / (2 eps^2 14400)`: 14400 = lcm of the squared multiples (`1 / (2 eps^2 576)`
    /// for a kernel of at most `FINE_SCALES` scales: 576 = 4 lcm(4, 9, 16)); the AVX-512
    /// kernel's one series.
    pub(crate) c_base: f64,
}

impl std::ops::Deref for Kernel {
    type Target = Radii<f64>;
    fn deref(&self) -> &Radii<f64> {
        &self.radii
    }
}

impl std::ops::DerefMut for Kernel {
    fn deref_mut(&mut self) -> &mut Radii<f64> {
        &mut self.radii
    }
}

impl Kernel {
    pub(crate) fn new(eps: f64) -> Kernel {
        let mut r2 = [0.0; 8];
        for (s, &k) in SIGMA_MULTIPLES.iter().enumerate() {
            let r = 2.0 * k * eps;
            r2[s] = r * r;
        }
        let c = |k2: f64| 1.0 / (2.0 * eps * eps * k2);
        Kernel { radii: Radii { r2, c25: c(576.0), c36: c(400.0), scales: 8 }, c_base: c(14400.0) }
    }

    /// The kernel of the first `scales` scales only (fast mode's exact part): the reach is
    /// the radius of scale `scales - 1` and the sums of the later scales stay 0.
    pub(crate) fn truncated(eps: f64, scales: usize) -> Kernel {
        let mut k = Kernel::new(eps);
        k.scales = scales.clamp(1, 8);
        for s in k.scales..8 {
            k.r2[s] = k.r2[k.scales - 1];
        }
        if k.scales <= FINE_SCALES {
            // The short chain: B = exp(-d2 / (2 eps^2 576)), |x| <= 64/1152.
            k.c_base = 1.0 / (2.0 * eps * eps * 576.0);
        }
        k
    }

    /// The largest radius (`2 * 12 eps`, or the truncated kernel's).
    pub(crate) fn reach(&self) -> f64 {
        self.r2[7].sqrt()
    }
}

impl<T: Real> Radii<T> {
    /// Weights of `N` lanes (lanes with `d2 = inf` are 0), and the first scale with a lane
    /// in reach (scales below it are all 0, the radii grow with s, so callers skip them);
    /// `None` when every lane is out of reach. `F`: fused multiply-adds.
    #[inline(always)]
    pub(crate) fn weights<const F: bool, const N: usize>(&self, d2: [T; N]) -> Option<([[T; N]; 8], usize)> {
        type L<T, const N: usize> = [T; N];
        let within = |s: usize| d2.map(|d| d < self.r2[s]);
        let any = |k: &[bool; N]| k.iter().any(|&b| b);
        let k7 = within(7);
        if !any(&k7) {
            return None;
        }
        // w_s = 1 + m inside radius s, else 0.
        let open = |k: [bool; N], m: L<T, N>| -> L<T, N> {
            std::array::from_fn(|l| if k[l] { T::ONE + m[l] } else { T::ZERO })
        };
        // w_s = (w_t^2)^2 inside radius s (< radius t, so w_t's zeros stay zeros), else 0.
        let pow4 = |k: [bool; N], w: L<T, N>| -> L<T, N> {
            std::array::from_fn(|l| {
                let h = w[l] * w[l];
                if k[l] {
                    h * h
                } else {
                    T::ZERO
                }
            })
        };
        // Powers in expm1 form: (1 + a)^2 - 1 = a a + 2a, (1 + a)(1 + b) - 1 = a b + (a + b).
        let sq = |a: L<T, N>| -> L<T, N> { a.map(|a| fma::<T, F>(a, a, a + a)) };
        let mul = |a: L<T, N>, b: L<T, N>| -> L<T, N> {
            std::array::from_fn(|l| fma::<T, F>(a[l], b[l], a[l] + b[l]))
        };
        // exp(-d2 / (2 (k eps)^2)) = B^(14400 / k^2), B = exp(-d2 / (2 eps^2 14400)), the
        // powers carried in expm1 form (m = B^e - 1), which keeps the relative accuracy of
        // m instead of amplifying it by the exponent.
        let arg = |c: T| d2.map(|d| d * (T::ZERO - c));
        let mut w = [[T::ZERO; N]; 8];
        if self.scales <= FINE_SCALES {
            // k = 4, 3, 2: B^36, B^64, B^144 (B of 576 eps^2), one short series.
            let m = arg(self.c25).map(|y| series::<T, F>(y, T::SHORT));
            let m4 = sq(sq(m));
            let m32 = sq(sq(sq(m4)));
            let (k2, k1, k0) = (within(2), within(1), within(0));
            w[2] = open(k2, mul(m32, m4));
            if !any(&k1) {
                return Some((w, 2));
            }
            w[1] = open(k1, sq(m32));
            if !any(&k0) {
                return Some((w, 1));
            }
            w[0] = pow4(k0, w[2]);
            return Some((w, 0));
        }
        // B^25 and B^36 from their own series (-1/2 <= argument <= 0 in reach of the
        // scales they feed; a Chebyshev fit on that interval, real.rs), then two or four
        // squarings: short dependency chains (kernel256.rs explains why that matters).
        let p25 = arg(self.c25).map(|y| series::<T, F>(y, T::HALF));
        let p100 = sq(sq(p25));
        w[7] = open(k7, p100); // k = 12: B^100
        let k6 = within(6);
        if !any(&k6) {
            return Some((w, 7));
        }
        w[6] = open(k6, sq(sq(arg(self.c36).map(|y| series::<T, F>(y, T::HALF))))); // k = 10: B^144
        let k5 = within(5);
        if !any(&k5) {
            return Some((w, 6));
        }
        w[5] = open(k5, mul(sq(p100), p25)); // k = 8: B^225
                                             // Past exponents 100, 144 and 225 the powers are plain products (w_t^2)^2: the
                                             // relative error of w_t grows by at most 4x per step (16x in all), ~1e-15 in f64.
                                             // k = 6, 5, 4, 3, 2: B^400 = w_7^4, B^576 = w_6^4, B^900 = w_5^4, B^1600 = w_4^4,
                                             // B^3600 = w_2^4.
        for s in (0..5).rev() {
            let k = within(s);
            if !any(&k) {
                return Some((w, s + 1));
            }
            w[s] = pow4(k, w[POW4_OF[s]]);
        }
        Some((w, 0))
    }
}

/// Scale `s < 5` is the fourth power of scale `POW4_OF[s]` (`14400 / k^2` times 4).
pub(crate) const POW4_OF: [usize; 5] = [2, 4, 5, 6, 7];

/// Whether the portable kernels fuse their multiply-adds. On x86_64 they run only where
/// the CPU has neither AVX2 + FMA nor AVX-512 (a fused `mul_add` would be a libm call
/// there); elsewhere (aarch64) `mul_add` is one instruction and the portable kernels give
/// the AVX2 kernels' bits.
pub(crate) const PORTABLE_FUSED: bool = !cfg!(target_arch = "x86_64");

/// Sorted coordinates (grid axes) of a kernel's vertices at its precision and their
/// values (curvature, f64), padded with `LANES` entries: the grid's (f64) or
/// `single::Lanes32` (f32 coordinates).
pub(crate) trait Coords<T> {
    fn lanes(&self) -> [&[T]; 3];
    fn values(&self) -> &[f64];
}

impl Coords<f64> for Grid {
    #[inline(always)]
    fn lanes(&self) -> [&[f64]; 3] {
        [&self.xs, &self.ys, &self.zs]
    }
    #[inline(always)]
    fn values(&self) -> &[f64] {
        &self.cs
    }
}

/// Squared distances from `p` to sorted vertices `t..t + LANES`; `inf` for lanes `< skip`
/// and `>= live`.
#[inline(always)]
pub(crate) fn d2_lanes<T: Real, const F: bool>(
    g: &impl Coords<T>,
    t: usize,
    skip: usize,
    live: usize,
    p: [T; 3],
) -> [T; LANES] {
    let [xs, ys, zs] = g.lanes();
    std::array::from_fn(|k| {
        let (dx, dy, dz) = (xs[t + k] - p[0], ys[t + k] - p[1], zs[t + k] - p[2]);
        let d = fma::<T, F>(dz, dz, fma::<T, F>(dy, dy, dx * dx));
        if k >= skip && k < live {
            d
        } else {
            T::INFINITY
        }
    })
}

/// A slab buffer in blocks of `LANES` sorted vertices: block `b` holds vertices
/// `base + LANES b ..` as 16 rows of `LANES` (numerators `0..8`, denominators `8..16`),
/// so the rows one chunk touches are contiguous. `base` is a multiple of `LANES`.
pub(crate) struct Slab<'a> {
    pub(crate) base: usize,
    pub(crate) data: &'a mut [f64],
}

/// Values of one slab block.
pub(crate) const BLOCK: usize = 16 * LANES;

/// Index of entry `s` of sorted vertex `t` in a slab block array starting at `base`.
#[inline(always)]
pub(crate) fn slab_index(base: usize, s: usize, t: usize) -> usize {
    (t - base) / LANES * BLOCK + s * LANES + (t - base) % LANES
}

/// Adds the pairs (i, j) for j in `range` to the lanes of `i` and, symmetrically, to the
/// slab entries of the j. Chunks are aligned to `LANES` (lanes before `range.start` are
/// out of reach), so each chunk is one slab block. Weights at the coordinates' precision
/// `T`, sums in f64.
#[inline(always)]
pub(crate) fn symmetric_run<T: Real, const F: bool>(
    g: &impl Coords<T>,
    kern: &Radii<T>,
    i: usize,
    range: Range<usize>,
    slab: &mut Slab,
    acc: &mut Acc,
) {
    let base = slab.base;
    let buf = &mut *slab.data;
    let ([xs, ys, zs], cs) = (g.lanes(), g.values());
    let (p, ci) = ([xs[i], ys[i], zs[i]], cs[i]);
    let mut t = range.start / LANES * LANES;
    while t < range.end {
        let d2 = d2_lanes::<T, F>(g, t, range.start.saturating_sub(t), range.end - t, p);
        if let Some((w, first)) = kern.weights::<F, LANES>(d2) {
            let block = &mut buf[(t - base) * 16..(t - base) * 16 + BLOCK];
            // Skipped scales would only add exact zeros.
            for s in first..kern.scales {
                for k in 0..LANES {
                    let w: f64 = w[s][k].into();
                    acc[s][k] = fma::<f64, F>(cs[t + k], w, acc[s][k]);
                    acc[8 + s][k] += w;
                    block[s * LANES + k] = fma::<f64, F>(ci, w, block[s * LANES + k]);
                    block[(8 + s) * LANES + k] += w;
                }
            }
        }
        t += LANES;
    }
}

/// Adds the pairs (p, j) for j in `range` to the lanes `acc` (one-sided gather).
#[inline(always)]
pub(crate) fn gather_run<T: Real, const F: bool>(
    g: &impl Coords<T>,
    kern: &Radii<T>,
    p: [T; 3],
    range: Range<usize>,
    acc: &mut Acc,
) {
    let cs = g.values();
    let mut t = range.start;
    while t < range.end {
        let d2 = d2_lanes::<T, F>(g, t, 0, range.end - t, p);
        if let Some((w, first)) = kern.weights::<F, LANES>(d2) {
            for s in first..kern.scales {
                for k in 0..LANES {
                    let w: f64 = w[s][k].into();
                    acc[s][k] = fma::<f64, F>(cs[t + k], w, acc[s][k]);
                    acc[8 + s][k] += w;
                }
            }
        }
        t += LANES;
    }
}

/// Adds a delta source at `q` (numerator coefficient `a`, denominator coefficient `b` for
/// a full source) to the lanes of targets `t..t + live` (`delta.rs`). Returns whether any
/// lane was in reach.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn source_lanes<T: Real, const F: bool>(
    g: &impl Coords<T>,
    kern: &Radii<T>,
    t: usize,
    live: usize,
    q: [T; 3],
    a: f64,
    b: Option<f64>,
    acc: &mut Acc,
) -> bool {
    let d2 = d2_lanes::<T, F>(g, t, 0, live, q);
    let Some((w, first)) = kern.weights::<F, LANES>(d2) else { return false };
    for s in first..8 {
        for k in 0..LANES {
            acc[s][k] = fma::<f64, F>(a, w[s][k].into(), acc[s][k]);
        }
    }
    if let Some(b) = b {
        for s in first..8 {
            for k in 0..LANES {
                acc[8 + s][k] = fma::<f64, F>(b, w[s][k].into(), acc[8 + s][k]);
            }
        }
    }
    true
}

/// Taylor coefficients of `expm1(x) / x`: `EXPM1_Q[k] = 1 / (k + 1)!` (the AVX-512
/// kernel's series, `kernel512::expm1_small`).
pub(crate) const EXPM1_Q: [f64; 9] = [
    1.0,
    0.5,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5_040.0,
    1.0 / 40_320.0,
    1.0 / 362_880.0,
];

/// Lane sums in a fixed order.
#[inline(always)]
pub(crate) fn reduce(acc: &Acc) -> [f64; 16] {
    acc.map(|a| ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7])))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Worst relative error of `weights` against `f64::exp` over squared distances from 0
    /// to past the reach (8 per call); panics on a wrong zero pattern or `first`.
    fn worst_error(
        kern: &Kernel,
        eps: f64,
        weights: impl Fn([f64; LANES]) -> Option<([[f64; LANES]; 8], usize)>,
    ) -> f64 {
        let mut worst = 0.0f64;
        let n = 4000;
        for call in 0..n / LANES {
            let d2: [f64; LANES] = std::array::from_fn(|k| {
                let u = (call * LANES + k) as f64 / n as f64;
                // Near-zero, mid and beyond-reach distances mixed in one call.
                [u * u, u, 1.0 - u * 0.5, u * 1.05][k % 4] * kern.r2[kern.scales - 1]
            });
            let Some((w, first)) = weights(d2) else {
                assert!(d2.iter().all(|&d| d >= kern.r2[7]), "None with lanes in reach");
                continue;
            };
            for (s, &k) in SIGMA_MULTIPLES.iter().enumerate().take(kern.scales) {
                for l in 0..LANES {
                    let want =
                        if d2[l] < kern.r2[s] { (-d2[l] / (2.0 * (k * eps).powi(2))).exp() } else { 0.0 };
                    if s < first {
                        assert_eq!(want, 0.0, "scale {s} below first {first} is in reach");
                        continue;
                    }
                    if want == 0.0 {
                        assert_eq!(w[s][l], 0.0, "scale {s}: out of reach but {}", w[s][l]);
                    } else {
                        worst = worst.max((w[s][l] - want).abs() / want);
                    }
                }
            }
        }
        worst
    }

    #[test]
    fn weights_match_exp() {
        let eps = 0.013;
        for kern in [Kernel::new(eps), Kernel::truncated(eps, 3), Kernel::truncated(eps, 5)] {
            for (name, err) in [
                ("portable fused", worst_error(&kern, eps, |d2| kern.radii.weights::<true, LANES>(d2))),
                ("portable split", worst_error(&kern, eps, |d2| kern.radii.weights::<false, LANES>(d2))),
            ] {
                eprintln!("{} scales: {name} worst relative error {err:e}", kern.scales);
                assert!(err < 4e-15, "{} scales: {name} {err:e}", kern.scales);
            }
            #[cfg(target_arch = "x86_64")]
            {
                if crate::kernel256::available() {
                    // SAFETY: checked just above.
                    let simd =
                        worst_error(&kern, eps, |d2| unsafe { crate::kernel256::weights_lanes(&kern, d2) });
                    eprintln!("{} scales: AVX2 worst relative error {simd:e}", kern.scales);
                    assert!(simd < 4e-15, "{} scales: AVX2 {simd:e}", kern.scales);
                }
            }
            #[cfg(target_arch = "x86_64")]
            {
                if crate::kernel512::available() {
                    // SAFETY: checked just above.
                    let simd =
                        worst_error(&kern, eps, |d2| unsafe { crate::kernel512::weights_lanes(&kern, d2) });
                    eprintln!("{} scales: AVX-512 worst relative error {simd:e}", kern.scales);
                    assert!(simd < 4e-15, "{} scales: AVX-512 {simd:e}", kern.scales);
                }
            }
        }
    }

    #[test]
    fn avx2_weights_are_the_fused_portable_bits() {
        #[cfg(target_arch = "x86_64")]
        {
            if !crate::kernel256::available() {
                return;
            }
            let eps = 0.013;
            for kern in [Kernel::new(eps), Kernel::truncated(eps, 3), Kernel::truncated(eps, 5)] {
                for call in 0..2000 {
                    let d2: [f64; LANES] = std::array::from_fn(|k| {
                        let u = ((call * LANES + k) as f64 * 0.618_033_988_749_895).fract();
                        u * u * 1.1 * kern.r2[7]
                    });
                    let bits = |w: Option<([[f64; LANES]; 8], usize)>| {
                        w.map(|(w, f)| (w.map(|r| r.map(f64::to_bits)), f))
                    };
                    // SAFETY: checked above.
                    let simd = unsafe { crate::kernel256::weights_lanes(&kern, d2) };
                    assert_eq!(
                        bits(simd),
                        bits(kern.radii.weights::<true, LANES>(d2)),
                        "{} scales, {d2:?}",
                        kern.scales
                    );
                }
            }
        }
    }
}
