//! What the image metric reads of one view of one mesh, packed: the 8-bit shade (what
//! the SSIM compares), the shading normal and two flags per pixel. A checkpoint's views
//! are rasterised straight into this form ([`crate::raster`]); the source's come from its
//! [`ViewImages`].

use crate::render::{quantize, ViewImages};

/// The pixel shows a surface.
pub(crate) const COVERED: u8 = 1;
/// The surface there turns its back to the camera.
pub(crate) const BACKFACING: u8 = 2;

/// One view's samples, row-major, `width * height` each.
#[derive(Default)]
pub(crate) struct Samples {
    /// `round(255 * shade)`, as [`ViewImages::shade_gray`].
    pub(crate) gray: Vec<u8>,
    /// Unit shading normal where covered (unspecified elsewhere).
    pub(crate) normal: Vec<[f32; 3]>,
    /// [`COVERED`] | [`BACKFACING`].
    pub(crate) flags: Vec<u8>,
    /// A compared mesh's: where it and the source both cover the pixel, the angle between
    /// their normals (radians); unspecified elsewhere. Empty for a source.
    pub(crate) angle: Vec<f64>,
    /// Scratch of a comparison: the pixels copied from the previous one ([`crate::reuse`]).
    pub(crate) hits: Vec<bool>,
}

impl Samples {
    /// `n` background pixels of shade `background` (normals and angles unspecified).
    pub(crate) fn reset(&mut self, n: usize, background: f32) {
        self.gray.clear();
        self.gray.resize(n, quantize(background));
        self.normal.resize(n, [0.0; 3]);
        self.flags.clear();
        self.flags.resize(n, 0);
        self.angle.resize(n, 0.0);
    }

    /// Pixel `k` as `other` has it (gray, flags, angle).
    #[inline]
    pub(crate) fn copy(&mut self, k: usize, other: &Samples) {
        self.gray[k] = other.gray[k];
        self.flags[k] = other.flags[k];
        self.angle[k] = other.angle[k];
    }

    /// Pixel `k` shows a surface with this shade and normal.
    #[inline]
    pub(crate) fn set(&mut self, k: usize, shade: f32, normal: [f32; 3], backfacing: bool) {
        self.gray[k] = quantize(shade);
        self.normal[k] = normal;
        self.flags[k] = COVERED | if backfacing { BACKFACING } else { 0 };
    }

    /// The samples of rendered images.
    pub(crate) fn of(img: &ViewImages) -> Samples {
        let flags = img
            .pixels
            .iter()
            .map(|p| if p.covered() { COVERED | if p.backfacing { BACKFACING } else { 0 } } else { 0 })
            .collect();
        Samples {
            gray: img.pixels.iter().map(|p| quantize(p.shade)).collect(),
            normal: img.pixels.iter().map(|p| p.normal).collect(),
            flags,
            angle: Vec::new(),
            hits: Vec::new(),
        }
    }
}
