//! Meyer et al. 2003 cotangent mean curvature over the mixed Voronoi area (SPEC §2).
//!
//! ```text
//! for each face (i, j, k) of ring(i):
//!     K += cot(angle k) (x_i - x_j) + cot(angle j) (x_i - x_k)
//!     if no angle is obtuse (dot of its edge vectors < 0; right angles are not):
//!         A += (|x_i - x_j|^2 cot(angle k) + |x_i - x_k|^2 cot(angle j)) / 8
//!     elif the angle at i is obtuse: A += area / 2
//!     else:                          A += area / 4
//! K := K / (2 A);   H := 0.5 |K| sign(K . n_i)
//! ```
//!
//! Boundary vertices use the same formula, unmodified.

use crate::face_ring::rotate_to;
use sidm_mesh::vec3::{cross, dot, norm, sub};

pub(crate) fn mean_curvature_at(
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    ring: &[u32],
    v: usize,
    n: [f64; 3],
) -> f64 {
    let xi = positions[v];
    let mut kv = [0.0; 3];
    let mut area = 0.0;
    for &f in ring {
        let [_, j, k] = rotate_to(faces[f as usize], v);
        let (xj, xk) = (positions[j as usize], positions[k as usize]);
        let (eij, eik) = (sub(xj, xi), sub(xk, xi));
        let (eji, ejk) = (sub(xi, xj), sub(xk, xj));
        let (eki, ekj) = (sub(xi, xk), sub(xj, xk));
        let dbl_area = norm(cross(eij, eik));
        let cot_j = dot(eji, ejk) / norm(cross(eji, ejk));
        let cot_k = dot(eki, ekj) / norm(cross(eki, ekj));
        for c in 0..3 {
            kv[c] += cot_k * eji[c] + cot_j * eki[c];
        }
        let obtuse_i = dot(eij, eik) < 0.0;
        let obtuse_j = dot(eji, ejk) < 0.0;
        let obtuse_k = dot(eki, ekj) < 0.0;
        if !(obtuse_i || obtuse_j || obtuse_k) {
            area += (dot(eij, eij) * cot_k + dot(eik, eik) * cot_j) / 8.0;
        } else if obtuse_i {
            area += 0.5 * dbl_area / 2.0;
        } else {
            area += 0.5 * dbl_area / 4.0;
        }
    }
    let kv = [kv[0] / (2.0 * area), kv[1] / (2.0 * area), kv[2] / (2.0 * area)];
    let s = dot(kv, n);
    let sign = if s > 0.0 {
        1.0
    } else if s < 0.0 {
        -1.0
    } else {
        0.0
    };
    0.5 * norm(kv) * sign
}
