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

/// The smallest piece of a parallel pass over vertices or faces.
const CHUNK: usize = 4096;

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
    check_geometry(&mesh)?;
    check_attributes(&mesh)?;
    let (keep, repeated, duplicates) = unique_faces(&mesh.faces, mesh.positions.len());
    let mut report =
        CleanReport { repeated_index_faces: repeated, duplicate_faces: duplicates, ..Default::default() };
    if report.repeated_index_faces + report.duplicate_faces > 0 {
        retain_faces(&mut mesh, &keep);
    }
    if mesh.faces.is_empty() {
        return Err(MeshError::Empty);
    }
    let p = &mesh.positions;
    report.degenerate_faces = mesh
        .faces
        .par_iter()
        .with_min_len(4096)
        .filter(|f| is_zero_area(p[f[0] as usize], p[f[1] as usize], p[f[2] as usize]))
        .count();
    report.unreferenced_vertices = mesh.used_vertices().iter().filter(|&&u| !u).count();
    Ok((mesh, report))
}

/// Every coordinate finite, every face index in range.
fn check_geometry(mesh: &Mesh) -> Result<(), MeshError> {
    // The first offending vertex and face in file order (find_map_first), in parallel.
    let non_finite =
        |(vertex, p): (usize, &[f64; 3])| p.iter().find(|x| !x.is_finite()).map(|&x| (vertex, x));
    if let Some((vertex, value)) =
        mesh.positions.par_iter().with_min_len(CHUNK).enumerate().find_map_first(non_finite)
    {
        return Err(MeshError::NonFinite { vertex, value });
    }
    let n = mesh.positions.len();
    let out_of_range =
        |(face, f): (usize, &[u32; 3])| f.iter().find(|&&i| i as usize >= n).map(|&i| (face, i));
    if let Some((face, index)) =
        mesh.faces.par_iter().with_min_len(CHUNK).enumerate().find_map_first(out_of_range)
    {
        return Err(MeshError::IndexOutOfRange { face, index: index as u64, vertices: n });
    }
    Ok(())
}

/// Every attribute stream parallel to the faces, its indices in range, its values finite.
fn check_attributes(mesh: &Mesh) -> Result<(), MeshError> {
    let faces = mesh.faces.len();
    check_stream("uv", mesh.uv.as_ref().map(|w| (&w.corners, w.values.len())), faces)?;
    check_stream("normal", mesh.normals.as_ref().map(|w| (&w.corners, w.values.len())), faces)?;
    if let Some(m) = &mesh.materials {
        check_labels("material", &m.face, m.names.len(), faces)?;
    }
    if let Some(g) = &mesh.groups {
        check_labels("group", &g.face, g.names.len(), faces)?;
    }
    for a in &mesh.extra {
        if a.dim == 0 || a.dim > 16 || a.values.len() % a.dim != 0 {
            return Err(MeshError::AttributeShape {
                semantic: format!("{:?}", a.semantic),
                dim: a.dim,
                values: a.values.len(),
            });
        }
        check_stream("attribute", Some((&a.corners, a.len())), faces)?;
        if let Some(&value) = a.values.iter().find(|x| !x.is_finite()) {
            return Err(MeshError::AttributeNonFinite { semantic: format!("{:?}", a.semantic), value });
        }
    }
    Ok(())
}

/// A per-face label stream (materials, groups): one label per face, each below `count`.
fn check_labels(stream: &'static str, face: &[u32], count: usize, faces: usize) -> Result<(), MeshError> {
    if face.len() != faces {
        return Err(MeshError::AttributeLength { stream, corners: face.len(), faces });
    }
    if let Some((face, &index)) = face.iter().enumerate().find(|(_, &i)| i as usize >= count) {
        return Err(MeshError::AttributeOutOfRange { face, stream, index: index as u64, count });
    }
    Ok(())
}

/// Keep the faces `keep` marks, and their corners or labels in every attribute stream.
fn retain_faces(mesh: &mut Mesh, keep: &[bool]) {
    retain(&mut mesh.faces, keep);
    if let Some(w) = mesh.uv.as_mut() {
        retain(&mut w.corners, keep);
    }
    if let Some(w) = mesh.normals.as_mut() {
        retain(&mut w.corners, keep);
    }
    if let Some(m) = mesh.materials.as_mut() {
        retain(&mut m.face, keep);
    }
    if let Some(g) = mesh.groups.as_mut() {
        retain(&mut g.face, keep);
    }
    for a in &mut mesh.extra {
        retain(&mut a.corners, keep);
    }
}

/// Which faces survive (SPEC §1): `(keep, repeated-index faces, duplicate faces)`. Faces
/// with the same vertex set share their smallest vertex, so a counting sort by smallest
/// vertex (face order kept within a vertex) brings every duplicate next to the faces it
/// repeats; the first face of each vertex set is kept. O(faces), the same result as one
/// sort of all the triples. A vertex that is the smallest of many faces (a big fan) sorts
/// its faces instead of comparing them pairwise.
fn unique_faces(faces: &[[u32; 3]], vertices: usize) -> (Vec<bool>, usize, usize) {
    let sorted: Vec<[u32; 3]> = faces
        .par_iter()
        .with_min_len(4096)
        .map(|f| {
            let mut t = *f;
            t.sort_unstable();
            t
        })
        .collect();
    let mut keep: Vec<bool> =
        sorted.par_iter().with_min_len(4096).map(|t| t[0] != t[1] && t[1] != t[2]).collect();
    let repeated = keep.iter().filter(|&&k| !k).count();
    let mut start = vec![0u32; vertices + 1];
    for (t, _) in sorted.iter().zip(&keep).filter(|(_, &k)| k) {
        start[t[0] as usize + 1] += 1;
    }
    for v in 0..vertices {
        start[v + 1] += start[v];
    }
    let mut fill = start.clone();
    let mut bucket = vec![0u32; start[vertices] as usize];
    for (fi, (t, _)) in sorted.iter().zip(&keep).enumerate().filter(|(_, (_, &k))| k) {
        bucket[fill[t[0] as usize] as usize] = fi as u32;
        fill[t[0] as usize] += 1;
    }
    drop(fill);
    let dropped = duplicates_by_vertex(&sorted, &start, &mut bucket);
    for &f in &dropped {
        keep[f as usize] = false;
    }
    let duplicates = dropped.len();
    (keep, repeated, duplicates)
}

/// The faces that repeat an earlier face's vertex set, in increasing order of smallest
/// vertex: `bucket[start[v]..start[v + 1]]` holds the kept faces whose smallest vertex is
/// `v`, in face order. Vertex ranges are scanned in parallel (a face's duplicates are all
/// in its own bucket); the ranges' lists are concatenated in order.
fn duplicates_by_vertex(sorted: &[[u32; 3]], start: &[u32], bucket: &mut [u32]) -> Vec<u32> {
    let vertices = start.len() - 1;
    let step = vertices.div_ceil(4 * rayon::current_num_threads()).max(CHUNK);
    let mut ranges: Vec<(usize, &mut [u32])> = Vec::new();
    let mut rest = bucket;
    for v0 in (0..vertices).step_by(step) {
        let v1 = (v0 + step).min(vertices);
        let (part, tail) = std::mem::take(&mut rest).split_at_mut((start[v1] - start[v0]) as usize);
        ranges.push((v0, part));
        rest = tail;
    }
    let lists: Vec<Vec<u32>> = ranges
        .into_par_iter()
        .map(|(v0, part)| {
            let mut dropped = Vec::new();
            let base = start[v0];
            let v1 = (v0 + step).min(vertices);
            for v in v0..v1 {
                let b = &mut part[(start[v] - base) as usize..(start[v + 1] - base) as usize];
                duplicates_in_bucket(sorted, b, &mut dropped);
            }
            dropped
        })
        .collect();
    lists.concat()
}

/// The duplicates within one bucket (faces sharing their smallest vertex, in face order):
/// every face whose triple an earlier face of the bucket has. A big bucket (a fan) is
/// sorted by (triple, face) instead of compared pairwise.
fn duplicates_in_bucket(sorted: &[[u32; 3]], b: &mut [u32], dropped: &mut Vec<u32>) {
    if b.len() <= 32 {
        let mut alive = [true; 32];
        for i in 1..b.len() {
            let ti = sorted[b[i] as usize];
            if (0..i).any(|j| alive[j] && sorted[b[j] as usize] == ti) {
                alive[i] = false;
                dropped.push(b[i]);
            }
        }
    } else {
        b.sort_unstable_by_key(|&f| (sorted[f as usize], f));
        for i in 1..b.len() {
            if sorted[b[i] as usize] == sorted[b[i - 1] as usize] {
                dropped.push(b[i]);
            }
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The definition: one sort of (sorted triple, face index); the first face of each run
    /// of equal triples is kept.
    fn by_sorting(faces: &[[u32; 3]]) -> (Vec<bool>, usize, usize) {
        let mut keep = vec![true; faces.len()];
        let (mut repeated, mut duplicates) = (0, 0);
        let mut keys = Vec::new();
        for (fi, f) in faces.iter().enumerate() {
            let mut t = *f;
            t.sort_unstable();
            if t[0] == t[1] || t[1] == t[2] {
                keep[fi] = false;
                repeated += 1;
            } else {
                keys.push((t, fi));
            }
        }
        keys.sort_unstable();
        for w in keys.windows(2) {
            if w[0].0 == w[1].0 {
                keep[w[1].1] = false;
                duplicates += 1;
            }
        }
        (keep, repeated, duplicates)
    }

    /// A small deterministic generator: `next(m)` is uniform-ish in `0..m`.
    fn lcg(seed: u64) -> impl FnMut(u64) -> u32 {
        let mut s = seed;
        move |m: u64| {
            s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            ((s >> 33) % m) as u32
        }
    }

    #[test]
    fn unique_faces_match_one_sort_of_all_triples() {
        let mut next = lcg(7);
        // Few vertices (many duplicates in every winding), repeated indices, and a fan
        // around vertex 0 large enough to take the sorting branch.
        let mut faces: Vec<[u32; 3]> = (0..4000).map(|_| [next(12), next(12), next(12)]).collect();
        faces.extend((1..200).map(|k| [0, k, k + 1]));
        faces.extend((1..200).rev().map(|k| [k + 1, 0, k]));
        faces.extend((0..500).map(|_| [next(300), next(300), next(300)]));
        let n = 301;
        let got = unique_faces(&faces, n);
        assert_eq!(got, by_sorting(&faces));
        assert!(got.1 > 0 && got.2 > 1000, "the input exercises both drops: {:?}", (got.1, got.2));
    }

    #[test]
    fn unique_faces_over_many_vertex_ranges_match_one_sort() {
        let mut next = lcg(11);
        // Enough vertices for several parallel ranges; every third face repeats an earlier
        // one in another winding.
        let n = 50_000;
        let mut faces: Vec<[u32; 3]> = Vec::new();
        for k in 0..60_000 {
            if k % 3 == 2 {
                let f: [u32; 3] = faces[next(k) as usize];
                faces.push([f[1], f[2], f[0]]);
            } else {
                faces.push([next(n), next(n), next(n)]);
            }
        }
        let got = unique_faces(&faces, n as usize);
        assert_eq!(got, by_sorting(&faces));
        assert!(got.2 > 10_000, "duplicates: {}", got.2);
    }
}
