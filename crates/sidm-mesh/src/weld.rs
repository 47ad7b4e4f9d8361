//! Welding for topology (SPEC §1, issue 19): positions that coincide exactly are one vertex.
//! OBJ and PLY exporters repeat a position wherever its UV or normal changes, which opens
//! the position topology along every seam (two borders that a decimation would pull apart
//! into a crack). The readers keep the file's vertex arrays (per-vertex outputs follow file
//! order); the decimator re-indexes its faces with [`weld_coincident`].
//!
//! ```text
//! canonical(v) = the first used vertex (in index order) whose position equals v's
//!                (bitwise, -0 read as +0)
//! faces[f][k]  = canonical(faces[f][k])
//! dead         = faces with a repeated index now (two corners at one position: zero
//!                area) and faces using the same three vertices as an earlier live face
//! ```

use crate::Mesh;
use rayon::prelude::*;
use std::collections::HashMap;

/// What [`weld_coincident`] did.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Welded {
    /// Used vertices merged into an earlier one at the same position.
    pub merged_vertices: usize,
    /// Faces no longer valid after the merge (repeated index or duplicate), ascending.
    pub dead_faces: Vec<u32>,
}

/// Re-index `faces` so that used vertices at exactly equal positions become one (the module
/// doc). A mesh without coincident positions is left untouched (`merged_vertices == 0`).
pub fn weld_coincident(positions: &[[f64; 3]], faces: &mut [[u32; 3]]) -> Welded {
    let mut used = vec![false; positions.len()];
    for t in faces.iter() {
        for &v in t {
            used[v as usize] = true;
        }
    }
    let key = |p: [f64; 3]| p.map(|x| (x + 0.0).to_bits());
    let mut first: HashMap<[u64; 3], u32> = HashMap::with_capacity(positions.len());
    let mut canonical: Vec<u32> = (0..positions.len() as u32).collect();
    let mut merged = 0;
    for (v, p) in positions.iter().enumerate() {
        if used[v] {
            let c = *first.entry(key(*p)).or_insert(v as u32);
            if c != v as u32 {
                canonical[v] = c;
                merged += 1;
            }
        }
    }
    if merged == 0 {
        return Welded::default();
    }
    faces.par_iter_mut().for_each(|t| *t = t.map(|v| canonical[v as usize]));
    let mut seen: HashMap<[u32; 3], u32> = HashMap::new();
    let mut dead = Vec::new();
    for (f, t) in faces.iter().enumerate() {
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            dead.push(f as u32);
            continue;
        }
        let mut s = *t;
        s.sort_unstable();
        if seen.insert(s, f as u32).is_some() {
            dead.push(f as u32);
        }
    }
    Welded { merged_vertices: merged, dead_faces: dead }
}

/// `mesh`'s positions and faces welded (attributes dropped), the dead faces removed: the
/// topology the decimator sees (for checks and reports).
pub fn welded_geometry(mesh: &Mesh) -> (Mesh, Welded) {
    let mut faces = mesh.faces.clone();
    let w = weld_coincident(&mesh.positions, &mut faces);
    let mut dead = w.dead_faces.iter().peekable();
    let live = faces
        .into_iter()
        .enumerate()
        .filter(|(f, _)| dead.next_if(|&&d| d == *f as u32).is_none())
        .map(|(_, t)| t)
        .collect();
    (Mesh::new(mesh.positions.clone(), live), w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_split_seam_is_closed_and_its_degenerate_faces_die() {
        // Two triangles sharing an edge whose second copy repeats positions 1 and 2 as 3, 4;
        // a fifth vertex duplicates vertex 0 and makes face 2 a repeated-index face.
        let pos = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, -0.0],
            [1.0, 1.0, 0.0],
            [0.0; 3],
        ];
        let mut faces = vec![[0, 1, 2], [3, 5, 4], [0, 6, 5], [4, 3, 0]];
        let w = weld_coincident(&pos, &mut faces);
        assert_eq!(w.merged_vertices, 3);
        assert_eq!(faces[1], [1, 5, 2]);
        // Face 2 became [0, 0, 5]; face 3 [2, 1, 0], the same vertices as face 0.
        assert_eq!(w.dead_faces, vec![2, 3]);
        let (m, w2) = welded_geometry(&Mesh::new(pos, vec![[0, 1, 2], [3, 5, 4], [0, 6, 5], [4, 3, 0]]));
        assert_eq!((m.faces, w2), (vec![[0, 1, 2], [1, 5, 2]], w));
    }

    #[test]
    fn distinct_positions_are_left_alone() {
        let pos = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
        let mut faces = vec![[0, 1, 2]];
        assert_eq!(weld_coincident(&pos, &mut faces), Welded::default());
        assert_eq!(faces, vec![[0, 1, 2]]);
    }
}
