//! Property tests: on random open surfaces with random holes (which create bowtie
//! non-manifold vertices), any target keeps the topology and creates no non-manifold edge.
mod common;

use common::*;
use proptest::prelude::*;
use sidm_mesh::{shapes, Mesh};
use sidm_qem::*;

fn holey_grid(n: u32, holes: &[usize], seed: u64) -> Mesh {
    let mut m = shapes::height_field(n, n, 1.0, |x, y| 0.1 * (5.0 * x + seed as f64).sin() * (3.0 * y).cos());
    jitter(&mut m, 1e-3);
    let nf = m.faces.len();
    let mut keep = vec![true; nf];
    for &h in holes {
        keep[h % nf] = false;
    }
    m.faces = m.faces.iter().zip(&keep).filter(|(_, &k)| k).map(|(f, _)| *f).collect();
    m
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn topology_is_kept_for_any_target(
        n in 6u32..16,
        holes in proptest::collection::vec(0usize..10_000, 0..12),
        seed in 0u64..1000,
        ratio in 0.01f64..1.0,
        preserve in proptest::bool::ANY,
    ) {
        let m = holey_grid(n, &holes, seed);
        let before = topo(&m);
        let o = DecimateOptions { ratio, preserve_boundary: preserve, ..Default::default() };
        let out = decimate(&m, &o).unwrap();
        let after = topo(&out.mesh);
        prop_assert_eq!(after.non_manifold_edges, 0);
        prop_assert_eq!(after.euler(), before.euler());
        prop_assert_eq!(after.border_loops, before.border_loops);
        let target = ((ratio * m.faces.len() as f64).round() as usize).max(1);
        if out.stats.reached_target {
            prop_assert!(out.mesh.faces.len() <= target);
        } else {
            prop_assert_eq!(out.stats.reason, StopReason::NoValidCollapse);
        }
        prop_assert_eq!(flipped_faces(&m, &out), 0);
    }
}
