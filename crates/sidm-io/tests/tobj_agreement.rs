//! Our OBJ reader against tobj 4 (the anchor): every triangle corner has the same position,
//! UV and normal values, with tobj's models merged in file order. tobj renumbers positions
//! per model in first-use order, so values are compared, not indices.

use sidm_io::read_mesh;
use std::path::{Path, PathBuf};

/// Asserts agreement; returns (our vertex count, tobj's summed per-model vertex count).
fn assert_agrees(p: &Path) -> (usize, usize) {
    let ours = read_mesh(p).unwrap();
    let opt =
        tobj::LoadOptions { triangulate: true, single_index: false, ignore_points: true, ignore_lines: true };
    let (models, _) = tobj::load_obj(p, &opt).unwrap();
    let name = p.display();
    let (mut t, mut tobj_positions) = (0, 0);
    for model in &models {
        let tm = &model.mesh;
        tobj_positions += tm.positions.len() / 3;
        for (c, &i) in tm.indices.iter().enumerate() {
            let (f, k) = (t + c / 3, c % 3);
            let i = i as usize;
            assert_eq!(
                [tm.positions[3 * i], tm.positions[3 * i + 1], tm.positions[3 * i + 2]],
                ours.positions[ours.faces[f][k] as usize],
                "{name} face {f}"
            );
            if let Some(uv) = &ours.uv {
                let j = tm.texcoord_indices[c] as usize;
                assert_eq!([tm.texcoords[2 * j], tm.texcoords[2 * j + 1]], uv.corner(f, k), "{name} uv");
            }
            if let Some(n) = &ours.normals {
                let j = tm.normal_indices[c] as usize;
                assert_eq!([tm.normals[3 * j], tm.normals[3 * j + 1], tm.normals[3 * j + 2]], n.corner(f, k));
            }
        }
        t += tm.indices.len() / 3;
    }
    assert_eq!(t, ours.faces.len(), "{name}");
    (ours.positions.len(), tobj_positions)
}

/// Groups and objects interleaved with `v` records, negative indices, quads, a pentagon,
/// v/vt/vn, a point and a line record (ignored by both).
#[test]
fn multi_group_file_agrees_and_keeps_file_order() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("groups.obj");
    std::fs::write(
        &p,
        "o first\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 9 9 9\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n\
         f 1/1/1 2/2/1 3/3/1 4/4/1\n\
         g second\nv 2 0 0\nv 2 1 0\nv 3 0.5 0\nf -6/-3/-1 -3/-2/-1 -1/-1/-1 -2/-4/-1 -5/-3/-1\n\
         p 1\nl 1 2\n\
         o third\nv 0 0 1\nf 9/1/1 1/2/1 2/3/1\nf 1/1/1 4/2/1 3/3/1\n",
    )
    .unwrap();
    let (ours, tobj_count) = assert_agrees(&p);
    // 9 v records in file order (v 5 is unreferenced); tobj's three models hold 4 + 5 + 5
    assert_eq!(ours, 9);
    assert_eq!(tobj_count, 14);
    let m = read_mesh(&p).unwrap();
    assert_eq!(m.positions[4], [9.0, 9.0, 9.0]);
    assert_eq!(m.positions[8], [0.0, 0.0, 1.0]);
    // fan (v0, vk, vk+1) of the quad and the pentagon, exactly as tobj does it
    assert_eq!(&m.faces[..5], &[[0, 1, 2], [0, 2, 3], [2, 5, 7], [2, 7, 6], [2, 6, 3]]);
}

#[test]
fn shared_meshes_agree() {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/meshes"));
    if !dir.exists() {
        eprintln!("skipping: {} not found", dir.display());
        return;
    }
    for name in ["spot.obj", "human_neutral.obj", "bunny.obj", "sheen_cloth.obj"] {
        let (ours, tobj_count) = assert_agrees(&dir.join(name));
        if name == "bunny.obj" {
            // what tobj cannot give: the 1113 unreferenced v records (and file order)
            assert_eq!((ours, tobj_count), (35947, 34834));
        }
    }
}
