//! wvbi's typed errors as Python exceptions (classes defined in `wvbi/errors.py`): the message is
//! wvbi's own (`wvbi::error_text`, causes included, as the CLI prints it); a configuration error
//! also carries its file, line, column and field as attributes; a missing file is Python's
//! `FileNotFoundError`.

use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError};
use pyo3::prelude::*;
use pyo3::types::PyType;
use wvbi::config::ConfigError;

/// An instance of the exception class `name` of `wvbi.errors`, with `message`.
fn raise<'py>(py: Python<'py>, name: &str, message: String) -> PyResult<Bound<'py, PyAny>> {
    let class = py.import("wvbi.errors")?.getattr(name)?;
    let class = class.cast_into::<PyType>()?;
    class.call1((message,))
}

/// `wvbi.errors.<name>(message)` as a `PyErr` (a `RuntimeError` if the class cannot be found,
/// which only a broken installation causes).
pub(crate) fn wvbi_error(py: Python<'_>, name: &str, error: &dyn std::error::Error) -> PyErr {
    let message = wvbi::error_text(error);
    match raise(py, name, message.clone()) {
        Ok(instance) => PyErr::from_value(instance),
        Err(_) => PyRuntimeError::new_err(format!("wvbi.errors.{name} unavailable: {message}")),
    }
}

/// An I/O failure: `FileNotFoundError` for a missing file, `OSError` otherwise, with wvbi's text.
pub(crate) fn io_error(error: &dyn std::error::Error, io: &std::io::Error) -> PyErr {
    let message = wvbi::error_text(error);
    if io.kind() == std::io::ErrorKind::NotFound {
        PyFileNotFoundError::new_err(message)
    } else {
        PyOSError::new_err(message)
    }
}

/// A configuration error: `FileNotFoundError`/`OSError` when the file could not be read,
/// `wvbi.errors.ConfigError` with `path`, `line`, `column`, `field` and `reason` otherwise.
pub(crate) fn config_error(py: Python<'_>, error: &ConfigError) -> PyErr {
    match error {
        ConfigError::Read { source, .. } => io_error(error, source),
        ConfigError::Field {
            path,
            location,
            field,
            message,
        } => {
            let build = || -> PyResult<Bound<'_, PyAny>> {
                let instance = raise(py, "ConfigError", wvbi::error_text(error))?;
                instance.setattr("path", path.display().to_string())?;
                instance.setattr("line", location.as_ref().map(|l| l.line))?;
                instance.setattr("column", location.as_ref().map(|l| l.column))?;
                instance.setattr("field", field)?;
                instance.setattr("reason", message)?;
                Ok(instance)
            };
            match build() {
                Ok(instance) => PyErr::from_value(instance),
                Err(e) => e,
            }
        }
    }
}

/// A signal error as `wvbi.errors.SignalError`.
pub(crate) fn signal_error(py: Python<'_>, error: &wvbi::signal::SignalError) -> PyErr {
    wvbi_error(py, "SignalError", error)
}

/// A log error: `FileNotFoundError`/`OSError` for the file system, `wvbi.errors.LogError` for
/// the content.
pub(crate) fn log_error(py: Python<'_>, error: &wvbi::log::LogError) -> PyErr {
    match error {
        wvbi::log::LogError::Io { source, .. } => io_error(error, source),
        _ => wvbi_error(py, "LogError", error),
    }
}
