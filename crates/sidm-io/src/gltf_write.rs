//! glTF 2.0 writer (`.glb` binary container, or `.gltf` with the buffer as a base64 data
//! URI so the output stays one atomically written file).
//!
//! ```text
//! for each face corner, in face order:
//!     key = (position, uv, normal) indices -> glTF vertex (new on first sight)
//! BIN = POSITION f32x3 | NORMAL f32x3 | TEXCOORD_0 f32x2 | indices u32   (4-byte aligned views)
//! JSON: one scene, one node, one mesh, one TRIANGLES primitive; POSITION min/max;
//!       bufferView targets ARRAY_BUFFER / ELEMENT_ARRAY_BUFFER
//! GLB: "glTF" v2 header, JSON chunk padded with spaces, BIN chunk padded with zeros
//! ```
//!
//! Wedges are un-welded into glTF vertices (a seam vertex is written once per distinct
//! attribute combination); the reader welds them back. Positions, normals and UVs are
//! stored as f32 (normals re-normalized); unreferenced vertices are not written.

use sidm_mesh::Mesh;
use std::collections::HashMap;

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;

pub(crate) fn encode_gltf(mesh: &Mesh, glb: bool) -> Result<Vec<u8>, String> {
    if mesh.faces.is_empty() {
        return Err("the mesh has no triangles; glTF needs at least one".into());
    }
    let uv = mesh.uv.as_ref();
    let nrm = mesh.normals.as_ref();
    // un-weld: one glTF vertex per distinct (position, uv, normal) corner
    let mut map: HashMap<[u32; 3], u32> = HashMap::with_capacity(mesh.positions.len());
    let mut verts: Vec<[u32; 3]> = Vec::with_capacity(mesh.positions.len());
    let mut indices: Vec<u32> = Vec::with_capacity(mesh.faces.len() * 3);
    for (f, face) in mesh.faces.iter().enumerate() {
        for (k, &v) in face.iter().enumerate() {
            let key = [v, uv.map_or(0, |w| w.corners[f][k]), nrm.map_or(0, |w| w.corners[f][k])];
            let next = verts.len() as u32;
            let i = *map.entry(key).or_insert_with(|| {
                verts.push(key);
                next
            });
            indices.push(i);
        }
    }
    let n = verts.len();
    let mut bin: Vec<u8> = Vec::with_capacity(n * 32 + indices.len() * 4);
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut attributes = serde_json::Map::new();

    // POSITION with min/max
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    let start = bin.len();
    for v in &verts {
        let p = mesh.positions[v[0] as usize].map(|x| x as f32);
        for c in 0..3 {
            lo[c] = lo[c].min(p[c]);
            hi[c] = hi[c].max(p[c]);
            bin.extend_from_slice(&p[c].to_le_bytes());
        }
    }
    views.push(view(start, bin.len(), ARRAY_BUFFER));
    attributes.insert("POSITION".into(), accessors.len().into());
    accessors.push(serde_json::json!({
        "bufferView": views.len() - 1, "componentType": FLOAT, "count": n, "type": "VEC3",
        "min": lo.map(|x| x as f64), "max": hi.map(|x| x as f64),
    }));
    if let Some(w) = nrm {
        let start = bin.len();
        for v in &verts {
            let x = w.values[v[2] as usize];
            let len = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
            let x = if len > 0.0 { x.map(|c| c / len) } else { x };
            for c in x {
                bin.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        views.push(view(start, bin.len(), ARRAY_BUFFER));
        attributes.insert("NORMAL".into(), accessors.len().into());
        accessors.push(serde_json::json!({
            "bufferView": views.len() - 1, "componentType": FLOAT, "count": n, "type": "VEC3",
        }));
    }
    if let Some(w) = uv {
        let start = bin.len();
        for v in &verts {
            for c in w.values[v[1] as usize] {
                bin.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        views.push(view(start, bin.len(), ARRAY_BUFFER));
        attributes.insert("TEXCOORD_0".into(), accessors.len().into());
        accessors.push(serde_json::json!({
            "bufferView": views.len() - 1, "componentType": FLOAT, "count": n, "type": "VEC2",
        }));
    }
    let start = bin.len();
    for i in &indices {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    views.push(view(start, bin.len(), ELEMENT_ARRAY_BUFFER));
    let index_accessor = accessors.len();
    accessors.push(serde_json::json!({
        "bufferView": views.len() - 1, "componentType": UNSIGNED_INT, "count": indices.len(), "type": "SCALAR",
    }));
    if bin.len() > u32::MAX as usize - 1024 {
        return Err(format!("the binary buffer ({} bytes) is too large for glTF", bin.len()));
    }
    let mut buffer = serde_json::json!({ "byteLength": bin.len() });
    if !glb {
        buffer["uri"] =
            format!("data:application/octet-stream;base64,{}", crate::base64::encode(&bin)).into();
    }
    let doc = serde_json::json!({
        "asset": { "version": "2.0", "generator": "sidm" },
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0 }],
        "meshes": [{ "primitives": [{ "attributes": attributes, "indices": index_accessor, "mode": 4 }] }],
        "buffers": [buffer],
        "bufferViews": views,
        "accessors": accessors,
    });
    let json = serde_json::to_vec(&doc).map_err(|e| e.to_string())?;
    if !glb {
        return Ok(json);
    }
    let pad = |len: usize| (4 - len % 4) % 4;
    let json_len = json.len() + pad(json.len());
    let bin_len = bin.len() + pad(bin.len());
    let total = 12 + 8 + json_len + 8 + bin_len;
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json_len as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.resize(out.len() + pad(json.len()), b' ');
    out.extend_from_slice(&(bin_len as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out.resize(out.len() + pad(bin.len()), 0);
    debug_assert_eq!(out.len(), total);
    Ok(out)
}

fn view(start: usize, end: usize, target: u32) -> serde_json::Value {
    serde_json::json!({ "buffer": 0, "byteOffset": start, "byteLength": end - start, "target": target })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gltf_read::read_gltf;
    use sidm_mesh::Wedges;
    use std::path::Path;

    /// Two triangles sharing an edge whose UVs differ across it (a seam).
    fn seam_quad() -> Mesh {
        Mesh {
            positions: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
                [5.0, 5.0, 5.0],
            ],
            faces: vec![[0, 1, 2], [0, 2, 3]],
            uv: Some(Wedges {
                values: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.5, 0.5], [0.25, 0.75], [0.0, 1.0]],
                corners: vec![[0, 1, 2], [3, 4, 5]],
            }),
            normals: Some(Wedges { values: vec![[0.0, 0.0, 1.0]], corners: vec![[0, 0, 0]; 2] }),
            materials: None,
        }
    }

    #[test]
    fn glb_and_gltf_round_trip_and_reweld() {
        let m = seam_quad();
        for glb in [true, false] {
            let bytes = encode_gltf(&m, glb).unwrap();
            if glb {
                assert_eq!(&bytes[..4], b"glTF");
                assert_eq!(bytes.len() % 4, 0);
            }
            let (back, notes) = read_gltf(Path::new("t.glb"), &bytes).unwrap();
            assert!(notes.is_empty(), "{notes:?}");
            // the unreferenced vertex 4 is dropped, the seam is welded back to 4 positions
            assert_eq!(back.positions, m.positions[..4].to_vec());
            assert_eq!(back.faces, m.faces);
            assert_eq!(back.uv, m.uv);
            assert_eq!(back.normals, m.normals);
        }
    }

    #[test]
    fn empty_mesh_is_refused() {
        assert!(encode_gltf(&Mesh::default(), true).is_err());
    }
}
