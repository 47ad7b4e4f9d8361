//! The faces around each vertex that curvature and suppression read (SPEC §1's stencil set:
//! the faces of non-zero area, [`sidm_mesh::is_zero_area`]), and a face's corners seen from
//! one of its vertices.

use rayon::prelude::*;
use sidm_mesh::{is_zero_area, vertex_face_csr};

/// Vertex → non-zero-area faces, as a CSR in face order.
pub(crate) struct FaceRing {
    start: Vec<u32>,
    faces: Vec<u32>,
}

impl FaceRing {
    pub(crate) fn new(positions: &[[f64; 3]], faces: &[[u32; 3]]) -> Self {
        let n = positions.len();
        let in_range = |f: &[u32; 3]| f.iter().all(|&i| (i as usize) < n);
        debug_assert!(faces.iter().all(in_range), "face index out of range");
        let keep: Vec<bool> = faces
            .par_iter()
            .with_min_len(1024)
            .map(|f| {
                in_range(f)
                    && !is_zero_area(
                        positions[f[0] as usize],
                        positions[f[1] as usize],
                        positions[f[2] as usize],
                    )
            })
            .collect();
        let (start, ring) = vertex_face_csr(n, faces, |fi| keep[fi]);
        FaceRing { start, faces: ring }
    }

    #[inline]
    pub(crate) fn faces_of(&self, v: usize) -> &[u32] {
        &self.faces[self.start[v] as usize..self.start[v + 1] as usize]
    }
}

/// The face's corners rotated so that `v` comes first (orientation kept).
#[inline]
pub(crate) fn rotate_to(face: [u32; 3], v: usize) -> [u32; 3] {
    let [a, b, c] = face;
    if a as usize == v {
        [a, b, c]
    } else if b as usize == v {
        [b, c, a]
    } else {
        [c, a, b]
    }
}
