//! The box scan of the visibility pass ([`crate::coverage`]): every pixel centre in a
//! face's box, tested against its three edge functions, depth-tested and kept.
//!
//! ```text
//! pixel (i, j), x = i - i0, y = j - j0 (offsets in the box):
//!   E_k    = e0_k + x sx_k + y sy_k          // integers: exact in any order
//!   inside = E_0 >= m_0 and E_1 >= m_1 and E_2 >= m_2     // m_k = 0 or 1 (tie rule)
//!   t      = (t0 + y dty) + x dtx            // the ray parameter, f32 for small boxes, else f64
//!   if inside and 0 < t < depth: depth = t, face = f     (t rounded to f32 for the test)
//! ```
//!
//! Two arithmetic paths, chosen by the box alone (so a face is always scanned the same
//! way): boxes at most [`SMALL_BOX`] pixels wide and high ([`SmallScan`]) use i32 edge
//! values and f32 depth (the edge values there stay below 2^29), larger ones
//! ([`BoxScan`]) i64-exact f64 edge values and f64 depth. Each has a scalar version and an AVX2 one (8 or 4 pixels per step) that
//! computes the same operations per pixel, so both give the same bits. The AVX2 version
//! widens a row to whole vectors inside the image: a centre outside a face's box is
//! outside the face (one exact edge value is negative), so the extra lanes change nothing.

/// Boxes at most this many pixels wide and high take the i32 / f32 path.
pub(crate) const SMALL_BOX: usize = 32;

/// A large box's linear functions (see the module doc): i64 edge values, f64 depth.
pub(crate) struct BoxScan {
    pub(crate) cols: (usize, usize),
    pub(crate) rows: (usize, usize),
    /// Edge values at the centre of pixel `(cols.0, rows.0)`, and their steps per pixel.
    pub(crate) e0: [i64; 3],
    pub(crate) sx: [i64; 3],
    pub(crate) sy: [i64; 3],
    /// The least value of each edge function inside (0 or 1, the tie rule).
    pub(crate) min_e: [i64; 3],
    /// The ray parameter at the box's first centre, and its steps per pixel.
    pub(crate) t0: f64,
    pub(crate) dtx: f64,
    pub(crate) dty: f64,
    /// The face.
    pub(crate) face: u32,
}

/// A small box's (at most [`SMALL_BOX`] pixels wide and high): the same edge values in
/// i32 (below 2^29 there), the ray parameter in f32.
pub(crate) struct SmallScan {
    pub(crate) cols: (usize, usize),
    pub(crate) rows: (usize, usize),
    pub(crate) e0: [i32; 3],
    pub(crate) sx: [i32; 3],
    pub(crate) sy: [i32; 3],
    pub(crate) min_e: [i32; 3],
    pub(crate) t0: f32,
    pub(crate) dtx: f32,
    pub(crate) dty: f32,
    pub(crate) face: u32,
}

impl SmallScan {
    /// Row `y`'s edge values and ray parameter at `x = 0`.
    #[inline(always)]
    fn row(&self, y: i32) -> ([i32; 3], f32) {
        ([0, 1, 2].map(|k| self.e0[k] + y * self.sy[k]), self.t0 + y as f32 * self.dty)
    }
}

/// The nearest-face buffers of one view, `w` pixels per row.
pub(crate) struct Target<'a> {
    pub(crate) depth: &'a mut [f32],
    pub(crate) face: &'a mut [u32],
    pub(crate) w: usize,
}

/// The two box scans of one instruction set.
pub(crate) trait Scanner {
    fn small(&self, s: &SmallScan, out: &mut Target<'_>);
    fn large(&self, s: &BoxScan, out: &mut Target<'_>);
}

/// One pixel at a time.
pub(crate) struct Scalar;

impl Scanner for Scalar {
    #[inline(always)]
    fn small(&self, s: &SmallScan, out: &mut Target<'_>) {
        small_scalar(s, out)
    }
    #[inline(always)]
    fn large(&self, s: &BoxScan, out: &mut Target<'_>) {
        large_scalar(s, out)
    }
}

/// AVX2, the same bits; only to be made on a CPU with AVX2.
#[cfg(target_arch = "x86_64")]
pub(crate) struct Avx2(());

#[cfg(target_arch = "x86_64")]
impl Avx2 {
    /// `Some` when the CPU has AVX2.
    pub(crate) fn detect() -> Option<Avx2> {
        std::arch::is_x86_feature_detected!("avx2").then_some(Avx2(()))
    }
}

#[cfg(target_arch = "x86_64")]
impl Scanner for Avx2 {
    #[inline(always)]
    fn small(&self, s: &SmallScan, out: &mut Target<'_>) {
        // SAFETY: an `Avx2` exists only on a CPU with AVX2 (`detect`).
        unsafe { small_avx2(s, out) }
    }
    #[inline(always)]
    fn large(&self, s: &BoxScan, out: &mut Target<'_>) {
        // SAFETY: as above.
        unsafe { large_avx2(s, out) }
    }
}

/// Keep face `f` at pixel `k` when it is nearer (the scalar form of the blend).
#[inline(always)]
fn keep(out: &mut Target<'_>, k: usize, inside: bool, t: f32, f: u32) {
    if inside && t > 0.0 && t < out.depth[k] {
        out.depth[k] = t;
        out.face[k] = f;
    }
}

fn small_scalar(s: &SmallScan, out: &mut Target<'_>) {
    let ((i0, i1), (j0, j1)) = (s.cols, s.rows);
    for j in j0..=j1 {
        let (e, t_row) = s.row((j - j0) as i32);
        for i in i0..=i1 {
            let x = (i - i0) as i32;
            let inside = (0..3).all(|k| e[k] + x * s.sx[k] >= s.min_e[k]);
            keep(out, j * out.w + i, inside, t_row + x as f32 * s.dtx, s.face);
        }
    }
}

fn large_scalar(s: &BoxScan, out: &mut Target<'_>) {
    let ((i0, i1), (j0, j1)) = (s.cols, s.rows);
    let f = |v: [i64; 3]| v.map(|x| x as f64);
    let (e0, sx, sy, min_e) = (f(s.e0), f(s.sx), f(s.sy), f(s.min_e));
    for j in j0..=j1 {
        let y = (j - j0) as i32 as f64;
        let e = [0, 1, 2].map(|k| e0[k] + y * sy[k]);
        let t_row = s.t0 + y * s.dty;
        for i in i0..=i1 {
            let x = (i - i0) as i32 as f64;
            let inside = (0..3).all(|k| e[k] + x * sx[k] >= min_e[k]);
            keep(out, j * out.w + i, inside, (t_row + x * s.dtx) as f32, s.face);
        }
    }
}

/// The first column of a row widened to whole vectors of `lanes` pixels inside the image,
/// and its width; `None` when the row is too wide for that (then: the scalar scan).
#[inline(always)]
fn widened((i0, i1): (usize, usize), lanes: usize, w: usize) -> Option<(usize, usize)> {
    let n = (i1 - i0 + 1).next_multiple_of(lanes);
    if i0 + n <= w {
        Some((i0, n))
    } else if n <= w {
        Some((w - n, n))
    } else {
        None
    }
}

/// Store eight lanes to `p` unaligned, as one plain `vmovups`: written as a compiler
/// intrinsic after a blend of the loaded value, LLVM turns the pair into a masked store
/// (microcoded, several times slower on AMD Zen).
///
/// # Safety
/// `p` must be valid for writing 32 bytes; AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn store8(p: *mut f32, v: std::arch::x86_64::__m256) {
    std::arch::asm!("vmovups [{p}], {v}", p = in(reg) p, v = in(ymm_reg) v, options(nostack, preserves_flags));
}

/// [`store8`] for four lanes.
///
/// # Safety
/// `p` must be valid for writing 16 bytes; AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn store4(p: *mut f32, v: std::arch::x86_64::__m128) {
    std::arch::asm!("vmovups [{p}], {v}", p = in(reg) p, v = in(xmm_reg) v, options(nostack, preserves_flags));
}

/// Eight pixels a step. The edge values step by whole integers (`+ sy` per row, `+ 8 sx`
/// per step: the scalar scan's `e0 + y sy + x sx` exactly); the ray parameter is
/// `t_row + x dtx` with `t_row = t0 + y dty`, as in the scalar scan.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn small_avx2(c: &SmallScan, out: &mut Target<'_>) {
    use std::arch::x86_64::*;
    let Some((start, n)) = widened(c.cols, 8, out.w) else { return small_scalar(c, out) };
    let (i0, (j0, j1)) = (c.cols.0, c.rows);
    let x0 = _mm256_add_epi32(
        _mm256_set1_epi32(start as i32 - i0 as i32),
        _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
    );
    let xf0 = _mm256_cvtepi32_ps(x0);
    let sx = c.sx.map(|v| _mm256_set1_epi32(v));
    let step = c.sx.map(|v| _mm256_set1_epi32(8 * v));
    let sy = c.sy.map(|v| _mm256_set1_epi32(v));
    // E >= m  <=>  E > m - 1 (integers).
    let below = c.min_e.map(|v| _mm256_set1_epi32(v - 1));
    let (dtx, zero, eight) = (_mm256_set1_ps(c.dtx), _mm256_setzero_ps(), _mm256_set1_ps(8.0));
    let face = _mm256_castsi256_ps(_mm256_set1_epi32(c.face as i32));
    // Row j0's edge values at the first step.
    let mut row =
        [0, 1, 2].map(|k| _mm256_add_epi32(_mm256_set1_epi32(c.e0[k]), _mm256_mullo_epi32(x0, sx[k])));
    for j in j0..=j1 {
        let t_row = _mm256_set1_ps(c.t0 + (j - j0) as i32 as f32 * c.dty);
        let (mut e, mut xf) = (row, xf0);
        let mut k = j * out.w + start;
        for _ in 0..n / 8 {
            let inside = _mm256_and_si256(
                _mm256_and_si256(_mm256_cmpgt_epi32(e[0], below[0]), _mm256_cmpgt_epi32(e[1], below[1])),
                _mm256_cmpgt_epi32(e[2], below[2]),
            );
            let t = _mm256_add_ps(t_row, _mm256_mul_ps(xf, dtx));
            // SAFETY: the step's eight pixels are in row j of both buffers (`widened`).
            unsafe {
                let (dp, fp) = (out.depth.as_mut_ptr().add(k), out.face.as_mut_ptr().add(k) as *mut f32);
                let d = _mm256_loadu_ps(dp);
                let near =
                    _mm256_and_ps(_mm256_cmp_ps::<_CMP_GT_OQ>(t, zero), _mm256_cmp_ps::<_CMP_LT_OQ>(t, d));
                let take = _mm256_and_ps(_mm256_castsi256_ps(inside), near);
                store8(dp, _mm256_blendv_ps(d, t, take));
                store8(fp, _mm256_blendv_ps(_mm256_loadu_ps(fp), face, take));
            }
            e = [0, 1, 2].map(|q| _mm256_add_epi32(e[q], step[q]));
            xf = _mm256_add_ps(xf, eight);
            k += 8;
        }
        row = [0, 1, 2].map(|q| _mm256_add_epi32(row[q], sy[q]));
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn large_avx2(s: &BoxScan, out: &mut Target<'_>) {
    use std::arch::x86_64::*;
    let Some((start, n)) = widened(s.cols, 4, out.w) else { return large_scalar(s, out) };
    let (i0, (j0, j1)) = (s.cols.0, s.rows);
    let f = |v: [i64; 3]| v.map(|x| x as f64);
    let (e0, sy) = (f(s.e0), f(s.sy));
    let sx = f(s.sx).map(|v| _mm256_set1_pd(v));
    let min_e = f(s.min_e).map(|v| _mm256_set1_pd(v));
    let lanes = _mm256_setr_pd(0.0, 1.0, 2.0, 3.0);
    let (dtx, zero, face) = (_mm256_set1_pd(s.dtx), _mm_setzero_ps(), _mm_set1_epi32(s.face as i32));
    for j in j0..=j1 {
        let y = (j - j0) as i32 as f64;
        let e = [0, 1, 2].map(|k| _mm256_set1_pd(e0[k] + y * sy[k]));
        let t_row = _mm256_set1_pd(s.t0 + y * s.dty);
        for col in (start..start + n).step_by(4) {
            let x = _mm256_add_pd(_mm256_set1_pd((col as i32 - i0 as i32) as f64), lanes);
            let ge = |k: usize| {
                _mm256_cmp_pd::<_CMP_GE_OQ>(_mm256_add_pd(e[k], _mm256_mul_pd(x, sx[k])), min_e[k])
            };
            let inside = _mm256_castpd_ps(_mm256_and_pd(_mm256_and_pd(ge(0), ge(1)), ge(2)));
            // The low halves of the four 64-bit masks, as four 32-bit masks.
            let inside = _mm_shuffle_ps::<0b10_00_10_00>(
                _mm256_castps256_ps128(inside),
                _mm256_extractf128_ps::<1>(inside),
            );
            let t = _mm256_cvtpd_ps(_mm256_add_pd(t_row, _mm256_mul_pd(x, dtx)));
            let k = j * out.w + col;
            // SAFETY: col + 4 <= w, so the four pixels are in row j of both buffers.
            unsafe {
                let (dp, fp) = (out.depth.as_mut_ptr().add(k), out.face.as_mut_ptr().add(k));
                let d = _mm_loadu_ps(dp);
                let take = _mm_and_ps(inside, _mm_and_ps(_mm_cmpgt_ps(t, zero), _mm_cmplt_ps(t, d)));
                let id = _mm_castsi128_ps(_mm_loadu_si128(fp as *const __m128i));
                store4(dp, _mm_blendv_ps(d, t, take));
                store4(fp as *mut f32, _mm_blendv_ps(id, _mm_castsi128_ps(face), take));
            }
        }
    }
}
