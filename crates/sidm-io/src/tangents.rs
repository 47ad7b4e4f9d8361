//! Tangents by MikkTSpace (Mikkelsen 2008, "Simulation of wrinkled surfaces revisited"), the
//! tangent space glTF 2.0 §3.7.2.1 prescribes when a primitive has none, through
//! `bevy_mikktspace` (a safe Rust port, byte-identical to the reference C code; see
//! docs/decisions/092-tangents.md).
//!
//! ```text
//! per face corner: position, normal (Mesh::normals), uv (TEXCOORD_n of the normal map)
//! mikktspace -> one tangent per corner (xyz unit, w = ±1 handedness)
//! a corner it leaves without one (a face with no UV area and no neighbour): any unit
//!     vector perpendicular to its normal, w = 1
//! tangents welded by value into a Semantic::Tangent stream
//! ```

use sidm_mesh::{Attribute, Encoding, Mesh, Semantic};
use std::collections::HashMap;

struct Corners<'a> {
    mesh: &'a Mesh,
    uv: &'a dyn Fn(usize, usize) -> [f64; 2],
    out: Vec<[f32; 4]>,
}

impl bevy_mikktspace::Geometry for Corners<'_> {
    fn num_faces(&self) -> usize {
        self.mesh.faces.len()
    }
    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }
    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.positions[self.mesh.faces[face][vert] as usize].map(|x| x as f32)
    }
    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.normals.as_ref().map_or([0.0, 0.0, 1.0], |w| w.corner(face, vert).map(|x| x as f32))
    }
    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        (self.uv)(face, vert).map(|x| x as f32)
    }
    fn set_tangent(&mut self, t: Option<bevy_mikktspace::TangentSpace>, face: usize, vert: usize) {
        let n = self.normal(face, vert);
        self.out[3 * face + vert] = t.map_or_else(|| perpendicular(n), |t| t.tangent_encoded());
    }
}

/// A unit vector perpendicular to `n`, w = 1.
fn perpendicular(n: [f32; 3]) -> [f32; 4] {
    let a = if n[0].abs() < 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
    let d = a[0] * n[0] + a[1] * n[1] + a[2] * n[2];
    let t = [a[0] - d * n[0], a[1] - d * n[1], a[2] - d * n[2]];
    let l = (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt().max(f32::MIN_POSITIVE);
    [t[0] / l, t[1] / l, t[2] / l, 1.0]
}

/// MikkTSpace tangents of `mesh` for the UV set `uv_set` (0: [`Mesh::uv`], n: the
/// `TexCoord(n)` stream), as a `Tangent` stream; `None` without normals or that UV set.
pub fn generate_tangents(mesh: &Mesh, uv_set: u32) -> Option<Attribute> {
    mesh.normals.as_ref()?;
    let uv: Box<dyn Fn(usize, usize) -> [f64; 2]> = if uv_set == 0 {
        let w = mesh.uv.as_ref()?;
        Box::new(move |f, k| w.corner(f, k))
    } else {
        let a = mesh.attribute(&Semantic::TexCoord(uv_set)).filter(|a| a.dim == 2)?;
        Box::new(move |f, k| {
            let v = a.corner(f, k);
            [v[0], v[1]]
        })
    };
    let mut g = Corners { mesh, uv: &*uv, out: vec![[1.0, 0.0, 0.0, 1.0]; 3 * mesh.faces.len()] };
    // the error type has no variants: generation cannot fail
    let _ = bevy_mikktspace::generate_tangents(&mut g);
    let mut index: HashMap<[u32; 4], u32> = HashMap::new();
    let mut values = Vec::new();
    let mut corners = Vec::with_capacity(mesh.faces.len());
    for t in g.out.chunks_exact(3) {
        let c = [0, 1, 2].map(|k| {
            let key = t[k].map(f32::to_bits);
            let next = index.len() as u32;
            *index.entry(key).or_insert_with(|| {
                values.extend(t[k].map(f64::from));
                next
            })
        });
        corners.push(c);
    }
    Some(Attribute { semantic: Semantic::Tangent, encoding: Encoding::F32, dim: 4, values, corners })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_uv_mapped_plane_has_tangents_along_u() {
        let mut m = sidm_mesh::shapes::grid(4, 4, 1.0);
        let values = m.positions.iter().map(|p| [p[0], p[1]]).collect();
        m.uv = Some(sidm_mesh::Wedges { values, corners: m.faces.clone() });
        m.normals =
            Some(sidm_mesh::Wedges { values: vec![[0.0, 0.0, 1.0]], corners: vec![[0; 3]; m.faces.len()] });
        let t = generate_tangents(&m, 0).unwrap();
        assert_eq!(t.corners.len(), m.faces.len());
        for f in 0..m.faces.len() {
            for k in 0..3 {
                let v = t.corner(f, k);
                assert!((v[0] - 1.0).abs() < 1e-5 && v[1].abs() < 1e-5 && v[2].abs() < 1e-5, "{v:?}");
                assert_eq!(v[3].abs(), 1.0);
            }
        }
        m.normals = None;
        assert!(generate_tangents(&m, 0).is_none());
    }
}
