//! Issue 20: a glTF scene read and written back keeps its structure. For every glTF in
//! ../shared/assets and the fixtures of `common/scenes.rs` (skinned and animated, morph
//! targets, instanced meshes over two scenes with a matrix node, every further stream),
//! written back with every mesh rebuilt from its [`sidm_mesh::Mesh`] (`.glb` and `.gltf`):
//!
//! * nodes (names, hierarchy, local transforms, extras), scenes, cameras, materials,
//!   animation channels and skins are identical; animation and skin accessors decode to the
//!   same values;
//! * world-space triangles are the same to 1e-6;
//! * every face corner of every mesh has the same position, UV, normal and stream values.

mod common;

use common::scenes;
use serde_json::Value;
use sidm_io::{read_gltf_scene, read_mesh, write_gltf_scene, GltfScene, SceneWriteOptions};
use sidm_mesh::Mesh;
use std::path::{Path, PathBuf};

/// Keys whose content must come back identical (accessor indices aside).
const SAME: &[&str] =
    &["scene", "scenes", "nodes", "cameras", "materials", "textures", "samplers", "extensions", "asset"];

/// The structure of `a` and `b` is the same: see the module docs.
pub fn same_structure(a: &GltfScene, b: &GltfScene, what: &str) {
    let (ja, jb) = (a.json(), b.json());
    for key in SAME {
        assert_eq!(ja.get(*key), jb.get(*key), "{what}: {key}");
    }
    assert_eq!(a.nodes, b.nodes, "{what}: nodes (names, parents, meshes, world matrices)");
    let values = |s: &GltfScene, i: &Value| s.accessor_values(i.as_u64().unwrap() as usize).unwrap().unwrap();
    let skins = |j: &Value| j["skins"].as_array().cloned().unwrap_or_default();
    assert_eq!(skins(ja).len(), skins(jb).len(), "{what}: skins");
    for (sa, sb) in skins(ja).iter().zip(&skins(jb)) {
        assert_eq!(sa["joints"], sb["joints"], "{what}: skin joints");
        assert_eq!(sa["skeleton"], sb["skeleton"], "{what}: skin skeleton");
        if let (Some(x), Some(y)) = (sa.get("inverseBindMatrices"), sb.get("inverseBindMatrices")) {
            assert_eq!(values(a, x), values(b, y), "{what}: inverse bind matrices");
        }
    }
    let anims = |j: &Value| j["animations"].as_array().cloned().unwrap_or_default();
    assert_eq!(anims(ja).len(), anims(jb).len(), "{what}: animations");
    for (x, y) in anims(ja).iter().zip(&anims(jb)) {
        assert_eq!(x["channels"], y["channels"], "{what}: animation channels");
        assert_eq!(x["name"], y["name"]);
        let (sx, sy) = (x["samplers"].as_array().unwrap(), y["samplers"].as_array().unwrap());
        assert_eq!(sx.len(), sy.len());
        for (p, q) in sx.iter().zip(sy) {
            assert_eq!(p["interpolation"], q["interpolation"]);
            assert_eq!(values(a, &p["input"]), values(b, &q["input"]), "{what}: sampler input");
            assert_eq!(values(a, &p["output"]), values(b, &q["output"]), "{what}: sampler output");
        }
    }
}

/// Triangles as world-space coordinates (rotated to start at the smallest corner), sorted.
fn world_triangles(m: &Mesh) -> Vec<[[f64; 3]; 3]> {
    let mut t: Vec<[[f64; 3]; 3]> = m
        .faces
        .iter()
        .map(|f| {
            let c = f.map(|v| m.positions[v as usize]);
            let k = (0..3).min_by(|&i, &j| c[i].partial_cmp(&c[j]).unwrap()).unwrap();
            [c[k], c[(k + 1) % 3], c[(k + 2) % 3]]
        })
        .collect();
    t.sort_by(|a, b| a.partial_cmp(b).unwrap());
    t
}

pub fn same_world_triangles(a: &Path, b: &Path, tol: f64) {
    let (ta, tb) = (world_triangles(&read_mesh(a).unwrap()), world_triangles(&read_mesh(b).unwrap()));
    assert_eq!(ta.len(), tb.len(), "{}: triangle count", b.display());
    for (x, y) in ta.iter().zip(&tb) {
        for k in 0..3 {
            for c in 0..3 {
                assert!((x[k][c] - y[k][c]).abs() <= tol, "{}: {x:?} vs {y:?}", b.display());
            }
        }
    }
}

/// Every corner of every face: position, UV, normal, further streams (to f32 / the stored
/// integer precision).
fn same_corners(a: &Mesh, b: &Mesh, what: &str) {
    assert_eq!(a.faces.len(), b.faces.len(), "{what}: faces");
    let close = |x: &[f64], y: &[f64], tol: f64| {
        x.len() == y.len() && x.iter().zip(y).all(|(p, q)| (p - q).abs() <= tol)
    };
    for f in 0..a.faces.len() {
        for k in 0..3 {
            let (pa, pb) = (a.positions[a.faces[f][k] as usize], b.positions[b.faces[f][k] as usize]);
            assert!(
                close(&pa, &pb, 1e-6 * (1.0 + pa.iter().map(|x| x.abs()).fold(0.0, f64::max))),
                "{what}: position {f}.{k}"
            );
            if let (Some(x), Some(y)) = (&a.uv, &b.uv) {
                assert!(close(&x.corner(f, k), &y.corner(f, k), 1e-6), "{what}: uv {f}.{k}");
            }
            if let (Some(x), Some(y)) = (&a.normals, &b.normals) {
                // the writer stores unit normals: compare directions
                let unit = |n: [f64; 3]| {
                    let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                    n.map(|c| c / l)
                };
                assert!(close(&unit(x.corner(f, k)), &unit(y.corner(f, k)), 1e-6), "{what}: normal {f}.{k}");
            }
            for s in &a.extra {
                let t = b.attribute(&s.semantic).unwrap_or_else(|| panic!("{what}: {:?} lost", s.semantic));
                assert_eq!(s.encoding, t.encoding, "{what}: {:?} encoding", s.semantic);
                assert!(
                    close(s.corner(f, k), t.corner(f, k), 1e-6),
                    "{what}: {:?} {f}.{k}: {:?} vs {:?}",
                    s.semantic,
                    s.corner(f, k),
                    t.corner(f, k)
                );
            }
        }
    }
    assert_eq!(a.uv.is_some(), b.uv.is_some(), "{what}: uv");
    assert_eq!(a.normals.is_some(), b.normals.is_some(), "{what}: normals");
    // a normal-mapped mesh without tangents gets MikkTSpace tangents
    let generated = a.attribute(&sidm_mesh::Semantic::Tangent).is_none() as usize
        * b.attribute(&sidm_mesh::Semantic::Tangent).is_some() as usize;
    assert_eq!(a.extra.len() + generated, b.extra.len(), "{what}: streams");
}

#[test]
fn issue_20_scene_round_trip_keeps_structure_streams_and_world_positions() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let inputs = scenes::inputs(dir.path());
    assert!(inputs.len() >= 4);
    for input in &inputs {
        let scene = read_gltf_scene(input).unwrap_or_else(|e| panic!("{e}"));
        let meshes: Vec<Option<&Mesh>> =
            scene.meshes.iter().map(|m| m.keep.is_none().then_some(&m.mesh)).collect();
        assert!(meshes.iter().any(Option::is_some), "{}: something to rebuild", input.display());
        let stem = input.file_stem().unwrap().to_string_lossy();
        for ext in ["glb", "gltf"] {
            let p = out.join(format!("{stem}.{ext}"));
            write_gltf_scene(&p, &scene, &meshes, &SceneWriteOptions::default())
                .unwrap_or_else(|e| panic!("{e}"));
            let back = read_gltf_scene(&p).unwrap_or_else(|e| panic!("{e}"));
            let what = p.display().to_string();
            same_structure(&scene, &back, &what);
            same_world_triangles(input, &p, 1e-6);
            for (a, b) in scene.meshes.iter().zip(&back.meshes) {
                assert_eq!(a.name, b.name);
                same_corners(&a.mesh, &b.mesh, &format!("{what} mesh {}", a.index));
            }
        }
    }
}

#[test]
fn issue_20_quantized_and_meshopt_inputs_decode() {
    let assets = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/assets"));
    for (name, faces) in [("pirate.glb", 5010), ("BoxMeshopt.glb", 12)] {
        let p = assets.join(name);
        if !p.exists() {
            eprintln!("skipping {name}: ../shared/assets is absent");
            continue;
        }
        let s = read_gltf_scene(&p).unwrap();
        assert_eq!(s.meshes[0].mesh.faces.len(), faces, "{name}");
        assert!(s.meshes[0].mesh.normals.is_some(), "{name}: octahedral normals decoded");
        // the quantized grid is the mesh's space; the node scales it back
        let diag = s.world_diagonal();
        assert!(diag > 0.1 && diag < 10.0, "{name}: world diagonal {diag}");
        let n = s.meshes[0].mesh.normals.as_ref().unwrap();
        assert!(
            n.values.iter().all(|v| ((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt() - 1.0).abs() < 0.02),
            "{name}: unit normals"
        );
    }
}

/// `--compress` output (EXT_meshopt_compression + KHR_mesh_quantization) reads back with the
/// same structure, every stream, and world positions within the 16-bit position grid.
#[test]
fn issue_20_compressed_output_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    for input in scenes::inputs(dir.path()) {
        let scene = read_gltf_scene(&input).unwrap();
        let meshes: Vec<Option<&Mesh>> =
            scene.meshes.iter().map(|m| m.keep.is_none().then_some(&m.mesh)).collect();
        let p = dir.path().join(format!("{}-c.glb", input.file_stem().unwrap().to_string_lossy()));
        write_gltf_scene(&p, &scene, &meshes, &SceneWriteOptions { compress: true }).unwrap();
        let back = read_gltf_scene(&p).unwrap();
        let used = back.json()["extensionsRequired"].as_array().cloned().unwrap_or_default();
        assert!(used.contains(&"EXT_meshopt_compression".into()), "{}", p.display());
        same_structure(&scene, &back, &p.display().to_string());
        for (a, b) in scene.meshes.iter().zip(&back.meshes) {
            let (ma, mb) = (&a.mesh, &b.mesh);
            assert_eq!(ma.faces.len(), mb.faces.len());
            let generated = ma.attribute(&sidm_mesh::Semantic::Tangent).is_none() as usize
                * mb.attribute(&sidm_mesh::Semantic::Tangent).is_some() as usize;
            assert_eq!(ma.extra.len() + generated, mb.extra.len());
            // positions on the 16-bit grid of each axis (exponent shared per component); the
            // index codec may rotate a triangle's corners (keeping its winding)
            let extent = ma.positions.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
            let near = |p: [f64; 3], q: [f64; 3]| (0..3).all(|c| (p[c] - q[c]).abs() <= extent / 16384.0);
            for (fa, fb) in ma.faces.iter().zip(&mb.faces) {
                let (pa, pb) = (fa.map(|v| ma.positions[v as usize]), fb.map(|v| mb.positions[v as usize]));
                assert!(
                    (0..3).any(|r| (0..3).all(|k| near(pa[k], pb[(k + r) % 3]))),
                    "{}: {pa:?} vs {pb:?}",
                    b.name
                );
            }
        }
    }
}
