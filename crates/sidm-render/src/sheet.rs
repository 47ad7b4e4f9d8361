//! Contact sheet: a grid of shaded views, one row per mesh, each row headed by its label
//! and each tile tagged with its view index, all meshes framed identically.
//!
//! ```text
//! +--------------------------------------------------+
//! | LABEL OF MESH 0 (e.g. "SOURCE 871K FACES")       |   band: 7 * scale + 2 * PAD
//! | [V0 tile] [V1 tile] [V2 tile] ...                |   tiles: render.width x height
//! | LABEL OF MESH 1                                  |
//! | [V0 tile] [V1 tile] [V2 tile] ...                |
//! +--------------------------------------------------+
//! ```

use crate::font::{draw_text, GLYPH_H};
use crate::framing::Framing;
use crate::render::RenderOptions;
use crate::render_mesh::render_mesh;
use crate::views::{view_from_dir, View};
use crate::RenderError;
use image::{Rgb, RgbImage};
use sidm_mesh::Mesh;

/// Gap in pixels between tiles and around the sheet.
pub const PAD: u32 = 4;

/// Options of [`contact_sheet`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SheetOptions {
    /// Tile size and shading (default: 256×256, face normals).
    pub render: RenderOptions,
    /// Font scale of the row labels (default 2: 12 px per character); view tags use 1.
    pub label_scale: u32,
    /// Sheet background and empty-pixel colour (default dark slate).
    pub background: [u8; 3],
    /// Label colour (default near white).
    pub text: [u8; 3],
    /// Surface colour at full shade; a pixel is `shade * surface` (default light gray).
    pub surface: [u8; 3],
}

impl Default for SheetOptions {
    fn default() -> Self {
        SheetOptions {
            render: RenderOptions::default(),
            label_scale: 2,
            background: [38, 42, 50],
            text: [235, 235, 235],
            surface: [235, 228, 215],
        }
    }
}

/// `n` views for a contact sheet: around the vertical (+y) axis, 20 degrees above the
/// equator, the first looking at the front (from +z), then turning left to right.
pub fn orbit_views(n: usize) -> Vec<View> {
    let elev = 20f64.to_radians();
    (0..n)
        .map(|i| {
            let a = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            view_from_dir(i, [elev.cos() * a.sin(), elev.sin(), elev.cos() * a.cos()])
        })
        .collect()
}

/// Render every mesh from every view with `framing` (normally the source's, e.g.
/// [`Framing::of`] of the first mesh) and lay the tiles out as in the module doc.
///
/// Errors: [`RenderError::InvalidOption`] for no mesh, no view or a zero label scale, and
/// the errors of [`crate::Scene::new`] for a bad mesh.
pub fn contact_sheet(
    meshes: &[(&Mesh, String)],
    framing: &Framing,
    views: &[View],
    opts: &SheetOptions,
) -> Result<RgbImage, RenderError> {
    if meshes.is_empty() || views.is_empty() {
        return Err(RenderError::InvalidOption(
            "a contact sheet needs at least one mesh and one view".into(),
        ));
    }
    if opts.label_scale == 0 || opts.label_scale > 16 {
        return Err(RenderError::InvalidOption("label_scale must be in 1..=16".into()));
    }
    opts.render.validate()?;
    let (tw, th) = (opts.render.width, opts.render.height);
    let band = GLYPH_H * opts.label_scale + 2 * PAD;
    let cols = views.len() as u32;
    let width = PAD + cols * (tw + PAD);
    let height = PAD + meshes.len() as u32 * (band + th + PAD);
    let mut sheet = RgbImage::from_pixel(width, height, Rgb(opts.background));
    for (row, (mesh, label)) in meshes.iter().enumerate() {
        let top = PAD + row as u32 * (band + th + PAD);
        draw_text(&mut sheet, PAD, top + PAD, label, opts.label_scale, opts.text);
        let images = render_mesh(mesh, framing, views, &opts.render)?;
        for (col, img) in images.iter().enumerate() {
            let left = PAD + col as u32 * (tw + PAD);
            for y in 0..th {
                for x in 0..tw {
                    let p = &img.pixels[(y * tw + x) as usize];
                    let c = if p.covered() {
                        opts.surface.map(|s| (s as f32 * p.shade).round().clamp(0.0, 255.0) as u8)
                    } else {
                        opts.background
                    };
                    sheet.put_pixel(left + x, top + band + y, Rgb(c));
                }
            }
            draw_text(&mut sheet, left + 3, top + band + 3, &format!("V{}", img.view.index), 1, opts.text);
        }
    }
    Ok(sheet)
}
