//! Mean SSIM over non-overlapping windows (Wang, Bovik, Sheikh & Simoncelli 2004), computed
//! exactly as image-compare 0.5's `gray_similarity_structure(MSSIMSimple)` computes it, bit
//! for bit, without its per-call allocations, and with a shortcut for equal windows.
//!
//! ```text
//! windows   = 8 x 8 squares from the top-left corner (cut at the right and bottom edges),
//!             in column-major order: for col in (0..w).step_by(8) { for row in ... }
//! per window (pixels row-major inside it, f64, sums in that order):
//!   mx = sum(x) / n ; my = sum(y) / n
//!   vx = sum((x - mx)^2) ; vy = sum((y - my)^2) ; cxy = sum((x - mx)(y - my))   // sums, not means
//!   s  = (2 mx my + C1)(2 cxy + C2) / ((mx^2 + my^2 + C1)(vx + vy + C2))
//!   C1 = (0.01 * 255)^2, C2 = (0.03 * 255)^2
//! score     = sum(s * n) / sum(n), summed in window order
//! ```
//!
//! A window whose pixels are equal in both images scores exactly 1 by that formula (both
//! factors of the numerator equal those of the denominator, bit for bit: doubling is
//! exact), so it is not computed. Most windows of a checkpoint's views are background or
//! unchanged. A crop aligned to the window grid has the same windows, in the same order,
//! as the full frame restricted to it, so [`mean_score`] gives the crop's score from the
//! full frame's window scores.

/// Side of the square windows.
pub(crate) const WINDOW: usize = 8;
const C1: f64 = (0.01 * 255.0) * (0.01 * 255.0);
const C2: f64 = (0.03 * 255.0) * (0.03 * 255.0);

/// The score of every window of two `w x h` gray images (row-major), in window order.
pub(crate) fn window_scores(a: &[u8], b: &[u8], w: usize, h: usize) -> Vec<f64> {
    window_scores_reusing(a, b, w, h, None)
}

/// [`window_scores`], taking the score of a window from `last = (gray, scores)` (an
/// earlier `b` against the same `a`, and its scores) where `b` equals that gray there.
pub(crate) fn window_scores_reusing(
    a: &[u8],
    b: &[u8],
    w: usize,
    h: usize,
    last: Option<(&[u8], &[f64])>,
) -> Vec<f64> {
    debug_assert!(a.len() == w * h && b.len() == w * h);
    let mut out = Vec::with_capacity(w.div_ceil(WINDOW) * h.div_ceil(WINDOW));
    for x0 in (0..w).step_by(WINDOW) {
        let x1 = (x0 + WINDOW).min(w);
        for y0 in (0..h).step_by(WINDOW) {
            let y1 = (y0 + WINDOW).min(h);
            let rows = || (y0..y1).map(|y| (&a[y * w + x0..y * w + x1], &b[y * w + x0..y * w + x1]));
            let same_as = |c: &[u8]| (y0..y1).all(|y| b[y * w + x0..y * w + x1] == c[y * w + x0..y * w + x1]);
            out.push(match last {
                Some((gray, scores)) if same_as(gray) => scores[out.len()],
                _ if rows().all(|(p, q)| p == q) => 1.0,
                _ => window_score(rows),
            });
        }
    }
    out
}

/// The formula of the module doc for one window, its pixel rows given by `rows`.
fn window_score<'a, I: Iterator<Item = (&'a [u8], &'a [u8])>>(rows: impl Fn() -> I) -> f64 {
    let pixels = || rows().flat_map(|(p, q)| p.iter().zip(q)).map(|(&x, &y)| (f64::from(x), f64::from(y)));
    let n = pixels().count() as f64;
    let mx = pixels().map(|p| p.0).sum::<f64>() / n;
    let my = pixels().map(|p| p.1).sum::<f64>() / n;
    let vx = pixels().map(|p| (p.0 - mx) * (p.0 - mx)).sum::<f64>();
    let vy = pixels().map(|p| (p.1 - my) * (p.1 - my)).sum::<f64>();
    let cxy = pixels().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>();
    let numerator = (2. * mx * my + C1) * (2. * cxy + C2);
    let denominator = (mx.powi(2) + my.powi(2) + C1) * (vx + vy + C2);
    numerator / denominator
}

/// The area-weighted mean of the window scores whose window starts in columns
/// `x0..x1` and rows `y0..y1` (multiples of [`WINDOW`], or the image size), summed in
/// window order: the score of that crop.
pub(crate) fn mean_score(
    scores: &[f64],
    w: usize,
    h: usize,
    (x0, x1): (usize, usize),
    (y0, y1): (usize, usize),
) -> f64 {
    let rows = h.div_ceil(WINDOW);
    let mut weighted = Vec::new();
    let mut areas = Vec::new();
    for (cx, xs) in (0..w).step_by(WINDOW).enumerate().filter(|(_, x)| (x0..x1).contains(x)) {
        let ww = (xs + WINDOW).min(w) - xs;
        for (cy, ys) in (0..h).step_by(WINDOW).enumerate().filter(|(_, y)| (y0..y1).contains(y)) {
            let area = (ww * ((ys + WINDOW).min(h) - ys)) as f64;
            weighted.push(scores[cx * rows + cy] * area);
            areas.push(area);
        }
    }
    weighted.iter().sum::<f64>() / areas.iter().sum::<f64>()
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::GrayImage;
    use image_compare::Algorithm;

    /// A deterministic pseudo-random byte stream (64-bit LCG, high bits).
    fn bytes(seed: u64, n: usize) -> Vec<u8> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (s >> 56) as u8
            })
            .collect()
    }

    #[test]
    fn scores_are_image_compares_bit_for_bit() {
        for (w, h, seed) in [(64, 64, 1), (37, 21, 2), (8, 8, 3), (5, 3, 4), (130, 67, 5)] {
            let a = bytes(seed, w * h);
            // b: a with noise in some windows and equal elsewhere (exercises the shortcut).
            let noise = bytes(seed + 100, w * h);
            let b: Vec<u8> = a
                .iter()
                .zip(&noise)
                .enumerate()
                .map(|(i, (&x, &n))| if (i / w / 8 + i % w / 8) % 3 == 0 { x } else { x / 2 + n / 2 })
                .collect();
            let (ga, gb) = (
                GrayImage::from_raw(w as u32, h as u32, a.clone()).unwrap(),
                GrayImage::from_raw(w as u32, h as u32, b.clone()).unwrap(),
            );
            let want =
                image_compare::gray_similarity_structure(&Algorithm::MSSIMSimple, &ga, &gb).unwrap().score;
            let scores = window_scores(&a, &b, w, h);
            assert_eq!(mean_score(&scores, w, h, (0, w), (0, h)).to_bits(), want.to_bits(), "{w} x {h}");
            // A grid-aligned crop.
            let (x0, x1, y0, y1) = (8.min(w - 1) / 8 * 8, w, 0, (16).min(h));
            let crop = |g: &GrayImage| {
                image::imageops::crop_imm(g, x0 as u32, y0 as u32, (x1 - x0) as u32, (y1 - y0) as u32)
                    .to_image()
            };
            let want =
                image_compare::gray_similarity_structure(&Algorithm::MSSIMSimple, &crop(&ga), &crop(&gb))
                    .unwrap()
                    .score;
            assert_eq!(
                mean_score(&scores, w, h, (x0, x1), (y0, y1)).to_bits(),
                want.to_bits(),
                "crop of {w} x {h}"
            );
        }
    }

    #[test]
    fn equal_windows_score_one_as_computed() {
        let a = bytes(7, 64);
        assert_eq!(window_score(|| a.chunks(8).map(|r| (r, r))), 1.0);
        assert_eq!(window_score(|| [0u8; 64].chunks(8).map(|r| (r, r))).to_bits(), 1f64.to_bits());
    }
}
