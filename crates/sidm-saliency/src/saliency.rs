//! Mesh saliency per vertex (Lee, Varshney, Jacobs 2005; SPEC §3), end to end.
//!
//! ```text
//! C     := mean_curvature(mesh, kind)                  (NaN = unused vertex)
//! eps   := 0.003 * diag   (diag of the source's used vertices, or given)
//! sums  := GaussianSums::compute(positions, C, eps)    (exact or fast)
//! S     := suppress(sums.gaussians(), 1-rings)
//! ```

use crate::curvature::{mean_curvature_in, CurvatureKind};
use crate::gaussian_sums::GaussianSums;
use crate::mode::SaliencyMode;
use crate::neighbourhood::Neighbourhood;
use crate::suppression::suppress;
use crate::SaliencyError;

/// The scale unit as a fraction of the bounding-box diagonal (SPEC §3).
pub const EPS_PER_DIAGONAL: f64 = 0.003;

/// Options of [`saliency`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SaliencyOptions {
    pub curvature: CurvatureKind,
    /// The source's diagonal; `None` = this mesh's own (it is the source).
    pub diagonal: Option<f64>,
    pub mode: SaliencyMode,
}

/// A saliency map with what it was computed from.
#[derive(Debug, Clone, PartialEq)]
pub struct Saliency {
    /// Per vertex, in input order; `NaN` for unused vertices.
    pub values: Vec<f64>,
    /// Per-vertex mean curvature (`NaN` for unused vertices).
    pub curvature: Vec<f64>,
    /// The diagonal eps was derived from.
    pub diagonal: f64,
    /// Vertices used by a face of non-zero area (those with a value).
    pub used: usize,
}

/// Bounding-box diagonal of the vertices with finite curvature (the used vertices of
/// SPEC §3, where a vertex used only by zero-area faces counts as unused).
pub fn used_diagonal(positions: &[[f64; 3]], curvature: &[f64]) -> f64 {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut any = false;
    for (p, c) in positions.iter().zip(curvature) {
        if c.is_finite() {
            any = true;
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
    }
    if !any {
        return 0.0;
    }
    let d = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

/// Saliency of every vertex of a mesh (faces must index into `positions`).
pub fn saliency(
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    opts: &SaliencyOptions,
) -> Result<Saliency, SaliencyError> {
    check_faces(positions, faces)?;
    let nb = Neighbourhood::new(positions, faces);
    let curvature = mean_curvature_in(&nb, positions, faces, opts.curvature);
    let used = curvature.iter().filter(|c| c.is_finite()).count();
    if used == 0 {
        return Err(SaliencyError::NoUsedVertices);
    }
    let diagonal = opts.diagonal.unwrap_or_else(|| used_diagonal(positions, &curvature));
    if !(diagonal.is_finite() && diagonal > 0.0) {
        return Err(SaliencyError::InvalidDiagonal { diagonal });
    }
    let eps = EPS_PER_DIAGONAL * diagonal;
    let gaussians = GaussianSums::compute_with(positions, &curvature, eps, opts.mode)?.gaussians();
    let values = suppression_step_in(&nb, faces, &gaussians);
    Ok(Saliency { values, curvature, diagonal, used })
}

/// The suppression of SPEC §3 applied to Gaussians `G(v, sigma_s)` (rows of `NaN` for
/// unused vertices), e.g. from an updated [`GaussianSums`].
pub fn suppression_step(positions: &[[f64; 3]], faces: &[[u32; 3]], gaussians: &[[f64; 8]]) -> Vec<f64> {
    suppression_step_in(&Neighbourhood::new(positions, faces), faces, gaussians)
}

/// [`suppression_step`] over the face table of `nb` (built for the same `faces`).
pub fn suppression_step_in(nb: &Neighbourhood, faces: &[[u32; 3]], gaussians: &[[f64; 8]]) -> Vec<f64> {
    suppress(gaussians, &nb.faces, faces)
}

pub(crate) fn check_faces(positions: &[[f64; 3]], faces: &[[u32; 3]]) -> Result<(), SaliencyError> {
    for (face, f) in faces.iter().enumerate() {
        if let Some(&index) = f.iter().find(|&&i| i as usize >= positions.len()) {
            return Err(SaliencyError::IndexOutOfRange { face, index, vertices: positions.len() });
        }
    }
    Ok(())
}
