//! The identification's printed report and its parameter file: every field of
//! [`Params::FIELDS`] as `name = value`, loadable by a scenario as the controller's model
//! (`[controller] model = "FILE"`) or as the plant (`[plant] params = "FILE"`).

use std::fmt::Write as _;

use ce150_core::Params;

use super::Identification;
use super::stats::FIT_CHANNELS;

/// The report: estimates with standard errors and intervals, fixed parameters, fits, warnings.
pub fn text(id: &Identification, validation: &[(String, [f64; 2])]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "identified {} parameters from {} segments of {} s ({} iterations, residual {:.3e} rad)",
        id.estimates.len(),
        id.segments,
        id.segment,
        id.iterations,
        id.sigma
    );
    let _ = writeln!(
        s,
        "| parameter | estimate | std. error | 95 % interval | unit |\n| --- | ---: | ---: | --- | --- |"
    );
    for e in &id.estimates {
        let flag = if e.determined {
            ""
        } else {
            " (not determined)"
        };
        let _ = writeln!(
            s,
            "| {}{flag} | {:.6e} | {:.2e} | {:.6e} .. {:.6e} | {} |",
            e.name, e.value, e.stderr, e.interval.0, e.interval.1, e.unit
        );
    }
    for (n, v) in &id.fixed {
        let _ = writeln!(s, "| {n} (fixed) | {v:.6e} | | | {} |", unit(n));
    }
    for (kind, fits) in [("fit", &id.fit), ("validation", &validation.to_vec())] {
        for (name, f) in fits {
            let _ = writeln!(
                s,
                "{kind} {}: {} {:.2} %, {} {:.2} %",
                crate::file::one_line(name),
                FIT_CHANNELS[0],
                f[0],
                FIT_CHANNELS[1],
                f[1]
            );
        }
    }
    for w in &id.warnings {
        let _ = writeln!(s, "warning: {w}");
    }
    s
}

fn unit(name: &str) -> &'static str {
    Params::field(name).map_or("", |f| f.unit)
}

/// The parameter file: a comment saying where it came from and how to use it, then every
/// field, each estimate with its standard error and interval as a comment.
pub fn toml(id: &Identification, logs: &[String]) -> String {
    let mut s = String::new();
    // Log names are the user's paths: one line each, so a newline cannot end the comment.
    let names: Vec<_> = logs.iter().map(|l| crate::file::one_line(l)).collect();
    let _ = writeln!(
        s,
        "# CE150 parameters identified from: {}",
        names.join(", ")
    );
    s.push_str(
        "# As the controller's model:  [controller] model = \"THIS FILE\"\n\
         # As the plant's parameters:   [plant] params = \"THIS FILE\"\n",
    );
    for f in &Params::FIELDS {
        let v = (f.get)(&id.params);
        let note = match id.estimates.iter().find(|e| e.name == f.name) {
            Some(e) => format!(
                "# ± {:.2e} (95 %: {:.6e} .. {:.6e}){} {}",
                e.stderr,
                e.interval.0,
                e.interval.1,
                if e.determined { "" } else { " not determined;" },
                f.unit
            ),
            None => format!("# fixed, {}", f.unit),
        };
        let _ = writeln!(s, "{} = {v:?}  {note}", f.name);
    }
    s
}
