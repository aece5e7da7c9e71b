//! Runs a scenario: the plant (f64, with the scenario's deviations) against a controller built
//! from the nominal parameters, and records every signal.

use std::sync::atomic::{AtomicBool, Ordering};

use ce150_core::plant::{PHI, PHI_DOT, PSI, PSI_DOT, W1, W2};
use ce150_core::{
    ClosedLoop, ConfigError, Controller, ControllerConfig, Params, Plant, Preset, Scalar,
};

use crate::gains::{self, NotInLaw};
use crate::rng::Rng;
use crate::scenario::{DisturbanceSignal, Initial, MemoDisturbance, Scenario};
use crate::validate::Invalid;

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

/// Why a run did not happen or did not finish.
#[derive(Clone, Debug, PartialEq)]
pub enum SimError {
    /// The scenario has a setting that cannot run.
    Scenario(Invalid),
    /// The controller (preset plus overrides) or the plant was rejected by the core.
    Config(ConfigError),
    /// A gain override names a gain the preset's law does not have (axis, what).
    Gain(usize, NotInLaw),
    /// The run was cancelled (Ctrl-C) after this many samples.
    Cancelled(usize),
}

impl std::fmt::Display for SimError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Scenario(e) => write!(f, "{e}"),
            Self::Config(e) => write!(f, "controller configuration: {e}"),
            Self::Gain(axis, e) => {
                write!(f, "controller.{}: {e}", ["elevation", "azimuth"][*axis])
            }
            Self::Cancelled(n) => write!(f, "cancelled after {n} samples"),
        }
    }
}

impl std::error::Error for SimError {}

impl From<ConfigError> for SimError {
    fn from(e: ConfigError) -> Self {
        Self::Config(e)
    }
}

impl From<Invalid> for SimError {
    fn from(e: Invalid) -> Self {
        Self::Scenario(e)
    }
}

/// The plant's parameters in a scenario: nominal, deviated, plus unmodelled friction.
pub fn plant_params(sc: &Scenario, nominal: &Params) -> Params {
    sc.plant_params(nominal)
}

/// The controller configuration a scenario runs with `preset` (its own if `None`): the preset on
/// the published nominal parameters, plus the scenario's gain overrides if the preset is its own.
pub fn controller_config(
    sc: &Scenario,
    preset: Option<Preset>,
) -> Result<ControllerConfig, SimError> {
    let p = preset.unwrap_or(sc.preset);
    let mut cfg = ControllerConfig::preset(p, &Params::default());
    if p == sc.preset {
        gains::apply(&mut cfg, &sc.gains).map_err(|(axis, e)| SimError::Gain(axis, e))?;
    }
    Ok(cfg)
}

/// Runs `sc` with `preset` (the scenario's own if `None`) on the published nominal parameters.
pub fn simulate(sc: &Scenario, preset: Option<Preset>) -> Result<Trace, SimError> {
    let cfg = controller_config(sc, preset)?;
    simulate_with(sc, &Params::default(), &cfg, None)
}

/// Runs `sc` with an explicit controller configuration, checking `cancel` (if given) every
/// 1000 samples.
pub fn simulate_with(
    sc: &Scenario,
    nominal: &Params,
    cfg: &ControllerConfig,
    cancel: Option<&AtomicBool>,
) -> Result<Trace, SimError> {
    simulate_in::<f64>(sc, nominal, cfg, cancel)
}

/// [`simulate_with`] with the controller computing in scalar `S` (f32, fixed point); the plant
/// stays f64.
pub fn simulate_in<S: Scalar>(
    sc: &Scenario,
    nominal: &Params,
    cfg: &ControllerConfig,
    cancel: Option<&AtomicBool>,
) -> Result<Trace, SimError> {
    sc.validate(nominal)?;
    let pp = sc.plant_params(nominal);
    let plant = Plant::<f64>::new(pp)?;
    let ctl = Controller::<S>::new(cfg, sc.dt)?;
    let lp = ClosedLoop::new(plant, ctl, sc.dt, sc.substeps, sc.delay)?;
    let (x0, u0) = match sc.initial {
        Initial::Rest { phi } => (plant.resting_state(phi), [0.0, 0.0]),
        Initial::Trimmed { psi, phi } => {
            let (u1, u2) = pp.trim(psi);
            (plant.trimmed_state(psi, phi), [u1, u2])
        }
    };
    let mut s = lp.start(x0, u0);
    let n = sc.samples();
    let mut tr = Trace::with_capacity(n);
    let mut noise = Rng::new(sc.sensor.seed);
    let (qz, sd) = (sc.sensor.quantization, sc.sensor.noise_std);
    let signal = DisturbanceSignal::new(sc);
    let dist = MemoDisturbance::new(&signal);
    for k in 0..n {
        if k % 1000 == 0 && cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            return Err(SimError::Cancelled(k));
        }
        let t = k as f64 * sc.dt;
        let r = sc.reference_at(t);
        let x = s.plant;
        // The loop's own clock, so the recorded disturbance is the one its first RK4 stage
        // used (and the memo answers without another evaluation).
        let t_loop = s.t;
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
            |t| dist.at(t),
        );
        // Recorded: the state this sample measured, before the plant step.
        tr.t.push(t);
        tr.fault.push(out.fault);
        let d = dist.at(t_loop);
        for i in 0..2 {
            let a = &out.axes[i];
            tr.measured[i].push(measured[i]);
            tr.r[i].push(r[i]);
            tr.q_ref[i].push(a.q_ref.to_f64());
            tr.u[i].push(out.u[i].to_f64());
            tr.saturated[i].push(a.saturated);
            tr.sigma[i].push(a.sigma.to_f64());
            tr.disturbance_estimate[i].push(a.disturbance.to_f64());
            tr.velocity_estimate[i].push(a.velocity.to_f64());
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

impl Trace {
    /// An empty trace with room for `n` samples.
    pub fn with_capacity(n: usize) -> Self {
        let v = || Vec::with_capacity(n);
        let two = || [Vec::with_capacity(n), Vec::with_capacity(n)];
        Self {
            t: v(),
            q: two(),
            qd: two(),
            w: two(),
            measured: two(),
            r: two(),
            q_ref: two(),
            u: two(),
            saturated: [Vec::with_capacity(n), Vec::with_capacity(n)],
            sigma: two(),
            disturbance_estimate: two(),
            velocity_estimate: two(),
            disturbance: two(),
            fault: Vec::with_capacity(n),
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True if there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}
