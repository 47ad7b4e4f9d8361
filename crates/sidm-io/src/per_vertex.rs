//! Per-corner streams as per-vertex values, for the formats whose attributes are per vertex
//! (PLY properties, OBJ `v x y z r g b`).
//!
//! ```text
//! for each face f, corner k (vertex v):  value = values[corners[f][k]]
//!     first corner of v sets out[v]; a later corner with another value -> None (a seam)
//! ```

/// `dim` numbers per vertex (`vertices` of them, unreferenced ones zero) when every corner
/// of a vertex has the same value, else `None`. `values` holds `dim` numbers per value,
/// `corners[f][k]` indexes them for corner `k` of `faces[f]`.
pub(crate) fn per_vertex(
    faces: &[[u32; 3]],
    vertices: usize,
    values: &[f64],
    dim: usize,
    corners: &[[u32; 3]],
) -> Option<Vec<f64>> {
    let mut out = vec![0.0; vertices * dim];
    let mut set = vec![false; vertices];
    for (face, corner) in faces.iter().zip(corners) {
        for (&v, &c) in face.iter().zip(corner) {
            let (v, c) = (v as usize, c as usize);
            let x = &values[c * dim..(c + 1) * dim];
            let at = &mut out[v * dim..(v + 1) * dim];
            if !set[v] {
                set[v] = true;
                at.copy_from_slice(x);
            } else if at != x {
                return None;
            }
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_value_per_vertex_or_none() {
        let faces = [[0, 1, 2], [2, 1, 3]];
        let values = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0];
        let same = per_vertex(&faces, 5, &values, 2, &[[0, 1, 2], [2, 1, 3]]).unwrap();
        assert_eq!(same, vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 0.0, 0.0]);
        assert!(per_vertex(&faces, 4, &values, 2, &[[0, 1, 2], [3, 1, 3]]).is_none());
    }
}
