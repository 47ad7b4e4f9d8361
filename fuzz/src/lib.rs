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
