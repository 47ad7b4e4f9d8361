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

const TWO_SQRT3: f64 = 3.464_101_615_137_754_6;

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

/// Quality `4√3·area / Σ edge²` of the triangle with edge vectors `ea = a - m`, `eb = b - m`
/// and cross product `n`.
#[inline]
pub(crate) fn quality(ea: [f64; 3], eb: [f64; 3], n: [f64; 3]) -> f64 {
    let ab = sub(eb, ea);
    let s = dot(ea, ea) + dot(eb, eb) + dot(ab, ab);
    if s > 0.0 {
        TWO_SQRT3 * dot(n, n).sqrt() / s
    } else {
        0.0
    }
}

impl Decimator {
    /// Checks the faces that survive the collapse of `u`–`v` with the merged vertex at `p`
    /// (source units); returns the smallest new quality.
    pub(crate) fn check_faces(&self, u: u32, v: u32, p: [f64; 3]) -> Result<f64, Reject> {
        let cos_max = self.cos_max_turn;
        let min_q = self.opts.min_quality;
        let mut q_min = f64::INFINITY;
        for (m, other) in [(u, v), (v, u)] {
            let pm = self.pos[m as usize];
            for &c in self.lists.get(m) {
                let t = self.faces[(c / 3) as usize];
                let k = (c % 3) as usize;
                let (a, b) = (t[(k + 1) % 3], t[(k + 2) % 3]);
                if a == other || b == other {
                    continue;
                }
                let (pa, pb) = (self.pos[a as usize], self.pos[b as usize]);
                let (ea0, eb0) = (sub(pa, pm), sub(pb, pm));
                let (ea1, eb1) = (sub(pa, p), sub(pb, p));
                let n0 = cross(ea0, eb0);
                let n1 = cross(ea1, eb1);
                let l0 = dot(n0, n0).sqrt();
                let l1 = dot(n1, n1).sqrt();
                let s0 = dot(ea0, ea0).max(dot(eb0, eb0));
                if l0 > 1e-12 * s0 && dot(n0, n1) < cos_max * l0 * l1 {
                    return Err(Reject::NormalTurn);
                }
                let q1 = quality(ea1, eb1, n1);
                if q1 < min_q && q1 < quality(ea0, eb0, n0) {
                    return Err(Reject::Quality);
                }
                q_min = q_min.min(q1);
            }
        }
        Ok(q_min)
    }
}
