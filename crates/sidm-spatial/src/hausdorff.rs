//! Two-sided geometric error between a source mesh `a` and another mesh `b` (SPEC §7):
//! Hausdorff max, mean and RMS of point-to-surface distances over samples of *both*
//! surfaces, as fractions of the source's bounding-box diagonal (used vertices only).
//!
//! ```text
//! diag = bbox diagonal of a's used vertices
//! na   = clamp(per_face * |F_a|, min, max)     nb likewise (or explicit counts)
//! a->b: d_i = dist(sample_i(a), surface b), i < na    (rayon, fixed chunks)
//! b->a: d_j = dist(sample_j(b), surface a), j < nb
//! one side: max d, mean d, sqrt(mean d^2)            (sums in sample order)
//! two-sided: max of both; mean and RMS pooled over all na + nb samples
//! ```
//!
//! Sampling `b` is what reveals fold-overs and spikes of a simplified mesh; sampling `a`
//! reveals lost features. Both directions are needed.

use crate::sampling::{sample_count, SurfaceSampler};
use crate::{SpatialError, TriangleBvh};
use rayon::prelude::*;
use sidm_mesh::Mesh;

/// Options of [`two_sided_error`].
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorOptions {
    /// Samples per face of the sampled side (default 10).
    pub samples_per_face: f64,
    /// Lower clamp of the per-side sample count (default 1000).
    pub min_samples: usize,
    /// Upper clamp of the per-side sample count (default 1,000,000).
    pub max_samples: usize,
    /// Explicit sample count on `a` (overrides the per-face rule).
    pub samples_a: Option<usize>,
    /// Explicit sample count on `b` (overrides the per-face rule).
    pub samples_b: Option<usize>,
    /// Seed of the sampler (the same seed is used on both sides).
    pub seed: u64,
}

impl Default for ErrorOptions {
    fn default() -> Self {
        ErrorOptions {
            samples_per_face: 10.0,
            min_samples: 1000,
            max_samples: 1_000_000,
            samples_a: None,
            samples_b: None,
            seed: 0x5EED_5EED,
        }
    }
}

impl ErrorOptions {
    /// The sample counts of the source side (`faces_a` faces) and the other side.
    fn counts(&self, faces_a: usize, faces_b: usize) -> (usize, usize) {
        let count = |faces: usize, explicit: Option<usize>| {
            explicit.unwrap_or_else(|| {
                sample_count(faces, self.samples_per_face, self.min_samples, self.max_samples)
            })
        };
        (count(faces_a, self.samples_a), count(faces_b, self.samples_b))
    }
}

/// Distances of one direction, as fractions of the source diagonal.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OneSided {
    pub max: f64,
    pub mean: f64,
    pub rms: f64,
    pub samples: usize,
}

/// The two-sided geometric error of [`two_sided_error`] (fractions of `diagonal`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GeometricError {
    /// max(a_to_b.max, b_to_a.max): the symmetric Hausdorff distance (sampled).
    pub hausdorff_max: f64,
    /// Mean distance pooled over the samples of both sides.
    pub hausdorff_mean: f64,
    /// RMS distance pooled over the samples of both sides.
    pub hausdorff_rms: f64,
    /// Samples of `a` measured against `b`.
    pub a_to_b: OneSided,
    /// Samples of `b` measured against `a`.
    pub b_to_a: OneSided,
    /// Total samples (both sides).
    pub samples: usize,
    /// The normalising length: the source's bounding-box diagonal (absolute units).
    pub diagonal: f64,
}

/// Two-sided error of `b` against the source `a` (see the module docs).
pub fn two_sided_error(a: &Mesh, b: &Mesh, opts: &ErrorOptions) -> Result<GeometricError, SpatialError> {
    if a.faces.is_empty() || b.faces.is_empty() {
        return Err(SpatialError::NoFaces);
    }
    ErrorSource::new(a)?.error(b, opts)
}

/// The source side of [`two_sided_error`], prepared once for many meshes measured
/// against the same source (the states of a decimation): its BVH and its diagonal.
/// [`ErrorSource::error`] gives what [`two_sided_error`] gives, bit for bit.
#[derive(Debug, Clone)]
pub struct ErrorSource {
    mesh: Mesh,
    bvh: TriangleBvh,
    diagonal: f64,
}

impl ErrorSource {
    pub fn new(a: &Mesh) -> Result<Self, SpatialError> {
        let diagonal = a.diagonal();
        if a.faces.is_empty() {
            return Err(SpatialError::NoFaces);
        }
        if diagonal.is_nan() || diagonal <= 0.0 {
            return Err(SpatialError::ZeroDiagonal);
        }
        let mesh = Mesh::new(a.positions.clone(), a.faces.clone());
        Ok(ErrorSource { bvh: TriangleBvh::from_mesh(&mesh)?, mesh, diagonal })
    }

    /// The source's bounding-box diagonal (used vertices), the unit of every error.
    pub fn diagonal(&self) -> f64 {
        self.diagonal
    }

    /// The two-sided error of `b` against the source (see the module docs).
    pub fn error(&self, b: &Mesh, opts: &ErrorOptions) -> Result<GeometricError, SpatialError> {
        if b.faces.is_empty() {
            return Err(SpatialError::NoFaces);
        }
        let (a, diagonal) = (&self.mesh, self.diagonal);
        let bvh_b = TriangleBvh::from_mesh(b)?;
        let (na, nb) = opts.counts(a.faces.len(), b.faces.len());
        let (ab, ba) =
            rayon::join(|| one_sided(a, &bvh_b, na, opts.seed), || one_sided(b, &self.bvh, nb, opts.seed));
        let (ab, ba) = (ab?, ba?);
        let n = (ab.samples + ba.samples) as f64;
        let pooled_sum = ab.sum + ba.sum;
        let pooled_sq = ab.sum_sq + ba.sum_sq;
        Ok(GeometricError {
            hausdorff_max: ab.max.max(ba.max) / diagonal,
            hausdorff_mean: pooled_sum / n / diagonal,
            hausdorff_rms: (pooled_sq / n).sqrt() / diagonal,
            a_to_b: ab.normalised(diagonal),
            b_to_a: ba.normalised(diagonal),
            samples: ab.samples + ba.samples,
            diagonal,
        })
    }

    /// `self.error(b, opts).hausdorff_max`, bit for bit, at a fraction of the cost: only
    /// the samples that can raise the running maximum are measured (see [`one_sided_max`]).
    pub fn hausdorff_max(&self, b: &Mesh, opts: &ErrorOptions) -> Result<f64, SpatialError> {
        if b.faces.is_empty() {
            return Err(SpatialError::NoFaces);
        }
        let bvh_b = TriangleBvh::from_mesh(b)?;
        let (na, nb) = opts.counts(self.mesh.faces.len(), b.faces.len());
        let (ab, ba) = rayon::join(
            || one_sided_max(&self.mesh, &bvh_b, na, opts.seed),
            || one_sided_max(b, &self.bvh, nb, opts.seed),
        );
        Ok(ab?.max(ba?) / self.diagonal)
    }
}

/// Raw sums of one direction (absolute units).
struct Sums {
    max: f64,
    sum: f64,
    sum_sq: f64,
    samples: usize,
}

impl Sums {
    fn normalised(&self, diagonal: f64) -> OneSided {
        let n = self.samples.max(1) as f64;
        OneSided {
            max: self.max / diagonal,
            mean: self.sum / n / diagonal,
            rms: (self.sum_sq / n).sqrt() / diagonal,
            samples: self.samples,
        }
    }
}

/// Samples of `from` measured against `to`. Fixed chunks of consecutive samples are
/// measured in parallel, each walking its samples in order (consecutive samples lie on the
/// same or nearby faces, so each sample's face search starts from the last one's and its
/// closest-point query from the last one's answer; both give what a search from scratch
/// gives), and summed in sample order, so the result does not depend on the thread count.
fn one_sided(from: &Mesh, to: &TriangleBvh, n: usize, seed: u64) -> Result<Sums, SpatialError> {
    const CHUNK: usize = 4096;
    let sampler = SurfaceSampler::new(&from.positions, &from.faces, seed)?;
    let chunks: Vec<Vec<f64>> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let (mut face, mut hint) = (0, u32::MAX);
            (c * CHUNK..((c + 1) * CHUNK).min(n))
                .map(|i| {
                    let (p, f) = sampler.point_from(i, n, face);
                    let hit = to.closest_point_near(p, hint);
                    (face, hint) = (f, hit.face);
                    hit.distance_sq.sqrt()
                })
                .collect()
        })
        .collect();
    let mut s = Sums { max: 0.0, sum: 0.0, sum_sq: 0.0, samples: n };
    for d in chunks.into_iter().flatten() {
        s.max = s.max.max(d);
        s.sum += d;
        s.sum_sq += d * d;
    }
    Ok(s)
}

/// The largest distance of [`one_sided`] (the same value): within each chunk, a sample
/// whose distance to the last measured sample's nearest face is already within the chunk's
/// running maximum cannot raise it (its own nearest face is no farther) and is not
/// searched for; the others are, as in [`one_sided`].
fn one_sided_max(from: &Mesh, to: &TriangleBvh, n: usize, seed: u64) -> Result<f64, SpatialError> {
    const CHUNK: usize = 4096;
    let sampler = SurfaceSampler::new(&from.positions, &from.faces, seed)?;
    let maxima: Vec<f64> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let (mut face, mut hint, mut max2) = (0, u32::MAX, 0.0f64);
            for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
                let (p, f) = sampler.point_from(i, n, face);
                face = f;
                if to.face_distance_sq(p, hint).is_some_and(|d| d <= max2) {
                    continue;
                }
                let hit = to.closest_point_near(p, hint);
                hint = hit.face;
                max2 = max2.max(hit.distance_sq);
            }
            max2.sqrt()
        })
        .collect();
    Ok(maxima.into_iter().fold(0.0, f64::max))
}

#[cfg(test)]
mod tests {
    use super::*;
    use sidm_mesh::shapes::{icosphere, torus};

    #[test]
    fn a_mesh_against_itself_is_zero() {
        let m = torus(1.0, 0.3, 40, 12);
        let e = two_sided_error(&m, &m, &ErrorOptions::default()).unwrap();
        // Zero up to the rounding of the barycentric sample positions.
        assert!(e.hausdorff_max < 1e-14, "{}", e.hausdorff_max);
        assert!(e.hausdorff_rms <= e.hausdorff_max);
        assert_eq!(e.samples, 2 * 9600);
    }

    #[test]
    fn concentric_spheres() {
        // Radius 1 and 1 + delta: every distance is about delta (exactly delta at the
        // vertices; the flat faces of the inner sphere sit slightly inside).
        let delta = 0.01;
        let a = icosphere(5, 1.0);
        let b = icosphere(5, 1.0 + delta);
        let e = two_sided_error(&a, &b, &ErrorOptions::default()).unwrap();
        let diag = a.diagonal();
        let expected = delta / diag;
        for v in [e.hausdorff_max, e.hausdorff_mean, e.hausdorff_rms, e.a_to_b.rms, e.b_to_a.rms] {
            assert!((v - expected).abs() < 0.05 * expected, "{v} vs {expected}");
        }
        assert!(e.hausdorff_max >= e.hausdorff_rms && e.hausdorff_rms >= e.hausdorff_mean);
        assert_eq!(e.diagonal, diag);
    }

    #[test]
    fn unreferenced_vertices_do_not_matter() {
        let a = icosphere(3, 1.0);
        let mut b = a.clone();
        b.positions.push([100.0, 100.0, 100.0]);
        let e = two_sided_error(&a, &b, &ErrorOptions::default()).unwrap();
        assert!(e.hausdorff_max < 1e-14, "{}", e.hausdorff_max);
        assert_eq!(e.diagonal, a.diagonal());
    }

    #[test]
    fn deterministic_across_thread_counts() {
        let a = torus(1.0, 0.3, 48, 16);
        let b = torus(1.0, 0.31, 20, 8);
        let opts = ErrorOptions::default();
        let run = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| two_sided_error(&a, &b, &opts).unwrap())
        };
        let one = run(1);
        assert_eq!(one, run(2));
        assert_eq!(one, run(3));
        assert!(one.hausdorff_rms > 0.0);
    }

    #[test]
    fn the_maximum_alone_equals_the_full_measure_bit_for_bit() {
        let a = torus(1.0, 0.3, 64, 20);
        let source = ErrorSource::new(&a).unwrap();
        for b in [torus(1.0, 0.31, 20, 8), torus(1.02, 0.27, 33, 9), icosphere(3, 1.2), a.clone()] {
            for opts in [
                ErrorOptions::default(),
                ErrorOptions { samples_a: Some(50_000), samples_b: Some(7), ..Default::default() },
            ] {
                let full = source.error(&b, &opts).unwrap();
                assert_eq!(full, two_sided_error(&a, &b, &opts).unwrap());
                assert_eq!(source.hausdorff_max(&b, &opts).unwrap().to_bits(), full.hausdorff_max.to_bits());
            }
        }
    }

    #[test]
    fn explicit_sample_counts() {
        let a = icosphere(2, 1.0);
        let opts = ErrorOptions { samples_a: Some(123), samples_b: Some(45), ..Default::default() };
        let e = two_sided_error(&a, &a, &opts).unwrap();
        assert_eq!((e.a_to_b.samples, e.b_to_a.samples, e.samples), (123, 45, 168));
    }

    #[test]
    fn empty_and_degenerate_inputs_are_errors() {
        let a = icosphere(1, 1.0);
        let empty = Mesh::default();
        assert_eq!(two_sided_error(&a, &empty, &ErrorOptions::default()), Err(SpatialError::NoFaces));
        let point = Mesh::new(vec![[1.0; 3]; 3], vec![[0, 1, 2]]);
        assert_eq!(two_sided_error(&point, &a, &ErrorOptions::default()), Err(SpatialError::ZeroDiagonal));
    }
}
