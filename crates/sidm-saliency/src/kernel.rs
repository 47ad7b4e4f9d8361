//! The truncated Gaussian weights of the eight scales and the two pair loops that feed
//! the per-vertex sums (SPEC §3).
//!
//! ```text
//! sigma_s = (2, 3, 4, 5, 6, 8, 10, 12)[s] * eps,    radius_s = 2 sigma_s (strict <)
//! for 8 neighbours j at a time (one SIMD lane each):
//!     d2 = |x_j - x_i|^2;  skip the chunk if every d2 >= radius_7^2
//!     m  = expm1(-d2 / (2 eps^2 14400))       (one short Taylor series, |x| <= 0.02)
//!     exp(-d2 / (2 sigma_s^2)) = (1 + m)^(14400 / k_s^2)   (exponents 3600 ... 100)
//!         powers by squarings and products carried in expm1 form:
//!         (1+a)^2 = 1 + a (2 + a),  (1+a)(1+b) = 1 + (a + b + ab)
//!         (chains for k = 10, 5 and 8, 4, 2 only when a lane is within their reach)
//!     w_s = weight where d2 < radius_s^2, else 0
//!     i-side lanes += (C_j w_s, w_s);  j-side sums += (C_i w_s, w_s)   (symmetric pass)
//! ```
//!
//! One series per pair instead of eight `exp`. Carrying the powers in expm1 form keeps the
//! relative error of `m` (it grows by ~2 ulp per step, not by the exponent), so a weight is
//! within ~1e-14 of `exp` of its own argument; the sums match a brute force with `f64::exp`
//! to 4e-15 (tests/sums.rs). Lane order is fixed, every reduction is written out, and no
//! FMA is used: the AVX2 build and the portable build are bit-identical.

use crate::exp::LANES;
use crate::grid::Grid;
use std::ops::Range;

/// The eight distinct Gaussian scales, as multiples of eps.
pub const SIGMA_MULTIPLES: [f64; 8] = [2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.0];

/// Per-vertex accumulators: numerators `0..8`, denominators `8..16`.
pub(crate) type Acc = [[f64; LANES]; 16];

/// A [`Kernel::truncated`] kernel of at most this many scales (sigma = 2, 3, 4 eps) takes
/// the short chain: `exp(-d2 / (2 (k eps)^2)) = B^(576 / k^2)`, exponents 144, 64, 36.
pub(crate) const FINE_SCALES: usize = 3;

#[derive(Clone, Copy)]
pub(crate) struct Kernel {
    /// Squared radii `(2 sigma_s)^2`.
    pub(crate) r2: [f64; 8],
    /// `1 / (2 eps^2 14400)`: 14400 = lcm of the squared multiples (`1 / (2 eps^2 576)`
    /// for a kernel of at most `FINE_SCALES` scales: 576 = 4 lcm(4, 9, 16)).
    pub(crate) c_base: f64,
    /// Scales `0..scales` are computed (8, or fewer for [`Kernel::truncated`]).
    pub(crate) scales: usize,
}

impl Kernel {
    pub(crate) fn new(eps: f64) -> Kernel {
        let mut r2 = [0.0; 8];
        for (s, &k) in SIGMA_MULTIPLES.iter().enumerate() {
            let r = 2.0 * k * eps;
            r2[s] = r * r;
        }
        Kernel { r2, c_base: 1.0 / (2.0 * eps * eps * 14400.0), scales: 8 }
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
            // The short chain of `weights8`: B = exp(-d2 / (2 eps^2 576)), |x| <= 64/1152.
            k.c_base = 1.0 / (2.0 * eps * eps * 576.0);
        }
        k
    }

    /// The largest radius (`2 * 12 eps`, or the truncated kernel's).
    pub(crate) fn reach(&self) -> f64 {
        self.r2[7].sqrt()
    }

    /// Weights of 8 lanes (lanes with `d2 = inf` are 0); `None` when every lane is out of
    /// reach.
    #[inline(always)]
    /// Also returns the first scale with a lane in reach: scales below it are all 0 (the
    /// radii grow with s), so callers skip them.
    pub(crate) fn weights8(&self, d2: [f64; LANES]) -> Option<([[f64; LANES]; 8], usize)> {
        // Tree of minima (vectorises as a 4 + 4 lane min, then shuffles).
        let m = |a: f64, b: f64| if a < b { a } else { b };
        let lo = m(m(m(d2[0], d2[4]), m(d2[1], d2[5])), m(m(d2[2], d2[6]), m(d2[3], d2[7])));
        if lo >= self.r2[7] {
            return None;
        }
        let mut w = [[0.0; LANES]; 8];
        // Weight 1 + m inside the radius, 0 outside.
        let mask = |s: usize, m: [f64; LANES]| -> [f64; LANES] {
            let mut out = [0.0; LANES];
            for k in 0..LANES {
                out[k] = if d2[k] < self.r2[s] { 1.0 + m[k] } else { 0.0 };
            }
            out
        };
        let arg = |c: f64| -> [f64; LANES] {
            let mut out = [0.0; LANES];
            for k in 0..LANES {
                out[k] = -(d2[k] * c);
            }
            out
        };
        // One expm1 of x = -d2 / (2 eps^2 14400), whose powers give every scale:
        // exp(-d2 / (2 (k eps)^2)) = B^(14400 / k^2), B = 1 + m. Powers are carried in
        // expm1 form ((1+a)(1+b) = 1 + (a + b + ab)), which keeps the relative accuracy
        // of m instead of amplifying it by the exponent.
        let m = expm1_small(arg(self.c_base));
        if self.scales <= FINE_SCALES {
            let m4 = sq(sq(m));
            let m32 = sq(sq(sq(m4)));
            let m36 = mul(m32, m4); // k = 4
            w[2] = mask(2, m36);
            w[1] = mask(1, sq(m32)); // k = 3
            w[0] = mask(0, sq(sq(m36))); // k = 2
            let first = self.r2.iter().position(|&r2| lo < r2).unwrap_or(7);
            return Some((w, first));
        }
        let m2 = sq(m);
        let m4 = sq(m2);
        let m8 = sq(m4);
        let m9 = mul(m8, m);
        let m25 = mul(mul(sq(m8), m8), m);
        let m100 = sq(sq(m25)); // k = 12
        let m400 = sq(sq(m100)); // k = 6
        let m1600 = sq(sq(m400)); // k = 3
        w[7] = mask(7, m100);
        w[4] = mask(4, m400);
        w[1] = mask(1, m1600);
        if lo < self.r2[6] && self.scales > 3 {
            let m144 = sq(sq(sq(sq(m9)))); // k = 10
            w[6] = mask(6, m144);
            w[3] = mask(3, sq(sq(m144))); // k = 5
        }
        if lo < self.r2[5] {
            let m225 = mul(sq(sq(sq(m25))), m25); // k = 8
            let m900 = sq(sq(m225)); // k = 4
            w[5] = mask(5, m225);
            w[2] = mask(2, m900);
            w[0] = mask(0, sq(sq(m900))); // k = 2
        }
        let first = self.r2.iter().position(|&r2| lo < r2).unwrap_or(7);
        Some((w, first))
    }
}

/// Squared distances from `p` to sorted vertices `t..t + LANES`; `inf` for lanes `>= live`.
#[inline(always)]
fn d2_lanes(g: &Grid, t: usize, live: usize, p: [f64; 3]) -> [f64; LANES] {
    let xs: &[f64; LANES] = g.xs[t..t + LANES].try_into().unwrap();
    let ys: &[f64; LANES] = g.ys[t..t + LANES].try_into().unwrap();
    let zs: &[f64; LANES] = g.zs[t..t + LANES].try_into().unwrap();
    let mut d2 = [0.0; LANES];
    for k in 0..LANES {
        let dx = xs[k] - p[0];
        let dy = ys[k] - p[1];
        let dz = zs[k] - p[2];
        let d = dx * dx + dy * dy + dz * dz;
        d2[k] = if k < live { d } else { f64::INFINITY };
    }
    d2
}

/// A slab buffer: 16 stripes of `stride` values, entry `j - base` of stripe `s` holds the
/// j-side contributions to numerator (`s < 8`) or denominator `s - 8` of sorted vertex j.
pub(crate) struct Slab<'a> {
    pub(crate) base: usize,
    pub(crate) stride: usize,
    pub(crate) data: &'a mut [f64],
}

/// Adds the pairs (i, j) for j in `range` to the lanes of `i` and, symmetrically, to the
/// slab buffer entries of the j (`buf` holds 16 stripes of `stride`, index `j - base`).
#[inline(always)]
pub(crate) fn symmetric_run(
    g: &Grid,
    kern: &Kernel,
    i: usize,
    range: Range<usize>,
    slab: &mut Slab,
    acc: &mut Acc,
) {
    let (base, stride) = (slab.base, slab.stride);
    let buf = &mut *slab.data;
    let p = [g.xs[i], g.ys[i], g.zs[i]];
    let ci = g.cs[i];
    let mut t = range.start;
    while t < range.end {
        let live = range.end - t;
        let d2 = d2_lanes(g, t, live, p);
        if let Some((w, first)) = kern.weights8(d2) {
            let cj: &[f64; LANES] = g.cs[t..t + LANES].try_into().unwrap();
            let o = t - base;
            let mut wn = [[0.0; LANES]; 8];
            // Skipped scales would only add exact zeros.
            for s in first..kern.scales {
                for k in 0..LANES {
                    acc[s][k] += cj[k] * w[s][k];
                    acc[8 + s][k] += w[s][k];
                    wn[s][k] = ci * w[s][k];
                }
            }
            for s in first..kern.scales {
                add_lanes(&mut buf[s * stride + o..s * stride + o + LANES], &wn[s]);
                add_lanes(&mut buf[(8 + s) * stride + o..(8 + s) * stride + o + LANES], &w[s]);
            }
        }
        t += LANES;
    }
}

/// Adds the pairs (p, j) for j in `range` to the lanes `acc` (one-sided gather).
#[inline(always)]
pub(crate) fn gather_run(g: &Grid, kern: &Kernel, p: [f64; 3], range: Range<usize>, acc: &mut Acc) {
    let mut t = range.start;
    while t < range.end {
        let live = range.end - t;
        let d2 = d2_lanes(g, t, live, p);
        if let Some((w, first)) = kern.weights8(d2) {
            let cj: &[f64; LANES] = g.cs[t..t + LANES].try_into().unwrap();
            for s in first..kern.scales {
                for k in 0..LANES {
                    acc[s][k] += cj[k] * w[s][k];
                    acc[8 + s][k] += w[s][k];
                }
            }
        }
        t += LANES;
    }
}

/// `expm1(x)` for `-0.02 <= x <= 0` (the 24 eps reach gives x >= -288 / 14400), Taylor
/// to degree 9 (truncation < 1e-22 relative). Lanes outside are masked by the caller.
#[inline(always)]
fn expm1_small(x: [f64; LANES]) -> [f64; LANES] {
    let mut out = [0.0; LANES];
    for k in 0..LANES {
        let x = x[k];
        let mut p = 1.0 / 362_880.0;
        p = p * x + 1.0 / 40_320.0;
        p = p * x + 1.0 / 5_040.0;
        p = p * x + 1.0 / 720.0;
        p = p * x + 1.0 / 120.0;
        p = p * x + 1.0 / 24.0;
        p = p * x + 1.0 / 6.0;
        p = p * x + 0.5;
        p = p * x + 1.0;
        out[k] = p * x;
    }
    out
}

/// `(1 + a)^2 - 1`.
#[inline(always)]
fn sq(a: [f64; LANES]) -> [f64; LANES] {
    let mut out = [0.0; LANES];
    for k in 0..LANES {
        out[k] = a[k] * (2.0 + a[k]);
    }
    out
}

/// `(1 + a)(1 + b) - 1`.
#[inline(always)]
fn mul(a: [f64; LANES], b: [f64; LANES]) -> [f64; LANES] {
    let mut out = [0.0; LANES];
    for k in 0..LANES {
        out[k] = (a[k] + b[k]) + a[k] * b[k];
    }
    out
}

#[inline(always)]
fn add_lanes(dst: &mut [f64], src: &[f64; LANES]) {
    for (d, x) in dst.iter_mut().zip(src) {
        *d += *x;
    }
}

/// Lane sums in a fixed order.
#[inline(always)]
pub(crate) fn reduce(acc: &Acc) -> [f64; 16] {
    let mut out = [0.0; 16];
    for (o, a) in out.iter_mut().zip(acc) {
        *o = ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7]));
    }
    out
}
