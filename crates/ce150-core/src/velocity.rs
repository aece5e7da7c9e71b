//! Velocity from position samples: a first-order filtered difference.

use crate::error::{ConfigError, coefficient, positive};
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
    /// 2ᵖ, with p > 0 when (1 − a)/dt is too large for `S` (fixed point): Δq is scaled up
    /// first and the gain stored as (1 − a)/(dt·2ᵖ). A power of two scales exactly, so the
    /// result is the same bits as one product would give; floats always have p = 0 (one
    /// multiply by 1 off the critical path is cheaper than a branch).
    pre: S,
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
        let mut gain = (1.0 - a) / dt;
        let mut pre = 1.0;
        while !S::holds(gain) && pre < 1024.0 {
            (gain, pre) = (0.5 * gain, 2.0 * pre);
        }
        Ok(Self {
            a: S::from_f64(a),
            pre: S::from_f64(pre),
            gain: coefficient(gain, "velocity_time_constant")?,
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
        s.v = self.a * s.v + self.gain * ((q - s.q_prev) * self.pre);
        s.q_prev = q;
        s.v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::I8F24;

    /// A 5 ms filter at 1 kHz has a gain (1 − a)/dt ≈ 181 per rad, beyond I8F24's range: the
    /// power-of-two prescale keeps the fixed-point estimate on the f64 one.
    #[test]
    fn a_large_gain_is_prescaled_in_fixed_point() {
        let (a, b) = (
            FilteredDifference::<f64>::new(0.005, 1e-3).unwrap(),
            FilteredDifference::<I8F24>::new(0.005, 1e-3).unwrap(),
        );
        assert!(a.pre == 1.0 && b.pre > I8F24::ONE);
        let (mut sa, mut sb) = (a.rest_state(0.0), b.rest_state(I8F24::ZERO));
        for k in 1..=200 {
            let q = 0.5 * k as f64 * 1e-3; // 0.5 rad/s ramp
            let (va, vb) = (a.step(&mut sa, q), b.step(&mut sb, I8F24::from_f64(q)));
            assert!((va - vb.to_f64()).abs() < 1e-3, "{k}: {va} vs {vb:?}");
        }
        assert!((sa.v - 0.5).abs() < 1e-6);
    }
}
