//! Closest point on a triangle: Ericson, *Real-Time Collision Detection* (2005), §5.1.5.
//!
//! ```text
//! classify p against the Voronoi regions of the triangle, cheapest first:
//!   vertex a, vertex b, edge ab, vertex c, edge ac, edge bc, else the face interior
//! degenerate triangle (zero area, a NaN from 0/0): closest point on its three segments
//! ```

/// The closest point of triangle `(a, b, c)` to `p`, and the squared distance. Exact up
/// to f64 rounding; a degenerate (zero-area) triangle is treated as its three segments.
#[inline]
pub fn closest_point_on_triangle(p: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> ([f64; 3], f64) {
    let q = ericson(p, a, b, c);
    let q = if q.iter().all(|x| x.is_finite()) { q } else { segments(p, a, b, c) };
    (q, dist2(p, q))
}

#[inline]
fn ericson(p: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> [f64; 3] {
    let ab = sub(b, a);
    let ac = sub(c, a);
    let ap = sub(p, a);
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = sub(p, b);
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return axpy(a, v, ab);
    }
    let cp = sub(p, c);
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return axpy(a, w, ac);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return axpy(b, w, sub(c, b));
    }
    let sum = va + vb + vc;
    if sum <= 0.0 {
        // Zero area: no interior region.
        return [f64::NAN; 3];
    }
    let denom = 1.0 / sum;
    let v = vb * denom;
    let w = vc * denom;
    axpy(axpy(a, v, ab), w, ac)
}

/// Closest point over the three segments (degenerate triangles only).
fn segments(p: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> [f64; 3] {
    let mut best = a;
    let mut best_d = f64::INFINITY;
    for (s, e) in [(a, b), (b, c), (c, a)] {
        let d = sub(e, s);
        let len2 = dot(d, d);
        let t = if len2 > 0.0 { (dot(sub(p, s), d) / len2).clamp(0.0, 1.0) } else { 0.0 };
        let q = axpy(s, t, d);
        let dq = dist2(p, q);
        if dq < best_d {
            best_d = dq;
            best = q;
        }
    }
    best
}

pub(crate) use sidm_mesh::vec3::{cross, dot, sub};

#[inline]
fn axpy(a: [f64; 3], t: f64, d: [f64; 3]) -> [f64; 3] {
    [a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2]]
}

#[inline]
pub(crate) fn dist2(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = sub(a, b);
    dot(d, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    const A: [f64; 3] = [0.0, 0.0, 0.0];
    const B: [f64; 3] = [1.0, 0.0, 0.0];
    const C: [f64; 3] = [0.0, 1.0, 0.0];

    #[test]
    fn regions() {
        // Interior: straight projection.
        let (q, d) = closest_point_on_triangle([0.25, 0.25, 2.0], A, B, C);
        assert_eq!(q, [0.25, 0.25, 0.0]);
        assert_eq!(d, 4.0);
        // Vertex regions.
        assert_eq!(closest_point_on_triangle([-1.0, -1.0, 0.0], A, B, C).0, A);
        assert_eq!(closest_point_on_triangle([2.0, -0.5, 0.0], A, B, C).0, B);
        assert_eq!(closest_point_on_triangle([-0.5, 2.0, 0.0], A, B, C).0, C);
        // Edge regions.
        assert_eq!(closest_point_on_triangle([0.5, -1.0, 0.0], A, B, C).0, [0.5, 0.0, 0.0]);
        assert_eq!(closest_point_on_triangle([-1.0, 0.5, 0.0], A, B, C).0, [0.0, 0.5, 0.0]);
        let (q, _) = closest_point_on_triangle([1.0, 1.0, 0.0], A, B, C);
        assert!((q[0] - 0.5).abs() < 1e-15 && (q[1] - 0.5).abs() < 1e-15);
    }

    #[test]
    fn degenerate_triangles() {
        // Collinear.
        let (q, d) = closest_point_on_triangle([0.5, 1.0, 0.0], A, B, [2.0, 0.0, 0.0]);
        assert_eq!(q, [0.5, 0.0, 0.0]);
        assert_eq!(d, 1.0);
        // Two equal vertices.
        let (q, d) = closest_point_on_triangle([0.5, 1.0, 0.0], A, A, B);
        assert_eq!(q, [0.5, 0.0, 0.0]);
        assert_eq!(d, 1.0);
        // A point.
        let (q, d) = closest_point_on_triangle([0.0, 3.0, 4.0], A, A, A);
        assert_eq!(q, A);
        assert_eq!(d, 25.0);
    }

    #[test]
    fn never_farther_than_vertices_and_on_plane() {
        let mut r = crate::SplitMix64::new(3);
        let mut pt = || [r.next_f64() * 4.0 - 2.0, r.next_f64() * 4.0 - 2.0, r.next_f64() * 4.0 - 2.0];
        for _ in 0..2000 {
            let (a, b, c, p) = (pt(), pt(), pt(), pt());
            let (q, d) = closest_point_on_triangle(p, a, b, c);
            for v in [a, b, c] {
                assert!(d <= dist2(p, v) * (1.0 + 1e-12));
            }
            // q lies in the plane of the triangle.
            let n = cross(sub(b, a), sub(c, a));
            let nn = dot(n, n).sqrt();
            assert!(dot(sub(q, a), n).abs() / nn < 1e-9);
        }
    }
}
