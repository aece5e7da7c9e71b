//! Velocity from position samples: a first-order filtered difference.

use crate::error::{ConfigError, positive};
use crate::scalar::Scalar;

/// Where the cascade takes its velocity from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum VelocitySource {
    /// The backward difference (q_k − q_{k−1})/dt through a first-order low-pass of this
    /// time constant, s (ZOH-equivalent: v⁺ = a v + (1 − a)Δq/dt, a = e^{−dt/T}).
    FilteredDifference {
        /// Filter time constant, s.
        time_constant: f64,
    },
    /// The disturbance observer's by-product ẑ₂ + l₂q.
    Observer,
}

/// Filtered-difference differentiator, coefficients precomputed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilteredDifference<S> {
    a: S,
    gain: S,
}

/// Differentiator state.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct DifferenceState<S> {
    /// Last position, rad.
    pub q_prev: S,
    /// Last velocity estimate, rad/s.
    pub v: S,
}

impl<S: Scalar> FilteredDifference<S> {
    /// Builds the filter; `time_constant` ≥ 0 (0 = raw difference), `dt` > 0.
    pub fn new(time_constant: f64, dt: f64) -> Result<Self, ConfigError> {
        positive(dt, "dt")?;
        if !time_constant.is_finite() {
            return Err(ConfigError::NonFinite("velocity_time_constant"));
        }
        if time_constant < 0.0 {
            return Err(ConfigError::Negative("velocity_time_constant"));
        }
        let a = if time_constant > 0.0 {
            libm::exp(-dt / time_constant)
        } else {
            0.0
        };
        Ok(Self {
            a: S::from_f64(a),
            gain: S::from_f64((1.0 - a) / dt),
        })
    }

    /// At rest at `q`.
    pub fn rest_state(&self, q: S) -> DifferenceState<S> {
        DifferenceState {
            q_prev: q,
            v: S::ZERO,
        }
    }

    /// New velocity estimate from the position sample `q`, rad/s.
    #[inline]
    pub fn step(&self, s: &mut DifferenceState<S>, q: S) -> S {
        s.v = self.a * s.v + self.gain * (q - s.q_prev);
        s.q_prev = q;
        s.v
    }
}
