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
    + Default
    + PartialOrd
    + Send
    + Sync
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::AddAssign
    + Into<f64>
    + 'static
{
    const ZERO: Self;
    const ONE: Self;
    const INFINITY: Self;
    /// `1 / (k + 1)!` for `|y| <= 1/2` (the long chain's `B^25`, `B^36`): 14 terms in
    /// f64 (truncation `2^-14 / 15! < 5e-17`), 9 in f32 (`2^-9 / 10! < 6e-10`).
    const HALF: &'static [Self];
    /// `1 / (k + 1)!` for `|y| <= 0.056` (the short chain's `B`): 9 terms in f64, 5 in f32.
    const SHORT: &'static [Self];
    fn mul_add(self, a: Self, b: Self) -> Self;
    fn of(x: f64) -> Self;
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

const TAYLOR64: [f64; 14] = taylor::<14>();

const TAYLOR32: [f32; 9] = {
    let q = taylor::<9>();
    let mut out = [0.0f32; 9];
    let mut k = 0;
    while k < 9 {
        out[k] = q[k] as f32;
        k += 1;
    }
    out
};

impl Real for f64 {
    const ZERO: f64 = 0.0;
    const ONE: f64 = 1.0;
    const INFINITY: f64 = f64::INFINITY;
    const HALF: &'static [f64] = &TAYLOR64;
    const SHORT: &'static [f64] = TAYLOR64.split_at(9).0;
    #[inline(always)]
    fn mul_add(self, a: f64, b: f64) -> f64 {
        f64::mul_add(self, a, b)
    }
    #[inline(always)]
    fn of(x: f64) -> f64 {
        x
    }
}

impl Real for f32 {
    const ZERO: f32 = 0.0;
    const ONE: f32 = 1.0;
    const INFINITY: f32 = f32::INFINITY;
    const HALF: &'static [f32] = &TAYLOR32;
    const SHORT: &'static [f32] = TAYLOR32.split_at(5).0;
    #[inline(always)]
    fn mul_add(self, a: f32, b: f32) -> f32 {
        f32::mul_add(self, a, b)
    }
    #[inline(always)]
    fn of(x: f64) -> f32 {
        x as f32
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
