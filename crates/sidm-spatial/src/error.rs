use thiserror::Error;

/// Errors of the spatial queries. All of them are bad *input*, never a bug.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SpatialError {
    /// A BVH was requested for a mesh without faces. Occurs on an empty mesh or a
    /// decimator output that removed everything; check the mesh before measuring it.
    #[error("the mesh has no faces")]
    NoFaces,
    /// Surface sampling found no face of non-zero area (SPEC §1 test). Occurs on a mesh
    /// made only of degenerate faces; such a mesh has no surface to measure.
    #[error("the mesh has no face of non-zero area to sample")]
    NoArea,
    /// A face refers to a vertex that does not exist. Run `sidm_mesh::clean` first.
    #[error("face {face} refers to vertex {index}, but there are only {vertices} vertices")]
    IndexOutOfRange { face: usize, index: u32, vertices: usize },
    /// A coordinate is NaN or infinite. Run `sidm_mesh::clean` first.
    #[error("vertex {vertex} has a non-finite coordinate")]
    NonFinite { vertex: usize },
    /// The source's bounding-box diagonal is zero, so errors cannot be normalised.
    /// Occurs when every used vertex of the source is at the same point.
    #[error("the source mesh has a zero bounding-box diagonal")]
    ZeroDiagonal,
}
