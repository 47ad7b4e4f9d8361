//! The Gaussian kernels of `kernel512.rs` in AVX2 + FMA intrinsics (two `__m256d` halves
//! per chunk of 8 lanes), picked at run time by `is_x86_feature_detected!` on CPUs without
//! AVX-512 (SPEC §3).
//!
//! ```text
//! every operation of kernel512.rs, lane for lane, in the same order:
//!   d2 = fma(dz, dz, fma(dy, dy, dx dx))            (dx = inf in masked lanes)
//!   m  = expm1_small(d2 (-c)), Estrin's scheme in FMA
//!   sq(a) = fma(a, a, a + a),  mul(a, b) = fma(a, b, a + b)        (expm1 form)
//!   w_s = (d2 < r2_s) & (1 + m_s),  or  (d2 < r2_s) & (w_t^2)^2     (plain tail)
//! a chunk of 8 lanes is two halves of 4; a half with no lane in reach is skipped, and
//! each half only computes and adds the scales some lane of it reaches
//! symmetric pass:  acc_i[s][half] += (c_j w, w) (fma);  block_j += (c_i w, w) (fma)
//! ```
//!
//! A skipped half or scale only leaves out exact zeros, and every lane sees the same
//! operations as in `kernel512.rs`, so the sums are the AVX-512 build's bit for bit (and
//! `kernel.rs`'s portable FMA reference's, which the tests compare bitwise). The i-side
//! lanes (16 sums x 8 lanes, twice the 16 ymm registers) live in an L1 array.

#![cfg(target_arch = "x86_64")]

use crate::grid::Grid;
use crate::kernel::{Kernel, Slab, BLOCK, FINE_SCALES, LANES, POW4_OF};
use crate::real::Real;
use std::arch::x86_64::*;
use std::ops::Range;

/// Per-vertex accumulators: numerators `0..8`, denominators `8..16`, each as two halves
/// (lanes `0..4`, `4..8`).
pub(crate) type Acc256 = [[__m256d; 2]; 16];

/// True when the CPU runs this module's code.
pub(crate) fn available() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

#[inline]
#[target_feature(enable = "avx2,fma")]
pub(crate) fn zero_acc() -> Acc256 {
    [[_mm256_setzero_pd(); 2]; 16]
}

/// Lane sums of each accumulator in the fixed order of `kernel::reduce`.
#[inline]
#[target_feature(enable = "avx2,fma")]
pub(crate) fn reduce256(acc: &Acc256) -> [f64; 16] {
    let mut lanes = [[0.0f64; LANES]; 16];
    for (l, a) in lanes.iter_mut().zip(acc) {
        // SAFETY: `l` holds 8 f64.
        unsafe {
            _mm256_storeu_pd(l.as_mut_ptr(), a[0]);
            _mm256_storeu_pd(l.as_mut_ptr().add(4), a[1]);
        }
    }
    crate::kernel::reduce(&lanes)
}

/// `(1 + a)^2 - 1 = a a + 2a` (one rounding).
#[inline]
#[target_feature(enable = "avx2,fma")]
fn sq(a: __m256d) -> __m256d {
    _mm256_fmadd_pd(a, a, _mm256_add_pd(a, a))
}

/// `(1 + a)(1 + b) - 1 = a b + (a + b)`.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn mul(a: __m256d, b: __m256d) -> __m256d {
    _mm256_fmadd_pd(a, b, _mm256_add_pd(a, b))
}

/// `real::series` on 4 lanes: `expm1(y)` from the coefficients `c` of `expm1(y) / y`,
/// the same Estrin scheme in FMA.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn series(y: __m256d, c: &[f64]) -> __m256d {
    let mut level = [_mm256_setzero_pd(); 16];
    let mut n = c.len().div_ceil(2);
    for k in 0..n {
        level[k] = if 2 * k + 1 < c.len() {
            _mm256_fmadd_pd(y, _mm256_set1_pd(c[2 * k + 1]), _mm256_set1_pd(c[2 * k]))
        } else {
            _mm256_set1_pd(c[2 * k])
        };
    }
    let mut power = _mm256_mul_pd(y, y);
    while n > 1 {
        let m = n.div_ceil(2);
        for k in 0..m {
            level[k] = if 2 * k + 1 < n {
                _mm256_fmadd_pd(power, level[2 * k + 1], level[2 * k])
            } else {
                level[2 * k]
            };
        }
        n = m;
        power = _mm256_mul_pd(power, power);
    }
    _mm256_mul_pd(y, level[0])
}

/// `kernel512::weights` on `N` halves of squared distances (all-ones lanes in the masks
/// for `d2 < r2_s`). `None` when no lane is within the reach; scales below the returned
/// first one are zero in every lane (and not computed).
#[inline]
#[target_feature(enable = "avx2,fma")]
pub(crate) fn weights<const N: usize>(kern: &Kernel, d2: [__m256d; N]) -> Option<([[__m256d; N]; 8], usize)> {
    let mut w = [[_mm256_setzero_pd(); N]; 8];
    let mut first = 8;
    if !weights_each(kern, d2, |s, x| (w[s], first) = (x, s)) {
        return None;
    }
    Some((w, first))
}

/// [`weights`] handed to `add(s, w_s)` one scale at a time as soon as it is known, from
/// the coarsest scale down to the first one with a lane in reach (few weights stay live);
/// false (and no call) when no lane is within the reach.
#[inline]
#[target_feature(enable = "avx2,fma")]
pub(crate) fn weights_each<const N: usize>(
    kern: &Kernel,
    d2: [__m256d; N],
    mut add: impl FnMut(usize, [__m256d; N]),
) -> bool {
    let within = |s: usize| -> [__m256d; N] {
        std::array::from_fn(|r| _mm256_cmp_pd::<_CMP_LT_OQ>(d2[r], _mm256_set1_pd(kern.r2[s])))
    };
    let any = |k: &[__m256d; N]| k.iter().fold(0, |a, &b| a | _mm256_movemask_pd(b)) != 0;
    let k7 = within(7);
    if !any(&k7) {
        return false;
    }
    let one = _mm256_set1_pd(1.0);
    let open = |k: [__m256d; N], m: [__m256d; N]| -> [__m256d; N] {
        std::array::from_fn(|r| _mm256_and_pd(k[r], _mm256_add_pd(one, m[r])))
    };
    let pow4 = |k: [__m256d; N], w: [__m256d; N]| -> [__m256d; N] {
        std::array::from_fn(|r| {
            let h = _mm256_mul_pd(w[r], w[r]);
            _mm256_and_pd(k[r], _mm256_mul_pd(h, h))
        })
    };
    let sq = |a: [__m256d; N]| -> [__m256d; N] { std::array::from_fn(|r| sq(a[r])) };
    let mul = |a: [__m256d; N], b: [__m256d; N]| -> [__m256d; N] { std::array::from_fn(|r| mul(a[r], b[r])) };
    let arg = |c: f64| -> [__m256d; N] { std::array::from_fn(|r| _mm256_mul_pd(d2[r], _mm256_set1_pd(-c))) };
    if kern.scales <= FINE_SCALES {
        let m = arg(kern.c25).map(|y| series(y, f64::SHORT));
        let m4 = sq(sq(m));
        let m32 = sq(sq(sq(m4)));
        let (k1, k0) = (within(1), within(0));
        let w2 = open(within(2), mul(m32, m4));
        add(2, w2);
        if any(&k1) {
            add(1, open(k1, sq(m32)));
            if any(&k0) {
                add(0, pow4(k0, w2));
            }
        }
        return true;
    }
    // B^25 and B^36 from their own series, then squarings (kernel::Kernel::weights): the
    // dependency chain to scale 12 eps is about 40 cycles instead of 80, and throughput is
    // bound by how many chains the out-of-order window holds.
    let p25 = arg(kern.c25).map(|y| series(y, f64::HALF));
    let p100 = sq(sq(p25));
    let mut w = [[_mm256_setzero_pd(); N]; 8];
    w[7] = open(k7, p100);
    add(7, w[7]);
    let k6 = within(6);
    if !any(&k6) {
        return true;
    }
    w[6] = open(k6, sq(sq(arg(kern.c36).map(|y| series(y, f64::HALF)))));
    add(6, w[6]);
    let k5 = within(5);
    if !any(&k5) {
        return true;
    }
    w[5] = open(k5, mul(sq(p100), p25));
    add(5, w[5]);
    // Scales 4 ..= 0 are plain fourth powers of 7, 6, 5, 4, 2 (POW4_OF).
    for s in (0..5).rev() {
        let k = within(s);
        if !any(&k) {
            return true;
        }
        w[s] = pow4(k, w[POW4_OF[s]]);
        add(s, w[s]);
    }
    true
}

/// All-ones in the lanes `k` of a half with `lo <= k < hi`.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn lane_mask(lo: i64, hi: i64) -> __m256d {
    let idx = _mm256_set_epi64x(3, 2, 1, 0);
    let ge_lo = _mm256_cmpgt_epi64(idx, _mm256_set1_epi64x(lo - 1));
    let lt_hi = _mm256_cmpgt_epi64(_mm256_set1_epi64x(hi), idx);
    _mm256_castsi256_pd(_mm256_and_si256(ge_lo, lt_hi))
}

/// Squared distances from `p` to sorted vertices `t..t + 4` of `g`; `inf` in the lanes
/// `k` outside `lo <= k < hi` (`lo <= 0` and `hi >= 4`: every lane is kept).
#[inline]
#[target_feature(enable = "avx2,fma")]
pub(crate) fn d2_half(g: &Grid, t: usize, lo: i64, hi: i64, p: [f64; 3]) -> __m256d {
    // SAFETY: the grid arrays are padded with LANES entries past every sorted index.
    let (x, y, z) = unsafe {
        (
            _mm256_loadu_pd(g.xs.as_ptr().add(t)),
            _mm256_loadu_pd(g.ys.as_ptr().add(t)),
            _mm256_loadu_pd(g.zs.as_ptr().add(t)),
        )
    };
    let mut dx = _mm256_sub_pd(x, _mm256_set1_pd(p[0]));
    if lo > 0 || hi < 4 {
        dx = _mm256_blendv_pd(_mm256_set1_pd(f64::INFINITY), dx, lane_mask(lo, hi));
    }
    let dy = _mm256_sub_pd(y, _mm256_set1_pd(p[1]));
    let dz = _mm256_sub_pd(z, _mm256_set1_pd(p[2]));
    _mm256_fmadd_pd(dz, dz, _mm256_fmadd_pd(dy, dy, _mm256_mul_pd(dx, dx)))
}

/// True when some lane of `d2` is within the reach (scale 7's radius).
#[inline]
#[target_feature(enable = "avx2,fma")]
pub(crate) fn reaches(kern: &Kernel, d2: __m256d) -> bool {
    _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(d2, _mm256_set1_pd(kern.r2[7]))) != 0
}

/// `kernel512::symmetric_run` in halves of 4 lanes: the halves of a chunk of 8 that reach
/// some lane go through [`weights`] together (or the one alone), their i-side sums into
/// their half of `acc`, their j-side sums into their half of the chunk's slab block.
#[inline]
#[target_feature(enable = "avx2,fma")]
pub(crate) fn symmetric_run(
    g: &Grid,
    kern: &Kernel,
    i: usize,
    range: Range<usize>,
    slab: &mut Slab,
    acc: &mut Acc256,
) {
    if range.is_empty() {
        return;
    }
    let base = slab.base;
    let buf = &mut *slab.data;
    let p = [g.xs[i], g.ys[i], g.zs[i]];
    let ci = _mm256_set1_pd(g.cs[i]);
    let mut t = range.start / LANES * LANES;
    // Every chunk's block lies in the slab (the unsafe accesses below rely on it).
    assert!(t >= base && (range.end - 1 - base) / LANES * BLOCK + BLOCK <= buf.len());
    let (start, end) = (range.start as i64, range.end as i64);
    let scales = kern.scales;
    while t < range.end {
        let at = |h: usize| (t + 4 * h) as i64;
        // Only a run's first and last chunk mask lanes: the others skip the lane tests.
        let d2 = if t >= range.start && t + LANES <= range.end {
            [0, 1].map(|h| d2_half(g, t + 4 * h, 0, 4, p))
        } else {
            [0, 1].map(|h| d2_half(g, t + 4 * h, start - at(h), end - at(h), p))
        };
        let live = [reaches(kern, d2[0]), reaches(kern, d2[1])];
        // SAFETY: cs is padded with LANES entries; the block is in the slab (asserted
        // above).
        unsafe {
            let block = buf.as_mut_ptr().add((t - base) * 16);
            let cj = |h: usize| _mm256_loadu_pd(g.cs.as_ptr().add(t + 4 * h));
            match live {
                [true, true] => {
                    let c = [cj(0), cj(1)];
                    weights_each(kern, d2, |s, w| {
                        if s < scales {
                            accumulate(block, s, w[0], c[0], ci, acc, 0);
                            accumulate(block.add(4), s, w[1], c[1], ci, acc, 1);
                        }
                    });
                }
                [true, false] | [false, true] => {
                    let h = live[1] as usize;
                    let c = cj(h);
                    weights_each(kern, [d2[h]], |s, w| {
                        if s < scales {
                            accumulate(block.add(4 * h), s, w[0], c, ci, acc, h);
                        }
                    });
                }
                [false, false] => {}
            }
        }
        t += LANES;
    }
}

/// Both sides of one half, scale `s`: the i-side half `h` of `acc` and the slab
/// half-block at `block` (rows of `LANES`, the half's 4 values at the start of each row).
///
/// # Safety
/// `block` points into a `BLOCK`-value block at lane offset `4 h`; AVX2 and FMA.
#[inline]
#[target_feature(enable = "avx2,fma")]
pub(crate) unsafe fn accumulate(
    block: *mut f64,
    s: usize,
    w: __m256d,
    cj: __m256d,
    ci: __m256d,
    acc: &mut Acc256,
    h: usize,
) {
    acc[s][h] = _mm256_fmadd_pd(cj, w, acc[s][h]);
    acc[8 + s][h] = _mm256_add_pd(acc[8 + s][h], w);
    // SAFETY: by the contract.
    unsafe {
        let pn = block.add(s * LANES);
        _mm256_storeu_pd(pn, _mm256_fmadd_pd(ci, w, _mm256_loadu_pd(pn)));
        let pd = block.add((8 + s) * LANES);
        _mm256_storeu_pd(pd, _mm256_add_pd(_mm256_loadu_pd(pd), w));
    }
}

/// `kernel512::gather_run` in halves (lanes from `range.start`).
#[inline]
#[target_feature(enable = "avx2,fma")]
pub(crate) fn gather_run(g: &Grid, kern: &Kernel, p: [f64; 3], range: Range<usize>, acc: &mut Acc256) {
    let mut t = range.start;
    while t < range.end {
        for (h, th) in [t, t + 4].into_iter().enumerate() {
            if th >= range.end {
                break;
            }
            let d2 = d2_half(g, th, 0, (range.end - th) as i64, p);
            // SAFETY: cs is padded with LANES entries.
            let cj = unsafe { _mm256_loadu_pd(g.cs.as_ptr().add(th)) };
            weights_each(kern, [d2], |s, w| {
                if s < kern.scales {
                    acc[s][h] = _mm256_fmadd_pd(cj, w[0], acc[s][h]);
                    acc[8 + s][h] = _mm256_add_pd(acc[8 + s][h], w[0]);
                }
            });
        }
        t += LANES;
    }
}

/// [`weights`] on one chunk of 8 in arrays (for the tests).
#[cfg(test)]
#[target_feature(enable = "avx2,fma")]
pub(crate) fn weights_lanes(kern: &Kernel, d2: [f64; LANES]) -> Option<([[f64; LANES]; 8], usize)> {
    // SAFETY: d2 holds 8 f64.
    let halves = unsafe { [_mm256_loadu_pd(d2.as_ptr()), _mm256_loadu_pd(d2.as_ptr().add(4))] };
    let (w, first) = weights(kern, halves)?;
    let mut out = [[0.0; LANES]; 8];
    for (o, x) in out.iter_mut().zip(w) {
        // SAFETY: o holds 8 f64.
        unsafe {
            _mm256_storeu_pd(o.as_mut_ptr(), x[0]);
            _mm256_storeu_pd(o.as_mut_ptr().add(4), x[1]);
        }
    }
    Some((out, first))
}

/// Adds one delta source at `q` (numerator coefficient `a`, denominator coefficient `b`
/// for a full source) to the lanes of sorted targets `t..t + live` (`delta.rs`); returns
/// whether it reached a lane. The halves out of reach and the scales below the first
/// reached one add exact zeros and are skipped.
#[inline]
#[target_feature(enable = "avx2,fma")]
#[allow(clippy::too_many_arguments)]
pub(crate) fn delta_source(
    g: &Grid,
    kern: &Kernel,
    t: usize,
    live: usize,
    q: [f64; 3],
    a: f64,
    b: Option<f64>,
    acc: &mut Acc256,
) -> bool {
    let d2 = [0, 1].map(|h| d2_half(g, t + 4 * h, 0, live as i64 - 4 * h as i64, q));
    let add = |acc: &mut Acc256, w: &[__m256d; 8], first: usize, h: usize| {
        let av = _mm256_set1_pd(a);
        for s in first..8 {
            acc[s][h] = _mm256_fmadd_pd(av, w[s], acc[s][h]);
        }
        if let Some(b) = b {
            let bv = _mm256_set1_pd(b);
            for s in first..8 {
                acc[8 + s][h] = _mm256_fmadd_pd(bv, w[s], acc[8 + s][h]);
            }
        }
    };
    match [reaches(kern, d2[0]), reaches(kern, d2[1])] {
        [true, true] => {
            let Some((w, first)) = weights(kern, d2) else { return false };
            for h in 0..2 {
                add(acc, &w.map(|x| x[h]), first, h);
            }
            true
        }
        [true, false] | [false, true] => {
            let h = reaches(kern, d2[1]) as usize;
            let Some((w, first)) = weights(kern, [d2[h]]) else { return false };
            add(acc, &w.map(|x| x[0]), first, h);
            true
        }
        [false, false] => false,
    }
}
