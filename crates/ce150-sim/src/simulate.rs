//! Runs a scenario: the plant (f64, with the scenario's deviations) against a controller built
//! from the nominal parameters, and records every signal.

use std::sync::atomic::{AtomicBool, Ordering};

use ce150_core::plant::{PHI, PHI_DOT, PSI, PSI_DOT, W1, W2};
use ce150_core::{
    ClosedLoop, ConfigError, Controller, ControllerConfig, Params, Plant, Preset, Scalar,
};

use crate::gains::{self, NotInLaw};
use crate::rng::Rng;
use crate::scenario::{DisturbanceSignal, FaultKind, Initial, MemoDisturbance, Scenario};
use crate::trace::{AXES, Sample, Trace};
use crate::validate::Invalid;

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
                write!(f, "controller.{}: {e}", AXES[*axis])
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

/// The controller configuration a scenario runs with `preset` (its own if `None`): the preset on
/// the published nominal parameters, plus the scenario's gain overrides if the preset is its own.
pub fn controller_config(
    sc: &Scenario,
    preset: Option<Preset>,
) -> Result<ControllerConfig, SimError> {
    let p = preset.unwrap_or(sc.preset);
    let mut cfg = ControllerConfig::preset(p, &sc.model_params(&Params::default()));
    if p == sc.preset {
        gains::apply(&mut cfg, &sc.gains).map_err(|(axis, e)| SimError::Gain(axis, e))?;
    }
    Ok(cfg)
}

/// The trace of `sc` run with `preset` (the scenario's own if `None`) on the published nominal
/// parameters, f64 throughout. [`crate::run()`] adds the metrics.
pub fn simulate(sc: &Scenario, preset: Option<Preset>) -> Result<Trace, SimError> {
    let cfg = controller_config(sc, preset)?;
    simulate_in::<f64>(sc, &Params::default(), &cfg, None)
}

/// Runs `sc` with an explicit controller configuration (built on `nominal`), the controller
/// computing in scalar `S` (f64, f32, fixed point) and the plant in f64; `cancel` (if given) is
/// checked every 1000 samples. The whole trace is kept: see [`simulate_each`] for runs of any
/// length.
pub fn simulate_in<S: Scalar>(
    sc: &Scenario,
    nominal: &Params,
    cfg: &ControllerConfig,
    cancel: Option<&AtomicBool>,
) -> Result<Trace, SimError> {
    sc.validate(nominal)?;
    let mut tr = Trace::with_capacity(sc.samples());
    simulate_each::<S, std::convert::Infallible>(sc, nominal, cfg, cancel, |s| {
        tr.push(s);
        Ok(())
    })
    .map_err(|e| match e {
        Stopped::Sim(e) => e,
        Stopped::Recorder(never) => match never {},
    })?;
    Ok(tr)
}

/// Why [`simulate_each`] stopped early.
#[derive(Debug)]
pub enum Stopped<E> {
    /// The scenario or configuration was rejected, or the run was cancelled.
    Sim(SimError),
    /// The recorder failed (a full disk, say).
    Recorder(E),
}

/// Runs `sc` as [`simulate_in`] does, handing each sample to `record` as it is made instead of
/// keeping them: memory stays the same whatever the duration.
pub fn simulate_each<S: Scalar, E>(
    sc: &Scenario,
    nominal: &Params,
    cfg: &ControllerConfig,
    cancel: Option<&AtomicBool>,
    mut record: impl FnMut(&Sample) -> Result<(), E>,
) -> Result<(), Stopped<E>> {
    sc.validate(nominal).map_err(|e| Stopped::Sim(e.into()))?;
    let pp = sc.plant_params(nominal);
    let plant = Plant::<f64>::new(pp).map_err(|e| Stopped::Sim(e.into()))?;
    let ctl = Controller::<S>::new(cfg, sc.dt).map_err(|e| Stopped::Sim(e.into()))?;
    let lp = ClosedLoop::new(plant, ctl, sc.dt, sc.substeps, sc.delay)
        .map_err(|e| Stopped::Sim(e.into()))?;
    let (x0, u0) = match sc.initial {
        Initial::Rest { phi } => (plant.resting_state(phi), [0.0, 0.0]),
        Initial::Trimmed { psi, phi } => {
            let (u1, u2) = pp.trim(psi);
            (plant.trimmed_state(psi, phi), [u1, u2])
        }
    };
    let mut s = lp.start(x0, u0);
    let n = sc.samples();
    let mut sensors = Sensors::new(sc);
    let faults = &sc.faults;
    let mut received = u0;
    let propellers = [pp.main_propeller(), pp.tail_propeller()];
    let signal = DisturbanceSignal::new(sc);
    let dist = MemoDisturbance::new(&signal);
    let mut references = [sc.reference[0].cursor(), sc.reference[1].cursor()];
    for k in 0..n {
        if k % 1000 == 0 && cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            return Err(Stopped::Sim(SimError::Cancelled(k)));
        }
        let t = k as f64 * sc.dt;
        let r = [references[0].at(t), references[1].at(t)];
        let x = s.plant;
        // The loop's own clock, so the recorded disturbance is the one its first RK4 stage
        // used (and the memo answers without another evaluation).
        let t_loop = s.t;
        let mut measured = [0.0; 2];
        let link_lost = faults
            .iter()
            .any(|f| f.kind == FaultKind::CommandLoss && f.active(t, 0));
        let out = lp.step_actuated(
            &mut s,
            r,
            |q| {
                measured = sensors.measure(t, q);
                measured
            },
            |t| dist.at(t),
            |u| {
                if link_lost {
                    received
                } else {
                    received = u;
                    u
                }
            },
        );
        // Recorded: the state this sample measured, before the plant step.
        let a = &out.axes;
        let sample = Sample {
            t,
            q: [x[PSI], x[PHI]],
            qd: [x[PSI_DOT], x[PHI_DOT]],
            w: [x[W1], x[W2]],
            torque: [propellers[0].torque(x[W1]), propellers[1].torque(x[W2])],
            measured,
            r,
            q_ref: [a[0].q_ref.to_f64(), a[1].q_ref.to_f64()],
            u: [out.u[0].to_f64(), out.u[1].to_f64()],
            saturated: [a[0].saturated, a[1].saturated],
            sigma: [a[0].sigma.to_f64(), a[1].sigma.to_f64()],
            disturbance_estimate: [a[0].disturbance.to_f64(), a[1].disturbance.to_f64()],
            velocity_estimate: [a[0].velocity.to_f64(), a[1].velocity.to_f64()],
            disturbance: dist.at(t_loop),
            fault: out.fault,
        };
        record(&sample).map_err(Stopped::Recorder)?;
    }
    Ok(())
}

/// What the sensors report: the true (elevation, azimuth) quantised, with noise, and with the
/// scenario's sensor faults (a NaN reading, a stuck one). The same draws in the same order
/// wherever a run is made (in process or with the controller on a target).
pub struct Sensors {
    faults: Vec<crate::scenario::SensorFault>,
    noise: Rng,
    quantization: f64,
    noise_std: f64,
    /// The last measurement a stuck sensor repeats.
    held: [f64; 2],
}

impl Sensors {
    /// The sensors of `sc`.
    pub fn new(sc: &Scenario) -> Self {
        Self {
            faults: sc.faults.clone(),
            noise: Rng::new(sc.sensor.seed),
            quantization: sc.sensor.quantization,
            noise_std: sc.sensor.noise_std,
            held: [f64::NAN; 2],
        }
    }

    /// Back to the start of a run, the noise stream reseeded with `seed` if given (otherwise it
    /// goes on).
    pub fn restart(&mut self, seed: Option<u64>) {
        if let Some(s) = seed {
            self.noise = Rng::new(s);
        }
        self.held = [f64::NAN; 2];
    }

    /// The measurement at time `t` (s) of the true angles `q` (rad).
    pub fn measure(&mut self, t: f64, q: [f64; 2]) -> [f64; 2] {
        let (qz, sd) = (self.quantization, self.noise_std);
        let mut measured = [0.0; 2];
        for i in 0..2 {
            let mut y = q[i];
            if qz > 0.0 {
                y = (y / qz).round() * qz;
            }
            if sd > 0.0 {
                y += sd * self.noise.normal();
            }
            for f in self.faults.iter().filter(|f| f.active(t, i)) {
                y = match f.kind {
                    FaultKind::Nan => f64::NAN,
                    FaultKind::Stuck => self.held[i],
                    FaultKind::CommandLoss => y,
                };
            }
            if self
                .faults
                .iter()
                .all(|f| f.kind != FaultKind::Stuck || !f.active(t, i))
            {
                self.held[i] = y;
            }
            measured[i] = y;
        }
        measured
    }
}
