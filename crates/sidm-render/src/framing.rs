//! The framing sphere: what every view of a comparison looks at.
//!
//! Both meshes of a comparison are rendered with the *source's* framing (issue 8), so a
//! simplified mesh that shrinks or drifts is seen shrunk or drifted, not re-centred.
//!
//! ```text
//! center = centre of the axis-aligned box of the used vertices   (SPEC §3: unused don't count)
//! radius = max over used vertices |p - center|                   (tight for that centre)
//! ```

use crate::RenderError;
use rayon::prelude::*;
use sidm_mesh::Mesh;

/// A bounding sphere that fixes the camera of every view: each view looks at `center`
/// and sees the square `[-radius * margin, radius * margin]^2` (margin from
/// [`crate::RenderOptions`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Framing {
    /// Centre of the sphere (the bounding-box centre of the used vertices).
    pub center: [f64; 3],
    /// Radius (> 0 and finite): the largest distance of a used vertex from `center`.
    pub radius: f64,
}

impl Framing {
    /// The framing of `mesh` (normally the *source* of a comparison).
    ///
    /// Errors: [`RenderError::EmptyMesh`] without faces, [`RenderError::NonFinite`] for a
    /// non-finite used coordinate, [`RenderError::IndexOutOfRange`] for a bad face index,
    /// [`RenderError::DegenerateFraming`] when all used vertices coincide.
    pub fn of(mesh: &Mesh) -> Result<Framing, RenderError> {
        validate(mesh)?;
        let bbox = mesh.bbox().ok_or(RenderError::EmptyMesh)?;
        let center = bbox.center();
        let used = mesh.used_vertices();
        let mut r2 = 0.0f64;
        for (p, _) in mesh.positions.iter().zip(&used).filter(|(_, &u)| u) {
            let d = [p[0] - center[0], p[1] - center[1], p[2] - center[2]];
            r2 = r2.max(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        }
        Framing::new(center, r2.sqrt())
    }

    /// A framing given explicitly (e.g. one stored with a report).
    pub fn new(center: [f64; 3], radius: f64) -> Result<Framing, RenderError> {
        if !(radius.is_finite() && radius > 0.0 && center.iter().all(|c| c.is_finite())) {
            return Err(RenderError::DegenerateFraming { radius });
        }
        Ok(Framing { center, radius })
    }

    /// `p` in framing units: `(p - center) / radius`, so the source fits the unit sphere.
    #[inline]
    pub fn normalize(&self, p: [f64; 3]) -> [f64; 3] {
        let inv = 1.0 / self.radius;
        [(p[0] - self.center[0]) * inv, (p[1] - self.center[1]) * inv, (p[2] - self.center[2]) * inv]
    }
}

/// Check what the renderer relies on: at least one face, indices in range, used
/// coordinates finite.
pub(crate) fn validate(mesh: &Mesh) -> Result<(), RenderError> {
    if mesh.faces.is_empty() {
        return Err(RenderError::EmptyMesh);
    }
    let n = mesh.positions.len();
    let check = |f: usize| -> Result<(), RenderError> {
        for &v in &mesh.faces[f] {
            if v as usize >= n {
                return Err(RenderError::IndexOutOfRange { face: f, index: v, vertices: n });
            }
            if !mesh.positions[v as usize].iter().all(|c| c.is_finite()) {
                return Err(RenderError::NonFinite { vertex: v as usize });
            }
        }
        Ok(())
    };
    // The first bad face (lowest index) in parallel, then its error.
    match (0..mesh.faces.len()).into_par_iter().position_first(|f| check(f).is_err()) {
        Some(f) => check(f),
        None => Ok(()),
    }
}
