//! Geometric validity of an edge collapse: every surviving face around the edge, with the
//! moved vertex at its new place, must not turn by more than `max_normal_turn_deg`
//! (flips are turns above 90°) and must not fall below `min_quality` (unless it was
//! already worse), where quality is `4√3·area / Σ edge²` (1 for an equilateral triangle).
//!
//! ```text
//! for m in {u, v}, for each face (m, a, b) of m not holding the other endpoint:
//!     n0 = (a - m) × (b - m),  n1 = (a - p) × (b - p)
//!     if n0 is not degenerate and angle(n0, n1) > max turn: reject (NormalTurn)
//!     q1 = quality(p, a, b); if q1 < min_quality and q1 < quality(m, a, b): reject
//! return min q1 (for the soft penalty)
//! ```

use crate::decimator::{Decimator, Reject};

#[inline]
fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline]
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
#[inline]
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Squared quality `(4√3·area / Σ edge²)²` of the triangle with edge vectors `ea = a - m`,
/// `eb = b - m` and squared cross product length `n2` (squares: no root per face).
#[inline]
pub(crate) fn quality2(ea: [f64; 3], eb: [f64; 3], n2: f64) -> f64 {
    let ab = sub(eb, ea);
    let s = dot(ea, ea) + dot(eb, eb) + dot(ab, ab);
    if s > 0.0 {
        12.0 * n2 / (s * s)
    } else {
        0.0
    }
}

/// Is the angle between `n0` and `n1` larger than `acos(cos_max)`? In squares:
/// `n0·n1 < cos_max·|n0||n1|` without the roots (`n00 = |n0|²`, `n11 = |n1|²`).
#[inline]
fn turns_more(d01: f64, n00: f64, n11: f64, cos_max: f64) -> bool {
    let rhs = cos_max * cos_max * n00 * n11;
    if cos_max >= 0.0 {
        d01 < 0.0 || d01 * d01 < rhs
    } else {
        d01 < 0.0 && d01 * d01 > rhs
    }
}

impl Decimator {
    /// Checks the faces that survive the collapse of `u`–`v` with the merged vertex at `p`
    /// (local frame: both tests are invariant under the frame's translation and uniform
    /// scale); returns the smallest new quality.
    pub(crate) fn check_faces(&self, u: u32, v: u32, p: [f64; 3]) -> Result<f64, Reject> {
        let cos_max = self.cos_max_turn;
        let min_q2 = self.opts.min_quality * self.opts.min_quality;
        let mut q2_min = f64::INFINITY;
        for (m, other) in [(u, v), (v, u)] {
            let pm = self.vert[m as usize].lp;
            for &c in self.lists.get(m) {
                let t = self.faces[(c / 3) as usize];
                let k = (c % 3) as usize;
                let (a, b) = (t[(k + 1) % 3], t[(k + 2) % 3]);
                if a == other || b == other {
                    continue;
                }
                let (pa, pb) = (self.vert[a as usize].lp, self.vert[b as usize].lp);
                let (ea0, eb0) = (sub(pa, pm), sub(pb, pm));
                let (ea1, eb1) = (sub(pa, p), sub(pb, p));
                let n0 = cross(ea0, eb0);
                let n1 = cross(ea1, eb1);
                let (n00, n11) = (dot(n0, n0), dot(n1, n1));
                let s0 = dot(ea0, ea0).max(dot(eb0, eb0));
                // |n0| > 1e-12·s0: the face was not degenerate, its normal means something.
                if n00 > 1e-24 * s0 * s0 && turns_more(dot(n0, n1), n00, n11, cos_max) {
                    return Err(Reject::NormalTurn);
                }
                let q1 = quality2(ea1, eb1, n11);
                if q1 < min_q2 && q1 < quality2(ea0, eb0, n00) {
                    return Err(Reject::Quality);
                }
                q2_min = q2_min.min(q1);
            }
        }
        Ok(q2_min.sqrt())
    }
}
