//! Bad input (SPEC §1, issue 2): every case is an `Err` whose one-line message names the
//! file (and the line, for text formats), never a panic.

use sidm_io::{load_mesh, read_mesh, IoError};
use std::path::{Path, PathBuf};

struct Case {
    dir: tempfile::TempDir,
}

impl Case {
    fn new() -> Self {
        Case { dir: tempfile::tempdir().unwrap() }
    }
    fn file(&self, name: &str, bytes: &[u8]) -> PathBuf {
        let p = self.dir.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    }
}

/// Both entry points fail; the message is one line that starts with the path (and `:line`).
fn fails(path: &Path, line: Option<usize>, needle: &str) -> IoError {
    let e = load_mesh(path).unwrap_err();
    let r = read_mesh(path).unwrap_err();
    let msg = e.to_string();
    assert_eq!(msg, r.to_string());
    assert!(!msg.contains('\n'), "{msg}");
    assert_eq!(e.path(), path);
    let prefix = match line {
        Some(l) => format!("{}:{l}: ", path.display()),
        None => format!("{}: ", path.display()),
    };
    assert!(msg.starts_with(&prefix), "{msg:?} should start with {prefix:?}");
    assert!(msg.contains(needle), "{msg:?} should contain {needle:?}");
    assert_eq!(e.line(), line);
    e
}

const TRI: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

#[test]
fn obj_nan_coordinate() {
    let c = Case::new();
    let p = c.file("nan.obj", format!("{TRI}v 1 NaN 2\nf 1 2 3\n").as_bytes());
    fails(&p, Some(4), "vertex has a non-finite coordinate (NaN)");
    let p = c.file("inf.obj", format!("# x\n{TRI}v 1 1 -inf\nf 1 2 3\n").as_bytes());
    fails(&p, Some(5), "non-finite coordinate (inf)");
}

#[test]
fn obj_index_out_of_range() {
    let c = Case::new();
    let p = c.file("oor.obj", format!("{TRI}f 1 2 3\nf 1 2 4\n").as_bytes());
    fails(&p, Some(5), "face refers to v 4 but the file has only 3 v records");
    let p = c.file("rel.obj", format!("{TRI}f 1 2 -4\n").as_bytes());
    fails(&p, Some(4), "points before the first v record");
    let p = c.file("vt.obj", format!("{TRI}vt 0 0\nf 1/1 2/1 3/2\n").as_bytes());
    fails(&p, Some(5), "vt 2");
}

#[test]
fn obj_index_zero() {
    let c = Case::new();
    let p = c.file("zero.obj", format!("{TRI}f 0 1 2\n").as_bytes());
    fails(&p, Some(4), "v index 0 is invalid (OBJ indices start at 1)");
    let p = c.file("zero_vt.obj", format!("{TRI}vt 0 0\nf 1/1 2/0 3/1\n").as_bytes());
    fails(&p, Some(5), "vt index 0 is invalid");
}

#[test]
fn obj_non_utf8_and_garbage() {
    let c = Case::new();
    let mut b = TRI.as_bytes().to_vec();
    b.extend_from_slice(b"# \xff\xfe\nf 1 2 3\n");
    let p = c.file("latin1.obj", &b);
    fails(&p, Some(4), "invalid UTF-8");
    let p = c.file("binary.obj", &[0u8, 159, 146, 150, 1, 2, 3]);
    fails(&p, Some(1), "invalid UTF-8");
    let p = c.file("word.obj", format!("{TRI}f 1 2 three\n").as_bytes());
    fails(&p, Some(4), "'three' is not an index");
}

#[test]
fn empty_files() {
    let c = Case::new();
    for name in ["e.obj", "e.ply", "e.glb", "e.gltf", "e.stl"] {
        fails(&c.file(name, b""), None, "file is empty");
    }
    // comments only: no triangles
    let p = c.file("c.obj", b"# nothing\n\n");
    fails(&p, None, "no v records");
    // vertices but no faces: read_mesh is fine, load_mesh says there are no triangles
    let p = c.file("nofaces.obj", TRI.as_bytes());
    assert_eq!(read_mesh(&p).unwrap().positions.len(), 3);
    let e = load_mesh(&p).unwrap_err();
    assert_eq!(e.to_string(), format!("{}: the mesh has no triangles", p.display()));
}

#[test]
fn missing_file_and_directory() {
    let c = Case::new();
    let p = c.dir.path().join("missing.obj");
    let e = load_mesh(&p).unwrap_err();
    assert!(matches!(e, IoError::Read { .. }));
    assert!(e.to_string().starts_with(&format!("{}: cannot read: ", p.display())), "{e}");
    let d = c.dir.path().join("adir.obj");
    std::fs::create_dir(&d).unwrap();
    let e = load_mesh(&d).unwrap_err();
    assert_eq!(e.to_string(), format!("{}: is a directory, not a mesh file", d.display()));
    let e = load_mesh(Path::new("mesh.xyz")).unwrap_err();
    assert!(e.to_string().starts_with("mesh.xyz: unknown mesh format"), "{e}");
}

fn ply_bin(vertices_declared: &str, faces_declared: &str, vertices: usize) -> Vec<u8> {
    let mut b = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {vertices_declared}\nproperty float x\n\
         property float y\nproperty float z\nelement face {faces_declared}\n\
         property list uchar int vertex_indices\nend_header\n"
    )
    .into_bytes();
    for i in 0..vertices {
        for x in [i as f32, 1.0, 2.0] {
            b.extend_from_slice(&x.to_le_bytes());
        }
    }
    b.push(3);
    for i in [0i32, 1, 2] {
        b.extend_from_slice(&i.to_le_bytes());
    }
    b
}

#[test]
fn ply_truncated_binary_and_lying_header() {
    let c = Case::new();
    assert_eq!(read_mesh(&c.file("ok.ply", &ply_bin("3", "1", 3))).unwrap().faces.len(), 1);
    let b = ply_bin("1200", "1", 17);
    let p = c.file("trunc.ply", &b[..b.len() - 13]); // the body ends after the 17th vertex
    let e = fails(&p, None, "truncated binary payload: expected 1200 vertices, file ends after 17");
    assert_eq!(
        e.to_string(),
        format!("{}: truncated binary payload: expected 1200 vertices, file ends after 17", p.display())
    );
    // a lying face count
    let p = c.file("lie.ply", &ply_bin("3", "5", 3));
    fails(&p, None, "expected 5 faces, file ends after 1");
    // an index past the end
    let mut b = ply_bin("3", "1", 3);
    let n = b.len();
    b[n - 4..].copy_from_slice(&3i32.to_le_bytes());
    fails(&c.file("oor.ply", &b), None, "refers to vertex 3, but there are only 3 vertices");
    // cut inside the header
    fails(&c.file("head.ply", b"ply\nformat ascii 1.0\nelement vertex 3\n"), None, "no end_header");
}

#[test]
fn ply_huge_counts_do_not_allocate() {
    let c = Case::new();
    // > 2^32 vertices
    fails(&c.file("big.ply", &ply_bin("99999999999999", "1", 3)), None, "does not fit 32-bit indices");
    // just under 2^32 vertices and 2^62 faces: truncated, no multi-gigabyte allocation
    fails(&c.file("big2.ply", &ply_bin("4294967295", "1", 3)), None, "truncated binary payload");
    fails(&c.file("big3.ply", &ply_bin("3", "4611686018427387904", 3)), None, "file ends after 1");
    // a count beyond u64
    fails(&c.file("big4.ply", &ply_bin("3", "99999999999999999999999", 3)), Some(7), "no valid count");
    // a polygon claiming 2^31 - 1 corners, 1 present
    let mut out =
        b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
        property float z\nelement face 1\nproperty list int int vertex_indices\nend_header\n"
            .to_vec();
    for _ in 0..9 {
        out.extend_from_slice(&1f32.to_le_bytes());
    }
    out.extend_from_slice(&i32::MAX.to_le_bytes());
    out.extend_from_slice(&0i32.to_le_bytes());
    fails(&c.file("poly.ply", &out), None, "file ends after 0");
}

#[test]
fn ply_ascii_errors_have_lines() {
    let c = Case::new();
    let head =
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\n\
                element face 1\nproperty list uchar int vertex_indices\nend_header\n";
    let p = c.file("nan.ply", format!("{head}0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n").as_bytes());
    fails(&p, Some(11), "vertex has a non-finite coordinate (NaN)");
    let p = c.file("oor.ply", format!("{head}0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n").as_bytes());
    fails(&p, Some(13), "refers to vertex 5");
    let p = c.file("cut.ply", format!("{head}0 0 0\n1 0 0\n").as_bytes());
    fails(&p, None, "truncated file: expected 3 vertices, file ends after 2");
}

#[test]
fn gltf_bad_inputs() {
    let c = Case::new();
    let p = c.file("draco.gltf", br#"{"asset":{"version":"2.0"},"extensionsRequired":["KHR_draco_mesh_compression"],"extensionsUsed":["KHR_draco_mesh_compression"]}"#);
    fails(&p, None, "unsupported glTF extension KHR_draco_mesh_compression");
    // a meshopt-compressed bufferView with an unknown mode
    let g = br#"{"asset":{"version":"2.0"},"extensionsRequired":["EXT_meshopt_compression"],
        "extensionsUsed":["EXT_meshopt_compression"],
        "buffers":[{"byteLength":4,"uri":"data:application/octet-stream;base64,AAAAAA=="},
                   {"byteLength":36,"extensions":{"EXT_meshopt_compression":{"fallback":true}}}],
        "bufferViews":[{"buffer":1,"byteLength":36,"byteStride":12,"extensions":{"EXT_meshopt_compression":
            {"buffer":0,"byteLength":4,"byteStride":12,"count":3,"mode":"LINES"}}}],
        "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],
        "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}]}"#;
    fails(
        &c.file("meshopt.gltf", g),
        None,
        "bufferView 0 (accessor 0): EXT_meshopt_compression has an unknown mode 'LINES'",
    );
    let p = c.file("junk.gltf", b"{ not json");
    fails(&p, None, "invalid glTF");
    // a buffer shorter than it says
    let g = br#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,AAAA"}],
        "bufferViews":[{"buffer":0,"byteLength":36}],
        "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],
        "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}]}"#;
    fails(&c.file("short.gltf", g), None, "truncated buffer 0");
    // an external buffer that does not exist
    let g = String::from_utf8_lossy(g).replace("data:application/octet-stream;base64,AAAA", "nope.bin");
    fails(&c.file("ext.gltf", g.as_bytes()), None, "cannot read");
    // a truncated GLB
    let dir = tempfile::tempdir().unwrap();
    let ok = dir.path().join("ok.glb");
    sidm_io::write_mesh(&ok, &sidm_mesh::shapes::icosphere(1, 1.0)).unwrap();
    let bytes = std::fs::read(&ok).unwrap();
    let p = c.file("cut.glb", &bytes[..bytes.len() - 100]);
    let e = load_mesh(&p).unwrap_err();
    assert!(e.to_string().starts_with(&format!("{}: ", p.display())), "{e}");
}

#[test]
fn stl_truncated() {
    let c = Case::new();
    let mut b = vec![0u8; 80];
    b.extend_from_slice(&10u32.to_le_bytes());
    b.extend_from_slice(&[0u8; 120]);
    fails(&c.file("t.stl", &b), None, "truncated binary payload: expected 10 triangles, file ends after 2");
}
