//! # ce150-core
//!
//! The Humosoft CE150 two-degree-of-freedom helicopter and its disturbance-observer-based
//! sliding-mode attitude controller (DOB-SMC), as a `no_std`, allocation-free core.
//!
//! - [`Params`] and [`Plant`]: the nonlinear model of `model.md` §2–3, RK4 ([`rk4`]), with
//!   saturation and inelastic hard stops, generic over `f32`/`f64`.
//! - [`DisturbanceObserver`] (eqs 28–35), [`SlidingSurface`] (eqs 16–27), [`ReferenceFilter`],
//!   [`Axis`] (the cascade) and [`Controller`] (both axes), generic over the project
//!   [`Scalar`] so a fixed-point type can step them; configuration is separate from state.
//! - [`Preset`]s: `paper`, `dob`, `pid`, `actuator-aware`.
//! - [`ClosedLoop`]: plant and controller together, the measurement model left to the caller.
//!
//! Conventions: angles in rad (ψ from the horizontal, main rotor up; φ about the vertical),
//! motor commands and speeds in machine units (MU, ±1), disturbances in rad/s².
#![no_std]
#![forbid(unsafe_code)]

#[cfg(feature = "std")]
extern crate std;

pub mod actuator;
pub mod axis;
pub mod closed_loop;
pub mod controller;
pub mod discretize;
pub mod error;
pub mod fixed;
pub mod observer;
pub mod params;
pub mod pid;
pub mod plant;
pub mod presets;
pub mod propeller;
pub mod reference;
pub mod rk4;
pub mod scalar;
pub mod sliding;
pub mod velocity;

pub use actuator::{Actuator, ActuatorConfig, ActuatorState};
pub use axis::{Axis, AxisConfig, AxisOutput, AxisState, DobSmcConfig, LawConfig};
pub use closed_loop::{ClosedLoop, LoopState};
pub use controller::{
    Controller, ControllerConfig, ControllerOutput, ControllerState, FaultPolicy,
};
pub use error::ConfigError;
pub use fixed::I8F24;
pub use observer::{DisturbanceObserver, Estimate, ObserverConfig, ObserverState};
pub use params::Params;
pub use pid::{Pid, PidConfig};
pub use plant::{Applied, Plant, PlantState};
pub use presets::Preset;
pub use propeller::{Propeller, PropellerMap};
pub use reference::{ReferenceConfig, ReferenceFilter, ReferenceState, Smoothed};
pub use scalar::Scalar;
pub use sliding::{SlidingConfig, SlidingSurface};
pub use velocity::{FilteredDifference, VelocitySource};
