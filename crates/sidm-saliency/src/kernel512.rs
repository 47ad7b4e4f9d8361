//! The Gaussian kernels of `kernel.rs` in explicit AVX-512F intrinsics (one `__m512d` per
//! 8 lanes), picked at run time by `is_x86_feature_detected!` (SPEC §3; the portable code
//! stays the definition).
//!
//! ```text
//! the same series and chain as kernel.rs, in FMA:
//!   d2 = fma(dz, dz, fma(dy, dy, dx dx))           (dx = inf in masked lanes)
//!   m  = expm1_small(d2 (-c)), Estrin's scheme      (depth 5)
//!   sq(a) = fma(a, a, a + a),  mul(a, b) = fma(a, b, a + b)        (expm1 form)
//!   masks k_s = d2 < r2_s, from s = 7 down; stop at the first empty one (first scale)
//!   w_s = k_s ? 1 + m_s : 0  (masked add), or (w_t^2)^2 masked (plain tail)
//! symmetric pass, per chunk pair (aligned, one 1 KB slab block each):
//!   acc_i += (c_j w, w) (fma);  block_j += (c_i w, w) (fma, aligned load/store)
//! ```
//!
//! FMA rounds once where the portable code rounds twice, so the results equal the
//! portable (and AVX2) build's to rounding (~1e-15 relative; the tests bound it by 1e-13),
//! not bitwise. Each build is deterministic and independent of the thread count, and
//! the full pass and the delta updates (`delta.rs`) use the same [`weights`].

#![cfg(target_arch = "x86_64")]

use crate::grid::Grid;
use crate::kernel::LANES;
use crate::kernel::{Kernel, Slab, BLOCK, EXPM1_Q, FINE_SCALES, POW4_OF};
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

/// `(1 + a)^2 - 1 = a a + 2a` (one rounding).
#[inline]
#[target_feature(enable = "avx512f")]
fn sq(a: __m512d) -> __m512d {
    _mm512_fmadd_pd(a, a, _mm512_add_pd(a, a))
}

/// `(1 + a)(1 + b) - 1 = a b + (a + b)`.
#[inline]
#[target_feature(enable = "avx512f")]
fn mul(a: __m512d, b: __m512d) -> __m512d {
    _mm512_fmadd_pd(a, b, _mm512_add_pd(a, b))
}

/// `kernel::expm1_small`: the same Taylor polynomial, Estrin's scheme in FMA (depth 5
/// instead of 9 dependent steps).
#[inline]
#[target_feature(enable = "avx512f")]
fn expm1_small(x: __m512d, short: bool) -> __m512d {
    let c = _mm512_set1_pd;
    let f = |a, b, d| _mm512_fmadd_pd(a, b, d);
    let x2 = _mm512_mul_pd(x, x);
    let x4 = _mm512_mul_pd(x2, x2);
    let a0 = f(x, c(EXPM1_Q[1]), c(EXPM1_Q[0]));
    let a1 = f(x, c(EXPM1_Q[3]), c(EXPM1_Q[2]));
    let a2 = f(x, c(EXPM1_Q[5]), c(EXPM1_Q[4]));
    let b0 = f(x2, a1, a0);
    let q = if short {
        let a3 = f(x, c(EXPM1_Q[7]), c(EXPM1_Q[6]));
        let q = f(x4, f(x2, a3, a2), b0);
        f(_mm512_mul_pd(x4, x4), c(EXPM1_Q[8]), q)
    } else {
        f(x4, f(x2, c(EXPM1_Q[6]), a2), b0)
    };
    _mm512_mul_pd(x, q)
}

/// `Kernel::weights` on `N` registers of squared distances at once (the symmetric
/// pass uses `N = 2`: two independent chains interleave; the gathers use `N = 1`). A
/// register whose lanes are all out of reach gets zero weights, which add exact zeros;
/// scales below the returned first one are zero in every lane.
#[inline]
#[target_feature(enable = "avx512f")]
pub(crate) fn weights<const N: usize>(kern: &Kernel, d2: [__m512d; N]) -> Option<([[__m512d; N]; 8], usize)> {
    // Lanes within radius s, and whether any is (the radii grow with s, so the tests go
    // from the coarsest scale down and stop at the first empty one).
    let k7 = within(kern, &d2, 7);
    if !any(&k7) {
        return None;
    }
    let short = kern.scales <= FINE_SCALES;
    // -(d2 c) as d2 (-c): the same value (negation is exact).
    let m: [__m512d; N] =
        std::array::from_fn(|r| expm1_small(_mm512_mul_pd(d2[r], _mm512_set1_pd(-kern.c_base)), short));
    let m4 = sq_n(sq_n(m));
    Some(if short { short_chain(kern, &d2, m4) } else { long_chain(kern, &d2, k7, m, m4) })
}

/// The short chain of `Kernel::weights` (radii 3..8 equal radius 2), from `m4 = B^4 - 1`.
#[inline]
#[target_feature(enable = "avx512f")]
fn short_chain<const N: usize>(
    kern: &Kernel,
    d2: &[__m512d; N],
    m4: [__m512d; N],
) -> ([[__m512d; N]; 8], usize) {
    let mut w = [[_mm512_setzero_pd(); N]; 8];
    let m32 = sq_n(sq_n(sq_n(m4)));
    let (k2, k1, k0) = (within(kern, d2, 2), within(kern, d2, 1), within(kern, d2, 0));
    w[2] = open(k2, mul_n(m32, m4));
    w[1] = open(k1, sq_n(m32));
    w[0] = pow4(k0, w[2]);
    let first = if any(&k0) {
        0
    } else if any(&k1) {
        1
    } else {
        2
    };
    (w, first)
}

/// The long chain of `Kernel::weights`: scales 7, 6, 5 from powers of `m = B - 1`, scales
/// 4 ..= 0 as fourth powers of 7, 6, 5, 4, 2 (`POW4_OF`), down to the first scale with a
/// lane in reach.
#[inline]
#[target_feature(enable = "avx512f")]
fn long_chain<const N: usize>(
    kern: &Kernel,
    d2: &[__m512d; N],
    k7: [__mmask8; N],
    m: [__m512d; N],
    m4: [__m512d; N],
) -> ([[__m512d; N]; 8], usize) {
    let mut w = [[_mm512_setzero_pd(); N]; 8];
    let m8 = sq_n(m4);
    let m16 = sq_n(m8);
    let m25 = mul_n(mul_n(m16, m8), m);
    let m100 = sq_n(sq_n(m25));
    w[7] = open(k7, m100);
    let k6 = within(kern, d2, 6);
    if !any(&k6) {
        return (w, 7);
    }
    w[6] = open(k6, sq_n(sq_n(mul_n(sq_n(m16), m4))));
    let k5 = within(kern, d2, 5);
    if !any(&k5) {
        return (w, 6);
    }
    w[5] = open(k5, mul_n(sq_n(m100), m25));
    for s in (0..5).rev() {
        let k = within(kern, d2, s);
        if !any(&k) {
            return (w, s + 1);
        }
        w[s] = pow4(k, w[POW4_OF[s]]);
    }
    (w, 0)
}

/// Lanes with `d2 < r2_s`.
#[inline]
#[target_feature(enable = "avx512f")]
fn within<const N: usize>(kern: &Kernel, d2: &[__m512d; N], s: usize) -> [__mmask8; N] {
    std::array::from_fn(|r| _mm512_cmp_pd_mask::<_CMP_LT_OQ>(d2[r], _mm512_set1_pd(kern.r2[s])))
}

/// True when some lane of some register is set.
#[inline]
fn any<const N: usize>(k: &[__mmask8; N]) -> bool {
    k.iter().fold(0u8, |a, &b| a | b) != 0
}

/// `w_s = 1 + m` inside radius s, else 0.
#[inline]
#[target_feature(enable = "avx512f")]
fn open<const N: usize>(k: [__mmask8; N], m: [__m512d; N]) -> [__m512d; N] {
    let one = _mm512_set1_pd(1.0);
    std::array::from_fn(|r| _mm512_maskz_add_pd(k[r], one, m[r]))
}

/// `w_s = (w_t^2)^2` inside radius s (< radius t, so w_t's zeros stay zeros), else 0.
#[inline]
#[target_feature(enable = "avx512f")]
fn pow4<const N: usize>(k: [__mmask8; N], w: [__m512d; N]) -> [__m512d; N] {
    std::array::from_fn(|r| {
        let h = _mm512_mul_pd(w[r], w[r]);
        _mm512_maskz_mul_pd(k[r], h, h)
    })
}

/// [`sq`] on each register.
#[inline]
#[target_feature(enable = "avx512f")]
fn sq_n<const N: usize>(a: [__m512d; N]) -> [__m512d; N] {
    std::array::from_fn(|r| sq(a[r]))
}

/// [`mul`] on each pair of registers.
#[inline]
#[target_feature(enable = "avx512f")]
fn mul_n<const N: usize>(a: [__m512d; N], b: [__m512d; N]) -> [__m512d; N] {
    std::array::from_fn(|r| mul(a[r], b[r]))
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
    let d = _mm512_fmadd_pd(dz, dz, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dx, dx)));
    if live >= LANES {
        d
    } else {
        let keep: __mmask8 = ((1u32 << live) - 1) as u8;
        _mm512_mask_blend_pd(keep, _mm512_set1_pd(f64::INFINITY), d)
    }
}

/// `kernel::symmetric_run` in registers, two chunks of 8 at a time (independent chains
/// interleave). Chunks are aligned to `LANES` (lanes before `range.start` are masked), so
/// each is one slab block.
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
    if range.is_empty() {
        return;
    }
    let base = slab.base;
    let buf = &mut *slab.data;
    let p = [g.xs[i], g.ys[i], g.zs[i]];
    let ci = _mm512_set1_pd(g.cs[i]);
    let mut t = range.start / LANES * LANES;
    // Every chunk's block lies in the slab (the unsafe accesses below rely on it).
    assert!(t >= base && (range.end - 1 - base) / LANES * BLOCK + BLOCK <= buf.len());
    let keep = |t: usize| -> __mmask8 {
        let lo = range.start.saturating_sub(t).min(LANES);
        let hi = (range.end - t).min(LANES);
        (((1u32 << hi) - 1) & !((1u32 << lo) - 1)) as u8
    };
    while t < range.end {
        if t + LANES < range.end {
            let d2a = d2_masked(g, t, keep(t), p);
            let d2b = d2_masked(g, t + LANES, keep(t + LANES), p);
            if let Some((w, first)) = weights(kern, [d2a, d2b]) {
                for h in 0..2 {
                    let th = t + h * LANES;
                    // SAFETY: as below.
                    unsafe {
                        let cj = _mm512_loadu_pd(g.cs.as_ptr().add(th));
                        let block = buf.as_mut_ptr().add((th - base) * 16);
                        accumulate(block, first..kern.scales, &w.map(|x| x[h]), cj, ci, acc)
                    };
                }
            }
            t += 2 * LANES;
        } else {
            let d2 = d2_masked(g, t, keep(t), p);
            if let Some((w, first)) = weights(kern, [d2]) {
                // SAFETY: cs is padded with LANES entries; the block is in the slab
                // (asserted above).
                unsafe {
                    let cj = _mm512_loadu_pd(g.cs.as_ptr().add(t));
                    let block = buf.as_mut_ptr().add((t - base) * 16);
                    accumulate(block, first..kern.scales, &w.map(|x| x[0]), cj, ci, acc)
                };
            }
            t += LANES;
        }
    }
}

/// Squared distances from `p` to sorted vertices `t..t + 8` of `g`; `inf` for the lanes
/// not in `keep`.
#[inline]
#[target_feature(enable = "avx512f")]
fn d2_masked(g: &Grid, t: usize, keep: __mmask8, p: [f64; 3]) -> __m512d {
    // SAFETY: the grid arrays are padded with LANES entries past every sorted index.
    let (x, y, z) = unsafe {
        (
            _mm512_loadu_pd(g.xs.as_ptr().add(t)),
            _mm512_loadu_pd(g.ys.as_ptr().add(t)),
            _mm512_loadu_pd(g.zs.as_ptr().add(t)),
        )
    };
    // dx = inf outside `keep` (the mask rides on the subtraction).
    let dx = _mm512_mask_sub_pd(_mm512_set1_pd(f64::INFINITY), keep, x, _mm512_set1_pd(p[0]));
    let dy = _mm512_sub_pd(y, _mm512_set1_pd(p[1]));
    let dz = _mm512_sub_pd(z, _mm512_set1_pd(p[2]));
    _mm512_fmadd_pd(dz, dz, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dx, dx)))
}

/// Both sides of one chunk: the i-side lanes and the slab block at `block`.
///
/// # Safety
/// `block` points to `BLOCK` writable f64; AVX-512F.
#[inline]
#[target_feature(enable = "avx512f")]
unsafe fn accumulate(
    block: *mut f64,
    scales: Range<usize>,
    w: &[__m512d; 8],
    cj: __m512d,
    ci: __m512d,
    acc: &mut Acc512,
) {
    for s in scales {
        let ws = w[s];
        acc[s] = _mm512_fmadd_pd(cj, ws, acc[s]);
        acc[8 + s] = _mm512_add_pd(acc[8 + s], ws);
        // SAFETY: by the contract.
        unsafe {
            let pn = block.add(s * LANES);
            _mm512_storeu_pd(pn, _mm512_fmadd_pd(ci, ws, _mm512_loadu_pd(pn)));
            let pd = block.add((8 + s) * LANES);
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
                acc[s] = _mm512_fmadd_pd(cj, w[s][0], acc[s]);
                acc[8 + s] = _mm512_add_pd(acc[8 + s], w[s][0]);
            }
        }
        t += LANES;
    }
}

/// [`weights`] on one chunk in arrays (for the tests).
#[cfg(test)]
#[target_feature(enable = "avx512f")]
pub(crate) fn weights_lanes(kern: &Kernel, d2: [f64; LANES]) -> Option<([[f64; LANES]; 8], usize)> {
    // SAFETY: d2 holds 8 f64.
    let (w, first) = weights(kern, [unsafe { _mm512_loadu_pd(d2.as_ptr()) }])?;
    let mut out = [[0.0; LANES]; 8];
    for (o, x) in out.iter_mut().zip(w) {
        // SAFETY: o holds 8 f64.
        unsafe { _mm512_storeu_pd(o.as_mut_ptr(), x[0]) };
    }
    Some((out, first))
}
