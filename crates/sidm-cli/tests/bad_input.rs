//! Issue 2's bad-input suite: every case exits 2 with one line on stderr naming the file.

mod common;
use common::*;
use std::fs;
use std::path::Path;

fn info_of(path: &Path) -> std::process::Output {
    sidm(&["info", path.to_str().unwrap()])
}

#[test]
fn issue_2_bad_input_exits_2_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("nan.obj", b"v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n".to_vec()),
        ("inf.obj", b"v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n".to_vec()),
        ("range.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n".to_vec()),
        ("zero.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n".to_vec()),
        ("empty.obj", Vec::new()),
        ("empty.ply", Vec::new()),
        ("utf8.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\n# \xff\xfe caf\xe9\nf 1 2 3\n".to_vec()),
        ("nofaces.obj", b"v 0 0 0\nv 1 0 0\n".to_vec()),
        ("garbage.glb", b"glTF\x02\0\0\0\xff\xff\xff\x7f garbage".to_vec()),
        ("garbage.ply", b"\x00\x01\x02binary garbage".to_vec()),
        ("noext", b"v 0 0 0\n".to_vec()),
    ];
    for (name, bytes) in &cases {
        let p = d.join(name);
        fs::write(&p, bytes).unwrap();
        assert_bad_input(&info_of(&p), name);
    }
    // Truncated binary PLY: the header promises more than the payload holds.
    let mut ply = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n".to_vec();
    for v in [0f32, 0., 0., 1., 0., 0., 0., 1., 0.] {
        ply.extend_from_slice(&v.to_le_bytes());
    }
    ply.extend_from_slice(&[3, 0, 0, 0, 0, 1, 0]); // face cut short
    let p = d.join("truncated.ply");
    fs::write(&p, &ply).unwrap();
    assert_bad_input(&info_of(&p), "truncated.ply");
    // Does not exist; a directory given as a file.
    assert_bad_input(&info_of(&d.join("missing.obj")), "missing.obj");
    let sub = d.join("adir.obj");
    fs::create_dir(&sub).unwrap();
    assert_bad_input(&info_of(&sub), "adir.obj");
}

#[test]
fn text_format_errors_name_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("nan.obj");
    fs::write(&p, "# a comment\nv 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n").unwrap();
    let o = info_of(&p);
    assert_bad_input(&o, "nan.obj");
    assert!(stderr(&o).contains(":3"), "line 3 named: {}", stderr(&o));
    let p = dir.path().join("zero.obj");
    fs::write(&p, "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 0 1 2\n").unwrap();
    let o = info_of(&p);
    assert!(stderr(&o).contains(":5"), "line 5 named: {}", stderr(&o));
}

#[test]
fn usage_errors_exit_2_on_one_line() {
    for args in [&["info"][..], &["info", "a.obj", "--bogus"][..], &["frobnicate"][..]] {
        let o = sidm(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert_eq!(stderr(&o).trim_end().lines().count(), 1, "{args:?}: {}", stderr(&o));
    }
    let o = sidm(&["--help"]);
    assert_eq!(o.status.code(), Some(0));
}
