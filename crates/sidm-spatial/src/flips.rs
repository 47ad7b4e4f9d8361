//! Flipped (folded-over) faces of a simplified mesh relative to its source.
//!
//! Definition: an output face of non-zero area is **flipped** when its unit normal has a
//! negative dot product with the unit normal of *every* non-degenerate source face that
//! attains the minimal distance from the output face's centroid (within a relative
//! 1e-9 of it, so a centroid whose closest source point lies on a source edge or vertex
//! is compared with all faces meeting there). Normals follow the winding: `(b-a)x(c-a)`.
//!
//! ```text
//! for each output face f with area > 0 (rayon, counted in face order):
//!   c = centroid(f); d = dist(c, source)
//!   T = source faces within d (1 + 1e-9) + 1e-12 diag of c, minus zero-area ones
//!   flipped if T is non-empty and n_f . n_t < 0 for every t in T
//! ```

use crate::triangle::{cross, dot, sub};
use crate::TriangleBvh;
use rayon::prelude::*;
use sidm_mesh::{is_zero_area, Mesh};

/// Number of faces of `output` that are flipped relative to `source` (module docs);
/// `source_bvh` must be built from `source`.
pub fn flipped_faces(source: &Mesh, source_bvh: &TriangleBvh, output: &Mesh) -> usize {
    let slack = 1e-12 * source.diagonal();
    let normal_of = |m: &Mesh, f: [u32; 3]| -> Option<[f64; 3]> {
        let [a, b, c] = f.map(|v| m.positions[v as usize]);
        if is_zero_area(a, b, c) {
            None
        } else {
            Some(cross(sub(b, a), sub(c, a)))
        }
    };
    output
        .faces
        .par_iter()
        .with_min_len(1024)
        .filter(|&&f| {
            let Some(n) = normal_of(output, f) else { return false };
            let [a, b, c] = f.map(|v| output.positions[v as usize]);
            let centroid =
                [(a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0, (a[2] + b[2] + c[2]) / 3.0];
            let d = source_bvh.closest_point(centroid).distance_sq.sqrt();
            let mut any = false;
            let mut agrees = false;
            source_bvh.for_each_within(centroid, d * (1.0 + 1e-9) + slack, |t, _| {
                if let Some(nt) = normal_of(source, source.faces[t as usize]) {
                    any = true;
                    agrees |= dot(n, nt) >= 0.0;
                }
            });
            any && !agrees
        })
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;
    use sidm_mesh::shapes::{grid, icosphere};

    #[test]
    fn a_mesh_has_no_flips_against_itself() {
        let m = icosphere(3, 1.0);
        let bvh = TriangleBvh::from_mesh(&m).unwrap();
        assert_eq!(flipped_faces(&m, &bvh, &m), 0);
    }

    #[test]
    fn reversed_faces_are_counted() {
        let src = icosphere(3, 1.0);
        let bvh = TriangleBvh::from_mesh(&src).unwrap();
        let mut out = icosphere(2, 1.0);
        for f in out.faces.iter_mut().take(7) {
            f.swap(1, 2);
        }
        assert_eq!(flipped_faces(&src, &bvh, &out), 7);
        // A coarser sphere of the same orientation has none.
        assert_eq!(flipped_faces(&src, &bvh, &icosphere(1, 1.0)), 0);
    }

    #[test]
    fn fold_over_on_a_plane() {
        let src = grid(8, 8, 1.0);
        let bvh = TriangleBvh::from_mesh(&src).unwrap();
        let mut out = grid(2, 2, 1.0);
        out.faces[3].swap(0, 1);
        assert_eq!(flipped_faces(&src, &bvh, &out), 1);
    }
}
