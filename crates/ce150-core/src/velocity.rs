//! Velocity from position samples: a first-order filtered difference.

use crate::error::{ConfigError, gain, positive};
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
pub struct FilteredDifference<S: Scalar> {
    /// 1/dt, 1/s.
    inv_dt: S::Gain,
    /// 1 − a, a = e^(−dt/τ) the filter's pole (1 for τ = 0: the raw difference).
    c: S::Gain,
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
            inv_dt: gain::<S>(1.0 / dt, "dt")?,
            c: gain::<S>(1.0 - a, "velocity_time_constant")?,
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
        // v⁺ = a v + (1 − a) w = v − (1 − a)(v − w), w = Δq/dt: one product on a small
        // difference, and a constant w is reached exactly.
        let dv = s.v - (q - s.q_prev).scale(self.inv_dt);
        s.v = s.v - dv.scale(self.c);
        s.q_prev = q;
        s.v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::I8F24;

    /// A ramp through the filter against its analytic response v_k = w(1 − a^k): f64 to
    /// rounding, I8F24 within what the position's rounding (±3·10⁻⁸ rad, 1000 times that per
    /// second in a difference) allows. The 5 ms filter's (1 − a)/dt ≈ 181 per rad is beyond
    /// I8F24's range as a word but not as a gain.
    #[test]
    fn a_ramp_gives_the_analytic_response() {
        let (a, b) = (
            FilteredDifference::<f64>::new(0.005, 1e-3).unwrap(),
            FilteredDifference::<I8F24>::new(0.005, 1e-3).unwrap(),
        );
        let pole = libm::exp(-0.2);
        let (mut sa, mut sb) = (a.rest_state(0.0), b.rest_state(I8F24::ZERO));
        for k in 1..=200 {
            let q = 0.5 * k as f64 * 1e-3; // 0.5 rad/s ramp
            let want = 0.5 * (1.0 - libm::pow(pole, k as f64));
            let (va, vb) = (a.step(&mut sa, q), b.step(&mut sb, I8F24::from_f64(q)));
            assert!((va - want).abs() < 1e-12, "{k}: {va} vs {want}");
            assert!((vb.to_f64() - want).abs() < 1e-4, "{k}: {vb:?} vs {want}");
        }
        // Without filtering, the raw difference.
        let raw = FilteredDifference::<f64>::new(0.0, 1e-3).unwrap();
        let mut s = raw.rest_state(0.25);
        assert!((raw.step(&mut s, 0.2505) - 0.5).abs() < 1e-9);
    }
}
