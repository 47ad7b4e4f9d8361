//! Connectivity: vertex→face CSR, unique edges, borders, non-manifold elements, components.
//!
//! ```text
//! corners  <- (min(a,b), max(a,b), face) for the 3 edges of every face
//! sort corners                      (one O(F log F) pass; deterministic: keys are unique)
//! edges    <- runs of equal (a,b);  faces on edge = run length
//! border   <- edges with 1 face;    non-manifold edge <- edges with > 2 faces
//! loops    <- walk border half-edges, turning around the end vertex through its fan
//! fans(v)  <- faces around v grouped by shared edges; > 1 fan = non-manifold vertex
//! components <- union-find of faces over shared edges
//! ```

use crate::{CleanReport, Mesh};
use rayon::prelude::*;

/// Summary printed by `sidm info` (field names are the JSON contract of SPEC §6).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MeshInfo {
    pub vertices: usize,
    pub faces: usize,
    /// Vertices used by at least one face.
    pub used_vertices: usize,
    /// Unique undirected edges.
    pub edges: usize,
    /// Zero-area faces (kept, SPEC §1).
    pub degenerate_faces: usize,
    /// Faces dropped on load: repeated index + duplicates (see `clean`).
    pub dropped_faces: usize,
    pub repeated_index_faces: usize,
    pub duplicate_faces: usize,
    pub unreferenced_vertices: usize,
    pub boundary_edges: usize,
    pub boundary_loops: usize,
    pub non_manifold_edges: usize,
    pub non_manifold_vertices: usize,
    /// Face components connected through shared edges.
    pub components: usize,
    /// V_used − E + F.
    pub euler_characteristic: i64,
    pub bbox_min: [f64; 3],
    pub bbox_max: [f64; 3],
    pub diagonal: f64,
    pub has_uv: bool,
    pub has_normals: bool,
}

impl MeshInfo {
    /// Everything `sidm info` reports, for a mesh that went through [`crate::clean`].
    pub fn new(mesh: &Mesh, clean: &CleanReport) -> Self {
        let topo = Topology::new(mesh);
        let bbox = mesh.bbox();
        let used = mesh.used_vertices().iter().filter(|&&u| u).count();
        MeshInfo {
            vertices: mesh.positions.len(),
            faces: mesh.faces.len(),
            used_vertices: used,
            edges: topo.edges.len(),
            degenerate_faces: clean.degenerate_faces,
            dropped_faces: clean.repeated_index_faces + clean.duplicate_faces,
            repeated_index_faces: clean.repeated_index_faces,
            duplicate_faces: clean.duplicate_faces,
            unreferenced_vertices: mesh.positions.len() - used,
            boundary_edges: topo.boundary_edge_count(),
            boundary_loops: topo.boundary_loops(mesh).len(),
            non_manifold_edges: topo.non_manifold_edge_count(),
            non_manifold_vertices: topo.non_manifold_vertices(mesh).len(),
            components: topo.components().0,
            euler_characteristic: used as i64 - topo.edges.len() as i64 + mesh.faces.len() as i64,
            bbox_min: bbox.map_or([0.0; 3], |b| b.min),
            bbox_max: bbox.map_or([0.0; 3], |b| b.max),
            diagonal: bbox.map_or(0.0, |b| b.diagonal()),
            has_uv: mesh.uv.is_some(),
            has_normals: mesh.normals.is_some(),
        }
    }
}

/// Vertex → face CSR of the faces `keep` accepts, by counting sort: the faces around `v` are
/// `faces[offsets[v]..offsets[v + 1]]`, in increasing face order. Indices must be `< n`.
pub fn vertex_face_csr(n: usize, faces: &[[u32; 3]], keep: impl Fn(usize) -> bool) -> (Vec<u32>, Vec<u32>) {
    let kept = || faces.iter().enumerate().filter(|&(fi, _)| keep(fi));
    let mut offsets = vec![0u32; n + 1];
    for (_, f) in kept() {
        for &v in f {
            offsets[v as usize + 1] += 1;
        }
    }
    for i in 0..n {
        offsets[i + 1] += offsets[i];
    }
    let mut fill = offsets.clone();
    let mut ring = vec![0u32; offsets[n] as usize];
    for (fi, f) in kept() {
        for &v in f {
            ring[fill[v as usize] as usize] = fi as u32;
            fill[v as usize] += 1;
        }
    }
    (offsets, ring)
}

/// Connectivity of a mesh. Plain data: all fields are public and documented.
#[derive(Debug, Clone)]
pub struct Topology {
    /// Vertex→face CSR: the faces around `v` are `vf_faces[vf_offsets[v]..vf_offsets[v + 1]]`,
    /// in increasing face order. `vf_offsets.len() == positions.len() + 1`.
    pub vf_offsets: Vec<u32>,
    pub vf_faces: Vec<u32>,
    /// Unique undirected edges `[a, b]` with `a < b`, sorted.
    pub edges: Vec<[u32; 2]>,
    /// The faces on edge `e` are `edge_face_list[edge_offsets[e]..edge_offsets[e + 1]]`.
    pub edge_offsets: Vec<u32>,
    pub edge_face_list: Vec<u32>,
}

impl Topology {
    pub fn new(mesh: &Mesh) -> Self {
        let n = mesh.positions.len();
        let nf = mesh.faces.len();
        let (vf_offsets, vf_faces) = vertex_face_csr(n, &mesh.faces, |_| true);
        // Edges: sort (key, face) with key = (min << 32) | max.
        let mut corners: Vec<(u64, u32)> = Vec::with_capacity(3 * nf);
        for (fi, f) in mesh.faces.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                let key = ((a.min(b) as u64) << 32) | a.max(b) as u64;
                corners.push((key, fi as u32));
            }
        }
        corners.par_sort_unstable();
        let mut edges = Vec::with_capacity(corners.len() / 2 + 1);
        let mut edge_offsets = Vec::with_capacity(corners.len() / 2 + 2);
        let mut edge_face_list = Vec::with_capacity(corners.len());
        let mut last = u64::MAX;
        for &(key, f) in &corners {
            if key != last {
                edges.push([(key >> 32) as u32, key as u32]);
                edge_offsets.push(edge_face_list.len() as u32);
                last = key;
            }
            edge_face_list.push(f);
        }
        edge_offsets.push(edge_face_list.len() as u32);
        Topology { vf_offsets, vf_faces, edges, edge_offsets, edge_face_list }
    }

    /// Faces around vertex `v`.
    #[inline]
    pub fn faces_of(&self, v: u32) -> &[u32] {
        &self.vf_faces[self.vf_offsets[v as usize] as usize..self.vf_offsets[v as usize + 1] as usize]
    }

    /// Faces on edge index `e`.
    #[inline]
    pub fn edge_faces(&self, e: usize) -> &[u32] {
        &self.edge_face_list[self.edge_offsets[e] as usize..self.edge_offsets[e + 1] as usize]
    }

    /// Index of the undirected edge `{a, b}` in [`Topology::edges`], if it exists.
    pub fn find_edge(&self, a: u32, b: u32) -> Option<usize> {
        self.edges.binary_search(&[a.min(b), a.max(b)]).ok()
    }

    pub fn is_boundary_edge(&self, e: usize) -> bool {
        self.edge_offsets[e + 1] - self.edge_offsets[e] == 1
    }

    pub fn boundary_edge_count(&self) -> usize {
        (0..self.edges.len()).filter(|&e| self.is_boundary_edge(e)).count()
    }

    /// Edges with more than two faces.
    pub fn non_manifold_edge_count(&self) -> usize {
        (0..self.edges.len()).filter(|&e| self.edge_offsets[e + 1] - self.edge_offsets[e] > 2).count()
    }

    /// `is_boundary_vertex[v]`: `v` lies on a border edge.
    pub fn boundary_vertices(&self, n: usize) -> Vec<bool> {
        let mut b = vec![false; n];
        for (e, &[x, y]) in self.edges.iter().enumerate() {
            if self.is_boundary_edge(e) {
                b[x as usize] = true;
                b[y as usize] = true;
            }
        }
        b
    }

    /// Border loops as vertex cycles. A border half-edge a→b (as oriented in its face) is
    /// followed by the next border edge met when turning around `b` through its fan of
    /// faces, so two holes touching at one vertex stay two loops. A walk that cannot be
    /// continued (inconsistent orientation, non-manifold fan) ends the loop there.
    pub fn boundary_loops(&self, mesh: &Mesh) -> Vec<Vec<u32>> {
        let border: Vec<usize> = (0..self.edges.len()).filter(|&e| self.is_boundary_edge(e)).collect();
        let mut visited = vec![false; self.edges.len()];
        let mut loops = Vec::new();
        for &start in &border {
            if visited[start] {
                continue;
            }
            let mut lp = Vec::new();
            let mut e = start;
            // Orient the edge as its face does.
            let f = self.edge_faces(e)[0] as usize;
            let [x, y] = self.edges[e];
            let (mut from, mut to) = if follows(mesh.faces[f], x, y) { (x, y) } else { (y, x) };
            let mut face = f;
            loop {
                visited[e] = true;
                lp.push(from);
                match self.next_border(mesh, face, from, to) {
                    Some((ne, nface, nto)) if !visited[ne] => {
                        e = ne;
                        face = nface;
                        from = to;
                        to = nto;
                    }
                    _ => break,
                }
            }
            loops.push(lp);
        }
        loops
    }

    /// From border half-edge `from→to` of `face`, turn around `to` through its fan until
    /// the next border edge `to→next`; returns (edge, its face, next).
    fn next_border(&self, mesh: &Mesh, face: usize, from: u32, to: u32) -> Option<(usize, usize, u32)> {
        let mut f = face;
        let mut prev = from;
        for _ in 0..=self.faces_of(to).len() {
            let other = third(mesh.faces[f], prev, to)?;
            let e = self.find_edge(to, other)?;
            let fs = self.edge_faces(e);
            match fs.len() {
                1 => return Some((e, f, other)),
                2 => {
                    f = if fs[0] as usize == f { fs[1] } else { fs[0] } as usize;
                    prev = other;
                }
                _ => return None,
            }
        }
        None
    }

    /// Vertices whose faces form more than one fan (faces grouped by shared edges).
    pub fn non_manifold_vertices(&self, mesh: &Mesh) -> Vec<u32> {
        let n = mesh.positions.len();
        let flags: Vec<bool> =
            (0..n as u32).into_par_iter().with_min_len(1024).map(|v| self.fan_count(mesh, v) > 1).collect();
        flags.iter().enumerate().filter(|(_, &b)| b).map(|(v, _)| v as u32).collect()
    }

    /// Number of edge-connected fans of faces around `v` (0 for an unreferenced vertex).
    pub fn fan_count(&self, mesh: &Mesh, v: u32) -> usize {
        let fs = self.faces_of(v);
        if fs.len() <= 1 {
            return fs.len();
        }
        let mut parent: Vec<usize> = (0..fs.len()).collect();
        let mut spokes: Vec<(u32, usize)> = Vec::with_capacity(2 * fs.len());
        for (i, &f) in fs.iter().enumerate() {
            for &w in &mesh.faces[f as usize] {
                if w != v {
                    spokes.push((w, i));
                }
            }
        }
        spokes.sort_unstable();
        for pair in spokes.windows(2) {
            if pair[0].0 == pair[1].0 {
                union(&mut parent, pair[0].1, pair[1].1);
            }
        }
        (0..fs.len()).filter(|&i| find(&mut parent, i) == i).count()
    }

    /// Face components connected through shared edges: (count, label per face), labels
    /// numbered by first face.
    pub fn components(&self) -> (usize, Vec<u32>) {
        let nf = self.edge_face_list.iter().map(|&f| f as usize + 1).max().unwrap_or(0);
        let mut parent: Vec<usize> = (0..nf).collect();
        for e in 0..self.edges.len() {
            let fs = self.edge_faces(e);
            for w in fs.windows(2) {
                union(&mut parent, w[0] as usize, w[1] as usize);
            }
        }
        let mut label = vec![u32::MAX; nf];
        let mut root_label = vec![u32::MAX; nf];
        let mut count = 0u32;
        for (f, l) in label.iter_mut().enumerate() {
            let r = find(&mut parent, f);
            if root_label[r] == u32::MAX {
                root_label[r] = count;
                count += 1;
            }
            *l = root_label[r];
        }
        (count as usize, label)
    }
}

/// True when `a` is immediately followed by `b` in the face's winding.
fn follows(f: [u32; 3], a: u32, b: u32) -> bool {
    (0..3).any(|k| f[k] == a && f[(k + 1) % 3] == b)
}

/// The vertex of `f` other than `a` and `b`.
fn third(f: [u32; 3], a: u32, b: u32) -> Option<u32> {
    f.iter().copied().find(|&x| x != a && x != b)
}

fn find(parent: &mut [usize], mut x: usize) -> usize {
    while parent[x] != x {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    x
}

fn union(parent: &mut [usize], a: usize, b: usize) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        // Smaller index wins: deterministic roots.
        let (lo, hi) = (ra.min(rb), ra.max(rb));
        parent[hi] = lo;
    }
}
