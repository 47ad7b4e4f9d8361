//! A mesh prepared for ray casting: triangles in framing units, an obvhs CWBVH over them,
//! and the per-face (and optionally per-corner) normals the shader reads.
//!
//! ```text
//! tri_f   = (positions - framing.center) / framing.radius, as f32   // re-centred: f32 is safe
//! bvh     = obvhs::cwbvh::build_cwbvh_from_tris(tris, fast_build)   // single-threaded build
//! tris    = tris reordered by bvh.primitive_indices                 // leaf order: no indirection
//! hit(ray)= bvh.ray_traverse(ray, |ray, i| watertight(tris[i], ray)) // obvhs traversal
//! ```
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
use glam::{Vec3A, vec3a};
use obvhs::cwbvh::builder::build_cwbvh_from_tris;
use obvhs::cwbvh::CwBvh;
use obvhs::ray::{Ray, RayHit};
use obvhs::triangle::Triangle;
use obvhs::BvhBuildParams;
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

/// A mesh ready for ray casting in the frame of a [`Framing`].
pub struct Scene {
    framing: Framing,
    bvh: CwBvh,
    /// Triangles in BVH leaf order (`tris[i]` is face `bvh.primitive_indices[i]`).
    tris: Vec<Triangle>,
    /// Unit face normals in BVH leaf order.
    face_normals: Vec<Vec3A>,
    /// Unit corner normals in BVH leaf order, for [`NormalMode::Interpolated`].
    corner_normals: Option<Vec<[Vec3A; 3]>>,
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
            mesh.faces.iter().map(|&[a, b, c]| Triangle { v0: p(a), v1: p(b), v2: p(c) }).collect();
        let bvh = build_cwbvh_from_tris(&tris, BvhBuildParams::fast_build(), &mut Duration::default());
        let order = &bvh.primitive_indices;
        let tris: Vec<Triangle> = order.iter().map(|&i| tris[i as usize]).collect();

        let cross_of = |f: usize| {
            let [a, b, c] = mesh.faces[f].map(|v| mesh.positions[v as usize]);
            let (u, w) = (sub(b, a), sub(c, a));
            [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]]
        };
        let face_normals: Vec<Vec3A> = order.iter().map(|&f| unit_or_zero(cross_of(f as usize))).collect();

        let corner_normals = match normals {
            NormalMode::Face => None,
            NormalMode::Interpolated => {
                let corner: Box<dyn Fn(usize, usize) -> [f64; 3]> = match &mesh.normals {
                    Some(w) if w.corners.len() == mesh.faces.len() => Box::new(move |f, k| w.corner(f, k)),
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
                        Box::new(move |f, k| acc[mesh.faces[f][k] as usize])
                    }
                };
                Some(
                    order
                        .iter()
                        .zip(&face_normals)
                        .map(|(&f, &fnorm)| {
                            [0, 1, 2].map(|k| {
                                let n = unit_or_zero(corner(f as usize, k));
                                if n == Vec3A::ZERO {
                                    fnorm
                                } else {
                                    n
                                }
                            })
                        })
                        .collect(),
                )
            }
        };
        Ok(Scene { framing: *framing, bvh, tris, face_normals, corner_normals })
    }

    /// The framing this scene was built in.
    pub fn framing(&self) -> &Framing {
        &self.framing
    }

    /// Number of triangles in the BVH (= faces of the mesh).
    pub fn triangle_count(&self) -> usize {
        self.tris.len()
    }

    /// The closest hit of the ray `origin + t * dir` (framing units, `dir` of unit length),
    /// `t` in `(0, inf)`. `shear` must be [`Shear::new`]`(dir)`.
    pub fn trace(&self, origin: Vec3A, dir: Vec3A, shear: &Shear) -> Option<Hit> {
        // `+ 0.0` turns a -0.0 component into +0.0: obvhs inverts it to -1/EPS but orders
        // the node test by `dir < 0` (false for -0.0), and then misses every node.
        let dir = dir + Vec3A::ZERO;
        let ray = Ray::new(origin, dir, 0.0, f32::INFINITY);
        let mut hit = RayHit::none();
        let tris = &self.tris;
        if !self.bvh.ray_traverse(ray, &mut hit, |r, i| shear.intersect(&tris[i], r.origin, r.tmax).0) {
            return None;
        }
        let i = hit.primitive_id as usize;
        let face_normal = self.face_normals[i];
        let normal = match &self.corner_normals {
            None => face_normal,
            Some(cn) => {
                let (_, b) = shear.intersect(&tris[i], origin, f32::INFINITY);
                let n = cn[i][0] * b[0] + cn[i][1] * b[1] + cn[i][2] * b[2];
                let n = n.normalize_or_zero();
                if n == Vec3A::ZERO {
                    face_normal
                } else {
                    n
                }
            }
        };
        Some(Hit { face: self.bvh.primitive_indices[i], t: hit.t, face_normal, normal })
    }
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
