//! `Scenario`: a built-in, a TOML file or text, with overrides; pickles exactly (as JSON).

use ce150_core::Params;
use ce150_sim::Scenario;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::control::{gains_from, preset_from};
use crate::errors;

/// A scenario: what `ce150-sim run` runs.
#[pyclass(name = "Scenario", module = "ce150._native", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyScenario(pub Scenario);

/// A seed: an int (`TypeError` otherwise) in 0..2⁶⁴ (`ValueError` otherwise).
fn seed(key: &str, v: &Bound<'_, PyAny>) -> PyResult<u64> {
    if !v.is_instance_of::<pyo3::types::PyInt>() || v.is_instance_of::<pyo3::types::PyBool>() {
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "{key} must be an int"
        )));
    }
    v.extract::<u64>().map_err(|_| {
        errors::value(format!(
            "{key} must be in 0..=18446744073709551615 (got {v})"
        ))
    })
}

#[pymethods]
impl PyScenario {
    /// The built-in scenario `name` (see `builtins()`).
    #[staticmethod]
    fn builtin(name: &str) -> PyResult<Self> {
        ce150_sim::builtin(name).map(Self).ok_or_else(|| {
            errors::value(format!(
                "unknown scenario {name:?} (built-in: {})",
                ce150_sim::builtin::NAMES.join(", ")
            ))
        })
    }

    /// A built-in name or a TOML file path, resolved as `ce150-sim` resolves its argument.
    #[staticmethod]
    fn resolve(name: std::path::PathBuf) -> PyResult<Self> {
        let name = name
            .to_str()
            .ok_or_else(|| errors::value(format!("scenario: {name:?} is not valid UTF-8")))?;
        ce150_sim::resolve(name)
            .map(Self)
            .map_err(|e| errors::value(e.to_string()))
    }

    /// Names of the built-in scenarios.
    #[staticmethod]
    fn builtins() -> Vec<&'static str> {
        ce150_sim::builtin::NAMES.to_vec()
    }

    /// A TOML scenario file; errors name file, line and column.
    #[staticmethod]
    fn load(path: std::path::PathBuf) -> PyResult<Self> {
        // A path that cannot be opened is an OSError of the usual kind, as open() raises it.
        let meta = std::fs::metadata(&path).map_err(PyErr::from)?;
        if meta.is_dir() {
            return Err(pyo3::exceptions::PyIsADirectoryError::new_err(format!(
                "{}: is a directory, not a scenario file",
                path.display()
            )));
        }
        ce150_sim::file::load(&path)
            .map(Self)
            .map_err(|e| errors::value(e.to_string()))
    }

    /// TOML scenario text.
    #[staticmethod]
    #[pyo3(signature = (text, *, name = "scenario"))]
    fn parse(text: &str, name: &str) -> PyResult<Self> {
        ce150_sim::file::parse(text, "<string>", name)
            .map(Self)
            .map_err(|e| errors::value(e.to_string()))
    }

    /// A copy with some settings changed: `name`, `duration` (s), `dt` (s), `substeps`,
    /// `preset`, `delay`, `uncertainty` (uniform ±fraction of every coefficient), `plant_seed`,
    /// `sensor_seed`, `noise_deg`, `gains` (a dict as for `Controller`). Checked as a file is.
    #[pyo3(signature = (**overrides))]
    fn replace(&self, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut sc = self.0.clone();
        if let Some(kw) = overrides {
            for (k, v) in kw.iter() {
                let key: String = k.extract()?;
                let type_error = |what: &str| {
                    pyo3::exceptions::PyTypeError::new_err(format!(
                        "{key} must be {what} (got {})",
                        v.get_type()
                            .name()
                            .map_or_else(|_| "?".to_string(), |n| n.to_string())
                    ))
                };
                // bool is an int in Python; a flag given for a number is a mistake.
                let is_bool = v.is_instance_of::<pyo3::types::PyBool>();
                let num = || -> PyResult<f64> {
                    if is_bool {
                        return Err(type_error("a number"));
                    }
                    v.extract().map_err(|_| type_error("a number"))
                };
                let text = || -> PyResult<String> { v.extract().map_err(|_| type_error("a str")) };
                match key.as_str() {
                    "name" => sc.name = text()?,
                    "description" => sc.description = text()?,
                    "duration" => sc.duration = num()?,
                    "dt" => sc.dt = num()?,
                    "substeps" => {
                        if is_bool || !v.is_instance_of::<pyo3::types::PyInt>() {
                            return Err(type_error("an int"));
                        }
                        sc.substeps = v
                            .extract()
                            .map_err(|_| errors::value("substeps must be an integer in 1..=1000"))?
                    }
                    "preset" => sc.preset = preset_from(&text()?)?,
                    "delay" => {
                        if !is_bool {
                            return Err(type_error("a bool"));
                        }
                        sc.delay = v.extract()?;
                    }
                    "uncertainty" => sc.deviation.uniform = num()?,
                    "plant_seed" => sc.deviation.seed = seed(&key, &v)?,
                    "sensor_seed" => sc.sensor.seed = seed(&key, &v)?,
                    "noise_deg" => sc.sensor.noise_std = num()?.to_radians(),
                    "gains" => {
                        let d = v.cast::<PyDict>().map_err(|_| {
                            pyo3::exceptions::PyTypeError::new_err("gains must be a dict")
                        })?;
                        sc.gains = gains_from(Some(d))?;
                    }
                    other => {
                        return Err(errors::value(format!(
                            "unknown scenario setting {other:?} (settings: name, description, duration, dt, substeps, preset, delay, uncertainty, plant_seed, sensor_seed, noise_deg, gains)"
                        )));
                    }
                }
            }
        }
        sc.validate(&Params::default())
            .map_err(|e| errors::value(e.to_string()))?;
        Ok(Self(sc))
    }

    /// Name.
    #[getter]
    fn name(&self) -> &str {
        &self.0.name
    }

    /// One-line description.
    #[getter]
    fn description(&self) -> &str {
        &self.0.description
    }

    /// Simulated time, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.0.duration
    }

    /// Controller sample time, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.0.dt
    }

    /// Plant RK4 steps per controller sample.
    #[getter]
    fn substeps(&self) -> u32 {
        self.0.substeps
    }

    /// Preset name.
    #[getter]
    fn preset(&self) -> &'static str {
        self.0.preset.name()
    }

    /// One-sample computation delay.
    #[getter]
    fn delay(&self) -> bool {
        self.0.delay
    }

    /// Uniform ±fraction of the plant's parameter draw.
    #[getter]
    fn uncertainty(&self) -> f64 {
        self.0.deviation.uniform
    }

    /// Raw references (ψ, φ) at time `t`, rad.
    fn reference_at(&self, t: f64) -> (f64, f64) {
        let r = self.0.reference_at(t);
        (r[0], r[1])
    }

    /// The plant's parameters (nominal, deviated, plus friction).
    fn plant_params(&self) -> crate::params::PyParams {
        crate::params::PyParams(self.0.plant_params(&Params::default()))
    }

    /// Exact JSON form.
    fn to_json(&self) -> String {
        self.0.to_json()
    }

    /// From `to_json`'s output.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let sc = Scenario::from_json(text).map_err(errors::value)?;
        sc.validate(&Params::default())
            .map_err(|e| errors::value(e.to_string()))?;
        Ok(Self(sc))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<crate::params::Reduced<'py, (String,)>> {
        Ok((
            slf.get_type().getattr("from_json")?,
            (slf.get().0.to_json(),),
        ))
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, duration={:?}, dt={:?}, preset={:?})",
            self.0.name,
            self.0.duration,
            self.0.dt,
            self.0.preset.name()
        )
    }
}
