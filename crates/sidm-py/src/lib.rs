//! `sidm._sidm`: the native module of the Python package `sidm` (python/, built by maturin
//! as an abi3 wheel for Python >= 3.9; issue 21).
//!
//! ```text
//! python arrays ──arrays.rs──▶ sidm::Mesh (validated, f64, u32)   (the GIL held: copies in)
//!        sidm::simplify / saliency / compare / lod_files           (py.detach: GIL released)
//! sidm::Mesh ──arrays.rs──▶ numpy arrays (moved, not copied), report JSON text
//! ```
//!
//! Every error is `sidm.SidmError` (a `ValueError`) with the one-line message the CLI prints
//! (without its `sidm: error:` prefix); bad input never panics. The Python layer
//! (`python/sidm/__init__.py`) adds docstrings, the `Result` class, trimesh glue and JSON
//! decoding; the stubs are `python/sidm/_sidm.pyi`.

mod arrays;
mod error;
mod lod;
mod measure;
mod mesh;
mod simplify;

use pyo3::prelude::*;

#[pymodule]
fn _sidm(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SidmError", m.py().get_type::<error::SidmError>())?;
    m.add_class::<mesh::PyMesh>()?;
    m.add_function(wrap_pyfunction!(mesh::load, m)?)?;
    m.add_function(wrap_pyfunction!(mesh::save, m)?)?;
    m.add_function(wrap_pyfunction!(simplify::simplify, m)?)?;
    m.add_function(wrap_pyfunction!(measure::saliency, m)?)?;
    m.add_function(wrap_pyfunction!(measure::compare, m)?)?;
    m.add_class::<lod::LodBatch>()?;
    m.add_function(wrap_pyfunction!(lod::set_threads, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
