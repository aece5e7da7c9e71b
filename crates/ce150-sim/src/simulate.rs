//! Runs a scenario: the plant (f64, with the scenario's deviations) against a controller built
//! from the nominal parameters, and records every signal.

use ce150_core::plant::{PHI, PHI_DOT, PSI, PSI_DOT, W1, W2};
use ce150_core::{ClosedLoop, ConfigError, Controller, ControllerConfig, Params, Plant, Preset};

use crate::rng::Rng;
use crate::scenario::{Deviation, Initial, Scenario};

/// Every recorded signal, one entry per controller sample.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    /// Time at the sample, s.
    pub t: Vec<f64>,
    /// True (ψ, φ), rad.
    pub q: [Vec<f64>; 2],
    /// True (ψ̇, φ̇), rad/s.
    pub qd: [Vec<f64>; 2],
    /// Rotor speeds (ω₁, ω₂), MU.
    pub w: [Vec<f64>; 2],
    /// Measured (ψ, φ), rad.
    pub measured: [Vec<f64>; 2],
    /// Raw references, rad.
    pub r: [Vec<f64>; 2],
    /// Smoothed references, rad.
    pub q_ref: [Vec<f64>; 2],
    /// Commands (u₁, u₂), MU.
    pub u: [Vec<f64>; 2],
    /// Command saturated.
    pub saturated: [Vec<bool>; 2],
    /// Sliding variables σ, rad/s.
    pub sigma: [Vec<f64>; 2],
    /// Disturbance estimates, rad/s².
    pub disturbance_estimate: [Vec<f64>; 2],
    /// Velocity estimates, rad/s.
    pub velocity_estimate: [Vec<f64>; 2],
    /// Disturbance applied to the plant, rad/s².
    pub disturbance: [Vec<f64>; 2],
    /// Measurement rejected by the fault policy.
    pub fault: Vec<bool>,
}

/// The plant's parameters in a scenario: nominal, deviated, plus unmodelled friction.
pub fn plant_params(sc: &Scenario, nominal: &Params) -> Params {
    let mut p = match sc.deviation {
        Deviation::None => *nominal,
        Deviation::Uniform { fraction, seed } => {
            let mut rng = Rng::new(seed);
            let rel: [f64; 17] = std::array::from_fn(|_| rng.range(-fraction, fraction));
            nominal.scaled(&rel)
        }
    };
    p.c_psi += sc.coulomb[0];
    p.c_phi += sc.coulomb[1];
    p
}

/// Runs `sc` with `preset` (the scenario's own if `None`) on the published nominal parameters.
pub fn simulate(sc: &Scenario, preset: Option<Preset>) -> Result<Trace, ConfigError> {
    let nominal = Params::default();
    let cfg = ControllerConfig::preset(preset.unwrap_or(sc.preset), &nominal);
    simulate_with(sc, &nominal, &cfg)
}

/// Runs `sc` with an explicit controller configuration.
pub fn simulate_with(
    sc: &Scenario,
    nominal: &Params,
    cfg: &ControllerConfig,
) -> Result<Trace, ConfigError> {
    let pp = plant_params(sc, nominal);
    let plant = Plant::<f64>::new(pp)?;
    let ctl = Controller::<f64>::new(cfg, sc.dt)?;
    let lp = ClosedLoop::new(plant, ctl, sc.dt, sc.substeps, sc.delay)?;
    let (x0, u0) = match sc.initial {
        Initial::Rest { phi } => (plant.resting_state(phi), [0.0, 0.0]),
        Initial::Trimmed { psi, phi } => {
            let (u1, u2) = pp.trim(psi);
            (plant.trimmed_state(psi, phi), [u1, u2])
        }
    };
    let mut s = lp.start(x0, u0);
    let n = (sc.duration / sc.dt).round() as usize;
    let mut tr = Trace::default();
    let mut noise = Rng::new(sc.sensor.seed);
    let (qz, sd) = (sc.sensor.quantization, sc.sensor.noise_std);
    for k in 0..n {
        let t = k as f64 * sc.dt;
        let r = sc.reference_at(t);
        let x = s.plant;
        let mut measured = [0.0; 2];
        let out = lp.step(
            &mut s,
            r,
            |q| {
                for i in 0..2 {
                    let mut y = q[i];
                    if qz > 0.0 {
                        y = (y / qz).round() * qz;
                    }
                    if sd > 0.0 {
                        y += sd * noise.normal();
                    }
                    measured[i] = y;
                }
                measured
            },
            |t| sc.disturbance_at(t),
        );
        // Recorded: the state this sample measured, before the plant step.
        tr.t.push(t);
        tr.fault.push(out.fault);
        let d = sc.disturbance_at(t);
        for i in 0..2 {
            let a = &out.axes[i];
            tr.measured[i].push(measured[i]);
            tr.r[i].push(r[i]);
            tr.q_ref[i].push(a.q_ref);
            tr.u[i].push(out.u[i]);
            tr.saturated[i].push(a.saturated);
            tr.sigma[i].push(a.sigma);
            tr.disturbance_estimate[i].push(a.disturbance);
            tr.velocity_estimate[i].push(a.velocity);
            tr.disturbance[i].push(d[i]);
        }
        tr.q[0].push(x[PSI]);
        tr.q[1].push(x[PHI]);
        tr.qd[0].push(x[PSI_DOT]);
        tr.qd[1].push(x[PHI_DOT]);
        tr.w[0].push(x[W1]);
        tr.w[1].push(x[W2]);
    }
    Ok(tr)
}
