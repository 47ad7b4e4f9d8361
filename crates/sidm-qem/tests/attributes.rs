//! Issue 6: attribute-aware decimation. UV / normal wedges and materials travel through the
//! collapses; seams are never torn; UVs stay in their charts with bounded stretch.
//!
//! Checks, all independent of the decimator's own bookkeeping (by value on the meshes):
//! * seams: an edge is a seam edge when its two faces carry different keys (UV value,
//!   normal value, material) at one of its ends; a seam vertex is an end of a seam edge or
//!   a vertex with more than one key. Every output seam edge must join two vertices that
//!   were seam vertices of the input (through `vertex_birth`).
//! * charts: faces connected across non-seam edges; every output corner's UV lies in the
//!   UV bounding box of the input chart of its face (`face_birth`).
//! * stretch: per output face, `r = (area₃D / area_UV) / (Σ area₃D / Σ area_UV of the
//!   input)`; median and 95th percentile of `max(r, 1/r)`, and the fraction of faces whose
//!   UV orientation differs from their input face's (flipped).

mod common;

use sidm_mesh::{shapes, Materials, Mesh, Wedges};
use sidm_qem::{decimate, DecimateOptions, Decimated, Decimator, QemError, TargetOnly};
use std::collections::HashMap;

/// The attribute key of corner `k` of face `f`, by value (-0 and 0 equal).
fn key(m: &Mesh, f: usize, k: usize) -> Vec<u64> {
    let mut out = Vec::new();
    if let Some(w) = &m.uv {
        out.extend(w.corner(f, k).map(|x| (x + 0.0).to_bits()));
    }
    if let Some(w) = &m.normals {
        out.extend(w.corner(f, k).map(|x| (x + 0.0).to_bits()));
    }
    if let Some(mm) = &m.materials {
        out.push(mm.face[f] as u64);
    }
    out
}

/// Undirected edge -> (face, slot of the smaller end, slot of the larger end).
type EdgeFaces = HashMap<(u32, u32), Vec<(usize, usize, usize)>>;

fn edge_faces(m: &Mesh) -> EdgeFaces {
    let mut e = EdgeFaces::new();
    for (f, t) in m.faces.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let (ka, kb) = if a < b { (k, (k + 1) % 3) } else { ((k + 1) % 3, k) };
            e.entry((a.min(b), a.max(b))).or_default().push((f, ka, kb));
        }
    }
    e
}

struct Seams {
    edges: Vec<(u32, u32)>,
    vertex: Vec<bool>,
}

fn seams(m: &Mesh) -> Seams {
    let mut vertex = vec![false; m.positions.len()];
    let mut keys: Vec<Vec<Vec<u64>>> = vec![Vec::new(); m.positions.len()];
    for (f, t) in m.faces.iter().enumerate() {
        for k in 0..3 {
            let kk = key(m, f, k);
            let ks = &mut keys[t[k] as usize];
            if !ks.contains(&kk) {
                ks.push(kk);
            }
        }
    }
    for (v, ks) in keys.iter().enumerate() {
        vertex[v] = ks.len() > 1;
    }
    let mut edges = Vec::new();
    for (&(a, b), fs) in &edge_faces(m) {
        if fs.len() == 2 {
            let (f0, f1) = (fs[0], fs[1]);
            if key(m, f0.0, f0.1) != key(m, f1.0, f1.1) || key(m, f0.0, f0.2) != key(m, f1.0, f1.2) {
                edges.push((a, b));
                vertex[a as usize] = true;
                vertex[b as usize] = true;
            }
        }
    }
    edges.sort_unstable();
    Seams { edges, vertex }
}

/// Chart id per face: faces joined across non-seam edges.
fn charts(m: &Mesh) -> Vec<usize> {
    let mut parent: Vec<usize> = (0..m.faces.len()).collect();
    fn find(p: &mut [usize], x: usize) -> usize {
        let mut r = x;
        while p[r] != r {
            r = p[r];
        }
        p[x] = r;
        r
    }
    for fs in edge_faces(m).values() {
        if fs.len() == 2 {
            let (f0, f1) = (fs[0], fs[1]);
            if key(m, f0.0, f0.1) == key(m, f1.0, f1.1) && key(m, f0.0, f0.2) == key(m, f1.0, f1.2) {
                let (a, b) = (find(&mut parent, f0.0), find(&mut parent, f1.0));
                parent[a] = b;
            }
        }
    }
    (0..m.faces.len()).map(|f| find(&mut parent, f)).collect()
}

fn area3(m: &Mesh, f: usize) -> f64 {
    let p = m.faces[f].map(|v| m.positions[v as usize]);
    let e1 = [p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]];
    let e2 = [p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]];
    let c = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]];
    0.5 * (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt()
}

fn area_uv(m: &Mesh, f: usize) -> f64 {
    let w = m.uv.as_ref().unwrap();
    let (a, b, c) = (w.corner(f, 0), w.corner(f, 1), w.corner(f, 2));
    0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]))
}

#[derive(Debug)]
struct Stretch {
    median: f64,
    p95: f64,
    flipped: f64,
}

fn stretch(input: &Mesh, out: &Decimated) -> Stretch {
    let m = &out.mesh;
    let s3: f64 = (0..input.faces.len()).map(|f| area3(input, f)).sum();
    let suv: f64 = (0..input.faces.len()).map(|f| area_uv(input, f).abs()).sum();
    let global = s3 / suv;
    let mut r = Vec::new();
    let mut flipped = 0usize;
    for f in 0..m.faces.len() {
        let (a3, auv) = (area3(m, f), area_uv(m, f));
        let a_in = area_uv(input, out.face_birth[f] as usize);
        if auv == 0.0 || a_in == 0.0 || (auv > 0.0) != (a_in > 0.0) {
            flipped += 1;
            continue;
        }
        let x = (a3 / auv.abs()) / global;
        r.push(x.max(1.0 / x));
    }
    r.sort_by(f64::total_cmp);
    let q = |p: f64| r[((r.len() - 1) as f64 * p) as usize];
    Stretch { median: q(0.5), p95: q(0.95), flipped: flipped as f64 / m.faces.len() as f64 }
}

/// Every output seam edge joins input seam vertices; every output UV lies in its chart's
/// box. Returns (output seam edges, input seam edges).
fn check_seams_and_charts(name: &str, input: &Mesh, out: &Decimated) -> (usize, usize) {
    let si = seams(input);
    let so = seams(&out.mesh);
    for &(a, b) in &so.edges {
        let (ia, ib) = (out.vertex_birth[a as usize], out.vertex_birth[b as usize]);
        assert!(
            si.vertex[ia as usize] && si.vertex[ib as usize],
            "{name}: output seam edge {a}-{b} (input {ia}-{ib}) leaves the input seams"
        );
    }
    if let Some(uv) = &input.uv {
        let chart = charts(input);
        let mut bbox: HashMap<usize, [f64; 4]> = HashMap::new();
        for (f, &ch) in chart.iter().enumerate() {
            let b = bbox.entry(ch).or_insert([f64::MAX, f64::MAX, f64::MIN, f64::MIN]);
            for k in 0..3 {
                let x = uv.corner(f, k);
                *b = [b[0].min(x[0]), b[1].min(x[1]), b[2].max(x[0]), b[3].max(x[1])];
            }
        }
        let ouv = out.mesh.uv.as_ref().unwrap();
        for f in 0..out.mesh.faces.len() {
            let b = bbox[&chart[out.face_birth[f] as usize]];
            for k in 0..3 {
                let x = ouv.corner(f, k);
                let eps = 1e-12;
                assert!(
                    x[0] >= b[0] - eps && x[0] <= b[2] + eps && x[1] >= b[1] - eps && x[1] <= b[3] + eps,
                    "{name}: output face {f} corner {k} uv {x:?} outside its chart box {b:?}"
                );
            }
        }
    }
    (so.edges.len(), si.edges.len())
}

fn check_streams(input: &Mesh, out: &Decimated) {
    let m = &out.mesh;
    assert_eq!(m.uv.is_some(), input.uv.is_some());
    assert_eq!(m.normals.is_some(), input.normals.is_some());
    for w in [m.uv.as_ref().map(|w| (&w.corners, w.values.len()))]
        .into_iter()
        .chain([m.normals.as_ref().map(|w| (&w.corners, w.values.len()))])
        .flatten()
    {
        assert_eq!(w.0.len(), m.faces.len());
        assert!(w.0.iter().flatten().all(|&i| (i as usize) < w.1));
        // Compacted: every value used.
        let mut used = vec![false; w.1];
        w.0.iter().flatten().for_each(|&i| used[i as usize] = true);
        assert!(used.iter().all(|&u| u), "unused wedge values");
    }
    if let Some(n) = &m.normals {
        for v in &n.values {
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            assert!((l - 1.0).abs() < 1e-9, "normal not unit: {v:?}");
        }
    }
}

/// Decimate a shared mesh to 10 % and run every check; prints the numbers. Bounds, relative
/// to the input's own stretch (measured at 10 %, default options: median 0.92–1.05×,
/// 95th percentile 0.74–1.13×, flipped ≤ the input's zero-UV-area share): median ≤
/// `max_median`×, p95 ≤ `max_p95`×, flipped ≤ input + `max_flipped`.
fn shared(name: &str, max_median: f64, max_p95: f64, max_flipped: f64) {
    let Some(input) = common::shared_mesh_with_attributes(name) else { return };
    assert!(input.uv.is_some(), "{name}: no UVs read");
    let out = decimate(&input, &DecimateOptions { ratio: 0.1, ..Default::default() }).unwrap();
    check_streams(&input, &out);
    let (seam_out, seam_in) = check_seams_and_charts(name, &input, &out);
    let si = stretch(
        &input,
        &Decimated {
            mesh: input.clone(),
            vertex_birth: vec![],
            face_birth: (0..input.faces.len() as u32).collect(),
            stats: out.stats.clone(),
        },
    );
    let so = stretch(&input, &out);
    let r = out.stats.rejections;
    eprintln!(
        "{name}: {} -> {} faces (target {}), seam edges {seam_in} -> {seam_out}; stretch input {si:?}, \
         output {so:?}; rejections link {} turn {} quality {} seam {}",
        input.faces.len(),
        out.mesh.faces.len(),
        out.stats.target_faces,
        r.link,
        r.normal_turn,
        r.quality,
        r.seam
    );
    assert!(
        so.median <= max_median * si.median
            && so.p95 <= max_p95 * si.p95
            && so.flipped <= si.flipped + max_flipped,
        "{name}: {so:?} against the input's {si:?}"
    );
}

#[test]
fn issue_6_human_neutral_keeps_seams_and_charts() {
    shared("human_neutral.obj", 1.15, 1.3, 0.005);
}

#[test]
fn issue_6_sheen_cloth_keeps_seams_and_charts() {
    shared("sheen_cloth.obj", 1.15, 1.3, 0.005);
}

#[test]
fn issue_6_spot_keeps_seams_and_charts() {
    shared("spot.obj", 1.15, 1.3, 0.005);
}

/// Midpoint subdivision keeping per-corner attributes (a mid-edge corner takes the mean of
/// its face's two corner values, so seams stay seams).
fn subdivide(m: &Mesh) -> Mesh {
    let mut pos = m.positions.clone();
    let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
    let mut faces = Vec::new();
    let (mut uv, mut nor) = (Wedges::<2>::default(), Wedges::<3>::default());
    let mut mat = Vec::new();
    for (f, t) in m.faces.iter().enumerate() {
        let mut e = [0u32; 3];
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            e[k] = *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let (pa, pb) = (pos[a as usize], pos[b as usize]);
                pos.push([0.5 * (pa[0] + pb[0]), 0.5 * (pa[1] + pb[1]), 0.5 * (pa[2] + pb[2])]);
                (pos.len() - 1) as u32
            });
        }
        // Corner values: 0..3 the face's corners, 3..6 the mids of edges k -> k+1.
        let sub = [[0, 3, 5], [3, 1, 4], [5, 4, 2], [3, 4, 5]];
        let vid = [t[0], t[1], t[2], e[0], e[1], e[2]];
        fn six<const N: usize>(w: &Wedges<N>, f: usize) -> [[f64; N]; 6] {
            let c = [w.corner(f, 0), w.corner(f, 1), w.corner(f, 2)];
            let avg = |a: [f64; N], b: [f64; N]| std::array::from_fn(|i| 0.5 * (a[i] + b[i]));
            [c[0], c[1], c[2], avg(c[0], c[1]), avg(c[1], c[2]), avg(c[2], c[0])]
        }
        for s in sub {
            faces.push(s.map(|i| vid[i]));
            if let Some(w) = &m.uv {
                let v = six(w, f);
                let base = uv.values.len() as u32;
                uv.values.extend(s.map(|i| v[i]));
                uv.corners.push([base, base + 1, base + 2]);
            }
            if let Some(w) = &m.normals {
                let v = six(w, f);
                let base = nor.values.len() as u32;
                nor.values.extend(s.map(|i| v[i]));
                nor.corners.push([base, base + 1, base + 2]);
            }
            if let Some(mm) = &m.materials {
                mat.push(mm.face[f]);
            }
        }
    }
    Mesh {
        positions: pos,
        faces,
        uv: m.uv.as_ref().map(|_| uv),
        normals: m.normals.as_ref().map(|_| nor),
        materials: m.materials.as_ref().map(|mm| Materials { face: mat, ..mm.clone() }),
        ..Default::default()
    }
}

#[test]
fn issue_6_uv_cube_keeps_its_edges_corners_and_charts() {
    let mut input = shapes::uv_cube();
    for _ in 0..3 {
        input = subdivide(&input);
    }
    let out = decimate(&input, &DecimateOptions { ratio: 0.1, ..Default::default() }).unwrap();
    check_streams(&input, &out);
    check_seams_and_charts("uv_cube", &input, &out);
    // The 8 cube corners (3 keys each) never move; all vertices stay on the cube's sides
    // (faces are flat), and seam vertices on its edges.
    for v in 0..8u32 {
        let i = out.vertex_birth.iter().position(|&b| b == v).expect("cube corner removed");
        assert_eq!(out.mesh.positions[i], input.positions[v as usize]);
    }
    let so = seams(&out.mesh);
    for (i, p) in out.mesh.positions.iter().enumerate() {
        let on_side = p.iter().filter(|x| (x.abs() - 0.5).abs() < 1e-12).count();
        assert!(on_side >= 1, "vertex {i} left the cube: {p:?}");
        if so.vertex[i] {
            assert!(on_side >= 2, "seam vertex {i} left a cube edge: {p:?}");
        }
    }
    // Flat sides with affine UVs: the charts are not distorted.
    let s = stretch(&input, &out);
    eprintln!(
        "uv_cube (768 faces): -> {} faces, stretch {s:?}, {:?}",
        out.mesh.faces.len(),
        out.stats.rejections
    );
    assert!(s.flipped == 0.0 && s.p95 < 1.0 + 1e-9, "{s:?}");
    assert!(out.mesh.faces.len() < input.faces.len() / 4, "{} faces", out.mesh.faces.len());
}

/// A grid split into material 0 (x < 0.5) and 1 (x > 0.5), over a height field so that
/// collapses have real costs.
fn material_grid() -> Mesh {
    let mut m = shapes::height_field(24, 24, 1.0, |x, y| 0.05 * (7.0 * x).sin() * (5.0 * y).cos());
    let face = m
        .faces
        .iter()
        .map(|t| {
            let cx: f64 = t.iter().map(|&v| m.positions[v as usize][0]).sum::<f64>() / 3.0;
            u32::from(cx > 0.5)
        })
        .collect();
    m.materials = Some(Materials { names: vec!["left".into(), "right".into()], face, ..Default::default() });
    m
}

#[test]
fn issue_6_material_split_stays_a_straight_line() {
    let input = material_grid();
    let out = decimate(&input, &DecimateOptions { ratio: 0.1, ..Default::default() }).unwrap();
    let m = &out.mesh;
    let mats = m.materials.as_ref().expect("materials kept");
    assert_eq!(mats.names, ["left", "right"]);
    assert_eq!(mats.face.len(), m.faces.len());
    check_seams_and_charts("material grid", &input, &out);
    let mut split = 0;
    for (&(a, b), fs) in &edge_faces(m) {
        if fs.len() == 2 && mats.face[fs[0].0] != mats.face[fs[1].0] {
            split += 1;
            for v in [a, b] {
                let x = m.positions[v as usize][0];
                assert!((x - 0.5).abs() < 1e-12, "split vertex {v} off the line: x = {x}");
            }
        }
    }
    // The line runs from y = 0 to y = 1 without a gap: its edges' y extents sum to 1.
    let len: f64 = edge_faces(m)
        .iter()
        .filter(|(_, fs)| fs.len() == 2 && mats.face[fs[0].0] != mats.face[fs[1].0])
        .map(|(&(a, b), _)| (m.positions[a as usize][1] - m.positions[b as usize][1]).abs())
        .sum();
    assert!((len - 1.0).abs() < 1e-9, "split line length {len}");
    eprintln!(
        "material grid: {} -> {} faces, split edges 24 -> {split}, {:?}",
        input.faces.len(),
        m.faces.len(),
        out.stats.rejections
    );
    assert!(split < 24, "the split line was not simplified");
    assert!(out.stats.reached_target);
}

#[test]
fn issue_6_clone_and_replay_carry_attributes() {
    let mut input = subdivide(&subdivide(&shapes::uv_cube()));
    input.materials = Some(Materials {
        names: vec!["a".into(), "b".into()],
        face: (0..input.faces.len()).map(|f| (f / 64 % 2) as u32).collect(),
        ..Default::default()
    });
    let opts = DecimateOptions { ratio: 0.3, record_collapses: true, ..Default::default() };
    let mut d = Decimator::new(&input, &opts).unwrap();
    let snapshot = d.clone();
    d.run(&mut TargetOnly);
    let mut r = snapshot.clone();
    r.replay(d.records()).unwrap();
    let (a, b) = (d.to_decimated(), r.to_decimated());
    assert_eq!(a.mesh, b.mesh);
    assert!(a.mesh.uv.is_some() && a.mesh.normals.is_some() && a.mesh.materials.is_some());
    assert!(a.mesh.faces.len() < input.faces.len());
}

#[test]
fn issue_6_attribute_weight_leaves_plain_meshes_alone() {
    let m = shapes::height_field(16, 16, 1.0, |x, y| (3.0 * x).sin() * y);
    let a =
        decimate(&m, &DecimateOptions { ratio: 0.2, attribute_weight: 0.0, ..Default::default() }).unwrap();
    let b =
        decimate(&m, &DecimateOptions { ratio: 0.2, attribute_weight: 10.0, ..Default::default() }).unwrap();
    assert_eq!((&a.mesh, &a.vertex_birth, &a.face_birth), (&b.mesh, &b.vertex_birth, &b.face_birth));
    assert!(a.mesh.uv.is_none() && a.mesh.normals.is_none() && a.mesh.materials.is_none());
    assert_eq!(a.stats.rejections.seam, 0);
}

#[test]
fn issue_6_attribute_weight_zero_still_keeps_seams() {
    let input = subdivide(&subdivide(&subdivide(&shapes::uv_cube())));
    let out = decimate(&input, &DecimateOptions { ratio: 0.1, attribute_weight: 0.0, ..Default::default() })
        .unwrap();
    check_seams_and_charts("uv_cube weight 0", &input, &out);
}

#[test]
fn issue_6_bad_attribute_streams_are_errors() {
    let mut m = shapes::uv_cube();
    m.uv.as_mut().unwrap().corners.pop();
    assert!(matches!(decimate(&m, &DecimateOptions::default()), Err(QemError::BadAttribute { .. })));
    let mut m = shapes::uv_cube();
    m.normals.as_mut().unwrap().values[0][0] = f64::NAN;
    assert!(matches!(decimate(&m, &DecimateOptions::default()), Err(QemError::BadAttribute { .. })));
    let mut m = shapes::uv_cube();
    m.materials = Some(Materials { names: vec!["x".into()], face: vec![0; 3], ..Default::default() });
    assert!(matches!(decimate(&m, &DecimateOptions::default()), Err(QemError::BadAttribute { .. })));
    let o = DecimateOptions { attribute_weight: -1.0, ..Default::default() };
    assert!(matches!(decimate(&shapes::uv_cube(), &o), Err(QemError::BadOption { .. })));
}
