//! Material slots through OBJ (`usemtl`/`mtllib`) and glTF (primitives + material objects,
//! textures, images, samplers): slots and per-face assignment survive a write and a read,
//! the faces of each slot are preserved, image URIs resolve from the output folder.

mod common;

use common::{textured, two_material};
use sidm_io::{read_mesh, write_gltf_lods, write_mesh};
use sidm_mesh::{MaterialSource, Mesh};
use std::path::Path;

/// Per slot name: the triangles as coordinates (rotated to start at the smallest corner,
/// winding kept), sorted.
fn per_slot(m: &Mesh) -> Vec<(String, Vec<[[u64; 3]; 3]>)> {
    let mats = m.materials.as_ref().expect("materials");
    let mut out: Vec<(String, Vec<[[u64; 3]; 3]>)> =
        mats.names.iter().map(|n| (n.clone(), Vec::new())).collect();
    for (f, face) in m.faces.iter().enumerate() {
        let c = face.map(|v| m.positions[v as usize].map(|x| (x as f32 as f64).to_bits()));
        let k = (0..3).min_by_key(|&k| c[k]).unwrap();
        out[mats.face[f] as usize].1.push([c[k], c[(k + 1) % 3], c[(k + 2) % 3]]);
    }
    out.iter_mut().for_each(|(_, t)| t.sort());
    out.retain(|(_, t)| !t.is_empty());
    out
}

#[test]
fn obj_usemtl_and_mtllib_round_trip() {
    let text = "mtllib shared.mtl other.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\n\
                f 1 2 3\nusemtl red\nf 1 3 4\nusemtl blue\nf 2 5 3 4\nusemtl red\nf 4 1 5\n";
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("src.obj");
    std::fs::write(&src, text).unwrap();
    let m = read_mesh(&src).unwrap();
    let mats = m.materials.as_ref().unwrap();
    // faces before the first usemtl: slot `default`; the quad is two triangles of `blue`
    assert_eq!(mats.names, vec!["default", "red", "blue"]);
    assert_eq!(mats.face, vec![0, 1, 2, 2, 1]);
    assert_eq!(mats.source, MaterialSource::Obj { libraries: vec!["shared.mtl".into(), "other.mtl".into()] });
    let out = dir.path().join("out.obj");
    write_mesh(&out, &m).unwrap();
    let written = std::fs::read_to_string(&out).unwrap();
    assert!(written.contains("mtllib shared.mtl other.mtl\n"), "{written}");
    assert_eq!(read_mesh(&out).unwrap(), m);

    // no usemtl: no materials, even with an mtllib
    std::fs::write(&src, "mtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    assert!(read_mesh(&src).unwrap().materials.is_none());
}

#[test]
fn obj_round_trip_of_a_procedural_two_material_mesh() {
    let m = two_material(["a", "b"], MaterialSource::Obj { libraries: vec!["m.mtl".into()] });
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("two.obj");
    write_mesh(&out, &m).unwrap();
    // slots are first used in order: the face order is kept, the mesh comes back as it was
    assert_eq!(read_mesh(&out).unwrap(), m);
}

#[test]
fn gltf_slots_and_faces_round_trip() {
    let m = two_material(["red", "blue"], MaterialSource::Names);
    let dir = tempfile::tempdir().unwrap();
    for name in ["two.gltf", "two.glb"] {
        let p = dir.path().join(name);
        write_mesh(&p, &m).unwrap();
        let back = read_mesh(&p).unwrap();
        let mats = back.materials.as_ref().unwrap();
        assert_eq!(mats.names, vec!["red", "blue"]);
        assert_eq!(per_slot(&back), per_slot(&m));
        let MaterialSource::Gltf { materials, .. } = &mats.source else { panic!("{:?}", mats.source) };
        assert_eq!(materials, &[r#"{"name":"red"}"#, r#"{"name":"blue"}"#]);
        // written again from the glTF source: the same material objects
        let again = dir.path().join(format!("again-{name}"));
        write_mesh(&again, &back).unwrap();
        let back2 = read_mesh(&again).unwrap();
        assert_eq!(back2.materials, back.materials);
        assert_eq!(back2.faces.len(), m.faces.len());
    }
}

fn json_of(path: &Path) -> serde_json::Value {
    let bytes = std::fs::read(path).unwrap();
    if bytes.starts_with(b"glTF") {
        let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
        serde_json::from_slice(&bytes[20..20 + len]).unwrap()
    } else {
        serde_json::from_slice(&bytes).unwrap()
    }
}

#[test]
fn gltf_textures_images_samplers_are_re_emitted_and_resolve() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("src");
    let out = dir.path().join("out/deeper");
    std::fs::create_dir_all(&src).unwrap();
    std::fs::create_dir_all(&out).unwrap();
    let m = textured(&src);
    for name in ["t.gltf", "t.glb"] {
        let p = out.join(name);
        write_mesh(&p, &m).unwrap();
        let json = json_of(&p);
        assert_eq!(json["images"][0]["uri"], "../../src/tex%20file.png");
        assert!(json["images"][1].get("uri").is_none());
        assert_eq!(json["images"][1]["mimeType"], "image/png");
        assert_eq!(json["images"][1]["name"], "embedded");
        assert_eq!(json["extensionsUsed"], serde_json::json!(["KHR_texture_transform"]));
        assert_eq!(json["samplers"], serde_json::json!([{ "magFilter": 9729, "wrapS": 33071 }]));
        // read back: the same material objects and tables; the file image resolved to the
        // same absolute path, the embedded one back to the same bytes
        let back = read_mesh(&p).unwrap();
        assert_eq!(per_slot(&back), per_slot(&m));
        let (
            MaterialSource::Gltf { materials: ma, textures: ta, images: ia, samplers: sa },
            MaterialSource::Gltf { materials: mb, textures: tb, images: ib, samplers: sb },
        ) = (&m.materials.as_ref().unwrap().source, &back.materials.as_ref().unwrap().source)
        else {
            panic!("not glTF sources")
        };
        let parse = |s: &str| serde_json::from_str::<serde_json::Value>(s).unwrap();
        assert_eq!(
            ma.iter().map(|s| parse(s)).collect::<Vec<_>>(),
            mb.iter().map(|s| parse(s)).collect::<Vec<_>>()
        );
        assert_eq!(parse(ta), parse(tb));
        assert_eq!(parse(sa), parse(sb));
        let (ia, ib) = (parse(ia), parse(ib));
        assert_eq!(ia[0]["uri"], ib[0]["uri"]);
        assert_eq!(ia[1]["uri"], ib[1]["uri"]);
    }
    // an LOD chain of the textured mesh carries the tables once, shared by the levels
    let lod = out.join("lod.gltf");
    write_gltf_lods(&lod, &[&m, &m], &[0.5, 0.1]).unwrap();
    let json = json_of(&lod);
    assert_eq!(json["materials"].as_array().unwrap().len(), 2);
    assert_eq!(json["images"].as_array().unwrap().len(), 2);
    assert_eq!(json["extensionsUsed"], serde_json::json!(["KHR_texture_transform", "MSFT_lod"]));
}

#[test]
fn gltf_primitives_of_several_meshes_merge_into_one_mesh_with_slots() {
    // three primitives in two meshes on two nodes: material 1, no material, material 0
    let m = two_material(["a", "b"], MaterialSource::Names);
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("src.gltf");
    write_mesh(&p, &m).unwrap();
    let mut json = json_of(&p);
    let prims = json["meshes"][0]["primitives"].clone();
    let mut plain = prims[0].clone();
    plain.as_object_mut().unwrap().remove("material");
    json["meshes"] = serde_json::json!([{ "primitives": [prims[1], plain] }, { "primitives": [prims[0]] }]);
    json["nodes"] = serde_json::json!([{ "mesh": 0 }, { "mesh": 1 }]);
    json["scenes"] = serde_json::json!([{ "nodes": [0, 1] }]);
    std::fs::write(&p, serde_json::to_vec(&json).unwrap()).unwrap();
    let back = read_mesh(&p).unwrap();
    let mats = back.materials.as_ref().unwrap();
    assert_eq!(mats.names, vec!["b", "default", "a"]);
    let n0 = m.materials.as_ref().unwrap().face.iter().filter(|&&s| s == 0).count();
    let n1 = m.faces.len() - n0;
    let counts: Vec<usize> = (0..3).map(|s| mats.face.iter().filter(|&&x| x == s).count()).collect();
    assert_eq!(counts, vec![n1, n0, n0]);
    // one welded mesh: the positions of the shared accessor are read once
    assert_eq!(back.positions.len(), m.positions.len());
}
