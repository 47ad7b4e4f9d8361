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

    #[inline]
    fn slot(&self, w: u32) -> &[f64] {
        let n = self.channels * STRIDE;
        &self.data[w as usize * n..(w as usize + 1) * n]
    }

    /// Add channel `ch` of a face (local positions `p`, values `s`), weighted by `scale`,
    /// to wedge `w`. A degenerate face (no well-defined gradient) adds nothing.
    pub fn add_face(&mut self, w: u32, ch: usize, p: [[f64; 3]; 3], s: [f64; 3], scale: f64) {
        let Some((g, d, area)) = gradient(p, s) else { return };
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
        for (ch, &ach) in a.iter().enumerate().take(self.channels) {
            let o = ch * STRIDE;
            let z = [x[0], x[1], x[2], ach];
            let mut s = q1[o + 14] + q2[o + 14];
            let mut i = 0;
            for r in 0..4 {
                for c in r..4 {
                    let m = q1[o + i] + q2[o + i];
                    s += if r == c { m * z[r] * z[r] } else { 2.0 * m * z[r] * z[c] };
                    i += 1;
                }
                s += 2.0 * (q1[o + 10 + r] + q2[o + 10 + r]) * z[r];
            }
            e += s.max(0.0);
        }
        e
    }
}

/// The linear function `s(x) = g·x + d` (g in the face plane) interpolating `s` at the
/// corners `p`, and the face area; None for a degenerate face.
pub(crate) fn gradient(p: [[f64; 3]; 3], s: [f64; 3]) -> Option<([f64; 3], f64, f64)> {
    let e1 = [p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]];
    let e2 = [p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let (a, b, c) = (dot(e1, e1), dot(e1, e2), dot(e2, e2));
    let det = a * c - b * b;
    if det.is_nan() || det <= 1e-24 * a * c || !det.is_finite() {
        return None;
    }
    let (r1, r2) = (s[1] - s[0], s[2] - s[0]);
    let al = (c * r1 - b * r2) / det;
    let be = (a * r2 - b * r1) / det;
    let g = [al * e1[0] + be * e2[0], al * e1[1] + be * e2[1], al * e1[2] + be * e2[2]];
    let d = s[0] - dot(g, p[0]);
    Some((g, d, 0.5 * det.sqrt()))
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
