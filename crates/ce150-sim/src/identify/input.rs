//! Identification logs in: CSV (`t,u1,u2,psi,phi`, extra columns ignored) and the MCAP logs the
//! simulator writes, read with a bound on their size and checked row by row.

use std::path::Path;

use crate::file::one_line;

/// Largest log read, bytes (an hour at 1 kHz as CSV is about 200 MB).
pub const MAX_LOG_BYTES: u64 = 512 << 20;

/// Fewest samples a log may have.
pub const MIN_SAMPLES: usize = 100;
/// The most samples a log may hold (4.6 h at 1 kHz): a compressed MCAP file far smaller than
/// [`MAX_LOG_BYTES`] can expand to more messages than memory holds.
pub const MAX_SAMPLES: usize = 1 << 24;

/// Largest deviation of a time step from the log's mean step, as a fraction of it (timestamps
/// exported with six decimals at 1 kHz are within 0.1 %).
pub const TIME_TOLERANCE: f64 = 0.02;

/// The CSV columns the identification needs, in this order of meaning: time (s), commands
/// applied to the main and tail motors (MU), measured elevation and azimuth (rad).
pub const CSV_COLUMNS: [&str; 5] = ["t", "u1", "u2", "psi", "phi"];

/// A log ready to fit: a regular time base, the commands held over each sample, the angles
/// measured at each sample.
#[derive(Clone, Debug, PartialEq)]
pub struct IdLog {
    /// The name errors and reports use (the file as given, or the name the caller chose).
    pub name: String,
    /// Sample time, s.
    pub dt: f64,
    /// Time of the first sample, s.
    pub t0: f64,
    /// Commands (u₁, u₂) applied from each sample to the next, MU.
    pub u: [Vec<f64>; 2],
    /// Measured (elevation, azimuth), rad.
    pub y: [Vec<f64>; 2],
}

/// A log that cannot be used: the file (or log name), the row if it has one, what is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LogInputError {
    /// The log as named.
    pub file: String,
    /// 1-based row of a CSV file (the header is row 1), or sample index + 1.
    pub row: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl std::fmt::Display for LogInputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let file = one_line(&self.file);
        let message = one_line(&self.message);
        match self.row {
            Some(r) => write!(f, "{file}: row {r}: {message}"),
            None => write!(f, "{file}: {message}"),
        }
    }
}

impl std::error::Error for LogInputError {}

fn fail(file: &str, row: Option<usize>, message: impl Into<String>) -> LogInputError {
    LogInputError {
        file: file.to_string(),
        row,
        message: message.into(),
    }
}

/// Reads a regular file of at most [`MAX_LOG_BYTES`].
fn read_bounded(path: &Path, name: &str) -> Result<Vec<u8>, LogInputError> {
    crate::file::read_bounded(path, MAX_LOG_BYTES).map_err(|e| match e {
        crate::file::ReadError::TooLarge => fail(
            name,
            None,
            format!("larger than {} MiB", MAX_LOG_BYTES >> 20),
        ),
        e => fail(name, None, e.to_string()),
    })
}

/// Reads a log: MCAP if the file starts with the MCAP magic, CSV otherwise; then [`IdLog::new`]'s
/// checks with the command limit `u_max` (MU).
pub fn read(path: &Path, u_max: f64) -> Result<IdLog, LogInputError> {
    let name = path.display().to_string();
    let bytes = read_bounded(path, &name)?;
    let (t, u, y, rows) = if bytes.starts_with(mcap::MAGIC) {
        let (t, u, y) = parse_mcap(&bytes, &name)?;
        (t, u, y, None)
    } else {
        let text = std::str::from_utf8(&bytes).map_err(|e| {
            fail(
                &name,
                None,
                format!(
                    "neither MCAP nor UTF-8 CSV (invalid byte at offset {})",
                    e.valid_up_to()
                ),
            )
        })?;
        let (t, u, y, rows) = parse_csv(text, &name)?;
        (t, u, y, Some(rows))
    };
    IdLog::checked(&name, &t, u, y, u_max, |k| {
        rows.as_ref().map_or(k + 1, |r| r[k])
    })
}

/// Time, commands (u₁, u₂) and angles (ψ, φ), as read.
pub type Columns = (Vec<f64>, [Vec<f64>; 2], [Vec<f64>; 2]);

/// [`Columns`] and each sample's 1-based line in a CSV file.
pub type CsvColumns = (Vec<f64>, [Vec<f64>; 2], [Vec<f64>; 2], Vec<usize>);

/// Parses CSV text with a header naming at least [`CSV_COLUMNS`], each once; also returns
/// each sample's 1-based line in the file.
pub fn parse_csv(text: &str, name: &str) -> Result<CsvColumns, LogInputError> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((_, header)) = lines.next() else {
        return Err(fail(name, None, "empty file"));
    };
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    let mut idx = [0usize; 5];
    for (i, want) in CSV_COLUMNS.iter().enumerate() {
        let found: Vec<usize> = (0..cols.len()).filter(|&c| cols[c] == *want).collect();
        match found.as_slice() {
            [c] => idx[i] = *c,
            [] => {
                let what = if cols.iter().all(|c| c.parse::<f64>().is_ok()) {
                    format!(
                        "no header line (the first line must name the columns {})",
                        CSV_COLUMNS.join(",")
                    )
                } else {
                    format!(
                        "missing column {want:?} (the header must name {})",
                        CSV_COLUMNS.join(",")
                    )
                };
                return Err(fail(name, Some(1), what));
            }
            _ => {
                return Err(fail(
                    name,
                    Some(1),
                    format!("column {want:?} appears more than once"),
                ));
            }
        }
    }
    let mut t = Vec::new();
    let mut rows = Vec::new();
    let mut u = [Vec::new(), Vec::new()];
    let mut y = [Vec::new(), Vec::new()];
    for (line_no, line) in lines {
        let row = line_no + 1;
        if t.len() >= MAX_SAMPLES {
            return Err(fail(
                name,
                Some(row),
                format!("more than {MAX_SAMPLES} rows"),
            ));
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != cols.len() {
            return Err(fail(
                name,
                Some(row),
                format!("{} fields, the header has {}", fields.len(), cols.len()),
            ));
        }
        let mut v = [0.0; 5];
        for (i, &c) in idx.iter().enumerate() {
            v[i] = fields[c].parse::<f64>().map_err(|_| {
                fail(
                    name,
                    Some(row),
                    format!(
                        "column {:?}: {:?} is not a number",
                        CSV_COLUMNS[i], fields[c]
                    ),
                )
            })?;
        }
        t.push(v[0]);
        rows.push(row);
        u[0].push(v[1]);
        u[1].push(v[2]);
        y[0].push(v[3]);
        y[1].push(v[4]);
    }
    Ok((t, u, y, rows))
}

/// Reads the commands (`/command`: `u1`, `u2`) and the measured angles (`/measurement`:
/// `elevation_measured`, `azimuth_measured`) of a simulator log; time is the log time.
pub fn parse_mcap(bytes: &[u8], name: &str) -> Result<Columns, LogInputError> {
    let stream = mcap::MessageStream::new(bytes)
        .map_err(|e| fail(name, None, format!("not a readable MCAP file: {e}")))?;
    let mut cmd: Vec<(u64, [f64; 2])> = Vec::new();
    let mut meas: Vec<(u64, [f64; 2])> = Vec::new();
    for m in stream {
        let m = m.map_err(|e| fail(name, None, format!("corrupt MCAP file: {e}")))?;
        let (target, keys) = match m.channel.topic.as_str() {
            "/command" => (&mut cmd, ["u1", "u2"]),
            "/measurement" => (&mut meas, ["elevation_measured", "azimuth_measured"]),
            _ => continue,
        };
        let row = target.len() + 1;
        if row > MAX_SAMPLES {
            return Err(fail(
                name,
                None,
                format!("more than {MAX_SAMPLES} {} messages", m.channel.topic),
            ));
        }
        let v: serde_json::Value = serde_json::from_slice(&m.data).map_err(|e| {
            fail(
                name,
                Some(row),
                format!("{} message is not JSON: {e}", m.channel.topic),
            )
        })?;
        let mut out = [0.0; 2];
        for (o, k) in out.iter_mut().zip(keys) {
            *o = match v.get(k) {
                Some(serde_json::Value::Number(n)) => n.as_f64().unwrap_or(f64::NAN),
                Some(serde_json::Value::Null) => f64::NAN,
                _ => {
                    return Err(fail(
                        name,
                        Some(row),
                        format!(
                            "{} message has no number {k:?} (log recorded without it?)",
                            m.channel.topic
                        ),
                    ));
                }
            };
        }
        target.push((m.log_time, out));
    }
    if cmd.is_empty() || meas.is_empty() {
        return Err(fail(
            name,
            None,
            "no /command or no /measurement messages (record the log with those channels)",
        ));
    }
    if cmd.len() != meas.len() || cmd.iter().zip(&meas).any(|(a, b)| a.0 != b.0) {
        return Err(fail(
            name,
            None,
            "/command and /measurement are not recorded at the same times",
        ));
    }
    let t = cmd.iter().map(|c| c.0 as f64 * 1e-9).collect();
    let u = [
        cmd.iter().map(|c| c.1[0]).collect(),
        cmd.iter().map(|c| c.1[1]).collect(),
    ];
    let y = [
        meas.iter().map(|c| c.1[0]).collect(),
        meas.iter().map(|c| c.1[1]).collect(),
    ];
    Ok((t, u, y))
}

impl IdLog {
    /// A log from arrays, checked: at least [`MIN_SAMPLES`] samples, every value finite, time
    /// increasing by a regular step (within [`TIME_TOLERANCE`]), commands inside ±`u_max`, and
    /// commands that move. Errors name `name` and the row (sample index + 1).
    ///
    /// ```
    /// use ce150_sim::identify::IdLog;
    /// let t: Vec<f64> = (0..200).map(|k| k as f64 * 1e-3).collect();
    /// let u1: Vec<f64> = t.iter().map(|t| 0.5 + 0.1 * t).collect();
    /// let zeros = vec![0.0; 200];
    /// let log = IdLog::new("a", &t, [u1.clone(), zeros.clone()], [zeros.clone(), zeros.clone()], 1.0);
    /// assert_eq!(log.unwrap().len(), 200);
    /// let mut bad = u1.clone();
    /// bad[7] = f64::NAN;
    /// let e = IdLog::new("a", &t, [bad, zeros.clone()], [zeros.clone(), zeros], 1.0).unwrap_err();
    /// assert_eq!(e.to_string(), "a: row 8: u1 is not finite");
    /// ```
    pub fn new(
        name: &str,
        t: &[f64],
        u: [Vec<f64>; 2],
        y: [Vec<f64>; 2],
        u_max: f64,
    ) -> Result<Self, LogInputError> {
        Self::checked(name, t, u, y, u_max, |k| k + 1)
    }

    /// [`IdLog::new`], errors naming sample `k` as row `row(k)`.
    fn checked(
        name: &str,
        t: &[f64],
        u: [Vec<f64>; 2],
        y: [Vec<f64>; 2],
        u_max: f64,
        row: impl Fn(usize) -> usize,
    ) -> Result<Self, LogInputError> {
        let n = t.len();
        let labels = ["u1", "u2", "psi", "phi"];
        for (col, label) in [&u[0], &u[1], &y[0], &y[1]].into_iter().zip(labels) {
            if col.len() != n {
                return Err(fail(
                    name,
                    None,
                    format!("{label} has {} samples, t has {n}", col.len()),
                ));
            }
        }
        if n < MIN_SAMPLES {
            return Err(fail(
                name,
                None,
                format!("{n} samples; too short to identify (at least {MIN_SAMPLES})"),
            ));
        }
        for k in 0..n {
            if !t[k].is_finite() {
                return Err(fail(name, Some(row(k)), "t is not finite"));
            }
            for (col, label) in [&u[0], &u[1], &y[0], &y[1]].into_iter().zip(labels) {
                if !col[k].is_finite() {
                    return Err(fail(name, Some(row(k)), format!("{label} is not finite")));
                }
            }
            for (i, label) in ["u1", "u2"].into_iter().enumerate() {
                if u[i][k].abs() > u_max * (1.0 + 1e-9) {
                    return Err(fail(
                        name,
                        Some(row(k)),
                        format!("{label} = {} is outside ±u_max = ±{u_max} MU", u[i][k]),
                    ));
                }
            }
        }
        let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
        if dt.is_nan() || dt <= 0.0 {
            return Err(fail(name, None, "time does not increase"));
        }
        for k in 1..n {
            let step = t[k] - t[k - 1];
            if step <= 0.0 {
                return Err(fail(name, Some(row(k)), "time does not increase"));
            }
            if (step - dt).abs() > TIME_TOLERANCE * dt {
                return Err(fail(
                    name,
                    Some(row(k)),
                    format!("irregular time step {step} s (the log's mean step is {dt} s)"),
                ));
            }
        }
        let moves = |v: &[f64]| v.iter().any(|&x| (x - v[0]).abs() > 1e-6);
        if !moves(&u[0]) && !moves(&u[1]) {
            return Err(fail(
                name,
                None,
                "no excitation: both commands are constant",
            ));
        }
        Ok(Self {
            name: name.to_string(),
            dt,
            t0: t[0],
            u,
            y,
        })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.y[0].len()
    }

    /// Whether it has no samples (never, once built).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
