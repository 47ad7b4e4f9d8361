//! The one glTF mesh builder: a triangle mesh assembled from parts — the primitives of one
//! glTF mesh (`gltf_scene.rs`), or the world-space instances of a scene's meshes
//! (`gltf_read.rs`, the flattened reader) — whose positions, UVs and normals are welded by
//! bits across the parts ([`crate::weld`]).
//!
//! ```text
//! add a part:  vmap = weld(part positions), uvmap = weld(part UVs), nmap = weld(normals)
//!              faces      += part triangles through vmap, one slot per face
//!              uv corners += part triangles through uvmap (normals alike); the caller
//!                            decides what a part without the stream gives
//! finish:      positions = welded values; uv, normals = Wedges { welded values, corners }
//! ```
//!
//! Welding keeps first-seen order, so the output is the parts concatenated in the order
//! they were added, shared values merged.

use crate::weld::Welder;
use sidm_mesh::Wedges;

#[derive(Default)]
pub(crate) struct WeldedMesh {
    pub positions: Option<Welder<3>>,
    pub uv: Option<Welder<2>>,
    pub normals: Option<Welder<3>>,
    pub faces: Vec<[u32; 3]>,
    pub uv_corners: Vec<[u32; 3]>,
    pub normal_corners: Vec<[u32; 3]>,
    /// The slot of each face.
    pub face_slot: Vec<u32>,
}

/// A finished [`WeldedMesh`].
pub(crate) struct Welded {
    pub positions: Vec<[f64; 3]>,
    pub faces: Vec<[u32; 3]>,
    pub uv: Option<Wedges<2>>,
    pub normals: Option<Wedges<3>>,
    pub face_slot: Vec<u32>,
}

impl WeldedMesh {
    /// Weld a part's positions (about `n`); each one's index in the mesh.
    pub fn weld_positions(&mut self, n: usize, values: impl Iterator<Item = [f64; 3]>) -> Vec<u32> {
        weld_into(&mut self.positions, n, values)
    }

    /// Weld a part's UV values; each one's index in the mesh's UV values.
    pub fn weld_uvs(&mut self, n: usize, values: impl Iterator<Item = [f64; 2]>) -> Vec<u32> {
        weld_into(&mut self.uv, n, values)
    }

    /// Weld a part's normal values; each one's index in the mesh's normal values.
    pub fn weld_normals(&mut self, n: usize, values: impl Iterator<Item = [f64; 3]>) -> Vec<u32> {
        weld_into(&mut self.normals, n, values)
    }

    /// The welded values and corners; a stream no part welded a value of is `None`.
    pub fn finish(self) -> Welded {
        Welded {
            positions: self.positions.map_or(Vec::new(), |w| w.values),
            faces: self.faces,
            uv: self.uv.map(|w| Wedges { values: w.values, corners: self.uv_corners }),
            normals: self.normals.map(|w| Wedges { values: w.values, corners: self.normal_corners }),
            face_slot: self.face_slot,
        }
    }
}

/// Weld `values` into `welder` (made, with room for `n`, on first use).
fn weld_into<const N: usize>(
    welder: &mut Option<Welder<N>>,
    n: usize,
    values: impl Iterator<Item = [f64; N]>,
) -> Vec<u32> {
    let w = welder.get_or_insert_with(|| Welder::with_capacity(n));
    values.map(|v| w.insert(v)).collect()
}
