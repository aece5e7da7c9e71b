//! Tracking and control-effort metrics of a trace, per axis.

use crate::scenario::{Program, Scenario, Step};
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

/// The metrics of one axis computed online, one sample at a time, so a run of any length needs
/// no trace: [`axis`] and [`steps`] feed a recorded trace through it, a streamed run feeds it as
/// it goes. Same operations in the same order either way, so the same numbers, bit for bit.
#[derive(Clone, Debug)]
pub struct AxisAccumulator {
    dt: f64,
    /// Pole of the chattering high-pass's low-pass at [`CHATTER_CORNER_HZ`].
    pole: f64,
    m: AxisMetrics,
    previous_u: Option<f64>,
    low_pass: f64,
    chatter_sum: f64,
    n: usize,
    first_q: Option<f64>,
    holds: Vec<Step>,
    steps: Vec<StepAccumulator>,
    current: usize,
}

/// One hold's running figures.
#[derive(Clone, Copy, Debug)]
struct StepAccumulator {
    m: StepMetrics,
    /// Step height, rad (known at the hold's first sample).
    height: Option<f64>,
    last_out: f64,
    sum: f64,
    count: usize,
}

impl AxisAccumulator {
    /// For the holds of `program` over a run of `duration` s sampled every `dt` s.
    pub fn new(program: &Program, dt: f64, duration: f64) -> Self {
        let holds = program.holds(duration);
        let steps = holds
            .iter()
            .map(|h| StepAccumulator {
                m: StepMetrics {
                    t0: h.t0,
                    ..StepMetrics::default()
                },
                height: None,
                last_out: h.t0,
                sum: 0.0,
                count: 0,
            })
            .collect();
        Self {
            dt,
            pole: libm::exp(-2.0 * std::f64::consts::PI * CHATTER_CORNER_HZ * dt),
            m: AxisMetrics::default(),
            previous_u: None,
            low_pass: 0.0,
            chatter_sum: 0.0,
            n: 0,
            first_q: None,
            holds,
            steps,
            current: 0,
        }
    }

    /// The hold's height: from the level before it (the first hold: from the run's first
    /// value) to its level.
    fn height(&self, k: usize) -> f64 {
        let h = &self.holds[k];
        let from = h.from.unwrap_or_else(|| self.first_q.unwrap_or(h.to));
        h.to - from
    }

    /// One sample at time `t`: angle `q` and raw reference `r` (rad), command `u` (MU),
    /// whether it was limited. Samples come in time order.
    pub fn push(&mut self, t: f64, q: f64, r: f64, u: f64, saturated: bool) {
        let dt = self.dt;
        let e = q - r;
        self.m.iae += e.abs() * dt;
        self.m.ise += e * e * dt;
        self.m.itae += t * e.abs() * dt;
        if saturated {
            self.m.saturated_time += dt;
        }
        if let Some(p) = self.previous_u {
            self.m.total_variation += (u - p).abs();
        }
        self.previous_u = Some(u);
        // First-order low-pass at the corner; the residual is the chattering.
        if self.n == 0 {
            self.low_pass = u;
            self.first_q = Some(q);
        }
        self.low_pass = self.pole * self.low_pass + (1.0 - self.pole) * u;
        self.chatter_sum += (u - self.low_pass) * (u - self.low_pass);
        self.n += 1;
        // Holds are sorted and do not overlap: the sample belongs to the current one, if any.
        while self.current < self.holds.len() && t >= self.holds[self.current].t1 {
            self.current += 1;
        }
        let k = self.current;
        if k >= self.holds.len() || t < self.holds[k].t0 {
            return;
        }
        let (to, t1) = (self.holds[k].to, self.holds[k].t1);
        let h = match self.steps[k].height {
            Some(h) => h,
            None => {
                let h = self.height(k);
                self.steps[k].height = Some(h);
                h
            }
        };
        let st = &mut self.steps[k];
        let e = q - to;
        if h.abs() > 1e-9 {
            st.m.overshoot = st.m.overshoot.max(e * h.signum() / h.abs());
            if e.abs() > 0.02 * h.abs() {
                st.last_out = t;
            }
        }
        if t >= t1 - STEADY_WINDOW {
            st.sum += e.abs();
            st.count += 1;
            st.m.sse_max = st.m.sse_max.max(e.abs());
        }
    }

    /// Each hold's figures.
    pub fn steps(&self) -> Vec<StepMetrics> {
        (0..self.steps.len())
            .map(|k| {
                let st = &self.steps[k];
                let h = st.height.unwrap_or_else(|| self.height(k));
                let mut m = st.m;
                m.settling = if h.abs() > 1e-9 {
                    st.last_out - m.t0
                } else {
                    0.0
                };
                m.sse_mean = if st.count > 0 {
                    st.sum / st.count as f64
                } else {
                    0.0
                };
                m
            })
            .collect()
    }

    /// The axis's metrics over the samples so far.
    pub fn finish(&self) -> AxisMetrics {
        let mut m = self.m;
        m.chatter_rms = if self.n == 0 {
            0.0
        } else {
            (self.chatter_sum / self.n as f64).sqrt()
        };
        for s in self.steps() {
            m.overshoot = m.overshoot.max(100.0 * s.overshoot);
            m.settling = m.settling.max(s.settling);
            m.sse_mean = m.sse_mean.max(s.sse_mean);
            m.sse_max = m.sse_max.max(s.sse_max);
        }
        m
    }
}

/// Both axes' accumulators for a run of `sc`.
pub fn accumulators(sc: &Scenario) -> [AxisAccumulator; 2] {
    [0, 1].map(|a| AxisAccumulator::new(&sc.reference[a], sc.dt, sc.duration))
}

/// Feeds one sample to both axes' accumulators.
pub fn push(acc: &mut [AxisAccumulator; 2], s: &crate::trace::Sample) {
    for (a, m) in acc.iter_mut().enumerate() {
        m.push(s.t, s.q[a], s.r[a], s.u[a], s.saturated[a]);
    }
}

fn fed(tr: &Trace, program: &Program, axis: usize, dt: f64, duration: f64) -> AxisAccumulator {
    let mut acc = AxisAccumulator::new(program, dt, duration);
    for i in 0..tr.t.len() {
        acc.push(
            tr.t[i],
            tr.q[axis][i],
            tr.r[axis][i],
            tr.u[axis][i],
            tr.saturated[axis][i],
        );
    }
    acc
}

/// Metrics of each hold of `program` on axis `axis` (holds of zero height get overshoot and
/// settling 0; the first hold steps from the trace's first value).
pub fn steps(tr: &Trace, program: &Program, axis: usize, duration: f64) -> Vec<StepMetrics> {
    // dt matters only to the integrals, which `steps` does not report.
    fed(tr, program, axis, 1.0, duration).steps()
}

/// Metrics of axis `axis` (0 = elevation, 1 = azimuth) of a trace sampled every `dt` s.
pub fn axis(tr: &Trace, program: &Program, axis: usize, dt: f64, duration: f64) -> AxisMetrics {
    fed(tr, program, axis, dt, duration).finish()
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
