//! The exceptions of the bindings, and how the library's errors become them.
//!
//! `ModelError` (a `ValueError`) is bad input: a model or scenario that does not
//! parse or is ill-posed, a name the model does not have, settings the integrator
//! refuses. It carries `.line` and `.column` (1-based, `None` when the error has
//! no place in a text) and `.message` (the error without the position).
//! `SolverError` (a `RuntimeError`) is an integration that failed, with `.time`.
//! `InternalError` is a panic caught at the boundary: a bug to report.

use std::panic::{AssertUnwindSafe, catch_unwind};

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    bondkit,
    ModelError,
    PyValueError,
    "Bad input: a model or scenario that does not parse or is ill-posed, an unknown name, refused settings. Attributes: line, column (1-based, None without a place), message, path (None for text)."
);
pyo3::create_exception!(
    bondkit,
    SolverError,
    PyRuntimeError,
    "An integration that failed. Attributes: time (where it stopped, None when unknown), message."
);
pyo3::create_exception!(
    bondkit,
    InternalError,
    PyRuntimeError,
    "A bug in bondkit caught at the boundary (a Rust panic); please report it with its message."
);

/// Where an error was found: the file (when it came from one) and the 1-based
/// line and column.
#[derive(Debug, Clone, Default)]
pub struct Place {
    pub path: Option<String>,
    pub line: Option<usize>,
    pub column: Option<usize>,
}

/// A `ModelError` for `message` found at `place`; its text is written as the
/// command line writes it, `path:line:column: message`.
pub fn model_error(message: String, place: Place) -> PyErr {
    let position = match (place.line, place.column) {
        (Some(line), Some(column)) => Some(format!("{line}:{column}")),
        (Some(line), None) => Some(line.to_string()),
        _ => None,
    };
    let prefix: Vec<String> = [place.path.clone(), position]
        .into_iter()
        .flatten()
        .collect();
    let text = match prefix.is_empty() {
        true => message.clone(),
        false => format!("{}: {message}", prefix.join(":")),
    };
    let err = ModelError::new_err(text);
    with_attributes(
        err,
        &[
            ("message", Attr::Text(message)),
            ("path", Attr::from(place.path)),
            ("line", Attr::from(place.line)),
            ("column", Attr::from(place.column)),
        ],
    )
}

/// The text of a model or scenario file; raises OSError when it cannot be
/// read and ModelError at the first byte that is not UTF-8 (a leading
/// byte-order mark is dropped).
pub fn read_text(path: &std::path::Path) -> PyResult<String> {
    let bytes = std::fs::read(path)?;
    bondgraph::model::file::text_from_bytes(bytes).map_err(|e| match e {
        bondgraph::Error::NotUtf8 { line, column, byte } => model_error(
            format!("byte 0x{byte:02x} is not UTF-8; bondkit reads UTF-8 text"),
            Place {
                path: Some(path.display().to_string()),
                line: Some(line),
                column: Some(column),
            },
        ),
        other => model_error(other.to_string(), Place::default()),
    })
}

/// A `SolverError` with the time the integration stopped at.
pub fn solver_error(message: String, time: Option<f64>) -> PyErr {
    let err = SolverError::new_err(message.clone());
    with_attributes(
        err,
        &[
            ("message", Attr::Text(message)),
            ("time", Attr::Number(time)),
        ],
    )
}

/// An attribute value of an exception.
enum Attr {
    Text(String),
    Count(Option<usize>),
    Number(Option<f64>),
    Name(Option<String>),
}

impl From<Option<usize>> for Attr {
    fn from(v: Option<usize>) -> Self {
        Attr::Count(v)
    }
}

impl From<Option<String>> for Attr {
    fn from(v: Option<String>) -> Self {
        Attr::Name(v)
    }
}

fn with_attributes(err: PyErr, attributes: &[(&str, Attr)]) -> PyErr {
    Python::attach(|py| {
        let value = err.value(py);
        for (name, attr) in attributes {
            let set = match attr {
                Attr::Text(s) => value.setattr(*name, s),
                Attr::Count(v) => value.setattr(*name, v),
                Attr::Number(v) => value.setattr(*name, v),
                Attr::Name(v) => value.setattr(*name, v),
            };
            // Setting an attribute on a fresh exception does not fail; if it
            // did, the exception without it is still the right one to raise.
            drop(set);
        }
    });
    err
}

/// The exception for an error of the `bondgraph` crate, at `path` when it came
/// from a file: a failed integration is a `SolverError`, anything else bad input.
pub fn from_bondgraph(error: bondgraph::Error, path: Option<&str>) -> PyErr {
    use bondgraph::Error as E;
    let place = |line, column| Place {
        path: path.map(str::to_string),
        line: Some(line),
        column: Some(column),
    };
    match error {
        E::Simulation {
            error: ref inner, ..
        } => {
            let time = inner.time();
            solver_error(error.to_string(), time)
        }
        E::Ron {
            line,
            column,
            message,
        } => model_error(message, place(line, column)),
        E::At {
            line,
            column,
            error,
        } => model_error(error.to_string(), place(line, column)),
        other => model_error(
            other.to_string(),
            Place {
                path: path.map(str::to_string),
                ..Place::default()
            },
        ),
    }
}

/// Runs `f`, turning a panic into `InternalError`: a panic must not unwind into
/// the interpreter (PyO3 would raise a `PanicException`, which `except
/// Exception` does not catch).
pub fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|panic| {
        let what = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic without a message".to_string());
        Err(InternalError::new_err(format!(
            "internal error in bondkit (please report it): {what}"
        )))
    })
}
