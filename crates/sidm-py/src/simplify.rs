//! `sidm.simplify`: the one-call facade ([`sidm::simplify_owned`]) on arrays or a
//! `sidm.Mesh`, the GIL released while it runs.

use crate::error::{sidm_error, to_py};
use crate::mesh::{mesh_arg, PyMesh};
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use sidm_qem::DecimateOptions;

/// The keyword options of `sidm.simplify` (the Python layer passes every key).
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct SimplifyArgs {
    target_faces: Option<usize>,
    ratio: Option<f64>,
    budget: Option<f64>,
    image_budget: Option<f64>,
    max_error: Option<f64>,
    batch: f64,
    patience: usize,
    resolution: Option<usize>,
    estimates: String,
    curvature: String,
    bins: Option<usize>,
}

/// The decimator's keyword options, shared by `simplify` and `lod`.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct DecimationArgs {
    preserve_boundary: bool,
    attribute_weight: f64,
    source_flip_guard: bool,
}

impl DecimationArgs {
    /// The decimator's options (face target left at its default; the caller sets it).
    pub fn options(&self) -> DecimateOptions {
        DecimateOptions {
            preserve_boundary: self.preserve_boundary,
            attribute_weight: self.attribute_weight,
            source_flip_guard: self.source_flip_guard,
            ..Default::default()
        }
    }
}

/// `target_faces` / `ratio` checked with the Python names.
pub fn check_target(target_faces: Option<usize>, ratio: Option<f64>) -> PyResult<()> {
    if target_faces.is_some() && ratio.is_some() {
        return Err(sidm_error("give target_faces or ratio, not both"));
    }
    if target_faces == Some(0) {
        return Err(sidm_error("target_faces must be at least 1"));
    }
    Ok(())
}

/// How checkpoints are measured (SPEC §5.4) by name.
pub fn estimates(name: &str) -> PyResult<sidm::Estimates> {
    match name {
        "on" => Ok(sidm::Estimates::On),
        "off" => Ok(sidm::Estimates::Off),
        "audit" => Ok(sidm::Estimates::Audit),
        _ => Err(sidm_error(format!("estimates must be 'on', 'off' or 'audit', got {name:?}"))),
    }
}

/// The curvature estimator by name.
pub fn curvature(name: &str) -> PyResult<sidm::CurvatureKind> {
    name.parse().map_err(|_| sidm_error(format!("curvature must be 'taubin' or 'cotan', got {name:?}")))
}

impl SimplifyArgs {
    fn options(&self, decimation: &DecimationArgs) -> PyResult<sidm::Options> {
        check_target(self.target_faces, self.ratio)?;
        let opts = sidm::Options {
            faces: self.target_faces,
            ratio: self.ratio,
            budget: self.budget,
            image_budget: self.image_budget,
            max_error: self.max_error,
            batch: self.batch,
            patience: self.patience,
            resolution: self.resolution,
            estimates: estimates(&self.estimates)?,
            curvature: curvature(&self.curvature)?,
            bins: self.bins,
            decimate: decimation.options(),
        };
        opts.validate().map_err(to_py)?;
        Ok(opts)
    }
}

type Simplified<'py> = (PyMesh, Bound<'py, PyArray1<u32>>, String);

/// Simplify; returns the output mesh, the vertex map and the report as JSON text.
#[pyfunction]
#[pyo3(signature = (source, faces, uvs, normals, options, decimation))]
pub fn simplify<'py>(
    py: Python<'py>,
    source: &Bound<'py, PyAny>,
    faces: Option<&Bound<'py, PyAny>>,
    uvs: Option<&Bound<'py, PyAny>>,
    normals: Option<&Bound<'py, PyAny>>,
    options: SimplifyArgs,
    decimation: DecimationArgs,
) -> PyResult<Simplified<'py>> {
    let opts = options.options(&decimation)?;
    let mesh = mesh_arg(source, faces, uvs, normals)?;
    let out = py.detach(move || sidm::simplify_owned(mesh, &opts, &mut |_| {})).map_err(to_py)?;
    let report = serde_json::to_string(&out.report).map_err(to_py)?;
    Ok((PyMesh { mesh: out.mesh }, out.vertex_map.into_pyarray(py), report))
}
