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
