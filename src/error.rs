use std::path::PathBuf;
use thiserror::Error;

/// Errors of the facade: the budget loop, LOD chains and the one-call [`crate::simplify`].
#[derive(Debug, Error)]
pub enum BudgetError {
    /// Options that do not go together, or an output path that would replace an input (a
    /// usage error); the message says what to change.
    #[error("{0}")]
    BadOption(String),
    /// One option is out of its range (a usage error). `option` names it as the options
    /// structs do (`budget`, `image_budget`, `max_error`, `batch`, `resolution`, `bins`,
    /// `faces`, `ratio`, `budgets`, `format`, `out_dir`, `compress`); `why` says what it
    /// must be, with the value given. The message is `{option} {why}`.
    #[error("{option} {why}")]
    OutOfRange { option: &'static str, why: String },
    /// The source's saliency is constant (or its entropy is 0), so SIDM is undefined.
    /// Occurs on perfectly regular shapes (a sphere); simplify to a face count or a ratio
    /// instead.
    #[error(
        "degenerate saliency: the source's salient entropy is 0, so a perceptual budget cannot be measured"
    )]
    DegenerateSource,
    /// The mesh given to [`crate::simplify`] fails SPEC §1 validation (a non-finite
    /// coordinate, an index out of range, no triangle). Fix the arrays; a mesh read by
    /// `sidm_io::load_mesh` is already valid.
    #[error(transparent)]
    Mesh(#[from] sidm_mesh::MeshError),
    /// A mesh file could not be read or written (the message names the file).
    #[error(transparent)]
    Io(#[from] sidm_io::IoError),
    /// An error about one file of a batch (`sidm lod`), when its own message does not name
    /// the file: `{path}: {inner}`.
    #[error("{}: {inner}", .path.display())]
    File { path: PathBuf, inner: Box<BudgetError> },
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
