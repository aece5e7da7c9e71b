//! System identification: the plant's physical parameters fitted to logs of a rig (or of the
//! simulator) by nonlinear least squares on the output error, by multiple shooting. See
//! `docs/identification.md`.
//!
//! - [`input`]: the logs (CSV, MCAP), read bounded and checked.
//! - [`segments`]: the logs cut into segments, each simulated from its own initial state.
//! - [`solver`]: Levenberg–Marquardt with the segments' block structure, on every core.
//! - [`stats`]: standard errors, intervals, correlations, fit per channel.
//! - [`report`]: the printed report and the parameter file.

pub mod input;
pub mod report;
pub mod segments;
pub mod solver;
pub mod stats;

use ce150_core::Params;
use nalgebra::DMatrix;

pub use input::{IdLog, LogInputError};
pub use stats::Estimate;

/// The parameters fitted unless told otherwise: every dynamic coefficient but the inertia a_ψ
/// (which fixes the scale: angle logs determine torques only relative to it), the centrifugal
/// coefficient c_cf (tied to a_ψ by default, and seen only in fast azimuth rotation) and the
/// Coulomb frictions (0 in the published model).
pub const DEFAULT_FREE: [&str; 13] = [
    "mgl", "b_psi", "k_g", "b_phi", "a1", "b1", "a2", "b2", "t1", "t2", "k_r", "t_z", "t_p",
];

/// The coefficients that are torques or inertias: scaling all of them together leaves every
/// angle unchanged, so at least one of them (with a non-zero value) must be fixed.
pub const SCALE_GROUP: [&str; 13] = [
    "a_psi", "mgl", "b_psi", "c_psi", "k_g", "c_cf", "b_phi", "c_phi", "a1", "b1", "a2", "b2",
    "k_r",
];

/// Default segment length, s.
pub const DEFAULT_SEGMENT: f64 = 1.0;

/// Default warm-up at the start of each log, s: long enough for the motor lags and the
/// reaction torque's lag (time constants up to about 1 s) to forget the state they started in,
/// which the log does not record.
pub const DEFAULT_WARMUP: f64 = 5.0;

/// The first fit's segments are this many times shorter than the final ones.
pub const CONTINUATION: usize = 5;

/// A channel whose measured standard deviation is below this (rad, 0.57°) is not judged by its
/// fit %.
pub const MIN_SPREAD: f64 = 0.01;

/// A fit below this NRMSE fit (%) on any channel of a fitting log is refused.
pub const MIN_FIT: f64 = 50.0;

/// How to identify.
#[derive(Clone, Debug, PartialEq)]
pub struct IdentifyConfig {
    /// Parameters fixed at a value (overriding the starting point's), by field name.
    pub fix: Vec<(String, Option<f64>)>,
    /// Parameters freed beyond [`DEFAULT_FREE`], by field name.
    pub free: Vec<String>,
    /// Starting point and fixed values (default: the published parameters).
    pub start: Params,
    /// Segment length, s.
    pub segment: f64,
    /// Warm-up at the start of each log, s (not fitted: see [`DEFAULT_WARMUP`]).
    pub warmup: f64,
    /// Worker threads (0: every core).
    pub threads: usize,
}

impl Default for IdentifyConfig {
    fn default() -> Self {
        Self {
            fix: Vec::new(),
            free: Vec::new(),
            start: Params::default(),
            segment: DEFAULT_SEGMENT,
            warmup: DEFAULT_WARMUP,
            threads: 0,
        }
    }
}

/// Why identification failed: one line naming the log, row or parameter.
#[derive(Clone, Debug, PartialEq)]
pub enum IdentifyError {
    /// A log cannot be used.
    Log(LogInputError),
    /// A name in `fix` or `free` is not a parameter (or not one that can be fitted).
    UnknownParameter(String),
    /// A parameter is both fixed and freed.
    Conflict(String),
    /// Every torque coefficient is free: the scale is not determined.
    NoScale,
    /// The parameters (start or fixed values) are invalid: the field named.
    Invalid(&'static str),
    /// No log given.
    NoLogs,
    /// The segment length does not fit the logs.
    Segment(String),
    /// The simulation diverged or the fit is poor (log, channel, fit %).
    Diverged,
    /// The fit ends below [`MIN_FIT`] on a channel.
    PoorFit {
        /// The log.
        log: String,
        /// The channel.
        channel: &'static str,
        /// Its fit, %.
        fit: f64,
    },
}

impl std::fmt::Display for IdentifyError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let names = || Params::PHYSICAL_NAMES.join(", ");
        match self {
            Self::Log(e) => write!(f, "{e}"),
            Self::UnknownParameter(n) => write!(
                f,
                "unknown parameter {:?} (parameters: {})",
                crate::file::one_line(n),
                names()
            ),
            Self::Conflict(n) => write!(f, "parameter {n:?} is both fixed and free"),
            Self::NoScale => write!(
                f,
                "every torque coefficient is free: angle logs determine torques only relative to the inertia, so fix one of {} (a_psi by default)",
                SCALE_GROUP.join(", ")
            ),
            Self::Invalid(field) => {
                write!(f, "parameter `{field}` is invalid at the start or as fixed")
            }
            Self::NoLogs => write!(f, "no log to identify from"),
            Self::Segment(m) => write!(f, "{m}"),
            Self::Diverged => write!(
                f,
                "the fit diverged (the simulation of a segment is not finite); check the logs' units (rad, MU) and the starting parameters"
            ),
            Self::PoorFit { log, channel, fit } => write!(
                f,
                "{}: the {channel} fit ends at {fit:.1} % (below {MIN_FIT} %): the model does not explain this log (units? commands logged as applied? excitation?)",
                crate::file::one_line(log)
            ),
        }
    }
}

impl std::error::Error for IdentifyError {}

impl From<LogInputError> for IdentifyError {
    fn from(e: LogInputError) -> Self {
        Self::Log(e)
    }
}

/// The result of an identification.
#[derive(Clone, Debug)]
pub struct Identification {
    /// The fitted parameters (fixed ones at their values).
    pub params: Params,
    /// The free parameters' estimates, in [`Params::FIELDS`] order.
    pub estimates: Vec<Estimate>,
    /// Their correlation matrix, in the same order.
    pub correlation: DMatrix<f64>,
    /// The fixed physical parameters and their values.
    pub fixed: Vec<(&'static str, f64)>,
    /// Fit (elevation, azimuth) %, per fitting log: (name, fit).
    pub fit: Vec<(String, [f64; 2])>,
    /// Warnings: undetermined parameters (with the excitation they need), strong correlations.
    pub warnings: Vec<String>,
    /// Residual standard deviation, rad.
    pub sigma: f64,
    /// Levenberg–Marquardt iterations.
    pub iterations: usize,
    /// Segments fitted.
    pub segments: usize,
    /// Segment length, s.
    pub segment: f64,
}

fn physical_index(name: &str) -> Result<usize, IdentifyError> {
    Params::PHYSICAL_NAMES
        .iter()
        .position(|n| *n == name)
        .ok_or_else(|| IdentifyError::UnknownParameter(name.to_string()))
}

/// The starting parameters (fixed values applied) and the free fields (indices into
/// [`Params::FIELDS`], in its order).
pub fn selection(cfg: &IdentifyConfig) -> Result<(Params, Vec<usize>), IdentifyError> {
    let mut start = cfg.start;
    let mut free: Vec<usize> = DEFAULT_FREE
        .iter()
        .map(|n| physical_index(n))
        .collect::<Result<_, _>>()?;
    for n in &cfg.free {
        let i = physical_index(n)?;
        if cfg.fix.iter().any(|(f, _)| f == n) {
            return Err(IdentifyError::Conflict(n.clone()));
        }
        if !free.contains(&i) {
            free.push(i);
        }
    }
    for (n, v) in &cfg.fix {
        // Limits (u_max, stops, band) may be fixed at a value too; they are never free.
        let Some(i) = Params::FIELDS.iter().position(|f| f.name == n) else {
            return Err(IdentifyError::UnknownParameter(n.clone()));
        };
        free.retain(|&j| j != i);
        if let Some(v) = v {
            (Params::FIELDS[i].set)(&mut start, *v);
        }
    }
    free.sort_unstable();
    start
        .validate()
        .map_err(|e| IdentifyError::Invalid(e.field()))?;
    let scale_fixed = SCALE_GROUP.iter().any(|n| {
        let i = physical_index(n).unwrap_or(0);
        !free.contains(&i) && (Params::FIELDS[i].get)(&start) != 0.0
    });
    if !scale_fixed {
        return Err(IdentifyError::NoScale);
    }
    Ok((start, free))
}

fn threads(cfg: &IdentifyConfig) -> usize {
    if cfg.threads > 0 {
        cfg.threads
    } else {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    }
}

/// (warm-up, segment) in samples, checked against the logs.
fn segment_samples(
    logs: &[IdLog],
    segment: f64,
    warmup: f64,
) -> Result<(usize, usize), IdentifyError> {
    let dt = logs[0].dt;
    if let Some(l) = logs
        .iter()
        .find(|l| (l.dt - dt).abs() > input::TIME_TOLERANCE * dt)
    {
        return Err(IdentifyError::Segment(format!(
            "{}: sample time {} s differs from the first log's {dt} s; resample the logs to one rate",
            crate::file::one_line(&l.name),
            l.dt
        )));
    }
    if !(segment.is_finite() && segment > 0.0) {
        return Err(IdentifyError::Segment(format!(
            "segment length {segment} s must be positive"
        )));
    }
    if !(warmup.is_finite() && warmup >= 0.0) {
        return Err(IdentifyError::Segment(format!(
            "warm-up {warmup} s must not be negative"
        )));
    }
    // `as` saturates; the sum below must too (a huge `--segment` is a short log, not a panic).
    let n = (segment / dt).round() as usize;
    let w = (warmup / dt).round() as usize;
    if n < 10 {
        return Err(IdentifyError::Segment(format!(
            "segment length {segment} s is under ten samples"
        )));
    }
    if let Some(l) = logs.iter().find(|l| l.len() < n.saturating_add(w)) {
        return Err(IdentifyError::Log(LogInputError {
            file: l.name.clone(),
            row: None,
            message: format!(
                "{} samples, shorter than the {warmup} s warm-up and one {segment} s segment; too short to identify",
                l.len()
            ),
        }));
    }
    Ok((w, n))
}

/// Fits the plant to `logs` (see the module docs and `docs/identification.md`).
pub fn identify(logs: &[IdLog], cfg: &IdentifyConfig) -> Result<Identification, IdentifyError> {
    if logs.is_empty() {
        return Err(IdentifyError::NoLogs);
    }
    let (start, free) = selection(cfg)?;
    let (warmup, samples) = segment_samples(logs, cfg.segment, cfg.warmup)?;
    let scale: Vec<f64> = free
        .iter()
        .map(|&i| {
            let v = (Params::FIELDS[i].get)(&start).abs();
            if v > 0.0 { v } else { 1e-3 }
        })
        .collect();
    // Continuation in the segment length: from a poor start (a thrust 30 % off the gravity
    // torque accelerates the body by 2.6 rad/s² at hover) a 1 s segment simulates into a stop
    // and the fit into a far basin; over 0.2 s segments the same error moves the body by
    // 0.05 rad, so a first fit on those brings the parameters close enough for the long ones.
    let short = samples / CONTINUATION;
    let mut base = start;
    if short >= 20 {
        let first = solver::Problem {
            logs,
            segments: segments::cut(logs, warmup, short),
            base,
            free: free.clone(),
            scale: scale.clone(),
            threads: threads(cfg),
            tolerance: 1e-5,
        };
        if let Ok(sol) = first.solve() {
            base = sol.params;
        }
    }
    let problem = solver::Problem {
        logs,
        segments: segments::cut(logs, warmup, samples),
        base,
        free: free.clone(),
        scale: scale.clone(),
        threads: threads(cfg),
        tolerance: solver::TOLERANCE,
    };
    let sol = problem.solve().map_err(|e| match e {
        solver::SolveError::Start(f) => IdentifyError::Invalid(f),
        solver::SolveError::Diverged => IdentifyError::Diverged,
    })?;
    let unknowns = free.len() + segments::SEGMENT_STATES * problem.segments.len();
    let dof = sol.residuals.saturating_sub(unknowns).max(1);
    let sigma2 = sol.ssr / dof as f64;
    let (estimates, correlation) = stats::estimates(&sol.params, &free, &scale, &sol.schur, sigma2);
    let fits = stats::fit_percent(logs, &problem.segments, &sol.predicted);
    let mut warnings = Vec::new();
    for (l, f) in logs.iter().zip(&fits) {
        for (c, &v) in f.iter().enumerate() {
            // A channel held still (the azimuth of static holds) has a spread at the noise's
            // level, against which the NRMSE fit means nothing: reported, not judged.
            let spread = stats::spread(&l.y[c]);
            if spread < MIN_SPREAD {
                warnings.push(format!(
                    "{}: the {} hardly moves (spread {:.3}°), so its fit % is not meaningful",
                    crate::file::one_line(&l.name),
                    stats::FIT_CHANNELS[c],
                    spread.to_degrees()
                ));
                continue;
            }
            if v.is_nan() || v < MIN_FIT {
                return Err(IdentifyError::PoorFit {
                    log: l.name.clone(),
                    channel: stats::FIT_CHANNELS[c],
                    fit: v,
                });
            }
        }
    }
    for e in estimates.iter().filter(|e| !e.determined) {
        warnings.push(format!(
            "{} is not determined by the data (standard error {:.2} % of it); it needs {}",
            e.name,
            100.0 * e.stderr / e.value.abs(),
            stats::excitation_hint(e.name)
        ));
    }
    for i in 0..estimates.len() {
        for j in i + 1..estimates.len() {
            let r = correlation[(i, j)];
            if r.abs() > stats::CORRELATION_WARNING {
                warnings.push(format!(
                    "{} and {} are correlated ({r:+.3}): the data tell mainly a combination of them",
                    estimates[i].name, estimates[j].name
                ));
            }
        }
    }
    let fixed = (0..Params::PHYSICAL)
        .filter(|i| !free.contains(i))
        .map(|i| (Params::FIELDS[i].name, (Params::FIELDS[i].get)(&sol.params)))
        .collect();
    Ok(Identification {
        params: sol.params,
        estimates,
        correlation,
        fixed,
        fit: logs.iter().map(|l| l.name.clone()).zip(fits).collect(),
        warnings,
        sigma: sigma2.sqrt(),
        iterations: sol.iterations,
        segments: problem.segments.len(),
        segment: samples as f64 * logs[0].dt,
    })
}

/// The fit (elevation, azimuth) % of `params` on `log`, and the simulated angles at every
/// sample (elevation, azimuth; NaN in the warm-up): the log cut into segments as `cfg` says,
/// whose initial states alone are fitted, the parameters held.
pub fn simulate_log(
    params: &Params,
    log: &IdLog,
    cfg: &IdentifyConfig,
) -> Result<([f64; 2], [Vec<f64>; 2]), IdentifyError> {
    let logs = std::slice::from_ref(log);
    let (warmup, samples) = segment_samples(logs, cfg.segment, cfg.warmup)?;
    params
        .validate()
        .map_err(|e| IdentifyError::Invalid(e.field()))?;
    let problem = solver::Problem {
        logs,
        segments: segments::cut(logs, warmup, samples),
        base: *params,
        free: Vec::new(),
        scale: Vec::new(),
        threads: threads(cfg),
        tolerance: solver::TOLERANCE,
    };
    let sol = problem.solve().map_err(|_| IdentifyError::Diverged)?;
    let fit = stats::fit_percent(logs, &problem.segments, &sol.predicted)[0];
    let mut sim = [vec![f64::NAN; log.len()], vec![f64::NAN; log.len()]];
    for (seg, p) in problem.segments.iter().zip(&sol.predicted) {
        for k in 0..seg.len {
            sim[0][seg.start + k] = p[2 * k];
            sim[1][seg.start + k] = p[2 * k + 1];
        }
    }
    Ok((fit, sim))
}
