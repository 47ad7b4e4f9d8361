//! LOD chains as one glTF 2.0 file with the `MSFT_lod` vendor extension (Khronos glTF
//! repository, extensions/2.0/Vendor/MSFT_lod): node 0 carries the finest mesh and
//! `extensions.MSFT_lod.ids` lists the nodes of the coarser levels, finest to coarsest;
//! `extras.MSFT_screencoverage` holds one switching hint per level (level k is shown
//! while the object covers between coverage[k] and coverage[k-1] of the screen; below the
//! last value nothing is drawn).
//!
//! ```text
//! check: levels non-empty, coverage.len() == levels.len(), finite, > 0, strictly decreasing
//! doc = DocBuilder (gltf_write): mesh k = levels[k] (materials shared between levels)
//! nodes = [ {mesh 0, MSFT_lod.ids = [1..n), extras.MSFT_screencoverage}, {mesh 1}, ... ]
//! scene = [node 0]        // a reader without MSFT_lod sees level 0 only
//! .glb  -> write_atomic(path, GLB)
//! .gltf -> write_atomic(stem.bin, BIN); write_atomic(path, JSON with "uri": "stem.bin")
//! ```
//!
//! A single level is written without the extension (nothing to switch to) but with its
//! coverage in `extras`.

use crate::gltf_write::{percent_encode, Container, DocBuilder};
use crate::{Format, IoError};
use sidm_mesh::Mesh;
use std::path::Path;

/// Write an LOD chain to `path` (`.gltf` + a sibling `.bin` named after it, or `.glb`),
/// every file atomically. `levels[0]` is the finest level; `screen_coverage[k]` is the
/// MSFT_screencoverage hint of level k (one per level, strictly decreasing, positive).
/// Levels from the same source share their material objects and textures.
pub fn write_gltf_lods(path: &Path, levels: &[&Mesh], screen_coverage: &[f64]) -> Result<(), IoError> {
    let bad = |message: String| IoError::Unwritable { path: path.to_path_buf(), message };
    let format = Format::from_path(path)?;
    if !matches!(format, Format::Gltf | Format::Glb) {
        return Err(bad("an LOD chain is written as .gltf or .glb".into()));
    }
    if levels.is_empty() {
        return Err(bad("an LOD chain needs at least one level".into()));
    }
    if screen_coverage.len() != levels.len() {
        return Err(bad(format!(
            "{} screen coverage values for {} levels (one per level)",
            screen_coverage.len(),
            levels.len()
        )));
    }
    if let Some(x) = screen_coverage.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
        return Err(bad(format!("screen coverage {x} is not a positive finite number")));
    }
    if let Some(w) = screen_coverage.windows(2).find(|w| w[1] >= w[0]) {
        return Err(bad(format!(
            "screen coverage must decrease from level to level ({} then {})",
            w[0], w[1]
        )));
    }
    for m in levels {
        crate::check_writable(path, m)?;
    }
    let dir = path.parent().unwrap_or(Path::new(""));
    let mut doc = DocBuilder::new(dir);
    let mut nodes = Vec::with_capacity(levels.len());
    for (k, m) in levels.iter().enumerate() {
        let mesh = doc.add_mesh(m).map_err(|e| bad(format!("level {k}: {e}")))?;
        nodes.push(serde_json::json!({ "name": format!("LOD{k}"), "mesh": mesh }));
    }
    nodes[0]["extras"] = serde_json::json!({ "MSFT_screencoverage": screen_coverage });
    let mut extensions: Vec<&str> = Vec::new();
    if levels.len() > 1 {
        nodes[0]["extensions"] =
            serde_json::json!({ "MSFT_lod": { "ids": (1..levels.len()).collect::<Vec<_>>() } });
        extensions.push("MSFT_lod");
    }
    match format {
        Format::Glb => {
            let out = doc.finish(nodes, vec![0], &extensions, Container::Glb).map_err(bad)?;
            crate::write_atomic(path, &out.main)
        }
        _ => {
            let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
            let bin_name = format!("{stem}.bin");
            let uri = percent_encode(&bin_name);
            let out =
                doc.finish(nodes, vec![0], &extensions, Container::External { uri: &uri }).map_err(bad)?;
            crate::write_atomic(&path.with_file_name(&bin_name), out.bin.as_deref().unwrap_or_default())?;
            crate::write_atomic(path, &out.main)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::read_mesh;
    use sidm_mesh::{MaterialSource, Materials};

    fn grid(n: u32) -> Mesh {
        let mut p = Vec::new();
        let mut f = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                p.push([i as f64 / n as f64, j as f64 / n as f64, 0.0]);
            }
        }
        for j in 0..n {
            for i in 0..n {
                let a = j * (n + 1) + i;
                f.push([a, a + 1, a + n + 2]);
                f.push([a, a + n + 2, a + n + 1]);
            }
        }
        let mut m = Mesh::new(p, f);
        let face = (0..m.faces.len() as u32).map(|t| t % 2).collect();
        m.materials =
            Some(Materials { names: vec!["red".into(), "blue".into()], face, source: MaterialSource::Names });
        m
    }

    #[test]
    fn lod_chain_structure_and_level_0_read_back() {
        let levels = [grid(4), grid(2), grid(1)];
        let refs: Vec<&Mesh> = levels.iter().collect();
        let dir = tempfile::tempdir().unwrap();
        for name in ["chain.gltf", "chain.glb"] {
            let path = dir.path().join(name);
            write_gltf_lods(&path, &refs, &[0.5, 0.2, 0.01]).unwrap();
            let back = read_mesh(&path).unwrap();
            assert_eq!(triangles(&back), triangles(&levels[0]));
            let bytes = std::fs::read(&path).unwrap();
            let json: serde_json::Value = if name.ends_with(".glb") {
                let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
                serde_json::from_slice(&bytes[20..20 + len]).unwrap()
            } else {
                assert_eq!(json_uri(&bytes), "chain.bin");
                assert!(dir.path().join("chain.bin").is_file());
                serde_json::from_slice(&bytes).unwrap()
            };
            assert_eq!(json["extensionsUsed"], serde_json::json!(["MSFT_lod"]));
            assert_eq!(json["scenes"][0]["nodes"], serde_json::json!([0]));
            let nodes = json["nodes"].as_array().unwrap();
            assert_eq!(nodes.len(), 3);
            assert_eq!(nodes[0]["extensions"]["MSFT_lod"]["ids"], serde_json::json!([1, 2]));
            assert_eq!(nodes[0]["extras"]["MSFT_screencoverage"], serde_json::json!([0.5, 0.2, 0.01]));
            for (k, n) in nodes.iter().enumerate() {
                assert_eq!(n["mesh"], k);
                // two material slots per level, the levels share the two materials
                let prims = json["meshes"][k]["primitives"].as_array().unwrap();
                let mats: Vec<_> = prims.iter().map(|p| p["material"].as_u64().unwrap()).collect();
                assert_eq!(mats, vec![0, 1]);
            }
            assert_eq!(json["materials"].as_array().unwrap().len(), 2);
        }
        // no temporary files left behind
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 3);
    }

    /// The triangles as coordinates, each rotated to start at its smallest corner, sorted.
    fn triangles(m: &Mesh) -> Vec<[[u64; 3]; 3]> {
        let mut t: Vec<_> = m
            .faces
            .iter()
            .map(|f| {
                let c = f.map(|v| m.positions[v as usize].map(f64::to_bits));
                let k = (0..3).min_by_key(|&k| c[k]).unwrap();
                [c[k], c[(k + 1) % 3], c[(k + 2) % 3]]
            })
            .collect();
        t.sort();
        t
    }

    fn json_uri(bytes: &[u8]) -> String {
        let v: serde_json::Value = serde_json::from_slice(bytes).unwrap();
        v["buffers"][0]["uri"].as_str().unwrap().to_owned()
    }

    #[test]
    fn bad_arguments_are_errors() {
        let m = grid(1);
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x.glb");
        for (levels, cov) in [
            (vec![], vec![]),
            (vec![&m, &m], vec![0.5]),
            (vec![&m, &m], vec![0.5, 0.5]),
            (vec![&m], vec![f64::NAN]),
        ] {
            let e = write_gltf_lods(&p, &levels, &cov).unwrap_err();
            assert!(e.to_string().starts_with(&p.display().to_string()), "{e}");
        }
        let e = write_gltf_lods(&dir.path().join("x.obj"), &[&m], &[1.0]).unwrap_err();
        assert!(e.to_string().contains(".gltf or .glb"), "{e}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
        // a single level: no extension, but the coverage hint
        write_gltf_lods(&p, &[&m], &[1.0]).unwrap();
        assert_eq!(read_mesh(&p).unwrap().faces.len(), 2);
    }
}
