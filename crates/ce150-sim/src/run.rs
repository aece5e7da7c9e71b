//! Runs as the CLI and the Python bindings both see them: a scenario found by name or path, run
//! with a preset, its metrics and table, every preset compared, the log written. Nothing above
//! this module runs a simulation or computes a metric itself.
//!
//! Gain overrides belong to the scenario's own preset: a run with another preset (`--preset`,
//! `preset=`) runs that preset's published gains.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use ce150_core::{Params, Preset};

use crate::file::FileError;
use crate::metrics::{self, AxisMetrics};
use crate::report::{self, Row};
use crate::scenario::Scenario;
use crate::simulate::{SimError, controller_config, simulate_in};
use crate::trace::Trace;

/// A finished run: the preset it ran, every recorded signal and the metrics of both axes.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    /// The preset run.
    pub preset: Preset,
    /// Every signal, one entry per controller sample.
    pub trace: Trace,
    /// Metrics (elevation, azimuth).
    pub metrics: [AxisMetrics; 2],
}

impl Run {
    /// A run from a trace recorded elsewhere (Python arrays), with its metrics computed here.
    pub fn from_trace(sc: &Scenario, preset: Preset, trace: Trace) -> Self {
        let metrics = metrics::of_run(&trace, sc);
        Self {
            preset,
            trace,
            metrics,
        }
    }

    /// The run's table rows (one per axis).
    pub fn rows(&self) -> Vec<Row> {
        report::rows(self.preset.name(), &self.metrics)
    }

    /// The Markdown table `ce150-sim run` prints.
    pub fn table(&self) -> String {
        report::markdown(&self.rows())
    }
}

/// Runs `sc` with `preset` (its own if `None`), f64 throughout, checking `cancel` every 1000
/// samples.
///
/// ```
/// use ce150_sim::Scenario;
/// let sc = Scenario { duration: 1.0, ..ce150_sim::resolve("nominal").unwrap() };
/// let run = ce150_sim::run(&sc, None, None).unwrap();
/// assert_eq!(run.trace.len(), 1000);
/// assert!(run.table().contains("elevation"));
/// ```
pub fn run(
    sc: &Scenario,
    preset: Option<Preset>,
    cancel: Option<&AtomicBool>,
) -> Result<Run, SimError> {
    let p = preset.unwrap_or(sc.preset);
    let cfg = controller_config(sc, Some(p))?;
    let trace = simulate_in::<f64>(sc, &Params::default(), &cfg, cancel)?;
    Ok(Run::from_trace(sc, p, trace))
}

/// A run of every preset on `sc`, in the order of [`Preset::ALL`]; an error names the preset.
pub fn compare(sc: &Scenario, cancel: Option<&AtomicBool>) -> Result<Vec<Run>, (Preset, SimError)> {
    Preset::ALL
        .iter()
        .map(|&p| run(sc, Some(p), cancel).map_err(|e| (p, e)))
        .collect()
}

/// Why a scenario argument named no scenario.
#[derive(Clone, Debug, PartialEq)]
pub enum ResolveError {
    /// Neither a built-in name nor a file path.
    Unknown(String),
    /// The file was found and rejected.
    File(FileError),
}

impl std::fmt::Display for ResolveError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Unknown(s) => write!(
                f,
                "unknown scenario {s:?} (built-in: {}; or a path to a .toml file)",
                crate::builtin::NAMES.join(", ")
            ),
            Self::File(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for ResolveError {}

/// The scenario a name stands for: a built-in (see [`crate::builtin::NAMES`]), else a TOML file
/// if the name ends in `.toml`, exists, or contains a path separator.
pub fn resolve(name: &str) -> Result<Scenario, ResolveError> {
    if let Some(sc) = crate::builtin(name) {
        return Ok(sc);
    }
    let p = Path::new(name);
    if name.ends_with(".toml") || p.exists() || name.contains(std::path::MAIN_SEPARATOR) {
        return crate::file::load(p).map_err(ResolveError::File);
    }
    Err(ResolveError::Unknown(name.to_string()))
}
