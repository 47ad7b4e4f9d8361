//! A mesh prepared for ray casting: triangles in framing units, obvhs CWBVHs over them,
//! and the per-face (and optionally per-corner) normals the shader reads.
//!
//! ```text
//! verts    = (positions - framing.center) / framing.radius, as f32   // once per vertex
//! chunks   = median splits of the face centroids along the longest axis, `depth` levels,
//!            depth = clamp(floor(log2(faces / 65536)) + 1, 0, 3)     // 1..8 chunks, by size only
//!            (the two halves of a level in parallel; each chunk's faces in index order)
//! per chunk, in parallel (rayon, collected in chunk order):
//!   bvh    = obvhs::cwbvh::build_cwbvh_from_tris(tris, very_fast_build)  // single-threaded
//!   prims  = per leaf slot of bvh.primitive_indices, one 64-byte line:
//!            vertices, face normal, face index, corner-normal indices
//! hit(ray) = for chunk in chunks hit by the ray (and not culled), by (entry t, index):
//!              if entry < best_t: bvh.ray_traverse(ray with tmax = best_t, watertight)
//! ```
//!
//! **Where the time goes** (dragon, 871k faces, 24 views at 256 px, one thread): the build
//! is ~0.45 s of obvhs (PLOC, reinsertion and, the larger half, the BVH2 -> CWBVH
//! conversion) plus ~0.1 s here; tracing is bound by memory latency, not arithmetic: a
//! pixel covers ~25 triangles, so every primary ray meets triangles and leaves no other ray
//! touches, and the samples gather on the first loads of a triangle and of a node. Hence
//! one cache line per triangle with all a hit reads. Measured and not kept: tighter BVHs
//! (higher PLOC search distance, more reinsertion: slower builds, same tracing), one BVH
//! instead of chunks (slower both), BVHs over Morton-neighbour triangle pairs (build 0.17 s
//! faster, tracing 0.22 s slower); tile order instead of row order alone did not speed up
//! tracing (tiles are kept for culling chunks, see `render`).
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
//! products, normalised, as in SPEC §2; summed in face order for every vertex, so the bits
//! do not depend on the thread count); a corner whose normal is zero uses the face normal.

use crate::framing::validate;
use crate::framing::Framing;
use crate::normals::{corner_indices, corner_table, face_normal, shading_normal, NormalMode};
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
const _: () = assert!(1 << MAX_SPLIT_DEPTH <= u8::BITS, "chunk masks are u8");

/// One triangle in BVH leaf order with everything a hit reads, in one 64-byte cache line:
/// tracing is bound by memory latency (a primary ray meets triangles no other ray of the
/// view touches), so a triangle test and its hit cost one line fetch.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
struct Prim {
    /// Vertices in framing units.
    v: [[f32; 3]; 3],
    /// Unit face normal.
    normal: [f32; 3],
    /// Original face index.
    face: u32,
    /// Per corner, the index of its normal in [`Scene::corner_normals`] (unused with
    /// face normals).
    corners: [u32; 3],
}

const _: () = assert!(std::mem::size_of::<Prim>() == 64);

impl Prim {
    #[inline(always)]
    fn triangle(&self) -> Triangle {
        Triangle { v0: Vec3A::from(self.v[0]), v1: Vec3A::from(self.v[1]), v2: Vec3A::from(self.v[2]) }
    }
}

/// Part of a mesh with its own BVH.
struct Chunk {
    bvh: CwBvh,
    /// Box of the chunk's triangles, padded by 1e-5 framing units.
    lo: Vec3A,
    hi: Vec3A,
    /// Triangles in BVH leaf order.
    prims: Vec<Prim>,
}

/// A mesh ready for ray casting in the frame of a [`Framing`].
pub struct Scene {
    framing: Framing,
    chunks: Vec<Chunk>,
    /// For [`NormalMode::Interpolated`]: unit normals (zero where undefined) that
    /// [`Prim::corners`] index, one per vertex or per normal wedge.
    corner_normals: Option<Vec<Vec3A>>,
}

impl Scene {
    /// Build the scene of `mesh` in the frame of `framing` (normally the source's).
    ///
    /// Errors: [`RenderError::EmptyMesh`], [`RenderError::IndexOutOfRange`],
    /// [`RenderError::NonFinite`] for meshes that break [`sidm_mesh::clean`]'s invariants.
    pub fn new(mesh: &Mesh, framing: &Framing, normals: NormalMode) -> Result<Scene, RenderError> {
        validate(mesh)?;
        // Each vertex once in framing units (unused vertices are never read).
        let verts: Vec<Vec3A> = mesh
            .positions
            .par_iter()
            .map(|&p| {
                let q = framing.normalize(p);
                vec3a(q[0] as f32, q[1] as f32, q[2] as f32)
            })
            .collect();
        let tri = |f: u32| {
            let [a, b, c] = mesh.faces[f as usize].map(|v| verts[v as usize]);
            Triangle { v0: a, v1: b, v2: c }
        };
        // Corner normals: a table of unit normals and, per face corner, an index into it.
        let corner_normals = corner_table(mesh, normals);
        let faces = mesh.faces.len();
        let centroids: Vec<Vec3A> = (0..faces as u32)
            .into_par_iter()
            .map(|f| {
                let t = tri(f);
                (t.v0 + t.v1 + t.v2) * (1.0 / 3.0)
            })
            .collect();
        let parts = split(&centroids, (0..faces as u32).collect(), split_depth(faces));
        drop(centroids);
        let chunks = parts
            .into_par_iter()
            .map(|part| {
                let local: Vec<Triangle> = part.iter().map(|&f| tri(f)).collect();
                // Preset measured on dragon, 24 views at 256 px, CPU seconds build + render:
                // very_fast 0.67 + 0.71, fast 0.75 + 0.68, fastest 0.71 + 0.77 (BVH2
                // instead of CWBVH: 0.52 + 0.87 at best). One checkpoint builds and renders
                // once, so the sum is what counts. Re-measured with one thread: PLOC search
                // distance 2 / 6 / 14 and reinsertion 0 / 0.003 / 0.03 move the render by at
                // most 0.03 s and the build by -0.03 to +0.16 s.
                let bvh = build_cwbvh_from_tris(
                    &local,
                    BvhBuildParams::very_fast_build(),
                    &mut Duration::default(),
                );
                let prims: Vec<Prim> = bvh
                    .primitive_indices
                    .iter()
                    .map(|&i| {
                        let face = part[i as usize];
                        let t = &local[i as usize];
                        Prim {
                            v: [t.v0, t.v1, t.v2].map(|v| v.to_array()),
                            normal: face_normal(mesh, face).to_array(),
                            face,
                            corners: corner_indices(mesh, normals, face),
                        }
                    })
                    .collect();
                drop(local);
                let (mut lo, mut hi) = (Vec3A::splat(f32::INFINITY), Vec3A::splat(f32::NEG_INFINITY));
                for v in prims.iter().flat_map(|p| p.v) {
                    lo = lo.min(Vec3A::from(v));
                    hi = hi.max(Vec3A::from(v));
                }
                let pad = Vec3A::splat(1e-5);
                Chunk { bvh, lo: lo - pad, hi: hi + pad, prims }
            })
            .collect();
        Ok(Scene { framing: *framing, chunks, corner_normals })
    }

    /// The framing this scene was built in.
    pub fn framing(&self) -> &Framing {
        &self.framing
    }

    /// Number of triangles in the BVHs (= faces of the mesh).
    pub fn triangle_count(&self) -> usize {
        self.chunks.iter().map(|c| c.prims.len()).sum()
    }

    /// Number of BVH chunks (1 up to 65,536 faces, one more split level per doubling, at
    /// most 8).
    pub fn chunk_count(&self) -> usize {
        self.chunks.len()
    }

    /// The closest hit of the ray `origin + t * dir` (framing units, `dir` of unit length),
    /// `t` in `(0, inf)`. `shear` must be [`Shear::new`]`(dir)`.
    pub fn trace(&self, origin: Vec3A, dir: Vec3A, shear: &Shear) -> Option<Hit> {
        self.trace_beam(origin, &Beam::new(dir, *shear), u8::MAX)
    }

    /// The padded box of each chunk, for culling ([`Scene::trace_beam`]'s `mask`).
    pub(crate) fn chunk_boxes(&self) -> impl Iterator<Item = (Vec3A, Vec3A)> + '_ {
        self.chunks.iter().map(|c| (c.lo, c.hi))
    }

    /// [`Scene::trace`] for a ray of `beam` from `origin`, testing only the chunks whose bit
    /// is set in `mask` (bit k: chunk k). `mask` must include every chunk whose box the ray
    /// enters; then the result is the same as with all chunks.
    pub(crate) fn trace_beam(&self, origin: Vec3A, beam: &Beam, mask: u8) -> Option<Hit> {
        let inv = beam.inv_direction;
        // Chunks the ray enters, nearest entry first (ties by index: deterministic).
        let mut order = [(0.0f32, 0usize); 1 << MAX_SPLIT_DEPTH];
        let mut n = 0;
        for (k, c) in self.chunks.iter().enumerate() {
            if mask & (1 << k) == 0 {
                continue;
            }
            let t1 = (c.lo - origin) * inv;
            let t2 = (c.hi - origin) * inv;
            let (enter, exit) = (t1.min(t2).max_element(), t1.max(t2).min_element());
            if enter <= exit && exit > 0.0 {
                order[n] = (enter, k);
                n += 1;
            }
        }
        let order = &mut order[..n];
        order.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let shear = &beam.shear;
        let (mut best_t, mut best) = (f32::INFINITY, None);
        for &(enter, k) in order.iter() {
            if enter >= best_t {
                break;
            }
            let c = &self.chunks[k];
            let mut hit = RayHit::none();
            let r = Ray { origin, direction: beam.direction, inv_direction: inv, tmin: 0.0, tmax: best_t };
            if c.bvh
                .ray_traverse(r, &mut hit, |r, i| shear.intersect(&c.prims[i].triangle(), r.origin, r.tmax).0)
            {
                best_t = hit.t;
                best = Some((k, hit.primitive_id as usize));
            }
        }
        let (k, i) = best?;
        let c = &self.chunks[k];
        let p = &c.prims[i];
        let face_normal = Vec3A::from(p.normal);
        let normal = match &self.corner_normals {
            None => face_normal,
            Some(table) => {
                let (_, b) = shear.intersect(&p.triangle(), origin, f32::INFINITY);
                shading_normal(Some(table), p.corners, face_normal, b)
            }
        };
        Some(Hit { face: p.face, t: best_t, face_normal, normal })
    }
}

/// What all rays of one direction share: the direction, its obvhs inverse and the shear of
/// the triangle test.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Beam {
    direction: Vec3A,
    inv_direction: Vec3A,
    shear: Shear,
}

impl Beam {
    /// The rays along `dir` (unit); `shear` must be [`Shear::new`]`(dir)`.
    pub(crate) fn new(dir: Vec3A, shear: Shear) -> Beam {
        // `+ 0.0` turns a -0.0 component into +0.0: obvhs inverts it to -1/EPS but orders
        // the node test by `dir < 0` (false for -0.0), and then misses every node.
        let direction = dir + Vec3A::ZERO;
        let inv_direction = Ray::new(Vec3A::ZERO, direction, 0.0, f32::INFINITY).inv_direction;
        Beam { direction, inv_direction, shear }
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
/// levels; parts in depth-first order, each sorted by face index. Ties order by face
/// index, so the parts depend only on the input. The two halves of a level are split in
/// parallel.
fn split(centroids: &[Vec3A], mut ids: Vec<u32>, depth: u32) -> Vec<Vec<u32>> {
    if depth == 0 || ids.len() < 2 {
        ids.sort_unstable();
        return vec![ids];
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
    // Sort key: the centroid coordinate in `f32::total_cmp` order, then the face index.
    let key = |f: u32| {
        let b = centroids[f as usize][axis].to_bits();
        let ordered = if b >> 31 == 1 { !b } else { b | 0x8000_0000 };
        (u64::from(ordered) << 32) | u64::from(f)
    };
    let mut keys: Vec<u64> = ids.iter().map(|&f| key(f)).collect();
    drop(ids);
    let mid = keys.len() / 2;
    keys.select_nth_unstable(mid);
    let left: Vec<u32> = keys[..mid].iter().map(|&k| k as u32).collect();
    let right: Vec<u32> = keys[mid..].iter().map(|&k| k as u32).collect();
    drop(keys);
    let (mut out, rest) =
        rayon::join(|| split(centroids, left, depth - 1), || split(centroids, right, depth - 1));
    out.extend(rest);
    out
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
            assert_eq!(c.prims.len(), m.faces.len() / 8);
            for f in c.prims.iter().map(|p| p.face) {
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
