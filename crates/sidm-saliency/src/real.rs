//! The two precisions of the portable kernels (f64: exact mode, f32: `single.rs`) behind
//! one trait, with the series both evaluate the same way.
//!
//! ```text
//! series(y, c) = y (c_0 + y c_1 + y^2 c_2 + ...)   Estrin: pairs c_2k + y c_2k+1 (an odd
//!                last one alone), then pairs of those with y^2, y^4, ..., then times y
//! ```

/// f32 or f64, with the coefficients of `expm1(y) / y` each kernel evaluates.
pub(crate) trait Real:
    Copy
    + PartialOrd
    + Send
    + Sync
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + Into<f64>
    + 'static
{
    const ZERO: Self;
    const ONE: Self;
    const INFINITY: Self;
    /// The long chain's `B^25`, `B^36` (`-1/2 <= y <= 0`): in f64 the 10 coefficients of
    /// a Chebyshev fit of `expm1(y) / y` on that interval (relative error < 8.1e-17 with
    /// the coefficients rounded, in exact arithmetic; `MINIMAX64`), in f32 the same fit
    /// with 6 (< 3.2e-9, `MINIMAX32`; f32's half ulp is 6e-8).
    const HALF: &'static [Self];
    /// `1 / (k + 1)!` for `|y| <= 0.056` (the short chain's `B`): 9 terms in f64, 5 in f32.
    const SHORT: &'static [Self];
    fn mul_add(self, a: Self, b: Self) -> Self;
}

/// `1 / (k + 1)!` for `k < N`.
const fn taylor<const N: usize>() -> [f64; N] {
    let mut q = [1.0; N];
    let mut k = 1;
    while k < N {
        q[k] = q[k - 1] / (k + 1) as f64;
        k += 1;
    }
    q
}

const TAYLOR64: [f64; 9] = taylor::<9>();

/// `mpmath.chebyfit(lambda y: expm1(y) / y, [-0.5, 0], 10)` (50 digits), each coefficient
/// rounded to f64, lowest order first. Only `y <= 0` occurs (`y = -d2 c`), so the fit
/// spans half of the interval a Taylor series must cover: 10 terms where Taylor needed 14
/// (`docs/decisions/032-kernel-series.md`).
const MINIMAX64: [f64; 10] = [
    1.0,
    0.49999999999998485,
    0.16666666666566382,
    0.041666666640941714,
    0.008333332997835102,
    0.0013888863717021528,
    0.0001984011727676172,
    2.4768788096264572e-05,
    2.6988592921217972e-06,
    2.1985703840083692e-07,
];

/// The f32 kernels' `HALF`: `mpmath.chebyfit(..., [-0.5, 0], 6)`, rounded to f32.
const MINIMAX32: [f32; 6] = [1.0, 0.49999982, 0.16666242, 0.041630074, 0.008189614, 0.0011234042];

const TAYLOR32: [f32; 5] = {
    let q = taylor::<5>();
    let mut out = [0.0f32; 5];
    let mut k = 0;
    while k < 5 {
        out[k] = q[k] as f32;
        k += 1;
    }
    out
};

impl Real for f64 {
    const ZERO: f64 = 0.0;
    const ONE: f64 = 1.0;
    const INFINITY: f64 = f64::INFINITY;
    const HALF: &'static [f64] = &MINIMAX64;
    const SHORT: &'static [f64] = &TAYLOR64;
    #[inline(always)]
    fn mul_add(self, a: f64, b: f64) -> f64 {
        f64::mul_add(self, a, b)
    }
}

impl Real for f32 {
    const ZERO: f32 = 0.0;
    const ONE: f32 = 1.0;
    const INFINITY: f32 = f32::INFINITY;
    const HALF: &'static [f32] = &MINIMAX32;
    const SHORT: &'static [f32] = &TAYLOR32;
    #[inline(always)]
    fn mul_add(self, a: f32, b: f32) -> f32 {
        f32::mul_add(self, a, b)
    }
}

/// `a b + c`, fused (one rounding, as in the SIMD kernels) when `F`.
#[inline(always)]
pub(crate) fn fma<T: Real, const F: bool>(a: T, b: T, c: T) -> T {
    if F {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}

/// `expm1(y)` from the coefficients `c` of `expm1(y) / y` in the Estrin scheme of the
/// module docs (the operations of `kernel256::series` and `single256::series`).
#[inline(always)]
pub(crate) fn series<T: Real, const F: bool>(y: T, c: &[T]) -> T {
    let mut level = [T::ZERO; 16];
    let mut n = c.len().div_ceil(2);
    for k in 0..n {
        level[k] = if 2 * k + 1 < c.len() { fma::<T, F>(y, c[2 * k + 1], c[2 * k]) } else { c[2 * k] };
    }
    let mut power = y * y;
    while n > 1 {
        let m = n.div_ceil(2);
        for k in 0..m {
            level[k] =
                if 2 * k + 1 < n { fma::<T, F>(power, level[2 * k + 1], level[2 * k]) } else { level[2 * k] };
        }
        n = m;
        power = power * power;
    }
    y * level[0]
}
