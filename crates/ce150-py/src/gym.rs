//! `Episode`: a scenario's plant driven sample by sample by the caller's commands (no
//! controller), with the scenario's references, disturbances, sensor and duration; what
//! `ce150.gym` wraps as a Gymnasium environment. One call advances one control period.

use ce150_core::plant::{PHI, PHI_DOT, PSI, PSI_DOT};
use ce150_core::{Params, Plant, PlantState};
use ce150_sim::Scenario;
use ce150_sim::scenario::{DisturbanceSignal, Initial};
use ce150_sim::simulate::Sensors;
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::arrays;
use crate::errors;
use crate::scenario::PyScenario;

/// A scenario's plant stepped by the caller: observation (measured elevation and azimuth, the
/// references, optionally the true rates), reward −Σ dt·(e_ψ² + e_φ² + λ(u₁² + u₂²)) over the
/// period (rad²·s, e = reference − true angle, u the applied commands), truncation at the
/// scenario's duration.
// `unsendable`: the scenario's noise disturbances are drawn lazily through a `RefCell`, so the
// object stays on the thread that made it (Python raises if another thread touches it).
#[pyclass(name = "Episode", module = "ce150._native", unsendable)]
pub struct PyEpisode {
    sc: Scenario,
    plant: Plant<f64>,
    x: PlantState<f64>,
    signal: DisturbanceSignal,
    sensors: Sensors,
    k: usize,
    n: usize,
    velocities: bool,
    effort_weight: f64,
    frame_skip: usize,
}

impl PyEpisode {
    fn initial_state(&self) -> PlantState<f64> {
        match self.sc.initial {
            Initial::Rest { phi } => self.plant.resting_state(phi),
            Initial::Trimmed { psi, phi } => self.plant.trimmed_state(psi, phi),
        }
    }

    fn observation<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let t = self.k as f64 * self.sc.dt;
        let mut obs = [0.0; 6];
        let measured = self.sensors.measure(t, [self.x[PSI], self.x[PHI]]);
        obs[..2].copy_from_slice(&measured);
        let r = self.sc.reference_at(t);
        obs[2] = r[0];
        obs[3] = r[1];
        obs[4] = self.x[PSI_DOT];
        obs[5] = self.x[PHI_DOT];
        let n = if self.velocities { 6 } else { 4 };
        obs[..n].to_vec().into_pyarray(py)
    }
}

#[pymethods]
impl PyEpisode {
    #[new]
    #[pyo3(signature = (scenario, *, velocities = false, effort_weight = 0.01, frame_skip = 1))]
    fn new(
        scenario: PyRef<'_, PyScenario>,
        velocities: bool,
        effort_weight: f64,
        frame_skip: usize,
    ) -> PyResult<Self> {
        let sc = scenario.0.clone();
        let nominal = Params::default();
        sc.validate(&nominal)
            .map_err(|e| errors::sim(ce150_sim::SimError::from(e)))?;
        if !(effort_weight.is_finite() && effort_weight >= 0.0) {
            return Err(errors::value(format!(
                "effort_weight must be finite and >= 0 (got {effort_weight})"
            )));
        }
        if frame_skip == 0 || frame_skip > 1_000_000 {
            return Err(errors::value(format!(
                "frame_skip must be in 1..=1000000 (got {frame_skip})"
            )));
        }
        let plant = Plant::new(sc.plant_params(&nominal)).map_err(errors::config)?;
        let signal = DisturbanceSignal::new(&sc);
        let sensors = Sensors::new(&sc);
        let n = sc.samples();
        let mut ep = Self {
            x: PlantState::zeros(),
            sc,
            plant,
            signal,
            sensors,
            k: 0,
            n,
            velocities,
            effort_weight,
            frame_skip,
        };
        ep.x = ep.initial_state();
        Ok(ep)
    }

    /// Length of the observation: 4, or 6 with velocities.
    #[getter]
    fn observation_size(&self) -> usize {
        if self.velocities { 6 } else { 4 }
    }

    /// Control periods in an episode (the last may be shorter).
    #[getter]
    fn periods(&self) -> usize {
        self.n.div_ceil(self.frame_skip)
    }

    /// Seconds per control period.
    #[getter]
    fn period(&self) -> f64 {
        self.sc.dt * self.frame_skip as f64
    }

    /// The plant's state now (a copy).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.x.as_slice().to_vec().into_pyarray(py)
    }

    /// Back to the scenario's start; `seed` (if given) reseeds the sensor noise, otherwise its
    /// stream goes on. Returns the first observation.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> Bound<'py, PyArray1<f64>> {
        self.sensors.restart(seed);
        self.signal = DisturbanceSignal::new(&self.sc);
        self.k = 0;
        self.x = self.initial_state();
        self.observation(py)
    }

    /// One control period with commands `action` ((2,) float64, MU; saturated to ±u_max by
    /// the plant). Returns (observation, reward, truncated).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64, bool)> {
        let (_, a) = arrays::float64(action, "action", "(2,)", |s| s == [2])?;
        if self.k >= self.n {
            return Err(pyo3::exceptions::PyRuntimeError::new_err(
                "the episode is over (truncated at the scenario's duration): call reset()",
            ));
        }
        let dt = self.sc.dt;
        let h = dt / f64::from(self.sc.substeps);
        let mut reward = 0.0;
        let signal = &self.signal;
        for _ in 0..self.frame_skip {
            if self.k >= self.n {
                break;
            }
            let t = self.k as f64 * dt;
            let mut applied = [0.0; 2];
            for j in 0..self.sc.substeps {
                applied = self
                    .plant
                    .step_with(&mut self.x, [a[0], a[1]], t + f64::from(j) * h, h, |t| {
                        signal.at(t)
                    })
                    .u;
            }
            self.k += 1;
            let r = self.sc.reference_at(self.k as f64 * dt);
            let (e0, e1) = (r[0] - self.x[PSI], r[1] - self.x[PHI]);
            let effort = applied[0] * applied[0] + applied[1] * applied[1];
            reward -= dt * (e0 * e0 + e1 * e1 + self.effort_weight * effort);
        }
        Ok((self.observation(py), reward, self.k >= self.n))
    }
}
