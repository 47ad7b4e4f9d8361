//! Round trips through every writer and reader on procedural meshes: exact where the format
//! is lossless (OBJ, PLY double), exact after rounding to f32 where it stores f32 (glTF,
//! STL), with the wedge (seam) structure preserved.

use sidm_io::{read_mesh, write_mesh, write_mesh_with, PlyFormat, PlyOptions, PlyPrecision, WriteOptions};
use sidm_mesh::{shapes, Mesh};
use std::path::Path;

fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

fn to_f32(mut m: Mesh) -> Mesh {
    let r = |x: f64| x as f32 as f64;
    for p in &mut m.positions {
        *p = p.map(r);
    }
    if let Some(w) = m.uv.as_mut() {
        for v in &mut w.values {
            *v = v.map(r);
        }
    }
    if let Some(w) = m.normals.as_mut() {
        for v in &mut w.values {
            *v = v.map(r);
        }
    }
    m
}

/// Same triangles corner by corner (positions, UVs, normals by value), same number of used
/// positions and of distinct attribute values: equality up to renumbering.
fn assert_same_geometry(a: &Mesh, b: &Mesh) {
    assert_eq!(a.faces.len(), b.faces.len());
    for (t, (fa, fb)) in a.faces.iter().zip(&b.faces).enumerate() {
        for k in 0..3 {
            assert_eq!(a.positions[fa[k] as usize], b.positions[fb[k] as usize], "face {t} corner {k}");
            if let (Some(ua), Some(ub)) = (&a.uv, &b.uv) {
                assert_eq!(ua.corner(t, k), ub.corner(t, k));
            }
            if let (Some(na), Some(nb)) = (&a.normals, &b.normals) {
                assert_eq!(na.corner(t, k), nb.corner(t, k));
            }
        }
    }
    assert_eq!(a.uv.is_some(), b.uv.is_some());
    assert_eq!(a.normals.is_some(), b.normals.is_some());
    let used = |m: &Mesh| m.used_vertices().iter().filter(|&&u| u).count();
    assert_eq!(used(a), used(b));
    // seams survive: as many distinct corner attribute values on each side
    let distinct = |m: &Mesh| {
        let mut s = std::collections::HashSet::new();
        for (t, f) in m.faces.iter().enumerate() {
            for (k, &v) in f.iter().enumerate() {
                s.insert((
                    v,
                    m.uv.as_ref().map(|w| w.corners[t][k]),
                    m.normals.as_ref().map(|w| w.corners[t][k]),
                ));
            }
        }
        s.len()
    };
    assert_eq!(distinct(a), distinct(b));
}

fn meshes() -> Vec<(&'static str, Mesh)> {
    let mut with_stray = shapes::icosphere(2, 1.5);
    with_stray.positions.push([7.0, 8.0, 9.0]); // an unreferenced vertex must survive OBJ/PLY
    vec![
        ("icosphere", with_stray),
        ("uv_cube", shapes::uv_cube()),
        ("torus", shapes::torus(1.0, 0.3, 24, 12)),
    ]
}

#[test]
fn obj_is_lossless() {
    let dir = tmp();
    for (name, m) in meshes() {
        let p = dir.path().join(format!("{name}.obj"));
        write_mesh(&p, &m).unwrap();
        assert_eq!(read_mesh(&p).unwrap(), m, "{name}");
    }
}

#[test]
fn obj_written_by_us_reads_the_same_through_tobj() {
    let dir = tmp();
    let m = shapes::uv_cube();
    let p = dir.path().join("cube.obj");
    write_mesh(&p, &m).unwrap();
    let opt =
        tobj::LoadOptions { triangulate: true, single_index: false, ignore_points: true, ignore_lines: true };
    let (models, _) = tobj::load_obj(&p, &opt).unwrap();
    let t = &models[0].mesh;
    assert_eq!(t.indices.len(), 3 * m.faces.len());
    for (c, &i) in t.indices.iter().enumerate() {
        let (f, k) = (c / 3, c % 3);
        let tp =
            [t.positions[3 * i as usize], t.positions[3 * i as usize + 1], t.positions[3 * i as usize + 2]];
        assert_eq!(tp, m.positions[m.faces[f][k] as usize]);
        let ti = t.texcoord_indices[c] as usize;
        assert_eq!([t.texcoords[2 * ti], t.texcoords[2 * ti + 1]], m.uv.as_ref().unwrap().corner(f, k));
        let ni = t.normal_indices[c] as usize;
        let tn = [t.normals[3 * ni], t.normals[3 * ni + 1], t.normals[3 * ni + 2]];
        assert_eq!(tn, m.normals.as_ref().unwrap().corner(f, k));
    }
}

#[test]
fn ply_double_is_lossless_in_all_three_encodings() {
    let dir = tmp();
    for (name, m) in meshes() {
        for format in [PlyFormat::Ascii, PlyFormat::BinaryLittleEndian, PlyFormat::BinaryBigEndian] {
            let p = dir.path().join(format!("{name}.PLY"));
            let opt = WriteOptions { ply: PlyOptions { format, precision: PlyPrecision::Double } };
            write_mesh_with(&p, &m, &opt).unwrap();
            let back = read_mesh(&p).unwrap();
            assert_eq!(back.positions, m.positions, "{name} {format:?}");
            assert_eq!(back.faces, m.faces, "{name} {format:?}");
            assert!(back.uv.is_none() && back.normals.is_none());
        }
    }
}

#[test]
fn ply_float_rounds_to_f32() {
    let dir = tmp();
    let m = shapes::icosphere(1, 1.0);
    let p = dir.path().join("f.ply");
    let opt = WriteOptions {
        ply: PlyOptions { format: PlyFormat::BinaryBigEndian, precision: PlyPrecision::Float },
    };
    write_mesh_with(&p, &m, &opt).unwrap();
    assert_eq!(read_mesh(&p).unwrap().positions, to_f32(m).positions);
}

#[test]
fn ply_colored_reads_back_positions_and_colours() {
    let dir = tmp();
    let m = shapes::icosphere(1, 1.0);
    let colors: Vec<[u8; 3]> = (0..m.positions.len()).map(|i| [i as u8, 255 - i as u8, 7]).collect();
    let p = dir.path().join("heat.ply");
    sidm_io::write_ply_colored(&p, &m, &colors, &PlyOptions::default()).unwrap();
    let mut back = read_mesh(&p).unwrap();
    let c = back.extra.pop().expect("the heat-map colours come back as a colour stream");
    assert_eq!(c.semantic, sidm_mesh::Semantic::Color(0));
    assert_eq!(c.value(3), &[3.0 / 255.0, 252.0 / 255.0, 7.0 / 255.0]);
    assert_eq!(back, m);
    let e = sidm_io::write_ply_colored(&p, &m, &colors[1..], &PlyOptions::default()).unwrap_err();
    assert!(e.to_string().contains("colours given for"), "{e}");
}

#[test]
fn gltf_and_glb_keep_seams_as_wedges() {
    let dir = tmp();
    for (name, m) in meshes() {
        let m32 = to_f32(m);
        for ext in ["glb", "gltf"] {
            let p = dir.path().join(format!("{name}.{ext}"));
            write_mesh(&p, &m32).unwrap();
            let back = read_mesh(&p).unwrap();
            assert_same_geometry(&m32, &back);
        }
    }
    // the cube: 8 welded positions (no open border), UV seams kept as 24 distinct UVs
    let back = {
        let p = dir.path().join("c.glb");
        write_mesh(&p, &shapes::uv_cube()).unwrap();
        read_mesh(&p).unwrap()
    };
    assert_eq!(back.positions.len(), 8);
    assert_eq!(back.uv.as_ref().unwrap().values.len(), 24);
    assert_eq!(back.normals.as_ref().unwrap().values.len(), 6);
}

#[test]
fn stl_round_trip_welds_positions() {
    let dir = tmp();
    let m = to_f32(shapes::torus(1.0, 0.3, 16, 8));
    let p = dir.path().join("t.stl");
    write_mesh(&p, &m).unwrap();
    let back = read_mesh(&p).unwrap();
    assert_same_geometry(&Mesh::new(m.positions.clone(), m.faces.clone()), &back);
}

#[test]
fn write_is_atomic_and_refuses_bad_meshes() {
    let dir = tmp();
    let p = dir.path().join("keep.obj");
    std::fs::write(&p, "old").unwrap();
    let mut bad = shapes::icosphere(0, 1.0);
    bad.faces.push([0, 1, 99]);
    let e = write_mesh(&p, &bad).unwrap_err();
    assert_eq!(e.path(), p.as_path());
    assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
    let e = write_mesh(Path::new("x.off"), &bad).unwrap_err();
    assert!(e.to_string().starts_with("x.off: unknown mesh format"));
    // an empty mesh cannot be a glTF, and the failure leaves nothing behind
    let g = dir.path().join("e.glb");
    assert!(write_mesh(&g, &Mesh::default()).is_err());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}
