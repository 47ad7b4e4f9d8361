//! The real meshes of ../shared/meshes (skipped when absent): bunny and fandisk at 10 %.
mod common;

use common::*;
use sidm_qem::*;

fn check(name: &str) {
    let Some(m) = shared_mesh(name) else { return };
    let input = topo(&m);
    let out = decimate(&m, &DecimateOptions { ratio: 0.1, ..Default::default() }).unwrap();
    let target = (0.1 * m.faces.len() as f64).round() as usize;
    let f = out.mesh.faces.len();
    assert!(f == target || f + 1 == target, "{name}: {f} faces, target {target}");
    assert!(out.stats.reached_target);
    let t = topo(&out.mesh);
    assert_eq!(t.non_manifold_edges, 0, "{name}");
    assert_eq!(t.euler(), input.euler(), "{name}: topology changed");
    assert_eq!(t.border_loops, input.border_loops, "{name}: border loops changed");
    assert_eq!(flipped_faces(&m, &out), 0, "{name}");
    assert!(out.stats.max_error < 0.01, "{name}: max error {}", out.stats.max_error);
}

#[test]
fn bunny_at_ten_percent() {
    check("bunny.obj");
}

#[test]
fn fandisk_at_ten_percent() {
    check("fandisk.obj");
}
