//! Deterministic, area-proportional surface sampling, stratified along the cumulative
//! area (a 1-D jittered grid over the faces laid end to end).
//!
//! ```text
//! A[f]   = area of f (0 for a zero-area face, SPEC §1)      cum = prefix sums of A
//! sample i of n, rng = SplitMix64::stream(seed, i):
//!   t    = (i + u0) / n * total          -> face f = first with cum[f] > t
//!   s    = sqrt(u1); barycentric (1 - s, s (1 - u2), s u2) on f
//! ```
//!
//! Sample `i` depends only on `(seed, i)`, so samples can be generated in any order and
//! on any number of threads. Zero-area faces are never drawn; unreferenced vertices never
//! matter because sampling is on faces.

use crate::triangle::{cross, dot, sub};
use crate::{SpatialError, SplitMix64};

/// A sampler over the faces of a mesh; [`SurfaceSampler::point`] gives sample `i` of `n`.
#[derive(Debug, Clone)]
pub struct SurfaceSampler<'a> {
    positions: &'a [[f64; 3]],
    faces: &'a [[u32; 3]],
    cumulative: Vec<f64>,
    seed: u64,
}

impl<'a> SurfaceSampler<'a> {
    pub fn new(positions: &'a [[f64; 3]], faces: &'a [[u32; 3]], seed: u64) -> Result<Self, SpatialError> {
        let mut cumulative = Vec::with_capacity(faces.len());
        let mut total = 0.0;
        for (face, f) in faces.iter().enumerate() {
            for &v in f {
                if v as usize >= positions.len() {
                    return Err(SpatialError::IndexOutOfRange { face, index: v, vertices: positions.len() });
                }
            }
            let [a, b, c] = f.map(|v| positions[v as usize]);
            if !a.iter().chain(&b).chain(&c).all(|x| x.is_finite()) {
                let bad = f.iter().find(|&&v| !positions[v as usize].iter().all(|x| x.is_finite()));
                return Err(SpatialError::NonFinite { vertex: *bad.unwrap_or(&f[0]) as usize });
            }
            if !sidm_mesh::is_zero_area(a, b, c) {
                let n = cross(sub(b, a), sub(c, a));
                total += 0.5 * dot(n, n).sqrt();
            }
            cumulative.push(total);
        }
        if total <= 0.0 {
            return Err(SpatialError::NoArea);
        }
        Ok(SurfaceSampler { positions, faces, cumulative, seed })
    }

    /// Total area of the non-degenerate faces.
    pub fn area(&self) -> f64 {
        *self.cumulative.last().unwrap_or(&0.0)
    }

    /// Sample `i` of `n` (`i < n`): the point and the face it lies on.
    pub fn point(&self, i: usize, n: usize) -> ([f64; 3], u32) {
        self.point_from(i, n, 0)
    }

    /// [`Self::point`] when the face of sample `i` is known to be at least `from` (the
    /// face of an earlier sample of the same `n`: faces never decrease with `i`). The
    /// face is found by galloping from `from` instead of a search over every face; the
    /// sample is the same.
    pub fn point_from(&self, i: usize, n: usize, from: u32) -> ([f64; 3], u32) {
        debug_assert!(i < n);
        let mut rng = SplitMix64::stream(self.seed, i as u64);
        let total = self.area();
        let t = (i as f64 + rng.next_f64()) / n as f64 * total;
        let mut f = self.face_at(t, from as usize);
        if f >= self.faces.len() {
            // t rounded up to the total: take the last face with area.
            f = self.cumulative.partition_point(|&c| c < total);
        }
        let [a, b, c] = self.faces[f].map(|v| self.positions[v as usize]);
        let s = rng.next_f64().sqrt();
        let u2 = rng.next_f64();
        let (wa, wb, wc) = (1.0 - s, s * (1.0 - u2), s * u2);
        let p = [
            wa * a[0] + wb * b[0] + wc * c[0],
            wa * a[1] + wb * b[1] + wc * c[1],
            wa * a[2] + wb * b[2] + wc * c[2],
        ];
        (p, f as u32)
    }

    /// The first face with `cumulative > t`, known to be at least `from`: a galloping
    /// search from there (the same face as a binary search over all of them).
    fn face_at(&self, t: f64, from: usize) -> usize {
        let c = &self.cumulative;
        // The answer is at least `lo` (checked: a wrong guess falls back to 0).
        let mut lo = if from < c.len() && (from == 0 || c[from - 1] <= t) { from } else { 0 };
        let mut step = 1;
        let hi = loop {
            let probe = lo + step - 1;
            if probe >= c.len() {
                break c.len();
            }
            if c[probe] > t {
                break probe;
            }
            lo = probe + 1;
            step *= 2;
        };
        lo + c[lo..hi].partition_point(|&x| x <= t)
    }
}

/// `n` deterministic area-proportional samples of the surface (see the module docs).
pub fn sample_surface(
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    n: usize,
    seed: u64,
) -> Result<Vec<[f64; 3]>, SpatialError> {
    let sampler = SurfaceSampler::new(positions, faces, seed)?;
    Ok((0..n).map(|i| sampler.point(i, n).0).collect())
}

/// The default sample count of one side: `clamp(per_face * faces, min, max)`.
pub fn sample_count(faces: usize, per_face: f64, min: usize, max: usize) -> usize {
    ((per_face * faces as f64).round() as usize).clamp(min, max.max(min))
}

#[cfg(test)]
mod tests {
    use super::*;
    use sidm_mesh::shapes::{grid, icosphere};

    #[test]
    fn deterministic_and_seed_dependent() {
        let m = icosphere(2, 1.0);
        let a = sample_surface(&m.positions, &m.faces, 1000, 42).unwrap();
        let b = sample_surface(&m.positions, &m.faces, 1000, 42).unwrap();
        let c = sample_surface(&m.positions, &m.faces, 1000, 43).unwrap();
        assert_eq!(a, b);
        assert_ne!(a, c);
    }

    #[test]
    fn samples_lie_on_the_surface_and_are_area_proportional() {
        // Grid [0,2]^2 plus a far-away tiny triangle: the triangle's share is its area.
        let mut m = grid(4, 4, 2.0);
        let base = m.positions.len() as u32;
        m.positions.extend_from_slice(&[[10.0, 0.0, 0.0], [12.0, 0.0, 0.0], [10.0, 0.4, 0.0]]);
        m.faces.push([base, base + 1, base + 2]); // area 0.4, total 4.4
        let n = 44_000;
        let pts = sample_surface(&m.positions, &m.faces, n, 1).unwrap();
        let far = pts.iter().filter(|p| p[0] >= 10.0).count();
        // Stratified: the far triangle gets n * 0.4 / 4.4 samples, within one.
        assert!((far as f64 - 4000.0).abs() <= 1.0, "far {far}");
        for p in &pts {
            assert_eq!(p[2], 0.0);
            assert!(p[0] >= 0.0 && p[1] >= 0.0);
        }
    }

    #[test]
    fn zero_area_faces_are_never_sampled() {
        let positions = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [5.0, 5.0, 5.0],
            [6.0, 6.0, 6.0],
            [7.0, 7.0, 7.0],
        ];
        let faces = vec![[3, 4, 5], [0, 1, 2], [3, 5, 4]];
        let s = SurfaceSampler::new(&positions, &faces, 9).unwrap();
        for i in 0..1000 {
            assert_eq!(s.point(i, 1000).1, 1);
        }
        assert_eq!(SurfaceSampler::new(&positions, &[[3, 4, 5]], 0).err(), Some(SpatialError::NoArea));
    }

    #[test]
    fn a_walk_from_an_earlier_face_finds_the_same_samples() {
        let mut m = grid(30, 20, 2.0);
        // Zero-area faces in between (never drawn) and one far face.
        m.faces.insert(100, [0, 0, 1]);
        m.faces.insert(7, [5, 5, 5]);
        let s = SurfaceSampler::new(&m.positions, &m.faces, 3).unwrap();
        for n in [1, 7, 1000, 5003] {
            let mut face = 0;
            for i in 0..n {
                let (p, f) = s.point(i, n);
                assert_eq!(s.point_from(i, n, face), (p, f), "sample {i} of {n}");
                // A wrong guess (past the answer) falls back to a full search.
                assert_eq!(s.point_from(i, n, f + 3).1, f);
                face = f;
            }
        }
    }

    #[test]
    fn counts_are_clamped() {
        assert_eq!(sample_count(50, 10.0, 1000, 1_000_000), 1000);
        assert_eq!(sample_count(5000, 10.0, 1000, 1_000_000), 50_000);
        assert_eq!(sample_count(500_000, 10.0, 1000, 1_000_000), 1_000_000);
    }
}
