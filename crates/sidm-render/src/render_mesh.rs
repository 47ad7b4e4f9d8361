//! One call for either renderer: build its scene and draw the views.

use crate::framing::Framing;
use crate::raster::{rasterize_views, RasterScene};
use crate::raycast::render_views;
use crate::render::{RenderOptions, Renderer, ViewImages};
use crate::scene::Scene;
use crate::views::View;
use crate::RenderError;
use sidm_mesh::Mesh;

/// Render `views` of `mesh` in the frame of `framing` with the renderer `opts.renderer`
/// (building its scene). Errors as [`Scene::new`] and [`RenderOptions::validate`].
pub fn render_mesh(
    mesh: &Mesh,
    framing: &Framing,
    views: &[View],
    opts: &RenderOptions,
) -> Result<Vec<ViewImages>, RenderError> {
    opts.validate()?;
    match opts.renderer {
        Renderer::Raster => rasterize_views(&RasterScene::new(mesh, framing, opts.normals)?, views, opts),
        Renderer::RayCast => render_views(&Scene::new(mesh, framing, opts.normals)?, views, opts),
    }
}
