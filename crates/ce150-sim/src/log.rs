//! MCAP logs that Foxglove plots without a plugin: JSON messages described by `jsonschema`
//! schemas, log time = simulated time in ns, zstd-compressed chunks, the scenario and parameters
//! as metadata, and the metrics at the end (a `/metrics` message and a `metrics` metadata record).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::{Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use ce150_core::Params;

use crate::metrics::{METRICS, Metric};
use crate::output::{AtomicFile, OutputError};
use crate::run::Run;
use crate::scenario::Scenario;
use crate::trace::{AXES, Channel, Kind, Trace};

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
                write!(f, "cannot write {}: {e}", p.display())?;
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

fn message(s: &mut String, tr: &Trace, channels: &[&Channel], k: usize) {
    s.clear();
    s.push('{');
    for (i, c) in channels.iter().enumerate() {
        if i > 0 {
            s.push(',');
        }
        let _ = write!(s, "\"{}\":", c.name);
        let v = c.value(tr, k);
        match c.kind {
            Kind::Number => fmt_num(s, v),
            Kind::Boolean => s.push_str(if v != 0.0 { "true" } else { "false" }),
        }
    }
    s.push('}');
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

/// Writes the run of `ctx` as MCAP into `w`; `cancel` is checked every 1000 samples.
pub fn write_mcap<W: Write + Seek>(
    w: W,
    ctx: &LogContext<'_>,
    cancel: Option<&AtomicBool>,
) -> Result<(), Interrupted> {
    let mut out = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .profile("")
        .library(concat!("ce150-sim ", env!("CARGO_PKG_VERSION")))
        .create(w)
        .map_err(Interrupted::Mcap)?;
    let sc = ctx.scenario;
    let tr = &ctx.run.trace;
    let scenario_meta: BTreeMap<String, String> = [
        ("name", sc.name.clone()),
        ("description", sc.description.clone()),
        ("preset", ctx.run.preset.name().to_string()),
        ("duration_s", format!("{:?}", sc.duration)),
        ("dt_s", format!("{:?}", sc.dt)),
        ("substeps", sc.substeps.to_string()),
        ("delay", sc.delay.to_string()),
        ("definition", format!("{sc:?}")),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    out.write_metadata(&mcap::records::Metadata {
        name: "scenario".into(),
        metadata: scenario_meta,
    })
    .map_err(Interrupted::Mcap)?;
    for (name, p) in [
        ("nominal_parameters", ctx.nominal),
        ("plant_parameters", ctx.plant),
    ] {
        out.write_metadata(&mcap::records::Metadata {
            name: name.into(),
            metadata: params_map(p),
        })
        .map_err(Interrupted::Mcap)?;
    }
    let none = BTreeMap::new();
    let topics = crate::trace::topics();
    let mut ids = Vec::with_capacity(topics.len());
    for (name, channels) in &topics {
        let sid = out
            .add_schema(
                name.trim_start_matches('/'),
                "jsonschema",
                schema(name, channels).as_bytes(),
            )
            .map_err(Interrupted::Mcap)?;
        ids.push(
            out.add_channel(sid, name, "json", &none)
                .map_err(Interrupted::Mcap)?,
        );
    }
    let msid = out
        .add_schema("metrics", "jsonschema", metrics_schema().as_bytes())
        .map_err(Interrupted::Mcap)?;
    let mch = out
        .add_channel(msid, METRICS_TOPIC, "json", &none)
        .map_err(Interrupted::Mcap)?;
    let mut buf = String::with_capacity(512);
    let mut last_ns = 0;
    for k in 0..tr.len() {
        if k % 1000 == 0 && cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            return Err(Interrupted::Cancelled);
        }
        let ns = (tr.t[k] * 1e9).round() as u64;
        last_ns = ns;
        for ((_, channels), &id) in topics.iter().zip(&ids) {
            message(&mut buf, tr, channels, k);
            out.write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: id,
                    sequence: k as u32,
                    log_time: ns,
                    publish_time: ns,
                },
                buf.as_bytes(),
            )
            .map_err(Interrupted::Mcap)?;
        }
    }
    let mut flat = BTreeMap::new();
    let mut json = serde_json::Map::new();
    for (axis, am) in AXES.iter().zip(&ctx.run.metrics) {
        for (m, v) in METRICS.iter().zip(am.values()) {
            flat.insert(metric_key(axis, m), format!("{v:?}"));
            json.insert(metric_key(axis, m), serde_json::json!(v));
        }
    }
    out.write_to_known_channel(
        &mcap::records::MessageHeader {
            channel_id: mch,
            sequence: 0,
            log_time: last_ns,
            publish_time: last_ns,
        },
        serde_json::Value::Object(json).to_string().as_bytes(),
    )
    .map_err(Interrupted::Mcap)?;
    out.write_metadata(&mcap::records::Metadata {
        name: "metrics".into(),
        metadata: flat,
    })
    .map_err(Interrupted::Mcap)?;
    out.finish().map_err(Interrupted::Mcap)?;
    Ok(())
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
    let nominal = Params::default();
    let plant = sc.plant_params(&nominal);
    let ctx = LogContext {
        scenario: sc,
        run,
        nominal: &nominal,
        plant: &plant,
    };
    match write_mcap(f.writer(), &ctx, cancel) {
        Ok(()) => f.commit().map_err(LogError::Output),
        Err(Interrupted::Mcap(e)) => Err(LogError::Mcap(path, e)),
        Err(Interrupted::Cancelled) => Err(LogError::Cancelled),
    }
}
