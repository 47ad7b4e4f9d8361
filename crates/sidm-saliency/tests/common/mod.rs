//! Shared test fixtures: a minimal OBJ reader (positions and faces in file order, fan
//! triangulation, SPEC §1 cleaning) and procedural shapes.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

pub struct TestMesh {
    pub positions: Vec<[f64; 3]>,
    pub faces: Vec<[u32; 3]>,
}

/// `../shared/meshes/NAME` relative to the workspace root.
pub fn shared_mesh(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/meshes").join(name)
}

pub fn golden(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/golden").join(name)
}

/// Reads a mesh with sidm-io (file vertex order, fan triangulation, SPEC §1 cleaning);
/// `None` (with a note on stderr) when the file is absent.
pub fn load_obj(path: &Path) -> Option<TestMesh> {
    if !path.exists() {
        eprintln!("skipping: {} is absent", path.display());
        return None;
    }
    let (mesh, _) = sidm_io::load_mesh(path).unwrap();
    Some(TestMesh { positions: mesh.positions, faces: mesh.faces })
}

/// One value per line (`nan` allowed).
pub fn read_values(path: &Path) -> Vec<f64> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.trim().parse().unwrap())
        .collect()
}

/// Max |a - b| over entries, divided by max |b| (NaN must match NaN).
pub fn rel_max_err(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().filter(|x| x.is_finite()).fold(0.0f64, |m, x| m.max(x.abs()));
    let mut worst = 0.0f64;
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x.is_nan(), y.is_nan(), "NaN mismatch: {x} vs {y}");
        if x.is_finite() {
            worst = worst.max((x - y).abs() / scale);
        }
    }
    worst
}

/// Icosahedron subdivided `n` times, projected onto the sphere of radius `r`
/// (`sidm_mesh::shapes::icosphere`).
pub fn icosphere(n: u32, r: f64) -> TestMesh {
    let m = sidm_mesh::shapes::icosphere(n, r);
    TestMesh { positions: m.positions, faces: m.faces }
}

/// A height field z = h(x, y) over [-size/2, size/2]^2 with n x n quads (2 triangles each).
pub fn height_field(n: u32, size: f64, h: impl Fn(f64, f64) -> f64) -> TestMesh {
    let mut positions = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let x = size * (i as f64 / n as f64 - 0.5);
            let y = size * (j as f64 / n as f64 - 0.5);
            positions.push([x, y, h(x, y)]);
        }
    }
    let mut faces = Vec::new();
    let id = |i: u32, j: u32| j * (n + 1) + i;
    for j in 0..n {
        for i in 0..n {
            faces.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            faces.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    TestMesh { positions, faces }
}

/// Fast against exact saliency: relative L2 over the used vertices, and |ΔH| with the
/// exact result's bin count.
pub fn fast_vs_exact(fast: &sidm_saliency::Saliency, exact: &sidm_saliency::Saliency) -> (f64, f64) {
    use sidm_saliency::{bin_count, salient_entropy};
    let (mut e2, mut n2) = (0.0, 0.0);
    for (a, b) in fast.values.iter().zip(&exact.values).filter(|(a, _)| a.is_finite()) {
        e2 += (a - b) * (a - b);
        n2 += b * b;
    }
    let bins = bin_count(exact.used);
    let dh =
        (salient_entropy(&fast.values, bins).unwrap() - salient_entropy(&exact.values, bins).unwrap()).abs();
    ((e2 / n2).sqrt(), dh)
}
