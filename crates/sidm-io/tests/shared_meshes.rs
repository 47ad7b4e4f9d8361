//! The real meshes of ../shared/meshes (skipped with a message when absent): counts as in
//! SOURCES.md and the same topology from a binary PLY and a GLB copy written by our own
//! writers (agreement with tobj is in tobj_agreement.rs).

use sidm_io::{load_mesh, read_mesh, write_mesh};
use sidm_mesh::{Mesh, MeshInfo};
use std::path::PathBuf;

fn shared(name: &str) -> Option<PathBuf> {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/meshes")).join(name);
    if p.exists() {
        Some(p)
    } else {
        eprintln!("skipping: {} not found (../shared/meshes is absent)", p.display());
        None
    }
}

/// name, v records, triangles, vt records, vn records (SOURCES.md).
const TABLE: &[(&str, usize, usize, usize, usize)] = &[
    ("spot.obj", 2930, 5856, 3225, 0),
    ("fandisk.obj", 6475, 12946, 0, 0),
    ("human_neutral.obj", 10475, 20908, 11437, 10475),
    ("mountain.obj", 25600, 50562, 0, 0),
    ("bunny.obj", 35947, 69451, 0, 0),
    ("nefertiti.obj", 49971, 99938, 0, 0),
    ("sheen_cloth.obj", 58081, 115200, 58081, 58081),
];

#[test]
fn counts_match_sources_md() {
    for &(name, v, f, vt, vn) in TABLE {
        let Some(p) = shared(name) else { return };
        let m = read_mesh(&p).unwrap();
        assert_eq!((m.positions.len(), m.faces.len()), (v, f), "{name}");
        assert_eq!(m.uv.as_ref().map_or(0, |w| w.values.len()), vt, "{name} vt");
        assert_eq!(m.normals.as_ref().map_or(0, |w| w.values.len()), vn, "{name} vn");
    }
}

#[test]
fn bunny_and_dragon_topology() {
    let Some(p) = shared("bunny.obj") else { return };
    let (m, clean) = load_mesh(&p).unwrap();
    let info = MeshInfo::new(&m, &clean);
    assert_eq!((info.vertices, info.faces, info.unreferenced_vertices), (35947, 69451, 1113));
    assert_eq!((info.boundary_edges, info.boundary_loops, info.components), (223, 5, 1));
    assert_eq!(info.non_manifold_edges, 0);
    let Some(p) = shared("dragon.obj") else { return };
    let (m, clean) = load_mesh(&p).unwrap();
    assert_eq!((m.positions.len(), m.faces.len(), clean.degenerate_faces), (437645, 871414, 108));
}

fn info(m: Mesh) -> MeshInfo {
    let (m, clean) = sidm_mesh::clean(m).unwrap();
    MeshInfo::new(&m, &clean)
}

#[test]
fn binary_ply_and_glb_copies_have_the_same_topology() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["bunny.obj", "human_neutral.obj", "spot.obj"] {
        let Some(p) = shared(name) else { return };
        let src = read_mesh(&p).unwrap();
        let a = info(src.clone());
        // binary PLY (double): lossless, everything equal, attributes aside
        let ply = dir.path().join("copy.ply");
        write_mesh(&ply, &src).unwrap();
        let b = info(read_mesh(&ply).unwrap());
        assert_eq!(
            MeshInfo { has_uv: a.has_uv, has_normals: a.has_normals, ..b.clone() },
            a,
            "{name} via PLY"
        );
        // GLB: f32 positions, unreferenced vertices not written; the topology must match
        let glb = dir.path().join("copy.glb");
        write_mesh(&glb, &src).unwrap();
        let g = info(read_mesh(&glb).unwrap());
        assert_eq!(g.vertices, a.used_vertices, "{name}: GLB keeps the used vertices only");
        assert_eq!(g.unreferenced_vertices, 0);
        let topo = |i: &MeshInfo| {
            (
                i.faces,
                i.used_vertices,
                i.edges,
                i.boundary_edges,
                i.boundary_loops,
                i.non_manifold_edges,
                i.non_manifold_vertices,
                i.components,
                i.degenerate_faces,
                i.has_uv,
                i.has_normals,
            )
        };
        assert_eq!(topo(&g), topo(&a), "{name} via GLB");
    }
}
