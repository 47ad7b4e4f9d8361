//! `sidm.Mesh` (a cleaned mesh with every attribute a file can carry: UVs, normals,
//! materials, groups, further streams), `sidm.load` and `sidm.save`, and the meshes the
//! other calls take: a `Mesh`, or arrays (vertices, faces, optional UVs and normals).

use crate::arrays::{float_rows, index_rows, to_numpy};
use crate::error::{sidm_error, to_py};
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use sidm_mesh::{Mesh, Wedges};
use std::path::PathBuf;

/// A triangle mesh, validated and cleaned by SPEC §1 (repeated-index and duplicate faces
/// dropped, zero-area faces kept, unreferenced vertices kept in place).
#[pyclass(name = "Mesh", module = "sidm", frozen)]
pub struct PyMesh {
    pub(crate) mesh: Mesh,
}

type Stream<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<u32>>);

fn stream<'py, const N: usize>(py: Python<'py>, w: &Option<Wedges<N>>) -> PyResult<Option<Stream<'py>>> {
    w.as_ref().map(|w| Ok((to_numpy(py, w.values.clone())?, to_numpy(py, w.corners.clone())?))).transpose()
}

#[pymethods]
impl PyMesh {
    #[new]
    #[pyo3(signature = (vertices, faces, *, uvs=None, normals=None))]
    fn new(
        vertices: &Bound<'_, PyAny>,
        faces: &Bound<'_, PyAny>,
        uvs: Option<&Bound<'_, PyAny>>,
        normals: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let raw = raw_mesh(vertices, faces, uvs, normals)?;
        let (mesh, _) = sidm_mesh::clean(raw).map_err(to_py)?;
        Ok(PyMesh { mesh })
    }

    /// Positions, float64 of shape (n, 3), in input order.
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        to_numpy(py, self.mesh.positions.clone())
    }

    /// Triangles, uint32 of shape (m, 3), indices into `vertices`.
    #[getter]
    fn faces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<u32>>> {
        to_numpy(py, self.mesh.faces.clone())
    }

    /// Texture coordinates per corner as `(values (k, 2), indices (m, 3))`, or None.
    #[getter]
    fn uvs<'py>(&self, py: Python<'py>) -> PyResult<Option<Stream<'py>>> {
        stream(py, &self.mesh.uv)
    }

    /// Normals per corner as `(values (k, 3), indices (m, 3))`, or None.
    #[getter]
    fn normals<'py>(&self, py: Python<'py>) -> PyResult<Option<Stream<'py>>> {
        stream(py, &self.mesh.normals)
    }

    /// Material slot names (one per slot, in order of first use), or None.
    #[getter]
    fn materials(&self) -> Option<Vec<String>> {
        self.mesh.materials.as_ref().map(|m| m.names.clone())
    }

    fn __repr__(&self) -> String {
        let m = &self.mesh;
        let mut extra = Vec::new();
        if m.uv.is_some() {
            extra.push("uvs");
        }
        if m.normals.is_some() {
            extra.push("normals");
        }
        if m.materials.is_some() {
            extra.push("materials");
        }
        let extra = if extra.is_empty() { String::new() } else { format!(", {}", extra.join(", ")) };
        format!("sidm.Mesh({} vertices, {} faces{extra})", m.positions.len(), m.faces.len())
    }
}

/// A mesh from arrays, not cleaned yet. `uvs` / `normals`: one row per vertex, or a tuple
/// `(values, indices)` with one index row per face (seams keep their own values).
pub fn raw_mesh(
    vertices: &Bound<'_, PyAny>,
    faces: &Bound<'_, PyAny>,
    uvs: Option<&Bound<'_, PyAny>>,
    normals: Option<&Bound<'_, PyAny>>,
) -> PyResult<Mesh> {
    let positions = float_rows::<3>(vertices, "vertices")?;
    let faces = index_rows(faces, "faces", "vertex")?;
    let mut mesh = Mesh::new(positions, faces);
    mesh.uv = uvs.map(|a| wedges::<2>(a, "uvs", "uv", &mesh)).transpose()?;
    mesh.normals = normals.map(|a| wedges::<3>(a, "normals", "normal", &mesh)).transpose()?;
    Ok(mesh)
}

fn wedges<const N: usize>(
    obj: &Bound<'_, PyAny>,
    name: &str,
    what: &str,
    mesh: &Mesh,
) -> PyResult<Wedges<N>> {
    if let Ok(t) = obj.cast::<PyTuple>() {
        if t.len() != 2 {
            return Err(sidm_error(format!(
                "{name} must be an array (one row per vertex) or a tuple (values, indices)"
            )));
        }
        let values = float_rows::<N>(&numpy_array(&t.get_item(0)?)?, &format!("{name} values"))?;
        let corners = index_rows(&numpy_array(&t.get_item(1)?)?, &format!("{name} indices"), what)?;
        if corners.len() != mesh.faces.len() {
            return Err(sidm_error(format!(
                "{name} indices have {} rows for {} faces",
                corners.len(),
                mesh.faces.len()
            )));
        }
        return Ok(Wedges { values, corners });
    }
    let values = float_rows::<N>(obj, name)?;
    if values.len() != mesh.positions.len() {
        return Err(sidm_error(format!(
            "{name} has {} rows for {} vertices (give one per vertex, or a tuple (values, indices))",
            values.len(),
            mesh.positions.len()
        )));
    }
    Ok(Wedges { values, corners: mesh.faces.clone() })
}

/// `numpy.asarray(obj)`.
fn numpy_array<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    obj.py().import("numpy")?.call_method1("asarray", (obj,))
}

/// The mesh a call takes: a `sidm.Mesh` (copied; `faces`, `uvs` and `normals` must be
/// None) or arrays.
pub fn mesh_arg(
    source: &Bound<'_, PyAny>,
    faces: Option<&Bound<'_, PyAny>>,
    uvs: Option<&Bound<'_, PyAny>>,
    normals: Option<&Bound<'_, PyAny>>,
) -> PyResult<Mesh> {
    if let Ok(m) = source.cast::<PyMesh>() {
        if faces.is_some() || uvs.is_some() || normals.is_some() {
            return Err(sidm_error("give a sidm.Mesh alone, or vertices and faces arrays"));
        }
        return Ok(m.get().mesh.clone());
    }
    let Some(faces) = faces else {
        return Err(sidm_error("faces are missing: give vertices and faces arrays, or a sidm.Mesh"));
    };
    raw_mesh(source, faces, uvs, normals)
}

/// Read and clean a mesh file (.obj, .ply, .gltf, .glb, .stl; `demo:` for the demo mesh).
#[pyfunction]
pub fn load(py: Python<'_>, path: PathBuf) -> PyResult<PyMesh> {
    let mesh = py.detach(|| sidm::lod_files::load(&path)).map_err(to_py)?;
    Ok(PyMesh { mesh })
}

/// Write a mesh atomically, the format by the extension.
#[pyfunction]
#[pyo3(signature = (path, mesh, faces=None, *, uvs=None, normals=None))]
pub fn save(
    py: Python<'_>,
    path: PathBuf,
    mesh: &Bound<'_, PyAny>,
    faces: Option<&Bound<'_, PyAny>>,
    uvs: Option<&Bound<'_, PyAny>>,
    normals: Option<&Bound<'_, PyAny>>,
) -> PyResult<()> {
    let mesh = match mesh.cast::<PyMesh>() {
        Ok(m) if faces.is_none() && uvs.is_none() && normals.is_none() => {
            let mesh = &m.get().mesh;
            return py.detach(|| sidm_io::write_mesh(&path, mesh)).map_err(to_py);
        }
        _ => mesh_arg(mesh, faces, uvs, normals)?,
    };
    let (mesh, _) = sidm_mesh::clean(mesh).map_err(to_py)?;
    py.detach(|| sidm_io::write_mesh(&path, &mesh)).map_err(to_py)
}
