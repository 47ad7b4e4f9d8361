//! meshoptimizer with attributes, as gltfpack 1.3 calls it (`gltf/mesh.cpp`,
//! `simplifyMesh`): `meshopt::simplify_with_attributes_and_locks` on the unwelded vertex
//! buffer a glTF file would hold.
//!
//! ```text
//! vertices = one per distinct (position, UV, normal, colour, material) of the corners
//! gltfpack's simplifyUvSplit: a vertex used by faces of both UV windings is split, the
//!     faces of negative UV area take the copy (a mirror line becomes a seam)
//! attributes: normal xyz weight 0.5 each; COLOR_0 rgb·a weight 1 each (UVs are not
//!     weighted: gltfpack keeps them through the seams alone)
//! options: none (seams kept, LockBorder off; no Prune, so both tools are compared at the
//!     same face count), target_error = f32::MAX unless an error limit is asked for
//! output: the faces by position index, UV / normal wedges and materials from the
//!     vertices they use (meshoptimizer never moves a vertex or changes a value)
//! UV flips: after the split every vertex is used by faces of one UV winding only (or
//!     flat ones), so an output face is flipped when its winding differs from that of
//!     its vertices' source faces (exact: `uv_flips.rs`)
//! ```
//!
//! Positions go in as f32 re-centred on the bounding-box centre, as in `meshopt_tool.rs`.

use crate::tool::Outcome;
use anyhow::{Context, Result};
use meshopt::{SimplifyOptions, SimplifyVertex, VertexDataAdapter};
use sidm_mesh::{Materials, Mesh, Semantic, Wedges};
use std::collections::HashMap;
use std::time::Instant;

/// gltfpack's weight of each normal component.
pub const NORMAL_WEIGHT: f32 = 0.5;
/// gltfpack's weight of each (alpha-premultiplied) colour component.
pub const COLOR_WEIGHT: f32 = 1.0;

/// The unwelded vertex buffer of a mesh with wedges.
struct Unwelded {
    /// Position index of each vertex.
    position: Vec<u32>,
    /// Corner `(f, k)` of the mesh -> vertex.
    corner: Vec<u32>,
    uv: Vec<[f64; 2]>,
    normal: Vec<[f64; 3]>,
    color: Vec<[f64; 3]>,
    material: Vec<u32>,
}

/// A glTF vertex: position index, UV, normal and colour bits, material slot.
type VertexKey = (u32, [u64; 2], [u64; 3], [u64; 3], u32);

fn bits<const N: usize>(x: [f64; N]) -> [u64; N] {
    x.map(|v| (v + 0.0).to_bits())
}

impl Unwelded {
    fn new(mesh: &Mesh) -> Self {
        let color = mesh.attribute(&Semantic::Color(0));
        let mut map: HashMap<VertexKey, u32> = HashMap::new();
        let mut u = Unwelded {
            position: Vec::new(),
            corner: Vec::with_capacity(3 * mesh.faces.len()),
            uv: Vec::new(),
            normal: Vec::new(),
            color: Vec::new(),
            material: Vec::new(),
        };
        for (f, t) in mesh.faces.iter().enumerate() {
            for (k, &p) in t.iter().enumerate() {
                let uv = mesh.uv.as_ref().map_or([0.0; 2], |w| w.corner(f, k));
                let n = mesh.normals.as_ref().map_or([0.0; 3], |w| w.corner(f, k));
                let c = color.map_or([0.0; 3], |a| {
                    let v = a.corner(f, k);
                    let alpha = if a.dim > 3 { v[3] } else { 1.0 };
                    [v[0] * alpha, v[1] * alpha, v[2] * alpha]
                });
                let m = mesh.materials.as_ref().map_or(0, |m| m.face[f]);
                let next = u.position.len() as u32;
                let id = *map.entry((p, bits(uv), bits(n), bits(c), m)).or_insert_with(|| {
                    u.position.push(p);
                    u.uv.push(uv);
                    u.normal.push(n);
                    u.color.push(c);
                    u.material.push(m);
                    next
                });
                u.corner.push(id);
            }
        }
        u
    }

    /// Signed UV area of the face with vertices `t`.
    fn uv_area(&self, t: [u32; 3]) -> f64 {
        let [a, b, c] = t.map(|v| self.uv[v as usize]);
        (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
    }

    /// UV winding of each source face: 1 positive, 2 negative, 0 flat.
    fn windings(&self, faces: usize) -> Vec<u8> {
        (0..faces)
            .map(|f| {
                let area = self.uv_area([0, 1, 2].map(|k| self.corner[3 * f + k]));
                u8::from(area > 0.0) + 2 * u8::from(area < 0.0)
            })
            .collect()
    }

    /// Per vertex, the windings of the source faces using it (bit set: 1, 2 or 3).
    fn vertex_windings(&self, faces: usize) -> Vec<u8> {
        let mut seen = vec![0u8; self.position.len()];
        for (f, s) in self.windings(faces).iter().enumerate() {
            for k in 0..3 {
                seen[self.corner[3 * f + k] as usize] |= s;
            }
        }
        seen
    }

    /// Output faces (`out`, vertex triples) whose UV winding differs from their vertices'
    /// source windings (flat ones count where their vertices' faces are not flat).
    fn uv_flipped(&self, faces: usize, out: &[u32]) -> usize {
        let seen = self.vertex_windings(faces);
        out.chunks_exact(3)
            .filter(|t| {
                let w = t.iter().fold(0u8, |a, &v| a | seen[v as usize]);
                let s = match w {
                    1 => 1.0,
                    2 => -1.0,
                    _ => return false,
                };
                crate::uv_flips::flipped(s, self.uv_area([t[0], t[1], t[2]]))
            })
            .count()
    }

    /// gltfpack's `simplifyUvSplit`: vertices used by faces of both UV windings get a copy
    /// for the faces of negative UV area; returns the number of vertices before the split.
    fn split_uv_mirrors(&mut self, faces: usize) -> usize {
        let n = self.position.len();
        let sign = self.windings(faces);
        let seen = self.vertex_windings(faces);
        let mut copy = vec![u32::MAX; n];
        for v in 0..n {
            if seen[v] == 3 {
                copy[v] = self.position.len() as u32;
                self.position.push(self.position[v]);
                self.uv.push(self.uv[v]);
                self.normal.push(self.normal[v]);
                self.color.push(self.color[v]);
                self.material.push(self.material[v]);
            }
        }
        for (f, &s) in sign.iter().enumerate() {
            for k in 0..3 {
                let v = &mut self.corner[3 * f + k];
                if s == 2 && copy[*v as usize] != u32::MAX {
                    *v = copy[*v as usize];
                }
            }
        }
        n
    }

    /// The attribute stream and weights gltfpack passes (normals, colours).
    fn attributes(&self, mesh: &Mesh) -> (Vec<f32>, Vec<f32>) {
        let has_color = mesh.attribute(&Semantic::Color(0)).is_some();
        let mut weights = Vec::new();
        if mesh.normals.is_some() {
            weights.extend([NORMAL_WEIGHT; 3]);
        }
        if has_color {
            weights.extend([COLOR_WEIGHT; 3]);
        }
        let mut data = Vec::with_capacity(self.position.len() * weights.len().max(1));
        for v in 0..self.position.len() {
            if mesh.normals.is_some() {
                data.extend(self.normal[v].map(|x| x as f32));
            }
            if has_color {
                data.extend(self.color[v].map(|x| x as f32));
            }
            if weights.is_empty() {
                data.push(0.0);
            }
        }
        (data, weights)
    }

    /// The output mesh of meshoptimizer's index buffer `out`.
    fn to_mesh(&self, mesh: &Mesh, out: &[u32]) -> Mesh {
        let corners: Vec<[u32; 3]> = out.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
        let mut m = Mesh::new(
            mesh.positions.clone(),
            corners.iter().map(|t| t.map(|v| self.position[v as usize])).collect(),
        );
        if mesh.uv.is_some() {
            m.uv = Some(Wedges { values: self.uv.clone(), corners: corners.clone() });
        }
        if mesh.normals.is_some() {
            m.normals = Some(Wedges { values: self.normal.clone(), corners: corners.clone() });
        }
        m.materials = mesh.materials.as_ref().map(|src| Materials {
            names: src.names.clone(),
            face: corners.iter().map(|t| self.material[t[0] as usize]).collect(),
            source: src.source.clone(),
        });
        m
    }
}

/// Simplifies `mesh` (with its UV / normal wedges, `COLOR_0` and materials) to about
/// `target_faces` faces, `reps` times, with an error limit (meshoptimizer's relative
/// error) or none.
pub fn run(mesh: &Mesh, target_faces: usize, target_error: Option<f32>, reps: usize) -> Result<Outcome> {
    let c = mesh.bbox().context("meshopt input has no faces")?.center();
    let mut u = Unwelded::new(mesh);
    if mesh.uv.is_some() {
        u.split_uv_mirrors(mesh.faces.len());
    }
    let verts: Vec<[f32; 3]> = u
        .position
        .iter()
        .map(|&p| {
            let p = mesh.positions[p as usize];
            [(p[0] - c[0]) as f32, (p[1] - c[1]) as f32, (p[2] - c[2]) as f32]
        })
        .collect();
    let (attrs, weights) = u.attributes(mesh);
    let stride = 4 * weights.len().max(1);
    let adapter = VertexDataAdapter::new(meshopt::typed_to_bytes(&verts), 12, 0)
        .map_err(|e| anyhow::anyhow!("meshopt vertex adapter: {e:?}"))?;
    let locks = vec![SimplifyVertex::None; verts.len()];
    let error = target_error.unwrap_or(f32::MAX);
    let simplify = || {
        meshopt::simplify_with_attributes_and_locks(
            &u.corner,
            &adapter,
            &attrs,
            &weights,
            stride,
            &locks,
            3 * target_faces,
            error,
            SimplifyOptions::None,
            None,
        )
    };
    for _ in 0..crate::tool::WARMUP {
        std::hint::black_box(simplify());
    }
    let mut times_ms = Vec::with_capacity(reps);
    let mut out = Vec::new();
    for _ in 0..reps.max(1) {
        let t = Instant::now();
        out = simplify();
        times_ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let uv_flipped = mesh.uv.as_ref().map(|_| u.uv_flipped(mesh.faces.len(), &out));
    Ok(Outcome { mesh: u.to_mesh(mesh, &out), times_ms, uv_flipped })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A UV-mapped grid whose right half is mirrored in U: the middle column is used by
    /// faces of both windings.
    fn mirrored_grid() -> Mesh {
        let mut m = sidm_mesh::shapes::grid(4, 2, 1.0);
        let values: Vec<[f64; 2]> = m.positions.iter().map(|p| [0.5 - (p[0] - 0.5).abs(), p[1]]).collect();
        let corners = m.faces.clone();
        m.uv = Some(Wedges { values, corners });
        m
    }

    #[test]
    fn mirror_vertices_are_split() {
        let m = mirrored_grid();
        let mut u = Unwelded::new(&m);
        let before = u.split_uv_mirrors(m.faces.len());
        assert_eq!(before, m.positions.len());
        // The three vertices of the mirror line (x = 0.5) get a copy each.
        assert_eq!(u.position.len(), before + 3);
    }

    #[test]
    fn reaches_the_target_and_keeps_the_wedges() {
        let m = sidm_mesh::shapes::torus(1.0, 0.3, 32, 12);
        let mut m2 = m.clone();
        let values: Vec<[f64; 2]> = m.positions.iter().map(|p| [p[0], p[1]]).collect();
        m2.uv = Some(Wedges { values, corners: m.faces.clone() });
        let o = run(&m2, 300, None, 1).unwrap();
        let n = o.mesh.faces.len();
        assert!((250..=300).contains(&n), "{n} faces");
        assert_eq!(o.mesh.uv.as_ref().unwrap().corners.len(), n);
    }
}
