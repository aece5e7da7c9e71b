//! Actuator awareness: a model of the motors' double lag 1/(Ts + 1)² (eq. 9) that predicts the
//! rotor speed from the saturated command, and a filtered inverse of that lag,
//! (Ts + 1)²/(T_f s + 1)², that makes the rotor follow a desired speed T/T_f times faster.

use nalgebra::Matrix2;

use crate::discretize::zoh;
use crate::error::{ConfigError, coefficient, non_negative, positive};
use crate::scalar::Scalar;

/// Settings of the actuator model for one axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorConfig {
    /// T, time constant of each of the motor's two lags, s (the nominal T₁ or T₂).
    pub time_constant: f64,
    /// T_f, time constant of the lag compensator's two filter poles, s; 0 disables the
    /// compensation (the motor model still feeds the observer). High-frequency gain (T/T_f)².
    pub compensator_time_constant: f64,
}

/// One 2×2 ZOH system with scalar input, ẋ = Ax + bu, stepped in deviation form
/// x⁺ = e·u + Φ(x − e·u) about its equilibrium e·u (e = −A⁻¹b): exact for a held input, and
/// the equilibrium stays exact in fixed point (Φᵢᵢ·x as x.decay(1 − Φᵢᵢ)). Both systems here
/// (the motor model and the compensator's filter) have e₀ = 1, which saves a multiply.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Lti2<S> {
    /// 1 − Φ₀₀, Φ₀₁, Φ₁₀, 1 − Φ₁₁.
    c0: S,
    p01: S,
    p10: S,
    c1: S,
    /// e₁ (e₀ = 1).
    e1: S,
}

impl<S: Scalar> Lti2<S> {
    fn new(
        a: Matrix2<f64>,
        b: [f64; 2],
        dt: f64,
        field: &'static str,
    ) -> Result<Self, ConfigError> {
        let (phi, _) = zoh(&a, dt);
        let inv = a
            .try_inverse()
            .expect("a stable system has an invertible A");
        let e = -(inv * nalgebra::Vector2::new(b[0], b[1]));
        debug_assert!((e[0] - 1.0).abs() < 1e-9, "first state's DC gain is 1");
        let c = |x: f64| coefficient::<S>(x, field);
        Ok(Self {
            c0: c(1.0 - phi[(0, 0)])?,
            p01: c(phi[(0, 1)])?,
            p10: c(phi[(1, 0)])?,
            c1: c(1.0 - phi[(1, 1)])?,
            e1: c(e[1])?,
        })
    }

    #[inline]
    fn advance(&self, x: &mut [S; 2], u: S) {
        let (d0, d1) = (x[0] - u, x[1] - self.e1 * u);
        *x = [
            x[0] - d0.decay_step(self.c0) + self.p01 * d1,
            x[1] + self.p10 * d0 - d1.decay_step(self.c1),
        ];
    }
}

/// Motor model and optional lag compensator, coefficients precomputed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Actuator<S> {
    motor: Lti2<S>,
    compensator: Option<(Lti2<S>, [S; 3])>,
}

/// Actuator state.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ActuatorState<S> {
    /// Predicted (first lag, rotor speed), MU.
    pub motor: [S; 2],
    /// Compensator filter (y, ẏ), MU and MU/s.
    pub compensator: [S; 2],
}

impl ActuatorConfig {
    /// Checks the time constants (T > 0, T_f ≥ 0, both resolved by `dt`).
    pub fn validate(&self, dt: f64) -> Result<(), ConfigError> {
        positive(self.time_constant, "motor_time_constant")?;
        non_negative(self.compensator_time_constant, "compensator_time_constant")?;
        if dt > 0.5 * self.time_constant {
            return Err(ConfigError::SampleTimeTooLong("motor_time_constant"));
        }
        let tf = self.compensator_time_constant;
        if tf > 0.0 && dt > 0.5 * tf {
            return Err(ConfigError::SampleTimeTooLong("compensator_time_constant"));
        }
        Ok(())
    }
}

impl<S: Scalar> Actuator<S> {
    /// Builds model and compensator for sample time `dt`, s.
    pub fn new(cfg: &ActuatorConfig, dt: f64) -> Result<Self, ConfigError> {
        cfg.validate(dt)?;
        let r = 1.0 / cfg.time_constant;
        let motor = Lti2::new(
            Matrix2::new(-r, 0.0, r, -r),
            [r, 0.0],
            dt,
            "motor_time_constant",
        )?;
        let compensator = if cfg.compensator_time_constant > 0.0 {
            let (t, tf) = (cfg.time_constant, cfg.compensator_time_constant);
            let rf = 1.0 / tf;
            let field = "compensator_time_constant";
            let filter = Lti2::new(
                Matrix2::new(0.0, 1.0, -rf * rf, -2.0 * rf),
                [0.0, rf * rf],
                dt,
                field,
            )?;
            // u = y + 2Tẏ + T²ÿ with ÿ = (ω_d − y − 2T_f ẏ)/T_f².
            let q = t * t * rf * rf;
            let c = |x: f64| coefficient::<S>(x, field);
            Some((filter, [c(q)?, c(1.0 - q)?, c(2.0 * t - 2.0 * t * t * rf)?]))
        } else {
            None
        };
        Ok(Self { motor, compensator })
    }

    /// Steady state at command `u` (the rotor at speed u).
    pub fn rest_state(&self, u: S) -> ActuatorState<S> {
        ActuatorState {
            motor: [u, u],
            compensator: [u, S::ZERO],
        }
    }

    /// The command that makes the rotor follow the desired speed `w_des` (MU): the compensator
    /// output, or `w_des` itself without compensation. Advances the compensator.
    #[inline]
    pub fn command(&self, s: &mut ActuatorState<S>, w_des: S) -> S {
        match &self.compensator {
            None => w_des,
            Some((filter, c)) => {
                let y = s.compensator;
                let u = c[0] * w_des + c[1] * y[0] + c[2] * y[1];
                filter.advance(&mut s.compensator, w_des);
                u
            }
        }
    }

    /// Advances the motor model with the applied (saturated) command and returns the predicted
    /// rotor speed at the start and the end of the sample, MU.
    #[inline]
    pub fn predict(&self, s: &mut ActuatorState<S>, u_applied: S) -> [S; 2] {
        let before = s.motor[1];
        self.motor.advance(&mut s.motor, u_applied);
        [before, s.motor[1]]
    }
}
