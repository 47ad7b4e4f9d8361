//! `sidm.SidmError`: every failure of the native module, with the CLI's one-line message.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::PyErr;

create_exception!(
    sidm,
    SidmError,
    PyValueError,
    "A sidm error: bad arrays or options, an unreadable or invalid mesh file, a failed write. \
     The message is the one line the sidm CLI prints."
);

/// A `SidmError` with `message`.
pub fn sidm_error(message: impl Into<String>) -> PyErr {
    SidmError::new_err(message.into())
}

/// Any facade error as a `SidmError` (its one-line `Display`).
pub fn to_py(e: impl std::fmt::Display) -> PyErr {
    sidm_error(e.to_string())
}
