//! Attribute quadrics (Garland & Heckbert 1998, "Simplifying surfaces with color and
//! texture using quadric error metrics"; Hoppe 1999, "New quadric metric for simplifying
//! meshes with appearance attributes"), one scalar channel at a time, in the style of
//! meshoptimizer's attribute gradients.
//!
//! For a face with local positions `p₀ p₁ p₂` and attribute values `s₀ s₁ s₂` the attribute
//! varies linearly over the face's plane: `s(x) = g·x + d` with `g` in the plane. The
//! channel's error of a vertex at `x` carrying the value `a` is the area-weighted squared
//! deviation from those linear functions,
//!
//! ```text
//! E(x, a) = Σ_faces area · (g·x + d - a)²       # a 4-D quadric in z = (x, a)
//!         = zᵀ A z + 2 bᵀ z + c,   A = Σ area·h hᵀ,  b = Σ area·d·h,  h = (g, -1)
//! ```
//!
//! It vanishes wherever the attribute is linear over the merged faces (a flat region with
//! an affine UV map costs nothing), unlike a plain "value changed" penalty. Units: `x` in
//! the local frame (diagonal 1), `a` in attribute units (UV: texture units; normals: unit
//! vector components), area in local units; the same units as the geometric quadric when
//! one attribute unit is read as one diagonal.

use crate::prefetch::prefetch_ptr;
use sidm_mesh::vec3::dot;

/// Doubles per channel: symmetric 4×4 (10, upper triangle row by row), `b` (4), `c`.
const STRIDE: usize = 15;

/// The attribute quadrics of every wedge, `channels` scalar channels each, in one array.
#[derive(Debug, Clone, Default)]
pub(crate) struct AttributeQuadrics {
    channels: usize,
    data: Vec<f64>,
}

impl AttributeQuadrics {
    /// Zero quadrics for `wedges` wedges of `channels` channels.
    pub fn new(wedges: usize, channels: usize) -> Self {
        AttributeQuadrics { channels, data: vec![0.0; wedges * channels * STRIDE] }
    }

    #[inline]
    pub fn channels(&self) -> usize {
        self.channels
    }

    pub fn bytes(&self) -> usize {
        self.data.capacity() * 8
    }

    /// Append wedge `w` of `other` (same channel count) as the last wedge.
    pub fn push_from(&mut self, other: &AttributeQuadrics, w: u32) {
        debug_assert_eq!(self.channels, other.channels);
        self.data.extend_from_slice(other.slot(w));
    }

    #[inline]
    fn slot(&self, w: u32) -> &[f64] {
        let n = self.channels * STRIDE;
        &self.data[w as usize * n..(w as usize + 1) * n]
    }

    /// Hint the cache to fetch every line of wedge `w`'s quadrics (no result depends on it).
    #[inline]
    pub fn prefetch(&self, w: u32) {
        let n = self.channels * STRIDE;
        let p = self.data.as_ptr().wrapping_add(w as usize * n) as *const u8;
        for off in (0..n * 8).step_by(64) {
            prefetch_ptr(p.wrapping_add(off));
        }
        if n > 0 {
            prefetch_ptr(p.wrapping_add(n * 8 - 1));
        }
    }

    /// Add channel `ch` of a face (local positions `p`, values `s`), weighted by `scale`,
    /// to wedge `w`. A degenerate face (no well-defined gradient) adds nothing.
    #[cfg(test)]
    pub fn add_face(&mut self, w: u32, ch: usize, p: [[f64; 3]; 3], s: [f64; 3], scale: f64) {
        if let Some(frame) = FaceFrame::new(p) {
            self.add_gradient(w, ch, frame.gradient(s), scale);
        }
    }

    /// Add the linear function `(g, d)` over a face of `area` (what [`FaceFrame::gradient`]
    /// gives), weighted by `scale`, to channel `ch` of wedge `w`.
    pub fn add_gradient(&mut self, w: u32, ch: usize, (g, d, area): ([f64; 3], f64, f64), scale: f64) {
        let area = area * scale;
        let h = [g[0], g[1], g[2], -1.0];
        let n = self.channels * STRIDE;
        let q = &mut self.data[w as usize * n + ch * STRIDE..][..STRIDE];
        let mut i = 0;
        for r in 0..4 {
            for c in r..4 {
                q[i] += area * h[r] * h[c];
                i += 1;
            }
        }
        for r in 0..4 {
            q[10 + r] += area * d * h[r];
        }
        q[14] += area * d * d;
    }

    /// `Q[dst] += Q[src]` (a collapse merging `src` into `dst`).
    pub fn merge(&mut self, dst: u32, src: u32) {
        let n = self.channels * STRIDE;
        let (d, s) = (dst as usize * n, src as usize * n);
        for k in 0..n {
            self.data[d + k] += self.data[s + k];
        }
    }

    /// `Σ_channels (Q[w1] + Q[w2])(x, a[ch])`, clamped at 0 per channel.
    pub fn eval_pair(&self, w1: u32, w2: u32, x: [f64; 3], a: &[f64]) -> f64 {
        let (q1, q2) = (self.slot(w1), self.slot(w2));
        let mut e = 0.0;
        for ((c1, c2), &ach) in q1.chunks_exact(STRIDE).zip(q2.chunks_exact(STRIDE)).zip(a) {
            e += eval_channel(c1.try_into().expect("stride"), c2.try_into().expect("stride"), x, ach);
        }
        e
    }
}

/// `(Q1 + Q2)(x, a)` of one channel, clamped at 0 (unrolled: this is the attribute path's
/// innermost loop).
#[inline]
fn eval_channel(q1: &[f64; STRIDE], q2: &[f64; STRIDE], x: [f64; 3], a: f64) -> f64 {
    let m: [f64; STRIDE] = std::array::from_fn(|i| q1[i] + q2[i]);
    let [x0, x1, x2] = x;
    // Upper triangle row by row: 00 01 02 03 11 12 13 22 23 33, then b, then c.
    let square = m[0] * x0 * x0 + m[4] * x1 * x1 + m[7] * x2 * x2 + m[9] * a * a;
    let cross =
        m[1] * x0 * x1 + m[2] * x0 * x2 + m[3] * x0 * a + m[5] * x1 * x2 + m[6] * x1 * a + m[8] * x2 * a;
    let linear = m[10] * x0 + m[11] * x1 + m[12] * x2 + m[13] * a;
    (square + 2.0 * (cross + linear) + m[14]).max(0.0)
}

/// What the gradient of any attribute over one face needs from its geometry, computed once
/// per face for all its channels.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FaceFrame {
    p0: [f64; 3],
    e1: [f64; 3],
    e2: [f64; 3],
    a: f64,
    b: f64,
    c: f64,
    det: f64,
}

impl FaceFrame {
    /// None for a degenerate face (no well-defined gradient).
    pub fn new(p: [[f64; 3]; 3]) -> Option<Self> {
        let e1 = [p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]];
        let e2 = [p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]];
        let (a, b, c) = (dot(e1, e1), dot(e1, e2), dot(e2, e2));
        let det = a * c - b * b;
        if det.is_nan() || det <= 1e-24 * a * c || !det.is_finite() {
            return None;
        }
        Some(FaceFrame { p0: p[0], e1, e2, a, b, c, det })
    }

    /// The linear function `s(x) = g·x + d` (g in the face plane) interpolating `s` at the
    /// corners, and the face area.
    pub fn gradient(&self, s: [f64; 3]) -> ([f64; 3], f64, f64) {
        let FaceFrame { p0, e1, e2, a, b, c, det } = *self;
        let (r1, r2) = (s[1] - s[0], s[2] - s[0]);
        let al = (c * r1 - b * r2) / det;
        let be = (a * r2 - b * r1) / det;
        let g = [al * e1[0] + be * e2[0], al * e1[1] + be * e2[1], al * e1[2] + be * e2[2]];
        let d = s[0] - dot(g, p0);
        (g, d, 0.5 * det.sqrt())
    }
}

/// The linear function `s(x) = g·x + d` (g in the face plane) interpolating `s` at the
/// corners `p`, and the face area; None for a degenerate face.
#[cfg(test)]
pub(crate) fn gradient(p: [[f64; 3]; 3], s: [f64; 3]) -> Option<([f64; 3], f64, f64)> {
    FaceFrame::new(p).map(|f| f.gradient(s))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gradient_interpolates_the_corners() {
        let p = [[0.1, 0.2, 0.3], [1.0, 0.5, -0.2], [0.3, 1.1, 0.4]];
        let s = [0.25, -1.0, 2.0];
        let (g, d, area) = gradient(p, s).unwrap();
        for k in 0..3 {
            let v = g[0] * p[k][0] + g[1] * p[k][1] + g[2] * p[k][2] + d;
            assert!((v - s[k]).abs() < 1e-12, "{k}: {v} vs {}", s[k]);
        }
        assert!(area > 0.0);
    }

    #[test]
    fn linear_attribute_on_a_plane_costs_nothing() {
        // Two faces of the plane z = 0 with u = 2x + y: any (x, u(x)) has zero error, a
        // wrong value costs area · Δ².
        let u = |p: [f64; 3]| 2.0 * p[0] + p[1];
        let f1 = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let f2 = [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
        let mut q = AttributeQuadrics::new(2, 1);
        q.add_face(0, 0, f1, f1.map(u), 1.0);
        q.add_face(1, 0, f2, f2.map(u), 1.0);
        let x = [0.4, 0.7, 0.0];
        assert!(q.eval_pair(0, 1, x, &[u(x)]) < 1e-20);
        let e = q.eval_pair(0, 1, x, &[u(x) + 0.1]);
        assert!((e - 1.0 * 0.01).abs() < 1e-12, "{e}");
        q.merge(0, 1);
        assert!((q.eval_pair(0, 0, x, &[u(x) + 0.1]) - 2.0 * 0.01).abs() < 1e-12);
    }

    #[test]
    fn degenerate_face_has_no_gradient() {
        let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
        assert!(gradient(p, [0.0, 1.0, 2.0]).is_none());
    }
}
