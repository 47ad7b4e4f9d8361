use thiserror::Error;

/// Errors of mesh validation. Indices are 0-based positions in the mesh arrays; a reader
/// that knows the file maps them back to lines.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MeshError {
    /// A coordinate is NaN or infinite. Occurs on corrupt or hand-edited files;
    /// fix the vertex record (0-based `vertex`).
    #[error("vertex {vertex} has a non-finite coordinate ({value})")]
    NonFinite { vertex: usize, value: f64 },
    /// A face refers to a vertex that does not exist. Occurs on truncated or corrupt files.
    #[error("face {face} refers to vertex {index}, but there are only {vertices} vertices")]
    IndexOutOfRange { face: usize, index: u64, vertices: usize },
    /// A per-corner attribute index (UV or normal) is out of range.
    #[error("face {face} refers to {stream} {index}, but there are only {count}")]
    AttributeOutOfRange { face: usize, stream: &'static str, index: u64, count: usize },
    /// An attribute stream's corner buffer does not have one entry per face.
    #[error("{stream} stream has {corners} corner triples for {faces} faces")]
    AttributeLength { stream: &'static str, corners: usize, faces: usize },
    /// A further attribute stream's channel count is not in 1..=16 or does not divide its
    /// values (a reader or caller bug; readers check their sources first).
    #[error("attribute {semantic} has {values} numbers for {dim} channels per value")]
    AttributeShape { semantic: String, dim: usize, values: usize },
    /// A further attribute stream holds a NaN or infinite number.
    #[error("attribute {semantic} has a non-finite value ({value})")]
    AttributeNonFinite { semantic: String, value: f64 },
    /// The mesh has no triangle left (no faces, or only repeated-index faces).
    #[error("the mesh has no triangles")]
    Empty,
}
