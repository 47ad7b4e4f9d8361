//! A mesh prepared for ray casting: triangles in framing units, obvhs CWBVHs over them,
//! and the per-face (and optionally per-corner) normals the shader reads.
//!
//! ```text
//! tri_f    = (positions - framing.center) / framing.radius, as f32   // re-centred: f32 is safe
//! chunks   = median splits of the face centroids along the longest axis, `depth` levels,
//!            depth = clamp(floor(log2(faces / 65536)) + 1, 0, 3)     // 1..8 chunks, by size only
//! per chunk, in parallel (rayon, collected in chunk order):
//!   bvh    = obvhs::cwbvh::build_cwbvh_from_tris(tris, very_fast_build)  // single-threaded
//!   tris   = tris reordered by bvh.primitive_indices                 // leaf order: no indirection
//! hit(ray) = for chunk in chunks hit by the ray, by (entry t, index):
//!              if entry < best_t: bvh.ray_traverse(ray with tmax = best_t, watertight)
//! ```
//!
//! obvhs builds single-threaded without its `parallel` feature (not enabled in this
//! workspace, and its parallel build is not promised to be deterministic), so big meshes are
//! split into a fixed number of chunks, each with its own BVH, built concurrently. The split
//! depends only on the mesh, so the scene, and every image, is the same for any thread count.
//!
//! The triangle test is the watertight one of Woop, Benthin and Wald (JCGT 2013): edge
//! functions in a ray-sheared frame, so a ray through a shared edge or vertex hits at least
//! one of the triangles (no background pixels leaking through a closed mesh; the
//! Möller–Trumbore test in obvhs leaks on shared edges). Edge functions that come out exactly
//! zero are recomputed in f64, as the paper recommends. A ray through an edge hits both
//! triangles at the same `t`; obvhs keeps the first found, and the traversal order depends
//! only on the BVH and the ray, so the result is the same for any thread count.
//!
//! Normals are computed in f64 from the original positions. Face normals follow the
//! winding (`(b - a) x (c - a)`); zero-area faces get a zero normal (they are never hit:
//! their determinant is zero). Interpolated normals use the mesh's normal wedges when
//! present, otherwise area-weighted vertex normals (the sum of unnormalised face cross
//! products, normalised, as in SPEC §2); a corner whose normal is zero uses the face normal.

use crate::framing::Framing;
use crate::RenderError;
use glam::{vec3a, Vec3A};
use obvhs::cwbvh::builder::build_cwbvh_from_tris;
use obvhs::cwbvh::CwBvh;
use obvhs::ray::{Ray, RayHit};
use obvhs::triangle::Triangle;
use obvhs::BvhBuildParams;
use rayon::prelude::*;
use sidm_mesh::Mesh;
use std::time::Duration;

/// Which normal the normal image and the shading use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NormalMode {
    /// The geometric face normal (flat shading). The default: it shows facets, which is
    /// what simplification changes.
    #[default]
    Face,
    /// Barycentric interpolation of per-corner normals (smooth shading).
    Interpolated,
}

/// A ray hit: the original face index, the ray parameter and the unit normal there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Index into the mesh's `faces`.
    pub face: u32,
    /// Ray parameter in framing units (rays have unit-length directions).
    pub t: f32,
    /// Unit geometric face normal (winding order), framing frame = world orientation.
    pub face_normal: Vec3A,
    /// The shading normal: `face_normal`, or the interpolated corner normal.
    pub normal: Vec3A,
}

/// Meshes with at most this many faces get one BVH; each doubling adds a split level.
pub(crate) const CHUNK_FACES: usize = 65536;
/// At most `2^MAX_SPLIT_DEPTH` chunks.
pub(crate) const MAX_SPLIT_DEPTH: u32 = 3;

/// Part of a mesh with its own BVH.
struct Chunk {
    bvh: CwBvh,
    /// Box of the chunk's triangles, padded by 1e-5 framing units.
    lo: Vec3A,
    hi: Vec3A,
    /// Triangles in BVH leaf order.
    tris: Vec<Triangle>,
    /// Original face index of each triangle.
    faces: Vec<u32>,
    /// Unit face normals, leaf order.
    face_normals: Vec<Vec3A>,
    /// Unit corner normals, leaf order, for [`NormalMode::Interpolated`].
    corner_normals: Option<Vec<[Vec3A; 3]>>,
}

/// A mesh ready for ray casting in the frame of a [`Framing`].
pub struct Scene {
    framing: Framing,
    chunks: Vec<Chunk>,
}

/// Check what the renderer relies on: at least one face, indices in range, used
/// coordinates finite.
pub(crate) fn validate(mesh: &Mesh) -> Result<(), RenderError> {
    if mesh.faces.is_empty() {
        return Err(RenderError::EmptyMesh);
    }
    let n = mesh.positions.len();
    for (f, face) in mesh.faces.iter().enumerate() {
        for &v in face {
            if v as usize >= n {
                return Err(RenderError::IndexOutOfRange { face: f, index: v, vertices: n });
            }
            if !mesh.positions[v as usize].iter().all(|c| c.is_finite()) {
                return Err(RenderError::NonFinite { vertex: v as usize });
            }
        }
    }
    Ok(())
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn unit_or_zero(a: [f64; 3]) -> Vec3A {
    let l = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    if l > 0.0 && l.is_finite() {
        vec3a((a[0] / l) as f32, (a[1] / l) as f32, (a[2] / l) as f32)
    } else {
        Vec3A::ZERO
    }
}

impl Scene {
    /// Build the scene of `mesh` in the frame of `framing` (normally the source's).
    ///
    /// Errors: [`RenderError::EmptyMesh`], [`RenderError::IndexOutOfRange`],
    /// [`RenderError::NonFinite`] for meshes that break [`sidm_mesh::clean`]'s invariants.
    pub fn new(mesh: &Mesh, framing: &Framing, normals: NormalMode) -> Result<Scene, RenderError> {
        validate(mesh)?;
        let p = |v: u32| {
            let q = framing.normalize(mesh.positions[v as usize]);
            vec3a(q[0] as f32, q[1] as f32, q[2] as f32)
        };
        let tris: Vec<Triangle> =
            mesh.faces.par_iter().map(|&[a, b, c]| Triangle { v0: p(a), v1: p(b), v2: p(c) }).collect();
        let cross_of = |f: usize| {
            let [a, b, c] = mesh.faces[f].map(|v| mesh.positions[v as usize]);
            let (u, w) = (sub(b, a), sub(c, a));
            [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]]
        };
        let face_normals: Vec<Vec3A> =
            (0..mesh.faces.len()).into_par_iter().map(|f| unit_or_zero(cross_of(f))).collect();
        let corner_normals: Option<Vec<[Vec3A; 3]>> = match normals {
            NormalMode::Face => None,
            NormalMode::Interpolated => {
                let vertex_normals: Option<Vec<[f64; 3]>> = match &mesh.normals {
                    Some(w) if w.corners.len() == mesh.faces.len() => None,
                    _ => {
                        let mut acc = vec![[0.0f64; 3]; mesh.positions.len()];
                        for (f, face) in mesh.faces.iter().enumerate() {
                            let c = cross_of(f);
                            for &v in face {
                                for k in 0..3 {
                                    acc[v as usize][k] += c[k];
                                }
                            }
                        }
                        Some(acc)
                    }
                };
                let corner = |f: usize, k: usize| match (&vertex_normals, &mesh.normals) {
                    (Some(acc), _) => acc[mesh.faces[f][k] as usize],
                    (None, Some(w)) => w.corner(f, k),
                    (None, None) => unreachable!("one of the two normal sources exists"),
                };
                Some(
                    (0..mesh.faces.len())
                        .into_par_iter()
                        .map(|f| {
                            [0, 1, 2].map(|k| {
                                let n = unit_or_zero(corner(f, k));
                                if n == Vec3A::ZERO {
                                    face_normals[f]
                                } else {
                                    n
                                }
                            })
                        })
                        .collect(),
                )
            }
        };

        let depth = split_depth(tris.len());
        let centroids: Vec<Vec3A> = tris.par_iter().map(|t| (t.v0 + t.v1 + t.v2) * (1.0 / 3.0)).collect();
        let mut ids: Vec<u32> = (0..tris.len() as u32).collect();
        let mut parts = Vec::with_capacity(1 << depth);
        split(&centroids, &mut ids, depth, &mut parts);
        let chunks = parts
            .par_iter()
            .map(|part| {
                let local: Vec<Triangle> = part.iter().map(|&f| tris[f as usize]).collect();
                // Preset measured on dragon, 24 views at 256 px, CPU seconds build + render:
                // very_fast 0.67 + 0.71, fast 0.75 + 0.68, fastest 0.71 + 0.77 (BVH2
                // instead of CWBVH: 0.52 + 0.87 at best). One checkpoint builds and renders
                // once, so the sum is what counts.
                let bvh = build_cwbvh_from_tris(
                    &local,
                    BvhBuildParams::very_fast_build(),
                    &mut Duration::default(),
                );
                let order = &bvh.primitive_indices;
                let faces: Vec<u32> = order.iter().map(|&i| part[i as usize]).collect();
                let tris: Vec<Triangle> = faces.iter().map(|&f| tris[f as usize]).collect();
                let (mut lo, mut hi) = (Vec3A::splat(f32::INFINITY), Vec3A::splat(f32::NEG_INFINITY));
                for t in &tris {
                    lo = lo.min(t.v0).min(t.v1).min(t.v2);
                    hi = hi.max(t.v0).max(t.v1).max(t.v2);
                }
                let pad = Vec3A::splat(1e-5);
                Chunk {
                    face_normals: faces.iter().map(|&f| face_normals[f as usize]).collect(),
                    corner_normals: corner_normals
                        .as_ref()
                        .map(|c| faces.iter().map(|&f| c[f as usize]).collect()),
                    bvh,
                    lo: lo - pad,
                    hi: hi + pad,
                    tris,
                    faces,
                }
            })
            .collect();
        Ok(Scene { framing: *framing, chunks })
    }

    /// The framing this scene was built in.
    pub fn framing(&self) -> &Framing {
        &self.framing
    }

    /// Number of triangles in the BVHs (= faces of the mesh).
    pub fn triangle_count(&self) -> usize {
        self.chunks.iter().map(|c| c.tris.len()).sum()
    }

    /// Number of BVH chunks (1 up to 65,536 faces, one more split level per doubling, at
    /// most 8).
    pub fn chunk_count(&self) -> usize {
        self.chunks.len()
    }

    /// The closest hit of the ray `origin + t * dir` (framing units, `dir` of unit length),
    /// `t` in `(0, inf)`. `shear` must be [`Shear::new`]`(dir)`.
    pub fn trace(&self, origin: Vec3A, dir: Vec3A, shear: &Shear) -> Option<Hit> {
        // `+ 0.0` turns a -0.0 component into +0.0: obvhs inverts it to -1/EPS but orders
        // the node test by `dir < 0` (false for -0.0), and then misses every node.
        let dir = dir + Vec3A::ZERO;
        let ray = Ray::new(origin, dir, 0.0, f32::INFINITY);
        // Chunks the ray enters, nearest entry first (ties by index: deterministic).
        let mut order = [(0.0f32, 0usize); 1 << MAX_SPLIT_DEPTH];
        let mut n = 0;
        for (k, c) in self.chunks.iter().enumerate() {
            let t1 = (c.lo - origin) * ray.inv_direction;
            let t2 = (c.hi - origin) * ray.inv_direction;
            let (enter, exit) = (t1.min(t2).max_element(), t1.max(t2).min_element());
            if enter <= exit && exit > 0.0 {
                order[n] = (enter, k);
                n += 1;
            }
        }
        let order = &mut order[..n];
        order.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let (mut best_t, mut best) = (f32::INFINITY, None);
        for &(enter, k) in order.iter() {
            if enter >= best_t {
                break;
            }
            let c = &self.chunks[k];
            let mut hit = RayHit::none();
            let r = Ray::new(origin, dir, 0.0, best_t);
            if c.bvh.ray_traverse(r, &mut hit, |r, i| shear.intersect(&c.tris[i], r.origin, r.tmax).0) {
                best_t = hit.t;
                best = Some((k, hit.primitive_id as usize));
            }
        }
        let (k, i) = best?;
        let c = &self.chunks[k];
        let face_normal = c.face_normals[i];
        let normal = match &c.corner_normals {
            None => face_normal,
            Some(cn) => {
                let (_, b) = shear.intersect(&c.tris[i], origin, f32::INFINITY);
                let n = (cn[i][0] * b[0] + cn[i][1] * b[1] + cn[i][2] * b[2]).normalize_or_zero();
                if n == Vec3A::ZERO {
                    face_normal
                } else {
                    n
                }
            }
        };
        Some(Hit { face: c.faces[i], t: best_t, face_normal, normal })
    }
}

/// Split levels for `faces` faces: 0 up to [`CHUNK_FACES`], one more per doubling, at most
/// [`MAX_SPLIT_DEPTH`].
fn split_depth(faces: usize) -> u32 {
    let mut depth = 0;
    while depth < MAX_SPLIT_DEPTH && faces > CHUNK_FACES << depth {
        depth += 1;
    }
    depth
}

/// Median split of `ids` by centroid along the longest axis of their centroid box, `depth`
/// levels; leaves are pushed in depth-first order. Ties order by face index, so the result
/// depends only on the input.
fn split(centroids: &[Vec3A], ids: &mut [u32], depth: u32, out: &mut Vec<Vec<u32>>) {
    if depth == 0 || ids.len() < 2 {
        out.push(ids.to_vec());
        return;
    }
    let (mut lo, mut hi) = (Vec3A::splat(f32::INFINITY), Vec3A::splat(f32::NEG_INFINITY));
    for &f in ids.iter() {
        lo = lo.min(centroids[f as usize]);
        hi = hi.max(centroids[f as usize]);
    }
    let e = hi - lo;
    let axis = if e.x >= e.y && e.x >= e.z {
        0
    } else if e.y >= e.z {
        1
    } else {
        2
    };
    let mid = ids.len() / 2;
    ids.select_nth_unstable_by(mid, |&a, &b| {
        centroids[a as usize][axis].total_cmp(&centroids[b as usize][axis]).then(a.cmp(&b))
    });
    let (left, right) = ids.split_at_mut(mid);
    split(centroids, left, depth - 1, out);
    split(centroids, right, depth - 1, out);
}

/// The per-direction part of the watertight ray–triangle test (Woop et al. 2013): the
/// dominant axis `kz` of the direction and the shear that maps the ray onto +z.
#[derive(Debug, Clone, Copy)]
pub struct Shear {
    kx: usize,
    ky: usize,
    kz: usize,
    sx: f32,
    sy: f32,
    sz: f32,
}

impl Shear {
    /// The shear of direction `dir` (non-zero).
    pub fn new(dir: Vec3A) -> Shear {
        let a = dir.abs();
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        if dir[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        Shear { kx, ky, kz, sx: dir[kx] / dir[kz], sy: dir[ky] / dir[kz], sz: 1.0 / dir[kz] }
    }

    /// `(t, barycentrics)` of the ray from `origin` hitting `tri` with `0 < t < tmax`, or
    /// `(inf, _)` for a miss. Barycentrics weight `v0, v1, v2`.
    #[inline(always)]
    pub fn intersect(&self, tri: &Triangle, origin: Vec3A, tmax: f32) -> (f32, [f32; 3]) {
        const MISS: (f32, [f32; 3]) = (f32::INFINITY, [0.0; 3]);
        let (kx, ky, kz) = (self.kx, self.ky, self.kz);
        let a = tri.v0 - origin;
        let b = tri.v1 - origin;
        let c = tri.v2 - origin;
        let ax = a[kx] - self.sx * a[kz];
        let ay = a[ky] - self.sy * a[kz];
        let bx = b[kx] - self.sx * b[kz];
        let by = b[ky] - self.sy * b[kz];
        let cx = c[kx] - self.sx * c[kz];
        let cy = c[ky] - self.sy * c[kz];
        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        if u == 0.0 || v == 0.0 || w == 0.0 {
            let d = |p: f32, q: f32, r: f32, s: f32| (p as f64 * q as f64 - r as f64 * s as f64) as f32;
            u = d(cx, by, cy, bx);
            v = d(ax, cy, ay, cx);
            w = d(bx, ay, by, ax);
        }
        if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
            return MISS;
        }
        let det = u + v + w;
        if det == 0.0 {
            return MISS;
        }
        let t_scaled = u * (self.sz * a[kz]) + v * (self.sz * b[kz]) + w * (self.sz * c[kz]);
        let t = t_scaled / det;
        if t > 0.0 && t < tmax {
            let inv = 1.0 / det;
            (t, [u * inv, v * inv, w * inv])
        } else {
            MISS
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_depth_grows_with_size_only() {
        assert_eq!(split_depth(1), 0);
        assert_eq!(split_depth(CHUNK_FACES), 0);
        assert_eq!(split_depth(CHUNK_FACES + 1), 1);
        assert_eq!(split_depth(4 * CHUNK_FACES + 1), 3);
        assert_eq!(split_depth(871_414), 3);
    }

    #[test]
    fn chunks_partition_the_faces() {
        let m = sidm_mesh::shapes::icosphere(7, 1.0); // 327,680 faces: 3 levels, 8 chunks
        let scene = Scene::new(&m, &Framing::of(&m).unwrap(), NormalMode::Face).unwrap();
        assert_eq!(scene.chunk_count(), 8);
        let mut seen = vec![false; m.faces.len()];
        for c in &scene.chunks {
            assert_eq!(c.tris.len(), m.faces.len() / 8);
            for &f in &c.faces {
                assert!(!std::mem::replace(&mut seen[f as usize], true), "face {f} twice");
            }
        }
        assert!(seen.iter().all(|&s| s));
    }

    #[test]
    fn watertight_test_hits_a_shared_edge_and_vertex() {
        // Two triangles sharing the edge x = 0 of the square [-1, 1]^2 at z = 0, and a ray
        // exactly through the edge and one through the shared vertex.
        let t1 = Triangle { v0: vec3a(0.0, -1.0, 0.0), v1: vec3a(0.0, 1.0, 0.0), v2: vec3a(-1.0, 0.0, 0.0) };
        let t2 = Triangle { v0: vec3a(0.0, 1.0, 0.0), v1: vec3a(0.0, -1.0, 0.0), v2: vec3a(1.0, 0.0, 0.0) };
        let dir = vec3a(0.0, 0.0, -1.0);
        let shear = Shear::new(dir);
        for o in [vec3a(0.0, 0.3, 2.0), vec3a(0.0, 1.0, 2.0)] {
            let hits =
                [&t1, &t2].iter().filter(|t| shear.intersect(t, o, f32::INFINITY).0 < f32::INFINITY).count();
            assert!(hits >= 1, "ray at {o} leaks");
        }
        let (t, b) = shear.intersect(&t2, vec3a(0.5, 0.0, 2.0), f32::INFINITY);
        assert_eq!(t, 2.0);
        assert!((b[0] + b[1] + b[2] - 1.0).abs() < 1e-6 && (b[2] - 0.5).abs() < 1e-6, "{b:?}");
        assert_eq!(shear.intersect(&t2, vec3a(1.5, 0.0, 2.0), f32::INFINITY).0, f32::INFINITY);
    }
}
