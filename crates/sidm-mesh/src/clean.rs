//! SPEC §1 validation on load.
//!
//! ```text
//! for each face, in file order:
//!     any index out of range        -> Err(IndexOutOfRange)
//!     a repeated index              -> drop, count repeated_index_faces
//!     same vertex set seen before   -> drop (keep the first), count duplicate_faces
//!     |(b-a)x(c-a)| <= 1e-12 Lmax^2 -> keep, count degenerate_faces
//! non-finite coordinate (of any vertex) -> Err(NonFinite)
//! ```

use crate::{Mesh, MeshError};
use rayon::prelude::*;

/// What [`clean`] dropped and counted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CleanReport {
    /// Faces dropped because an index repeats (not triangles).
    pub repeated_index_faces: usize,
    /// Faces dropped because an earlier face has the same three vertices.
    pub duplicate_faces: usize,
    /// Zero-area faces kept in the topology.
    pub degenerate_faces: usize,
    /// Vertices no face refers to.
    pub unreferenced_vertices: usize,
}

/// True when the face spanned by `a`, `b`, `c` has zero area by SPEC §1:
/// `|(b-a)x(c-a)| <= 1e-12 * Lmax^2`, Lmax the longest edge.
#[inline]
pub fn is_zero_area(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> bool {
    let e1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let e2 = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    let e3 = [c[0] - b[0], c[1] - b[1], c[2] - b[2]];
    let x = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]];
    let cross = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
    let l2 = |e: [f64; 3]| e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    let lmax2 = l2(e1).max(l2(e2)).max(l2(e3));
    cross <= 1e-12 * lmax2
}

/// Validate and clean a freshly read mesh (SPEC §1). Attribute streams stay parallel to
/// the faces that survive.
pub fn clean(mut mesh: Mesh) -> Result<(Mesh, CleanReport), MeshError> {
    for (vertex, p) in mesh.positions.iter().enumerate() {
        if let Some(&value) = p.iter().find(|x| !x.is_finite()) {
            return Err(MeshError::NonFinite { vertex, value });
        }
    }
    let n = mesh.positions.len();
    for (face, f) in mesh.faces.iter().enumerate() {
        if let Some(&index) = f.iter().find(|&&i| i as usize >= n) {
            return Err(MeshError::IndexOutOfRange { face, index: index as u64, vertices: n });
        }
    }
    check_stream("uv", mesh.uv.as_ref().map(|w| (&w.corners, w.values.len())), mesh.faces.len())?;
    check_stream("normal", mesh.normals.as_ref().map(|w| (&w.corners, w.values.len())), mesh.faces.len())?;
    if let Some(m) = &mesh.materials {
        if m.face.len() != mesh.faces.len() {
            return Err(MeshError::AttributeLength {
                stream: "material",
                corners: m.face.len(),
                faces: mesh.faces.len(),
            });
        }
        if let Some((face, &index)) = m.face.iter().enumerate().find(|(_, &i)| i as usize >= m.names.len()) {
            return Err(MeshError::AttributeOutOfRange {
                face,
                stream: "material",
                index: index as u64,
                count: m.names.len(),
            });
        }
    }

    let mut report = CleanReport::default();
    let mut keep = vec![true; mesh.faces.len()];
    // Duplicates by one sort of (sorted vertex triple, face index): the first face of
    // each run of equal triples is kept. Faster than a hash set and deterministic.
    let mut keys: Vec<(u128, u32)> = Vec::with_capacity(mesh.faces.len());
    for (fi, f) in mesh.faces.iter().enumerate() {
        let [a, b, c] = *f;
        if a == b || b == c || a == c {
            report.repeated_index_faces += 1;
            keep[fi] = false;
            continue;
        }
        let mut t = *f;
        t.sort_unstable();
        keys.push((((t[0] as u128) << 64) | ((t[1] as u128) << 32) | t[2] as u128, fi as u32));
    }
    keys.par_sort_unstable();
    for w in keys.windows(2) {
        if w[0].0 == w[1].0 {
            report.duplicate_faces += 1;
            keep[w[1].1 as usize] = false;
        }
    }
    if report.repeated_index_faces + report.duplicate_faces > 0 {
        retain(&mut mesh.faces, &keep);
        if let Some(w) = mesh.uv.as_mut() {
            retain(&mut w.corners, &keep);
        }
        if let Some(w) = mesh.normals.as_mut() {
            retain(&mut w.corners, &keep);
        }
        if let Some(m) = mesh.materials.as_mut() {
            retain(&mut m.face, &keep);
        }
    }
    if mesh.faces.is_empty() {
        return Err(MeshError::Empty);
    }
    let p = &mesh.positions;
    report.degenerate_faces = mesh
        .faces
        .iter()
        .filter(|f| is_zero_area(p[f[0] as usize], p[f[1] as usize], p[f[2] as usize]))
        .count();
    report.unreferenced_vertices = mesh.used_vertices().iter().filter(|&&u| !u).count();
    Ok((mesh, report))
}

fn check_stream(
    stream: &'static str,
    s: Option<(&Vec<[u32; 3]>, usize)>,
    faces: usize,
) -> Result<(), MeshError> {
    let Some((corners, count)) = s else { return Ok(()) };
    if corners.len() != faces {
        return Err(MeshError::AttributeLength { stream, corners: corners.len(), faces });
    }
    for (face, c) in corners.iter().enumerate() {
        if let Some(&index) = c.iter().find(|&&i| i as usize >= count) {
            return Err(MeshError::AttributeOutOfRange { face, stream, index: index as u64, count });
        }
    }
    Ok(())
}

fn retain<T: Copy>(v: &mut Vec<T>, keep: &[bool]) {
    let mut k = keep.iter();
    v.retain(|_| *k.next().unwrap());
}
