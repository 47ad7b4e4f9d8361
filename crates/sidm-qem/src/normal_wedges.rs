//! Normals as a weighted attribute, not as seams (issue 19; Hoppe 1999, meshoptimizer's
//! `simplifyWithAttributes` as gltfpack calls it). Decision: `docs/decisions/010-soft-normals.md`.
//!
//! A normal split is a *crease* only where the source has a real one: across an edge the
//! two faces' normals at a vertex differ by more than `DecimateOptions::crease_angle_deg`.
//! Creases split the vertex's corners into smoothing classes, and the class is part of the
//! wedge key (`wedges.rs`), so a crease is kept by the seam rules like a UV seam. Every
//! other split (a flat-shaded sphere's facets, an exporter's duplicated normals) is soft:
//! normals live in their own wedges, outside the key, and move with the collapses.
//!
//! ```text
//! build:     classes(v) = v's corners joined across edges whose two normals at v are
//!            within the crease angle (union-find over the fan); normal wedges welded by
//!            value per vertex; a 3-channel attribute quadric per normal wedge
//! collapse:  pairs = (normal wedge of kept, of removed) per dying face
//!            each surviving corner of removed: the kept wedge of a pair with its wedge
//!                (two such pairs: the one whose kept normal is nearer the corner's face
//!                normal), or its own wedge when no dying face holds it (a soft split
//!                moving with the vertex)
//!            per pair: value(k) = (1-t)·value(k) + t·value(r), Q(k) += Q(r)
//! cost:      weight · (Σ pairs (Q_k + Q_r)(x, lerp) + Σ unpaired wedges of the moved
//!            vertices Q_w(x, value_w))
//! output:    values renormalised
//! ```

use crate::attribute_quadric::{AttributeQuadrics, FaceFrame};
use crate::corner_lists::Connectivity;
use crate::flags::NONE;
use sidm_mesh::vec3::dot;
use sidm_mesh::Mesh;

/// Soft normal wedges of the decimator.
#[derive(Debug, Clone)]
pub(crate) struct NormalWedges {
    /// Corner `3f + k` -> normal wedge.
    pub corner: Vec<u32>,
    pub value: Vec<[f64; 3]>,
    /// Three channels per wedge when `weight > 0`, none otherwise.
    pub quadric: AttributeQuadrics,
    pub weight: f64,
    /// Per vertex: more than one normal wedge (a soft split), kept current by the
    /// collapses (`refresh_split`).
    pub split: Vec<bool>,
}

/// Are two normals within the crease angle (`cos_crease` its cosine)? Equal values and
/// zero normals always are.
#[inline]
pub(crate) fn smooth(a: [f64; 3], b: [f64; 3], cos_crease: f64) -> bool {
    if a == b {
        return true;
    }
    let (la, lb) = (dot(a, a).sqrt(), dot(b, b).sqrt());
    la == 0.0 || lb == 0.0 || dot(a, b) >= cos_crease * la * lb
}

/// Per corner, its smoothing class at its vertex: the smallest corner id of its class
/// (corners joined across edges whose normals at the vertex are within the crease angle).
pub(crate) fn crease_classes(mesh: &Mesh, topo: Connectivity, cos_crease: f64) -> Vec<u32> {
    let n = mesh.normals.as_ref().expect("crease classes need normals");
    let (nf, lists) = (topo.faces.len(), topo.lists);
    let mut class = vec![u32::MAX; 3 * nf];
    let normal = |c: u32| n.corner((c / 3) as usize, (c % 3) as usize);
    let mut parent: Vec<usize> = Vec::new();
    for v in 0..mesh.positions.len() as u32 {
        let cs = lists.get(v);
        // One normal value (no split at all): one class.
        if cs.iter().all(|&c| normal(c) == normal(cs[0])) {
            for &c in cs {
                class[c as usize] = cs[0];
            }
            continue;
        }
        parent.clear();
        parent.extend(0..cs.len());
        for i in 0..cs.len() {
            let ti = topo.faces[(cs[i] / 3) as usize];
            for j in i + 1..cs.len() {
                let tj = topo.faces[(cs[j] / 3) as usize];
                let shares_edge = ti.iter().filter(|&&x| x != v && tj.contains(&x)).count() > 0;
                if shares_edge && smooth(normal(cs[i]), normal(cs[j]), cos_crease) {
                    let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                    parent[a.max(b)] = a.min(b);
                }
            }
        }
        for i in 0..cs.len() {
            class[cs[i] as usize] = cs[root(&mut parent, i)];
        }
    }
    class
}

fn root(p: &mut [usize], x: usize) -> usize {
    let mut r = x;
    while p[r] != r {
        r = p[r];
    }
    p[x] = r;
    r
}

impl NormalWedges {
    /// Normal wedges of `mesh` (which has normals), welded by value per vertex, with their
    /// attribute quadrics when `weight > 0`. `local` maps a vertex to its local position.
    pub fn build(mesh: &Mesh, topo: Connectivity, weight: f64, local: &impl Fn(u32) -> [f64; 3]) -> Self {
        let n = mesh.normals.as_ref().expect("normal wedges need normals");
        let lists = topo.lists;
        let mut corner = vec![u32::MAX; 3 * topo.faces.len()];
        let mut value: Vec<[f64; 3]> = Vec::new();
        let mut split = vec![false; mesh.positions.len()];
        for v in 0..mesh.positions.len() as u32 {
            let first = value.len();
            for &c in lists.get(v) {
                let x = n.corner((c / 3) as usize, (c % 3) as usize);
                corner[c as usize] = match (first..value.len()).find(|&w| value[w] == x) {
                    Some(w) => w as u32,
                    None => {
                        value.push(x);
                        (value.len() - 1) as u32
                    }
                };
            }
            split[v as usize] = value.len() > first + 1;
        }
        let channels = if weight > 0.0 { 3 } else { 0 };
        let mut quadric = AttributeQuadrics::new(value.len(), channels);
        if channels > 0 {
            for (f, t) in topo.faces.iter().enumerate().filter(|(f, _)| topo.alive[*f]) {
                let Some(frame) = FaceFrame::new(t.map(local)) else { continue };
                let w = [corner[3 * f], corner[3 * f + 1], corner[3 * f + 2]];
                for ch in [0usize, 1, 2] {
                    let grad = frame.gradient(w.map(|w| value[w as usize][ch]));
                    for &wk in &w {
                        quadric.add_gradient(wk, ch, grad, 1.0);
                    }
                }
            }
        }
        NormalWedges { corner, value, quadric, weight, split }
    }

    pub fn bytes(&self) -> usize {
        self.corner.capacity() * 4 + self.value.capacity() * 24 + self.quadric.bytes() + self.split.capacity()
    }

    /// Recompute `split[v]` from the corners `corners` of `v`.
    pub fn refresh_split(&mut self, v: u32, corners: impl Iterator<Item = u32>) {
        let mut first = NONE;
        let mut split = false;
        for c in corners {
            let w = self.corner[c as usize];
            if first == NONE {
                first = w;
            } else if w != first {
                split = true;
                break;
            }
        }
        self.split[v as usize] = split;
    }

    #[inline]
    pub fn lerp(&self, k: u32, r: u32, t: f64) -> [f64; 3] {
        let (a, b) = (self.value[k as usize], self.value[r as usize]);
        [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])]
    }

    /// The pair a surviving corner of the removed vertex with normal wedge `w` joins, given
    /// its face's normal `face_n` (any length): None when no pair holds `w`.
    pub fn pair_for(&self, pairs: &[(u32, u32)], w: u32, face_n: [f64; 3]) -> Option<u32> {
        let mut best: Option<(u32, f64)> = None;
        for &(k, r) in pairs {
            if r == w {
                let d = dot(self.value[k as usize], face_n);
                if best.is_none_or(|(b, bd)| d > bd || (d == bd && k < b)) {
                    best = Some((k, d));
                }
            }
        }
        best.map(|b| b.0)
    }

    /// Weighted cost of the collapse: the pairs merged at local `x` and edge parameter `t`,
    /// and the `moved` wedges (unpaired wedges of a vertex that moves) at `x`.
    pub fn cost(&self, pairs: &[(u32, u32)], moved: &[u32], x: [f64; 3], t: f64) -> f64 {
        if self.quadric.channels() == 0 {
            return 0.0;
        }
        let mut e = 0.0;
        for (i, &(k, r)) in pairs.iter().enumerate() {
            if !pairs[..i].contains(&(k, r)) {
                e += self.quadric.eval_pair(k, r, x, &self.lerp(k, r, t));
            }
        }
        for &w in moved {
            e += self.quadric.eval_pair(w, w, x, &self.value[w as usize]) * 0.5;
        }
        self.weight * e
    }

    /// Merge the pairs of a collapse (values and quadrics); corners are relabelled by the
    /// caller.
    pub fn merge(&mut self, pairs: &[(u32, u32)], t: f64) {
        for (i, &(k, r)) in pairs.iter().enumerate() {
            if pairs[..i].contains(&(k, r)) || k == r {
                continue;
            }
            self.value[k as usize] = self.lerp(k, r, t);
            if self.quadric.channels() > 0 {
                self.quadric.merge(k, r);
            }
        }
    }

    /// The unit output normal of wedge `w`.
    pub fn output(&self, w: u32) -> [f64; 3] {
        let n = self.value[w as usize];
        let l = dot(n, n).sqrt();
        if l > 0.0 && l.is_finite() {
            [n[0] / l, n[1] / l, n[2] / l]
        } else {
            n
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::corner_lists::CornerLists;

    #[test]
    fn smoothness_is_the_angle() {
        let c45 = 45f64.to_radians().cos();
        assert!(smooth([0.0, 0.0, 1.0], [0.0, 0.5, 1.0], c45));
        assert!(!smooth([0.0, 0.0, 1.0], [0.0, 1.0, 0.0], c45));
        assert!(smooth([0.0, 0.0, 0.0], [0.0, 1.0, 0.0], c45));
    }

    #[test]
    fn a_cube_has_three_classes_per_corner_and_a_flat_grid_one() {
        let cube = sidm_mesh::shapes::uv_cube();
        let lists = CornerLists::build(&cube.faces, cube.positions.len());
        let alive = vec![true; cube.faces.len()];
        let topo = Connectivity { faces: &cube.faces, alive: &alive, lists: &lists };
        let class = crease_classes(&cube, topo, 60f64.to_radians().cos());
        for v in 0..8u32 {
            let mut cs: Vec<u32> = lists.get(v).iter().map(|&c| class[c as usize]).collect();
            cs.sort_unstable();
            cs.dedup();
            assert_eq!(cs.len(), 3, "corner vertex {v}");
        }
        let mut grid = sidm_mesh::shapes::grid(3, 3, 1.0);
        let nf = grid.faces.len();
        grid.normals = Some(sidm_mesh::Wedges { values: vec![[0.0, 0.0, 1.0]], corners: vec![[0; 3]; nf] });
        let lists = CornerLists::build(&grid.faces, grid.positions.len());
        let alive = vec![true; nf];
        let class =
            crease_classes(&grid, Connectivity { faces: &grid.faces, alive: &alive, lists: &lists }, 0.5);
        for v in 0..grid.positions.len() as u32 {
            let first = class[lists.get(v)[0] as usize];
            assert!(lists.get(v).iter().all(|&c| class[c as usize] == first));
        }
    }
}
