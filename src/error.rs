use thiserror::Error;

/// Errors of the budget loop.
#[derive(Debug, Error)]
pub enum BudgetError {
    /// An option is out of range (a usage error).
    #[error("{0}")]
    BadOption(String),
    /// The source's saliency is constant (or its entropy is 0), so SIDM is undefined.
    /// Occurs on perfectly regular shapes (a sphere); simplify with `--faces` or
    /// `--ratio` instead.
    #[error("degenerate saliency: the source's salient entropy is 0, so a perceptual budget cannot be measured; use --faces or --ratio instead")]
    DegenerateSource,
    #[error(transparent)]
    Saliency(#[from] sidm_saliency::SaliencyError),
    #[error(transparent)]
    Qem(#[from] sidm_qem::QemError),
    #[error(transparent)]
    Render(#[from] sidm_render::RenderError),
    /// The geometric error of an LOD level could not be measured (a level without faces).
    #[error(transparent)]
    Spatial(#[from] sidm_spatial::SpatialError),
}
