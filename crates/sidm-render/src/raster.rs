//! Orthographic z-buffer rasterisation of a mesh: the same images as the ray caster
//! ([`crate::Scene`], [`crate::raycast`]), at a fraction of its cost.
//!
//! A visibility pass (`coverage.rs`: half-space rasterisation in fixed point,
//! sampled at pixel centres, nearest face per pixel), then one shading pass per covered
//! pixel, the "visibility buffer" of Burns & Hunt 2013:
//!
//! ```text
//! per view (views in parallel, each one task; output in view order):
//!   vis   = coverage::rasterize(faces)                 // depth (ray t) and face per pixel
//!   for each pixel with a face, by blocks of 1024 faces (the per-face data stays cached):
//!     t, b   = coverage::locate(face, pixel centre)    // ray parameter, barycentrics,
//!                                                      // from the unsnapped corners (f64)
//!     normal = shading normal at b (crate::normals), shade = ambient + (1 - ambient) |n . l|
//!     depth  = (t - (ORIGIN_DISTANCE - 1)) * radius ; backfacing = face normal . dir < 0
//! ```
//!
//! **Same images as the ray caster.** The projection is orthographic, so barycentrics
//! are linear in screen space and need no perspective correction; a pixel centre inside a
//! projected face is a ray through that centre hitting the face, and `t` is the hit's ray
//! parameter. Normal, shade, face and back-face flag are computed from a hit as
//! [`crate::render_views`] computes them (the shading normal by the same function). The
//! two differ where a pixel centre lies within the 1/256-pixel snapping of the corners
//! from an edge (snapping decides coverage only), in the f32 rounding of the ray caster's
//! hit, and between faces at equal depth (the rasteriser keeps the lowest face index, the
//! ray caster the first face its traversal meets). `tests/issue_22_raster.rs` bounds the
//! differences; scripts/validation.py `--renderers` measures them on the validation sweep.
//!
//! **Deterministic.** A view is one task that visits faces in index order, so the images
//! are bit-identical for any thread count.

use crate::coverage::{self, locate, Projected, Projector, Vert, Visibility};
use crate::framing::validate;
use crate::framing::Framing;
use crate::normals::NormalMode;
use crate::normals::{blend, corner_indices, corner_table, face_normal, normalize_or};
use crate::render::{depth_of, light_dir, shade, Pixel, RenderOptions, ViewImages};
use crate::reuse::{face_key, FaceKey};
use crate::views::View;
use crate::RenderError;
use glam::Vec3A;
use rayon::prelude::*;
use sidm_mesh::Mesh;

/// A mesh prepared for rasterisation in the frame of a [`Framing`]: vertices in framing
/// units (f32, as [`crate::Scene`] has them), faces, unit face normals and the corner
/// normals of [`NormalMode::Interpolated`].
pub struct RasterScene {
    framing: Framing,
    normals: NormalMode,
    verts: Vec<[f32; 3]>,
    faces: Vec<[u32; 3]>,
    /// What the shading pass reads of each face, in one record.
    shading: Vec<FaceShading>,
    /// Unit corner normals (zero where undefined), with [`NormalMode::Interpolated`].
    corner_table: Option<Vec<Vec3A>>,
}

/// The unit face normal and, with a corner table, the indices of the face's corners in it.
#[derive(Clone, Copy)]
struct FaceShading {
    normal: Vec3A,
    corners: [u32; 3],
}

impl RasterScene {
    /// Prepare `mesh` in the frame of `framing` (normally the source's).
    ///
    /// Errors: [`RenderError::EmptyMesh`], [`RenderError::IndexOutOfRange`],
    /// [`RenderError::NonFinite`] for meshes that break [`sidm_mesh::clean`]'s invariants.
    pub fn new(mesh: &Mesh, framing: &Framing, normals: NormalMode) -> Result<RasterScene, RenderError> {
        validate(mesh)?;
        let verts = mesh.positions.par_iter().map(|&p| framing.normalize(p).map(|c| c as f32)).collect();
        let faces = mesh.faces.len() as u32;
        let corner_table = corner_table(mesh, normals);
        let shading = (0..faces)
            .into_par_iter()
            .map(|f| FaceShading { normal: face_normal(mesh, f), corners: corner_indices(mesh, normals, f) })
            .collect();
        Ok(RasterScene {
            framing: *framing,
            normals,
            verts,
            faces: mesh.faces.clone(),
            shading,
            corner_table,
        })
    }

    /// The framing this scene was built in.
    pub fn framing(&self) -> &Framing {
        &self.framing
    }

    /// The normal mode it was built with.
    pub fn normal_mode(&self) -> NormalMode {
        self.normals
    }

    /// Number of faces.
    pub fn triangle_count(&self) -> usize {
        self.faces.len()
    }

    /// Per face, the key of what the shading pass reads of it ([`crate::reuse`]): corners
    /// in framing units, face normal, corner normals (with a corner table), as f32 bits.
    pub(crate) fn face_keys(&self) -> Vec<FaceKey> {
        let table = self.corner_table.as_deref();
        (0..self.faces.len())
            .into_par_iter()
            .map(|f| {
                let (face, shading) = (self.faces[f], self.shading[f]);
                let corners = face.map(|v| self.verts[v as usize]);
                let normals = shading.corners.map(|c| match table {
                    Some(t) => t.get(c as usize).map_or([0.0; 3], |n| n.to_array()),
                    None => [0.0; 3],
                });
                let normal = [shading.normal.to_array()];
                let words = corners.iter().chain(&normal).chain(&normals).flatten();
                face_key(words.map(|x| x.to_bits()))
            })
            .collect()
    }
}

/// Render `views` of `scene` by rasterisation: one [`ViewImages`] per view, in the order
/// given; views in parallel, bit-identical for any thread count. `opts.normals` must be
/// the scene's normal mode (else [`RenderError::InvalidOption`]).
pub fn rasterize_views(
    scene: &RasterScene,
    views: &[View],
    opts: &RenderOptions,
) -> Result<Vec<ViewImages>, RenderError> {
    check(scene, opts)?;
    let (w, h) = (opts.width as usize, opts.height as usize);
    Ok(views
        .par_iter()
        .map_init(Buffers::default, |buf, v| {
            let mut pixels = vec![Pixel::background(opts.background); w * h];
            let s = render_view(scene, v, opts, buf);
            for (n, &k) in s.pixel.iter().enumerate() {
                pixels[k as usize] = Pixel {
                    depth: depth_of(s.t[n], scene.framing.radius),
                    normal: s.normal[n],
                    shade: s.shade[n],
                    face: s.face[n],
                    backfacing: s.backfacing[n],
                };
            }
            ViewImages { view: *v, width: opts.width, height: opts.height, pixels }
        })
        .collect())
}

/// The option checks of [`rasterize_views`].
pub(crate) fn check(scene: &RasterScene, opts: &RenderOptions) -> Result<(), RenderError> {
    opts.validate()?;
    if opts.normals != scene.normals {
        return Err(RenderError::InvalidOption("the normal mode differs from the scene's".into()));
    }
    Ok(())
}

/// The working memory of one view, reused between the views of one task.
#[derive(Default)]
pub(crate) struct Buffers {
    proj: Vec<Vert>,
    vis: Visibility,
    shaded: Shaded,
}

impl Buffers {
    /// The nearest face per pixel of the last view rendered (`u32::MAX`: background).
    pub(crate) fn faces(&self) -> &[u32] {
        &self.vis.face
    }

    /// Trade the nearest-face buffer for `other` (the next visibility pass refills it).
    pub(crate) fn swap_faces(&mut self, other: &mut Vec<u32>) {
        std::mem::swap(&mut self.vis.face, other);
    }
}

/// The covered pixels of one view in [`gather`]'s order, one entry per pixel in each field.
#[derive(Default)]
pub(crate) struct Shaded {
    /// Row-major pixel index.
    pub(crate) pixel: Vec<u32>,
    pub(crate) face: Vec<u32>,
    /// Ray parameter (framing units, from `ORIGIN_DISTANCE` along the view direction).
    pub(crate) t: Vec<f64>,
    /// Unit shading normal.
    pub(crate) normal: Vec<[f32; 3]>,
    pub(crate) shade: Vec<f32>,
    pub(crate) backfacing: Vec<bool>,
    /// The face normal, where the blend of corner normals has no direction.
    fallback: Vec<[f32; 3]>,
    /// `face << 32 | row << 16 | column` per covered pixel, in [`gather`]'s order.
    keys: Vec<u64>,
    /// Per face block, where its keys start (then, after the scatter, end).
    starts: Vec<u32>,
}

impl Shaded {
    fn clear(&mut self) {
        self.pixel.clear();
        self.face.clear();
        self.t.clear();
        self.normal.clear();
        self.shade.clear();
        self.backfacing.clear();
        self.fallback.clear();
    }
}

/// Render one view: its covered pixels, shaded. Options checked by the caller ([`check`]).
pub(crate) fn render_view<'b>(
    scene: &RasterScene,
    view: &View,
    opts: &RenderOptions,
    buf: &'b mut Buffers,
) -> &'b Shaded {
    visibility(scene, view, opts, buf);
    shade_pixels(scene, view, opts, buf, |_| false)
}

/// The visibility pass of one view: then [`Buffers::faces`] has the nearest face per pixel.
pub(crate) fn visibility(scene: &RasterScene, view: &View, opts: &RenderOptions, buf: &mut Buffers) {
    let (w, h) = (opts.width as usize, opts.height as usize);
    let pr = Projector::new(view, opts);
    coverage::project(&scene.verts, &pr, &mut buf.proj);
    let m = Projected { faces: &scene.faces, verts: &scene.verts, proj: &buf.proj, pr: &pr };
    coverage::rasterize(&m, (w, h), &mut buf.vis);
}

/// The shading pass after [`visibility`]: the covered pixels shaded, but those where
/// `skip(pixel)` (whose shading the caller has).
pub(crate) fn shade_pixels<'b>(
    scene: &RasterScene,
    view: &View,
    opts: &RenderOptions,
    buf: &'b mut Buffers,
    skip: impl Fn(usize) -> bool,
) -> &'b Shaded {
    let w = opts.width as usize;
    let pr = Projector::new(view, opts);
    let m = Projected { faces: &scene.faces, verts: &scene.verts, proj: &buf.proj, pr: &pr };
    gather(scene, &m, view, w, &buf.vis, &mut buf.shaded, skip);
    let v3 = |a: [f64; 3]| [a[0] as f32, a[1] as f32, a[2] as f32];
    finish(&mut buf.shaded, v3(light_dir(view)), opts.ambient, scene.corner_table.is_some());
    &buf.shaded
}

/// Faces per block of [`gather`]'s order: their shading data (and their corners' projected
/// vertices, in a mesh of good locality) stays in the L2 cache.
const FACE_BLOCK_BITS: u32 = 10;

/// The first half of the shading pass, per covered pixel: face, ray parameter, back-face
/// flag and the (unnormalised) blend of its corner normals. The pixels are taken by blocks
/// of 2^FACE_BLOCK_BITS faces (a counting sort; in pixel order inside a block), so the
/// per-face data is read block by block instead of at random over the whole mesh.
fn gather(
    scene: &RasterScene,
    m: &Projected<'_>,
    view: &View,
    w: usize,
    vis: &Visibility,
    out: &mut Shaded,
    skip: impl Fn(usize) -> bool,
) {
    let view_dir = Vec3A::from(view.dir.map(|c| c as f32));
    let table = scene.corner_table.as_deref();
    out.clear();
    let blocks = (scene.faces.len() >> FACE_BLOCK_BITS) + 1;
    out.starts.clear();
    out.starts.resize(blocks + 1, 0);
    let wanted = |k: usize, f: u32| f != u32::MAX && !skip(k);
    for (k, &f) in vis.face.iter().enumerate() {
        if wanted(k, f) {
            out.starts[(f >> FACE_BLOCK_BITS) as usize + 1] += 1;
        }
    }
    for b in 0..blocks {
        out.starts[b + 1] += out.starts[b];
    }
    out.keys.clear();
    out.keys.resize(out.starts[blocks] as usize, 0);
    for (j, row) in vis.face.chunks_exact(w).enumerate() {
        for (i, &f) in row.iter().enumerate().filter(|(i, &f)| wanted(j * w + i, f)) {
            let slot = &mut out.starts[(f >> FACE_BLOCK_BITS) as usize];
            out.keys[*slot as usize] = (u64::from(f) << 32) | ((j as u64) << 16) | i as u64;
            *slot += 1;
        }
    }
    for &key in &out.keys {
        let (f, j, i) = ((key >> 32) as u32, (key >> 16) as u16 as usize, key as u16 as usize);
        let (t, b) = locate(m, scene.faces[f as usize], (i, j));
        let face = scene.shading[f as usize];
        out.pixel.push((j * w + i) as u32);
        out.face.push(f);
        out.t.push(t);
        out.backfacing.push(face.normal.dot(view_dir) < 0.0);
        out.fallback.push(face.normal.to_array());
        out.normal.push(match table {
            None => face.normal.to_array(),
            Some(table) => blend(table, face.corners, face.normal, b),
        });
    }
}

/// The second half: normalise the blends (unless they are face normals already) and
/// shade. A plain loop over arrays, which the compiler vectorises; the same operations as
/// [`crate::normals::shading_normal`] and [`shade`], so the same bits.
fn finish(s: &mut Shaded, light: [f32; 3], ambient: f32, blended: bool) {
    if blended {
        for (n, &fallback) in s.normal.iter_mut().zip(&s.fallback) {
            *n = normalize_or(*n, fallback);
        }
    }
    s.shade.extend(s.normal.iter().map(|&n| shade(n, light, ambient)));
}
