//! The Gaussian kernels of `kernel.rs` in explicit AVX-512F intrinsics (one `__m512d` per
//! 8 lanes), picked at run time by `is_x86_feature_detected!` (SPEC §3; the portable code
//! stays the definition).
//!
//! ```text
//! same operations, same order as kernel.rs:  d2 = (dx dx + dy dy) + dz dz
//! m = expm1_small(-(d2 c)), the chain of squarings and products in expm1 form,
//! w_s = d2 < r2_s ? 1 + m_s : 0 (masked add), acc += c w (mul, then add; never FMA)
//! ```
//!
//! Every operation is a correctly rounded IEEE `+`, `-` or `*` on the same operands as
//! the portable loop, so the results are bit-identical to it (tests compare both builds
//! through the thread-count and golden tests).

#![cfg(target_arch = "x86_64")]

use crate::exp::LANES;
use crate::grid::Grid;
use crate::kernel::{Kernel, Slab, FINE_SCALES};
use std::arch::x86_64::*;
use std::ops::Range;

/// Per-vertex accumulators in registers: numerators `0..8`, denominators `8..16`.
pub(crate) type Acc512 = [__m512d; 16];

/// True when the CPU runs this module's code.
pub(crate) fn available() -> bool {
    std::arch::is_x86_feature_detected!("avx512f")
}

#[inline]
#[target_feature(enable = "avx512f")]
pub(crate) fn zero_acc() -> Acc512 {
    [_mm512_setzero_pd(); 16]
}

/// Lane sums of each accumulator in the fixed order of `kernel::reduce`.
#[inline]
#[target_feature(enable = "avx512f")]
pub(crate) fn reduce512(acc: &Acc512) -> [f64; 16] {
    let mut lanes = [[0.0f64; LANES]; 16];
    for (l, a) in lanes.iter_mut().zip(acc) {
        // SAFETY: `l` holds 8 f64.
        unsafe { _mm512_storeu_pd(l.as_mut_ptr(), *a) };
    }
    crate::kernel::reduce(&lanes)
}

#[inline]
#[target_feature(enable = "avx512f")]
fn sq(a: __m512d) -> __m512d {
    _mm512_mul_pd(a, _mm512_add_pd(_mm512_set1_pd(2.0), a))
}

#[inline]
#[target_feature(enable = "avx512f")]
fn mul(a: __m512d, b: __m512d) -> __m512d {
    _mm512_add_pd(_mm512_add_pd(a, b), _mm512_mul_pd(a, b))
}

#[inline]
#[target_feature(enable = "avx512f")]
fn expm1_small(x: __m512d) -> __m512d {
    const C: [f64; 9] = [
        1.0 / 362_880.0,
        1.0 / 40_320.0,
        1.0 / 5_040.0,
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        0.5,
        1.0,
    ];
    let mut p = _mm512_set1_pd(C[0]);
    for &c in &C[1..] {
        p = _mm512_add_pd(_mm512_mul_pd(p, x), _mm512_set1_pd(c));
    }
    _mm512_mul_pd(p, x)
}

/// `Kernel::weights8` on `N` registers of squared distances at once (the symmetric
/// pass uses `N = 2`: two independent chains interleave, ~10 % less CPU time on igea and
/// nefertiti; the gathers use `N = 1`). A register whose lanes are all out of reach gets
/// zero weights, which add exact zeros; scales below the returned first one are zero in
/// every lane.
#[inline]
#[target_feature(enable = "avx512f")]
pub(crate) fn weights<const N: usize>(kern: &Kernel, d2: [__m512d; N]) -> Option<([[__m512d; N]; 8], usize)> {
    let mut lo = f64::INFINITY;
    for d in d2 {
        let m = _mm512_reduce_min_pd(d);
        lo = if m < lo { m } else { lo };
    }
    if lo >= kern.r2[7] {
        return None;
    }
    let one = _mm512_set1_pd(1.0);
    let mask = |s: usize, m: [__m512d; N]| -> [__m512d; N] {
        std::array::from_fn(|r| {
            let k = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(d2[r], _mm512_set1_pd(kern.r2[s]));
            _mm512_maskz_add_pd(k, one, m[r])
        })
    };
    let sq = |a: [__m512d; N]| -> [__m512d; N] { std::array::from_fn(|r| sq(a[r])) };
    let mul = |a: [__m512d; N], b: [__m512d; N]| -> [__m512d; N] { std::array::from_fn(|r| mul(a[r], b[r])) };
    let m: [__m512d; N] = std::array::from_fn(|r| {
        // -(d2 c) by flipping the sign bit (exact, like the portable negation).
        let prod = _mm512_mul_pd(d2[r], _mm512_set1_pd(kern.c_base));
        let arg =
            _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(prod), _mm512_set1_epi64(i64::MIN)));
        expm1_small(arg)
    });
    let z = [_mm512_setzero_pd(); N];
    let mut w = [z; 8];
    if kern.scales <= FINE_SCALES {
        // The short chain of Kernel::weights8 (same operations, same order).
        let m4 = sq(sq(m));
        let m32 = sq(sq(sq(m4)));
        let m36 = mul(m32, m4);
        w[2] = mask(2, m36);
        w[1] = mask(1, sq(m32));
        w[0] = mask(0, sq(sq(m36)));
        let first = kern.r2.iter().position(|&r2| lo < r2).unwrap_or(7);
        return Some((w, first));
    }
    let m2 = sq(m);
    let m4 = sq(m2);
    let m8 = sq(m4);
    let m9 = mul(m8, m);
    let m25 = mul(mul(sq(m8), m8), m);
    let m100 = sq(sq(m25));
    let m400 = sq(sq(m100));
    let m1600 = sq(sq(m400));
    w[7] = mask(7, m100);
    w[4] = mask(4, m400);
    w[1] = mask(1, m1600);
    if lo < kern.r2[6] && kern.scales > 3 {
        let m144 = sq(sq(sq(sq(m9))));
        w[6] = mask(6, m144);
        w[3] = mask(3, sq(sq(m144)));
    }
    if lo < kern.r2[5] {
        let m225 = mul(sq(sq(sq(m25))), m25);
        let m900 = sq(sq(m225));
        w[5] = mask(5, m225);
        w[2] = mask(2, m900);
        w[0] = mask(0, sq(sq(m900)));
    }
    let first = kern.r2.iter().position(|&r2| lo < r2).unwrap_or(7);
    Some((w, first))
}

/// Squared distances from `p` to sorted vertices `t..t + 8` of `g`; `inf` for lanes
/// `>= live`.
#[inline]
#[target_feature(enable = "avx512f")]
pub(crate) fn d2_lanes(g: &Grid, t: usize, live: usize, p: [f64; 3]) -> __m512d {
    // SAFETY: the grid arrays are padded with LANES entries past every sorted index.
    let (x, y, z) = unsafe {
        (
            _mm512_loadu_pd(g.xs.as_ptr().add(t)),
            _mm512_loadu_pd(g.ys.as_ptr().add(t)),
            _mm512_loadu_pd(g.zs.as_ptr().add(t)),
        )
    };
    let dx = _mm512_sub_pd(x, _mm512_set1_pd(p[0]));
    let dy = _mm512_sub_pd(y, _mm512_set1_pd(p[1]));
    let dz = _mm512_sub_pd(z, _mm512_set1_pd(p[2]));
    let d = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz));
    if live >= LANES {
        d
    } else {
        let keep: __mmask8 = ((1u32 << live) - 1) as u8;
        _mm512_mask_blend_pd(keep, _mm512_set1_pd(f64::INFINITY), d)
    }
}

/// `kernel::symmetric_run` in registers, two chunks of 8 at a time (independent chains
/// interleave).
#[inline]
#[target_feature(enable = "avx512f")]
pub(crate) fn symmetric_run(
    g: &Grid,
    kern: &Kernel,
    i: usize,
    range: Range<usize>,
    slab: &mut Slab,
    acc: &mut Acc512,
) {
    let (base, stride) = (slab.base, slab.stride);
    let buf = &mut *slab.data;
    let p = [g.xs[i], g.ys[i], g.zs[i]];
    let ci = _mm512_set1_pd(g.cs[i]);
    // Every chunk's lanes stay inside its stripe (the unsafe stores below rely on it).
    assert!(range.start >= base && range.end + LANES <= base + stride + 1 && buf.len() >= 16 * stride);
    let mut t = range.start;
    while t < range.end {
        if t + LANES < range.end {
            let d2a = d2_lanes(g, t, range.end - t, p);
            let d2b = d2_lanes(g, t + LANES, range.end - t - LANES, p);
            if let Some((w, first)) = weights(kern, [d2a, d2b]) {
                for h in 0..2 {
                    let th = t + h * LANES;
                    // SAFETY: as below.
                    let cj = unsafe { _mm512_loadu_pd(g.cs.as_ptr().add(th)) };
                    unsafe {
                        accumulate(buf, stride, th - base, first..kern.scales, &w.map(|x| x[h]), cj, ci, acc)
                    };
                }
            }
            t += 2 * LANES;
        } else {
            let d2 = d2_lanes(g, t, range.end - t, p);
            if let Some((w, first)) = weights(kern, [d2]) {
                // SAFETY: cs is padded; t + LANES <= base + stride (asserted above).
                let cj = unsafe { _mm512_loadu_pd(g.cs.as_ptr().add(t)) };
                unsafe {
                    accumulate(buf, stride, t - base, first..kern.scales, &w.map(|x| x[0]), cj, ci, acc)
                };
            }
            t += LANES;
        }
    }
}

/// Both sides of one chunk: the i-side lanes and the slab rows at offset `o`.
///
/// # Safety
/// `15 * stride + o + LANES <= buf.len()` and AVX-512F.
#[inline]
#[target_feature(enable = "avx512f")]
#[allow(clippy::too_many_arguments)]
unsafe fn accumulate(
    buf: &mut [f64],
    stride: usize,
    o: usize,
    scales: Range<usize>,
    w: &[__m512d; 8],
    cj: __m512d,
    ci: __m512d,
    acc: &mut Acc512,
) {
    for s in scales {
        let ws = w[s];
        acc[s] = _mm512_add_pd(acc[s], _mm512_mul_pd(cj, ws));
        acc[8 + s] = _mm512_add_pd(acc[8 + s], ws);
        let wn = _mm512_mul_pd(ci, ws);
        // SAFETY: by the contract.
        unsafe {
            let pn = buf.as_mut_ptr().add(s * stride + o);
            _mm512_storeu_pd(pn, _mm512_add_pd(_mm512_loadu_pd(pn), wn));
            let pd = buf.as_mut_ptr().add((8 + s) * stride + o);
            _mm512_storeu_pd(pd, _mm512_add_pd(_mm512_loadu_pd(pd), ws));
        }
    }
}

/// `kernel::gather_run` in registers.
#[inline]
#[target_feature(enable = "avx512f")]
pub(crate) fn gather_run(g: &Grid, kern: &Kernel, p: [f64; 3], range: Range<usize>, acc: &mut Acc512) {
    let mut t = range.start;
    while t < range.end {
        let d2 = d2_lanes(g, t, range.end - t, p);
        if let Some((w, first)) = weights(kern, [d2]) {
            // SAFETY: cs is padded with LANES entries.
            let cj = unsafe { _mm512_loadu_pd(g.cs.as_ptr().add(t)) };
            for s in first..kern.scales {
                acc[s] = _mm512_add_pd(acc[s], _mm512_mul_pd(cj, w[s][0]));
                acc[8 + s] = _mm512_add_pd(acc[8 + s], w[s][0]);
            }
        }
        t += LANES;
    }
}
