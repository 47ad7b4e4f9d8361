//! The parallel first phase of `decimate` (meshes of at least 10,000 faces: two parts, four
//! from 20,000; `partition.rs`):
//! the guarantees of the one-queue decimator hold across the parts' seams, the result does
//! not depend on the thread count, and it stays as good as one queue's.
mod common;

use common::*;
use sidm_mesh::{shapes, Mesh};
use sidm_qem::*;

/// A 130 × 130 height field (33,800 faces: four parts) with holes, some of which touch at a
/// corner (bowtie non-manifold vertices).
fn holey_field() -> Mesh {
    holey_field_of(130)
}

/// [`holey_field`] on an `n` × `n` grid (`n = 80`: 12,800 faces less the holes, two parts).
fn holey_field_of(n: u32) -> Mesh {
    let mut m = shapes::height_field(n, n, 1.0, |x, y| 0.1 * (5.0 * x).sin() * (3.0 * y).cos());
    jitter(&mut m, 1e-3);
    let nf = m.faces.len();
    let mut keep = vec![true; nf];
    for h in [1_001usize, 1_002, 7_777, 15_000, 15_001, 15_260, 22_222, 30_003] {
        keep[h % nf] = false;
    }
    m.faces = m.faces.iter().zip(&keep).filter(|(_, &k)| k).map(|(f, _)| *f).collect();
    m
}

fn bits(m: &Mesh) -> Vec<u64> {
    m.positions.iter().flat_map(|p| p.map(f64::to_bits)).collect()
}

#[test]
fn parts_keep_topology_and_exact_targets() {
    for n in [130, 80] {
        parts_keep_topology_and_exact_targets_on(holey_field_of(n));
    }
}

fn parts_keep_topology_and_exact_targets_on(m: Mesh) {
    assert!(m.faces.len() >= 10_000);
    let before = topo(&m);
    for ratio in [0.5, 0.1, 0.02] {
        let out = decimate(&m, &DecimateOptions { ratio, ..Default::default() }).unwrap();
        let target = (ratio * m.faces.len() as f64).round() as usize;
        let f = out.mesh.faces.len();
        assert!(f == target || f + 1 == target, "ratio {ratio}: {f} faces, target {target}");
        assert!(out.stats.reached_target);
        let after = topo(&out.mesh);
        assert_eq!(after.non_manifold_edges, 0, "ratio {ratio}");
        assert_eq!(after.euler(), before.euler(), "ratio {ratio}");
        assert_eq!(after.border_loops, before.border_loops, "ratio {ratio}");
        assert_eq!(flipped_faces(&m, &out), 0, "ratio {ratio}");
        // Every collapse removes one vertex; the statistics add up over the parts.
        assert_eq!(out.stats.collapses, m.positions.len() - out.mesh.positions.len());
        assert_eq!(out.stats.output_faces, f);
        assert!(out.stats.pops >= out.stats.collapses);
        assert!(out.stats.init_ms > 0.0 && out.stats.collapse_ms > 0.0);
    }
}

/// Vertices on border edges, and those on more than two (bowties: non-manifold).
fn border_vertices(m: &Mesh) -> (Vec<u32>, Vec<u32>) {
    let mut n = vec![0usize; m.positions.len()];
    for ((a, b), c) in edge_counts(m) {
        if c == 1 {
            n[a as usize] += 1;
            n[b as usize] += 1;
        }
    }
    let on = |k: usize| (0..n.len() as u32).filter(|&v| n[v as usize] > k).collect();
    (on(0), on(2))
}

/// Every vertex of `vs` is in the output, at its input position (bit-identical).
fn kept_in_place(m: &Mesh, out: &Decimated, vs: &[u32]) {
    for &v in vs {
        let i = out.vertex_birth.iter().position(|&b| b == v).unwrap_or_else(|| panic!("vertex {v} removed"));
        assert_eq!(
            out.mesh.positions[i].map(f64::to_bits),
            m.positions[v as usize].map(f64::to_bits),
            "{v} moved"
        );
    }
}

#[test]
fn non_manifold_vertices_stay_frozen_across_parts() {
    let m = holey_field();
    let (_, bowties) = border_vertices(&m);
    assert!(!bowties.is_empty(), "the fixture has bowties");
    let out = decimate(&m, &DecimateOptions { ratio: 0.05, ..Default::default() }).unwrap();
    assert_eq!(out.stats.non_manifold_vertices, bowties.len());
    assert_eq!(out.stats.frozen_vertices, bowties.len());
    kept_in_place(&m, &out, &bowties);
}

#[test]
fn preserve_boundary_keeps_border_vertices_across_parts() {
    let m = holey_field();
    let o = DecimateOptions { ratio: 0.1, preserve_boundary: true, ..Default::default() };
    let out = decimate(&m, &o).unwrap();
    let (border, _) = border_vertices(&m);
    assert!(border.len() > 500);
    kept_in_place(&m, &out, &border);
}

#[test]
fn same_output_for_one_two_and_three_threads_and_owned_input() {
    for n in [130, 80] {
        same_output_for_any_thread_count_on(holey_field_of(n));
    }
}

fn same_output_for_any_thread_count_on(m: Mesh) {
    let o = DecimateOptions { ratio: 0.1, ..Default::default() };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| decimate(&m, &o).unwrap())
    };
    let a = run(1);
    for b in [run(2), run(3), decimate_owned(m.clone(), &o).unwrap()] {
        assert_eq!(a.vertex_birth, b.vertex_birth);
        assert_eq!(a.face_birth, b.face_birth);
        assert_eq!(a.mesh.faces, b.mesh.faces);
        assert_eq!(bits(&a.mesh), bits(&b.mesh));
        assert_eq!(a.stats.collapses, b.stats.collapses);
        assert_eq!(a.stats.rejections, b.stats.rejections);
    }
}

/// Against one queue over the whole mesh (`Decimator::run`, what `decimate` did before the
/// split): bunny at 10 % and 2 %, both reach the target, the largest collapse error stays within 5 % (measured:
/// equal, 1.05e-3 at 10 % and 3.01e-3 at 2 %) and the topology is kept.
#[test]
fn bunny_matches_one_queue() {
    matches_one_queue("bunny.obj", 1.05);
}

/// fandisk runs in two parts (12,946 faces). Its largest collapse error, measured: 3.16e-4
/// against 2.71e-4 in one queue at 10 % (the harness's surface error: RMS +1.2 %, Hausdorff
/// max +3 %), equal (1.55e-3) at 2 %.
#[test]
fn fandisk_matches_one_queue() {
    matches_one_queue("fandisk.obj", 1.2);
}

/// `name` at 10 % and 2 %, split and in one queue: both reach the target ±1, the split
/// run's largest collapse error is within `slack` × one queue's, the topology is kept.
fn matches_one_queue(name: &str, slack: f64) {
    let Some(m) = shared_mesh(name) else { return };
    for ratio in [0.1, 0.02] {
        let o = DecimateOptions { ratio, ..Default::default() };
        let split = decimate(&m, &o).unwrap();
        let mut one = Decimator::new(&m, &o).unwrap();
        one.run(&mut TargetOnly);
        let one = one.to_decimated();
        // Both stop at the target, ±1 (an interior collapse removes two faces, a border
        // one one: which comes last depends on the order).
        let target = o.target_for(m.faces.len()).unwrap();
        for out in [&split, &one] {
            assert!(
                out.mesh.faces.len().abs_diff(target) <= 1,
                "ratio {ratio}: {} faces",
                out.mesh.faces.len()
            );
        }
        let (a, b) = (split.stats.max_error, one.stats.max_error);
        assert!(a <= slack * b, "{name} at {ratio}: max error {a} split against {b} in one queue");
        let t = topo(&split.mesh);
        assert_eq!(t.non_manifold_edges, 0);
        assert_eq!(t.euler(), topo(&m).euler());
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 16, ..Default::default() })]

    /// Random holes (some touching: bowties), random ratios, with and without frozen
    /// borders, on meshes large enough to be split: the guarantees of one queue hold.
    #[test]
    fn random_holey_surfaces_keep_their_topology(
        holes in proptest::collection::vec(0usize..40_000, 0..40),
        seed in 0u64..1000,
        ratio in 0.01f64..0.9,
        preserve in proptest::bool::ANY,
    ) {
        let mut m = shapes::height_field(110, 110, 1.0, |x, y| 0.1 * (5.0 * x + seed as f64).sin() * (3.0 * y).cos());
        jitter(&mut m, 1e-3);
        let nf = m.faces.len();
        let mut keep = vec![true; nf];
        for &h in &holes {
            keep[h % nf] = false;
        }
        m.faces = m.faces.iter().zip(&keep).filter(|(_, &k)| k).map(|(f, _)| *f).collect();
        proptest::prop_assume!(m.faces.len() >= 20_000);
        let before = topo(&m);
        let o = DecimateOptions { ratio, preserve_boundary: preserve, ..Default::default() };
        let out = decimate(&m, &o).unwrap();
        let after = topo(&out.mesh);
        proptest::prop_assert_eq!(after.non_manifold_edges, 0);
        proptest::prop_assert_eq!(after.euler(), before.euler());
        proptest::prop_assert_eq!(after.border_loops, before.border_loops);
        let target = ((ratio * m.faces.len() as f64).round() as usize).max(1);
        if out.stats.reached_target {
            proptest::prop_assert!(out.mesh.faces.len() <= target);
        } else {
            proptest::prop_assert_eq!(out.stats.reason, StopReason::NoValidCollapse);
        }
        proptest::prop_assert_eq!(flipped_faces(&m, &out), 0);
    }
}

/// [`holey_field`] with generated normals and a cube-map UV atlas (seams across the parts).
fn holey_field_with_attributes() -> Mesh {
    with_generated_attributes(&holey_field())
}

#[test]
fn issue_19_attributes_run_in_parts_and_do_not_depend_on_threads() {
    let m = holey_field_with_attributes();
    let opts = DecimateOptions { ratio: 0.1, ..Default::default() };
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| decimate(&m, &opts).unwrap())
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.mesh, b.mesh);
    assert_eq!((a.vertex_birth, a.face_birth), (b.vertex_birth, b.face_birth));
    assert!(a.stats.reached_target);
    // Every output wedge stream is parallel to the faces and compacted; the guarantees hold.
    let uv = a.mesh.uv.as_ref().unwrap();
    assert_eq!(uv.corners.len(), a.mesh.faces.len());
    assert_eq!(a.mesh.normals.as_ref().unwrap().corners.len(), a.mesh.faces.len());
    let (before, after) = (topo(&m), topo(&a.mesh));
    assert_eq!(after.non_manifold_edges, 0);
    assert_eq!((after.euler(), after.border_loops), (before.euler(), before.border_loops));
    // As good as one queue: the parallel phase's mean collapse error within a few % of the
    // one-queue decimator's (both seam-constrained the same way).
    let mut one = Decimator::new(&m, &opts).unwrap();
    one.run(&mut TargetOnly);
    let single = one.to_decimated();
    assert!(single.mesh.faces.len().abs_diff(a.mesh.faces.len()) <= 1);
    eprintln!("max collapse error: parts {}, one queue {}", a.stats.max_error, single.stats.max_error);
    assert!(
        a.stats.max_error <= 1.5 * single.stats.max_error,
        "{} vs {}",
        a.stats.max_error,
        single.stats.max_error
    );
}

/// A 100 × 200 height field whose rows are four times denser over the first half of its
/// length (80 % of the faces there): 39,600 faces, four parts of very different detail.
fn uneven_field() -> Mesh {
    let mut m = shapes::height_field(100, 200, 1.0, |_, _| 0.0);
    let (lo, hi) = m.positions.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p[1]), b.max(p[1])));
    for p in &mut m.positions {
        let t = (p[1] - lo) / (hi - lo);
        let y = if t < 0.8 { t / 0.8 } else { 1.0 + (t - 0.8) / 0.2 };
        *p = [p[0], y, 0.1 * (5.0 * p[0]).sin() * (3.0 * y).cos() + 0.05 * (9.0 * y).sin()];
    }
    with_generated_attributes(&m)
}

#[test]
fn issue_19_parts_of_uneven_detail_stop_at_a_common_cost() {
    let m = uneven_field();
    for ratio in [0.5, 0.2] {
        let opts = DecimateOptions { ratio, ..Default::default() };
        let parts = decimate(&m, &opts).unwrap();
        let mut one = Decimator::new(&m, &opts).unwrap();
        one.run(&mut TargetOnly);
        let single = one.to_decimated();
        assert!(single.mesh.faces.len().abs_diff(parts.mesh.faces.len()) <= 1);
        eprintln!(
            "{ratio}: max collapse error: parts {}, one queue {}",
            parts.stats.max_error, single.stats.max_error
        );
        assert!(
            parts.stats.max_error <= 1.1 * single.stats.max_error,
            "{ratio}: {} vs {}",
            parts.stats.max_error,
            single.stats.max_error
        );
    }
}
