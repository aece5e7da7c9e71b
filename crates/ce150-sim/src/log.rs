//! MCAP logs that Foxglove plots without a plugin: JSON messages described by `jsonschema`
//! schemas, log time = simulated time in ns, zstd-compressed chunks, the scenario and parameters
//! as metadata, and the metrics at the end (a `/metrics` message and a `metrics` metadata record).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::{Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use ce150_core::Params;

use crate::metrics::AxisMetrics;
use crate::metrics::{METRICS, Metric};
use crate::output::{AtomicFile, OutputError};
use crate::run::Run;
use crate::scenario::Scenario;
use crate::trace::{AXES, CHANNELS, Channel, Kind, Sample};

/// The topic written once, after the last sample.
pub const METRICS_TOPIC: &str = "/metrics";

/// The key of metric `m` of axis `axis` in the `/metrics` message, the `metrics` metadata record
/// and sweep CSV files: `elevation_iae`, ...
pub fn metric_key(axis: &str, m: &Metric) -> String {
    format!("{axis}_{}", m.name)
}

/// The jsonschema of a topic's channels.
pub fn schema(topic: &str, channels: &[&Channel]) -> String {
    let props: serde_json::Map<String, serde_json::Value> = channels
        .iter()
        .map(|c| {
            let ty = match c.kind {
                Kind::Number => "number",
                Kind::Boolean => "boolean",
            };
            let description = if c.unit.is_empty() {
                c.description.to_string()
            } else {
                format!("{}, {}", c.description, c.unit)
            };
            (
                c.name.to_string(),
                serde_json::json!({ "type": ty, "description": description }),
            )
        })
        .collect();
    let required: Vec<&str> = channels.iter().map(|c| c.name).collect();
    serde_json::json!({
        "type": "object",
        "title": topic.trim_start_matches('/'),
        "properties": props,
        "required": required,
    })
    .to_string()
}

fn metrics_schema() -> String {
    let mut props = serde_json::Map::new();
    for axis in AXES {
        for m in &METRICS {
            props.insert(
                metric_key(axis, m),
                serde_json::json!({ "type": "number", "description": format!("{}, {}", m.description, m.unit) }),
            );
        }
    }
    serde_json::json!({ "type": "object", "title": "metrics", "properties": props }).to_string()
}

/// Everything a log records besides the trace.
#[derive(Clone, Copy, Debug)]
pub struct LogContext<'a> {
    /// The scenario run.
    pub scenario: &'a Scenario,
    /// The run: preset, trace, metrics.
    pub run: &'a Run,
    /// The controller's nominal parameters.
    pub nominal: &'a Params,
    /// The plant's parameters.
    pub plant: &'a Params,
}

/// Why a log was not written.
#[derive(Debug)]
pub enum LogError {
    /// The file system refused.
    Output(OutputError),
    /// The MCAP writer failed (it wraps I/O errors such as a full disk).
    Mcap(PathBuf, mcap::McapError),
    /// Cancelled; nothing was left at the target.
    Cancelled,
}

impl std::fmt::Display for LogError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Output(e) => write!(f, "{e}"),
            Self::Mcap(p, e) => {
                // The mcap error says what failed; its sources say why (disk full, ...).
                let path = p.display().to_string();
                write!(f, "cannot write {}: {e}", crate::file::one_line(&path))?;
                let mut cause = std::error::Error::source(e);
                while let Some(c) = cause {
                    write!(f, ": {c}")?;
                    cause = c.source();
                }
                Ok(())
            }
            Self::Cancelled => write!(f, "cancelled; no log written"),
        }
    }
}

impl std::error::Error for LogError {}

fn fmt_num(s: &mut String, v: f64) {
    if v.is_finite() {
        // Shortest representation that reads back to the same f64.
        let _ = write!(s, "{v:?}");
    } else {
        s.push_str("null");
    }
}

fn message(buf: &mut String, s: &Sample, channels: &[&Channel]) {
    buf.clear();
    buf.push('{');
    for (i, c) in channels.iter().enumerate() {
        if i > 0 {
            buf.push(',');
        }
        let _ = write!(buf, "\"{}\":", c.name);
        let v = c.of(s);
        match c.kind {
            Kind::Number => fmt_num(buf, v),
            Kind::Boolean => buf.push_str(if v != 0.0 { "true" } else { "false" }),
        }
    }
    buf.push('}');
}

fn params_map(p: &Params) -> BTreeMap<String, String> {
    Params::FIELDS
        .iter()
        .map(|f| (f.name.to_string(), format!("{:?}", (f.get)(p))))
        .collect()
}

/// Why [`write_mcap`] stopped.
#[derive(Debug)]
pub enum Interrupted {
    /// The MCAP writer failed.
    Mcap(mcap::McapError),
    /// `cancel` was set.
    Cancelled,
}

/// What a log records of a run: every `every`-th sample (1: all), of the chosen channels.
#[derive(Clone, Debug)]
pub struct LogOptions {
    /// Record one sample in this many (1 = every controller sample). The metrics are always
    /// computed at the full rate.
    pub every: usize,
    /// The channels recorded (`None`: all); the time is always recorded.
    pub channels: Option<Vec<&'static Channel>>,
}

impl Default for LogOptions {
    fn default() -> Self {
        Self {
            every: 1,
            channels: None,
        }
    }
}

/// Why log options were refused.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum OptionsError {
    /// A name that is neither a channel nor a topic.
    UnknownChannel(String),
    /// Zero samples apart.
    Every,
    /// Only the time, which every log records anyway.
    OnlyTime,
    /// A log rate that is not the sample rate divided by a whole number (rate, sample rate).
    Rate(String, String),
}

impl std::fmt::Display for OptionsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::UnknownChannel(n) => {
                let names: Vec<&str> = CHANNELS.iter().map(|c| c.name).collect();
                let topics: Vec<&str> = crate::trace::topics().iter().map(|t| t.0).collect();
                write!(
                    f,
                    "unknown channel {n:?} (channels: {}; or a topic: {})",
                    names.join(", "),
                    topics.join(", ")
                )
            }
            Self::Every => write!(f, "a log records at least every sample it is given (got 0)"),
            Self::OnlyTime => write!(f, "name at least one channel besides `t` (always recorded)"),
            Self::Rate(r, fs) => write!(
                f,
                "the log rate must be the sample rate {fs} Hz divided by a whole number (got {r} Hz)"
            ),
        }
    }
}

impl std::error::Error for OptionsError {}

impl LogOptions {
    /// Channels by name: a channel (`elevation`) or a whole topic (`/state`).
    pub fn select(names: &[&str]) -> Result<Vec<&'static Channel>, OptionsError> {
        let mut out: Vec<&'static Channel> = Vec::new();
        for n in names {
            let found: Vec<&'static Channel> = CHANNELS
                .iter()
                .filter(|c| c.name == *n || c.topic == Some(n))
                .collect();
            if found.is_empty() {
                return Err(OptionsError::UnknownChannel((*n).to_string()));
            }
            for c in found {
                if !out.iter().any(|o| o.name == c.name) {
                    out.push(c);
                }
            }
        }
        // The time is always recorded; a selection of it alone would record nothing.
        if out.iter().all(|c| c.topic.is_none()) {
            return Err(OptionsError::OnlyTime);
        }
        Ok(out)
    }

    /// The decimation that logs at `rate` Hz a loop sampled every `dt` s.
    pub fn every_for_rate(rate: f64, dt: f64) -> Result<usize, OptionsError> {
        let fs = 1.0 / dt;
        let n = fs / rate;
        let err = || OptionsError::Rate(format!("{rate}"), format!("{fs}"));
        if !(rate.is_finite() && rate > 0.0 && n >= 1.0 - 1e-9) {
            return Err(err());
        }
        let whole = n.round();
        if (n - whole).abs() > 1e-9 * n {
            return Err(err());
        }
        Ok(whole as usize)
    }

    fn wants(&self, c: &Channel) -> bool {
        self.channels
            .as_ref()
            .is_none_or(|v| v.iter().any(|o| o.name == c.name))
    }
}

/// Bytes a full-rate log takes per controller sample and channel, upper estimate: measured
/// 332 B a sample over 27 channels (`nominal`, zstd-compressed JSON), rounded up.
pub const BYTES_PER_SAMPLE_CHANNEL: f64 = 14.0;

/// The log size of `samples` samples with `options`, bytes (an upper estimate).
pub fn estimated_size(samples: usize, options: &LogOptions) -> f64 {
    let channels = options
        .channels
        .as_ref()
        .map_or(CHANNELS.len() - 1, |v| v.len());
    samples.div_ceil(options.every.max(1)) as f64 * (channels + 1) as f64 * BYTES_PER_SAMPLE_CHANNEL
}

/// Free bytes for an unprivileged writer in the file system holding `dir`, if known.
pub fn free_space(dir: &Path) -> Option<f64> {
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    let s = nix::sys::statvfs::statvfs(dir).ok()?;
    Some(s.blocks_available() as f64 * s.fragment_size() as f64)
}

/// A log being written as the run goes: the metadata and schemas first, one message per topic
/// per recorded sample, the metrics at the end. The MCAP writer keeps only the open chunk in
/// memory, so memory does not grow with the duration.
pub struct LogWriter<W: Write + Seek> {
    out: mcap::Writer<W>,
    topics: Vec<(&'static str, Vec<&'static Channel>, u16)>,
    metrics_channel: u16,
    every: usize,
    k: usize,
    recorded: usize,
    last_ns: u64,
    buf: String,
}

impl<W: Write + Seek> LogWriter<W> {
    /// Starts the log of `sc` run with `preset` into `w` (a stream that cannot seek, such as a
    /// FIFO, if `seekable` is false: then only the open chunk is buffered).
    pub fn new(
        w: W,
        seekable: bool,
        sc: &Scenario,
        preset: ce150_core::Preset,
        nominal: &Params,
        plant: &Params,
        options: &LogOptions,
    ) -> Result<Self, mcap::McapError> {
        let mut out = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .profile("")
            .library(concat!("ce150-sim ", env!("CARGO_PKG_VERSION")))
            .disable_seeking(!seekable)
            .create(w)?;
        let every = options.every.max(1);
        let scenario_meta: BTreeMap<String, String> = [
            ("name", sc.name.clone()),
            ("description", sc.description.clone()),
            ("preset", preset.name().to_string()),
            ("duration_s", format!("{:?}", sc.duration)),
            ("dt_s", format!("{:?}", sc.dt)),
            ("substeps", sc.substeps.to_string()),
            ("delay", sc.delay.to_string()),
            ("log_every", every.to_string()),
            ("definition", format!("{sc:?}")),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        out.write_metadata(&mcap::records::Metadata {
            name: "scenario".into(),
            metadata: scenario_meta,
        })?;
        for (name, p) in [("nominal_parameters", nominal), ("plant_parameters", plant)] {
            out.write_metadata(&mcap::records::Metadata {
                name: name.into(),
                metadata: params_map(p),
            })?;
        }
        let none = BTreeMap::new();
        let mut topics = Vec::new();
        for (name, channels) in crate::trace::topics() {
            let channels: Vec<&'static Channel> =
                channels.into_iter().filter(|c| options.wants(c)).collect();
            if channels.is_empty() {
                continue;
            }
            let sid = out.add_schema(
                name.trim_start_matches('/'),
                "jsonschema",
                schema(name, &channels).as_bytes(),
            )?;
            let id = out.add_channel(sid, name, "json", &none)?;
            topics.push((name, channels, id));
        }
        let msid = out.add_schema("metrics", "jsonschema", metrics_schema().as_bytes())?;
        let metrics_channel = out.add_channel(msid, METRICS_TOPIC, "json", &none)?;
        Ok(Self {
            out,
            topics,
            metrics_channel,
            every,
            k: 0,
            recorded: 0,
            last_ns: 0,
            buf: String::with_capacity(512),
        })
    }

    /// The next controller sample (recorded if it is one of every `every`).
    pub fn record(&mut self, s: &Sample) -> Result<(), mcap::McapError> {
        let k = self.k;
        self.k += 1;
        let ns = (s.t * 1e9).round() as u64;
        // The metrics message is stamped at the run's last sample, recorded or not.
        self.last_ns = ns;
        if !k.is_multiple_of(self.every) {
            return Ok(());
        }
        for (_, channels, id) in &self.topics {
            message(&mut self.buf, s, channels);
            self.out.write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: *id,
                    sequence: self.recorded as u32,
                    log_time: ns,
                    publish_time: ns,
                },
                self.buf.as_bytes(),
            )?;
        }
        self.recorded += 1;
        Ok(())
    }

    /// Adds a topic of JSON messages described by `schema` (a jsonschema), such as a PIL run's
    /// `/link` statistics; returns its channel for [`LogWriter::write_json`].
    pub fn add_topic(&mut self, topic: &str, schema: &str) -> Result<u16, mcap::McapError> {
        let sid = self.out.add_schema(
            topic.trim_start_matches('/'),
            "jsonschema",
            schema.as_bytes(),
        )?;
        self.out.add_channel(sid, topic, "json", &BTreeMap::new())
    }

    /// One message on a topic of [`LogWriter::add_topic`] at time `t` (s).
    pub fn write_json(
        &mut self,
        channel: u16,
        sequence: u32,
        t: f64,
        json: &str,
    ) -> Result<(), mcap::McapError> {
        let ns = (t * 1e9).round() as u64;
        self.out.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: channel,
                sequence,
                log_time: ns,
                publish_time: ns,
            },
            json.as_bytes(),
        )
    }

    /// Samples recorded so far.
    pub fn recorded(&self) -> usize {
        self.recorded
    }

    /// Ends the log with the run's metrics (at the full rate, whatever was recorded).
    pub fn finish(mut self, metrics: &[AxisMetrics; 2]) -> Result<(), mcap::McapError> {
        let mut flat = BTreeMap::new();
        let mut json = serde_json::Map::new();
        for (axis, am) in AXES.iter().zip(metrics) {
            for (m, v) in METRICS.iter().zip(am.values()) {
                flat.insert(metric_key(axis, m), format!("{v:?}"));
                json.insert(metric_key(axis, m), serde_json::json!(v));
            }
        }
        self.out.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: self.metrics_channel,
                sequence: 0,
                log_time: self.last_ns,
                publish_time: self.last_ns,
            },
            serde_json::Value::Object(json).to_string().as_bytes(),
        )?;
        self.out.write_metadata(&mcap::records::Metadata {
            name: "metrics".into(),
            metadata: flat,
        })?;
        self.out.finish()?;
        Ok(())
    }
}

/// Writes the run of `ctx` as MCAP into `w`; `cancel` is checked every 1000 samples.
pub fn write_mcap<W: Write + Seek>(
    w: W,
    seekable: bool,
    ctx: &LogContext<'_>,
    cancel: Option<&AtomicBool>,
) -> Result<(), Interrupted> {
    let run = ctx.run;
    let mut log = LogWriter::new(
        w,
        seekable,
        ctx.scenario,
        run.preset,
        ctx.nominal,
        ctx.plant,
        &LogOptions::default(),
    )
    .map_err(Interrupted::Mcap)?;
    for k in 0..run.trace.len() {
        if k % 1000 == 0 && cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            return Err(Interrupted::Cancelled);
        }
        log.record(&run.trace.sample(k))
            .map_err(Interrupted::Mcap)?;
    }
    log.finish(&run.metrics).map_err(Interrupted::Mcap)
}

/// Writes the log of a run to `path` atomically (see [`crate::output`]).
pub fn write_log(
    path: &Path,
    force: bool,
    sc: &Scenario,
    run: &Run,
    cancel: Option<&AtomicBool>,
) -> Result<PathBuf, LogError> {
    let f = AtomicFile::create(path, force).map_err(LogError::Output)?;
    write_log_to(f, sc, run, cancel)
}

/// Writes the log of a run of `sc` into `f`, opened beforehand (so an unwritable target fails
/// before the run), and moves it into place. The controller's nominal parameters are the
/// published ones; the plant's are the scenario's.
pub fn write_log_to(
    mut f: AtomicFile,
    sc: &Scenario,
    run: &Run,
    cancel: Option<&AtomicBool>,
) -> Result<PathBuf, LogError> {
    let path = f.target().to_path_buf();
    let plant = sc.plant_params(&Params::default());
    let nominal = sc.model_params(&Params::default());
    let ctx = LogContext {
        scenario: sc,
        run,
        nominal: &nominal,
        plant: &plant,
    };
    let seekable = f.writer().seekable();
    match write_mcap(f.writer(), seekable, &ctx, cancel) {
        Ok(()) => f.commit().map_err(LogError::Output),
        Err(Interrupted::Mcap(e)) => Err(LogError::Mcap(path, e)),
        Err(Interrupted::Cancelled) => Err(LogError::Cancelled),
    }
}
