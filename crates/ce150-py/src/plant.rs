//! `Plant`: the core's f64 model and RK4 step over numpy arrays.

use ce150_core::{Plant, PlantState};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::arrays;
use crate::errors;
use crate::linearize::state_from;
use crate::params::PyParams;

/// The CE150 plant: state (ψ, ψ̇, φ, φ̇, x₁, ω₁, x₂, ω₂, x_r) in rad, rad/s and MU.
#[pyclass(name = "Plant", module = "ce150._native")]
pub struct PyPlant {
    plant: Plant<f64>,
    state: PlantState<f64>,
}

/// A trimmed state and the inputs that hold it.
type Trimmed<'py> = (Bound<'py, PyArray1<f64>>, (f64, f64));

#[pymethods]
impl PyPlant {
    #[new]
    #[pyo3(signature = (params = None, state = None))]
    fn new(
        params: Option<PyRef<'_, PyParams>>,
        state: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let plant = Plant::new(PyParams::or_default(params.as_deref())).map_err(errors::config)?;
        let state = match state {
            Some(s) => state_from(s, "state")?,
            None => plant.resting_state(0.0),
        };
        Ok(Self { plant, state })
    }

    /// The state, float64 array of 9 (a copy).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.state.as_slice().to_vec().into_pyarray(py)
    }

    #[setter]
    fn set_state(&mut self, value: &Bound<'_, PyAny>) -> PyResult<()> {
        self.state = state_from(value, "state")?;
        Ok(())
    }

    /// The parameters.
    #[getter]
    fn params(&self) -> PyParams {
        PyParams(*self.plant.params())
    }

    /// The state hovering at rest at (`elevation`, `azimuth`) (rad) and the inputs (u₁, u₂)
    /// that hold it; sets `.state` to it.
    #[pyo3(signature = (elevation = 0.0, azimuth = 0.0))]
    fn trim<'py>(
        &mut self,
        py: Python<'py>,
        elevation: f64,
        azimuth: f64,
    ) -> PyResult<Trimmed<'py>> {
        let p = self.plant.params();
        let psi = arrays::finite(elevation, "elevation")?;
        let phi = arrays::finite(azimuth, "azimuth")?;
        if psi < p.psi_min || psi > p.psi_max {
            return Err(errors::value(format!(
                "elevation must be within the stops [{}, {}] rad (got {psi})",
                p.psi_min, p.psi_max
            )));
        }
        self.state = self.plant.trimmed_state(psi, phi);
        Ok((self.state(py), p.trim(psi)))
    }

    /// Integrates from `.state` with inputs `u` ((N, 2) float64, MU, each held for `dt` s) and
    /// optional disturbances `disturbance` ((N, 2), rad/s²); returns the (N + 1, 9) states and
    /// leaves `.state` at the last one. The GIL is released while it runs.
    #[pyo3(signature = (u, dt, *, disturbance = None))]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        u: &Bound<'py, PyAny>,
        dt: f64,
        disturbance: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (shape, u) = arrays::float64(u, "u", "(N, 2)", |s| s.len() == 2 && s[1] == 2)?;
        let n = shape[0];
        let d = match disturbance {
            Some(d) => {
                let (ds, d) =
                    arrays::float64(d, "disturbance", "(N, 2)", |s| s.len() == 2 && s[1] == 2)?;
                if ds[0] != n {
                    return Err(errors::value(format!(
                        "disturbance: expected {n} rows like u, got {}",
                        ds[0]
                    )));
                }
                d
            }
            None => {
                let mut d = arrays::buffer(2 * n, "disturbance")?;
                d.resize(2 * n, 0.0);
                d
            }
        };
        if !(dt.is_finite() && dt > 0.0 && dt <= 0.1) {
            return Err(errors::value(format!(
                "dt must be in (0, 0.1] s (got {dt})"
            )));
        }
        let plant = self.plant;
        let mut x = self.state;
        let rows = n
            .checked_add(1)
            .and_then(|r| r.checked_mul(9))
            .unwrap_or(usize::MAX);
        let mut out = arrays::buffer(rows, "the result")?;
        let out = py.detach(move || {
            out.extend_from_slice(x.as_slice());
            for k in 0..n {
                plant.step(
                    &mut x,
                    [u[2 * k], u[2 * k + 1]],
                    [d[2 * k], d[2 * k + 1]],
                    dt,
                );
                out.extend_from_slice(x.as_slice());
            }
            (out, x)
        });
        self.state = out.1;
        let a = Array2::from_shape_vec((n + 1, 9), out.0).expect("n + 1 rows of 9");
        Ok(a.into_pyarray(py))
    }

    /// The Jacobians (A, B, C), float64 (9, 9), (9, 2), (2, 9), about the trim at
    /// (`elevation`, `azimuth`) (rad), or about `state` and `u` if both are given.
    #[pyo3(signature = (elevation = 0.0, azimuth = 0.0, *, state = None, u = None))]
    fn linearize<'py>(
        &self,
        py: Python<'py>,
        elevation: f64,
        azimuth: f64,
        state: Option<&Bound<'py, PyAny>>,
        u: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<crate::linearize::Matrices<'py>> {
        crate::linearize::linearize(py, &self.plant, elevation, azimuth, state, u)
    }

    /// The state at rest at (`elevation`, `azimuth`) (rad) and the inputs that hold it,
    /// refusing what the stops or u_max forbid; `.state` is left alone.
    #[pyo3(signature = (elevation = 0.0, azimuth = 0.0))]
    fn operating_point<'py>(
        &self,
        py: Python<'py>,
        elevation: f64,
        azimuth: f64,
    ) -> PyResult<crate::linearize::Trim<'py>> {
        crate::linearize::trim_arrays(py, &self.plant, elevation, azimuth)
    }

    /// One RK4 step of `dt` s from `state` ((9,) float64) with inputs `u` ((2,) float64, MU,
    /// saturated) and disturbances `d` ((2,), rad/s²); returns the next state, `.state` is left
    /// alone.
    #[pyo3(signature = (state, u, dt, d = None))]
    fn step<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        dt: f64,
        d: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::linearize::step(py, &self.plant, state, u, dt, d)
    }

    /// The state derivative at `state` with inputs `u` = (u₁, u₂) and disturbance `d` (rad/s²).
    #[pyo3(signature = (state, u, d = None))]
    fn derivatives<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
        u: (f64, f64),
        d: Option<(f64, f64)>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x = state_from(state, "state")?;
        let d = d.unwrap_or((0.0, 0.0));
        for (v, n) in [(u.0, "u[0]"), (u.1, "u[1]"), (d.0, "d[0]"), (d.1, "d[1]")] {
            arrays::finite(v, n)?;
        }
        let dx = self.plant.derivatives(&x, [u.0, u.1], [d.0, d.1]);
        Ok(dx.as_slice().to_vec().into_pyarray(py))
    }
}
