//! Shared closed-loop harness for the integration tests: the `nominal` scenario of ce150-sim
//! (smoothed steps over both ranges) and its per-step metrics, worst step first.
#![allow(dead_code)]

use ce150_core::Preset;
pub use ce150_sim::Trace;
pub use ce150_sim::metrics::StepMetrics;

pub use ce150_core::DEG;

/// The `nominal` scenario.
pub fn nominal() -> ce150_sim::Scenario {
    ce150_sim::builtin("nominal").expect("built-in")
}

/// Raw references of `nominal` at time `t`, rad.
pub fn reference_at(t: f64) -> [f64; 2] {
    nominal().reference_at(t)
}

/// `nominal` run with preset `p`.
pub fn run_preset(p: Preset) -> Trace {
    ce150_sim::simulate(&nominal(), Some(p)).expect("valid preset")
}

/// Metrics of every step of `nominal` on axis `axis`.
pub fn step_metrics(tr: &Trace, axis: usize) -> Vec<StepMetrics> {
    let sc = nominal();
    ce150_sim::metrics::steps(tr, &sc.reference[axis], axis, sc.duration)
}

/// Worst case over steps of each figure.
pub fn worst(ms: &[StepMetrics]) -> StepMetrics {
    ms.iter().fold(StepMetrics::default(), |a, m| StepMetrics {
        t0: 0.0,
        overshoot: a.overshoot.max(m.overshoot),
        settling: a.settling.max(m.settling),
        sse_mean: a.sse_mean.max(m.sse_mean),
        sse_max: a.sse_max.max(m.sse_max),
    })
}

// The core's closed-loop harness, shared rather than written again.
#[path = "../../crates/ce150-core/tests/common/mod.rs"]
mod core_common;
pub use core_common::hover_loop;
