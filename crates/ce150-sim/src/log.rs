//! MCAP logs that Foxglove plots without a plugin: JSON messages described by `jsonschema`
//! schemas, log time = simulated time in ns, zstd-compressed chunks, the scenario and parameters
//! as metadata, and the metrics at the end (a `/metrics` message and a `metrics` metadata record).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::{Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use ce150_core::{Params, Preset};

use crate::metrics::AxisMetrics;
use crate::output::{AtomicFile, OutputError};
use crate::scenario::Scenario;
use crate::simulate::Trace;

/// What a field of a topic holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A JSON number.
    Number,
    /// A JSON boolean.
    Boolean,
}

/// One topic of the log: its name and its fields (name, kind, description with unit).
#[derive(Clone, Copy, Debug)]
pub struct Topic {
    /// Topic name.
    pub name: &'static str,
    /// Fields in message order.
    pub fields: &'static [(&'static str, Kind, &'static str)],
}

use Kind::{Boolean as B, Number as N};

/// Every per-sample topic, in the order they are written each sample.
pub const TOPICS: [Topic; 6] = [
    Topic {
        name: "/state",
        fields: &[
            ("psi", N, "elevation ψ, rad"),
            ("psi_dot", N, "elevation rate, rad/s"),
            ("phi", N, "azimuth φ, rad"),
            ("phi_dot", N, "azimuth rate, rad/s"),
            ("w1", N, "main rotor speed ω₁, MU"),
            ("w2", N, "tail rotor speed ω₂, MU"),
        ],
    },
    Topic {
        name: "/measurement",
        fields: &[
            ("psi", N, "measured elevation, rad"),
            ("phi", N, "measured azimuth, rad"),
        ],
    },
    Topic {
        name: "/reference",
        fields: &[
            ("psi", N, "raw elevation reference, rad"),
            ("phi", N, "raw azimuth reference, rad"),
            ("psi_smoothed", N, "smoothed elevation reference, rad"),
            ("phi_smoothed", N, "smoothed azimuth reference, rad"),
        ],
    },
    Topic {
        name: "/command",
        fields: &[
            ("u1", N, "main motor command, MU"),
            ("u2", N, "tail motor command, MU"),
            (
                "torque_main",
                N,
                "main propeller torque at ω₁ (plant's law), N·m",
            ),
            (
                "torque_tail",
                N,
                "tail propeller torque at ω₂ (plant's law), N·m",
            ),
            ("saturated_1", B, "u1 limited"),
            ("saturated_2", B, "u2 limited"),
        ],
    },
    Topic {
        name: "/controller",
        fields: &[
            ("psi_sigma", N, "elevation sliding variable σ, rad/s"),
            ("psi_disturbance_estimate", N, "elevation τ̂_dis/a_N, rad/s²"),
            ("psi_velocity_estimate", N, "elevation velocity used, rad/s"),
            ("phi_sigma", N, "azimuth sliding variable σ, rad/s"),
            ("phi_disturbance_estimate", N, "azimuth τ̂_dis/a_N, rad/s²"),
            ("phi_velocity_estimate", N, "azimuth velocity used, rad/s"),
            ("fault", B, "measurement rejected by the fault policy"),
        ],
    },
    Topic {
        name: "/disturbance",
        fields: &[
            ("psi", N, "disturbance applied to the elevation, rad/s²"),
            ("phi", N, "disturbance applied to the azimuth, rad/s²"),
        ],
    },
];

/// The topic written once, after the last sample.
pub const METRICS_TOPIC: &str = "/metrics";

/// Names of the metrics, as in the `/metrics` message and the `metrics` metadata record
/// (each prefixed `psi_` or `phi_`); SI units (rad, s, MU).
pub const METRIC_NAMES: [&str; 10] = [
    "iae",
    "ise",
    "itae",
    "overshoot_percent",
    "settling_time",
    "sse_mean",
    "sse_max",
    "total_variation",
    "chatter_rms",
    "saturated_time",
];

/// The values of [`METRIC_NAMES`] of one axis.
pub fn metric_values(m: &AxisMetrics) -> [f64; 10] {
    [
        m.iae,
        m.ise,
        m.itae,
        m.overshoot,
        m.settling,
        m.sse_mean,
        m.sse_max,
        m.total_variation,
        m.chatter_rms,
        m.saturated_time,
    ]
}

/// The jsonschema of a topic.
pub fn schema(t: &Topic) -> String {
    let props: serde_json::Map<String, serde_json::Value> = t
        .fields
        .iter()
        .map(|(n, k, d)| {
            let ty = match k {
                Kind::Number => "number",
                Kind::Boolean => "boolean",
            };
            (
                n.to_string(),
                serde_json::json!({ "type": ty, "description": d }),
            )
        })
        .collect();
    let required: Vec<&str> = t.fields.iter().map(|f| f.0).collect();
    serde_json::json!({
        "type": "object",
        "title": t.name.trim_start_matches('/'),
        "properties": props,
        "required": required,
    })
    .to_string()
}

fn metrics_schema() -> String {
    let mut props = serde_json::Map::new();
    for axis in ["psi", "phi"] {
        for n in METRIC_NAMES {
            props.insert(
                format!("{axis}_{n}"),
                serde_json::json!({ "type": "number" }),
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
    /// The preset run.
    pub preset: Preset,
    /// The controller's nominal parameters.
    pub nominal: &'a Params,
    /// The plant's parameters.
    pub plant: &'a Params,
    /// Metrics (elevation, azimuth).
    pub metrics: &'a [AxisMetrics; 2],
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

fn message(s: &mut String, t: &Topic, values: &[f64]) {
    s.clear();
    s.push('{');
    for (i, ((name, kind, _), v)) in t.fields.iter().zip(values).enumerate() {
        if i > 0 {
            s.push(',');
        }
        let _ = write!(s, "\"{name}\":");
        match kind {
            Kind::Number => fmt_num(s, *v),
            Kind::Boolean => s.push_str(if *v != 0.0 { "true" } else { "false" }),
        }
    }
    s.push('}');
}

/// The values of topic `i` at sample `k`.
fn values(tr: &Trace, ctx: &LogContext<'_>, topic: usize, k: usize) -> Vec<f64> {
    let b = |x: bool| if x { 1.0 } else { 0.0 };
    match topic {
        0 => vec![
            tr.q[0][k],
            tr.qd[0][k],
            tr.q[1][k],
            tr.qd[1][k],
            tr.w[0][k],
            tr.w[1][k],
        ],
        1 => vec![tr.measured[0][k], tr.measured[1][k]],
        2 => vec![tr.r[0][k], tr.r[1][k], tr.q_ref[0][k], tr.q_ref[1][k]],
        3 => vec![
            tr.u[0][k],
            tr.u[1][k],
            ctx.plant.main_propeller().torque(tr.w[0][k]),
            ctx.plant.tail_propeller().torque(tr.w[1][k]),
            b(tr.saturated[0][k]),
            b(tr.saturated[1][k]),
        ],
        4 => vec![
            tr.sigma[0][k],
            tr.disturbance_estimate[0][k],
            tr.velocity_estimate[0][k],
            tr.sigma[1][k],
            tr.disturbance_estimate[1][k],
            tr.velocity_estimate[1][k],
            b(tr.fault[k]),
        ],
        _ => vec![tr.disturbance[0][k], tr.disturbance[1][k]],
    }
}

fn params_map(p: &Params) -> BTreeMap<String, String> {
    let mut m: BTreeMap<String, String> = Params::PHYSICAL_NAMES
        .iter()
        .zip(p.physical())
        .map(|(n, v)| (n.to_string(), format!("{v:?}")))
        .collect();
    for (n, v) in [
        ("u_max", p.u_max),
        ("coulomb_band", p.coulomb_band),
        ("psi_min", p.psi_min),
        ("psi_max", p.psi_max),
        ("phi_min", p.phi_min),
        ("phi_max", p.phi_max),
    ] {
        m.insert(n.into(), format!("{v:?}"));
    }
    m
}

/// Why [`write_mcap`] stopped.
#[derive(Debug)]
pub enum Interrupted {
    /// The MCAP writer failed.
    Mcap(mcap::McapError),
    /// `cancel` was set.
    Cancelled,
}

/// Writes `trace` as MCAP into `w`; `cancel` is checked every 1000 samples.
pub fn write_mcap<W: Write + Seek>(
    w: W,
    tr: &Trace,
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
    let scenario_meta: BTreeMap<String, String> = [
        ("name", sc.name.clone()),
        ("description", sc.description.clone()),
        ("preset", ctx.preset.name().to_string()),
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
    let mut channels = Vec::with_capacity(TOPICS.len());
    for t in &TOPICS {
        let sid = out
            .add_schema(
                t.name.trim_start_matches('/'),
                "jsonschema",
                schema(t).as_bytes(),
            )
            .map_err(Interrupted::Mcap)?;
        channels.push(
            out.add_channel(sid, t.name, "json", &none)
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
        for (i, t) in TOPICS.iter().enumerate() {
            message(&mut buf, t, &values(tr, ctx, i, k));
            out.write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: channels[i],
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
    for (axis, m) in ["psi", "phi"].iter().zip(ctx.metrics) {
        for (n, v) in METRIC_NAMES.iter().zip(metric_values(m)) {
            flat.insert(format!("{axis}_{n}"), format!("{v:?}"));
            json.insert(format!("{axis}_{n}"), serde_json::json!(v));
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
    tr: &Trace,
    ctx: &LogContext<'_>,
    cancel: Option<&AtomicBool>,
) -> Result<PathBuf, LogError> {
    let f = AtomicFile::create(path, force).map_err(LogError::Output)?;
    write_log_to(f, tr, ctx, cancel)
}

/// Writes the log into `f`, opened beforehand (so an unwritable target fails before the run),
/// and moves it into place.
pub fn write_log_to(
    mut f: AtomicFile,
    tr: &Trace,
    ctx: &LogContext<'_>,
    cancel: Option<&AtomicBool>,
) -> Result<PathBuf, LogError> {
    let path = f.target().to_path_buf();
    match write_mcap(f.writer(), tr, ctx, cancel) {
        Ok(()) => f.commit().map_err(LogError::Output),
        Err(Interrupted::Mcap(e)) => Err(LogError::Mcap(path, e)),
        Err(Interrupted::Cancelled) => Err(LogError::Cancelled),
    }
}
