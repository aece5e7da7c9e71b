//! Scenario files: TOML, unknown keys rejected, every error one line with file, line and column.
//!
//! Units are in the key names where they are not SI: angles in degrees (`_deg`), frequencies of
//! reference sines in Hz (`_hz`); times are s, disturbances rad/s² (torque over a_ψ), friction
//! N·m. A file may start from a built-in scenario (`base = "paper-sim"`) and change only what it
//! names; a table it names (a reference axis, a disturbance axis) replaces the base's. See
//! `scenarios/example.toml` for every key.

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::Path;

use ce150_core::{Params, Preset};
use serde::Deserialize;
use toml::Spanned;

use crate::gains::{self, Gains};
use crate::scenario::{Disturbance, FaultKind, Initial, Program, Scenario, Segment, SensorFault};
use crate::trace::AXES;

use ce150_core::DEG;

/// A scenario file that cannot be used, with where.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FileError {
    /// The file as the user named it.
    pub file: String,
    /// 1-based line and column of the problem, when it has one.
    pub position: Option<(usize, usize)>,
    /// What is wrong.
    pub message: String,
}

impl std::fmt::Display for FileError {
    /// One line whatever the file holds: control characters in the file name or the message
    /// (a key or value the file wrote) are shown escaped.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (file, message) = (one_line(&self.file), one_line(&self.message));
        match self.position {
            Some((l, c)) => write!(f, "{file}:{l}:{c}: {message}"),
            None => write!(f, "{file}: {message}"),
        }
    }
}

/// `s` with every control character, line or paragraph separator and bidirectional override
/// escaped (`\n`, `\u{1b}`, `\u{2028}`, `\u{202e}`), so it prints on one line, reads as
/// written, and cannot inject lines into a log that parses errors.
pub fn one_line(s: &str) -> std::borrow::Cow<'_, str> {
    let unsafe_char = |c: char| {
        c.is_control()
            || matches!(c, '\u{2028}' | '\u{2029}' | '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}')
    };
    if !s.chars().any(unsafe_char) {
        return s.into();
    }
    s.chars()
        .map(|c| {
            if unsafe_char(c) {
                c.escape_unicode().to_string().replace("\\u{a}", "\\n")
            } else {
                c.to_string()
            }
        })
        .collect::<String>()
        .into()
}

impl std::error::Error for FileError {}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileScenario {
    base: Option<Spanned<String>>,
    name: Option<String>,
    description: Option<String>,
    duration: Option<Spanned<f64>>,
    dt: Option<Spanned<f64>>,
    substeps: Option<Spanned<u32>>,
    delay: Option<bool>,
    initial: Option<Spanned<FileInitial>>,
    reference: Option<FileAxes<FileSegment>>,
    controller: Option<FileController>,
    disturbance: Option<FileAxes<FileDisturbance>>,
    plant: Option<FilePlant>,
    sensor: Option<FileSensor>,
    fault: Option<Vec<FileFault>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileFault {
    kind: Spanned<String>,
    axis: Option<Spanned<String>>,
    at: Spanned<f64>,
    duration: Spanned<f64>,
    every: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileAxes<T> {
    elevation: Option<Vec<Spanned<T>>>,
    azimuth: Option<Vec<Spanned<T>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileInitial {
    state: Spanned<String>,
    elevation_deg: Option<Spanned<f64>>,
    azimuth_deg: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSegment {
    at: Spanned<f64>,
    hold_deg: Option<Spanned<f64>>,
    ramp_to_deg: Option<Spanned<f64>>,
    duration: Option<Spanned<f64>>,
    sine_deg: Option<Spanned<f64>>,
    frequency_hz: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileController {
    preset: Option<Spanned<String>>,
    model: Option<Spanned<String>>,
    elevation: Option<BTreeMap<Spanned<String>, Spanned<f64>>>,
    azimuth: Option<BTreeMap<Spanned<String>, Spanned<f64>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileDisturbance {
    kind: Spanned<String>,
    low: Option<Spanned<f64>>,
    high: Option<Spanned<f64>>,
    value: Option<Spanned<f64>>,
    at: Option<Spanned<f64>>,
    duration: Option<Spanned<f64>>,
    every: Option<Spanned<f64>>,
    std: Option<Spanned<f64>>,
    bandwidth: Option<Spanned<f64>>,
    seed: Option<u64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FilePlant {
    uniform: Option<Spanned<f64>>,
    seed: Option<u64>,
    coulomb_elevation: Option<Spanned<f64>>,
    coulomb_azimuth: Option<Spanned<f64>>,
    deviation: Option<BTreeMap<Spanned<String>, Spanned<f64>>>,
    params: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSensor {
    encoder_counts: Option<Spanned<u32>>,
    noise_deg: Option<Spanned<f64>>,
    seed: Option<u64>,
}

/// Largest scenario file read, bytes: far above any real one (the example is 3 KB), far below
/// what could exhaust memory.
pub const MAX_FILE_BYTES: u64 = 4 << 20;

/// Why [`read_bounded`] read nothing.
#[derive(Debug)]
pub enum ReadError {
    /// The file could not be opened or read.
    Io(std::io::Error),
    /// A FIFO, a device, a directory: nothing that may block or never end is read.
    NotRegular,
    /// Larger than the bound.
    TooLarge,
}

impl std::fmt::Display for ReadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReadError::Io(e) => write!(f, "cannot read: {e}"),
            ReadError::NotRegular => f.write_str("not a regular file"),
            ReadError::TooLarge => f.write_str("too large"),
        }
    }
}

/// Reads an untrusted input file of at most `max` bytes, which must be a regular file: refused
/// before it is opened if it is not one, and checked again on the open descriptor (opened
/// without blocking), so that a FIFO swapped in between cannot block the read.
pub fn read_bounded(path: &Path, max: u64) -> Result<Vec<u8>, ReadError> {
    use std::io::Read as _;
    use std::os::unix::fs::OpenOptionsExt as _;
    if !std::fs::metadata(path).map_err(ReadError::Io)?.is_file() {
        return Err(ReadError::NotRegular);
    }
    let file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(nix::fcntl::OFlag::O_NONBLOCK.bits())
        .open(path)
        .map_err(ReadError::Io)?;
    if !file.metadata().map_err(ReadError::Io)?.is_file() {
        return Err(ReadError::NotRegular);
    }
    let mut bytes = Vec::new();
    file.take(max + 1)
        .read_to_end(&mut bytes)
        .map_err(ReadError::Io)?;
    if bytes.len() as u64 > max {
        return Err(ReadError::TooLarge);
    }
    Ok(bytes)
}

/// Reads a scenario file: a regular file (see [`read_bounded`]) of at most
/// [`MAX_FILE_BYTES`].
pub fn load(path: &Path) -> Result<Scenario, FileError> {
    let name = path.display().to_string();
    let fail = |message: String| FileError {
        file: name.clone(),
        position: None,
        message,
    };
    let src = match read_bounded(path, MAX_FILE_BYTES) {
        Ok(src) => src,
        Err(ReadError::TooLarge) => {
            return Err(fail(format!(
                "larger than {} MiB; not a scenario file",
                MAX_FILE_BYTES >> 20
            )));
        }
        Err(e) => return Err(fail(e.to_string())),
    };
    let src = String::from_utf8(src).map_err(|e| FileError {
        file: name.clone(),
        position: None,
        message: format!(
            "not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ),
    })?;
    let stem = path.file_stem().map_or_else(
        || "scenario".to_string(),
        |s| s.to_string_lossy().into_owned(),
    );
    parse_in(&src, &name, &stem, path.parent())
}

/// Parses scenario text; `file` names it in errors, `default_name` names the scenario if the
/// text does not.
pub fn parse(src: &str, file: &str, default_name: &str) -> Result<Scenario, FileError> {
    parse_in(src, file, default_name, None)
}

/// [`parse`], with the parameter files it names (`model`, `params`) relative to `dir` (the
/// scenario file's directory; the working directory if `None`).
pub fn parse_in(
    src: &str,
    file: &str,
    default_name: &str,
    dir: Option<&Path>,
) -> Result<Scenario, FileError> {
    let mut r = Reader {
        src,
        file,
        dir,
        spans: BTreeMap::new(),
    };
    let f: FileScenario = toml::from_str(src).map_err(|e| {
        let span = e.span();
        r.error(span, e.message().trim().replace('\n', "; "))
    })?;
    let sc = r.scenario(f, default_name)?;
    sc.validate(&Params::default())
        .map_err(|e| r.at_field(&e.field, e.to_string()))?;
    Ok(sc)
}

struct Reader<'a> {
    src: &'a str,
    file: &'a str,
    dir: Option<&'a Path>,
    /// Where each setting the file wrote sits, by the field paths of [`Scenario::validate`].
    spans: BTreeMap<String, Range<usize>>,
}

impl Reader<'_> {
    fn error(&self, span: Option<Range<usize>>, message: String) -> FileError {
        let position = span.map(|s| {
            let before = &self.src[..s.start.min(self.src.len())];
            let line = before.matches('\n').count() + 1;
            let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            (line, col)
        });
        FileError {
            file: self.file.to_string(),
            position,
            message,
        }
    }

    /// An error at the setting `field`, or at the nearest enclosing one the file wrote.
    fn at_field(&self, field: &str, message: String) -> FileError {
        let mut f = field;
        loop {
            if let Some(s) = self.spans.get(f) {
                return self.error(Some(s.clone()), message);
            }
            match f.rfind(['.', '[']) {
                Some(i) => f = &f[..i],
                None => return self.error(None, message),
            }
        }
    }

    fn note<T>(&mut self, path: impl Into<String>, v: &Spanned<T>) {
        self.spans.insert(path.into(), v.span());
    }

    fn num(&mut self, path: impl Into<String>, v: &Spanned<f64>) -> f64 {
        self.note(path, v);
        *v.get_ref()
    }

    fn scenario(&mut self, f: FileScenario, default_name: &str) -> Result<Scenario, FileError> {
        let mut sc = match &f.base {
            Some(b) => crate::builtin(b.get_ref()).ok_or_else(|| {
                self.error(
                    Some(b.span()),
                    format!(
                        "unknown base scenario {:?} (built-in: {})",
                        b.get_ref(),
                        crate::builtin::NAMES.join(", ")
                    ),
                )
            })?,
            None => {
                let d = f.duration.as_ref().ok_or_else(|| {
                    self.error(
                        None,
                        "missing `duration` (s), or a `base` scenario to start from".into(),
                    )
                })?;
                Scenario::new(default_name, "", *d.get_ref())
            }
        };
        sc.name = f.name.unwrap_or_else(|| default_name.to_string());
        if let Some(d) = f.description {
            sc.description = d;
        }
        if let Some(v) = &f.duration {
            sc.duration = self.num("duration", v);
        }
        if let Some(v) = &f.dt {
            sc.dt = self.num("dt", v);
        }
        if let Some(v) = &f.substeps {
            self.note("substeps", v);
            sc.substeps = *v.get_ref();
        }
        if let Some(d) = f.delay {
            sc.delay = d;
        }
        if let Some(i) = &f.initial {
            sc.initial = self.initial(i)?;
        }
        if let Some(refs) = f.reference {
            for (axis, segs) in [refs.elevation, refs.azimuth].into_iter().enumerate() {
                if let Some(segs) = segs {
                    sc.reference[axis] = self.program(axis, &segs)?;
                }
            }
        }
        if let Some(c) = f.controller {
            self.controller(&mut sc, c)?;
        }
        if let Some(d) = f.disturbance {
            for (axis, ds) in [d.elevation, d.azimuth].into_iter().enumerate() {
                if let Some(ds) = ds {
                    sc.disturbance[axis] = ds
                        .iter()
                        .enumerate()
                        .map(|(i, d)| self.disturbance(axis, i, d))
                        .collect::<Result<_, _>>()?;
                }
            }
        }
        if let Some(p) = f.plant {
            self.plant(&mut sc, p)?;
        }
        if let Some(s) = f.sensor {
            if let Some(n) = &s.encoder_counts {
                self.note("sensor.encoder_counts", n);
                let n = *n.get_ref();
                sc.sensor.quantization = if n == 0 {
                    0.0
                } else {
                    2.0 * std::f64::consts::PI / f64::from(n)
                };
            }
            if let Some(v) = &s.noise_deg {
                sc.sensor.noise_std = self.num("sensor.noise_deg", v) * DEG;
            }
            if let Some(seed) = s.seed {
                sc.sensor.seed = seed;
            }
        }
        if let Some(faults) = f.fault {
            sc.faults.clear();
            for (i, ff) in faults.iter().enumerate() {
                let base = format!("fault[{i}]");
                let kind = match ff.kind.get_ref().as_str() {
                    "nan" => FaultKind::Nan,
                    "stuck" => FaultKind::Stuck,
                    "command_loss" => FaultKind::CommandLoss,
                    other => {
                        return Err(self.error(
                            Some(ff.kind.span()),
                            format!(
                                "unknown fault kind {other:?} (kinds: nan, stuck, command_loss)"
                            ),
                        ));
                    }
                };
                let axis = match ff.axis.as_ref().map(|a| a.get_ref().as_str()) {
                    None | Some("both") => None,
                    Some(a) => match AXES.iter().position(|x| *x == a) {
                        Some(i) => Some(i),
                        None => {
                            let span = ff.axis.as_ref().map(Spanned::span);
                            return Err(self.error(
                                span,
                                format!("unknown axis {a:?} (elevation, azimuth or both)"),
                            ));
                        }
                    },
                };
                sc.faults.push(SensorFault {
                    kind,
                    axis,
                    at: self.num(format!("{base}.at"), &ff.at),
                    duration: self.num(format!("{base}.duration"), &ff.duration),
                    every: ff
                        .every
                        .as_ref()
                        .map(|e| self.num(format!("{base}.every"), e)),
                });
            }
        }
        Ok(sc)
    }

    fn initial(&mut self, i: &Spanned<FileInitial>) -> Result<Initial, FileError> {
        self.note("initial", i);
        let v = i.get_ref();
        let phi = v
            .azimuth_deg
            .as_ref()
            .map_or(0.0, |p| self.num("initial.azimuth_deg", p))
            * DEG;
        match v.state.get_ref().as_str() {
            "trimmed" => {
                let psi = v.elevation_deg.as_ref().map_or(0.0, |p| self.num("initial.elevation_deg", p)) * DEG;
                Ok(Initial::Trimmed { psi, phi })
            }
            "rest" => match &v.elevation_deg {
                Some(p) => Err(self.error(
                    Some(p.span()),
                    "`initial.elevation_deg` does not apply to state \"rest\" (it rests on the lower stop)".into(),
                )),
                None => Ok(Initial::Rest { phi }),
            },
            other => Err(self.error(
                Some(v.state.span()),
                format!("`initial.state` must be \"trimmed\" or \"rest\" (got \"{other}\")"),
            )),
        }
    }

    fn program(
        &mut self,
        axis: usize,
        segs: &[Spanned<FileSegment>],
    ) -> Result<Program, FileError> {
        let mut segments = Vec::with_capacity(segs.len());
        for (i, s) in segs.iter().enumerate() {
            let base = format!("reference.{}[{i}]", AXES[axis]);
            self.note(base.clone(), s);
            let v = s.get_ref();
            let at = self.num(format!("{base}.at"), &v.at);
            let kinds = [
                v.hold_deg.is_some(),
                v.ramp_to_deg.is_some(),
                v.sine_deg.is_some(),
            ];
            if kinds.iter().filter(|k| **k).count() != 1 {
                return Err(self.error(
                    Some(s.span()),
                    format!("`{base}` needs exactly one of `hold_deg`, `ramp_to_deg`, `sine_deg`"),
                ));
            }
            let stray = |this: &Self, name: &str, v: &Option<Spanned<f64>>| match v {
                Some(x) => Err(this.error(
                    Some(x.span()),
                    format!("`{base}.{name}` does not apply to this kind of segment"),
                )),
                None => Ok(()),
            };
            let need = |this: &Self, name: &str, v: &Option<Spanned<f64>>| {
                v.as_ref()
                    .map(|x| *x.get_ref())
                    .ok_or_else(|| this.error(Some(s.span()), format!("`{base}` needs `{name}`")))
            };
            let seg = if let Some(h) = &v.hold_deg {
                stray(self, "duration", &v.duration)?;
                stray(self, "frequency_hz", &v.frequency_hz)?;
                Segment::Hold {
                    at,
                    value: self.num(format!("{base}.hold_deg"), h) * DEG,
                }
            } else if let Some(to) = &v.ramp_to_deg {
                stray(self, "frequency_hz", &v.frequency_hz)?;
                let duration = need(self, "duration", &v.duration)?;
                if let Some(d) = &v.duration {
                    self.note(format!("{base}.duration"), d);
                }
                Segment::Ramp {
                    at,
                    duration,
                    to: self.num(format!("{base}.ramp_to_deg"), to) * DEG,
                }
            } else {
                stray(self, "duration", &v.duration)?;
                let frequency = need(self, "frequency_hz", &v.frequency_hz)?;
                if let Some(fz) = &v.frequency_hz {
                    self.note(format!("{base}.frequency_hz"), fz);
                }
                let a = v.sine_deg.as_ref().map_or(0.0, |a| *a.get_ref());
                if let Some(x) = &v.sine_deg {
                    self.note(format!("{base}.sine_deg"), x);
                }
                Segment::Sine {
                    at,
                    amplitude: a * DEG,
                    frequency,
                }
            };
            segments.push(seg);
        }
        Ok(Program { segments })
    }

    fn disturbance(
        &mut self,
        axis: usize,
        i: usize,
        d: &Spanned<FileDisturbance>,
    ) -> Result<Disturbance, FileError> {
        let base = format!("disturbance.{}[{i}]", AXES[axis]);
        self.note(base.clone(), d);
        let v = d.get_ref();
        let fields: [(&str, &Option<Spanned<f64>>); 8] = [
            ("low", &v.low),
            ("high", &v.high),
            ("value", &v.value),
            ("at", &v.at),
            ("duration", &v.duration),
            ("every", &v.every),
            ("std", &v.std),
            ("bandwidth", &v.bandwidth),
        ];
        let kind = v.kind.get_ref().as_str();
        let (allowed, seed_ok): (&[&str], bool) = match kind {
            "gust" => (&["low", "high"], false),
            "constant" => (&["value"], false),
            "step" => (&["at", "value"], false),
            "pulse" => (&["at", "duration", "every", "value"], false),
            "noise" => (&["std", "bandwidth"], true),
            other => {
                return Err(self.error(
                    Some(v.kind.span()),
                    format!(
                        "`{base}.kind` must be one of gust, constant, step, pulse, noise (got {other:?})"
                    ),
                ));
            }
        };
        let mut got = BTreeMap::new();
        for (name, val) in fields {
            match (val, allowed.contains(&name)) {
                (Some(x), true) => {
                    got.insert(name, self.num(format!("{base}.{name}"), x));
                }
                (Some(x), false) => {
                    return Err(self.error(
                        Some(x.span()),
                        format!("`{base}.{name}` does not apply to kind \"{kind}\""),
                    ));
                }
                (None, true) => {
                    return Err(self.error(
                        Some(d.span()),
                        format!("`{base}` (kind \"{kind}\") needs `{name}`"),
                    ));
                }
                (None, false) => {}
            }
        }
        if v.seed.is_some() && !seed_ok {
            return Err(self.error(
                Some(d.span()),
                format!("`{base}.seed` does not apply to kind \"{kind}\""),
            ));
        }
        Ok(match kind {
            "gust" => Disturbance::Gust {
                low: got["low"],
                high: got["high"],
            },
            "constant" => Disturbance::Constant(got["value"]),
            "step" => Disturbance::Step {
                at: got["at"],
                value: got["value"],
            },
            "pulse" => Disturbance::Pulse {
                at: got["at"],
                duration: got["duration"],
                every: got["every"],
                value: got["value"],
            },
            _ => Disturbance::Noise {
                std: got["std"],
                bandwidth: got["bandwidth"],
                seed: v.seed.unwrap_or(0),
            },
        })
    }

    /// A parameter file the scenario names, relative to the scenario's directory; its own
    /// errors come with the key that named it.
    fn param_file(
        &mut self,
        key: &str,
        v: &Spanned<String>,
    ) -> Result<crate::param_file::ParamSet, FileError> {
        self.note(key, v);
        let p = Path::new(v.get_ref());
        let path = match self.dir {
            Some(d) if p.is_relative() => d.join(p),
            _ => p.to_path_buf(),
        };
        crate::param_file::load(&path)
            .map_err(|e| self.error(Some(v.span()), format!("`{key}`: {e}")))
    }

    fn controller(&mut self, sc: &mut Scenario, c: FileController) -> Result<(), FileError> {
        if let Some(m) = &c.model {
            sc.model = self.param_file("controller.model", m)?;
        }
        if let Some(p) = &c.preset {
            self.note("controller.preset", p);
            sc.preset = Preset::from_name(p.get_ref()).ok_or_else(|| {
                let names: Vec<&str> = Preset::ALL.iter().map(|p| p.name()).collect();
                self.error(
                    Some(p.span()),
                    format!(
                        "unknown preset {:?} (presets: {})",
                        p.get_ref(),
                        names.join(", ")
                    ),
                )
            })?;
        }
        for (axis, table) in [c.elevation, c.azimuth].into_iter().enumerate() {
            let Some(table) = table else { continue };
            let mut g = Gains::default();
            for (k, v) in &table {
                let path = format!("controller.{}.{}", AXES[axis], k.get_ref());
                if !g.set(k.get_ref(), *v.get_ref()) {
                    return Err(self.error(
                        Some(k.span()),
                        format!("unknown gain {path:?} (gains: {})", gains::names()),
                    ));
                }
                self.note(path, v);
            }
            sc.gains[axis] = g;
        }
        Ok(())
    }

    fn plant(&mut self, sc: &mut Scenario, p: FilePlant) -> Result<(), FileError> {
        if let Some(f) = &p.params {
            sc.plant = self.param_file("plant.params", f)?;
        }
        if let Some(u) = &p.uniform {
            sc.deviation.uniform = self.num("plant.uniform", u);
        }
        if let Some(seed) = p.seed {
            sc.deviation.seed = seed;
        }
        if let Some(c) = &p.coulomb_elevation {
            sc.coulomb[0] = self.num("plant.coulomb_elevation", c);
        }
        if let Some(c) = &p.coulomb_azimuth {
            sc.coulomb[1] = self.num("plant.coulomb_azimuth", c);
        }
        for (k, v) in p.deviation.iter().flatten() {
            let Some(i) = Params::PHYSICAL_NAMES.iter().position(|n| n == k.get_ref()) else {
                return Err(self.error(
                    Some(k.span()),
                    format!(
                        "unknown parameter `plant.deviation.{}` (parameters: {})",
                        k.get_ref(),
                        Params::PHYSICAL_NAMES.join(", ")
                    ),
                ));
            };
            sc.deviation.relative[i] =
                Some(self.num(format!("plant.deviation.{}", k.get_ref()), v));
        }
        Ok(())
    }
}
