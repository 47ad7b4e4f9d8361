//! Geometric error on triangle meshes: a triangle BVH built with obvhs and the queries
//! the comparison harness and the decimator's checks need.
//!
//! * [`TriangleBvh`] (`bvh.rs`): an obvhs binary BVH (f32 boxes, conservatively inflated)
//!   over f64 triangles, with a nearest-first closest-point query and a radius query.
//! * [`closest_point_on_triangle`] (`triangle.rs`): Ericson, *Real-Time Collision
//!   Detection* §5.1.5, in f64.
//! * [`sample_surface`] (`sampling.rs`): deterministic, area-proportional, stratified
//!   surface samples from a fixed-seed [`SplitMix64`] (`rng.rs`).
//! * [`two_sided_error`] (`hausdorff.rs`): two-sided Hausdorff max / mean / RMS over
//!   samples of both surfaces, as fractions of the source's bounding-box diagonal (SPEC §7).
//! * [`flipped_faces`] (`flips.rs`): output faces whose normal opposes the source surface;
//!   [`source_agreement`]: how much of the source around a face faces its way.
//!
//! Everything here is pure computation (no I/O); parallel parts use rayon with results
//! that do not depend on the thread count.

mod bvh;
mod error;
mod flips;
mod hausdorff;
mod rng;
mod sampling;
mod triangle;

pub use bvh::{ClosestHit, TriangleBvh};
pub use error::SpatialError;
pub use flips::{faces_away_from_nearest, flipped_face_ids, flipped_faces, source_agreement};
pub use hausdorff::{two_sided_error, ErrorOptions, ErrorSource, GeometricError, OneSided};
pub use rng::SplitMix64;
pub use sampling::{sample_count, sample_surface, SurfaceSampler};
pub use triangle::closest_point_on_triangle;
