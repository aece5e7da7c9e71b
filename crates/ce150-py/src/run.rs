//! Whole runs: `simulate`, `write_mcap`, `sweep_range`, each a call into `ce150-sim`'s run layer
//! with the GIL released, polling for Ctrl-C every 20 ms so a KeyboardInterrupt stops the Rust
//! work within milliseconds; and the sweep statistics `distribution` and `worst`.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::RecvTimeoutError;
use std::time::Duration;

use ce150_core::Preset;
use ce150_sim::log::LogError;
use ce150_sim::log::LogOptions;
use ce150_sim::metrics::{self, AxisMetrics, METRICS};
use ce150_sim::sweep::SweepConfig;
use ce150_sim::trace::ColumnMut;
use ce150_sim::{AXES, CHANNELS, Run, Scenario, Trace};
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
    // Outlives the scope: the helper thread borrows it.
    let slot = std::sync::Mutex::new(Some(work));
    let slot = &slot;
    std::thread::scope(|s| {
        let cancel = &cancel;
        // The work runs on a helper thread so the caller can watch for Ctrl-C; if the system
        // refuses a thread, it runs here instead (without that watch).
        let take = move || slot.lock().ok().and_then(|mut w| w.take());
        // The sender moves into the thread, so a panic there disconnects the channel.
        let spawned = std::thread::Builder::new().spawn_scoped(s, move || {
            // A failed send means the caller is gone; nothing is waiting for the result.
            if let Some(w) = take() {
                let _ = tx.send(w(cancel));
            }
        });
        let h = match spawned {
            Ok(h) => h,
            Err(_) => {
                let w = take().ok_or_else(|| {
                    pyo3::exceptions::PyRuntimeError::new_err("internal error (no work)")
                })?;
                return Ok(py.detach(|| w(cancel)));
            }
        };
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

/// Metrics of both axes as `{"elevation": {"iae": …}, "azimuth": {…}}`, SI units.
pub fn metrics_dict<'py>(py: Python<'py>, m: &[AxisMetrics; 2]) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for (axis, am) in AXES.iter().zip(m) {
        let d = PyDict::new(py);
        for (metric, v) in METRICS.iter().zip(am.values()) {
            d.set_item(metric.name, v)?;
        }
        out.set_item(*axis, d)?;
    }
    Ok(out)
}

/// The inverse of [`metrics_dict`] for one axis: every metric must be there.
fn axis_metrics_from(d: &Bound<'_, PyAny>) -> PyResult<AxisMetrics> {
    let mut m = AxisMetrics::default();
    for metric in &METRICS {
        let v: f64 = d.get_item(metric.name)?.extract()?;
        metrics::set(&mut m, metric, v);
    }
    Ok(m)
}

/// Runs `scenario` with `preset` (its own if None; another preset runs without the scenario's
/// gain overrides). Returns (arrays, metrics, table): one array per channel (`CHANNELS`, or the
/// `channels` named, with `t` always), one entry per `every` controller samples; the metrics
/// per axis in SI units, at the full rate; and the table `ce150-sim run` prints.
#[pyfunction]
#[pyo3(signature = (scenario, *, preset = None, every = 1, channels = None))]
pub fn simulate<'py>(
    py: Python<'py>,
    scenario: PyRef<'py, PyScenario>,
    preset: Option<&str>,
    every: usize,
    channels: Option<Vec<String>>,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>, String)> {
    let sc = scenario.0.clone();
    let p = preset_of(&sc, preset)?;
    if every == 0 {
        return Err(errors::value("every must be at least 1 (got 0)"));
    }
    let selected = match &channels {
        Some(names) => {
            let names: Vec<&str> = names.iter().map(String::as_str).collect();
            Some(LogOptions::select(&names).map_err(|e| errors::value(format!("channels: {e}")))?)
        }
        None => None,
    };
    let kept = selected.as_ref().map_or(CHANNELS.len(), |v| v.len() + 1);
    let bytes = ce150_sim::run::trace_bytes(&sc, every, kept);
    if bytes > ce150_sim::run::MAX_TRACE_BYTES {
        return Err(pyo3::exceptions::PyMemoryError::new_err(format!(
            "{} samples of {kept} channels take {:.1} GiB; keep fewer (every=, channels=) or \
             stream a log of any length with `ce150-sim run`",
            sc.samples() / every,
            bytes / (1u64 << 30) as f64
        )));
    }
    let (mut trace, summary) = interruptible(py, |cancel| {
        ce150_sim::run::run_thinned(&sc, Some(p), Some(cancel), every)
    })?
    .map_err(errors::sim)?;
    let table = summary.table();
    let metrics = metrics_dict(py, &summary.metrics)?;
    let arrays = PyDict::new(py);
    for c in &CHANNELS {
        let wanted = c.name == "t"
            || selected
                .as_ref()
                .is_none_or(|v| v.iter().any(|s| s.name == c.name));
        if !wanted {
            continue;
        }
        match c.column_mut(&mut trace) {
            ColumnMut::Number(v) => arrays.set_item(c.name, std::mem::take(v).into_pyarray(py))?,
            ColumnMut::Boolean(v) => arrays.set_item(c.name, std::mem::take(v).into_pyarray(py))?,
        }
    }
    Ok((arrays, metrics, table))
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
    if path.as_os_str().as_encoded_bytes().contains(&0) {
        return Err(errors::value(
            "path: embedded null character (as open() rejects it)",
        ));
    }
    let sc = scenario.0.clone();
    let p = preset_of(&sc, preset)?;
    let mut tr = Trace::default();
    for c in &CHANNELS {
        let a = arrays.get_item(c.name)?.ok_or_else(|| {
            errors::value(format!(
                "arrays: missing {:?} (pass the dict simulate returned)",
                c.name
            ))
        })?;
        match c.column_mut(&mut tr) {
            ColumnMut::Number(v) => {
                let a = a.cast::<PyArray1<f64>>().map_err(|_| {
                    PyTypeError::new_err(format!("arrays[{:?}]: expected a float64 array", c.name))
                })?;
                *v = a.readonly().as_array().to_vec();
            }
            ColumnMut::Boolean(v) => {
                let a = a.cast::<PyArray1<bool>>().map_err(|_| {
                    PyTypeError::new_err(format!("arrays[{:?}]: expected a bool array", c.name))
                })?;
                *v = a.readonly().as_array().to_vec();
            }
        }
    }
    if let Some(name) = tr.ragged() {
        return Err(errors::value(format!(
            "arrays: {name:?} has another length than \"t\" (every array must have the same length)"
        )));
    }
    let r = interruptible(py, |cancel| {
        let run = Run::from_trace(&sc, p, tr);
        ce150_sim::log::write_log(&path, force, &sc, &run, Some(cancel))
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
    let sc = scenario.0.clone();
    let cfg = SweepConfig {
        n: stop,
        uncertainty,
        seed,
        preset: preset.map(preset_from).transpose()?,
        threads,
    };
    cfg.validate_range(&sc, start..stop)
        .map_err(|e| errors::value(e.to_string()))?;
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

/// Median, 95th percentile (nearest rank) and worst of `values`, as `ce150-sim sweep` prints
/// them (NaN for no values).
#[pyfunction]
pub fn distribution(values: Vec<f64>) -> (f64, f64, f64) {
    let mut v = values;
    let d = ce150_sim::sweep::distribution(&mut v);
    (d.median, d.p95, d.worst)
}

/// The position in `metrics` (each as `simulate` returns them) of the worst draw, as
/// `ce150-sim sweep` picks it; None if empty.
#[pyfunction]
pub fn worst(metrics: Vec<Bound<'_, PyAny>>) -> PyResult<Option<usize>> {
    let all: Vec<[AxisMetrics; 2]> = metrics
        .iter()
        .map(|m| {
            Ok([
                axis_metrics_from(&m.get_item(AXES[0])?)?,
                axis_metrics_from(&m.get_item(AXES[1])?)?,
            ])
        })
        .collect::<PyResult<_>>()?;
    Ok(ce150_sim::sweep::worst_index(&all))
}
