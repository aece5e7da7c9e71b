//! Text tables of metrics.

use std::fmt::Write;

use crate::metrics::{AxisMetrics, METRICS};
use crate::trace::AXES;

/// Columns of a run table: preset, axis, then every metric.
pub const COLUMNS: usize = 2 + METRICS.len();

/// A row of a run table.
pub type Row = [String; COLUMNS];

/// Column headings of [`row`].
pub fn header() -> Row {
    std::array::from_fn(|i| match i {
        0 => "preset".to_string(),
        1 => "axis".to_string(),
        i => METRICS[i - 2].label.to_string(),
    })
}

/// One row of the table, in the displayed units of [`METRICS`].
pub fn row(preset: &str, axis: &str, m: &AxisMetrics) -> Row {
    std::array::from_fn(|i| match i {
        0 => preset.to_string(),
        1 => axis.to_string(),
        i => {
            let d = &METRICS[i - 2];
            format!("{:.*}", d.decimals, (d.get)(m) / d.scale)
        }
    })
}

/// A Markdown table (also readable as plain text).
pub fn markdown(rows: &[Row]) -> String {
    let head = header();
    let mut w = [0usize; COLUMNS];
    for (i, h) in head.iter().enumerate() {
        w[i] = h.chars().count();
    }
    for r in rows {
        for (i, c) in r.iter().enumerate() {
            w[i] = w[i].max(c.chars().count());
        }
    }
    let mut out = String::new();
    let line = |cells: &mut dyn Iterator<Item = String>| {
        let mut s = String::from("|");
        for (i, c) in cells.enumerate() {
            let pad = w[i] - c.chars().count();
            let _ = write!(s, " {c}{} |", " ".repeat(pad));
        }
        s
    };
    out.push_str(&line(&mut head.iter().cloned()));
    out.push('\n');
    out.push_str(&line(&mut w.iter().map(|&n| "-".repeat(n))));
    out.push('\n');
    for r in rows {
        out.push_str(&line(&mut r.iter().cloned()));
        out.push('\n');
    }
    out
}

fn csv_cell(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// A CSV table with a header line, the same columns as [`markdown`].
pub fn csv(rows: &[Row]) -> String {
    csv_with(&header(), rows)
}

/// A CSV table of any width.
pub fn csv_with<const N: usize>(header: &[String; N], rows: &[[String; N]]) -> String {
    let mut out = String::new();
    for r in std::iter::once(header).chain(rows) {
        let cells: Vec<String> = r.iter().map(|c| csv_cell(c)).collect();
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

/// The metrics of a run as `[preset, axis, …]` rows (one per axis).
pub fn rows(preset: &str, m: &[AxisMetrics; 2]) -> Vec<Row> {
    AXES.iter().zip(m).map(|(a, m)| row(preset, a, m)).collect()
}

/// A sweep's distributions, one line per axis and metric, in the units of [`header`].
pub fn sweep_markdown(r: &crate::sweep::SweepResult) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "| axis | metric | median | p95 | worst |");
    let _ = writeln!(out, "| --- | --- | --- | --- | --- |");
    for (axis, name) in AXES.iter().enumerate() {
        for m in &METRICS {
            let d = r.distribution(axis, m.get);
            let _ = writeln!(
                out,
                "| {name} | {} | {:.4} | {:.4} | {:.4} |",
                m.label,
                d.median / m.scale,
                d.p95 / m.scale,
                d.worst / m.scale
            );
        }
    }
    out
}
