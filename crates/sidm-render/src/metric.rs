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
//! once and call [`PreparedSource::compare`] per checkpoint (one BVH build and K renders
//! of the checkpoint mesh each).

use crate::framing::Framing;
use crate::render::{render_views, RenderOptions, ViewImages};
use crate::scene::{NormalMode, Scene};
use crate::views::{fibonacci_views, View};
use crate::RenderError;
use image::GrayImage;
use image_compare::Algorithm;
use sidm_mesh::Mesh;

/// Window size of image-compare's `MSSIMSimple` (non-overlapping square windows).
pub const SSIM_WINDOW: u32 = 8;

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
    grays: Vec<GrayImage>,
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
        let scene = Scene::new(source, &framing, opts.render.normals)?;
        let images = render_views(&scene, &views, &opts.render)?;
        let grays = images.iter().map(ViewImages::shade_gray).collect();
        Ok(PreparedSource { framing, views, opts: *opts, images, grays })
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

    /// Render `other` with the source's framing and views and compare.
    pub fn compare(&self, other: &Mesh) -> Result<ImageError, RenderError> {
        let scene = Scene::new(other, &self.framing, self.opts.render.normals)?;
        let images = render_views(&scene, &self.views, &self.opts.render)?;
        Ok(compare_rendered(&self.images, &self.grays, &images))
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
    let grays: Vec<GrayImage> = source.iter().map(ViewImages::shade_gray).collect();
    Ok(compare_rendered(source, &grays, other))
}

fn compare_rendered(source: &[ViewImages], source_grays: &[GrayImage], other: &[ViewImages]) -> ImageError {
    let mut per_view = Vec::with_capacity(source.len());
    let (mut diff_sum, mut diff_count) = (0.0f64, 0usize);
    for ((s, sg), o) in source.iter().zip(source_grays).zip(other) {
        let og = o.shade_gray();
        let sim = image_compare::gray_similarity_structure(&Algorithm::MSSIMSimple, sg, &og)
            .expect("images of one view have equal dimensions");
        let ssim_object = object_ssim(s, sg, o, &og);
        let (mut sum, mut either, mut mismatch) = (0.0f64, 0usize, 0usize);
        for (a, b) in s.pixels.iter().zip(&o.pixels) {
            match (a.covered(), b.covered()) {
                (true, true) => {
                    either += 1;
                    sum += angle(a.normal, b.normal);
                }
                (true, false) | (false, true) => {
                    either += 1;
                    mismatch += 1;
                    sum += std::f64::consts::FRAC_PI_2;
                }
                (false, false) => {}
            }
        }
        diff_sum += sum;
        diff_count += either;
        per_view.push(ViewError {
            view: s.view.index,
            dir: s.view.dir,
            ssim: sim.score,
            ssim_object,
            normal_diff_mean: if either > 0 { sum / either as f64 } else { 0.0 },
            covered_either: either,
            coverage_mismatch: mismatch,
            backfacing_other: o.backfacing_pixels(),
            backfacing_source: s.backfacing_pixels(),
        });
    }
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

/// Angle between two unit vectors, `atan2(|a x b|, a . b)` (accurate near 0 and pi).
fn angle(a: [f32; 3], b: [f32; 3]) -> f64 {
    let (a, b) = (a.map(f64::from), b.map(f64::from));
    let c = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    let s = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
    s.atan2(a[0] * b[0] + a[1] * b[1] + a[2] * b[2])
}

/// SSIM (same algorithm) over the union bounding box of both coverages, widened to the
/// 8-pixel window grid so its windows are windows of the full-frame score. 1 when neither
/// image covers a pixel.
fn object_ssim(a: &ViewImages, ag: &GrayImage, b: &ViewImages, bg: &GrayImage) -> f64 {
    let w = a.width as usize;
    let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
    for (i, (p, q)) in a.pixels.iter().zip(&b.pixels).enumerate() {
        if p.covered() || q.covered() {
            let (x, y) = (i % w, i / w);
            x0 = x0.min(x);
            y0 = y0.min(y);
            x1 = x1.max(x);
            y1 = y1.max(y);
        }
    }
    if x0 == usize::MAX {
        return 1.0;
    }
    let k = SSIM_WINDOW as usize;
    let (x0, y0) = (x0 / k * k, y0 / k * k);
    let x1 = ((x1 / k + 1) * k).min(w);
    let y1 = ((y1 / k + 1) * k).min(a.height as usize);
    let crop = |g: &GrayImage| {
        image::imageops::crop_imm(g, x0 as u32, y0 as u32, (x1 - x0) as u32, (y1 - y0) as u32).to_image()
    };
    image_compare::gray_similarity_structure(&Algorithm::MSSIMSimple, &crop(ag), &crop(bg))
        .expect("crops of equal size")
        .score
}
