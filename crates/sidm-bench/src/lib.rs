//! sidm-bench: the comparison harness of issue 3 — sidm against MeshLab (pymeshlab,
//! through the Python scripts in `python/`) and meshoptimizer (`meshopt`), on the shared
//! meshes, with every output measured by the same code (sidm-spatial).
//!
//! * `corpus.rs`: load, clean, drop unreferenced vertices, strip attributes.
//! * `tool.rs`, `sidm_tool.rs`, `meshopt_tool.rs`, `meshlab.rs`: the decimators.
//! * `metrics.rs`: two-sided error, flipped faces, non-manifold edges.
//! * `harness.rs`: the run loop; `report.rs`: JSON and Markdown.
//! * `raw.rs`: the raw mesh format shared with the Python side.
//!
//! Not published; the library crates never depend on it.

pub mod corpus;
pub mod harness;
pub mod meshlab;
pub mod meshopt_attributes;
pub mod meshopt_tool;
pub mod metrics;
pub mod raw;
pub mod report;
pub mod sidm_tool;
pub mod tool;
pub mod uv_flips;

pub use harness::{run, Config, Report, RunRecord};
pub use tool::Tool;
