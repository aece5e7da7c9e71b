//! `Params`: the published defaults with keyword overrides, named as in model.md §3.

use ce150_core::Params;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors;

/// The CE150 model's parameters (SI units; see model.md §3).
#[pyclass(name = "Params", module = "ce150._native", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyParams(pub Params);

/// Parameters as (name, value) pairs.
type Items = Vec<(&'static str, f64)>;

/// What `__reduce__` returns: a callable and its arguments.
pub type Reduced<'py, A> = (Bound<'py, PyAny>, A);

impl PyParams {
    /// `params` or the defaults.
    pub fn or_default(p: Option<&PyParams>) -> Params {
        p.map_or_else(Params::default, |p| p.0)
    }
}

#[pymethods]
impl PyParams {
    #[new]
    #[pyo3(signature = (**overrides))]
    fn new(overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut p = Params::default();
        if let Some(kw) = overrides {
            for (k, v) in kw.iter() {
                let name: String = k.extract()?;
                let Some(f) = Params::field(&name) else {
                    let names: Vec<&str> = Params::FIELDS.iter().map(|f| f.name).collect();
                    return Err(errors::value(format!(
                        "unknown parameter {name:?} (parameters: {})",
                        names.join(", ")
                    )));
                };
                let v: f64 = v.extract().map_err(|_| {
                    if v.is_instance_of::<pyo3::types::PyInt>() {
                        errors::value(format!(
                            "{name} must be a finite number (got an int too large for a float)"
                        ))
                    } else {
                        pyo3::exceptions::PyTypeError::new_err(format!("{name} must be a number"))
                    }
                })?;
                (f.set)(&mut p, v);
            }
        }
        p.validate().map_err(errors::config)?;
        Ok(Self(p))
    }

    /// Any parameter by its name (`Params.names()`), SI units (documented on `ce150_core::Params`).
    fn __getattr__(&self, name: &str) -> PyResult<f64> {
        Params::field(name)
            .map(|f| (f.get)(&self.0))
            .ok_or_else(|| {
                pyo3::exceptions::PyAttributeError::new_err(format!(
                    "'Params' object has no attribute {name:?}"
                ))
            })
    }

    /// Every parameter by name.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for f in &Params::FIELDS {
            d.set_item(f.name, (f.get)(&self.0))?;
        }
        Ok(d)
    }

    /// Names of every parameter.
    #[staticmethod]
    fn names() -> Vec<&'static str> {
        Params::FIELDS.iter().map(|f| f.name).collect()
    }

    /// Trim inputs (u₁, u₂) in MU that hold `elevation` (rad) at rest.
    #[pyo3(signature = (elevation = 0.0))]
    fn trim(&self, elevation: f64) -> (f64, f64) {
        self.0.trim(elevation)
    }

    /// Rebuilds from `(name, value)` pairs (pickling).
    #[staticmethod]
    fn _from_items(items: Vec<(String, f64)>) -> PyResult<Self> {
        let mut p = Params::default();
        for (k, v) in items {
            let f = Params::field(&k)
                .ok_or_else(|| errors::value(format!("unknown parameter {k:?}")))?;
            (f.set)(&mut p, v);
        }
        p.validate().map_err(errors::config)?;
        Ok(Self(p))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduced<'py, (Items,)>> {
        let items = Params::FIELDS
            .iter()
            .map(|f| (f.name, (f.get)(&slf.get().0)))
            .collect();
        Ok((slf.get_type().getattr("_from_items")?, (items,)))
    }

    fn __repr__(&self) -> String {
        let cells: Vec<String> = Params::FIELDS
            .iter()
            .map(|f| format!("{}={:?}", f.name, (f.get)(&self.0)))
            .collect();
        format!("Params({})", cells.join(", "))
    }
}
