//! Shared closed-loop harness for the integration tests: the `nominal` scenario of ce150-sim
//! (smoothed steps over both ranges) and its per-step metrics, worst step first.
#![allow(dead_code)]

use ce150_core::Preset;
pub use ce150_sim::Trace;
pub use ce150_sim::metrics::StepMetrics;

pub const DEG: f64 = std::f64::consts::PI / 180.0;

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

/// A 1 kHz loop of `plant_params` (f64) and `cfg` (stepping in `S`), started at rest hovering at
/// ψ = φ = 0 with the motors at the plant's trim.
pub fn hover_loop<S: ce150_core::Scalar>(
    plant_params: ce150_core::Params,
    cfg: &ce150_core::ControllerConfig,
) -> (
    ce150_core::ClosedLoop<f64, S>,
    ce150_core::LoopState<f64, S>,
) {
    let dt = 1e-3;
    let plant = ce150_core::Plant::<f64>::new(plant_params).unwrap();
    let ctl = ce150_core::Controller::<S>::new(cfg, dt).unwrap();
    let lp = ce150_core::ClosedLoop::new(plant, ctl, dt, 1, false).unwrap();
    let (u1, u2) = plant_params.trim(0.0);
    let s = lp.start(plant.trimmed_state(0.0, 0.0), [u1, u2]);
    (lp, s)
}
