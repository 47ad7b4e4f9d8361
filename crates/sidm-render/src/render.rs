//! Orthographic ray casting of a [`Scene`] from a set of [`View`]s: depth, normal and
//! Lambert-shaded images.
//!
//! ```text
//! s      = margin * max(1, w/h) , margin * max(1, h/w)          // half extents, framing units
//! per view: shadow[k] = box of chunk k projected on (right, up), padded by SHADOW_PAD
//! for every (view, band of 16 rows) in parallel (rayon over bands, fixed order of output):
//!   for each 16 x 16 tile of the band:
//!     mask = chunks whose shadow overlaps the tile's pixel centres  // none: background
//!     for each pixel (row, col) of the tile:
//!       x, y   = pixel centre in [-s, s] (row 0 at the top)
//!       origin = x * right + y * up + ORIGIN_DISTANCE * dir        // framing units
//!       hit    = scene.trace(origin, -dir), chunks in mask only
//!       depth  = (t - (ORIGIN_DISTANCE - 1)) * radius              // from the tangent plane
//!       shade  = ambient + (1 - ambient) * |n . l|                  // two-sided Lambert
//! ```
//!
//! A ray can only enter a chunk's box inside the box's shadow, so the mask drops no hit.
//! Every pixel is computed independently from the scene and its coordinates, so the output
//! is bit-identical for any number of threads (and to tracing every chunk per pixel).

use crate::scene::{Beam, NormalMode, Scene, Shear};
use crate::views::{normalize, View};
use crate::RenderError;
use glam::{vec3a, Vec3A};
use image::{GrayImage, Luma, Rgb, RgbImage};
use rayon::prelude::*;

/// Rays start this far (framing units) from the centre, along the view direction: the
/// source lies within distance 1, and a compared mesh may stick out of the source's sphere
/// by up to 3 radii towards the camera before it is clipped.
pub const ORIGIN_DISTANCE: f64 = 4.0;

/// The light direction in camera coordinates `(right, up, towards camera)`, before
/// normalisation: a headlight raised to the upper right, so that faces seen head-on are
/// not all equally bright and silhouettes keep some shading.
pub const LIGHT_CAMERA: [f64; 3] = [0.3, 0.5, 1.0];

/// Side of the square pixel tiles traced together (rows of tiles are the parallel work
/// units); only the order of the work, never a pixel value, depends on it.
const TILE: usize = 16;

/// Padding (framing units) of a chunk box's shadow on the image plane: far above the f32
/// rounding of ray origins, so culling by shadows never drops a chunk a ray enters.
const SHADOW_PAD: f64 = 1e-4;

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Options of [`render_views`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderOptions {
    /// Image width in pixels (default 256).
    pub width: u32,
    /// Image height in pixels (default 256).
    pub height: u32,
    /// The image's shorter side spans `2 * margin` framing radii (default 1.05): the source's
    /// bounding sphere fits with 5 % room.
    pub margin: f64,
    /// Face (flat, default) or interpolated (smooth) normals.
    pub normals: NormalMode,
    /// Ambient term of the shading, in [0, 1] (default 0.15).
    pub ambient: f32,
    /// Shade value of pixels where no surface is hit, in [0, 1] (default 0.0, black).
    pub background: f32,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: 256,
            height: 256,
            margin: 1.05,
            normals: NormalMode::Face,
            ambient: 0.15,
            background: 0.0,
        }
    }
}

impl RenderOptions {
    /// Check the ranges documented on the fields.
    pub fn validate(&self) -> Result<(), RenderError> {
        let bad = |m: &str| Err(RenderError::InvalidOption(m.to_string()));
        if self.width == 0 || self.height == 0 || self.width > 16384 || self.height > 16384 {
            return bad("image width and height must be in 1..=16384");
        }
        if !(self.margin.is_finite() && self.margin > 0.0) {
            return bad("margin must be a positive number");
        }
        if !(0.0..=1.0).contains(&self.ambient) {
            return bad("ambient must be in [0, 1]");
        }
        if !(0.0..=1.0).contains(&self.background) {
            return bad("background must be in [0, 1]");
        }
        Ok(())
    }

    /// Half extents `(sx, sy)` of the image plane in framing units (square pixels).
    pub fn half_extents(&self) -> (f64, f64) {
        let (w, h) = (self.width as f64, self.height as f64);
        (self.margin * (w / h).max(1.0), self.margin * (h / w).max(1.0))
    }
}

/// One pixel of a rendered view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pixel {
    /// Distance along the ray from the plane tangent to the framing sphere on the camera
    /// side, in mesh units (0 at the front of the sphere, `2 * radius` at its back;
    /// negative where a compared mesh sticks out). `f32::INFINITY` where nothing is hit.
    pub depth: f32,
    /// Unit shading normal in world orientation, *not* flipped towards the viewer (so a
    /// flipped face shows in a normal comparison); zero where nothing is hit.
    pub normal: [f32; 3],
    /// `ambient + (1 - ambient) * |n . l|`, or the background value.
    pub shade: f32,
    /// The face hit (index into the mesh's faces), `u32::MAX` where nothing is hit.
    pub face: u32,
    /// The face hit turns its back to the camera (`face normal . dir < 0`).
    pub backfacing: bool,
}

impl Pixel {
    /// A background pixel with shade `background`.
    pub fn background(background: f32) -> Pixel {
        Pixel { depth: f32::INFINITY, normal: [0.0; 3], shade: background, face: u32::MAX, backfacing: false }
    }

    /// Whether a surface was hit.
    #[inline]
    pub fn covered(&self) -> bool {
        self.face != u32::MAX
    }
}

/// The images of one view, row-major, row 0 at the top.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewImages {
    pub view: View,
    pub width: u32,
    pub height: u32,
    /// `width * height` pixels, index `row * width + col`.
    pub pixels: Vec<Pixel>,
}

impl ViewImages {
    /// Number of pixels where a surface was hit.
    pub fn covered_pixels(&self) -> usize {
        self.pixels.iter().filter(|p| p.covered()).count()
    }

    /// Number of covered pixels whose face turns its back to the camera.
    pub fn backfacing_pixels(&self) -> usize {
        self.pixels.iter().filter(|p| p.backfacing).count()
    }

    /// The shaded image as 8-bit gray, `round(255 * shade)` (what the SSIM compares).
    pub fn shade_gray(&self) -> GrayImage {
        GrayImage::from_fn(self.width, self.height, |x, y| {
            let s = self.pixels[(y * self.width + x) as usize].shade;
            Luma([(s.clamp(0.0, 1.0) * 255.0).round() as u8])
        })
    }

    /// The normal image as RGB, `round(255 * (n + 1) / 2)`; background black.
    pub fn normal_rgb(&self) -> RgbImage {
        RgbImage::from_fn(self.width, self.height, |x, y| {
            let p = &self.pixels[(y * self.width + x) as usize];
            if !p.covered() {
                return Rgb([0, 0, 0]);
            }
            Rgb(p.normal.map(|c| ((c + 1.0) * 0.5 * 255.0).round().clamp(0.0, 255.0) as u8))
        })
    }

    /// The depth image as gray: near (depth 0) white, `far` and beyond dark, background
    /// black. `far` in mesh units (e.g. `2 * framing.radius`).
    pub fn depth_gray(&self, far: f32) -> GrayImage {
        GrayImage::from_fn(self.width, self.height, |x, y| {
            let p = &self.pixels[(y * self.width + x) as usize];
            if !p.covered() {
                return Luma([0]);
            }
            let k = (1.0 - p.depth / far).clamp(0.0, 1.0);
            Luma([(40.0 + 215.0 * k).round() as u8])
        })
    }
}

/// The light direction in world coordinates for `view` (unit).
pub fn light_dir(view: &View) -> [f64; 3] {
    let [lr, lu, ld] = LIGHT_CAMERA;
    normalize([0, 1, 2].map(|k| lr * view.right[k] + lu * view.up[k] + ld * view.dir[k]))
}

/// Render `views` of `scene`: one [`ViewImages`] per view, in the order given.
/// Parallel over bands of rows of all views; bit-identical for any thread count.
pub fn render_views(
    scene: &Scene,
    views: &[View],
    opts: &RenderOptions,
) -> Result<Vec<ViewImages>, RenderError> {
    opts.validate()?;
    let (w, h) = (opts.width as usize, opts.height as usize);
    let (sx, sy) = opts.half_extents();
    let radius = scene.framing().radius;
    let v3 = |a: [f64; 3]| vec3a(a[0] as f32, a[1] as f32, a[2] as f32);
    struct Cam {
        right: [f64; 3],
        up: [f64; 3],
        dir: [f64; 3],
        beam: Beam,
        view_dir: Vec3A,
        light: Vec3A,
        /// Per chunk, `[x_lo, x_hi, y_lo, y_hi]`: the box's projection on the image plane
        /// (framing units), padded.
        shadows: Vec<[f64; 4]>,
    }
    let boxes: Vec<(Vec3A, Vec3A)> = scene.chunk_boxes().collect();
    let cams: Vec<Cam> = views
        .iter()
        .map(|v| {
            let ray_dir = -v3(v.dir);
            let shadows = boxes
                .iter()
                .map(|&(lo, hi)| {
                    let mut r = [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY];
                    for corner in 0..8 {
                        let p = [0, 1, 2].map(|k| if corner & (1 << k) == 0 { lo[k] } else { hi[k] } as f64);
                        let (x, y) = (dot(p, v.right), dot(p, v.up));
                        r = [r[0].min(x), r[1].max(x), r[2].min(y), r[3].max(y)];
                    }
                    [r[0] - SHADOW_PAD, r[1] + SHADOW_PAD, r[2] - SHADOW_PAD, r[3] + SHADOW_PAD]
                })
                .collect();
            Cam {
                right: v.right,
                up: v.up,
                dir: v.dir,
                beam: Beam::new(ray_dir, Shear::new(ray_dir)),
                view_dir: v3(v.dir),
                light: v3(light_dir(v)),
                shadows,
            }
        })
        .collect();
    let mut out: Vec<ViewImages> = views
        .iter()
        .map(|v| ViewImages {
            view: *v,
            width: opts.width,
            height: opts.height,
            pixels: vec![Pixel::background(opts.background); w * h],
        })
        .collect();
    // Work unit: a band of TILE rows of one view, traced tile by tile (TILE x TILE pixels);
    // a tile only tests the chunks whose shadow overlaps it.
    let mut bands: Vec<(&Cam, usize, &mut [Pixel])> = Vec::with_capacity(views.len() * h.div_ceil(TILE));
    for (cam, img) in cams.iter().zip(out.iter_mut()) {
        bands.extend(img.pixels.chunks_mut(w * TILE).enumerate().map(|(b, band)| (cam, b * TILE, band)));
    }
    let px = |i: usize| (2.0 * (i as f64 + 0.5) / w as f64 - 1.0) * sx;
    let py = |j: usize| (1.0 - 2.0 * (j as f64 + 0.5) / h as f64) * sy;
    bands.into_par_iter().for_each(|(cam, j0, band)| {
        let rows = band.len() / w;
        for i0 in (0..w).step_by(TILE) {
            let i1 = (i0 + TILE).min(w);
            let (x_lo, x_hi, y_lo, y_hi) = (px(i0), px(i1 - 1), py(j0 + rows - 1), py(j0));
            let mut mask = 0u8;
            for (k, s) in cam.shadows.iter().enumerate() {
                if s[0] <= x_hi && x_lo <= s[1] && s[2] <= y_hi && y_lo <= s[3] {
                    mask |= 1 << k;
                }
            }
            if mask == 0 {
                continue;
            }
            for dj in 0..rows {
                let y = py(j0 + dj);
                for i in i0..i1 {
                    let x = px(i);
                    let o =
                        [0, 1, 2].map(|k| x * cam.right[k] + y * cam.up[k] + ORIGIN_DISTANCE * cam.dir[k]);
                    if let Some(hit) = scene.trace_beam(v3(o), &cam.beam, mask) {
                        let lambert = hit.normal.dot(cam.light).abs();
                        band[dj * w + i] = Pixel {
                            depth: ((hit.t as f64 - (ORIGIN_DISTANCE - 1.0)) * radius) as f32,
                            normal: hit.normal.to_array(),
                            shade: opts.ambient + (1.0 - opts.ambient) * lambert,
                            face: hit.face,
                            backfacing: hit.face_normal.dot(cam.view_dir) < 0.0,
                        };
                    }
                }
            }
        }
    });
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::views::fibonacci_views;
    use crate::Framing;

    #[test]
    fn culled_tiles_give_the_pixels_of_tracing_every_chunk() {
        // 2 * 600 * 300 = 360,000 faces: 8 chunks; the hole and the corners are background.
        // 40 px: the last tile of each band and the last band are partial.
        let m = sidm_mesh::shapes::torus(1.0, 0.35, 600, 300);
        let framing = Framing::of(&m).unwrap();
        let opts =
            RenderOptions { width: 40, height: 40, normals: NormalMode::Interpolated, ..Default::default() };
        let scene = Scene::new(&m, &framing, opts.normals).unwrap();
        assert_eq!(scene.chunk_count(), 8);
        let views = fibonacci_views(4);
        let images = render_views(&scene, &views, &opts).unwrap();
        let (sx, sy) = opts.half_extents();
        let (mut hits, mut misses) = (0, 0);
        for (v, img) in views.iter().zip(&images) {
            let dir = -vec3a(v.dir[0] as f32, v.dir[1] as f32, v.dir[2] as f32);
            let shear = Shear::new(dir);
            for j in 0..40 {
                for i in 0..40 {
                    let x = (2.0 * (i as f64 + 0.5) / 40.0 - 1.0) * sx;
                    let y = (1.0 - 2.0 * (j as f64 + 0.5) / 40.0) * sy;
                    let o = [0, 1, 2].map(|k| x * v.right[k] + y * v.up[k] + ORIGIN_DISTANCE * v.dir[k]);
                    let o = vec3a(o[0] as f32, o[1] as f32, o[2] as f32);
                    let p = &img.pixels[j * 40 + i];
                    match scene.trace(o, dir, &shear) {
                        Some(hit) => {
                            hits += 1;
                            assert_eq!(
                                (p.face, p.normal),
                                (hit.face, hit.normal.to_array()),
                                "view {} ({i}, {j})",
                                v.index
                            );
                        }
                        None => {
                            misses += 1;
                            assert!(!p.covered(), "view {} ({i}, {j})", v.index);
                        }
                    }
                }
            }
        }
        assert!(hits > 1000 && misses > 1000, "{hits} hits, {misses} misses");
    }
}
