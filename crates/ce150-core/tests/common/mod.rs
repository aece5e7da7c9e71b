//! Shared by the core's integration tests: the test generator (`rng`) and a hovering closed
//! loop.
#![allow(dead_code)]

pub mod rng;

use ce150_core::{ClosedLoop, Controller, ControllerConfig, LoopState, Params, Plant, Scalar};

/// A 1 kHz loop of `plant_params` (plant in f64) and `cfg` (stepping in `S`), started at rest
/// hovering at ψ = φ = 0 with the motors at the plant's trim.
pub fn hover_loop<S: Scalar>(
    plant_params: Params,
    cfg: &ControllerConfig,
) -> (ClosedLoop<f64, S>, LoopState<f64, S>) {
    let dt = 1e-3;
    let plant = Plant::<f64>::new(plant_params).unwrap();
    let ctl = Controller::<S>::new(cfg, dt).unwrap();
    let lp = ClosedLoop::new(plant, ctl, dt, 1, false).unwrap();
    let (u1, u2) = plant_params.trim(0.0);
    let s = lp.start(plant.trimmed_state(0.0, 0.0), [u1, u2]);
    (lp, s)
}
