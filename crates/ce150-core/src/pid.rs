//! The classical baseline: PID per axis with a filtered derivative and back-calculation
//! anti-windup, acting directly in machine units.

use crate::error::{ConfigError, gain, non_negative, positive};
use crate::scalar::Scalar;

/// PID gains in physical units. The error is e = q_ref − q (rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidConfig {
    /// Proportional gain, MU/rad.
    pub kp: f64,
    /// Integral gain, MU/(rad·s).
    pub ki: f64,
    /// Derivative gain, MU·s/rad (acting on the filtered derivative of the error).
    pub kd: f64,
    /// Derivative filter time constant, s.
    pub derivative_time_constant: f64,
    /// Back-calculation tracking time constant, s: the integrator is pulled toward the
    /// saturated command at rate 1/T_t.
    pub tracking_time_constant: f64,
}

/// PID coefficients, precomputed for a sample time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pid<S: Scalar> {
    pub(crate) kp: S::Gain,
    pub(crate) ki_dt: S::Gain,
    pub(crate) kd: S::Gain,
    pub(crate) track_dt: S::Gain,
}

impl PidConfig {
    /// Checks the gains (≥ 0, kp > 0) and time constants (> 0, ≥ 2 dt for the tracking).
    pub fn validate(&self, dt: f64) -> Result<(), ConfigError> {
        positive(self.kp, "kp")?;
        non_negative(self.ki, "ki")?;
        non_negative(self.kd, "kd")?;
        positive(self.derivative_time_constant, "derivative_time_constant")?;
        positive(self.tracking_time_constant, "tracking_time_constant")?;
        if self.tracking_time_constant < 2.0 * dt {
            return Err(ConfigError::SampleTimeTooLong("tracking_time_constant"));
        }
        Ok(())
    }
}

impl<S: Scalar> Pid<S> {
    /// Builds the coefficients for sample time `dt`, s.
    pub fn new(cfg: &PidConfig, dt: f64) -> Result<Self, ConfigError> {
        cfg.validate(dt)?;
        Ok(Self {
            kp: gain::<S>(cfg.kp, "kp")?,
            ki_dt: gain::<S>(cfg.ki * dt, "ki")?,
            kd: gain::<S>(cfg.kd, "kd")?,
            track_dt: gain::<S>(dt / cfg.tracking_time_constant, "tracking_time_constant")?,
        })
    }

    /// Unsaturated command from error `e`, its filtered derivative `e_dot` and the
    /// integrator `i`.
    #[inline]
    pub fn command(&self, e: S, e_dot: S, i: S) -> S {
        e.scale(self.kp) + i + e_dot.scale(self.kd)
    }

    /// Advances the integrator with back-calculation from the unsaturated `u` to `u_sat`.
    #[inline]
    pub fn integrate(&self, i: &mut S, e: S, u: S, u_sat: S) {
        *i = *i + e.scale(self.ki_dt) + (u_sat - u).scale(self.track_dt);
    }
}
