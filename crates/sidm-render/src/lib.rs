//! CPU renderers (a z-buffer rasteriser, and a ray caster on obvhs as the reference) and
//! image-space mesh comparison (issues 8 and 22).
//!
//! Rendering both a source and a simplified mesh from many views and comparing the images
//! is the standard image-driven proxy for perceived difference (Lindstrom & Turk 2000,
//! "Image-driven simplification"; Lavoué et al. 2016 found image metrics track human
//! scores). This crate gives the pictures and the numbers; the stop rule and the CLI plug
//! in through [`PreparedSource`].
//!
//! ```text
//! framing  = Framing::of(source)                    // bounding sphere of the used vertices
//! views    = fibonacci_views(24)                    // golden-angle spiral on the sphere
//! images   = render_mesh(mesh, &framing, &views, &opts)      // depth, normal, shade per pixel
//!            // opts.renderer: Raster (default: RasterScene + rasterize_views)
//!            //             or RayCast (Scene, an obvhs CWBVH, + render_views)
//! error    = PreparedSource::new(source)?.compare(other)?   // SSIM + normal difference
//! sheet    = contact_sheet(&[(mesh, label), ..], &framing, &orbit_views(4), &opts)
//! ```
//!
//! **Two renderers, one image.** Both sample each pixel centre once: the ray caster
//! ([`raycast`]) with a ray along the view direction, the rasteriser ([`raster`]) by testing
//! the centre against each projected face (orthographic, so no perspective correction).
//! They shade a hit with the same functions and differ only at centres within rounding of
//! an edge and between faces at equal depth; the rasteriser is the default because it is
//! several times faster (docs/decisions/050-image-rule-rasteriser.md), the ray caster stays
//! as the reference the tests and `scripts/validation.py --renderers` compare against.
//!
//! **Camera.** Orthographic, one per view direction `d` (unit, from the framing centre `c`
//! towards the camera), with the image plane spanned by `right` and `up` (world +y
//! projected, see [`views`]). The shorter image side covers `2 * margin * r` (r = framing
//! radius, margin 1.05 by default), pixels are square, pixel centres are sampled (one ray
//! per pixel, no anti-aliasing). Rays start at `c + 4 r d` and travel along `-d`.
//! Orthographic because the bounding sphere then projects to the same disc from every
//! direction, so "framed on the source's sphere" is exact and needs no field of view or
//! near plane, depth is linear, and every pixel covers the same surface area (a pixel is
//! `2 * margin * r / 256` wide at 256 px), which makes SSIM and normal differences
//! comparable between views.
//!
//! **Images.** Depth is measured along the ray from the plane tangent to the framing sphere
//! on the camera side, in mesh units (`inf` for background). The normal is the unit
//! geometric face normal (winding order) or, with [`NormalMode::Interpolated`], the
//! barycentric blend of corner normals (the mesh's normal wedges, else area-weighted vertex
//! normals), not flipped towards the viewer. Pictures ([`RenderOptions`], contact sheets)
//! default to face normals, which show the facets; the metric ([`ImageOptions`]) defaults
//! to interpolated normals, because one ray per pixel on a mesh with many faces per pixel
//! turns flat shading into sampling noise, and LODs are displayed with vertex normals.
//!
//! **Shading.** `shade = ambient + (1 - ambient) * |n . l|`, ambient 0.15, with the light
//! `l = normalize(0.3 right + 0.5 up + 1.0 d)` fixed in the camera frame (a headlight from
//! the upper right); background pixels are 0.0 (black). Back faces are shaded two-sided
//! (`|n . l|`): simplified meshes may have a few slightly flipped faces, and open meshes are
//! seen from behind; a black hole in the shaded image would overstate such a defect
//! compared with how a viewer sees it in a two-sided viewer. Flips are not hidden: each
//! pixel records `backfacing`, the normal image keeps the oriented normal, so a flipped
//! face adds about pi to the normal difference and shows in the per-view back-face counts.
//!
//! **SSIM.** image-compare 0.5 `gray_similarity_structure(MSSIMSimple)` on the 8-bit shaded
//! images (`round(255 * shade)`), computed here bit for bit as it computes it (`ssim.rs`,
//! tested against it): non-overlapping 8×8 windows with uniform weights,
//! `C1 = (0.01 * 255)^2`, `C2 = (0.03 * 255)^2`, window scores averaged weighted by window
//! area. Note that image-compare's variance and covariance terms are window *sums*, not
//! means, so against the textbook formula its `C2` acts 64 times smaller (structure terms
//! weigh more in flat windows); identical images still give exactly 1, and a window equal
//! in both images is not computed. Window scores are summed sequentially in window order.
//! [`ViewError::ssim_object`] repeats the measure on the crop to the pixels either mesh
//! covers, which the empty background does not dilute.
//!
//! **Normal difference.** Per pixel covered by either mesh: the angle between the two unit
//! normals (radians, `atan2(|a x b|, a . b)`), or pi/2 where only one mesh covers the pixel.
//!
//! **Reuse across probes.** A [`PreparedSource`] keeps what the last comparison showed;
//! the next one copies every pixel whose nearest face is unchanged ([`reuse`]'s module
//! doc). Nearest faces are always found anew, so the result is the same bits either way.
//!
//! **Determinism.** The rasteriser renders each view in one task, faces in index order;
//! the ray caster's BVH is built single-threaded (obvhs without its `parallel` feature)
//! and traversed per pixel (chunks of big meshes culled per 16 x 16 tile,
//! conservatively). Either way images and errors are bit-identical for any rayon thread
//! count.

mod coverage;
mod error;
pub mod font;
mod framing;
mod metric;
mod normals;
mod png;
pub mod raster;
pub mod raycast;
mod render;
mod render_mesh;
pub mod reuse;
mod samples;
mod scan;
mod scene;
mod sheet;
mod ssim;
pub mod views;

pub use error::RenderError;
pub use framing::Framing;
pub use metric::{
    compare_images, image_error, ImageError, ImageOptions, PreparedSource, ViewError, SSIM_WINDOW,
};
pub use normals::NormalMode;
pub use png::save_png;
pub use raster::{rasterize_views, RasterScene};
pub use raycast::render_views;
pub use render::{light_dir, Pixel, RenderOptions, Renderer, ViewImages, LIGHT_CAMERA, ORIGIN_DISTANCE};
pub use render_mesh::render_mesh;
pub use scene::{Hit, Scene, Shear};
pub use sheet::{contact_sheet, orbit_views, SheetOptions, PAD};
pub use views::{fibonacci_views, view_from_dir, View};
