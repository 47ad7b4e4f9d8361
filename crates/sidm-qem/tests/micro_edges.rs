//! The micro-edges of a scan go first (docs/decisions/070, "Dragon's cliff"): the raw dragon
//! has 897 edges shorter than 1e-3 of its median edge (vertex triples 1e-7 apart, with
//! slivers to their neighbours). They cost almost no quadric error, but the face tests used
//! to refuse them (a 1e-7 move turns a sliver), so 685 survived to 24 % of the faces and one
//! late collapse left a vertex whose curvature swamped the saliency. A move of at most 1e-3
//! of a face's edge is exempt from the turn and quality tests. Measured at 25 %: 14 of 897
//! left (690 without the exemption).
mod common;

use common::*;
use sidm_qem::*;

/// Edges of `m` shorter than `fraction` of its median edge length.
fn short_edges(m: &sidm_mesh::Mesh, fraction: f64) -> usize {
    let length = |[a, b]: [u32; 2]| {
        let (p, q) = (m.positions[a as usize], m.positions[b as usize]);
        (0..3).map(|i| (p[i] - q[i]) * (p[i] - q[i])).sum::<f64>().sqrt()
    };
    let mut lengths: Vec<f64> = sidm_mesh::Topology::new(m).edges.into_iter().map(length).collect();
    let cut = fraction * *lengths.clone().select_nth_unstable_by(lengths.len() / 2, f64::total_cmp).1;
    lengths.retain(|&l| l < cut);
    lengths.len()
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
