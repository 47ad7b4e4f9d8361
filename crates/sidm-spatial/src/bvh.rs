//! A triangle BVH on obvhs with closest-point and radius queries.
//!
//! obvhs builds a binary BVH (PLOC + reinsertion) with f32 boxes and has only ray
//! queries, so both queries here are custom traversals of its public node array
//! (`Bvh2::nodes`: an inner node's children are `nodes[first_index]` and
//! `nodes[first_index + 1]`; a leaf's primitives are `first_index .. first_index +
//! prim_count` in `Bvh2::primitive_indices`).
//!
//! Precision: the boxes are built from f32 copies of the positions re-centred on the
//! bounding-box centre, and every box is inflated by a margin that bounds that rounding,
//! so pruning is conservative; distances to triangles are exact f64 on the original
//! positions. The closest-point answer is therefore the exact minimum over all faces
//! (ties broken by the smaller face index), whatever shape the tree has.
//!
//! ```text
//! closest(p, hint):                             within(p, r):
//!   best = (dist(p, hint), hint) or (inf, none)   stack = [root]
//!   node = root
//!   loop:                                         while node = pop:
//!     if leaf: best = min(best, dist(p, tri))       if box_dist2(node) > r^2: skip
//!     else:                                         if leaf: keep tris with dist <= r
//!       near, far = children by box_dist2           else: push both children
//!       if box_dist2(far) <= best: push far       sort the faces
//!       if box_dist2(near) <= best: node = near; continue
//!     node = pop a node with box_dist2 <= best, or stop
//!
//! nearest(p, rel, slack): closest's traversal with reach = best_d (1 + rel) + slack in
//!   place of best: keep every face within the current reach, drop the ones beyond the
//!   final reach at the end (one traversal instead of closest, then within)
//! ```

use crate::triangle::closest_point_on_triangle;
use crate::SpatialError;
use glam::Vec3A;
use obvhs::bvh2::builder::build_bvh2_from_tris;
use obvhs::bvh2::node::Bvh2Node;
use obvhs::triangle::Triangle;
use obvhs::BvhBuildParams;
use std::time::Duration;

/// The closest point of a mesh to a query point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosestHit {
    /// Index of the face in the mesh the BVH was built from.
    pub face: u32,
    /// The closest point on that face.
    pub point: [f64; 3],
    /// Squared Euclidean distance from the query point.
    pub distance_sq: f64,
}

/// A BVH over the faces of a triangle mesh.
///
/// Invariants: `tris[i]` is the triangle of face `face_ids[i]`, and `i` is the primitive
/// slot of the obvhs tree (`tris` is in leaf order); every node box, widened by `margin`,
/// contains the f64 triangles below it after re-centring on `center`.
#[derive(Clone)]
pub struct TriangleBvh {
    nodes: Vec<Bvh2Node>,
    tris: Vec<[[f64; 3]; 3]>,
    face_ids: Vec<u32>,
    /// `slot_of[face]`: the slot of `face` (the inverse of `face_ids`).
    slot_of: Vec<u32>,
    center: [f64; 3],
    margin: f64,
    max_depth: usize,
}

impl std::fmt::Debug for TriangleBvh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TriangleBvh")
            .field("faces", &self.tris.len())
            .field("nodes", &self.nodes.len())
            .field("center", &self.center)
            .field("margin", &self.margin)
            .finish()
    }
}

impl TriangleBvh {
    /// Builds the BVH over `faces`. Unreferenced positions are ignored; every face,
    /// including zero-area ones, is part of the surface.
    pub fn new(positions: &[[f64; 3]], faces: &[[u32; 3]]) -> Result<Self, SpatialError> {
        if faces.is_empty() {
            return Err(SpatialError::NoFaces);
        }
        let (lo, hi) = used_bounds(positions, faces)?;
        let center = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])];
        let mut extent = 0.0f64;
        let mut offset = 0.0f64;
        for k in 0..3 {
            extent = extent.max(hi[k] - center[k]).max(center[k] - lo[k]);
            offset = offset.max(center[k].abs());
        }
        // f32 rounding of (v - c) is at most 2^-24 |v - c|; the f64 subtraction adds
        // 2^-53 |v|. A 16x safety factor on both, plus an absolute floor.
        let margin = extent * 1e-6 + offset * 1e-14 + f64::MIN_POSITIVE;

        let f32_of = |v: [f64; 3]| {
            Vec3A::new((v[0] - center[0]) as f32, (v[1] - center[1]) as f32, (v[2] - center[2]) as f32)
        };
        let triangles: Vec<Triangle> = faces
            .iter()
            .map(|f| Triangle {
                v0: f32_of(positions[f[0] as usize]),
                v1: f32_of(positions[f[1] as usize]),
                v2: f32_of(positions[f[2] as usize]),
            })
            .collect();
        let mut params = BvhBuildParams::fast_build();
        params.max_prims_per_leaf = 4;
        let mut build_time = Duration::ZERO;
        let bvh = build_bvh2_from_tris(&triangles, params, &mut build_time);

        let face_ids = bvh.primitive_indices.clone();
        let mut slot_of = vec![u32::MAX; faces.len()];
        for (slot, &face) in face_ids.iter().enumerate() {
            slot_of[face as usize] = slot as u32;
        }
        let tris = face_ids
            .iter()
            .map(|&fi| {
                let f = faces[fi as usize];
                [positions[f[0] as usize], positions[f[1] as usize], positions[f[2] as usize]]
            })
            .collect();
        Ok(TriangleBvh {
            nodes: bvh.nodes,
            tris,
            face_ids,
            slot_of,
            center,
            margin,
            max_depth: bvh.max_depth,
        })
    }

    /// [`TriangleBvh::new`] on a mesh's positions and faces.
    pub fn from_mesh(mesh: &sidm_mesh::Mesh) -> Result<Self, SpatialError> {
        Self::new(&mesh.positions, &mesh.faces)
    }

    /// Number of faces in the tree.
    pub fn face_count(&self) -> usize {
        self.tris.len()
    }

    /// The closest point of the surface to `p`: the exact minimum of the f64
    /// point-triangle distance over all faces, ties broken by the smaller face index.
    pub fn closest_point(&self, p: [f64; 3]) -> ClosestHit {
        self.closest_point_near(p, u32::MAX)
    }

    /// [`Self::closest_point`] searched from a guess: face `hint` (an index of the mesh's
    /// faces; anything else is no guess) bounds the traversal from the start, so a query
    /// near the last one's answer (samples walked along a surface) visits few nodes. The
    /// answer is the same, bit for bit: every face at the minimum distance or closer than
    /// the guess is still visited, and ties still go to the smaller face index.
    pub fn closest_point_near(&self, p: [f64; 3], hint: u32) -> ClosestHit {
        let mut best = ClosestHit { face: u32::MAX, point: p, distance_sq: f64::INFINITY };
        if let Some(&slot) = self.slot_of.get(hint as usize) {
            let [a, b, c] = self.tris[slot as usize];
            let (point, d) = closest_point_on_triangle(p, a, b, c);
            best = ClosestHit { face: hint, point, distance_sq: d };
        }
        self.best_first(p, best.distance_sq, |slot| {
            let [a, b, c] = self.tris[slot];
            let (point, d) = closest_point_on_triangle(p, a, b, c);
            let face = self.face_ids[slot];
            if d < best.distance_sq || (d == best.distance_sq && face < best.face) {
                best = ClosestHit { face, point, distance_sq: d };
            }
            best.distance_sq
        });
        best
    }

    /// The squared distance from `p` to face `face` (an index of the mesh's faces), or
    /// `None` for any other index: an upper bound of [`Self::closest_point`]'s, computed
    /// the same way.
    pub fn face_distance_sq(&self, p: [f64; 3], face: u32) -> Option<f64> {
        let &slot = self.slot_of.get(face as usize)?;
        let [a, b, c] = self.tris[slot as usize];
        Some(closest_point_on_triangle(p, a, b, c).1)
    }

    /// The faces (original indices, ascending) whose f64 distance to `p` is `<= r`.
    pub fn faces_within(&self, p: [f64; 3], r: f64) -> Vec<u32> {
        let mut out = Vec::new();
        self.for_each_within(p, r, |face, _| out.push(face));
        out.sort_unstable();
        out
    }

    /// Calls `visit(face, distance_sq)` for every face within distance `r` of `p`, in
    /// tree order (not sorted).
    pub fn for_each_within(&self, p: [f64; 3], r: f64, mut visit: impl FnMut(u32, f64)) {
        if r.is_nan() || r < 0.0 {
            return;
        }
        let q = self.local(p);
        let r2 = r * r;
        let mut stack: Vec<u32> = Vec::with_capacity(self.max_depth.max(64));
        stack.push(0);
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            if self.box_dist2(node, q) > r2 {
                continue;
            }
            if node.is_leaf() {
                let start = node.first_index as usize;
                for slot in start..start + node.prim_count as usize {
                    let [a, b, c] = self.tris[slot];
                    let (_, d) = closest_point_on_triangle(p, a, b, c);
                    if d <= r2 {
                        visit(self.face_ids[slot], d);
                    }
                }
            } else {
                stack.push(node.first_index + 1);
                stack.push(node.first_index);
            }
        }
    }

    /// Calls `visit(face, distance_sq)` for every face within `d (1 + rel) + slack` of `p`,
    /// `d` the distance to the nearest face, in one traversal (not sorted): the same faces
    /// as [`Self::for_each_within`] at that radius after [`Self::closest_point`].
    ///
    /// The radius shrinks as closer faces are found; a node is skipped when its box is
    /// beyond the current radius, which is never below the final one, and the faces kept
    /// on the way are filtered by the final radius at the end.
    pub fn for_each_nearest(&self, p: [f64; 3], rel: f64, slack: f64, mut visit: impl FnMut(u32, f64)) {
        let reach2 = |best: f64| {
            let r = best.sqrt() * (1.0 + rel) + slack;
            r * r
        };
        let mut r2 = f64::INFINITY;
        let mut found: Vec<(u32, f64)> = Vec::new();
        self.best_first(p, f64::INFINITY, |slot| {
            let [a, b, c] = self.tris[slot];
            let (_, d) = closest_point_on_triangle(p, a, b, c);
            if d <= r2 {
                found.push((self.face_ids[slot], d));
                r2 = r2.min(reach2(d));
            }
            r2
        });
        for (face, d) in found {
            if d <= r2 {
                visit(face, d);
            }
        }
    }

    /// The nearest-first traversal of [`Self::closest_point`] and [`Self::for_each_nearest`]:
    /// `visit(slot)` for every triangle of every leaf whose box is within the bound, which
    /// is what the last `visit` returned (squared, non-increasing; `bound` at the start).
    #[inline]
    fn best_first(&self, p: [f64; 3], bound: f64, mut visit: impl FnMut(usize) -> f64) {
        let q = self.local(p);
        let mut bound = bound;
        let mut stack: Vec<(u32, f64)> = Vec::with_capacity(self.max_depth.max(64));
        let mut node = &self.nodes[0];
        loop {
            if node.is_leaf() {
                let start = node.first_index as usize;
                for slot in start..start + node.prim_count as usize {
                    bound = visit(slot);
                }
            } else {
                let i = node.first_index as usize;
                let (l, r) = (&self.nodes[i], &self.nodes[i + 1]);
                let (dl, dr) = (self.box_dist2(l, q), self.box_dist2(r, q));
                let ((near, dn), (far, df)) =
                    if dl <= dr { ((i, dl), (i + 1, dr)) } else { ((i + 1, dr), (i, dl)) };
                if df <= bound {
                    stack.push((far as u32, df));
                }
                if dn <= bound {
                    node = &self.nodes[near];
                    continue;
                }
            }
            // Pop the next node that can still hold something within the bound.
            loop {
                match stack.pop() {
                    Some((n, d)) if d <= bound => {
                        node = &self.nodes[n as usize];
                        break;
                    }
                    Some(_) => continue,
                    None => return,
                }
            }
        }
    }

    #[inline]
    fn local(&self, p: [f64; 3]) -> [f64; 3] {
        [p[0] - self.center[0], p[1] - self.center[1], p[2] - self.center[2]]
    }

    /// Squared distance from the re-centred point `q` to the node box widened by
    /// `margin`: a lower bound of the distance to every triangle below the node.
    #[inline]
    fn box_dist2(&self, node: &Bvh2Node, q: [f64; 3]) -> f64 {
        let b = node.aabb();
        let (lo, hi) = (b.min.to_array(), b.max.to_array());
        let mut d2 = 0.0;
        for k in 0..3 {
            let g = (lo[k] as f64 - self.margin - q[k]).max(q[k] - hi[k] as f64 - self.margin);
            if g > 0.0 {
                d2 += g * g;
            }
        }
        d2
    }
}

/// Bounds of the vertices used by `faces`, validating indices and coordinates.
fn used_bounds(positions: &[[f64; 3]], faces: &[[u32; 3]]) -> Result<([f64; 3], [f64; 3]), SpatialError> {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for (face, f) in faces.iter().enumerate() {
        for &v in f {
            let p = positions.get(v as usize).ok_or(SpatialError::IndexOutOfRange {
                face,
                index: v,
                vertices: positions.len(),
            })?;
            if !p.iter().all(|x| x.is_finite()) {
                return Err(SpatialError::NonFinite { vertex: v as usize });
            }
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
    }
    Ok((lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SplitMix64;
    use sidm_mesh::shapes::{icosphere, torus};
    use sidm_mesh::Mesh;

    fn brute_force(mesh: &Mesh, p: [f64; 3]) -> (f64, u32) {
        let mut best = (f64::INFINITY, u32::MAX);
        for (i, f) in mesh.faces.iter().enumerate() {
            let [a, b, c] = f.map(|v| mesh.positions[v as usize]);
            let (_, d) = closest_point_on_triangle(p, a, b, c);
            if d < best.0 {
                best = (d, i as u32);
            }
        }
        best
    }

    fn random_points(n: usize, scale: f64, offset: [f64; 3], seed: u64) -> Vec<[f64; 3]> {
        let mut r = SplitMix64::new(seed);
        (0..n)
            .map(|_| {
                [
                    offset[0] + scale * (2.0 * r.next_f64() - 1.0),
                    offset[1] + scale * (2.0 * r.next_f64() - 1.0),
                    offset[2] + scale * (2.0 * r.next_f64() - 1.0),
                ]
            })
            .collect()
    }

    fn check_closest(mesh: &Mesh, points: &[[f64; 3]]) {
        let bvh = TriangleBvh::from_mesh(mesh).unwrap();
        for &p in points {
            let hit = bvh.closest_point(p);
            let (d, face) = brute_force(mesh, p);
            assert_eq!(hit.distance_sq, d, "at {p:?}");
            assert_eq!(hit.face, face, "tie-break by the smaller face index at {p:?}");
        }
    }

    #[test]
    fn closest_point_matches_brute_force_icosphere() {
        let mesh = icosphere(3, 1.0);
        check_closest(&mesh, &random_points(2000, 1.5, [0.0; 3], 1));
    }

    #[test]
    fn closest_point_matches_brute_force_torus() {
        let mesh = torus(1.0, 0.3, 48, 16);
        check_closest(&mesh, &random_points(2000, 1.6, [0.0; 3], 2));
    }

    #[test]
    fn a_guess_changes_nothing() {
        let mesh = torus(1.0, 0.3, 48, 16);
        let bvh = TriangleBvh::from_mesh(&mesh).unwrap();
        let mut r = SplitMix64::new(8);
        let mut points = random_points(1000, 1.6, [0.0; 3], 9);
        points.extend(mesh.positions.iter().take(200).copied());
        for p in points {
            let plain = bvh.closest_point(p);
            for hint in [0, (r.next_f64() * mesh.faces.len() as f64) as u32, plain.face, u32::MAX, 1 << 30] {
                assert_eq!(bvh.closest_point_near(p, hint), plain, "at {p:?}, guess {hint}");
            }
            assert_eq!(bvh.face_distance_sq(p, plain.face), Some(plain.distance_sq));
            assert_eq!(bvh.face_distance_sq(p, u32::MAX), None);
        }
    }

    #[test]
    fn closest_point_far_from_origin() {
        // f32 boxes of a mesh 1e4 units away: the margin keeps pruning conservative.
        let mut mesh = torus(1.0, 0.3, 32, 12);
        for p in mesh.positions.iter_mut() {
            p[0] += 1e4;
            p[1] -= 3e3;
        }
        check_closest(&mesh, &random_points(1000, 1.5, [1e4, -3e3, 0.0], 3));
    }

    #[test]
    fn points_on_the_surface_have_zero_distance() {
        let mesh = icosphere(2, 2.0);
        let bvh = TriangleBvh::from_mesh(&mesh).unwrap();
        for p in &mesh.positions {
            assert_eq!(bvh.closest_point(*p).distance_sq, 0.0);
        }
    }

    #[test]
    fn single_triangle() {
        let bvh =
            TriangleBvh::new(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[[0, 1, 2]]).unwrap();
        let hit = bvh.closest_point([0.2, 0.2, 1.0]);
        assert_eq!((hit.face, hit.distance_sq), (0, 1.0));
        assert_eq!(bvh.faces_within([0.2, 0.2, 1.0], 1.0), vec![0]);
        assert!(bvh.faces_within([0.2, 0.2, 1.0], 0.999).is_empty());
    }

    #[test]
    fn radius_query_matches_brute_force() {
        let mesh = torus(1.0, 0.3, 40, 14);
        let bvh = TriangleBvh::from_mesh(&mesh).unwrap();
        let mut r = SplitMix64::new(4);
        for p in random_points(500, 1.5, [0.0; 3], 5) {
            let radius = 0.5 * r.next_f64();
            let expected: Vec<u32> = (0..mesh.faces.len() as u32)
                .filter(|&i| {
                    let [a, b, c] = mesh.faces[i as usize].map(|v| mesh.positions[v as usize]);
                    closest_point_on_triangle(p, a, b, c).1 <= radius * radius
                })
                .collect();
            assert_eq!(bvh.faces_within(p, radius), expected);
        }
    }

    #[test]
    fn nearest_set_matches_closest_point_then_radius() {
        let mesh = torus(1.0, 0.3, 40, 14);
        let bvh = TriangleBvh::from_mesh(&mesh).unwrap();
        // Points on the surface too (vertices, edge midpoints): ties between faces.
        let mut points = random_points(500, 1.5, [0.0; 3], 6);
        points.extend(mesh.positions.iter().take(100).copied());
        for f in mesh.faces.iter().take(100) {
            let [a, b] = [f[0], f[1]].map(|v| mesh.positions[v as usize]);
            points.push([(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0, (a[2] + b[2]) / 2.0]);
        }
        for p in points {
            let d = bvh.closest_point(p).distance_sq.sqrt();
            let expected = bvh.faces_within(p, d * (1.0 + 1e-9) + 1e-12);
            let mut got = Vec::new();
            bvh.for_each_nearest(p, 1e-9, 1e-12, |f, _| got.push(f));
            got.sort_unstable();
            assert_eq!(got, expected, "at {p:?}");
            assert!(!got.is_empty());
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        assert_eq!(TriangleBvh::new(&[], &[]).err(), Some(SpatialError::NoFaces));
        assert!(matches!(
            TriangleBvh::new(&[[0.0; 3]], &[[0, 1, 2]]),
            Err(SpatialError::IndexOutOfRange { .. })
        ));
        assert!(matches!(
            TriangleBvh::new(&[[0.0; 3], [f64::NAN, 0.0, 0.0], [1.0; 3]], &[[0, 1, 2]]),
            Err(SpatialError::NonFinite { vertex: 1 })
        ));
    }
}
