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
    flipped_face_ids(source, source_bvh, output).len()
}

/// The flipped faces of `output` (module docs), ascending.
pub fn flipped_face_ids(source: &Mesh, source_bvh: &TriangleBvh, output: &Mesh) -> Vec<u32> {
    let slack = 1e-12 * source.diagonal();
    (0..output.faces.len() as u32)
        .into_par_iter()
        .with_min_len(1024)
        .filter(|&f| {
            let Some(n) = normal_of(output, output.faces[f as usize]) else { return false };
            faces_away_from_nearest(source_bvh, centroid_of(output, f), n, slack, |t| {
                normal_of(source, source.faces[t as usize])
            })
        })
        .collect()
}

/// The test behind [`flipped_faces`] for one triangle of normal `n` (any length) and
/// centroid `c`: does `n` have a negative dot product with the normal of every face of
/// `bvh` within `d (1 + 1e-9) + slack` of `c`, `d` the distance to the nearest one?
/// `normal_of(t)` is face `t`'s normal, None for a zero-area face (skipped); false when
/// no face is left. Also the decimator's optional source-flip guard.
pub fn faces_away_from_nearest(
    bvh: &TriangleBvh,
    c: [f64; 3],
    n: [f64; 3],
    slack: f64,
    normal_of: impl Fn(u32) -> Option<[f64; 3]>,
) -> bool {
    let (mut any, mut agrees) = (false, false);
    bvh.for_each_nearest(c, 1e-9, slack, |t, _| {
        if let Some(nt) = normal_of(t) {
            any = true;
            agrees |= dot(n, nt) >= 0.0;
        }
    });
    any && !agrees
}

/// How much of the source around output face `f` faces `f`'s way: over the source faces
/// within `radius_factor` × `f`'s longest edge of its centroid, `A₊ / (A₊ + A₋)` with
/// `A₊ = Σ area·max(0, cos)`, `A₋ = Σ area·max(0, -cos)` (the projected areas on `f`'s
/// plane facing each way). 1: the source there agrees with `f`; 0: it all faces the other
/// way; about ½: the source is two-layered there (a fold or a thin curled sheet), and the
/// nearest-face test of [`flipped_faces`] is a coin toss. None for a zero-area `f` or no
/// source face in reach.
pub fn source_agreement(
    source: &Mesh,
    source_bvh: &TriangleBvh,
    output: &Mesh,
    f: u32,
    radius_factor: f64,
) -> Option<f64> {
    let t = output.faces[f as usize];
    let n = normal_of(output, t)?;
    let [a, b, c] = t.map(|v| output.positions[v as usize]);
    let longest = [sub(b, a), sub(c, b), sub(a, c)].iter().map(|e| dot(*e, *e)).fold(0.0, f64::max).sqrt();
    let nn = dot(n, n).sqrt();
    let (mut plus, mut minus) = (0.0, 0.0);
    source_bvh.for_each_within(centroid_of(output, f), radius_factor * longest, |s, _| {
        if let Some(ns) = normal_of(source, source.faces[s as usize]) {
            // |ns| = 2·area, so ns·n / |n| is twice the signed projected area.
            let projected = dot(ns, n) / nn;
            if projected >= 0.0 {
                plus += projected;
            } else {
                minus -= projected;
            }
        }
    });
    (plus + minus > 0.0).then(|| plus / (plus + minus))
}

/// `(b-a)×(c-a)` of face `f`, None when it has zero area.
fn normal_of(m: &Mesh, f: [u32; 3]) -> Option<[f64; 3]> {
    let [a, b, c] = f.map(|v| m.positions[v as usize]);
    if is_zero_area(a, b, c) {
        None
    } else {
        Some(cross(sub(b, a), sub(c, a)))
    }
}

fn centroid_of(m: &Mesh, f: u32) -> [f64; 3] {
    let [a, b, c] = m.faces[f as usize].map(|v| m.positions[v as usize]);
    [(a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0, (a[2] + b[2] + c[2]) / 3.0]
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
        assert_eq!(flipped_face_ids(&src, &bvh, &out), vec![3]);
    }

    #[test]
    fn agreement_tells_a_reversed_face_from_a_two_layered_source() {
        let src = grid(8, 8, 1.0);
        let bvh = TriangleBvh::from_mesh(&src).unwrap();
        let mut out = grid(2, 2, 1.0);
        out.faces[3].swap(0, 1);
        assert_eq!(source_agreement(&src, &bvh, &out, 0, 0.5), Some(1.0));
        assert_eq!(source_agreement(&src, &bvh, &out, 3, 0.5), Some(0.0));
        // The same plane twice, once each way (a fold flattened): half and half.
        let mut two = src.clone();
        let nv = two.positions.len() as u32;
        two.positions.extend(src.positions.clone());
        two.faces.extend(src.faces.iter().map(|f| [f[0] + nv, f[2] + nv, f[1] + nv]));
        let bvh2 = TriangleBvh::from_mesh(&two).unwrap();
        let share = source_agreement(&two, &bvh2, &out, 0, 0.5).unwrap();
        assert!((share - 0.5).abs() < 1e-12, "{share}");
        // Zero-area output faces have no normal.
        let mut flat = out.clone();
        flat.positions[flat.faces[1][0] as usize] = flat.positions[flat.faces[1][1] as usize];
        assert_eq!(source_agreement(&src, &bvh, &flat, 1, 0.5), None);
    }
}
