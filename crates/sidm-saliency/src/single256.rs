//! The single-precision kernels (`single.rs`; the portable ones are `kernel.rs`'s in f32)
//! in AVX2 + FMA intrinsics: a chunk of 8 sorted vertices is one `__m256`. Every lane
//! sees the operations of the fused portable kernels in the same order, so the sums are
//! their bits (tested).

#![cfg(target_arch = "x86_64")]

use crate::kernel::{Slab, BLOCK, FINE_SCALES, LANES, POW4_OF};
use crate::kernel256::{accumulate, Acc256};
use crate::real::Real;
use crate::single::{Kernel32, Lanes32};
use std::arch::x86_64::*;
use std::ops::Range;

/// The two f64 halves (lanes `0..4`, `4..8`) of 8 f32 weights (exact conversions).
#[inline]
#[target_feature(enable = "avx2,fma")]
fn halves(w: __m256) -> [__m256d; 2] {
    [_mm256_cvtps_pd(_mm256_castps256_ps128(w)), _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(w))]
}

/// The f64 values of sorted vertices `t..t + 8` as two halves.
///
/// # Safety
/// `cs` holds 8 values from `t`.
#[inline]
#[target_feature(enable = "avx2,fma")]
unsafe fn values(cs: &[f64], t: usize) -> [__m256d; 2] {
    // SAFETY: by the contract.
    unsafe { [_mm256_loadu_pd(cs.as_ptr().add(t)), _mm256_loadu_pd(cs.as_ptr().add(t + 4))] }
}

/// `real::series` on 8 f32 lanes.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn series(y: __m256, c: &[f32]) -> __m256 {
    let mut level = [_mm256_setzero_ps(); 16];
    let mut n = c.len().div_ceil(2);
    for k in 0..n {
        level[k] = if 2 * k + 1 < c.len() {
            _mm256_fmadd_ps(y, _mm256_set1_ps(c[2 * k + 1]), _mm256_set1_ps(c[2 * k]))
        } else {
            _mm256_set1_ps(c[2 * k])
        };
    }
    let mut power = _mm256_mul_ps(y, y);
    while n > 1 {
        let m = n.div_ceil(2);
        for k in 0..m {
            level[k] = if 2 * k + 1 < n {
                _mm256_fmadd_ps(power, level[2 * k + 1], level[2 * k])
            } else {
                level[2 * k]
            };
        }
        n = m;
        power = _mm256_mul_ps(power, power);
    }
    _mm256_mul_ps(y, level[0])
}

/// `kernel::Radii::weights` in f32 on 8 lanes, handed to `add(s, w_s)` one scale at a time
/// from the coarsest down to the first with a lane in reach; false when none is.
#[inline]
#[target_feature(enable = "avx2,fma")]
pub(crate) fn weights_each(kern: &Kernel32, d2: __m256, mut add: impl FnMut(usize, __m256)) -> bool {
    let within = |s: usize| _mm256_cmp_ps::<_CMP_LT_OQ>(d2, _mm256_set1_ps(kern.r2[s]));
    let any = |k: __m256| _mm256_movemask_ps(k) != 0;
    let k7 = within(7);
    if !any(k7) {
        return false;
    }
    let one = _mm256_set1_ps(1.0);
    let open = |k: __m256, m: __m256| _mm256_and_ps(k, _mm256_add_ps(one, m));
    let pow4 = |k: __m256, w: __m256| {
        let h = _mm256_mul_ps(w, w);
        _mm256_and_ps(k, _mm256_mul_ps(h, h))
    };
    let sq = |a: __m256| _mm256_fmadd_ps(a, a, _mm256_add_ps(a, a));
    let mul = |a: __m256, b: __m256| _mm256_fmadd_ps(a, b, _mm256_add_ps(a, b));
    let arg = |c: f32| _mm256_mul_ps(d2, _mm256_set1_ps(-c));
    if kern.scales <= FINE_SCALES {
        let m = series(arg(kern.c25), f32::SHORT);
        let m4 = sq(sq(m));
        let m32 = sq(sq(sq(m4)));
        let (k1, k0) = (within(1), within(0));
        let w2 = open(within(2), mul(m32, m4));
        add(2, w2);
        if any(k1) {
            add(1, open(k1, sq(m32)));
            if any(k0) {
                add(0, pow4(k0, w2));
            }
        }
        return true;
    }
    let p25 = series(arg(kern.c25), f32::HALF);
    let p100 = sq(sq(p25));
    let mut w = [_mm256_setzero_ps(); 8];
    w[7] = open(k7, p100);
    add(7, w[7]);
    let k6 = within(6);
    if !any(k6) {
        return true;
    }
    w[6] = open(k6, sq(sq(series(arg(kern.c36), f32::HALF))));
    add(6, w[6]);
    let k5 = within(5);
    if !any(k5) {
        return true;
    }
    w[5] = open(k5, mul(sq(p100), p25));
    add(5, w[5]);
    for s in (0..5).rev() {
        let k = within(s);
        if !any(k) {
            return true;
        }
        w[s] = pow4(k, w[POW4_OF[s]]);
        add(s, w[s]);
    }
    true
}

/// All-ones in the lanes `k` with `lo <= k < hi`.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn lane_mask(lo: i32, hi: i32) -> __m256 {
    let idx = _mm256_set_epi32(7, 6, 5, 4, 3, 2, 1, 0);
    let ge_lo = _mm256_cmpgt_epi32(idx, _mm256_set1_epi32(lo - 1));
    let lt_hi = _mm256_cmpgt_epi32(_mm256_set1_epi32(hi), idx);
    _mm256_castsi256_ps(_mm256_and_si256(ge_lo, lt_hi))
}

/// Squared distances (eps^2) from `p` to sorted vertices `t..t + 8`; `inf` outside lanes
/// `lo..hi` (`kernel::d2_lanes`).
#[inline]
#[target_feature(enable = "avx2,fma")]
fn d2_chunk(l: &Lanes32, t: usize, lo: i64, hi: i64, p: [f32; 3]) -> __m256 {
    // SAFETY: the lanes are padded with LANES entries past every sorted index.
    let (x, y, z) = unsafe {
        (
            _mm256_loadu_ps(l.xs.as_ptr().add(t)),
            _mm256_loadu_ps(l.ys.as_ptr().add(t)),
            _mm256_loadu_ps(l.zs.as_ptr().add(t)),
        )
    };
    let dx = _mm256_sub_ps(x, _mm256_set1_ps(p[0]));
    let dy = _mm256_sub_ps(y, _mm256_set1_ps(p[1]));
    let dz = _mm256_sub_ps(z, _mm256_set1_ps(p[2]));
    let d = _mm256_fmadd_ps(dz, dz, _mm256_fmadd_ps(dy, dy, _mm256_mul_ps(dx, dx)));
    if lo > 0 || hi < LANES as i64 {
        let (lo, hi) = (lo.clamp(0, 8) as i32, hi.clamp(0, 8) as i32);
        _mm256_blendv_ps(_mm256_set1_ps(f32::INFINITY), d, lane_mask(lo, hi))
    } else {
        d
    }
}

/// `kernel::symmetric_run` with f32 weights (8 lanes a register), the sums in f64 as in
/// `kernel256::symmetric_run`.
#[inline]
#[target_feature(enable = "avx2,fma")]
pub(crate) fn symmetric_run(
    l: &Lanes32,
    kern: &Kernel32,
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
    let p = [l.xs[i], l.ys[i], l.zs[i]];
    let ci = _mm256_set1_pd(l.cs[i]);
    let mut t = range.start / LANES * LANES;
    // Every chunk's block lies in the slab (the unsafe accesses below rely on it).
    assert!(t >= base && (range.end - 1 - base) / LANES * BLOCK + BLOCK <= buf.len());
    let (start, end) = (range.start as i64, range.end as i64);
    let scales = kern.scales;
    while t < range.end {
        // Only a run's first and last chunk mask lanes: the others skip the lane tests.
        let d2 = if t >= range.start && t + LANES <= range.end {
            d2_chunk(l, t, 0, LANES as i64, p)
        } else {
            d2_chunk(l, t, start - t as i64, end - t as i64, p)
        };
        // SAFETY: cs is padded with LANES entries; the block is in the slab.
        unsafe {
            let block = buf.as_mut_ptr().add((t - base) * 16);
            let cj = values(&l.cs, t);
            weights_each(kern, d2, |s, w| {
                if s < scales {
                    let w = halves(w);
                    accumulate(block, s, w[0], cj[0], ci, acc, 0);
                    accumulate(block.add(4), s, w[1], cj[1], ci, acc, 1);
                }
            });
        }
        t += LANES;
    }
}

/// `kernel::gather_run` with f32 weights, the sums in f64.
#[inline]
#[target_feature(enable = "avx2,fma")]
pub(crate) fn gather_run(l: &Lanes32, kern: &Kernel32, p: [f32; 3], range: Range<usize>, acc: &mut Acc256) {
    let mut t = range.start;
    while t < range.end {
        let d2 = d2_chunk(l, t, 0, (range.end - t) as i64, p);
        // SAFETY: cs is padded with LANES entries.
        let cj = unsafe { values(&l.cs, t) };
        weights_each(kern, d2, |s, w| {
            if s < kern.scales {
                for (h, w) in halves(w).into_iter().enumerate() {
                    acc[s][h] = _mm256_fmadd_pd(cj[h], w, acc[s][h]);
                    acc[8 + s][h] = _mm256_add_pd(acc[8 + s][h], w);
                }
            }
        });
        t += LANES;
    }
}

/// `kernel::source_lanes` with f32 weights, the sums in f64.
#[inline]
#[target_feature(enable = "avx2,fma")]
#[allow(clippy::too_many_arguments)]
pub(crate) fn source_lanes(
    l: &Lanes32,
    kern: &Kernel32,
    t: usize,
    live: usize,
    q: [f32; 3],
    a: f64,
    b: Option<f64>,
    acc: &mut Acc256,
) -> bool {
    let d2 = d2_chunk(l, t, 0, live as i64, q);
    let (av, bv) = (_mm256_set1_pd(a), _mm256_set1_pd(b.unwrap_or(0.0)));
    weights_each(kern, d2, |s, w| {
        for (h, w) in halves(w).into_iter().enumerate() {
            acc[s][h] = _mm256_fmadd_pd(av, w, acc[s][h]);
            if b.is_some() {
                acc[8 + s][h] = _mm256_fmadd_pd(bv, w, acc[8 + s][h]);
            }
        }
    })
}

/// [`weights_each`] collected into arrays (for the tests).
#[cfg(test)]
#[target_feature(enable = "avx2,fma")]
pub(crate) fn weights_lanes(kern: &Kernel32, d2: [f32; LANES]) -> Option<([[f32; LANES]; 8], usize)> {
    // SAFETY: d2 holds 8 f32.
    let v = unsafe { _mm256_loadu_ps(d2.as_ptr()) };
    let mut out = [[0.0f32; LANES]; 8];
    let mut first = 8;
    let hit = weights_each(kern, v, |s, w| {
        // SAFETY: out[s] holds 8 f32.
        unsafe { _mm256_storeu_ps(out[s].as_mut_ptr(), w) };
        first = s;
    });
    hit.then_some((out, first))
}
