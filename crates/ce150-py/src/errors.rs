//! Core and sim errors as Python exceptions, with the same messages the CLI prints.

use pyo3::PyErr;
use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};

/// A configuration the core rejected: `ValueError` naming the field.
pub fn config(e: ce150_core::ConfigError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A run that did not happen.
pub fn sim(e: ce150_sim::SimError) -> PyErr {
    match e {
        ce150_sim::SimError::Cancelled(_) => PyKeyboardInterrupt::new_err("interrupted"),
        e => PyValueError::new_err(e.to_string()),
    }
}

/// A `ValueError` with `msg`.
pub fn value(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}
