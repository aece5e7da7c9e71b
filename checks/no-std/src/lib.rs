//! Exported entry points that pull the controller and plant into a no_std build.
#![no_std]

use ce150_core::{Controller, ControllerConfig, ControllerState, Params, Plant, PlantState, Preset};

/// Builds the actuator-aware controller, runs `n` closed-loop samples from hover toward
/// (`psi_ref`, `phi_ref`) and returns the final elevation, or NaN if construction failed.
#[unsafe(no_mangle)]
pub extern "C" fn ce150_closed_loop(psi_ref: f32, phi_ref: f32, n: u32) -> f32 {
    let p = Params::default();
    let cfg = ControllerConfig::preset(Preset::ActuatorAware, &p);
    let (Ok(ctl), Ok(plant)) = (Controller::<f32>::new(&cfg, 1e-3), Plant::<f32>::new(p)) else {
        return f32::NAN;
    };
    let mut x: PlantState<f32> = plant.trimmed_state(0.0, 0.0);
    let (u1, u2) = p.trim(0.0);
    let mut s: ControllerState<f32> = ctl.init([0.0, 0.0], [u1 as f32, u2 as f32]);
    for _ in 0..n {
        let out = ctl.step(&mut s, [x[0], x[2]], [psi_ref, phi_ref]);
        plant.step(&mut x, out.u, [0.0, 0.0], 1e-3);
    }
    x[0]
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}
