use thiserror::Error;

/// Errors of the decimator.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum QemError {
    /// `target_faces` is `Some(0)`; ask for at least one face.
    #[error("the face target must be at least 1")]
    ZeroTarget,
    /// `ratio` is outside `(0, 1]` or not finite (0, 1.5, NaN); pass the fraction of faces
    /// to keep, e.g. 0.1 for 10 %.
    #[error("the ratio must be in (0, 1], got {0}")]
    BadRatio(f64),
    /// A numeric option is out of its documented range (the message names it).
    #[error("option {name} = {value} is out of range ({range})")]
    BadOption { name: &'static str, value: f64, range: &'static str },
    /// A face refers to a vertex that does not exist. Occurs when the mesh did not go
    /// through `sidm_mesh::clean`; clean it first.
    #[error("face {face} refers to vertex {index}, but there are only {vertices} vertices")]
    IndexOutOfRange { face: usize, index: u32, vertices: usize },
    /// A position is NaN or infinite. Clean the mesh first.
    #[error("vertex {0} has a non-finite coordinate")]
    NonFinite(usize),
    /// The mesh is too large for 32-bit corner ids (more than 1.4 billion faces): a resource
    /// limit, not bad input (the CLI exits 1).
    #[error("the mesh has too many faces ({0}) for 32-bit corner ids")]
    TooLarge(usize),
    /// A replayed record does not apply to the current state (wrong snapshot, or records
    /// from another run): its vertices are not both alive or not adjacent.
    #[error("replay record {index} does not apply: {why}")]
    ReplayMismatch { index: usize, why: &'static str },
    /// An attribute stream (UV, normal or material) does not match the faces: wrong
    /// length, an index out of range or a non-finite value. Occurs when a mesh is built by
    /// hand without `sidm_mesh::clean`; clean it first.
    #[error("the {stream} stream is invalid: {why}")]
    BadAttribute { stream: &'static str, why: &'static str },
}
