//! The shared meshes: load (SPEC §1 clean), strip attributes and drop unreferenced
//! vertices, so every tool decimates, and every metric samples, the same geometry
//! (bunny has 1113 stray scan points that would otherwise distort nothing but the
//! vertex counts, and MeshLab's autoclean would drop them on its side only).

use anyhow::{Context, Result};
use sidm_mesh::Mesh;
use sidm_spatial::TriangleBvh;
use std::path::Path;

/// The meshes of issue 3's comparison, smallest first.
pub const DEFAULT_MESHES: &[&str] = &["fandisk", "bunny", "nefertiti", "igea", "mountain", "dragon"];

/// A source mesh ready for the comparison.
pub struct Source {
    pub name: String,
    /// Geometry only, unreferenced vertices dropped.
    pub mesh: Mesh,
    /// BVH of `mesh`, for flipped-face counts.
    pub bvh: TriangleBvh,
    /// Vertices and faces of the file after SPEC §1 cleaning (before compaction).
    pub file_vertices: usize,
    pub file_faces: usize,
    /// Unreferenced vertices that were dropped.
    pub dropped_vertices: usize,
}

/// Loads `dir/name.obj`.
pub fn load_source(dir: &Path, name: &str) -> Result<Source> {
    let path = dir.join(format!("{name}.obj"));
    let (mesh, _) = sidm_io::load_mesh(&path).with_context(|| format!("loading {}", path.display()))?;
    let (file_vertices, file_faces) = (mesh.positions.len(), mesh.faces.len());
    let mesh = compact(&mesh);
    let bvh = TriangleBvh::from_mesh(&mesh).with_context(|| format!("BVH of {name}"))?;
    Ok(Source {
        name: name.to_string(),
        dropped_vertices: file_vertices - mesh.positions.len(),
        file_vertices,
        file_faces,
        bvh,
        mesh,
    })
}

/// Positions and faces of `mesh` with unreferenced vertices dropped (order kept) and
/// attributes stripped.
pub fn compact(mesh: &Mesh) -> Mesh {
    let used = mesh.used_vertices();
    let mut remap = vec![u32::MAX; mesh.positions.len()];
    let mut positions = Vec::new();
    for (v, p) in mesh.positions.iter().enumerate() {
        if used[v] {
            remap[v] = positions.len() as u32;
            positions.push(*p);
        }
    }
    let faces = mesh.faces.iter().map(|f| f.map(|v| remap[v as usize])).collect();
    Mesh::new(positions, faces)
}

/// Distinct attribute keys per vertex of `mesh` (its corners' UV, normal when
/// `with_normals`, and material, by value): 1 off the seams, 2 on a seam, more at seam
/// corners (what the diagnostic examples print).
pub fn keys_per_vertex(mesh: &Mesh, with_normals: bool) -> Vec<usize> {
    let mut k: Vec<Vec<Vec<u64>>> = vec![Vec::new(); mesh.positions.len()];
    for (f, t) in mesh.faces.iter().enumerate() {
        for (j, &v) in t.iter().enumerate() {
            let mut key = Vec::new();
            if let Some(w) = &mesh.uv {
                key.extend(w.corner(f, j).map(|x| (x + 0.0).to_bits()));
            }
            if let (true, Some(w)) = (with_normals, &mesh.normals) {
                key.extend(w.corner(f, j).map(|x| (x + 0.0).to_bits()));
            }
            if let Some(m) = &mesh.materials {
                key.push(m.face[f] as u64);
            }
            if !k[v as usize].contains(&key) {
                k[v as usize].push(key);
            }
        }
    }
    k.iter().map(Vec::len).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compact_drops_unreferenced_vertices() {
        let m =
            Mesh::new(vec![[9.0; 3], [0.0; 3], [1.0, 0.0, 0.0], [7.0; 3], [0.0, 1.0, 0.0]], vec![[1, 2, 4]]);
        let c = compact(&m);
        assert_eq!(c.positions, vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        assert_eq!(c.faces, vec![[0, 1, 2]]);
    }
}
