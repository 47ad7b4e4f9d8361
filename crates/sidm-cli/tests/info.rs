//! `sidm info` on the shared meshes (counts from ../shared/meshes/SOURCES.md), on copies
//! written by our own writers, and on bad input.

mod common;
use common::*;
use std::path::Path;

fn info(path: &Path) -> serde_json::Value {
    json(&sidm(&["info", path.to_str().unwrap(), "--json"]))
}

fn u(v: &serde_json::Value, k: &str) -> u64 {
    v[k].as_u64().unwrap_or_else(|| panic!("key {k} missing in {v}"))
}

#[test]
fn issue_2_bunny_counts() {
    let Some(p) = shared_mesh("bunny.obj") else { return };
    let v = info(&p);
    assert_eq!(u(&v, "vertices"), 35947);
    assert_eq!(u(&v, "faces"), 69451);
    assert_eq!(u(&v, "unreferenced_vertices"), 1113);
    assert_eq!(u(&v, "boundary_edges"), 223);
    assert_eq!(u(&v, "boundary_loops"), 5);
    assert_eq!(u(&v, "components"), 1);
    assert_eq!(u(&v, "non_manifold_edges"), 0);
    assert_eq!(u(&v, "non_manifold_vertices"), 0);
    assert_eq!(v["has_uv"], false);
}

#[test]
fn issue_2_dragon_counts() {
    let Some(p) = shared_mesh("dragon.obj") else { return };
    let v = info(&p);
    assert_eq!(u(&v, "vertices"), 437645);
    assert_eq!(u(&v, "faces"), 871414);
    assert_eq!(u(&v, "degenerate_faces"), 108);
    assert_eq!(u(&v, "boundary_edges"), 4270);
    assert_eq!(u(&v, "boundary_loops"), 407);
    assert_eq!(u(&v, "components"), 151);
    assert_eq!(u(&v, "non_manifold_edges"), 0);
}

/// One row of ../shared/meshes/SOURCES.md: name, V, F, boundary edges, loops, components,
/// vt present, vn present.
type SourcesRow = (&'static str, u64, u64, u64, u64, u64, bool, bool);

#[test]
fn issue_2_all_shared_meshes_match_sources_md() {
    let table: [SourcesRow; 9] = [
        ("spot.obj", 2930, 5856, 0, 0, 1, true, false),
        ("fandisk.obj", 6475, 12946, 0, 0, 1, false, false),
        ("human_neutral.obj", 10475, 20908, 32, 1, 3, true, true),
        ("mountain.obj", 25600, 50562, 636, 1, 1, false, false),
        ("bunny.obj", 35947, 69451, 223, 5, 1, false, false),
        ("nefertiti.obj", 49971, 99938, 0, 0, 1, false, false),
        ("sheen_cloth.obj", 58081, 115200, 960, 1, 1, true, true),
        ("igea.obj", 134345, 268686, 0, 0, 1, false, false),
        ("dragon.obj", 437645, 871414, 4270, 407, 151, false, false),
    ];
    for (name, nv, nf, be, bl, cc, uv, vn) in table {
        let Some(p) = shared_mesh(name) else { return };
        let v = info(&p);
        assert_eq!(
            (
                u(&v, "vertices"),
                u(&v, "faces"),
                u(&v, "boundary_edges"),
                u(&v, "boundary_loops"),
                u(&v, "components")
            ),
            (nv, nf, be, bl, cc),
            "{name}"
        );
        assert_eq!((v["has_uv"].as_bool(), v["has_normals"].as_bool()), (Some(uv), Some(vn)), "{name}");
        assert_eq!((u(&v, "non_manifold_edges"), u(&v, "non_manifold_vertices")), (0, 0), "{name}");
        assert_eq!(u(&v, "dropped_faces"), 0, "{name}: SOURCES.md says no repeated or duplicate faces");
    }
}

const TOPOLOGY_KEYS: [&str; 7] = [
    "faces",
    "degenerate_faces",
    "boundary_edges",
    "boundary_loops",
    "non_manifold_edges",
    "components",
    "edges",
];

/// Binary PLY and GLB copies written by our own writers give the same counts.
#[test]
fn issue_2_same_counts_from_ply_and_glb_copies() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["bunny.obj", "fandisk.obj", "human_neutral.obj"] {
        let Some(src) = shared_mesh(name) else { return };
        let (mesh, _) = sidm_io::load_mesh(&src).unwrap();
        let a = info(&src);
        for ext in ["ply", "glb"] {
            let copy = dir.path().join(format!("{name}.{ext}"));
            sidm_io::write_mesh(&copy, &mesh).unwrap();
            let b = info(&copy);
            for k in TOPOLOGY_KEYS {
                assert_eq!(a[k], b[k], "{name} as {ext}: {k}");
            }
            let (da, db) = (a["diagonal"].as_f64().unwrap(), b["diagonal"].as_f64().unwrap());
            if ext == "ply" {
                // Binary PLY is written in double precision: lossless.
                assert_eq!(da, db, "{name} as ply: diagonal");
                // PLY keeps every vertex record, used or not.
                assert_eq!(a["vertices"], b["vertices"], "{name} as ply");
                assert_eq!(a["unreferenced_vertices"], b["unreferenced_vertices"]);
            } else {
                // glTF stores f32 positions ...
                assert!((da - db).abs() <= 1e-6 * da, "{name} as glb: diagonal {da} vs {db}");
                // ... and has no unreferenced vertices: only the used ones survive.
                assert_eq!(a["used_vertices"], b["vertices"], "{name} as glb");
                assert_eq!(a["has_uv"], b["has_uv"], "{name} as glb: uv");
                assert_eq!(a["has_normals"], b["has_normals"], "{name} as glb: normals");
            }
        }
    }
}

#[test]
fn info_text_and_demo_mesh() {
    let o = sidm(&["info", "demo:"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("boundary              0 edges in 0 loops"), "{text}");
    let v = json(&sidm(&["info", "demo:", "--json"]));
    assert!(u(&v, "faces") >= 50_000);
    assert_eq!(u(&v, "components"), 1);
}
