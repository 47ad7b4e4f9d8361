//! Decimator guarantees on procedural shapes (issue 3).
mod common;

use common::*;
use sidm_mesh::{shapes, Mesh};
use sidm_qem::*;

fn opts(ratio: f64) -> DecimateOptions {
    DecimateOptions { ratio, ..Default::default() }
}

fn assert_faces_near(out: &Decimated, target: usize) {
    let f = out.mesh.faces.len();
    assert!(f == target || f + 1 == target, "faces {f}, target {target}");
    assert!(out.stats.reached_target);
    assert_eq!(out.stats.reason, StopReason::TargetReached);
}

#[test]
fn icosphere_stays_a_closed_sphere_without_flips() {
    let mut m = shapes::icosphere(4, 1.0);
    jitter(&mut m, 1e-4);
    for ratio in [0.5, 0.1, 0.02] {
        let out = decimate(&m, &opts(ratio)).unwrap();
        assert_faces_near(&out, (ratio * m.faces.len() as f64).round() as usize);
        let t = topo(&out.mesh);
        assert_eq!(t.euler(), 2, "ratio {ratio}");
        assert_eq!(t.border_edges, 0);
        assert_eq!(t.non_manifold_edges, 0);
        assert_eq!(flipped_faces(&m, &out), 0);
        // Every vertex stays near the sphere.
        for p in &out.mesh.positions {
            let r = dot(*p, *p).sqrt();
            assert!((r - 1.0).abs() < 0.05, "radius {r} at ratio {ratio}");
        }
    }
}

#[test]
fn torus_keeps_genus_one_down_to_the_minimum() {
    let m = shapes::torus(1.0, 0.35, 48, 24);
    for target in [500, 100, 20] {
        let o = DecimateOptions { target_faces: Some(target), ..Default::default() };
        let out = decimate(&m, &o).unwrap();
        let t = topo(&out.mesh);
        assert_eq!(t.euler(), 0, "target {target}: genus changed");
        assert_eq!(t.non_manifold_edges, 0);
        assert_eq!(t.border_edges, 0);
        if out.stats.reached_target {
            assert!(out.mesh.faces.len() <= target && out.mesh.faces.len() + 1 >= target);
        } else {
            // A torus cannot go below 14 faces (7 vertices, Csaszar's minimum).
            assert_eq!(out.stats.reason, StopReason::NoValidCollapse);
            assert!(out.mesh.faces.len() >= 14);
        }
    }
}

#[test]
fn exact_face_targets() {
    let m = shapes::icosphere(3, 2.0);
    for target in [1000, 999, 641, 80, 79] {
        let o = DecimateOptions { target_faces: Some(target), ..Default::default() };
        let out = decimate(&m, &o).unwrap();
        assert_faces_near(&out, target);
        assert_eq!(out.stats.output_faces, out.mesh.faces.len());
        assert_eq!(out.stats.target_faces, target);
    }
}

#[test]
fn open_grid_keeps_its_border_loop_and_outline() {
    let size = 2.0;
    let m = shapes::grid(30, 30, size);
    let input = topo(&m);
    assert_eq!(input.border_loops, 1);
    let out = decimate(&m, &opts(0.1)).unwrap();
    assert_faces_near(&out, (0.1 * m.faces.len() as f64).round() as usize);
    let t = topo(&out.mesh);
    assert_eq!(t.border_loops, 1);
    assert_eq!(t.euler(), 1);
    assert_eq!(flipped_faces(&m, &out), 0);
    // Border vertices stay on the square's outline and the area is kept.
    let half = size / 2.0;
    let (lo, hi) = bbox(&m);
    let on_outline = |p: [f64; 3]| (0..2).any(|k| (p[k] - lo[k]).abs() < 1e-9 || (p[k] - hi[k]).abs() < 1e-9);
    for (&(a, b), &c) in &edge_counts(&out.mesh) {
        if c == 1 {
            for v in [a, b] {
                let p = out.mesh.positions[v as usize];
                assert!(on_outline(p), "border vertex {p:?} left the outline (half {half})");
            }
        }
    }
    let area = |mesh: &Mesh| -> f64 {
        mesh.faces.iter().map(|&f| 0.5 * dot(face_normal(mesh, f), face_normal(mesh, f)).sqrt()).sum()
    };
    assert!((area(&out.mesh) - area(&m)).abs() < 1e-9 * area(&m));
}

fn bbox(m: &Mesh) -> ([f64; 3], [f64; 3]) {
    let b = m.bbox().unwrap();
    (b.min, b.max)
}

#[test]
fn preserve_boundary_keeps_border_vertices_bit_identical() {
    let m = shapes::height_field(24, 24, 1.0, |x, y| 0.1 * (3.0 * x).sin() * (2.0 * y).cos());
    let border: Vec<u32> = {
        let mut v: Vec<u32> =
            edge_counts(&m).iter().filter(|(_, &c)| c == 1).flat_map(|(&(a, b), _)| [a, b]).collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    let o = DecimateOptions { ratio: 0.2, preserve_boundary: true, ..Default::default() };
    let out = decimate(&m, &o).unwrap();
    assert!(out.mesh.faces.len() < m.faces.len() / 2);
    assert_eq!(out.stats.frozen_vertices, border.len());
    for &b in &border {
        let i = out.vertex_birth.iter().position(|&x| x == b).expect("border vertex removed");
        assert_eq!(out.mesh.positions[i].map(f64::to_bits), m.positions[b as usize].map(f64::to_bits));
    }
    assert_eq!(topo(&out.mesh).border_edges, topo(&m).border_edges);
}

#[test]
fn identical_for_one_and_two_threads() {
    let mut m = shapes::icosphere(5, 1.0); // 10242 vertices: several parallel chunks
    jitter(&mut m, 1e-3);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| decimate(&m, &opts(0.05)).unwrap())
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.vertex_birth, b.vertex_birth);
    assert_eq!(a.face_birth, b.face_birth);
    assert_eq!(a.mesh.faces, b.mesh.faces);
    let bits = |m: &Mesh| m.positions.iter().flat_map(|p| p.map(f64::to_bits)).collect::<Vec<_>>();
    assert_eq!(bits(&a.mesh), bits(&b.mesh));
}

#[test]
fn output_vertices_in_increasing_original_order_with_birth_maps() {
    let m = shapes::torus(1.0, 0.3, 32, 16);
    let out = decimate(&m, &opts(0.3)).unwrap();
    assert!(out.vertex_birth.windows(2).all(|w| w[0] < w[1]));
    assert!(out.face_birth.windows(2).all(|w| w[0] < w[1]));
    assert_eq!(out.vertex_birth.len(), out.mesh.positions.len());
    assert_eq!(out.face_birth.len(), out.mesh.faces.len());
    assert_eq!(out.stats.output_vertices, out.mesh.positions.len());
}

/// Two spheres sharing one vertex (a non-manifold vertex) plus a fin: three faces on one
/// edge (a non-manifold edge), and an unreferenced vertex.
fn non_manifold_mesh() -> (Mesh, u32) {
    let a = shapes::icosphere(3, 1.0);
    let mut positions = a.positions.clone();
    let mut faces = a.faces.clone();
    // Second sphere, translated so that its vertex 0 lands on the first sphere's vertex 0.
    let off = a.positions.len() as u32;
    let p0 = a.positions[0];
    for p in &a.positions {
        positions.push([2.0 * p0[0] - p[0], 2.0 * p0[1] - p[1], 2.0 * p0[2] - p[2]]);
    }
    for f in &a.faces {
        let g = f.map(|v| if v == 0 { 0 } else { v + off });
        faces.push([g[0], g[2], g[1]]);
    }
    // A fin on edge f0[1]-f0[2] of the first sphere (a third face on that edge).
    let f0 = a.faces[0];
    let e = [f0[1], f0[2]];
    let (pa, pb) = (a.positions[e[0] as usize], a.positions[e[1] as usize]);
    let tip = [1.5 * (pa[0] + pb[0]) / 2.0, 1.5 * (pa[1] + pb[1]) / 2.0, 1.5 * (pa[2] + pb[2]) / 2.0];
    positions.push(tip);
    faces.push([e[0], e[1], positions.len() as u32 - 1]);
    positions.push([9.0, 9.0, 9.0]); // unreferenced
    (Mesh::new(positions, faces), 0)
}

#[test]
fn non_manifold_input_survives_and_stays_frozen() {
    let (m, shared) = non_manifold_mesh();
    let input = topo(&m);
    assert_eq!(input.non_manifold_edges, 1);
    let out = decimate(&m, &opts(0.2)).unwrap();
    assert!(out.stats.non_manifold_vertices >= 3);
    let t = topo(&out.mesh);
    assert_eq!(t.non_manifold_edges, 1, "no new non-manifold edge, the old one kept");
    let i = out.vertex_birth.iter().position(|&x| x == shared).expect("shared vertex kept");
    assert_eq!(out.mesh.positions[i], m.positions[shared as usize]);
    assert!(!out.vertex_birth.contains(&(m.positions.len() as u32 - 1)), "unreferenced dropped");
    assert!(out.mesh.faces.len() <= (0.2 * m.faces.len() as f64).round() as usize);
}

#[test]
fn zero_area_faces_are_collapsed_away() {
    // A grid where some vertices sit exactly on a neighbour: zero-area faces.
    let mut m = shapes::height_field(20, 20, 1.0, |x, y| 0.05 * (x * 4.0).sin() + 0.05 * y * y);
    let mut degenerate = 0;
    for v in [50u32, 120, 230, 301] {
        let f = *m.faces.iter().find(|f| f.contains(&v)).unwrap();
        let other = *f.iter().find(|&&w| w != v).unwrap();
        m.positions[v as usize] = m.positions[other as usize];
        degenerate += 1;
    }
    let count_zero = |mesh: &Mesh| {
        mesh.faces
            .iter()
            .filter(|f| {
                let p = |k: usize| mesh.positions[f[k] as usize];
                sidm_mesh::is_zero_area(p(0), p(1), p(2))
            })
            .count()
    };
    assert!(count_zero(&m) >= degenerate);
    let out = decimate(&m, &opts(0.5)).unwrap();
    assert_faces_near(&out, (0.5 * m.faces.len() as f64).round() as usize);
    assert_eq!(count_zero(&out.mesh), 0);
    assert_eq!(topo(&out.mesh).non_manifold_edges, 0);
    assert_eq!(topo(&out.mesh).border_loops, 1);
}

#[test]
fn bad_options_are_errors_and_a_high_target_is_a_no_op() {
    let m = shapes::icosphere(1, 1.0);
    let err = |o: DecimateOptions| decimate(&m, &o).unwrap_err();
    assert_eq!(err(DecimateOptions { target_faces: Some(0), ..Default::default() }), QemError::ZeroTarget);
    assert!(matches!(err(opts(0.0)), QemError::BadRatio(_)));
    assert!(matches!(err(opts(1.5)), QemError::BadRatio(_)));
    assert!(matches!(err(opts(f64::NAN)), QemError::BadRatio(_)));
    assert!(matches!(
        err(DecimateOptions { max_normal_turn_deg: 0.0, ..Default::default() }),
        QemError::BadOption { .. }
    ));
    assert!(matches!(
        err(DecimateOptions { attribute_max_normal_turn_deg: f64::NAN, ..Default::default() }),
        QemError::BadOption { .. }
    ));
    let bad = Mesh::new(vec![[0.0; 3]; 2], vec![[0, 1, 2]]);
    assert!(matches!(decimate(&bad, &opts(0.5)), Err(QemError::IndexOutOfRange { .. })));
    let out = decimate(&m, &DecimateOptions { target_faces: Some(1000), ..Default::default() }).unwrap();
    assert_eq!(out.mesh, m);
    assert_eq!(out.stats.reason, StopReason::TargetAboveInput);
    assert_eq!(out.stats.collapses, 0);
    // ratio 1 keeps everything as well.
    assert_eq!(decimate(&m, &opts(1.0)).unwrap().mesh.faces.len(), m.faces.len());
}

#[test]
fn tetrahedron_is_not_folded() {
    let m = Mesh::new(
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    );
    let out = decimate(&m, &DecimateOptions { target_faces: Some(1), ..Default::default() }).unwrap();
    assert_eq!(out.mesh.faces.len(), 4);
    assert_eq!(out.stats.reason, StopReason::NoValidCollapse);
    assert!(out.stats.rejections.link > 0);
}

#[test]
fn single_triangle_and_open_strip_are_not_destroyed() {
    let tri = Mesh::new(vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], vec![[0, 1, 2]]);
    let out = decimate(&tri, &DecimateOptions { target_faces: Some(1), ..Default::default() }).unwrap();
    assert_eq!(out.mesh.faces.len(), 1);
    let grid = shapes::grid(1, 1, 1.0); // two triangles
    let out = decimate(&grid, &DecimateOptions { target_faces: Some(1), ..Default::default() }).unwrap();
    assert_eq!(topo(&out.mesh).border_loops, 1);
    assert!(!out.mesh.faces.is_empty());
}

#[test]
fn issue_23_frozen_endpoints_are_not_counted_as_link_rejections() {
    // With the border frozen, edges between two border vertices are never eligible: they
    // are counted as `frozen`, and the census of the edges left says so too.
    let m = shapes::height_field(16, 16, 1.0, |x, y| 0.1 * (3.0 * x).sin() * (2.0 * y).cos());
    let o = DecimateOptions { target_faces: Some(1), preserve_boundary: true, ..Default::default() };
    let out = decimate(&m, &o).unwrap();
    assert_eq!(out.stats.reason, StopReason::NoValidCollapse);
    assert!(out.stats.blocked.frozen > 0, "{:?}", out.stats.blocked);
    let free = decimate(&m, &DecimateOptions { target_faces: Some(1), ..Default::default() }).unwrap();
    assert_eq!(free.stats.rejections.frozen, 0);
    assert_eq!(free.stats.blocked.frozen, 0);
}
