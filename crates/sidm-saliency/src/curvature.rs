//! Mean curvature per vertex (SPEC §2), signed, convex positive, behind one interface.
//!
//! Both estimators share the same stencil set: the faces of non-zero area (SPEC §1,
//! [`sidm_mesh::is_zero_area`]). A vertex that no such face uses is *unreferenced* here and
//! gets `NaN`; it is excluded from saliency, entropy and bin counts.
//!
//! ```text
//! faces   := faces with non-zero area
//! ring(i) := faces containing i            (CSR, face order)
//! n_i     := normalise(sum_{f in ring(i)} (b-a)x(c-a))      (0 stays 0 -> H = 0)
//! H_i     := taubin(i) or cotan(i)          (rayon over vertices, one vertex per task)
//! ```
//!
//! Each vertex is computed by one sequential loop over its own ring, so the result does not
//! depend on the thread count.

use crate::face_ring::FaceRing;
use crate::neighbourhood::Neighbourhood;
use crate::{cotan, taubin};
use rayon::prelude::*;
use sidm_mesh::vec3::{cross, norm, sub};

/// The mean-curvature estimator (SPEC §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub enum CurvatureKind {
    /// Taubin 1995 (the default; what Lee et al. used).
    #[default]
    Taubin,
    /// Meyer et al. 2003 cotangent Laplacian over the mixed Voronoi area.
    Cotan,
}

impl CurvatureKind {
    /// The CLI / JSON name: `taubin` or `cotan`.
    pub fn name(self) -> &'static str {
        match self {
            CurvatureKind::Taubin => "taubin",
            CurvatureKind::Cotan => "cotan",
        }
    }
}

impl std::str::FromStr for CurvatureKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "taubin" => Ok(CurvatureKind::Taubin),
            "cotan" => Ok(CurvatureKind::Cotan),
            _ => Err(format!("unknown curvature estimator `{s}` (expected taubin or cotan)")),
        }
    }
}

/// Signed mean curvature H per vertex (convex positive), `NaN` for vertices not used by a
/// face of non-zero area. `faces` indices must be `< positions.len()` (a
/// [`sidm_mesh::clean`]ed mesh); out-of-range faces are ignored in release builds.
pub fn mean_curvature(positions: &[[f64; 3]], faces: &[[u32; 3]], kind: CurvatureKind) -> Vec<f64> {
    mean_curvature_in(&Neighbourhood::new(positions, faces), positions, faces, kind)
}

/// [`mean_curvature`] over the face table of `nb`, built for the same positions and faces.
pub fn mean_curvature_in(
    nb: &Neighbourhood,
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    kind: CurvatureKind,
) -> Vec<f64> {
    (0..positions.len())
        .into_par_iter()
        .with_min_len(256)
        .map(|v| curvature_at(positions, faces, &nb.faces, v, kind))
        .collect()
}

/// [`mean_curvature`] of a mesh that differs from a previous one only around the vertices
/// in `affected`: those are recomputed, every other vertex keeps its value from
/// `previous` (same length as `positions`). The caller guarantees that no other vertex's
/// stencil changed (its non-zero-area faces and their corners' positions), so the result
/// is bit-identical to [`mean_curvature`] on the new mesh; each vertex is one sequential
/// loop either way. Indices out of range are ignored.
pub fn mean_curvature_update(
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    kind: CurvatureKind,
    previous: &[f64],
    affected: &[u32],
) -> Vec<f64> {
    mean_curvature_update_in(
        &Neighbourhood::new(positions, faces),
        positions,
        faces,
        kind,
        previous,
        affected,
    )
}

/// [`mean_curvature_update`] over the face table of `nb`, built for the new positions and
/// faces.
pub fn mean_curvature_update_in(
    nb: &Neighbourhood,
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    kind: CurvatureKind,
    previous: &[f64],
    affected: &[u32],
) -> Vec<f64> {
    let ring = &nb.faces;
    let mut out = previous.to_vec();
    out.resize(positions.len(), f64::NAN);
    let fresh: Vec<f64> = affected
        .par_iter()
        .with_min_len(256)
        .map(|&v| {
            if (v as usize) < positions.len() {
                curvature_at(positions, faces, ring, v as usize, kind)
            } else {
                f64::NAN
            }
        })
        .collect();
    for (&v, c) in affected.iter().zip(fresh) {
        if (v as usize) < positions.len() {
            out[v as usize] = c;
        }
    }
    out
}

/// The curvature of vertex `v` over its ring (`NaN` when no non-zero-area face uses it).
fn curvature_at(
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    ring: &FaceRing,
    v: usize,
    kind: CurvatureKind,
) -> f64 {
    let fs = ring.faces_of(v);
    if fs.is_empty() {
        return f64::NAN;
    }
    let n = vertex_normal(positions, faces, fs);
    if n == [0.0; 3] {
        return 0.0;
    }
    match kind {
        CurvatureKind::Taubin => taubin::mean_curvature_at(positions, faces, fs, v, n),
        CurvatureKind::Cotan => cotan::mean_curvature_at(positions, faces, fs, v, n),
    }
}

/// The unit area-weighted normal: the sum of the unnormalised face cross products
/// `(b-a)x(c-a)`, normalised; exactly zero stays zero.
pub(crate) fn vertex_normal(positions: &[[f64; 3]], faces: &[[u32; 3]], ring: &[u32]) -> [f64; 3] {
    let mut n = [0.0; 3];
    for &f in ring {
        let [a, b, c] = faces[f as usize].map(|i| positions[i as usize]);
        let x = cross(sub(b, a), sub(c, a));
        n = [n[0] + x[0], n[1] + x[1], n[2] + x[2]];
    }
    let l = norm(n);
    if l == 0.0 {
        return [0.0; 3];
    }
    [n[0] / l, n[1] / l, n[2] / l]
}
