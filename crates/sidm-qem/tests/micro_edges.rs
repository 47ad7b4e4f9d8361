//! The micro-edges of a scan go first (docs/decisions/070, "Dragon's cliff"): the raw dragon
//! has 897 edges shorter than 1e-3 of its median edge (vertex triples 1e-7 apart, with
//! slivers to their neighbours). They cost almost no quadric error, but the face tests used
//! to refuse them (a 1e-7 move turns a sliver), so 685 survived to 24 % of the faces and one
//! late collapse left a vertex whose curvature swamped the saliency. A move of at most 1e-3
//! of a face's edge is exempt from the turn and quality tests. Measured at 25 %: 13 of 896
//! left (689 without the exemption).
mod common;

use common::*;
use sidm_qem::*;

/// Edges of `m` shorter than `fraction` of its median edge length.
fn short_edges(m: &sidm_mesh::Mesh, fraction: f64) -> usize {
    let mut lengths: Vec<f64> = Vec::with_capacity(m.faces.len() * 3);
    for f in &m.faces {
        for k in 0..3 {
            let (a, b) = (m.positions[f[k] as usize], m.positions[f[(k + 1) % 3] as usize]);
            let d: f64 = (0..3).map(|i| (a[i] - b[i]) * (a[i] - b[i])).sum();
            lengths.push(d.sqrt());
        }
    }
    let mut sorted = lengths.clone();
    sorted.sort_by(f64::total_cmp);
    let cut = fraction * sorted[sorted.len() / 2];
    // Each interior edge is seen from both faces; halve.
    lengths.iter().filter(|&&l| l < cut).count() / 2
}

#[test]
fn dragons_micro_edges_collapse_early() {
    let Some(m) = shared_mesh("dragon.obj") else { return };
    let source = short_edges(&m, 1e-3);
    assert!(source > 800, "the source's micro-edges: {source}");
    let d = decimate(&m, &DecimateOptions { ratio: 0.25, ..Default::default() }).unwrap();
    let left = short_edges(&d.mesh, 1e-3);
    assert!(left <= 20, "micro-edges left at 25 %: {left} of {source}");
    let t = topo(&d.mesh);
    assert_eq!(t.non_manifold_edges, 0);
    assert_eq!(t.euler(), topo(&m).euler());
}
