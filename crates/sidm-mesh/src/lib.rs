//! Indexed triangle mesh for sidm: f64 positions, `[u32; 3]` faces and optional
//! per-corner (wedge) attribute streams with their own index buffers, so UV and normal
//! seams never split the position topology.
//!
//! * [`Mesh`] is plain data with public fields (see `mesh.rs` for the invariants).
//! * [`clean`] applies SPEC §1 on load: drops repeated-index and duplicate faces, counts
//!   zero-area faces, rejects non-finite coordinates and out-of-range indices.
//! * [`Topology`] holds the vertex→face CSR, the unique edges, borders, non-manifold
//!   elements and components; [`MeshInfo`] is the summary `sidm info` prints.
//! * [`weld_coincident`] re-indexes faces so that coincident positions are one vertex
//!   (welding for topology, SPEC §1).
//! * [`shapes`] builds procedural meshes for tests and the built-in demo.

mod clean;
mod error;
mod mesh;
pub mod shapes;
mod topology;
pub mod vec3;
mod weld;

pub use clean::{clean, is_zero_area, CleanReport};
pub use error::MeshError;
pub use mesh::{Aabb, Attribute, Encoding, Groups, MaterialSource, Materials, Mesh, Semantic, Wedges};
pub use topology::{vertex_face_csr, MeshInfo, Topology};
pub use weld::{weld_coincident, welded_geometry, Welded};
