//! Salient information entropy (the paper, eqs. 1–9; SPEC §4).
//!
//! ```text
//! s       := saliency of the used vertices (NaN entries skipped)
//! a, b    := min s, max s;   sigma := population std of s
//! degenerate (error) if sigma == 0 or b <= 0
//! f(x)    := expm1(-(x - a) / (2 sigma)) / expm1(-(b - a) / (2 sigma))   (eq. 5)
//! s'      := clamp(f(s), 0, 1);   jnd := f(0.1 b)  (eqs. 2, 6; not clipped)
//! s'      := 0 where s' < jnd
//! bin     := min(floor(s' N), N - 1)                  (eq. 7)
//! p_i     := sum_{bin i} s' / sum s'                  (eq. 8)
//! H       := -sum p_i ln p_i,  0 ln 0 = 0             (eq. 9)
//! ```

use crate::SaliencyError;
use rayon::prelude::*;

/// The JND threshold K (eq. 1).
pub const JND_K: f64 = 0.1;

/// The bin count from the used-vertex count of the *source*:
/// `N = max(1, floor(0.02 n + 0.5))` (SPEC §4).
pub fn bin_count(used_vertices: usize) -> usize {
    ((0.02 * used_vertices as f64 + 0.5).floor() as usize).max(1)
}

/// The statistics of one saliency map (eqs. 3–5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SaliencyStats {
    /// Used vertices (finite entries).
    pub count: usize,
    pub min: f64,
    pub max: f64,
    pub mean: f64,
    /// Population standard deviation.
    pub std: f64,
}

impl SaliencyStats {
    /// Statistics over the finite entries of `saliency`.
    pub fn new(saliency: &[f64]) -> Result<Self, SaliencyError> {
        let (mut n, mut sum) = (0usize, 0.0);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for &s in saliency.iter().filter(|s| s.is_finite()) {
            n += 1;
            sum += s;
            lo = lo.min(s);
            hi = hi.max(s);
        }
        if n == 0 {
            return Err(SaliencyError::NoUsedVertices);
        }
        let mean = sum / n as f64;
        let var = saliency.iter().filter(|s| s.is_finite()).map(|&s| (s - mean) * (s - mean)).sum::<f64>()
            / n as f64;
        Ok(SaliencyStats { count: n, min: lo, max: hi, mean, std: var.sqrt() })
    }

    /// Eq. 5 without clipping: maps `min` to 0 and `max` to 1.
    #[inline]
    pub fn normalise(&self, s: f64) -> f64 {
        self.normaliser()(s)
    }

    /// [`SaliencyStats::normalise`] with its denominator computed once (the same values).
    fn normaliser(&self) -> impl Fn(f64) -> f64 + Sync {
        let (k, min) = (2.0 * self.std, self.min);
        let den = (-(self.max - self.min) / k).exp_m1();
        move |s| (-(s - min) / k).exp_m1() / den
    }

    /// The normalised JND threshold `s'_JND` (eq. 6, not clipped).
    pub fn jnd(&self) -> f64 {
        self.normalise(JND_K * self.max)
    }
}

/// The salient information entropy H (eq. 9) of a saliency map (`NaN` = unused vertex)
/// over `bins` bins.
pub fn salient_entropy(saliency: &[f64], bins: usize) -> Result<f64, SaliencyError> {
    Ok(entropy_of(&salient_distribution(saliency, bins)?))
}

/// The salient information probability distribution `<p_i>` (eq. 8).
pub fn salient_distribution(saliency: &[f64], bins: usize) -> Result<Vec<f64>, SaliencyError> {
    if bins == 0 {
        return Err(SaliencyError::ZeroBins);
    }
    let st = SaliencyStats::new(saliency)?;
    if st.std == 0.0 || st.max <= 0.0 {
        return Err(SaliencyError::DegenerateSaliency { min: st.min, max: st.max, std: st.std });
    }
    let jnd = st.jnd();
    // The clipped values in parallel, the sums in vertex order.
    let normalise = st.normaliser();
    let clipped: Vec<f64> = saliency
        .par_iter()
        .with_min_len(4096)
        .filter(|s| s.is_finite())
        .map(|&s| {
            let x = normalise(s).clamp(0.0, 1.0);
            if x < jnd {
                0.0
            } else {
                x
            }
        })
        .collect();
    let mut mass = vec![0.0; bins];
    let mut total = 0.0;
    for x in clipped {
        let bin = ((x * bins as f64).floor() as usize).min(bins - 1);
        mass[bin] += x;
        total += x;
    }
    // total >= 1: the maximum maps to 1 and 1 >= jnd.
    Ok(mass.iter().map(|m| m / total).collect())
}

/// Entropy of a distribution, `-sum p ln p` with `0 ln 0 = 0`.
pub fn entropy_of(p: &[f64]) -> f64 {
    p.iter().filter(|&&p| p > 0.0).map(|&p| -p * p.ln()).sum()
}

/// SIDM = |1 - H_q / H_p| (eq. 10); the raw value, which exceeds 1 when `H_q > 2 H_p`.
pub fn sidm(h_source: f64, h_other: f64) -> Result<f64, SaliencyError> {
    if h_source == 0.0 {
        return Err(SaliencyError::ZeroSourceEntropy);
    }
    Ok((1.0 - h_other / h_source).abs())
}
