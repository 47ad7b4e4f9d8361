//! `sidm.saliency` and `sidm.compare` (SPEC §3, §4): the measurements of `sidm saliency`
//! and `sidm compare --json` on arrays or `sidm.Mesh`es, the GIL released while they run.

use crate::error::{sidm_error, to_py};
use crate::mesh::mesh_arg;
use crate::simplify::curvature;
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use sidm_mesh::Mesh;
use sidm_saliency::{CompareOptions, SaliencyMode, SaliencyOptions};

fn mode(fast: bool) -> SaliencyMode {
    if fast {
        SaliencyMode::Fast
    } else {
        SaliencyMode::Exact
    }
}

fn cleaned(mesh: Mesh) -> PyResult<Mesh> {
    Ok(sidm_mesh::clean(mesh).map_err(to_py)?.0)
}

/// Lee saliency per input vertex (NaN for vertices without a face of non-zero area).
#[pyfunction]
#[pyo3(signature = (source, faces, curvature_kind, diagonal, fast))]
pub fn saliency<'py>(
    py: Python<'py>,
    source: &Bound<'py, PyAny>,
    faces: Option<&Bound<'py, PyAny>>,
    curvature_kind: &str,
    diagonal: Option<f64>,
    fast: bool,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    if let Some(d) = diagonal {
        if !(d.is_finite() && d > 0.0) {
            return Err(sidm_error(format!("diagonal must be a positive number, got {d}")));
        }
    }
    let opts = SaliencyOptions { curvature: curvature(curvature_kind)?, diagonal, mode: mode(fast) };
    let mesh = cleaned(mesh_arg(source, faces, None, None)?)?;
    let s = py.detach(move || sidm_saliency::saliency(&mesh.positions, &mesh.faces, &opts)).map_err(to_py)?;
    Ok(s.values.into_pyarray(py))
}

/// The keyword options of `sidm.compare`.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct CompareArgs {
    geometric: bool,
    image: bool,
    bins: Option<usize>,
    curvature: String,
    fast: bool,
}

/// `sidm compare --json` of two meshes, as JSON text.
#[pyfunction]
pub fn compare(
    py: Python<'_>,
    source: &Bound<'_, PyAny>,
    source_faces: Option<&Bound<'_, PyAny>>,
    other: &Bound<'_, PyAny>,
    other_faces: Option<&Bound<'_, PyAny>>,
    options: CompareArgs,
) -> PyResult<String> {
    if options.bins == Some(0) {
        return Err(sidm_error("bins must be at least 1"));
    }
    let kind = curvature(&options.curvature)?;
    let opts = CompareOptions { curvature: kind, bins: options.bins, mode: mode(options.fast) };
    let source = cleaned(mesh_arg(source, source_faces, None, None)?)?;
    let other = cleaned(mesh_arg(other, other_faces, None, None)?)?;
    let (geometric, image) = (options.geometric, options.image);
    let v = py.detach(move || -> Result<serde_json::Value, String> {
        let c = sidm_saliency::compare(
            (&source.positions, &source.faces),
            (&other.positions, &other.faces),
            &opts,
        )
        .map_err(|e| e.to_string())?;
        let mut v = sidm::report::compare_json(&c, kind);
        if geometric {
            let g = sidm_spatial::two_sided_error(&source, &other, &sidm_spatial::ErrorOptions::default())
                .map_err(|e| format!("geometric: {e}"))?;
            sidm::report::add_geometric(&mut v, &g);
        }
        if image {
            let e = sidm_render::image_error(&source, &other, &sidm_render::ImageOptions::default())
                .map_err(|e| format!("image: {e}"))?;
            sidm::report::add_image(&mut v, &e);
        }
        Ok(v)
    });
    serde_json::to_string(&v.map_err(sidm_error)?).map_err(to_py)
}
