//! `identify`: the sim crate's identification on logs given as paths or as arrays, and its
//! result, with the same numbers and messages as `ce150-sim identify`.

use ce150_sim::identify as id_;
use ce150_sim::identify::{IdLog, Identification, IdentifyConfig};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::arrays;
use crate::errors;
use crate::params::PyParams;

/// The columns a log given as arrays must have (the CSV header's names).
const COLUMNS: [&str; 5] = id_::input::CSV_COLUMNS;

/// A log from a path (`str` or `os.PathLike`) or a dict of 1-D float64 arrays `t, u1, u2, psi,
/// phi` (and an optional `name`), checked as the CLI checks its logs.
fn log_from(obj: &Bound<'_, PyAny>, index: usize, u_max: f64) -> PyResult<IdLog> {
    if let Ok(d) = obj.cast::<PyDict>() {
        let name: String = match d.get_item("name")? {
            Some(n) => n.extract()?,
            None => format!("log {index}"),
        };
        let mut cols: Vec<Vec<f64>> = Vec::with_capacity(5);
        for c in COLUMNS {
            let v = d.get_item(c)?.ok_or_else(|| {
                errors::value(format!(
                    "{name}: missing array {c:?} (a log needs {})",
                    COLUMNS.join(", ")
                ))
            })?;
            let (_, values) =
                arrays::float64(&v, &format!("{name}: {c}"), "(n,)", |s| s.len() == 1)?;
            cols.push(values);
        }
        let phi = cols.pop().unwrap_or_default();
        let psi = cols.pop().unwrap_or_default();
        let u2 = cols.pop().unwrap_or_default();
        let u1 = cols.pop().unwrap_or_default();
        let t = cols.pop().unwrap_or_default();
        return IdLog::new(&name, &t, [u1, u2], [psi, phi], u_max)
            .map_err(|e| errors::value(e.to_string()));
    }
    let path: std::path::PathBuf = if obj.is_instance_of::<PyString>() {
        obj.extract::<String>()?.into()
    } else {
        obj.extract().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(format!(
                "log {index}: expected a path or a dict of arrays ({})",
                COLUMNS.join(", ")
            ))
        })?
    };
    id_::input::read(&path, u_max).map_err(|e| errors::value(e.to_string()))
}

/// The result of `identify`.
#[pyclass(name = "Identification", module = "ce150._native", frozen)]
pub struct PyIdentification {
    id: Identification,
    cfg: IdentifyConfig,
}

#[pymethods]
impl PyIdentification {
    /// The fitted parameters (the fixed ones at their values).
    #[getter]
    fn params(&self) -> PyParams {
        PyParams(self.id.params)
    }

    /// Names of the free parameters, in the order of `correlation`.
    #[getter]
    fn free(&self) -> Vec<&'static str> {
        self.id.estimates.iter().map(|e| e.name).collect()
    }

    /// Standard error of each free parameter, in its unit.
    #[getter]
    fn stderr(&self) -> Vec<(&'static str, f64)> {
        self.id
            .estimates
            .iter()
            .map(|e| (e.name, e.stderr))
            .collect()
    }

    /// 95 % interval of each free parameter.
    #[getter]
    fn interval(&self) -> Vec<(&'static str, (f64, f64))> {
        self.id
            .estimates
            .iter()
            .map(|e| (e.name, e.interval))
            .collect()
    }

    /// Whether the data determine each free parameter.
    #[getter]
    fn determined(&self) -> Vec<(&'static str, bool)> {
        self.id
            .estimates
            .iter()
            .map(|e| (e.name, e.determined))
            .collect()
    }

    /// Correlation matrix of the free parameters.
    #[getter]
    fn correlation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let c = &self.id.correlation;
        let rows: Vec<Vec<f64>> = (0..c.nrows())
            .map(|i| (0..c.ncols()).map(|j| c[(i, j)]).collect())
            .collect();
        PyArray2::from_vec2(py, &rows).map_err(|e| errors::value(e.to_string()))
    }

    /// Fit (elevation, azimuth) %, per fitting log name.
    #[getter]
    fn fit(&self) -> Vec<(String, (f64, f64))> {
        self.id
            .fit
            .iter()
            .map(|(n, f)| (n.clone(), (f[0], f[1])))
            .collect()
    }

    /// Warnings: parameters the data do not determine, strong correlations.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.id.warnings.clone()
    }

    /// Residual standard deviation, rad.
    #[getter]
    fn sigma(&self) -> f64 {
        self.id.sigma
    }

    /// Levenberg–Marquardt iterations.
    #[getter]
    fn iterations(&self) -> usize {
        self.id.iterations
    }

    /// The report `ce150-sim identify` prints, with validation fits `(name, (elevation,
    /// azimuth))`.
    #[pyo3(signature = (validation = Vec::new()))]
    fn report(&self, validation: Vec<(String, (f64, f64))>) -> String {
        let v: Vec<(String, [f64; 2])> = validation
            .into_iter()
            .map(|(n, f)| (n, [f.0, f.1]))
            .collect();
        id_::report::text(&self.id, &v)
    }

    /// The parameter file `ce150-sim identify --out` writes; `logs` names the sources.
    fn to_toml(&self, logs: Vec<String>) -> String {
        id_::report::toml(&self.id, &logs)
    }

    /// The fitted model on `log` (a path or a dict of arrays): its fit (elevation, azimuth) %,
    /// and the simulated elevation and azimuth at every sample (NaN in the warm-up).
    #[allow(clippy::type_complexity)]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        log: &Bound<'py, PyAny>,
    ) -> PyResult<(
        (f64, f64),
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        let l = log_from(log, 0, self.id.params.u_max)?;
        let params = self.id.params;
        let cfg = self.cfg.clone();
        let (fit, [e, a]) = py
            .detach(|| id_::simulate_log(&params, &l, &cfg))
            .map_err(|e| errors::value(e.to_string()))?;
        Ok(((fit[0], fit[1]), e.into_pyarray(py), a.into_pyarray(py)))
    }

    fn __repr__(&self) -> String {
        format!(
            "Identification({} free parameters, {} warnings)",
            self.id.estimates.len(),
            self.id.warnings.len()
        )
    }
}

/// Fits the plant to `logs` (paths or dicts of arrays): `fix` as (name, value or None) pairs,
/// `free` names, segment and warm-up in s, `threads` 0 for every core. Bad input is a
/// `ValueError` with the CLI's message.
#[pyfunction]
#[pyo3(signature = (logs, fix = Vec::new(), free = Vec::new(), segment = id_::DEFAULT_SEGMENT, warmup = id_::DEFAULT_WARMUP, threads = 0))]
pub fn identify(
    py: Python<'_>,
    logs: Vec<Bound<'_, PyAny>>,
    fix: Vec<(String, Option<f64>)>,
    free: Vec<String>,
    segment: f64,
    warmup: f64,
    threads: usize,
) -> PyResult<PyIdentification> {
    let cfg = IdentifyConfig {
        fix,
        free,
        segment,
        warmup,
        threads,
        ..IdentifyConfig::default()
    };
    let (start, _) = id_::selection(&cfg).map_err(|e| errors::value(e.to_string()))?;
    let logs: Vec<IdLog> = logs
        .iter()
        .enumerate()
        .map(|(i, l)| log_from(l, i, start.u_max))
        .collect::<PyResult<_>>()?;
    let id = py
        .detach(|| id_::identify(&logs, &cfg))
        .map_err(|e| errors::value(e.to_string()))?;
    Ok(PyIdentification { id, cfg })
}
