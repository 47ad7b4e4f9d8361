//! A branch-free `exp` for the fast mode's Gaussian weights, vectorisable (lanes of
//! [`LANES`]), using only `+`, `-`, `*` and integer bit operations: the scalar and
//! the SIMD builds of the same code give bit-identical results (Rust never contracts to FMA).
//!
//! ```text
//! x  := max(x, -700)                         (no subnormal scale factors)
//! n  := round(x / ln 2)                      (1.5 * 2^52 magic-number rounding)
//! r  := x - n ln2_hi - n ln2_lo              (Cody-Waite, |r| <= ln2 / 2)
//! e^r:= Taylor polynomial of degree 13       (truncation < 4e-18 relative)
//! exp:= e^r * 2^n                            (2^n built from the bits of n)
//! ```
//!
//! Accuracy: within 2 ulp of the correctly rounded value on [-700, 0] (checked against
//! `f64::exp` in the tests).

/// Lanes processed together by the saliency kernels.
pub(crate) const LANES: usize = 8;

const LOG2E: f64 = std::f64::consts::LOG2_E;
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000); // 6.93147180369123816490e-01
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76); // 1.90821492927058770002e-10
const MAGIC: f64 = 6_755_399_441_055_744.0; // 1.5 * 2^52

/// `exp(x)` for `x <= 0` (values above 0 are accepted up to ~700 as well).
#[inline(always)]
pub(crate) fn exp_lane(x: f64) -> f64 {
    let x = if x < -700.0 { -700.0 } else { x };
    let t = x * LOG2E + MAGIC;
    let n = t - MAGIC;
    let r = (x - n * LN2_HI) - n * LN2_LO;
    // Horner, 1/k! coefficients.
    let mut p = 1.0 / 6_227_020_800.0; // 1/13!
    p = p * r + 1.0 / 479_001_600.0;
    p = p * r + 1.0 / 39_916_800.0;
    p = p * r + 1.0 / 3_628_800.0;
    p = p * r + 1.0 / 362_880.0;
    p = p * r + 1.0 / 40_320.0;
    p = p * r + 1.0 / 5_040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p = p * r + 1.0;
    let ni = t.to_bits().wrapping_sub(MAGIC.to_bits());
    let scale = f64::from_bits(ni.wrapping_add(1023) << 52);
    p * scale
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_std_exp_within_2_ulp() {
        let mut worst = 0.0f64;
        let mut x = -700.0;
        while x <= 5.0 {
            let a = exp_lane(x);
            let b = x.exp();
            let rel = ((a - b) / b).abs();
            worst = worst.max(rel);
            x += 0.001_234_567;
        }
        assert!(worst < 2.3e-16 * 2.0, "worst relative error {worst:e}");
        assert_eq!(exp_lane(0.0), 1.0);
    }
}
