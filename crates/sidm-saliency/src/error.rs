use thiserror::Error;

/// Errors of curvature, saliency, entropy and SIDM.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SaliencyError {
    /// No vertex carries a curvature: the mesh has no face of non-zero area (SPEC §1).
    /// Occurs on empty or fully degenerate meshes; check the input.
    #[error("no vertex is used by a face of non-zero area: saliency is undefined")]
    NoUsedVertices,
    /// The saliency map is constant or nowhere positive (SPEC §4: `sigma_s == 0` or
    /// `b <= 0`), so its entropy is undefined. Occurs on perfectly symmetric shapes such as
    /// an exact sphere; such a mesh has no salient feature to preserve.
    #[error("degenerate saliency (min {min}, max {max}, std {std}): the salient entropy is undefined")]
    DegenerateSaliency { min: f64, max: f64, std: f64 },
    /// The source entropy `H_p` is 0, so SIDM (eq. 10) divides by zero. Occurs when all the
    /// salient mass of the source falls into one bin (very few bins or vertices).
    #[error("the source salient entropy is 0: SIDM is undefined (try more entropy bins)")]
    ZeroSourceEntropy,
    /// The scale `eps` (from the diagonal) is not a positive finite number. Occurs with a
    /// zero-size mesh or a bad `--diag`.
    #[error("invalid saliency scale: diagonal {diagonal} must be positive and finite")]
    InvalidDiagonal { diagonal: f64 },
    /// A bin count of 0 was requested.
    #[error("the bin count must be at least 1")]
    ZeroBins,
    /// Per-vertex arrays of different lengths were passed together.
    #[error("length mismatch: {what} has {got} entries, expected {expected}")]
    LengthMismatch { what: &'static str, got: usize, expected: usize },
    /// A face index is out of range of the positions.
    #[error("face {face} refers to vertex {index}, but there are only {vertices} vertices")]
    IndexOutOfRange { face: usize, index: u32, vertices: usize },
}
