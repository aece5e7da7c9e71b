//! Runs as the CLI and the Python bindings both see them: a scenario found by name or path, run
//! with a preset, its metrics and table, every preset compared, the log written. Nothing above
//! this module runs a simulation or computes a metric itself.
//!
//! Gain overrides belong to the scenario's own preset: a run with another preset (`--preset`,
//! `preset=`) runs that preset's published gains.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use ce150_core::{Params, Preset};

use crate::file::FileError;
use crate::log::{LogError, LogOptions, LogWriter};
use crate::metrics::{self, AxisMetrics};
use crate::output::AtomicFile;
use crate::report::{self, Row};
use crate::scenario::{FaultKind, Scenario};
use crate::simulate::{SimError, Stopped, controller_config, simulate_each, simulate_in};
use crate::trace::{Sample, Trace};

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

/// What a run gives without its trace: the preset, the metrics and the sample count.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// The preset run.
    pub preset: Preset,
    /// Metrics (elevation, azimuth).
    pub metrics: [AxisMetrics; 2],
    /// Controller samples simulated.
    pub samples: usize,
    /// Samples the controller's fault policy rejected.
    pub rejected: usize,
    /// Samples with an injected sensor fault (the scenario's `faults`, the command link's
    /// aside) on either axis.
    pub injected: usize,
}

impl Summary {
    /// The run's table rows (one per axis).
    pub fn rows(&self) -> Vec<Row> {
        report::rows(self.preset.name(), &self.metrics)
    }

    /// The Markdown table `ce150-sim run` prints.
    pub fn table(&self) -> String {
        report::markdown(&self.rows())
    }
}

/// Runs `sc` with `preset` (its own if `None`) keeping no trace: each sample goes to the
/// metrics, computed online, and to `record` (a streamed log, say). Memory does not grow with
/// the duration.
pub fn run_streamed<E>(
    sc: &Scenario,
    preset: Option<Preset>,
    cancel: Option<&AtomicBool>,
    mut record: impl FnMut(&Sample) -> Result<(), E>,
) -> Result<Summary, Stopped<E>> {
    let p = preset.unwrap_or(sc.preset);
    let cfg = controller_config(sc, Some(p)).map_err(Stopped::Sim)?;
    let mut acc = metrics::accumulators(sc);
    let (mut samples, mut rejected, mut injected) = (0, 0, 0);
    simulate_each::<f64, E>(sc, &Params::default(), &cfg, cancel, |s| {
        metrics::push(&mut acc, s);
        samples += 1;
        rejected += usize::from(s.fault);
        injected +=
            usize::from(sc.faults.iter().any(|f| {
                f.kind != FaultKind::CommandLoss && (f.active(s.t, 0) || f.active(s.t, 1))
            }));
        record(s)
    })?;
    Ok(Summary {
        preset: p,
        metrics: acc.map(|a| a.finish()),
        samples,
        rejected,
        injected,
    })
}

/// Largest trace [`run_thinned`] keeps in memory, bytes: runs longer than that stream their log
/// (`ce150-sim run`).
pub const MAX_TRACE_BYTES: f64 = 8.0 * (1u64 << 30) as f64;

/// The bytes a trace of `sc` keeping one sample in `every`, of `channels` channels, takes.
pub fn trace_bytes(sc: &Scenario, every: usize, channels: usize) -> f64 {
    sc.samples().div_ceil(every.max(1)) as f64 * channels as f64 * 8.0
}

/// Runs `sc` as [`run_streamed`] does, keeping one sample in `every` (1: all) as a trace; the
/// metrics are computed at the full rate.
pub fn run_thinned(
    sc: &Scenario,
    preset: Option<Preset>,
    cancel: Option<&AtomicBool>,
    every: usize,
) -> Result<(Trace, Summary), SimError> {
    let every = every.max(1);
    let mut trace = Trace::with_capacity(sc.samples().div_ceil(every));
    let mut k = 0usize;
    let summary = run_streamed::<std::convert::Infallible>(sc, preset, cancel, |s| {
        if k.is_multiple_of(every) {
            trace.push(s);
        }
        k += 1;
        Ok(())
    })
    .map_err(|e| match e {
        Stopped::Sim(e) => e,
        Stopped::Recorder(never) => match never {},
    })?;
    Ok((trace, summary))
}

/// [`run_streamed`] for the metrics alone.
pub fn run_summary(
    sc: &Scenario,
    preset: Option<Preset>,
    cancel: Option<&AtomicBool>,
) -> Result<Summary, SimError> {
    run_streamed::<std::convert::Infallible>(sc, preset, cancel, |_| Ok(())).map_err(|e| match e {
        Stopped::Sim(e) => e,
        Stopped::Recorder(never) => match never {},
    })
}

/// Why a logged run did not finish.
#[derive(Debug)]
pub enum LoggedError {
    /// The run itself (scenario rejected, cancelled).
    Sim(SimError),
    /// The log could not be written (it is not left behind).
    Log(LogError),
}

impl std::fmt::Display for LoggedError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Sim(e) => write!(f, "{e}"),
            Self::Log(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for LoggedError {}

/// Runs `sc` streaming its log into `file` (opened beforehand, so an unwritable target fails
/// before the run) as it goes, then moves the log into place. Returns the summary, where the
/// log went and how many samples it recorded. An error or a cancel leaves no file and no
/// temporary.
pub fn run_logged(
    sc: &Scenario,
    preset: Option<Preset>,
    cancel: Option<&AtomicBool>,
    mut file: AtomicFile,
    options: &LogOptions,
) -> Result<(Summary, PathBuf, usize), LoggedError> {
    let p = preset.unwrap_or(sc.preset);
    let plant = sc.plant_params(&Params::default());
    let nominal = sc.model_params(&Params::default());
    let path = file.target().to_path_buf();
    let mcap = |e| LoggedError::Log(LogError::Mcap(path.clone(), e));
    sc.validate(&Params::default())
        .map_err(|e| LoggedError::Sim(e.into()))?;
    let seekable = file.writer().seekable();
    let mut log =
        LogWriter::new(file.writer(), seekable, sc, p, &nominal, &plant, options).map_err(mcap)?;
    let summary = run_streamed(sc, Some(p), cancel, |s| log.record(s)).map_err(|e| match e {
        Stopped::Sim(e) => LoggedError::Sim(e),
        Stopped::Recorder(e) => mcap(e),
    })?;
    let recorded = log.recorded();
    log.finish(&summary.metrics).map_err(mcap)?;
    let placed = file
        .commit()
        .map_err(|e| LoggedError::Log(LogError::Output(e)))?;
    Ok((summary, placed, recorded))
}

/// A run of every preset on `sc`, in the order of [`Preset::ALL`]; an error names the preset.
pub fn compare(
    sc: &Scenario,
    cancel: Option<&AtomicBool>,
) -> Result<Vec<Summary>, (Preset, SimError)> {
    Preset::ALL
        .iter()
        .map(|&p| run_summary(sc, Some(p), cancel).map_err(|e| (p, e)))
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
