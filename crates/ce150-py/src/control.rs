//! `DisturbanceObserver` and `Controller`: the core's f64 steppers, one sample per call.

use ce150_core::{
    Controller, ControllerConfig, ControllerOutput, ControllerState, DisturbanceObserver,
    ObserverConfig, ObserverState, Preset,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use ce150_sim::AXES;

use crate::arrays;
use crate::errors;
use crate::params::PyParams;

/// The disturbance observer (28)–(35) of one axis, in acceleration units.
#[pyclass(name = "DisturbanceObserver", module = "ce150._native")]
pub struct PyObserver {
    dob: DisturbanceObserver<f64>,
    state: ObserverState<f64>,
    cfg: (f64, f64, f64),
}

#[pymethods]
impl PyObserver {
    /// Gains `l1` (1/s²), `l2` (1/s), sample time `dt` (s); starts at rest at q = 0.
    #[new]
    #[pyo3(signature = (l1, l2, dt))]
    fn new(l1: f64, l2: f64, dt: f64) -> PyResult<Self> {
        let dob =
            DisturbanceObserver::new(&ObserverConfig { l1, l2 }, dt).map_err(errors::config)?;
        Ok(Self {
            state: dob.rest_state(0.0),
            dob,
            cfg: (l1, l2, dt),
        })
    }

    /// One sample: position `q` (rad) now, acceleration `u_acc` (rad/s²) applied over the
    /// sample. Returns (disturbance, velocity): τ̂_dis/a_N (paper sign, q̈ = u_acc − d) and v̂.
    fn step(&mut self, q: f64, u_acc: f64) -> PyResult<(f64, f64)> {
        // Checked here as `reset` checks: a non-finite sample would poison every later estimate.
        let q = arrays::finite(q, "q")?;
        let u_acc = arrays::finite(u_acc, "u_acc")?;
        let e = self.dob.step(&mut self.state, q, u_acc);
        Ok((e.disturbance, e.velocity))
    }

    /// Restart at rest at `q` with estimate `disturbance`.
    #[pyo3(signature = (q = 0.0, disturbance = 0.0))]
    fn reset(&mut self, q: f64, disturbance: f64) -> PyResult<()> {
        let q = arrays::finite(q, "q")?;
        let d = arrays::finite(disturbance, "disturbance")?;
        self.state = self.dob.state_at(q, d);
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!(
            "DisturbanceObserver(l1={:?}, l2={:?}, dt={:?})",
            self.cfg.0, self.cfg.1, self.cfg.2
        )
    }
}

/// The two-axis cascade controller of a preset with optional gain overrides.
#[pyclass(name = "Controller", module = "ce150._native")]
pub struct PyController {
    ctl: Controller<f64>,
    state: Option<ControllerState<f64>>,
    last: ControllerOutput<f64>,
    preset: Preset,
}

/// Reads `**gains`: `name` for both axes, `elevation_name` / `azimuth_name` for one.
pub fn gains_from(kw: Option<&Bound<'_, PyDict>>) -> PyResult<[ce150_sim::gains::Gains; 2]> {
    let mut g = [ce150_sim::gains::Gains::default(); 2];
    let Some(kw) = kw else { return Ok(g) };
    for (k, v) in kw.iter() {
        let key: String = k.extract()?;
        let value: f64 = v.extract().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(format!("{key:?} must be a number"))
        })?;
        let one = AXES.iter().enumerate().find_map(|(i, a)| {
            key.strip_prefix(a)
                .and_then(|n| n.strip_prefix('_'))
                .map(|n| (i, n))
        });
        let (axes, name): (&[usize], &str) = match one {
            Some((0, n)) => (&[0], n),
            Some((_, n)) => (&[1], n),
            None => (&[0, 1], key.as_str()),
        };
        for &a in axes {
            if !g[a].set(name, value) {
                return Err(errors::value(format!(
                    "unknown gain {key:?} (gains: {}, each optionally prefixed elevation_ or azimuth_)",
                    ce150_sim::gains::names()
                )));
            }
        }
    }
    Ok(g)
}

/// A preset by name.
pub fn preset_from(name: &str) -> PyResult<Preset> {
    Preset::from_name(name).ok_or_else(|| {
        errors::value(format!(
            "unknown preset {name:?} (presets: {})",
            Preset::ALL.map(|p| p.name()).join(", ")
        ))
    })
}

#[pymethods]
impl PyController {
    #[new]
    #[pyo3(signature = (preset = "paper", dt = 1e-3, params = None, **gains))]
    fn new(
        preset: &str,
        dt: f64,
        params: Option<PyRef<'_, PyParams>>,
        gains: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let preset = preset_from(preset)?;
        let mut cfg = ControllerConfig::preset(preset, &PyParams::or_default(params.as_deref()));
        ce150_sim::gains::apply(&mut cfg, &gains_from(gains)?)
            .map_err(|(axis, e)| errors::value(format!("{}: {e}", AXES[axis])))?;
        let ctl = Controller::new(&cfg, dt).map_err(errors::config)?;
        Ok(Self {
            ctl,
            state: None,
            last: ControllerOutput::default(),
            preset,
        })
    }

    /// Restart bumplessly at (`elevation`, `azimuth`) (rad) with the motors at (`u1`, `u2`)
    /// (MU). Without a reset, the first `step` starts from its measurement with the motors off.
    #[pyo3(signature = (elevation = 0.0, azimuth = 0.0, u1 = 0.0, u2 = 0.0))]
    fn reset(&mut self, elevation: f64, azimuth: f64, u1: f64, u2: f64) -> PyResult<()> {
        for (v, n) in [
            (elevation, "elevation"),
            (azimuth, "azimuth"),
            (u1, "u1"),
            (u2, "u2"),
        ] {
            arrays::finite(v, n)?;
        }
        self.state = Some(self.ctl.init([elevation, azimuth], [u1, u2]));
        Ok(())
    }

    /// One sample: measured (`elevation`, `azimuth`) and references (`elevation_reference`,
    /// `azimuth_reference`), rad. Returns the commands (u₁, u₂), MU, always finite and within
    /// ±u_max (bad measurements are handled by the fault policy, see `.fault`).
    fn step(
        &mut self,
        elevation: f64,
        azimuth: f64,
        elevation_reference: f64,
        azimuth_reference: f64,
    ) -> (f64, f64) {
        let ctl = &self.ctl;
        let q = [elevation, azimuth];
        let s = self.state.get_or_insert_with(|| {
            ctl.init(q.map(|v| if v.is_finite() { v } else { 0.0 }), [0.0, 0.0])
        });
        self.last = ctl.step(s, q, [elevation_reference, azimuth_reference]);
        (self.last.u[0], self.last.u[1])
    }

    /// The preset's name.
    #[getter]
    fn preset(&self) -> &'static str {
        self.preset.name()
    }

    /// Sliding variables (σ_ψ, σ_φ) of the last step, rad/s.
    #[getter]
    fn sigma(&self) -> (f64, f64) {
        (self.last.axes[0].sigma, self.last.axes[1].sigma)
    }

    /// Disturbance estimates τ̂_dis/a_N of the last step, rad/s².
    #[getter]
    fn disturbance(&self) -> (f64, f64) {
        (self.last.axes[0].disturbance, self.last.axes[1].disturbance)
    }

    /// Velocities used by the last step, rad/s.
    #[getter]
    fn velocity(&self) -> (f64, f64) {
        (self.last.axes[0].velocity, self.last.axes[1].velocity)
    }

    /// Smoothed references of the last step, rad.
    #[getter]
    fn reference_smoothed(&self) -> (f64, f64) {
        (self.last.axes[0].q_ref, self.last.axes[1].q_ref)
    }

    /// Whether each command was limited at the last step.
    #[getter]
    fn saturated(&self) -> (bool, bool) {
        (self.last.axes[0].saturated, self.last.axes[1].saturated)
    }

    /// Whether the last measurement was rejected by the fault policy.
    #[getter]
    fn fault(&self) -> bool {
        self.last.fault
    }
}
