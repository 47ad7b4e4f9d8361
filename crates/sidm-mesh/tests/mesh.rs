//! Validation, topology and procedural shapes on meshes with known answers.

use sidm_mesh::{clean, shapes, Mesh, MeshError, MeshInfo, Topology, Wedges};

fn info(m: Mesh) -> MeshInfo {
    let (m, r) = clean(m).expect("valid mesh");
    MeshInfo::new(&m, &r)
}

#[test]
fn icosphere_is_closed_genus_0() {
    for s in 0..4 {
        let i = info(shapes::icosphere(s, 2.0));
        assert_eq!(i.faces, 20 * 4usize.pow(s));
        assert_eq!(i.vertices, 10 * 4usize.pow(s) + 2);
        assert_eq!((i.boundary_edges, i.boundary_loops), (0, 0));
        assert_eq!((i.non_manifold_edges, i.non_manifold_vertices), (0, 0));
        assert_eq!(i.components, 1);
        assert_eq!(i.euler_characteristic, 2);
        // The bbox lies inside the cube of the sphere and contains the icosahedron's
        // extreme coordinate t / sqrt(1 + t^2) (t the golden ratio) on each axis.
        let t = (1.0 + 5f64.sqrt()) / 2.0;
        let (lo, hi) = (2.0 * 2.0 * 3f64.sqrt() * t / (1.0 + t * t).sqrt(), 2.0 * 2.0 * 3f64.sqrt());
        assert!(i.diagonal >= lo - 1e-12 && i.diagonal <= hi + 1e-12, "diag {}", i.diagonal);
    }
    // Every vertex of an icosphere lies on the sphere.
    let m = shapes::icosphere(3, 2.0);
    for p in &m.positions {
        assert!(((p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() - 2.0).abs() < 1e-12);
    }
}

#[test]
fn torus_is_genus_1() {
    let i = info(shapes::torus(2.0, 0.5, 24, 12));
    assert_eq!(i.faces, 2 * 24 * 12);
    assert_eq!(i.euler_characteristic, 0);
    assert_eq!((i.boundary_edges, i.components), (0, 1));
}

#[test]
fn grid_has_one_border_loop() {
    let i = info(shapes::grid(10, 7, 1.0));
    assert_eq!(i.faces, 140);
    assert_eq!(i.boundary_edges, 2 * (10 + 7));
    assert_eq!(i.boundary_loops, 1);
    assert_eq!(i.euler_characteristic, 1);
    let m = shapes::grid(10, 7, 1.0);
    let topo = Topology::new(&m);
    let loops = topo.boundary_loops(&m);
    assert_eq!(loops[0].len(), 34);
}

#[test]
fn two_holes_touching_at_a_vertex_form_one_figure_eight_loop() {
    // A 4x4 grid with two cells removed that touch at one corner. Split at the pinch
    // vertex into its two fans, each fan is bounded by one edge of each hole, so the
    // border is one figure-eight loop (plus the outer loop).
    let mut m = shapes::grid(4, 4, 1.0);
    // Cells (1,1) and (2,2) are faces 2*(j*4+i) and +1.
    let drop = [2 * (4 + 1), 2 * (4 + 1) + 1, 2 * (2 * 4 + 2), 2 * (2 * 4 + 2) + 1];
    m.faces = m.faces.iter().enumerate().filter(|(k, _)| !drop.contains(k)).map(|(_, f)| *f).collect();
    let i = info(m);
    assert_eq!(i.boundary_edges, 16 + 8);
    assert_eq!(i.boundary_loops, 2);
    // The shared corner is a pinch: two fans.
    assert_eq!(i.non_manifold_vertices, 1);
    assert_eq!(i.components, 1);
}

#[test]
fn uv_cube_seams_do_not_open_borders() {
    let m = shapes::uv_cube();
    assert_eq!(m.uv.as_ref().unwrap().values.len(), 24);
    let i = info(m);
    assert_eq!((i.vertices, i.faces, i.boundary_edges), (8, 12, 0));
    assert!(i.has_uv && i.has_normals);
    assert_eq!(i.euler_characteristic, 2);
    // Outward orientation: the signed volume is +1.
    let m = shapes::uv_cube();
    let vol: f64 = m
        .faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|v| m.positions[v as usize]);
            (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                + a[2] * (b[0] * c[1] - b[1] * c[0]))
                / 6.0
        })
        .sum();
    assert!((vol - 1.0).abs() < 1e-12, "volume {vol}");
}

#[test]
fn demo_mesh_is_detailed_and_clean() {
    let m = shapes::demo();
    assert!(m.faces.len() >= 50_000);
    let i = info(m);
    assert_eq!((i.boundary_edges, i.non_manifold_edges, i.non_manifold_vertices), (0, 0, 0));
    assert_eq!((i.components, i.euler_characteristic, i.degenerate_faces), (1, 2, 0));
    // Real features: the radius varies by more than 10 % of the mean.
    let m = shapes::demo();
    let r: Vec<f64> = m.positions.iter().map(|p| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt()).collect();
    let (lo, hi) = r.iter().fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    assert!(hi - lo > 0.1, "radius range {lo}..{hi}");
    assert_eq!(shapes::demo(), shapes::demo(), "deterministic");
}

#[test]
fn clean_drops_repeated_and_duplicate_faces_and_keeps_zero_area() {
    let pos = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [2.0, 0.0, 0.0], [9.0, 9.0, 9.0]];
    let faces = vec![
        [0, 1, 2],
        [1, 1, 2], // repeated index
        [2, 1, 0], // duplicate (opposite orientation)
        [0, 1, 3], // zero area (collinear)
        [1, 2, 0], // duplicate (same set, rotated)
    ];
    let (m, r) = clean(Mesh::new(pos, faces)).unwrap();
    assert_eq!(m.faces, vec![[0, 1, 2], [0, 1, 3]]);
    assert_eq!((r.repeated_index_faces, r.duplicate_faces, r.degenerate_faces), (1, 2, 1));
    assert_eq!(r.unreferenced_vertices, 1);
}

#[test]
fn clean_keeps_attribute_streams_parallel() {
    let mut m = shapes::uv_cube();
    let f0 = m.faces[0];
    m.faces.push(f0);
    let uv = m.uv.as_mut().unwrap();
    let c0 = uv.corners[0];
    uv.corners.push(c0);
    let n = m.normals.as_mut().unwrap();
    let c0 = n.corners[0];
    n.corners.push(c0);
    let (m, r) = clean(m).unwrap();
    assert_eq!(r.duplicate_faces, 1);
    assert_eq!(m.faces.len(), 12);
    assert_eq!(m.uv.unwrap().corners.len(), 12);
}

#[test]
fn clean_rejects_bad_input_with_typed_errors() {
    let tri = || Mesh::new(vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], vec![[0, 1, 2]]);
    let mut m = tri();
    m.positions[1][2] = f64::NAN;
    assert!(matches!(clean(m), Err(MeshError::NonFinite { vertex: 1, .. })));
    let mut m = tri();
    m.positions[2][0] = f64::INFINITY;
    assert!(matches!(clean(m), Err(MeshError::NonFinite { vertex: 2, .. })));
    let mut m = tri();
    m.faces.push([0, 1, 7]);
    assert_eq!(clean(m), Err(MeshError::IndexOutOfRange { face: 1, index: 7, vertices: 3 }));
    let mut m = tri();
    m.faces = vec![[0, 0, 1]];
    assert_eq!(clean(m), Err(MeshError::Empty));
    assert_eq!(clean(Mesh::default()), Err(MeshError::Empty));
    let mut m = tri();
    m.uv = Some(Wedges { values: vec![[0.0, 0.0]], corners: vec![[0, 0, 1]] });
    assert!(matches!(clean(m), Err(MeshError::AttributeOutOfRange { stream: "uv", .. })));
}

#[test]
fn non_manifold_edge_is_counted() {
    // Three triangles sharing edge 0-1.
    let pos = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]];
    let faces = vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]];
    let i = info(Mesh::new(pos, faces));
    assert_eq!(i.non_manifold_edges, 1);
    assert_eq!(i.boundary_edges, 6);
    assert_eq!(i.components, 1);
}

#[test]
fn vertex_face_csr_is_complete() {
    let m = shapes::torus(1.0, 0.3, 8, 6);
    let t = Topology::new(&m);
    for (f, face) in m.faces.iter().enumerate() {
        for &v in face {
            assert!(t.faces_of(v).contains(&(f as u32)));
        }
    }
    assert_eq!(t.vf_faces.len(), 3 * m.faces.len());
    assert_eq!(t.edges.len(), 3 * m.faces.len() / 2);
}
