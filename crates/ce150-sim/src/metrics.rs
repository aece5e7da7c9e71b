//! Tracking and control-effort metrics of a trace, per axis.

use crate::scenario::{Program, Scenario};
use crate::trace::Trace;

/// Seconds at the end of each step over which the steady-state error is taken.
pub const STEADY_WINDOW: f64 = 2.0;
/// Corner of the high-pass that separates chattering from the command's useful part, Hz.
pub const CHATTER_CORNER_HZ: f64 = 10.0;

/// Metrics of one axis over a run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AxisMetrics {
    /// ∫|e| dt against the raw reference, rad·s.
    pub iae: f64,
    /// ∫e² dt, rad²·s.
    pub ise: f64,
    /// ∫t|e| dt, rad·s².
    pub itae: f64,
    /// Largest overshoot over the steps, % of the step height.
    pub overshoot: f64,
    /// Longest 2 % settling time over the steps, s (the step's length if never settled).
    pub settling: f64,
    /// Mean |e| over the last `STEADY_WINDOW` s of each step, worst step, rad.
    pub sse_mean: f64,
    /// Max |e| over those windows, rad.
    pub sse_max: f64,
    /// Total variation of the command Σ|Δu|, MU.
    pub total_variation: f64,
    /// RMS of the command above `CHATTER_CORNER_HZ`, MU.
    pub chatter_rms: f64,
    /// Time the command spent saturated, s.
    pub saturated_time: f64,
}

use ce150_core::DEG;

/// One metric: how logs, tables, CSV files and Python name, scale and print it.
#[derive(Clone, Copy, Debug)]
pub struct Metric {
    /// Name in logs, CSV files and Python (each prefixed by the axis where axes share a record).
    pub name: &'static str,
    /// SI unit of the value as stored.
    pub unit: &'static str,
    /// Column heading of the printed tables, with the displayed unit.
    pub label: &'static str,
    /// The stored value divided by this is the displayed one.
    pub scale: f64,
    /// Decimals in the printed run tables.
    pub decimals: usize,
    /// What it measures.
    pub description: &'static str,
    /// The value in an [`AxisMetrics`].
    pub get: fn(&AxisMetrics) -> f64,
    set: fn(&mut AxisMetrics, f64),
}

/// Sets metric `metric` of `m` to `v` (to rebuild metrics from a record that names them).
pub fn set(m: &mut AxisMetrics, metric: &Metric, v: f64) {
    (metric.set)(m, v);
}

macro_rules! metric {
    ($field:ident, $name:literal, $unit:literal, $label:literal, $scale:expr, $decimals:literal, $desc:literal) => {
        Metric {
            name: $name,
            unit: $unit,
            label: $label,
            scale: $scale,
            decimals: $decimals,
            description: $desc,
            get: |m| m.$field,
            set: |m, v| m.$field = v,
        }
    };
}

/// Every metric, in the order of tables, logs and CSV columns.
#[rustfmt::skip]
pub const METRICS: [Metric; 10] = [
    metric!(iae, "iae", "rad·s", "IAE [°s]", DEG, 3, "∫|e| dt against the raw reference"),
    metric!(ise, "ise", "rad²·s", "ISE [°²s]", DEG * DEG, 3, "∫e² dt"),
    metric!(itae, "itae", "rad·s²", "ITAE [°s²]", DEG, 2, "∫t|e| dt"),
    metric!(overshoot, "overshoot_percent", "%", "OS [%]", 1.0, 1, "largest overshoot over the steps, % of the step height"),
    metric!(settling, "settling_time", "s", "Ts2% [s]", 1.0, 2, "longest 2 % settling time over the steps"),
    metric!(sse_mean, "sse_mean", "rad", "SSE mean [°]", DEG, 4, "mean |e| over the last 2 s of each step, worst step"),
    metric!(sse_max, "sse_max", "rad", "SSE max [°]", DEG, 4, "max |e| over the last 2 s of each step"),
    metric!(total_variation, "total_variation", "MU", "TV [MU]", 1.0, 2, "total variation of the command Σ|Δu|"),
    metric!(chatter_rms, "chatter_rms", "MU", "chatter [MU]", 1.0, 4, "RMS of the command above 10 Hz"),
    metric!(saturated_time, "saturated_time", "s", "sat [s]", 1.0, 2, "time the command spent saturated"),
];

impl AxisMetrics {
    /// The values of [`METRICS`], in order, SI units.
    pub fn values(&self) -> [f64; METRICS.len()] {
        METRICS.map(|m| (m.get)(self))
    }

    /// True if every metric is finite.
    pub fn is_finite(&self) -> bool {
        self.values().iter().all(|v| v.is_finite())
    }
}

/// The metrics of both axes of a run of `sc` (elevation, azimuth).
pub fn of_run(tr: &Trace, sc: &Scenario) -> [AxisMetrics; 2] {
    [0, 1].map(|a| axis(tr, &sc.reference[a], a, sc.dt, sc.duration))
}

/// Per-step figures.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepMetrics {
    /// Step start, s.
    pub t0: f64,
    /// Overshoot, fraction of the step height.
    pub overshoot: f64,
    /// 2 % settling time, s.
    pub settling: f64,
    /// Mean |e| over the last window, rad.
    pub sse_mean: f64,
    /// Max |e| over the last window, rad.
    pub sse_max: f64,
}

/// Metrics of each hold of `program` on axis `axis` (holds of zero height get overshoot and
/// settling 0; the first hold steps from the trace's first value).
pub fn steps(tr: &Trace, program: &Program, axis: usize, duration: f64) -> Vec<StepMetrics> {
    let mut out = Vec::new();
    for st in program.holds(duration) {
        let (t0, t1, to) = (st.t0, st.t1, st.to);
        let from = st
            .from
            .unwrap_or_else(|| tr.q[axis].first().copied().unwrap_or(to));
        let h = to - from;
        let mut m = StepMetrics {
            t0,
            ..StepMetrics::default()
        };
        let mut last_out = t0;
        let (mut sum, mut cnt) = (0.0, 0usize);
        // The trace's times are sorted: each hold reads only its own samples, so the metrics of
        // a program of many holds cost samples + holds, not their product.
        let first = tr.t.partition_point(|&t| t < t0);
        let end = tr.t.partition_point(|&t| t < t1);
        for i in first..end {
            let t = tr.t[i];
            let e = tr.q[axis][i] - to;
            if h.abs() > 1e-9 {
                m.overshoot = m.overshoot.max(e * h.signum() / h.abs());
                if e.abs() > 0.02 * h.abs() {
                    last_out = t;
                }
            }
            if t >= t1 - STEADY_WINDOW {
                sum += e.abs();
                cnt += 1;
                m.sse_max = m.sse_max.max(e.abs());
            }
        }
        m.settling = if h.abs() > 1e-9 { last_out - t0 } else { 0.0 };
        m.sse_mean = if cnt > 0 { sum / cnt as f64 } else { 0.0 };
        out.push(m);
    }
    out
}

/// Metrics of axis `axis` (0 = elevation, 1 = azimuth) of a trace sampled every `dt` s.
pub fn axis(tr: &Trace, program: &Program, axis: usize, dt: f64, duration: f64) -> AxisMetrics {
    let mut m = AxisMetrics::default();
    for i in 0..tr.t.len() {
        let e = tr.q[axis][i] - tr.r[axis][i];
        m.iae += e.abs() * dt;
        m.ise += e * e * dt;
        m.itae += tr.t[i] * e.abs() * dt;
        if tr.saturated[axis][i] {
            m.saturated_time += dt;
        }
    }
    let u = &tr.u[axis];
    m.total_variation = u.windows(2).map(|w| (w[1] - w[0]).abs()).sum();
    // First-order low-pass at the corner; the residual is the chattering.
    let a = libm::exp(-2.0 * std::f64::consts::PI * CHATTER_CORNER_HZ * dt);
    let mut lp = u.first().copied().unwrap_or(0.0);
    let mut acc = 0.0;
    for &v in u {
        lp = a * lp + (1.0 - a) * v;
        acc += (v - lp) * (v - lp);
    }
    m.chatter_rms = if u.is_empty() {
        0.0
    } else {
        (acc / u.len() as f64).sqrt()
    };
    for s in steps(tr, program, axis, duration) {
        m.overshoot = m.overshoot.max(100.0 * s.overshoot);
        m.settling = m.settling.max(s.settling);
        m.sse_mean = m.sse_mean.max(s.sse_mean);
        m.sse_max = m.sse_max.max(s.sse_max);
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hand-made trace: a first-order response q = 1 − e^{−t} to a unit step at t = 0.
    #[test]
    fn first_order_response_has_the_textbook_figures() {
        let dt = 1e-3;
        let n = 10_000;
        let mut tr = Trace::default();
        for k in 0..n {
            let t = k as f64 * dt;
            tr.t.push(t);
            tr.q[0].push(1.0 - (-t).exp());
            tr.r[0].push(1.0);
            tr.u[0].push(if k % 2 == 0 { 0.1 } else { -0.1 });
            tr.saturated[0].push(k < 500);
        }
        let prog = Program::steps(&[(0.0, 1.0)]);
        // Start the step from q = 0 (the trace's first value).
        let m = axis(&tr, &prog, 0, dt, 10.0);
        // IAE = ∫₀¹⁰ e^{−t} = 1 − e^{−10}; ISE = (1 − e^{−20})/2; ITAE = ∫ t e^{−t} ≈ 1 − 11e^{−10}.
        assert!((m.iae - (1.0 - (-10.0f64).exp())).abs() < 1e-3, "{}", m.iae);
        assert!((m.ise - 0.5).abs() < 1e-3, "{}", m.ise);
        assert!(
            (m.itae - (1.0 - 11.0 * (-10.0f64).exp())).abs() < 1e-3,
            "{}",
            m.itae
        );
        // 2 % settling of a first-order lag: t = ln 50 = 3.912 s; no overshoot.
        assert!((m.settling - 50f64.ln()).abs() < 2e-3, "{}", m.settling);
        assert_eq!(m.overshoot, 0.0);
        // Last 2 s: e from e^{−8} to e^{−10}.
        assert!((m.sse_max - (-8.0f64).exp()).abs() < 1e-6);
        assert!((m.saturated_time - 0.5).abs() < 1e-9);
        // ±0.1 alternating: Σ|Δu| = 0.2 (n − 1); nearly all of it above 10 Hz.
        assert!((m.total_variation - 0.2 * (n - 1) as f64).abs() < 1e-9);
        assert!((m.chatter_rms - 0.1).abs() < 0.01, "{}", m.chatter_rms);
    }
}
