//! What an input path names: a mesh file, or `demo:` for the built-in demo mesh (shared by
//! `sidm lod`, the output-path checks and the Python bindings).

use crate::BudgetError;
use sidm_mesh::Mesh;
use std::path::Path;

/// The pseudo-path that names the built-in procedural demo mesh ([`sidm_mesh::shapes::demo`]).
pub const DEMO: &str = "demo:";

/// A mesh file read and cleaned (SPEC §1), or the demo mesh for [`DEMO`].
pub fn load(path: &Path) -> Result<Mesh, BudgetError> {
    if path.as_os_str() == DEMO {
        return Ok(sidm_mesh::clean(sidm_mesh::shapes::demo())?.0);
    }
    Ok(sidm_io::load_mesh(path)?.0)
}
