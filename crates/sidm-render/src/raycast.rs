//! Orthographic ray casting of a [`Scene`] from a set of [`View`]s: depth, normal and
//! Lambert-shaded images. The reference renderer: [`crate::raster`] gives the same images
//! faster and is the default ([`crate::Renderer`]).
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

use crate::render::{depth_of, light_dir, shade, Pixel, RenderOptions, ViewImages, ORIGIN_DISTANCE};
use crate::scene::{Beam, Scene, Shear};
use crate::views::View;
use crate::RenderError;
use glam::{vec3a, Vec3A};
use rayon::prelude::*;
use sidm_mesh::vec3::dot;

/// Side of the square pixel tiles traced together (rows of tiles are the parallel work
/// units); only the order of the work, never a pixel value, depends on it.
const TILE: usize = 16;

/// Padding (framing units) of a chunk box's shadow on the image plane: far above the f32
/// rounding of ray origins, so culling by shadows never drops a chunk a ray enters.
const SHADOW_PAD: f64 = 1e-4;

/// What all rays of one view share.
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

fn v3(a: [f64; 3]) -> Vec3A {
    vec3a(a[0] as f32, a[1] as f32, a[2] as f32)
}

impl Cam {
    fn new(v: &View, boxes: &[(Vec3A, Vec3A)]) -> Cam {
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
    }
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
    let boxes: Vec<(Vec3A, Vec3A)> = scene.chunk_boxes().collect();
    let cams: Vec<Cam> = views.iter().map(|v| Cam::new(v, &boxes)).collect();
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
    bands.into_par_iter().for_each(|(cam, j0, band)| trace_band(scene, cam, opts, j0, band));
    Ok(out)
}

/// Trace the band of rows from `j0` of one view, tile by tile.
fn trace_band(scene: &Scene, cam: &Cam, opts: &RenderOptions, j0: usize, band: &mut [Pixel]) {
    let (w, h) = (opts.width as usize, opts.height as usize);
    let (sx, sy) = opts.half_extents();
    let radius = scene.framing().radius;
    let px = |i: usize| (2.0 * (i as f64 + 0.5) / w as f64 - 1.0) * sx;
    let py = |j: usize| (1.0 - 2.0 * (j as f64 + 0.5) / h as f64) * sy;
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
                let o = [0, 1, 2].map(|k| x * cam.right[k] + y * cam.up[k] + ORIGIN_DISTANCE * cam.dir[k]);
                if let Some(hit) = scene.trace_beam(v3(o), &cam.beam, mask) {
                    band[dj * w + i] = Pixel {
                        depth: depth_of(hit.t as f64, radius),
                        normal: hit.normal.to_array(),
                        shade: shade(hit.normal.to_array(), cam.light.to_array(), opts.ambient),
                        face: hit.face,
                        backfacing: hit.face_normal.dot(cam.view_dir) < 0.0,
                    };
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::normals::NormalMode;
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
