//! numpy arrays in and out. In: float32/float64 rows of shape (n, N) and integer index rows
//! of shape (m, 3), C- or F-ordered, checked (shape, dtype, empty, negative or too large an
//! index) with one-line messages; the finite and in-range checks are SPEC §1 cleaning's
//! (`sidm_mesh::clean`, messages as the CLI's). Out: a `Vec<[T; N]>` is flattened in place
//! and moved into numpy (no copy).

use crate::error::sidm_error;
use numpy::ndarray::Array2;
use numpy::{
    Element, IntoPyArray, PyArray2, PyArrayDescrMethods, PyReadonlyArray2, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;

/// The array behind `obj` with shape (n, cols), n ≥ 1.
fn checked<'a, 'py>(
    obj: &'a Bound<'py, PyAny>,
    name: &str,
    cols: usize,
) -> PyResult<&'a Bound<'py, PyUntypedArray>> {
    let a = obj
        .cast::<PyUntypedArray>()
        .map_err(|_| sidm_error(format!("{name} must be a numpy array of shape (n, {cols})")))?;
    let shape = a.shape();
    if shape.len() != 2 || shape[1] != cols {
        let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
        return Err(sidm_error(format!("{name} must have shape (n, {cols}), got ({})", dims.join(", "))));
    }
    if shape[0] == 0 {
        return Err(sidm_error(format!("{name} is empty")));
    }
    Ok(a)
}

/// The rows of a 2-D array of `T`, each converted by `conv(row, value)`.
fn rows<T: Element + Copy, const N: usize, U: Copy + Default>(
    obj: &Bound<'_, PyAny>,
    name: &str,
    mut conv: impl FnMut(usize, T) -> PyResult<U>,
) -> PyResult<Vec<[U; N]>> {
    let a: PyReadonlyArray2<'_, T> = obj.extract().map_err(|e| {
        sidm_error(format!("{name}: cannot read the array ({e}); pass a native-endian array"))
    })?;
    let v = a.as_array();
    let mut out = Vec::with_capacity(v.nrows());
    let mut push = |i: usize, row: &mut dyn Iterator<Item = T>| -> PyResult<()> {
        let mut r = [U::default(); N];
        for (slot, x) in r.iter_mut().zip(row) {
            *slot = conv(i, x)?;
        }
        out.push(r);
        Ok(())
    };
    match v.as_slice() {
        Some(s) => {
            for (i, c) in s.chunks_exact(N).enumerate() {
                push(i, &mut c.iter().copied())?;
            }
        }
        None => {
            for (i, row) in v.rows().into_iter().enumerate() {
                push(i, &mut row.iter().copied())?;
            }
        }
    }
    Ok(out)
}

/// Rows of a float32 or float64 array of shape (n, N), as f64.
pub fn float_rows<const N: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<[f64; N]>> {
    let dt = checked(obj, name, N)?.dtype();
    match (dt.kind(), dt.itemsize()) {
        (b'f', 8) => rows::<f64, N, f64>(obj, name, |_, x| Ok(x)),
        (b'f', 4) => rows::<f32, N, f64>(obj, name, |_, x| Ok(f64::from(x))),
        _ => Err(sidm_error(format!("{name} must be a float32 or float64 array, got dtype {dt}"))),
    }
}

/// Rows of an integer array of shape (m, 3) (any integer dtype) as `u32` indices; a
/// negative index, or one past `u32`, is an error naming the row (`what`: "vertex", "uv").
pub fn index_rows(obj: &Bound<'_, PyAny>, name: &str, what: &str) -> PyResult<Vec<[u32; 3]>> {
    let dt = checked(obj, name, 3)?.dtype();
    match (dt.kind(), dt.itemsize()) {
        (b'i', 1) => indices::<i8>(obj, name, what),
        (b'i', 2) => indices::<i16>(obj, name, what),
        (b'i', 4) => indices::<i32>(obj, name, what),
        (b'i', 8) => indices::<i64>(obj, name, what),
        (b'u', 1) => indices::<u8>(obj, name, what),
        (b'u', 2) => indices::<u16>(obj, name, what),
        (b'u', 4) => indices::<u32>(obj, name, what),
        (b'u', 8) => indices::<u64>(obj, name, what),
        _ => Err(sidm_error(format!("{name} must be an integer array, got dtype {dt}"))),
    }
}

fn indices<T: Element + Copy + Into<i128>>(
    obj: &Bound<'_, PyAny>,
    name: &str,
    what: &str,
) -> PyResult<Vec<[u32; 3]>> {
    rows::<T, 3, u32>(obj, name, |row, x| {
        let i: i128 = x.into();
        if i < 0 {
            return Err(sidm_error(format!("{name}: face {row} refers to {what} {i}: indices must be >= 0")));
        }
        u32::try_from(i)
            .map_err(|_| sidm_error(format!("{name}: face {row} refers to {what} {i}, past 32-bit indices")))
    })
}

/// `rows` as a numpy array of shape (n, N), moved (not copied).
pub fn to_numpy<'py, T: Element, const N: usize>(
    py: Python<'py>,
    rows: Vec<[T; N]>,
) -> PyResult<Bound<'py, PyArray2<T>>> {
    let n = rows.len();
    let a = Array2::from_shape_vec((n, N), rows.into_flattened()).map_err(crate::error::to_py)?;
    Ok(a.into_pyarray(py))
}
