//! What both renderers produce and share: options, pixels, per-view images, the light
//! and the shading formula; [`crate::render_mesh`] picks the renderer.
//!
//! ```text
//! s      = margin * max(1, w/h) , margin * max(1, h/w)          // half extents, framing units
//! pixel (row j, col i) centre = ((2 (i + 0.5) / w - 1) sx, (1 - 2 (j + 0.5) / h) sy)
//! ray    = from x * right + y * up + ORIGIN_DISTANCE * dir along -dir (framing units)
//! depth  = (t - (ORIGIN_DISTANCE - 1)) * radius                // from the tangent plane
//! shade  = ambient + (1 - ambient) * |n . l|                    // two-sided Lambert
//! ```
//!
//! [`Renderer::Raster`] (the default, [`crate::raster`]) and [`Renderer::RayCast`]
//! ([`crate::raycast`], the reference) compute these for the same pixel centres; they
//! differ only at centres within rounding of an edge and between faces at equal depth.

use crate::normals::NormalMode;
use crate::views::{normalize, View};
use crate::RenderError;
use image::{GrayImage, Luma, Rgb, RgbImage};

/// Rays start this far (framing units) from the centre, along the view direction: the
/// source lies within distance 1, and a compared mesh may stick out of the source's sphere
/// by up to 3 radii towards the camera before it is clipped.
pub const ORIGIN_DISTANCE: f64 = 4.0;

/// The light direction in camera coordinates `(right, up, towards camera)`, before
/// normalisation: a headlight raised to the upper right, so that faces seen head-on are
/// not all equally bright and silhouettes keep some shading.
pub const LIGHT_CAMERA: [f64; 3] = [0.3, 0.5, 1.0];

/// Which renderer draws the images.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Renderer {
    /// Z-buffer rasterisation ([`crate::rasterize_views`]), the default.
    #[default]
    Raster,
    /// Ray casting on obvhs BVHs ([`crate::render_views`]), the reference.
    RayCast,
}

/// Options of [`crate::render_mesh`], [`crate::rasterize_views`] and [`crate::render_views`].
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
    /// The renderer of [`crate::render_mesh`] (and so of the metric and contact sheets): default
    /// [`Renderer::Raster`].
    pub renderer: Renderer,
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
            renderer: Renderer::Raster,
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
            Luma([quantize(self.pixels[(y * self.width + x) as usize].shade)])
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

/// `round(255 * clamp(shade, 0, 1))`, halves away from zero (as `f32::round`, without
/// the libm call that baseline x86-64 makes of it).
#[inline]
pub(crate) fn quantize(shade: f32) -> u8 {
    let x = shade.clamp(0.0, 1.0) * 255.0;
    let whole = x as u32; // truncation = floor for x >= 0; NaN -> 0
                          // x - whole is exact (both below 256), so this is the exact test frac(x) >= 1/2.
    (whole + u32::from(x - whole as f32 >= 0.5)) as u8
}

/// `ambient + (1 - ambient) * |n . l|` (two-sided Lambert), the dot product
/// `(x lx + y ly) + z lz` in f32.
#[inline(always)]
pub(crate) fn shade(n: [f32; 3], l: [f32; 3], ambient: f32) -> f32 {
    ambient + (1.0 - ambient) * ((n[0] * l[0] + n[1] * l[1]) + n[2] * l[2]).abs()
}

/// The depth of a hit at ray parameter `t` (framing units): mesh units from the plane
/// tangent to the framing sphere on the camera side.
#[inline]
pub(crate) fn depth_of(t: f64, radius: f64) -> f32 {
    ((t - (ORIGIN_DISTANCE - 1.0)) * radius) as f32
}
