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

/// Every field: name, getter, setter.
type Field = (&'static str, fn(&Params) -> f64, fn(&mut Params, f64));

macro_rules! fields {
    ($($f:ident),* $(,)?) => {
        const FIELDS: &[Field] = &[$((stringify!($f), |p| p.$f, |p, v| p.$f = v)),*];
    };
}

fields!(
    a_psi,
    mgl,
    b_psi,
    c_psi,
    k_g,
    c_cf,
    b_phi,
    c_phi,
    a1,
    b1,
    a2,
    b2,
    t1,
    t2,
    k_r,
    t_z,
    t_p,
    u_max,
    coulomb_band,
    psi_min,
    psi_max,
    phi_min,
    phi_max,
);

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
                let Some(f) = FIELDS.iter().find(|f| f.0 == name) else {
                    let names: Vec<&str> = FIELDS.iter().map(|f| f.0).collect();
                    return Err(errors::value(format!(
                        "unknown parameter `{name}` (parameters: {})",
                        names.join(", ")
                    )));
                };
                let v: f64 = v.extract().map_err(|_| {
                    pyo3::exceptions::PyTypeError::new_err(format!("{name} must be a number"))
                })?;
                (f.2)(&mut p, v);
            }
        }
        p.validate().map_err(errors::config)?;
        Ok(Self(p))
    }

    // One getter per parameter (model.md §3 names, SI units; documented on `Params`).
    #[getter]
    fn a_psi(&self) -> f64 {
        self.0.a_psi
    }

    #[getter]
    fn mgl(&self) -> f64 {
        self.0.mgl
    }

    #[getter]
    fn b_psi(&self) -> f64 {
        self.0.b_psi
    }

    #[getter]
    fn c_psi(&self) -> f64 {
        self.0.c_psi
    }

    #[getter]
    fn k_g(&self) -> f64 {
        self.0.k_g
    }

    #[getter]
    fn c_cf(&self) -> f64 {
        self.0.c_cf
    }

    #[getter]
    fn b_phi(&self) -> f64 {
        self.0.b_phi
    }

    #[getter]
    fn c_phi(&self) -> f64 {
        self.0.c_phi
    }

    #[getter]
    fn a1(&self) -> f64 {
        self.0.a1
    }

    #[getter]
    fn b1(&self) -> f64 {
        self.0.b1
    }

    #[getter]
    fn a2(&self) -> f64 {
        self.0.a2
    }

    #[getter]
    fn b2(&self) -> f64 {
        self.0.b2
    }

    #[getter]
    fn t1(&self) -> f64 {
        self.0.t1
    }

    #[getter]
    fn t2(&self) -> f64 {
        self.0.t2
    }

    #[getter]
    fn k_r(&self) -> f64 {
        self.0.k_r
    }

    #[getter]
    fn t_z(&self) -> f64 {
        self.0.t_z
    }

    #[getter]
    fn t_p(&self) -> f64 {
        self.0.t_p
    }

    #[getter]
    fn u_max(&self) -> f64 {
        self.0.u_max
    }

    #[getter]
    fn coulomb_band(&self) -> f64 {
        self.0.coulomb_band
    }

    #[getter]
    fn psi_min(&self) -> f64 {
        self.0.psi_min
    }

    #[getter]
    fn psi_max(&self) -> f64 {
        self.0.psi_max
    }

    #[getter]
    fn phi_min(&self) -> f64 {
        self.0.phi_min
    }

    #[getter]
    fn phi_max(&self) -> f64 {
        self.0.phi_max
    }

    /// Every parameter by name.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for f in FIELDS {
            d.set_item(f.0, (f.1)(&self.0))?;
        }
        Ok(d)
    }

    /// Names of every parameter.
    #[staticmethod]
    fn names() -> Vec<&'static str> {
        FIELDS.iter().map(|f| f.0).collect()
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
            let f = FIELDS
                .iter()
                .find(|f| f.0 == k)
                .ok_or_else(|| errors::value(format!("unknown parameter `{k}`")))?;
            (f.2)(&mut p, v);
        }
        p.validate().map_err(errors::config)?;
        Ok(Self(p))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduced<'py, (Items,)>> {
        let items = FIELDS.iter().map(|f| (f.0, (f.1)(&slf.get().0))).collect();
        Ok((slf.get_type().getattr("_from_items")?, (items,)))
    }

    fn __repr__(&self) -> String {
        let cells: Vec<String> = FIELDS
            .iter()
            .map(|f| format!("{}={:?}", f.0, (f.1)(&self.0)))
            .collect();
        format!("Params({})", cells.join(", "))
    }
}
