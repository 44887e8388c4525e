//! The Python exceptions of the crates' errors, with the command line's messages, and the
//! files read and written for Python.

use pyo3::create_exception;
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

create_exception!(
    _furuta,
    PoorFit,
    PyValueError,
    "A fit whose numbers mean nothing (the model explains too little of the logs, or the estimate \
     fails a plausibility check); `fit` holds the Fit, whose `status` names the cause."
);

/// The Python exception of an identifier's error, with its message.
pub fn ident_error(e: furuta_ident::IdentError) -> PyErr {
    use furuta_ident::IdentError;
    match &e {
        IdentError::Io { error, .. } if error.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(e.to_string())
        }
        IdentError::Io { .. } => PyOSError::new_err(e.to_string()),
        IdentError::Solver { .. } => PyRuntimeError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// The Python exception of a model's error (a parameter out of range, a parameter file's line).
pub fn model_error(e: furuta_model::ModelError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The text of the file at `path`, or `FileNotFoundError`/`OSError` naming it.
pub fn read_text(path: &std::path::Path) -> PyResult<String> {
    std::fs::read_to_string(path).map_err(|e| io_error(path, e))
}

/// The Python exception of an I/O error on `path`, the command line's message.
pub fn io_error(path: &std::path::Path, e: std::io::Error) -> PyErr {
    let message = format!("cannot read {}: {e}", path.display());
    match e.kind() {
        std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
        _ => PyOSError::new_err(message),
    }
}

/// Writes `bytes` to `path`, or raises `OSError` naming it.
pub fn write_file(path: &std::path::Path, bytes: &[u8]) -> PyResult<()> {
    furuta_ident::io::write_file(path, bytes).map_err(ident_error)
}
