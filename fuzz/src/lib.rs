//! Shared bodies of the fuzz targets (issue 7): what must hold for *any* bytes.
//!
//! ```text
//! read(format, bytes):                      // one target per reader
//!     Err(e)  => e is one line that starts with the file name
//!     Ok(m)   => clean(m): Err is one line; Ok => MeshInfo (what `sidm info` prints)
//! decimate(bytes):
//!     bytes -> small mesh (<= 64 vertices, <= 128 faces) -> clean -> decimate(ratio)
//!     => no panic, every output index < vertex count, no repeated index in a face,
//!        no more non-manifold edges than the input
//! read_scene(bytes):    GLB -> read_gltf_scene: Err one line naming the file; Ok => every
//!                       stream parallel to the faces and in range (issue 20)
//! decode_meshopt(bytes): 6 parameter bytes + a compressed stream -> one meshopt bufferView
//!                       of a glTF -> read (the decoders, filters and quantized accessors)
//! ```

use sidm_io::Format;
use sidm_mesh::{Mesh, MeshInfo};
use std::path::Path;

/// The name errors are reported under: in a folder that does not exist, so a glTF buffer
/// URI relative to it never reaches a real file.
const NAME: &str = "/nonexistent-sidm-fuzz/input";

/// Decode `data` as `format` the way `sidm info` does; panics (= a crash the fuzzer
/// reports) when an error message breaks the one-line, names-the-file contract.
pub fn read(format: Format, data: &[u8]) {
    let path = Path::new(NAME).with_extension(format.extension());
    let check = |msg: String| {
        assert!(!msg.contains('\n'), "error spans lines: {msg:?}");
        assert!(msg.starts_with(path.to_str().unwrap()), "error does not name the file: {msg:?}");
    };
    match sidm_io::read_mesh_bytes(&path, format, data) {
        Err(e) => check(e.to_string()),
        Ok((mesh, _notes)) => match sidm_mesh::clean(mesh) {
            Err(e) => assert!(!e.to_string().contains('\n'), "{e}"),
            Ok((mesh, report)) => {
                let n = mesh.positions.len();
                assert!(mesh.faces.iter().flatten().all(|&i| (i as usize) < n));
                let info = MeshInfo::new(&mesh, &report);
                assert_eq!(info.faces, mesh.faces.len());
            }
        },
    }
}

/// A small mesh from fuzz bytes: byte 0 = vertex count (3..=64), then 3 bytes per vertex
/// (coordinates on a coarse integer grid, so exact ties and zero-area faces are common),
/// then 3 bytes per face (indices modulo the vertex count), at most 128 faces.
pub fn small_mesh(data: &[u8]) -> Option<(Mesh, &[u8])> {
    let (&n, rest) = data.split_first()?;
    let n = 3 + (n as usize % 62);
    if rest.len() < 3 * n {
        return None;
    }
    let (coords, rest) = rest.split_at(3 * n);
    let positions = coords.chunks_exact(3).map(|c| [0, 1, 2].map(|k| (c[k] as i8) as f64 / 8.0)).collect();
    let nf = (rest.len() / 3).min(128);
    let (faces_bytes, tail) = rest.split_at(3 * nf);
    let faces = faces_bytes.chunks_exact(3).map(|f| [0, 1, 2].map(|k| (f[k] as usize % n) as u32)).collect();
    Some((Mesh::new(positions, faces), tail))
}

/// Clean and decimate a small mesh to a fuzzed ratio; panics when an output invariant
/// breaks.
pub fn decimate(data: &[u8]) {
    let Some((mesh, tail)) = small_mesh(data) else { return };
    let Ok((mesh, _)) = sidm_mesh::clean(mesh) else { return };
    let ratio = tail.first().map_or(0.5, |&r| (r as f64 + 1.0) / 256.0);
    let preserve_boundary = tail.get(1).is_some_and(|&b| b & 1 == 1);
    let opts = sidm_qem::DecimateOptions { ratio, preserve_boundary, ..Default::default() };
    let out = match sidm_qem::decimate(&mesh, &opts) {
        Ok(out) => out,
        Err(e) => {
            assert!(!e.to_string().contains('\n'), "{e}");
            return;
        }
    };
    let m = &out.mesh;
    let n = m.positions.len();
    assert!(m.faces.len() <= mesh.faces.len(), "faces grew: {} -> {}", mesh.faces.len(), m.faces.len());
    for f in &m.faces {
        assert!(f.iter().all(|&i| (i as usize) < n), "face {f:?} past {n} vertices");
        assert!(f[0] != f[1] && f[1] != f[2] && f[0] != f[2], "face {f:?} repeats an index");
    }
    assert_eq!(out.vertex_birth.len(), n);
    assert_eq!(out.face_birth.len(), m.faces.len());
    assert!(out.vertex_birth.iter().all(|&b| (b as usize) < mesh.positions.len()));
    assert!(out.face_birth.iter().all(|&b| (b as usize) < mesh.faces.len()));
    assert_eq!(out.stats.output_faces, m.faces.len());
    // the link condition: no non-manifold edge created
    let nm = |m: &Mesh| sidm_mesh::Topology::new(m).non_manifold_edge_count();
    assert!(nm(m) <= nm(&mesh), "non-manifold edges {} -> {}", nm(&mesh), nm(m));
}

/// Read a GLB as a scene ([`sidm_io::read_gltf_scene_bytes`]: every attribute stream, skins,
/// morph targets, meshopt and quantization); panics when an error breaks the one-line,
/// names-the-file contract or a mesh breaks its invariants.
pub fn read_scene(data: &[u8]) {
    let path = Path::new(NAME).with_extension("glb");
    match sidm_io::read_gltf_scene_bytes(&path, data) {
        Err(e) => {
            let msg = e.to_string();
            assert!(!msg.contains('\n'), "error spans lines: {msg:?}");
            assert!(msg.starts_with(path.to_str().unwrap()), "error does not name the file: {msg:?}");
        }
        Ok(scene) => {
            for m in &scene.meshes {
                let n = m.mesh.positions.len();
                assert!(m.mesh.faces.iter().flatten().all(|&i| (i as usize) < n));
                for a in &m.mesh.extra {
                    assert_eq!(a.corners.len(), m.mesh.faces.len(), "{:?}", a.semantic);
                    assert!(a.corners.iter().flatten().all(|&c| (c as usize) < a.len()), "{:?}", a.semantic);
                }
                let missing = m.missing_streams(&m.mesh);
                assert!(m.keep.is_some() || missing.is_empty(), "{missing:?}");
            }
            let _ = scene.world_diagonal();
        }
    }
}

/// The EXT_meshopt_compression decoders and filters on fuzz bytes: byte 0 picks the mode,
/// 1 the filter, 2 the byte stride, 3..5 the count, 5 the accessor's component type; the
/// rest is the compressed stream, read as the POSITION of a one-primitive glTF.
pub fn decode_meshopt(data: &[u8]) {
    let Some((head, stream)) = data.split_at_checked(6) else { return };
    let mode = ["ATTRIBUTES", "TRIANGLES", "INDICES", "POINTS"][head[0] as usize % 4];
    let filter = ["NONE", "OCTAHEDRAL", "QUATERNION", "EXPONENTIAL", "COLOR", "SPIRAL"][head[1] as usize % 6];
    let stride = match head[2] % 8 {
        0 => 2,
        1 => 3,
        k => 4 * (k as usize - 1) * (1 + (head[2] as usize >> 3) % 16),
    };
    let count = u16::from_le_bytes([head[3], head[4]]) as usize;
    let (ct, normalized) = [(5126, false), (5123, false), (5122, true), (5121, true), (5120, false), (5125, false)]
        [head[5] as usize % 6];
    let b64 = base64(stream);
    let doc = serde_json::json!({
        "asset": { "version": "2.0" },
        "extensionsUsed": ["EXT_meshopt_compression", "KHR_mesh_quantization"],
        "buffers": [
            { "byteLength": stream.len(), "uri": format!("data:application/octet-stream;base64,{b64}") },
            { "byteLength": count * stride, "extensions": { "EXT_meshopt_compression": { "fallback": true } } }
        ],
        "bufferViews": [{ "buffer": 1, "byteLength": count * stride, "byteStride": stride.max(4),
            "extensions": { "EXT_meshopt_compression": { "buffer": 0, "byteLength": stream.len(),
                "byteStride": stride, "count": count, "mode": mode, "filter": filter } } }],
        "accessors": [{ "bufferView": 0, "componentType": ct, "normalized": normalized, "count": count / 3 * 3,
            "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 1] }],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0 } }] }],
        "nodes": [{ "mesh": 0 }],
        "scenes": [{ "nodes": [0] }]
    });
    read(Format::Gltf, &serde_json::to_vec(&doc).unwrap());
}

/// Standard base64 with padding.
fn base64(data: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(data.len().div_ceil(3) * 4);
    for c in data.chunks(3) {
        let n = (c[0] as u32) << 16 | (*c.get(1).unwrap_or(&0) as u32) << 8 | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            s.push(if k <= c.len() { A[(n >> (18 - 6 * k)) as usize & 63] as char } else { '=' });
        }
    }
    s
}
