//! Text tables of metrics.

use std::fmt::Write;

use crate::metrics::AxisMetrics;

const DEG: f64 = std::f64::consts::PI / 180.0;

/// Column headings of [`row`].
pub const HEADER: [&str; 12] = [
    "preset",
    "axis",
    "IAE [°s]",
    "ISE [°²s]",
    "ITAE [°s²]",
    "OS [%]",
    "Ts2% [s]",
    "SSE mean [°]",
    "SSE max [°]",
    "TV [MU]",
    "chatter [MU]",
    "sat [s]",
];

/// One row of the table, angles in degrees.
pub fn row(preset: &str, axis: &str, m: &AxisMetrics) -> [String; 12] {
    [
        preset.into(),
        axis.into(),
        format!("{:.3}", m.iae / DEG),
        format!("{:.3}", m.ise / (DEG * DEG)),
        format!("{:.2}", m.itae / DEG),
        format!("{:.1}", m.overshoot),
        format!("{:.2}", m.settling),
        format!("{:.4}", m.sse_mean / DEG),
        format!("{:.4}", m.sse_max / DEG),
        format!("{:.2}", m.total_variation),
        format!("{:.4}", m.chatter_rms),
        format!("{:.2}", m.saturated_time),
    ]
}

/// A Markdown table (also readable as plain text).
pub fn markdown(rows: &[[String; 12]]) -> String {
    let mut w = [0usize; 12];
    for (i, h) in HEADER.iter().enumerate() {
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
    out.push_str(&line(&mut HEADER.iter().map(|s| s.to_string())));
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
pub fn csv(rows: &[[String; 12]]) -> String {
    csv_with(&HEADER.map(String::from), rows)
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
pub fn rows(preset: &str, m: &[AxisMetrics; 2]) -> Vec<[String; 12]> {
    vec![
        row(preset, "elevation", &m[0]),
        row(preset, "azimuth", &m[1]),
    ]
}

/// Selects one metric of an axis.
type Pick = fn(&AxisMetrics) -> f64;

/// A sweep's distributions, one line per axis and metric, in the units of [`HEADER`].
pub fn sweep_markdown(r: &crate::sweep::SweepResult) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "| axis | metric | median | p95 | worst |");
    let _ = writeln!(out, "| --- | --- | --- | --- | --- |");
    let picks: [(&str, f64, Pick); 10] = [
        ("IAE [°s]", DEG, |m| m.iae),
        ("ISE [°²s]", DEG * DEG, |m| m.ise),
        ("ITAE [°s²]", DEG, |m| m.itae),
        ("OS [%]", 1.0, |m| m.overshoot),
        ("Ts2% [s]", 1.0, |m| m.settling),
        ("SSE mean [°]", DEG, |m| m.sse_mean),
        ("SSE max [°]", DEG, |m| m.sse_max),
        ("TV [MU]", 1.0, |m| m.total_variation),
        ("chatter [MU]", 1.0, |m| m.chatter_rms),
        ("sat [s]", 1.0, |m| m.saturated_time),
    ];
    for (axis, name) in ["elevation", "azimuth"].iter().enumerate() {
        for (label, scale, pick) in picks {
            let d = r.distribution(axis, pick);
            let _ = writeln!(
                out,
                "| {name} | {label} | {:.4} | {:.4} | {:.4} |",
                d.median / scale,
                d.p95 / scale,
                d.worst / scale
            );
        }
    }
    out
}
