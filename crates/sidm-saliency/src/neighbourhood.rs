//! The two adjacency tables of a saliency pass (SPEC §2–§3), built once per mesh state:
//! the non-zero-area faces around each vertex (the curvature stencils) and the unique
//! 1-ring neighbours over those faces (the suppression's local maxima).
//!
//! ```text
//! faces(v) := non-zero-area faces holding v, in face order       (curvature.rs)
//! ring(v)  := the other corners of faces(v), first occurrence kept (suppression.rs)
//! ```
//!
//! [`crate::saliency`] and the incremental evaluator of the facade build it once and pass
//! it to [`crate::mean_curvature_in`] / [`crate::mean_curvature_update_in`] and
//! [`crate::suppression_step_in`], instead of each building its own face table.

use crate::curvature::FaceRing;
use crate::suppression::Rings;

/// Faces per vertex and 1-ring neighbours of one mesh state.
pub struct Neighbourhood {
    pub(crate) faces: FaceRing,
    pub(crate) rings: Rings,
}

impl Neighbourhood {
    /// The tables of `faces` over `positions` (indices must be in range, as for
    /// [`crate::mean_curvature`]).
    pub fn new(positions: &[[f64; 3]], faces: &[[u32; 3]]) -> Self {
        let ring = FaceRing::new(positions, faces);
        let rings = Rings::from_face_ring(&ring, faces, positions.len());
        Neighbourhood { faces: ring, rings }
    }
}
