//! Shared fixtures and independent checks for the decimator tests.
#![allow(dead_code)]

use sidm_mesh::Mesh;
use std::collections::HashMap;

/// Load `../shared/meshes/NAME` (positions and faces, fan-triangulated) and clean it;
/// `None` (with a message) when the file is absent.
pub fn shared_mesh(name: &str) -> Option<Mesh> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/meshes/").to_string() + name;
    obj_file(&path)
}

/// Load an OBJ file (positions and faces) and clean it; `None` when absent.
pub fn obj_file(path: &str) -> Option<Mesh> {
    let Ok(text) = std::fs::read_to_string(path) else {
        eprintln!("skipping: {path} not found");
        return None;
    };
    let mut positions = Vec::new();
    let mut faces = Vec::new();
    for line in text.lines() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let p: Vec<f64> = it.take(3).map(|x| x.parse().unwrap()).collect();
                positions.push([p[0], p[1], p[2]]);
            }
            Some("f") => {
                let n = positions.len() as i64;
                let idx: Vec<u32> = it
                    .map(|s| {
                        let i: i64 = s.split('/').next().unwrap().parse().unwrap();
                        (if i < 0 { n + i } else { i - 1 }) as u32
                    })
                    .collect();
                for k in 1..idx.len() - 1 {
                    faces.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {}
        }
    }
    let (mesh, _) = sidm_mesh::clean(Mesh::new(positions, faces)).unwrap();
    Some(mesh)
}

/// Undirected edge -> number of faces using it.
pub fn edge_counts(mesh: &Mesh) -> HashMap<(u32, u32), usize> {
    let mut m = HashMap::new();
    for f in &mesh.faces {
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            *m.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    m
}

pub struct Topo {
    pub vertices: usize,
    pub edges: usize,
    pub faces: usize,
    pub border_edges: usize,
    pub non_manifold_edges: usize,
    pub border_loops: usize,
}

impl Topo {
    pub fn euler(&self) -> i64 {
        self.vertices as i64 - self.edges as i64 + self.faces as i64
    }
}

pub fn topo(mesh: &Mesh) -> Topo {
    let ec = edge_counts(mesh);
    let used = mesh.used_vertices().iter().filter(|&&u| u).count();
    let border: Vec<(u32, u32)> = ec.iter().filter(|(_, &c)| c == 1).map(|(&e, _)| e).collect();
    // Border loops: connected components of the border-edge graph.
    let mut parent: HashMap<u32, u32> = HashMap::new();
    fn find(p: &mut HashMap<u32, u32>, x: u32) -> u32 {
        let mut r = x;
        while p[&r] != r {
            r = p[&r];
        }
        p.insert(x, r);
        r
    }
    for &(a, b) in &border {
        parent.entry(a).or_insert(a);
        parent.entry(b).or_insert(b);
        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
        if ra != rb {
            parent.insert(ra, rb);
        }
    }
    let keys: Vec<u32> = parent.keys().copied().collect();
    let mut roots: Vec<u32> = keys.iter().map(|&k| find(&mut parent, k)).collect();
    roots.sort_unstable();
    roots.dedup();
    Topo {
        vertices: used,
        edges: ec.len(),
        faces: mesh.faces.len(),
        border_edges: border.len(),
        non_manifold_edges: ec.values().filter(|&&c| c > 2).count(),
        border_loops: roots.len(),
    }
}

pub fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub fn face_normal(mesh: &Mesh, f: [u32; 3]) -> [f64; 3] {
    let p = |i: u32| mesh.positions[i as usize];
    cross(sub(p(f[1]), p(f[0])), sub(p(f[2]), p(f[0])))
}

/// Output faces whose normal points against the input surface: the sum of the input's
/// area-weighted vertex normals at the faces' birth vertices.
pub fn flipped_faces(input: &Mesh, out: &sidm_qem::Decimated) -> usize {
    let mut vn = vec![[0.0; 3]; input.positions.len()];
    for &f in &input.faces {
        let n = face_normal(input, f);
        for v in f {
            for k in 0..3 {
                vn[v as usize][k] += n[k];
            }
        }
    }
    out.mesh
        .faces
        .iter()
        .filter(|&&f| {
            let n = face_normal(&out.mesh, f);
            let mut r = [0.0; 3];
            for v in f {
                let b = out.vertex_birth[v as usize] as usize;
                let m = dot(vn[b], vn[b]).sqrt().max(1e-300);
                for k in 0..3 {
                    r[k] += vn[b][k] / m;
                }
            }
            dot(n, r) < 0.0
        })
        .count()
}

/// Deterministic pseudo-random jitter of the vertices (so tests do not hinge on ties).
pub fn jitter(mesh: &mut Mesh, amount: f64) {
    let mut s = 0x9E37_79B9_7F4A_7C15u64;
    for p in &mut mesh.positions {
        for x in p.iter_mut() {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            *x += amount * ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
        }
    }
}

/// Output faces whose normal points against the normal of the input face with the nearest
/// centroid (uniform grid over the input centroids).
pub fn flipped_vs_nearest_face(input: &Mesh, out: &Mesh) -> usize {
    let centroid = |m: &Mesh, f: [u32; 3]| {
        let p = |k: usize| m.positions[f[k] as usize];
        [0, 1, 2].map(|i| (p(0)[i] + p(1)[i] + p(2)[i]) / 3.0)
    };
    let cin: Vec<[f64; 3]> = input.faces.iter().map(|&f| centroid(input, f)).collect();
    let b = input.bbox().unwrap();
    let cell = b.diagonal() / (input.faces.len() as f64).cbrt().max(1.0) / 2.0;
    let key = |p: [f64; 3]| [0, 1, 2].map(|i| ((p[i] - b.min[i]) / cell).floor() as i64);
    let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    for (i, &c) in cin.iter().enumerate() {
        grid.entry(key(c)).or_default().push(i as u32);
    }
    out.faces
        .iter()
        .filter(|&&f| {
            let c = centroid(out, f);
            let k = key(c);
            let mut best = (f64::INFINITY, 0u32);
            let mut r = 0i64;
            loop {
                for dx in -r..=r {
                    for dy in -r..=r {
                        for dz in -r..=r {
                            if dx.abs().max(dy.abs()).max(dz.abs()) != r {
                                continue;
                            }
                            if let Some(list) = grid.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                                for &i in list {
                                    let d = dot(sub(cin[i as usize], c), sub(cin[i as usize], c));
                                    if d < best.0 {
                                        best = (d, i);
                                    }
                                }
                            }
                        }
                    }
                }
                // Any closer centroid lies within the shells searched so far.
                if best.0.sqrt() <= r as f64 * cell || r > 64 {
                    break;
                }
                r += 1;
            }
            dot(face_normal(out, f), face_normal(input, input.faces[best.1 as usize])) < 0.0
        })
        .count()
}

/// Load `../shared/meshes/NAME` with its `vt` / `vn` streams (per-corner indices kept
/// apart from positions, fan-triangulated) and clean it; `None` when absent.
pub fn shared_mesh_with_attributes(name: &str) -> Option<Mesh> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/meshes/").to_string() + name;
    let Ok(text) = std::fs::read_to_string(&path) else {
        eprintln!("skipping: {path} not found");
        return None;
    };
    let (mut pos, mut vt, mut vn) = (Vec::new(), Vec::new(), Vec::new());
    let (mut faces, mut tc, mut nc) = (Vec::new(), Vec::new(), Vec::new());
    let num = |it: std::str::SplitWhitespace, n: usize| -> Vec<f64> {
        it.take(n).map(|x| x.parse().unwrap()).collect()
    };
    for line in text.lines() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let p = num(it, 3);
                pos.push([p[0], p[1], p[2]]);
            }
            Some("vt") => {
                let p = num(it, 2);
                vt.push([p[0], p[1]]);
            }
            Some("vn") => {
                let p = num(it, 3);
                vn.push([p[0], p[1], p[2]]);
            }
            Some("f") => {
                let idx = |s: Option<&str>, n: usize| -> u32 {
                    match s {
                        Some(s) if !s.is_empty() => {
                            let i: i64 = s.parse().unwrap();
                            (if i < 0 { n as i64 + i } else { i - 1 }) as u32
                        }
                        _ => u32::MAX,
                    }
                };
                let c: Vec<[u32; 3]> = it
                    .map(|s| {
                        let mut p = s.split('/');
                        [idx(p.next(), pos.len()), idx(p.next(), vt.len()), idx(p.next(), vn.len())]
                    })
                    .collect();
                for k in 1..c.len() - 1 {
                    let t = [c[0], c[k], c[k + 1]];
                    faces.push(t.map(|x| x[0]));
                    tc.push(t.map(|x| x[1]));
                    nc.push(t.map(|x| x[2]));
                }
            }
            _ => {}
        }
    }
    let full = |c: &Vec<[u32; 3]>| !c.is_empty() && c.iter().flatten().all(|&i| i != u32::MAX);
    let mut mesh = Mesh::new(pos, faces);
    if full(&tc) {
        mesh.uv = Some(sidm_mesh::Wedges { values: vt, corners: tc });
    }
    if full(&nc) {
        mesh.normals = Some(sidm_mesh::Wedges { values: vn, corners: nc });
    }
    let (mesh, _) = sidm_mesh::clean(mesh).unwrap();
    Some(mesh)
}

/// `mesh` with generated attributes, for the attribute path's speed (benches) and tests:
/// smooth area-weighted vertex normals, and a cube-map UV atlas (each face in the chart of
/// the dominant axis of its centroid's direction from the bounding-box centre, projected
/// on that cube side into a 3 x 2 atlas), so charts are large and seams run where the
/// charts meet.
pub fn with_generated_attributes(mesh: &Mesh) -> Mesh {
    let mut m = mesh.clone();
    let mut vn = vec![[0.0f64; 3]; m.positions.len()];
    for &f in &m.faces {
        let n = face_normal(&m, f);
        for v in f {
            for k in 0..3 {
                vn[v as usize][k] += n[k];
            }
        }
    }
    let normals: Vec<[f64; 3]> = vn
        .iter()
        .map(|n| {
            let l = dot(*n, *n).sqrt();
            if l > 0.0 {
                n.map(|x| x / l)
            } else {
                [0.0, 0.0, 1.0]
            }
        })
        .collect();
    m.normals = Some(sidm_mesh::Wedges { values: normals, corners: m.faces.clone() });
    let b = m.bbox().expect("faces");
    let (c, size) = (b.center(), b.diagonal());
    let mut values = Vec::with_capacity(3 * m.faces.len());
    let mut corners = Vec::with_capacity(m.faces.len());
    for &f in &m.faces {
        let p = f.map(|v| m.positions[v as usize]);
        let d = [0, 1, 2].map(|k| (p[0][k] + p[1][k] + p[2][k]) / 3.0 - c[k]);
        let axis = (0..3).max_by(|&i, &j| d[i].abs().total_cmp(&d[j].abs())).unwrap();
        let side = 2 * axis + usize::from(d[axis] < 0.0);
        let (u_axis, v_axis) = ((axis + 1) % 3, (axis + 2) % 3);
        let (u0, v0) = ((side % 3) as f64 / 3.0, (side / 3) as f64 / 2.0);
        let base = values.len() as u32;
        for q in p {
            let u = 0.5 + (q[u_axis] - c[u_axis]) / size;
            let v = 0.5 + (q[v_axis] - c[v_axis]) / size;
            values.push([u0 + u / 3.0, v0 + v / 2.0]);
        }
        corners.push([base, base + 1, base + 2]);
    }
    // Weld the UV values per position (one value per vertex and chart), as a file would.
    let mut index = HashMap::new();
    let mut welded = Vec::new();
    let corners = corners
        .iter()
        .zip(&m.faces)
        .map(|(c, t)| {
            [0, 1, 2].map(|k| {
                let x: [f64; 2] = values[c[k] as usize];
                *index.entry((t[k], x.map(f64::to_bits))).or_insert_with(|| {
                    welded.push(x);
                    (welded.len() - 1) as u32
                })
            })
        })
        .collect();
    m.uv = Some(sidm_mesh::Wedges { values: welded, corners });
    m
}
