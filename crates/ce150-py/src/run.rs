//! Whole runs: `simulate`, `write_mcap`, `sweep_range`. Each releases the GIL and polls for
//! Ctrl-C every 20 ms, so a KeyboardInterrupt stops the Rust work within milliseconds.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::RecvTimeoutError;
use std::time::Duration;

use ce150_core::{Params, Preset};
use ce150_sim::log::{LogContext, LogError, METRIC_NAMES, metric_values};
use ce150_sim::metrics::{self, AxisMetrics};
use ce150_sim::sweep::SweepConfig;
use ce150_sim::{Scenario, Trace};
use numpy::{IntoPyArray, PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyKeyboardInterrupt, PyOSError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::control::preset_from;
use crate::errors;
use crate::scenario::PyScenario;

/// Runs `work` on a helper thread with the GIL released; a pending signal (Ctrl-C) sets its
/// cancel flag, waits for it to stop and raises. The result comes back over a channel, so the
/// caller wakes the moment the work is done (not at the next poll) and checks for signals every
/// 20 ms meanwhile.
fn interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> T + Send,
) -> PyResult<T> {
    let cancel = AtomicBool::new(false);
    let (tx, rx) = std::sync::mpsc::sync_channel(1);
    std::thread::scope(|s| {
        let cancel = &cancel;
        let h = s.spawn(move || {
            // A failed send means the caller is gone; nothing is waiting for the result.
            let _ = tx.send(work(cancel));
        });
        let internal = || pyo3::exceptions::PyRuntimeError::new_err("internal error (panic)");
        let mut rx = rx;
        loop {
            // The receiver travels into the GIL-free closure and back (it is Send, not Sync).
            let (got, back) = py.detach(move || (rx.recv_timeout(Duration::from_millis(20)), rx));
            rx = back;
            match got {
                Ok(v) => {
                    // Joined by hand, so a panic cannot resurface from the scope.
                    return h.join().map(|()| v).map_err(|_| internal());
                }
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => {
                    let _ = py.detach(|| h.join());
                    return Err(internal());
                }
            }
            if let Err(e) = py.check_signals() {
                cancel.store(true, Ordering::Relaxed);
                let _ = py.detach(|| h.join());
                return Err(e);
            }
        }
    })
}

fn preset_of(sc: &Scenario, preset: Option<&str>) -> PyResult<Preset> {
    preset.map_or(Ok(sc.preset), preset_from)
}

fn metrics_dict<'py>(py: Python<'py>, m: &[AxisMetrics; 2]) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for (axis, am) in ["elevation", "azimuth"].iter().zip(m) {
        let d = PyDict::new(py);
        for (n, v) in METRIC_NAMES.iter().zip(metric_values(am)) {
            d.set_item(*n, v)?;
        }
        out.set_item(*axis, d)?;
    }
    Ok(out)
}

fn axis_metrics(sc: &Scenario, tr: &Trace) -> [AxisMetrics; 2] {
    [0, 1].map(|a| metrics::axis(tr, &sc.reference[a], a, sc.dt, sc.duration))
}

fn float_fields(tr: &mut Trace) -> [(&'static str, &mut Vec<f64>); 23] {
    let [q0, q1] = &mut tr.q;
    let [qd0, qd1] = &mut tr.qd;
    let [w0, w1] = &mut tr.w;
    let [m0, m1] = &mut tr.measured;
    let [r0, r1] = &mut tr.r;
    let [s0, s1] = &mut tr.q_ref;
    let [u0, u1] = &mut tr.u;
    let [g0, g1] = &mut tr.sigma;
    let [e0, e1] = &mut tr.disturbance_estimate;
    let [v0, v1] = &mut tr.velocity_estimate;
    let [d0, d1] = &mut tr.disturbance;
    [
        ("t", &mut tr.t),
        ("psi", q0),
        ("phi", q1),
        ("psi_dot", qd0),
        ("phi_dot", qd1),
        ("w1", w0),
        ("w2", w1),
        ("psi_measured", m0),
        ("phi_measured", m1),
        ("psi_ref", r0),
        ("phi_ref", r1),
        ("psi_ref_smoothed", s0),
        ("phi_ref_smoothed", s1),
        ("u1", u0),
        ("u2", u1),
        ("psi_sigma", g0),
        ("phi_sigma", g1),
        ("psi_disturbance_estimate", e0),
        ("phi_disturbance_estimate", e1),
        ("psi_velocity_estimate", v0),
        ("phi_velocity_estimate", v1),
        ("psi_disturbance", d0),
        ("phi_disturbance", d1),
    ]
}

fn bool_fields(tr: &mut Trace) -> [(&'static str, &mut Vec<bool>); 3] {
    let [a, b] = &mut tr.saturated;
    [
        ("saturated1", a),
        ("saturated2", b),
        ("fault", &mut tr.fault),
    ]
}

/// Runs `scenario` with `preset` (its own if None). Returns (arrays, metrics, table): a dict of
/// float64/bool arrays (one entry per controller sample), the metrics per axis in SI units, and
/// the Markdown table `ce150-sim run` prints.
#[pyfunction]
#[pyo3(signature = (scenario, *, preset = None))]
pub fn simulate<'py>(
    py: Python<'py>,
    scenario: PyRef<'py, PyScenario>,
    preset: Option<&str>,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>, String)> {
    let sc = scenario.0.clone();
    let p = preset_of(&sc, preset)?;
    let (mut tr, m) = interruptible(py, |cancel| {
        let cfg = ce150_sim::simulate::controller_config(&sc, Some(p))?;
        let tr = ce150_sim::simulate::simulate_with(&sc, &Params::default(), &cfg, Some(cancel))?;
        let m = axis_metrics(&sc, &tr);
        Ok::<_, ce150_sim::SimError>((tr, m))
    })?
    .map_err(errors::sim)?;
    let arrays = PyDict::new(py);
    for (name, v) in float_fields(&mut tr) {
        arrays.set_item(name, std::mem::take(v).into_pyarray(py))?;
    }
    for (name, v) in bool_fields(&mut tr) {
        arrays.set_item(name, std::mem::take(v).into_pyarray(py))?;
    }
    let table = ce150_sim::report::markdown(&ce150_sim::report::rows(p.name(), &m));
    Ok((arrays, metrics_dict(py, &m)?, table))
}

/// Writes the MCAP log of a run given the arrays `simulate` returned, atomically.
#[pyfunction]
#[pyo3(signature = (scenario, arrays, path, *, preset = None, force = false))]
pub fn write_mcap(
    py: Python<'_>,
    scenario: PyRef<'_, PyScenario>,
    arrays: &Bound<'_, PyDict>,
    path: PathBuf,
    preset: Option<&str>,
    force: bool,
) -> PyResult<PathBuf> {
    let sc = scenario.0.clone();
    let p = preset_of(&sc, preset)?;
    let mut tr = Trace::default();
    let get = |name: &str| {
        arrays.get_item(name)?.ok_or_else(|| {
            errors::value(format!(
                "arrays: missing `{name}` (pass the dict simulate returned)"
            ))
        })
    };
    for (name, v) in float_fields(&mut tr) {
        let a = get(name)?;
        let a = a.cast::<PyArray1<f64>>().map_err(|_| {
            PyTypeError::new_err(format!("arrays[{name:?}]: expected a float64 array"))
        })?;
        *v = a.readonly().as_array().to_vec();
    }
    for (name, v) in bool_fields(&mut tr) {
        let a = get(name)?;
        let a = a.cast::<PyArray1<bool>>().map_err(|_| {
            PyTypeError::new_err(format!("arrays[{name:?}]: expected a bool array"))
        })?;
        *v = a.readonly().as_array().to_vec();
    }
    let n = tr.t.len();
    let mut lens: Vec<usize> = float_fields(&mut tr).iter().map(|f| f.1.len()).collect();
    lens.extend(bool_fields(&mut tr).iter().map(|f| f.1.len()));
    if lens.iter().any(|&l| l != n) {
        return Err(errors::value(
            "arrays: every array must have the same length",
        ));
    }
    let r = interruptible(py, |cancel| {
        let nominal = Params::default();
        let plant = sc.plant_params(&nominal);
        let m = axis_metrics(&sc, &tr);
        let ctx = LogContext {
            scenario: &sc,
            preset: p,
            nominal: &nominal,
            plant: &plant,
            metrics: &m,
        };
        ce150_sim::log::write_log(&path, force, &tr, &ctx, Some(cancel))
    })?;
    r.map_err(|e| match e {
        LogError::Cancelled => PyKeyboardInterrupt::new_err("interrupted; no log written"),
        LogError::Output(o) if o.error.kind() == std::io::ErrorKind::AlreadyExists => {
            pyo3::exceptions::PyFileExistsError::new_err(o.to_string())
        }
        e => PyOSError::new_err(e.to_string()),
    })
}

/// Draws `start..stop` of a sweep (all cores, or `threads`): a list of dicts with `index`,
/// `seed`, `relative` (17 deviations), and `metrics` (as `simulate`'s) or `error`.
#[pyfunction]
#[pyo3(signature = (scenario, start, stop, *, uncertainty = 0.3, seed = 0, preset = None, threads = 0))]
#[allow(clippy::too_many_arguments)]
pub fn sweep_range<'py>(
    py: Python<'py>,
    scenario: PyRef<'py, PyScenario>,
    start: usize,
    stop: usize,
    uncertainty: f64,
    seed: u64,
    preset: Option<&str>,
    threads: usize,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    if !(0.0..=0.9).contains(&uncertainty) {
        return Err(errors::value(format!(
            "uncertainty must be in [0, 0.9] (got {uncertainty})"
        )));
    }
    if stop < start {
        return Err(errors::value(format!(
            "stop ({stop}) is before start ({start})"
        )));
    }
    let sc = scenario.0.clone();
    sc.validate(&Params::default())
        .map_err(|e| errors::value(e.to_string()))?;
    let cfg = SweepConfig {
        n: stop,
        uncertainty,
        seed,
        preset: preset.map(preset_from).transpose()?,
        threads,
    };
    let done = AtomicUsize::new(0);
    let draws = interruptible(py, |cancel| {
        ce150_sim::sweep::run_range(&sc, &cfg, start..stop, &done, Some(cancel))
    })?;
    draws
        .iter()
        .map(|d| {
            let out = PyDict::new(py);
            out.set_item("index", d.index)?;
            out.set_item("seed", d.seed)?;
            out.set_item("relative", d.relative.to_vec())?;
            match &d.outcome {
                Ok(m) => out.set_item("metrics", metrics_dict(py, m)?)?,
                Err(e) => out.set_item("error", e)?,
            }
            Ok(out)
        })
        .collect()
}
