//! Checked numpy inputs: the wrong type is a `TypeError`, the wrong shape or a non-finite value a
//! `ValueError`, both naming the argument.

use numpy::{
    PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

/// `obj` as a float64 array whose shape satisfies `shape_ok`; returns (rows of the first
/// dimension, values in C order).
pub fn float64(
    obj: &Bound<'_, PyAny>,
    name: &str,
    expected: &str,
    shape_ok: impl Fn(&[usize]) -> bool,
) -> PyResult<(Vec<usize>, Vec<f64>)> {
    let Ok(untyped) = obj.cast::<PyUntypedArray>() else {
        let ty = obj
            .get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_default();
        return Err(PyTypeError::new_err(format!(
            "{name}: expected a numpy float64 array of shape {expected}, got {ty}"
        )));
    };
    let Ok(arr) = untyped.cast::<PyArrayDyn<f64>>() else {
        let dt = untyped.dtype().to_string();
        return Err(PyTypeError::new_err(format!(
            "{name}: expected dtype float64, got {dt} (convert with .astype(float))"
        )));
    };
    let shape = arr.shape().to_vec();
    if !shape_ok(&shape) {
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape {expected}, got {shape:?}"
        )));
    }
    let ro: PyReadonlyArrayDyn<'_, f64> = arr.readonly();
    let view = ro.as_array();
    // A broadcast view can stand for far more elements than memory holds: a MemoryError, not
    // an abort of the interpreter.
    let mut values = buffer(view.len(), name)?;
    values.extend(view.iter().copied());
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "{name}: element {i} is {} (every value must be finite)",
            values[i]
        )));
    }
    Ok((shape, values))
}

/// An empty vector with room for `n` values, or a `MemoryError` naming `name` (never an abort).
pub fn buffer(n: usize, name: &str) -> PyResult<Vec<f64>> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|_| {
        pyo3::exceptions::PyMemoryError::new_err(format!("{name}: {n} values do not fit in memory"))
    })?;
    Ok(v)
}

/// A finite float argument.
pub fn finite(v: f64, name: &str) -> PyResult<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(PyValueError::new_err(format!(
            "{name} must be finite (got {v})"
        )))
    }
}
