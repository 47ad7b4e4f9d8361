use thiserror::Error;

/// Errors of the renderer and the image metric.
#[derive(Debug, Error)]
pub enum RenderError {
    /// The mesh has no face to render, or its faces use no vertex. Occurs on an empty
    /// or fully degenerate input; clean the mesh first ([`sidm_mesh::clean`]).
    #[error("the mesh has no triangles to render")]
    EmptyMesh,
    /// A used vertex has a NaN or infinite coordinate. Occurs on unvalidated meshes; run
    /// [`sidm_mesh::clean`] first.
    #[error("vertex {vertex} has a non-finite coordinate")]
    NonFinite { vertex: usize },
    /// A face refers to a vertex that does not exist.
    #[error("face {face} refers to vertex {index}, but there are only {vertices} vertices")]
    IndexOutOfRange { face: usize, index: u32, vertices: usize },
    /// The source's bounding sphere has zero (or non-finite) radius: every used vertex is
    /// at the same point, so there is nothing to frame.
    #[error("the framing sphere is degenerate (radius {radius})")]
    DegenerateFraming { radius: f64 },
    /// An option is out of range (zero image size, zero views, a non-positive margin,
    /// ...). The message names the option and the accepted range.
    #[error("invalid render option: {0}")]
    InvalidOption(String),
    /// Writing a PNG failed (directory missing, permissions, disk full).
    #[error("cannot write {path}: {message}")]
    Write { path: std::path::PathBuf, message: String },
}
