//! Issue 19: normals as a soft attribute, creases kept, and `Mesh::groups` / `Mesh::extra`
//! (colours, tangents, skin joints and weights) carried through collapses, on procedural
//! meshes. Checks are by value on the meshes, independent of the decimator's bookkeeping.

use sidm_mesh::{shapes, Attribute, Encoding, Groups, Mesh, Semantic, Wedges};
use sidm_qem::{decimate, DecimateOptions};

fn face_normal(m: &Mesh, t: [u32; 3]) -> [f64; 3] {
    let [a, b, c] = t.map(|v| m.positions[v as usize]);
    let (e1, e2) = ([b[0] - a[0], b[1] - a[1], b[2] - a[2]], [c[0] - a[0], c[1] - a[1], c[2] - a[2]]);
    let n = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]];
    let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    n.map(|x| x / l)
}

/// `mesh` with flat shading: every face its own normal value.
fn flat_shaded(mut mesh: Mesh) -> Mesh {
    let values: Vec<[f64; 3]> = mesh.faces.iter().map(|&t| face_normal(&mesh, t)).collect();
    let corners = (0..mesh.faces.len() as u32).map(|f| [f; 3]).collect();
    mesh.normals = Some(Wedges { values, corners });
    mesh
}

#[test]
fn issue_19_a_flat_shaded_sphere_reduces_like_a_smooth_one() {
    // icosphere(3): 1280 faces, dihedral angles ~10°: every normal split is soft.
    let sphere = flat_shaded(shapes::icosphere(3, 1.0));
    let opts = DecimateOptions { ratio: 0.2, ..Default::default() };
    let out = decimate(&sphere, &opts).unwrap();
    assert!(out.stats.reached_target, "{:?}", out.stats);
    let n = out.mesh.normals.as_ref().expect("normals carried");
    assert_eq!(n.corners.len(), out.mesh.faces.len());
    for v in &n.values {
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        assert!((l - 1.0).abs() < 1e-9, "normal not unit: {v:?}");
    }
    // Every corner's normal still points outwards, within 45° of its face's.
    for (f, &t) in out.mesh.faces.iter().enumerate() {
        let fnrm = face_normal(&out.mesh, t);
        for k in 0..3 {
            let c = n.corner(f, k);
            let cos = c[0] * fnrm[0] + c[1] * fnrm[1] + c[2] * fnrm[2];
            assert!(cos > 0.7, "face {f} corner {k}: cos {cos}");
        }
    }
    // With every split a crease (the issue-6 behaviour) the sphere does not reduce at all.
    let hard = DecimateOptions { crease_angle_deg: 0.0, ..opts };
    assert_eq!(decimate(&sphere, &hard).unwrap().mesh.faces.len(), sphere.faces.len());
}

#[test]
fn issue_19_a_cube_keeps_its_creases() {
    // A cube whose sides are 8x8 grids (no UVs): only the normals mark its 90° edges.
    let mut cube = shapes::uv_cube();
    cube.uv = None;
    let cube = subdivided_cube(&cube, 3);
    let out = decimate(&cube, &DecimateOptions { ratio: 0.1, ..Default::default() }).unwrap();
    // Every output vertex on the cube's surface, corners kept, and each face's corner
    // normals equal to its side's normal (creases not smoothed).
    for p in &out.mesh.positions {
        assert!(p.iter().any(|x| (x.abs() - 0.5).abs() < 1e-12), "vertex left the cube: {p:?}");
    }
    for v in 0..8 {
        assert!(out.mesh.positions.contains(&cube.positions[v]), "cube corner {v} removed");
    }
    let n = out.mesh.normals.as_ref().unwrap();
    for (f, &t) in out.mesh.faces.iter().enumerate() {
        let fnrm = face_normal(&out.mesh, t);
        for k in 0..3 {
            let c = n.corner(f, k);
            let d = (0..3).map(|i| (c[i] - fnrm[i]).abs()).fold(0.0, f64::max);
            assert!(d < 1e-9, "face {f} corner {k}: {c:?} vs face {fnrm:?}");
        }
    }
    assert!(out.mesh.faces.len() < cube.faces.len() / 4, "{} faces", out.mesh.faces.len());
}

/// Midpoint subdivision `levels` times, keeping per-corner normals and UVs by face.
fn subdivided_cube(m: &Mesh, levels: u32) -> Mesh {
    let mut m = m.clone();
    for _ in 0..levels {
        let mut pos = m.positions.clone();
        let mut mid = std::collections::HashMap::new();
        let mut faces = Vec::new();
        let mut corners = Vec::new();
        let nw = m.normals.as_ref().unwrap();
        for (f, t) in m.faces.iter().enumerate() {
            let e = [0, 1, 2].map(|k| {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                    let (pa, pb) = (pos[a as usize], pos[b as usize]);
                    pos.push([0, 1, 2].map(|i: usize| 0.5 * (pa[i] + pb[i])));
                    (pos.len() - 1) as u32
                })
            });
            for s in [[t[0], e[0], e[2]], [e[0], t[1], e[1]], [e[2], e[1], t[2]], [e[0], e[1], e[2]]] {
                faces.push(s);
                corners.push(nw.corners[f]);
            }
        }
        let values = nw.values.clone();
        m = Mesh { positions: pos, faces, normals: Some(Wedges { values, corners }), ..Default::default() };
    }
    m
}

/// A subdivided cube with one RGBA colour per side, one group per pair of sides and a
/// tangent along each side.
fn colour_cube() -> Mesh {
    let mut cube = shapes::uv_cube();
    cube.uv = None;
    let mut m = subdivided_cube(&cube, 2);
    let side = |f: usize| m.normals.as_ref().unwrap().corners[f][0] as usize;
    let sides: Vec<usize> = (0..m.faces.len()).map(side).collect();
    let colours: Vec<f64> = (0..6).flat_map(|s| [s as f64 / 5.0, 1.0 - s as f64 / 5.0, 0.5, 1.0]).collect();
    let tangents: Vec<f64> = (0..6)
        .flat_map(|s| {
            let n = m.normals.as_ref().unwrap().values[s];
            let t = if n[0].abs() > 0.5 { [0.0, 1.0, 0.0] } else { [1.0, 0.0, 0.0] };
            [t[0], t[1], t[2], if s % 2 == 0 { 1.0 } else { -1.0 }]
        })
        .collect();
    let corners: Vec<[u32; 3]> = sides.iter().map(|&s| [s as u32; 3]).collect();
    m.extra = vec![
        Attribute {
            semantic: Semantic::Color(0),
            encoding: Encoding::U8Norm,
            dim: 4,
            values: colours,
            corners: corners.clone(),
        },
        Attribute { semantic: Semantic::Tangent, encoding: Encoding::F32, dim: 4, values: tangents, corners },
    ];
    m.groups = Some(Groups {
        names: vec!["a".into(), "b".into(), "c".into()],
        face: sides.iter().map(|&s| (s / 2) as u32).collect(),
    });
    m
}

#[test]
fn issue_19_colours_tangents_and_groups_travel_with_their_faces() {
    let input = colour_cube();
    let out = decimate(&input, &DecimateOptions { ratio: 0.2, ..Default::default() }).unwrap();
    let m = &out.mesh;
    assert!(m.faces.len() < input.faces.len() / 3, "{} faces", m.faces.len());
    assert_eq!(m.extra.len(), 2);
    let (col, tan) = (&m.extra[0], &m.extra[1]);
    assert_eq!((col.semantic.clone(), col.encoding, col.dim), (Semantic::Color(0), Encoding::U8Norm, 4));
    assert_eq!((tan.semantic.clone(), tan.dim), (Semantic::Tangent, 4));
    let g = m.groups.as_ref().expect("groups kept");
    assert_eq!(g.names, ["a", "b", "c"]);
    for f in 0..m.faces.len() {
        let b = out.face_birth[f] as usize;
        let side = input.normals.as_ref().unwrap().corners[b][0] as usize;
        assert_eq!(g.face[f], (side / 2) as u32);
        for k in 0..3 {
            // A side's colour and tangent are constant: every corner keeps them exactly.
            assert_eq!(col.corner(f, k), input.extra[0].value(side), "face {f} corner {k}");
            assert_eq!(tan.corner(f, k), input.extra[1].value(side), "face {f} corner {k}");
        }
    }
    // Compacted: every stored value used.
    for a in &m.extra {
        let mut used = vec![false; a.len()];
        a.corners.iter().flatten().for_each(|&i| used[i as usize] = true);
        assert!(used.iter().all(|&u| u), "{:?}: unused values", a.semantic);
    }
}

/// A height-field strip along x in [0, 1] skinned to two bones: joint 0 left of x = 0.4,
/// joint 1 right of x = 0.6, blended linearly in between.
fn skinned_strip() -> Mesh {
    let mut m = shapes::height_field(40, 4, 1.0, |x, y| 0.02 * (9.0 * x).sin() * (3.0 * y).cos());
    for p in &mut m.positions {
        p[1] *= 0.25;
    }
    let mut joints = Vec::new();
    let mut weights = Vec::new();
    for p in &m.positions {
        let w1 = ((p[0] - 0.4) / 0.2).clamp(0.0, 1.0);
        joints.extend([0.0, 1.0, 0.0, 0.0]);
        weights.extend([1.0 - w1, w1, 0.0, 0.0]);
    }
    let corners = m.faces.clone();
    m.extra = vec![
        Attribute {
            semantic: Semantic::Joints(0),
            encoding: Encoding::U8,
            dim: 4,
            values: joints,
            corners: corners.clone(),
        },
        Attribute {
            semantic: Semantic::Weights(0),
            encoding: Encoding::F32,
            dim: 4,
            values: weights,
            corners,
        },
    ];
    m
}

fn dominant(joints: &[f64], weights: &[f64]) -> f64 {
    let mut best = (f64::NEG_INFINITY, f64::INFINITY);
    for i in 0..4 {
        if weights[i] > best.0 || (weights[i] == best.0 && joints[i] < best.1) {
            best = (weights[i], joints[i]);
        }
    }
    best.1
}

#[test]
fn issue_19_a_skinned_strip_never_mixes_dominant_bones() {
    let input = skinned_strip();
    let out = decimate(&input, &DecimateOptions { ratio: 0.15, ..Default::default() }).unwrap();
    let m = &out.mesh;
    assert!(m.faces.len() < input.faces.len() / 3, "{} faces", m.faces.len());
    let (j, w) = (&m.extra[0], &m.extra[1]);
    assert_eq!((j.semantic.clone(), j.encoding), (Semantic::Joints(0), Encoding::U8));
    for (f, t) in m.faces.iter().enumerate() {
        for (k, &v) in t.iter().enumerate() {
            let (jo, wo) = (j.corner(f, k), w.corner(f, k));
            assert!((wo.iter().sum::<f64>() - 1.0).abs() < 1e-9, "weights {wo:?}");
            assert!(jo.iter().all(|x| x.fract() == 0.0 && *x >= 0.0), "joints {jo:?}");
            let b = out.vertex_birth[v as usize] as usize;
            let (js, ws) = (input.extra[0].value(b), input.extra[1].value(b));
            assert_eq!(dominant(jo, wo), dominant(js, ws), "vertex {b} at x = {}", input.positions[b][0]);
        }
    }
    assert!(out.stats.rejections.skin > 0, "the strip's blend region never tested the rule");
}
