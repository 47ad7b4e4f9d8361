//! The adjacency a saliency pass needs (SPEC §2–§3), built once per mesh state: the
//! non-zero-area faces around each vertex. Curvature sums over them; the suppression reads
//! the 1-ring off them.
//!
//! ```text
//! faces(v) := non-zero-area faces holding v, in face order       (curvature.rs)
//! ring(v)  := the other corners of faces(v)                       (suppression.rs)
//! ```
//!
//! [`crate::saliency`] and the incremental evaluator of the facade build it once and pass
//! it to [`crate::mean_curvature_in`] / [`crate::mean_curvature_update_in`] and
//! [`crate::suppression_step_in`].

use crate::face_ring::FaceRing;

/// The faces per vertex of one mesh state.
pub struct Neighbourhood {
    pub(crate) faces: FaceRing,
}

impl Neighbourhood {
    /// The table of `faces` over `positions` (indices must be in range, as for
    /// [`crate::mean_curvature`]).
    pub fn new(positions: &[[f64; 3]], faces: &[[u32; 3]]) -> Self {
        Neighbourhood { faces: FaceRing::new(positions, faces) }
    }
}
