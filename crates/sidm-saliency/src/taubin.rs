//! Taubin's mean curvature (Taubin 1995, SPEC §2).
//!
//! ```text
//! for each face f of ring(i), for the two other corners j:  A_ij += area(f)
//! W := sum_j A_ij                                  (w_ij = A_ij / W)
//! for each neighbour j:
//!     T_ij := (I - n n^T)(x_j - x_i), skipped if exactly 0, then normalised
//!     k_ij := 2 n.(x_i - x_j) / |x_j - x_i|^2
//!     M    += w_ij k_ij T_ij T_ij^T
//! H := m1 + m2  (tangent-plane eigenvalues of M)
//! ```
//!
//! `M`'s third eigenvector is `n` with eigenvalue `n^T M n = 0` (every `T_ij` is tangent),
//! so `m1 + m2 = trace(M) = sum_j w_ij k_ij |T_ij|^2 = sum_j w_ij k_ij`: no eigen-solver is
//! needed and the sum is exact to rounding.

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
    // (neighbour, summed face area); at most 2 entries per face, merged after a stable
    // sort (equal neighbours keep their face order, which fixes the sums' bits). On the
    // stack up to valence 32 (one heap allocation per vertex cost more than the sums).
    const STACK: usize = 64;
    let mut stack = [(0u32, 0.0f64); STACK];
    let mut heap = Vec::new();
    let edges: &mut [(u32, f64)] = if 2 * ring.len() <= STACK {
        &mut stack[..2 * ring.len()]
    } else {
        heap.resize(2 * ring.len(), (0, 0.0));
        &mut heap
    };
    for (slot, &f) in edges.chunks_exact_mut(2).zip(ring) {
        let [_, j, k] = rotate_to(faces[f as usize], v);
        let area = 0.5 * norm(cross(sub(positions[j as usize], xi), sub(positions[k as usize], xi)));
        slot[0] = (j, area);
        slot[1] = (k, area);
    }
    if edges.len() <= STACK {
        // Insertion sort: stable, and the fastest for these few entries.
        for i in 1..edges.len() {
            let mut k = i;
            while k > 0 && edges[k - 1].0 > edges[k].0 {
                edges.swap(k - 1, k);
                k -= 1;
            }
        }
    } else {
        edges.sort_by_key(|e| e.0);
    }
    // Merge equal neighbours in place.
    let mut len = 0;
    for i in 0..edges.len() {
        let (j, a) = edges[i];
        if len > 0 && edges[len - 1].0 == j {
            edges[len - 1].1 += a;
        } else {
            edges[len] = (j, a);
            len += 1;
        }
    }
    let merged = &edges[..len];
    let total: f64 = merged.iter().map(|e| e.1).sum();
    let mut h = 0.0;
    for &(j, a) in merged {
        let d = sub(positions[j as usize], xi);
        let dn = dot(d, n);
        let t = [d[0] - dn * n[0], d[1] - dn * n[1], d[2] - dn * n[2]];
        let tl = norm(t);
        if tl == 0.0 {
            continue;
        }
        let k = -2.0 * dn / dot(d, d);
        let w = a / total;
        let tu = [t[0] / tl, t[1] / tl, t[2] / tl];
        h += w * k * dot(tu, tu);
    }
    h
}
