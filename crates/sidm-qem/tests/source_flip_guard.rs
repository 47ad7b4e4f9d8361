//! `DecimateOptions::source_flip_guard` (on by default) on the raw dragon scan (407 holes;
//! skipped when ../shared is absent): the comparison harness's flip count
//! (`sidm_spatial::flipped_faces`) at 10 %, without and with the guard (issue 3's target:
//! 0 flipped faces). Measured: 123 and 0.
mod common;

use common::*;
use sidm_qem::*;

#[test]
fn the_guard_removes_dragons_flagged_faces() {
    let Some(m) = shared_mesh("dragon.obj") else { return };
    let bvh = sidm_spatial::TriangleBvh::from_mesh(&m).unwrap();
    let run = |guard: bool| {
        let o = DecimateOptions { ratio: 0.1, source_flip_guard: guard, ..Default::default() };
        decimate(&m, &o).unwrap()
    };
    let (plain, guarded) = (run(false), run(true));
    let flagged = |d: &Decimated| sidm_spatial::flipped_faces(&m, &bvh, &d.mesh);
    let (before, after) = (flagged(&plain), flagged(&guarded));
    assert!(before > 50, "without the guard: {before}");
    assert_eq!(after, 0, "with the guard (without: {before})");
    assert!(guarded.stats.rejections.source_flip > 0);
    assert_eq!(plain.stats.rejections.source_flip, 0);
    let target = DecimateOptions { ratio: 0.1, ..Default::default() }.target_for(m.faces.len()).unwrap();
    assert!(guarded.mesh.faces.len().abs_diff(target) <= 1);
    let t = topo(&guarded.mesh);
    assert_eq!(t.non_manifold_edges, 0);
    assert_eq!(t.euler(), topo(&m).euler());
}
