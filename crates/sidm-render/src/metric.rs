//! Image-space error between a source mesh and another mesh (issue 8): both rendered from
//! the same views with the source's framing, compared per view.
//!
//! ```text
//! prepare(source):  framing = Framing::of(source); views = fibonacci_views(K)
//!                   images_s = render(Scene(source, framing), views)        // cached
//! compare(other):   images_o = render(Scene(other, framing), views)
//!   per view v:     ssim_v        = image_compare MSSIMSimple(gray_s, gray_o)
//!                   ssim_object_v = the same, on the crop to the union bounding box of
//!                                   both coverages (aligned to the 8x8 window grid)
//!                   normal diff   = angle(n_s, n_o) where both hit; pi/2 where one hits
//!   ssim_mean = mean_v ssim_v; ssim_min = min_v ssim_v (worst_view = first argmin)
//!   normal_diff_mean = sum of per-pixel normal diffs / pixels covered by either (pooled)
//! ```
//!
//! A stop rule evaluates many checkpoints against one source: build a [`PreparedSource`]
//! once and call [`PreparedSource::compare`] per checkpoint. With the default renderer
//! ([`Renderer::Raster`]) a checkpoint costs one [`RasterScene`] (vertices, normals) and
//! K rasterised views, each compared as soon as it is drawn (views in parallel, results
//! in view order); the SSIM ([`crate::ssim`]) skips windows equal to the source's.

use crate::framing::Framing;
use crate::normals::NormalMode;
use crate::raster::{self, Buffers, RasterScene};
use crate::raycast::render_views;
use crate::render::{RenderOptions, Renderer, ViewImages};
use crate::render_mesh::render_mesh;
use crate::reuse::{unchanged, FaceKey, ProbeCache, ViewCache};
use crate::samples::{Samples, BACKFACING, COVERED};
use crate::scene::Scene;
use crate::ssim::{mean_score, window_scores, window_scores_reusing, WINDOW};
use crate::views::{fibonacci_views, View};
use crate::RenderError;
use rayon::prelude::*;
use sidm_mesh::Mesh;
use std::sync::Mutex;

/// Probe caches a [`PreparedSource`] keeps (about 22 MB each at 24 views of 256 px).
const CACHES: usize = 2;

/// Window size of image-compare's `MSSIMSimple` (non-overlapping square windows).
pub const SSIM_WINDOW: u32 = WINDOW as u32;

/// Options of the image metric.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImageOptions {
    /// Image size, margin, normal mode, shading constants. The default differs from
    /// [`RenderOptions::default`] in one field: interpolated normals. With one ray per pixel,
    /// flat shading of a mesh with many faces per pixel samples facet orientations almost at
    /// random, so SSIM would measure aliasing noise rather than shape; and LODs are displayed
    /// with vertex normals. Flat shading is harsh even on coarse facets: icosphere(3) vs
    /// icosphere(4) at 256 px scores SSIM 0.78 flat and 0.976 smooth.
    pub render: RenderOptions,
    /// Number of Fibonacci views (default 24).
    pub views: usize,
}

impl Default for ImageOptions {
    fn default() -> Self {
        ImageOptions {
            render: RenderOptions { normals: NormalMode::Interpolated, ..RenderOptions::default() },
            views: 24,
        }
    }
}

/// The error of one view.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewError {
    /// View index (into [`fibonacci_views`]).
    pub view: usize,
    /// Direction from the framing centre to the camera.
    pub dir: [f64; 3],
    /// SSIM of the shaded images over the whole frame (image-compare's score; 1 = equal).
    pub ssim: f64,
    /// SSIM over the bounding box of the pixels either image covers (widened to the 8×8
    /// window grid): much less diluted by empty background, so closer to comparable between
    /// meshes that fill the frame differently. 1 when neither image shows anything.
    pub ssim_object: f64,
    /// Mean normal angle difference (radians) over pixels covered by either mesh; a pixel
    /// covered by only one counts pi/2. 0 when neither covers any pixel.
    pub normal_diff_mean: f64,
    /// Pixels covered by either mesh.
    pub covered_either: usize,
    /// Pixels covered by exactly one of the two meshes (silhouette change).
    pub coverage_mismatch: usize,
    /// Pixels where the other mesh shows a back face (flipped faces, or an open mesh seen
    /// from behind; compare with the source's count).
    pub backfacing_other: usize,
    /// The same count for the source.
    pub backfacing_source: usize,
}

/// The image-space error of a mesh against a source (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct ImageError {
    /// Mean over views of [`ViewError::ssim`].
    pub ssim_mean: f64,
    /// Minimum over views of [`ViewError::ssim`].
    pub ssim_min: f64,
    /// The view with the lowest SSIM (the first one on ties).
    pub worst_view: usize,
    /// Mean over views of [`ViewError::ssim_object`].
    pub ssim_object_mean: f64,
    /// Normal angle difference (radians) pooled over all pixels covered by either mesh in
    /// any view.
    pub normal_diff_mean: f64,
    /// One entry per view, in view order.
    pub per_view: Vec<ViewError>,
}

impl ImageError {
    /// `1 - ssim_mean`: the quantity an image budget bounds.
    pub fn error(&self) -> f64 {
        1.0 - self.ssim_mean
    }
}

/// A source mesh rendered once: its framing, views, options and images, reused by every
/// [`PreparedSource::compare`].
pub struct PreparedSource {
    framing: Framing,
    views: Vec<View>,
    opts: ImageOptions,
    images: Vec<ViewImages>,
    samples: Vec<Samples>,
    /// The last probes' views, for [`crate::reuse`]: each comparison takes one (the
    /// newest) while it runs, so two running side by side (a stop rule's pipeline) both
    /// reuse; at most [`CACHES`] are kept.
    cache: Mutex<Vec<ProbeCache>>,
}

impl PreparedSource {
    /// Frame, build and render the source. Errors as [`Framing::of`], or
    /// [`RenderError::InvalidOption`] for bad options (zero views, zero image size, ...).
    pub fn new(source: &Mesh, opts: &ImageOptions) -> Result<PreparedSource, RenderError> {
        if opts.views == 0 {
            return Err(RenderError::InvalidOption("views must be at least 1".into()));
        }
        opts.render.validate()?;
        let framing = Framing::of(source)?;
        let views = fibonacci_views(opts.views);
        let images = render_mesh(source, &framing, &views, &opts.render)?;
        let samples = images.iter().map(Samples::of).collect();
        Ok(PreparedSource { framing, views, opts: *opts, images, samples, cache: Mutex::new(Vec::new()) })
    }

    /// The source's framing (pass it to [`crate::contact_sheet`] to show LODs the same way).
    pub fn framing(&self) -> &Framing {
        &self.framing
    }

    /// The views used.
    pub fn views(&self) -> &[View] {
        &self.views
    }

    /// The options used.
    pub fn options(&self) -> &ImageOptions {
        &self.opts
    }

    /// The source's rendered images, one per view.
    pub fn images(&self) -> &[ViewImages] {
        &self.images
    }

    /// Render `other` with the source's framing and views and compare. With the
    /// rasteriser, pixels that show what they showed in the previous comparison are copied
    /// from it ([`crate::reuse`]; the result is the same bits either way).
    pub fn compare(&self, other: &Mesh) -> Result<ImageError, RenderError> {
        let opts = &self.opts.render;
        let (w, h) = (opts.width as usize, opts.height as usize);
        let sources = self.views.par_iter().zip(self.samples.par_iter());
        let per_view = match opts.renderer {
            Renderer::Raster => {
                let scene = RasterScene::new(other, &self.framing, opts.normals)?;
                raster::check(&scene, opts)?;
                let keys = scene.face_keys();
                let taken = self.cache.lock().ok().and_then(|mut c| c.pop());
                let mut cache = taken.unwrap_or_else(|| ProbeCache::empty(self.views.len()));
                let last_keys = std::mem::take(&mut cache.keys);
                let per_view = sources
                    .zip(cache.views.par_iter_mut())
                    .map_init(
                        || (Buffers::default(), Samples::default()),
                        |(buf, o), ((v, s), c)| {
                            let probe = Probe { scene: &scene, keys: &keys, last_keys: &last_keys };
                            probe.view(v, opts, buf, o, s, c)
                        },
                    )
                    .collect();
                cache.keys = keys;
                if let Ok(mut kept) = self.cache.lock() {
                    if kept.len() == CACHES {
                        kept.remove(0);
                    }
                    kept.push(cache);
                }
                per_view
            }
            Renderer::RayCast => {
                let images =
                    render_views(&Scene::new(other, &self.framing, opts.normals)?, &self.views, opts)?;
                let others = images.par_iter().map(Samples::of);
                sources
                    .zip(others)
                    .map(|((v, s), mut o)| {
                        fill_angles(s, &mut o);
                        compare_view(v, s, &o, &window_scores(&s.gray, &o.gray, w, h), (w, h))
                    })
                    .collect()
            }
        };
        Ok(summarize(per_view))
    }
}

/// One rasterised comparison: the compared mesh's scene and face keys, and the keys of the
/// previous comparison's mesh (that the view caches index).
struct Probe<'a> {
    scene: &'a RasterScene,
    keys: &'a [FaceKey],
    last_keys: &'a [FaceKey],
}

impl Probe<'_> {
    /// Render view `v` into `o`, copying from `c` what did not change, compare it with the
    /// source's samples `s`, and leave this view in `c` for the next comparison.
    fn view(
        &self,
        v: &View,
        opts: &RenderOptions,
        buf: &mut Buffers,
        o: &mut Samples,
        s: &Samples,
        c: &mut ViewCache,
    ) -> (ViewError, f64) {
        let (w, h) = (opts.width as usize, opts.height as usize);
        o.reset(w * h, opts.background);
        raster::visibility(self.scene, v, opts, buf);
        let hits = &mut o.hits;
        hits.clear();
        hits.extend(
            buf.faces()
                .iter()
                .enumerate()
                .map(|(k, &f)| f != u32::MAX && unchanged(c, self.last_keys, k, &self.keys[f as usize])),
        );
        let p = raster::shade_pixels(self.scene, v, opts, buf, |k| o.hits[k]);
        for (n, &k) in p.pixel.iter().enumerate() {
            let k = k as usize;
            o.set(k, p.shade[n], p.normal[n], p.backfacing[n]);
            o.angle[k] =
                if s.flags[k] & COVERED != 0 { angle_or_zero(s.normal[k], p.normal[n]) } else { 0.0 };
        }
        for k in 0..w * h {
            if o.hits[k] {
                o.copy(k, &c.samples);
            }
        }
        let last = (!c.scores.is_empty()).then(|| (&c.samples.gray[..], &c.scores[..]));
        let scores = window_scores_reusing(&s.gray, &o.gray, w, h, last);
        let result = compare_view(v, s, o, &scores, (w, h));
        buf.swap_faces(&mut c.face);
        std::mem::swap(&mut c.samples, o);
        c.scores = scores;
        result
    }
}

/// `PreparedSource::new(source, opts)?.compare(other)`: the one-shot form.
pub fn image_error(source: &Mesh, other: &Mesh, opts: &ImageOptions) -> Result<ImageError, RenderError> {
    PreparedSource::new(source, opts)?.compare(other)
}

/// Compare two sets of images of the same views (same sizes, same order), e.g. both
/// rendered by [`render_views`] with one framing.
///
/// Errors: [`RenderError::InvalidOption`] when the sets do not match (count, size, views).
pub fn compare_images(source: &[ViewImages], other: &[ViewImages]) -> Result<ImageError, RenderError> {
    let matches = source.len() == other.len()
        && !source.is_empty()
        && source
            .iter()
            .zip(other)
            .all(|(a, b)| a.width == b.width && a.height == b.height && a.view == b.view);
    if !matches {
        return Err(RenderError::InvalidOption("image sets differ in count, size or views".into()));
    }
    let per_view = source
        .par_iter()
        .zip(other)
        .map(|(s, o)| {
            let (w, h) = (s.width as usize, s.height as usize);
            let (s, v, mut o) = (Samples::of(s), s.view, Samples::of(o));
            fill_angles(&s, &mut o);
            compare_view(&v, &s, &o, &window_scores(&s.gray, &o.gray, w, h), (w, h))
        })
        .collect();
    Ok(summarize(per_view))
}

/// `other.angle` where both cover a pixel, from the normals.
fn fill_angles(source: &Samples, other: &mut Samples) {
    other.angle.resize(other.flags.len(), 0.0);
    for (k, (&a, &b)) in source.flags.iter().zip(&other.flags).enumerate() {
        if a & b & COVERED != 0 {
            other.angle[k] = angle_or_zero(source.normal[k], other.normal[k]);
        }
    }
}

/// The error of one view: the source's samples against the other mesh's in the same
/// view (with their angles, [`Samples::angle`]) and the window scores of the two gray
/// images; with the sum of the per-pixel normal differences.
fn compare_view(
    view: &View,
    source: &Samples,
    other: &Samples,
    scores: &[f64],
    (w, h): (usize, usize),
) -> (ViewError, f64) {
    let (mut sum, mut either, mut mismatch) = (0.0f64, 0usize, 0usize);
    let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
    let rows = source.flags.chunks_exact(w).zip(other.flags.chunks_exact(w));
    for (y, (sa, sb)) in rows.enumerate() {
        let (first, last) = (
            sa.iter().zip(sb).position(|(a, b)| (a | b) & COVERED != 0),
            sa.iter().zip(sb).rposition(|(a, b)| (a | b) & COVERED != 0),
        );
        let (Some(first), Some(last)) = (first, last) else { continue };
        (x0, y0, x1, y1) = (x0.min(first), y0.min(y), x1.max(last), y1.max(y));
        for x in first..=last {
            let k = y * w + x;
            match (sa[x] & COVERED != 0, sb[x] & COVERED != 0) {
                (true, true) => sum += other.angle[k],
                (true, false) | (false, true) => {
                    mismatch += 1;
                    sum += std::f64::consts::FRAC_PI_2;
                }
                (false, false) => continue,
            }
            either += 1;
        }
    }
    let backfacing = |s: &Samples| s.flags.iter().filter(|&&f| f & BACKFACING != 0).count();
    let e = ViewError {
        view: view.index,
        dir: view.dir,
        ssim: mean_score(scores, w, h, (0, w), (0, h)),
        ssim_object: object_ssim(scores, w, h, (x0, y0, x1, y1)),
        normal_diff_mean: if either > 0 { sum / either as f64 } else { 0.0 },
        covered_either: either,
        coverage_mismatch: mismatch,
        backfacing_other: backfacing(other),
        backfacing_source: backfacing(source),
    };
    (e, sum)
}

/// The aggregate of the per-view errors and normal-difference sums (in view order).
fn summarize(views: Vec<(ViewError, f64)>) -> ImageError {
    let (mut diff_sum, mut diff_count) = (0.0f64, 0usize);
    for (v, sum) in &views {
        diff_sum += sum;
        diff_count += v.covered_either;
    }
    let per_view: Vec<ViewError> = views.into_iter().map(|(v, _)| v).collect();
    let n = per_view.len() as f64;
    let ssim_mean = per_view.iter().map(|v| v.ssim).sum::<f64>() / n;
    let ssim_object_mean = per_view.iter().map(|v| v.ssim_object).sum::<f64>() / n;
    let (mut worst_view, mut ssim_min) = (0, f64::INFINITY);
    for v in &per_view {
        if v.ssim < ssim_min {
            ssim_min = v.ssim;
            worst_view = v.view;
        }
    }
    ImageError {
        ssim_mean,
        ssim_min,
        worst_view,
        ssim_object_mean,
        normal_diff_mean: if diff_count > 0 { diff_sum / diff_count as f64 } else { 0.0 },
        per_view,
    }
}

/// [`angle`], exactly 0 for equal vectors without computing it (as it would give).
#[inline]
fn angle_or_zero(a: [f32; 3], b: [f32; 3]) -> f64 {
    if a == b {
        0.0
    } else {
        angle(a, b)
    }
}

/// Angle between two unit vectors, `atan2(|a x b|, a . b)` (accurate near 0 and pi).
fn angle(a: [f32; 3], b: [f32; 3]) -> f64 {
    let (a, b) = (a.map(f64::from), b.map(f64::from));
    let c = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    let s = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
    s.atan2(a[0] * b[0] + a[1] * b[1] + a[2] * b[2])
}

/// SSIM (same algorithm) over the union bounding box `(x0, y0, x1, y1)` (inclusive) of
/// both coverages, widened to the 8-pixel window grid so its windows are windows of the
/// full-frame score. 1 when neither image covers a pixel (`x0 = usize::MAX`).
fn object_ssim(scores: &[f64], w: usize, h: usize, (x0, y0, x1, y1): (usize, usize, usize, usize)) -> f64 {
    if x0 == usize::MAX {
        return 1.0;
    }
    let k = WINDOW;
    let (x0, y0) = (x0 / k * k, y0 / k * k);
    let x1 = ((x1 / k + 1) * k).min(w);
    let y1 = ((y1 / k + 1) * k).min(h);
    mean_score(scores, w, h, (x0, x1), (y0, y1))
}
