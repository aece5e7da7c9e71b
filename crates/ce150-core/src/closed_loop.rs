//! Plant and controller in closed loop: the controller at its sample time, the plant integrated
//! with substeps, inputs held over the sample. Pure math; measurement models and logging are the
//! caller's (the sim crate's).

use nalgebra::{RealField, convert, try_convert};

use crate::controller::{Controller, ControllerOutput, ControllerState};
use crate::error::ConfigError;
use crate::plant::{PHI, PSI, Plant, PlantState};
use crate::scalar::Scalar;

/// A closed loop of plant (real type `T`) and controller (scalar `S`).
#[derive(Clone, Copy, Debug)]
pub struct ClosedLoop<T, S: Scalar> {
    /// The plant the controller acts on (its parameters may differ from the nominal ones).
    pub plant: Plant<T>,
    /// The controller.
    pub controller: Controller<S>,
    dt: f64,
    substeps: u32,
    delay: bool,
}

/// The loop's state.
#[derive(Clone, Copy, Debug)]
pub struct LoopState<T, S> {
    /// Plant state.
    pub plant: PlantState<T>,
    /// Controller state.
    pub controller: ControllerState<S>,
    /// Command applied over the current sample, MU.
    pub applied: [T; 2],
    /// Simulated time, s.
    pub t: f64,
}

impl<T: RealField + Copy, S: Scalar> ClosedLoop<T, S> {
    /// A loop with control sample time `dt` (s), `substeps` plant steps per sample (≥ 1), and an
    /// optional one-sample computation delay (the command computed at t_k is applied at t_{k+1}).
    pub fn new(
        plant: Plant<T>,
        controller: Controller<S>,
        dt: f64,
        substeps: u32,
        delay: bool,
    ) -> Result<Self, ConfigError> {
        crate::error::positive(dt, "dt")?;
        if substeps == 0 || substeps > 1000 {
            return Err(ConfigError::OutOfRange("substeps"));
        }
        Ok(Self {
            plant,
            controller,
            dt,
            substeps,
            delay,
        })
    }

    /// Control sample time, s.
    pub const fn dt(&self) -> f64 {
        self.dt
    }

    /// Starts from plant state `x` with the motors at `u` (MU), the controller bumpless.
    pub fn start(&self, x: PlantState<T>, u: [f64; 2]) -> LoopState<T, S> {
        let q = [to_f64(x[PSI]), to_f64(x[PHI])];
        LoopState {
            plant: x,
            controller: self.controller.init(
                [S::from_f64(q[0]), S::from_f64(q[1])],
                [S::from_f64(u[0]), S::from_f64(u[1])],
            ),
            applied: [convert(u[0]), convert(u[1])],
            t: 0.0,
        }
    }

    /// One control sample. `measure` turns the true (ψ, φ) into what the sensors report,
    /// `refs` are the raw references, `dist(t)` the disturbances (rad/s²) at time t.
    #[inline]
    pub fn step<M, D>(
        &self,
        s: &mut LoopState<T, S>,
        refs: [f64; 2],
        measure: M,
        dist: D,
    ) -> ControllerOutput<S>
    where
        M: FnMut([f64; 2]) -> [f64; 2],
        D: Fn(f64) -> [f64; 2],
    {
        self.step_actuated(s, refs, measure, dist, |u| u)
    }

    /// [`ClosedLoop::step`] with `actuate` between the controller and the plant: it gets the
    /// command (MU) about to be applied over the sample and returns what the motors receive,
    /// so a test can cut the link (hold the last command received, say) without touching the
    /// controller, which never learns of it.
    pub fn step_actuated<M, D, A>(
        &self,
        s: &mut LoopState<T, S>,
        refs: [f64; 2],
        mut measure: M,
        dist: D,
        mut actuate: A,
    ) -> ControllerOutput<S>
    where
        M: FnMut([f64; 2]) -> [f64; 2],
        D: Fn(f64) -> [f64; 2],
        A: FnMut([T; 2]) -> [T; 2],
    {
        let y = measure([to_f64(s.plant[PSI]), to_f64(s.plant[PHI])]);
        // Checked in f64, before the conversion to `S` (a fixed-point NaN would read 0 rad).
        let out = self.controller.step_f64(&mut s.controller, y, refs);
        let u_new: [T; 2] = [convert(out.u[0].to_f64()), convert(out.u[1].to_f64())];
        let u = actuate(if self.delay { s.applied } else { u_new });
        let h = self.dt / f64::from(self.substeps);
        for i in 0..self.substeps {
            let t0 = s.t + h * f64::from(i);
            self.plant
                .step_with(&mut s.plant, u, convert(t0), convert(h), |t: T| {
                    let d = dist(to_f64(t));
                    [convert(d[0]), convert(d[1])]
                });
        }
        s.applied = u_new;
        s.t += self.dt;
        out
    }
}

/// `T` to `f64` (exact for `f32`/`f64`).
#[inline]
fn to_f64<T: RealField + Copy>(x: T) -> f64 {
    try_convert::<T, f64>(x).unwrap_or(f64::NAN)
}
