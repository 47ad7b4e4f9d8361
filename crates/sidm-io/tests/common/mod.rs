//! Fixtures shared by the integration tests: procedural meshes with material slots.
#![allow(dead_code)]

use sidm_mesh::{MaterialSource, Materials, Mesh};
use std::path::Path;

/// A 4x2 grid (f32-exact coordinates) with UVs; faces alternate between two slots in
/// blocks, slot 1 first used after slot 0.
pub fn two_material(names: [&str; 2], source: MaterialSource) -> Mesh {
    let mut m = sidm_mesh::shapes::grid(4, 2, 1.0);
    // UVs = (x, y) per vertex (the grid's positions are f32-exact)
    let values = m.positions.iter().map(|p| [p[0], p[1]]).collect();
    m.uv = Some(sidm_mesh::Wedges { values, corners: m.faces.clone() });
    let face = (0..m.faces.len() as u32).map(|f| (f / 3) % 2).collect();
    m.materials = Some(Materials { names: names.map(String::from).to_vec(), face, source });
    m
}

/// A 1x1 RGBA PNG.
pub const PNG: [u8; 70] = [
    137, 80, 78, 71, 13, 10, 26, 10, 0, 0, 0, 13, 73, 72, 68, 82, 0, 0, 0, 1, 0, 0, 0, 1, 8, 6, 0, 0, 0, 31,
    21, 196, 137, 0, 0, 0, 13, 73, 68, 65, 84, 120, 218, 99, 100, 96, 248, 95, 15, 0, 2, 135, 1, 128, 235,
    71, 186, 146, 0, 0, 0, 0, 73, 69, 78, 68, 174, 66, 96, 130,
];

/// A textured two-material mesh as the glTF reader would give it: image 0 a file (absolute
/// path), image 1 embedded (data URI); material 1 uses KHR_texture_transform.
pub fn textured(dir: &Path) -> Mesh {
    let tex = dir.join("tex file.png");
    std::fs::write(&tex, PNG).unwrap();
    let tex = std::fs::canonicalize(tex).unwrap();
    let data = format!("data:image/png;base64,{}", base64(&PNG));
    let source = MaterialSource::Gltf {
        materials: vec![
            r#"{"name":"cloth","pbrMetallicRoughness":{"baseColorTexture":{"index":0},"metallicFactor":0.0}}"#
                .into(),
            r#"{"name":"skin","pbrMetallicRoughness":{"baseColorTexture":{"index":1,"extensions":{"KHR_texture_transform":{"scale":[2.0,2.0]}}}}}"#.into(),
        ],
        textures: r#"[{"source":0,"sampler":0},{"source":1}]"#.into(),
        images: serde_json::json!([{ "uri": tex.to_string_lossy() }, { "uri": data, "name": "embedded" }])
            .to_string(),
        samplers: r#"[{"magFilter":9729,"wrapS":33071}]"#.into(),
    };
    two_material(["cloth", "skin"], source)
}

fn base64(b: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in b.chunks(3) {
        let n = (c[0] as u32) << 16 | (*c.get(1).unwrap_or(&0) as u32) << 8 | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                s.push(A[(n >> (18 - 6 * k)) as usize & 63] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}
pub mod scenes;
pub mod validator;
