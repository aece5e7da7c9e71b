//! Multiple shooting: the logs cut into segments, each simulated from its own estimated initial
//! (ψ, ψ̇, φ, φ̇) with the core's plant and RK4; the motor and reaction-torque states follow from
//! the logged commands through the lags being fitted, from rest at the log's first command.
//!
//! The elevation is open-loop unstable above the horizontal (+1.9 s⁻¹ at +30°), so a simulation
//! of a whole log from its first sample diverges from the measurement whatever the parameters;
//! over a segment of a second or two the error grows at most a few times, and the fit stays well
//! posed.

use ce150_core::plant::{PHI, PHI_DOT, PSI, PSI_DOT, W1, W2, X1, X2, XR};
use ce150_core::rk4::rk4_step;
use ce150_core::{Params, Plant, PlantState};
use nalgebra::SVector;

use super::input::IdLog;

/// Initial-state unknowns per segment: ψ (rad), ψ̇ (rad/s), φ (rad), φ̇ (rad/s).
pub const SEGMENT_STATES: usize = 4;

/// The motor and reaction-torque states (x₁, ω₁, x₂, ω₂, x_r), MU.
pub type MotorState = [f64; 5];

/// One stretch of one log, simulated from its own initial state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Segment {
    /// Which log (index into the logs fitted).
    pub log: usize,
    /// First sample.
    pub start: usize,
    /// Number of samples.
    pub len: usize,
}

/// Cuts each log, after its first `warmup` samples, into segments of `samples` samples; a
/// remainder shorter than half a segment joins the last one. The warm-up only runs the lags in:
/// the motor states are known from the commands only once the unknown state they started in
/// has decayed.
pub fn cut(logs: &[IdLog], warmup: usize, samples: usize) -> Vec<Segment> {
    let samples = samples.max(2);
    let mut out = Vec::new();
    for (log, l) in logs.iter().enumerate() {
        let first = out.len();
        let n = l.len().saturating_sub(warmup);
        let count = (n / samples).max(1);
        let rem = n.saturating_sub(count * samples);
        let own = n >= samples && rem >= samples / 2 && rem > 0;
        for s in 0..count {
            let start = s * samples;
            let len = if s + 1 == count && !own {
                n - start
            } else {
                samples.min(n - start)
            };
            out.push(Segment { log, start, len });
        }
        if own {
            out.push(Segment {
                log,
                start: count * samples,
                len: rem,
            });
        }
        for s in &mut out[first..] {
            s.start += warmup;
        }
    }
    out
}

/// The motor and reaction-torque states at every sample of `log` under parameters `p`: the
/// plant's own lag equations, integrated by the same RK4 at the log's step from the rest state
/// of the first command (the lags are linear and decoupled from the body, so this equals the
/// plant's own integration of them).
pub fn motor_states(p: &Params, log: &IdLog) -> Vec<MotorState> {
    let (i1, i2, ip) = (1.0 / p.t1, 1.0 / p.t2, 1.0 / p.t_p);
    let n = log.len();
    let mut out = Vec::with_capacity(n);
    let (u1, u2) = (log.u[0][0], log.u[1][0]);
    let mut x = SVector::<f64, 5>::from([u1, u1, u2, u2, u1]);
    for k in 0..n {
        out.push([x[0], x[1], x[2], x[3], x[4]]);
        let u = [log.u[0][k], log.u[1][k]];
        x = rk4_step(
            |_, s: &SVector<f64, 5>| {
                SVector::<f64, 5>::from([
                    (u[0] - s[0]) * i1,
                    (s[0] - s[1]) * i1,
                    (u[1] - s[2]) * i2,
                    (s[2] - s[3]) * i2,
                    (u[0] - s[4]) * ip,
                ])
            },
            0.0,
            &x,
            log.dt,
        );
    }
    out
}

/// A first guess of a segment's initial state from the measurements: the angles averaged over
/// the first samples, the rates from a least-squares line through the first 50 ms.
pub fn initial_guess(log: &IdLog, seg: &Segment) -> [f64; SEGMENT_STATES] {
    let m = ((0.05 / log.dt) as usize).clamp(3, seg.len);
    let line = |y: &[f64]| {
        let w = &y[seg.start..seg.start + m];
        let tm = (m as f64 - 1.0) / 2.0;
        let ym = w.iter().sum::<f64>() / m as f64;
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for (i, v) in w.iter().enumerate() {
            let dx = i as f64 - tm;
            sxy += dx * (v - ym);
            sxx += dx * dx;
        }
        let slope = sxy / sxx;
        (ym - slope * tm, slope / log.dt)
    };
    let (psi, psi_dot) = line(&log.y[0]);
    let (phi, phi_dot) = line(&log.y[1]);
    [psi, psi_dot, phi, phi_dot]
}

/// Simulates segment `seg` of `log` from body state `x0` and motor state `motor`, writing the
/// simulated (ψ, φ) at each of its samples into `out` (interleaved, 2·len values). Inputs are
/// held over each sample (zero-order hold), as the simulator applies them.
pub fn simulate(
    plant: &Plant<f64>,
    log: &IdLog,
    seg: &Segment,
    x0: &[f64; SEGMENT_STATES],
    motor: &MotorState,
    out: &mut [f64],
) {
    let mut x = PlantState::<f64>::zeros();
    x[PSI] = x0[0];
    x[PSI_DOT] = x0[1];
    x[PHI] = x0[2];
    x[PHI_DOT] = x0[3];
    x[X1] = motor[0];
    x[W1] = motor[1];
    x[X2] = motor[2];
    x[W2] = motor[3];
    x[XR] = motor[4];
    for k in 0..seg.len {
        out[2 * k] = x[PSI];
        out[2 * k + 1] = x[PHI];
        let i = seg.start + k;
        if k + 1 < seg.len {
            plant.step(&mut x, [log.u[0][i], log.u[1][i]], [0.0, 0.0], log.dt);
        }
    }
}

/// The measured (ψ, φ) of a segment, interleaved as [`simulate`] writes them.
pub fn measured(log: &IdLog, seg: &Segment) -> Vec<f64> {
    (seg.start..seg.start + seg.len)
        .flat_map(|i| [log.y[0][i], log.y[1][i]])
        .collect()
}
