//! Shared closed-loop harness for the integration tests: a step program and its metrics.
#![allow(dead_code)]

use ce150_core::{ClosedLoop, Controller, ControllerConfig, Params, Plant, Preset};

pub const DEG: f64 = std::f64::consts::PI / 180.0;

/// A step program: (start time s, ψ_ref deg, φ_ref deg), each held until the next.
pub const STEPS: [(f64, f64, f64); 6] = [
    (0.0, 0.0, 0.0),
    (1.0, 20.0, 60.0),
    (13.0, -25.0, -40.0),
    (25.0, 38.0, 100.0),
    (37.0, -35.0, -100.0),
    (49.0, 0.0, 0.0),
];
pub const DURATION: f64 = 61.0;

/// Metrics of one step on one axis.
#[derive(Clone, Copy, Debug, Default)]
pub struct StepMetrics {
    /// Overshoot past the target, as a fraction of the step height.
    pub overshoot: f64,
    /// Time after the step until |e| stays below 2 % of the step height, s.
    pub settling: f64,
    /// Mean |e| over the last 2 s of the step, rad.
    pub sse_mean: f64,
    /// Max |e| over the last 2 s of the step, rad.
    pub sse_max: f64,
}

pub struct Trace {
    pub t: Vec<f64>,
    pub q: [Vec<f64>; 2],
    pub r: [Vec<f64>; 2],
    pub u: [Vec<f64>; 2],
}

pub fn reference_at(t: f64) -> [f64; 2] {
    let mut r = [STEPS[0].1, STEPS[0].2];
    for s in STEPS {
        if t >= s.0 {
            r = [s.1, s.2];
        }
    }
    [r[0] * DEG, r[1] * DEG]
}

/// Runs `cfg` (nominal parameters `nominal`) against `plant_params` from hover at ψ = φ = 0.
pub fn run(cfg: &ControllerConfig, plant_params: Params, dist: impl Fn(f64) -> [f64; 2]) -> Trace {
    let dt = 1e-3;
    let plant = Plant::<f64>::new(plant_params).unwrap();
    let ctl = Controller::<f64>::new(cfg, dt).unwrap();
    let lp = ClosedLoop::new(plant, ctl, dt, 1, false).unwrap();
    let (u1, u2) = plant_params.trim(0.0);
    let mut s = lp.start(plant.trimmed_state(0.0, 0.0), [u1, u2]);
    let n = (DURATION / dt).round() as usize;
    let mut tr = Trace {
        t: vec![],
        q: [vec![], vec![]],
        r: [vec![], vec![]],
        u: [vec![], vec![]],
    };
    for _ in 0..n {
        let t = s.t;
        let r = reference_at(t);
        let out = lp.step(&mut s, r, |q| q, &dist);
        tr.t.push(t);
        for i in 0..2 {
            tr.q[i].push(s.plant[2 * i]);
            tr.r[i].push(r[i]);
            tr.u[i].push(out.u[i]);
        }
    }
    tr
}

pub fn run_preset(p: Preset) -> Trace {
    let nominal = Params::default();
    run(&ControllerConfig::preset(p, &nominal), nominal, |_| {
        [0.0, 0.0]
    })
}

/// Metrics of every step after the first, for axis `axis`.
pub fn step_metrics(tr: &Trace, axis: usize) -> Vec<StepMetrics> {
    let mut out = vec![];
    for k in 1..STEPS.len() {
        let t0 = STEPS[k].0;
        let t1 = if k + 1 < STEPS.len() {
            STEPS[k + 1].0
        } else {
            DURATION
        };
        let from = [STEPS[k - 1].1, STEPS[k - 1].2][axis] * DEG;
        let to = [STEPS[k].1, STEPS[k].2][axis] * DEG;
        let h = to - from;
        let mut m = StepMetrics::default();
        let mut last_out = t0;
        let (mut sum, mut cnt) = (0.0, 0usize);
        for (i, &t) in tr.t.iter().enumerate() {
            if t < t0 || t >= t1 {
                continue;
            }
            let q = tr.q[axis][i];
            let e = q - to;
            if h.abs() > 0.0 {
                m.overshoot = m.overshoot.max(e * h.signum() / h.abs());
                if e.abs() > 0.02 * h.abs() {
                    last_out = t;
                }
            }
            if t >= t1 - 2.0 {
                sum += e.abs();
                cnt += 1;
                m.sse_max = m.sse_max.max(e.abs());
            }
        }
        m.settling = last_out - t0;
        m.sse_mean = sum / cnt.max(1) as f64;
        out.push(m);
    }
    out
}

/// Worst case over steps: (max overshoot, max settling, max sse_mean, max sse_max).
pub fn worst(ms: &[StepMetrics]) -> StepMetrics {
    ms.iter().fold(StepMetrics::default(), |a, m| StepMetrics {
        overshoot: a.overshoot.max(m.overshoot),
        settling: a.settling.max(m.settling),
        sse_mean: a.sse_mean.max(m.sse_mean),
        sse_max: a.sse_max.max(m.sse_max),
    })
}
