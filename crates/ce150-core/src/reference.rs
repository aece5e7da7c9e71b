//! Reference smoothing: a critically damped third-order prefilter ω³/(s + ω)³, discretised
//! exactly, whose state supplies q_ref, q̇_ref and q̈_ref (continuous, so the motors can follow).

use nalgebra::Matrix3;

use crate::discretize::zoh;
use crate::error::{ConfigError, positive};
use crate::scalar::Scalar;

/// Reference filter settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceConfig {
    /// ω, the filter's triple-pole frequency, rad/s. A step of height h reaches 90 % in
    /// 5.3/ω s with peak rate 0.27 ω h.
    pub bandwidth: f64,
    /// Lowest reference accepted, rad (lower values are clamped).
    pub min: f64,
    /// Highest reference accepted, rad.
    pub max: f64,
}

/// Discrete reference filter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceFilter<S> {
    phi: [[S; 3]; 3],
    gamma: [S; 3],
    min: S,
    max: S,
}

/// Filter state: (q_ref, q̇_ref, q̈_ref).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ReferenceState<S> {
    /// Smoothed reference, rad.
    pub q: S,
    /// Its rate, rad/s.
    pub qd: S,
    /// Its acceleration, rad/s².
    pub qdd: S,
}

impl ReferenceConfig {
    /// Checks the bandwidth (positive, resolved by `dt`: ω·dt ≤ 0.5) and the range order.
    pub fn validate(&self, dt: f64) -> Result<(), ConfigError> {
        positive(self.bandwidth, "reference_bandwidth")?;
        positive(dt, "dt")?;
        if !self.min.is_finite() {
            return Err(ConfigError::NonFinite("reference_min"));
        }
        if !self.max.is_finite() {
            return Err(ConfigError::NonFinite("reference_max"));
        }
        if self.min >= self.max {
            return Err(ConfigError::LimitsOutOfOrder("reference_max"));
        }
        if self.bandwidth * dt > 0.5 {
            return Err(ConfigError::SampleTimeTooLong("reference_bandwidth"));
        }
        Ok(())
    }
}

impl<S: Scalar> ReferenceFilter<S> {
    /// Builds the filter for sample time `dt`, s.
    pub fn new(cfg: &ReferenceConfig, dt: f64) -> Result<Self, ConfigError> {
        cfg.validate(dt)?;
        let w = cfg.bandwidth;
        let a = Matrix3::new(
            0.0,
            1.0,
            0.0,
            0.0,
            0.0,
            1.0,
            -w * w * w,
            -3.0 * w * w,
            -3.0 * w,
        );
        let (phi, psi) = zoh(&a, dt);
        let c = S::from_f64;
        let g = psi.column(2) * (w * w * w);
        Ok(Self {
            phi: core::array::from_fn(|i| core::array::from_fn(|j| c(phi[(i, j)]))),
            gamma: [c(g[0]), c(g[1]), c(g[2])],
            min: c(cfg.min),
            max: c(cfg.max),
        })
    }

    /// At rest at `q` (clamped to the range).
    pub fn rest_state(&self, q: S) -> ReferenceState<S> {
        ReferenceState {
            q: q.clamp_to(self.min, self.max),
            qd: S::ZERO,
            qdd: S::ZERO,
        }
    }

    /// Clamps a raw reference to the range; a non-finite one (floats) becomes `fallback`.
    #[inline]
    pub fn clamp(&self, r: S, fallback: S) -> S {
        if r.is_finite() {
            r.clamp_to(self.min, self.max)
        } else {
            fallback
        }
    }

    /// Advances the filter by one sample toward the raw reference `r` (clamped here).
    #[inline]
    pub fn advance(&self, s: &mut ReferenceState<S>, r: S) {
        let r = self.clamp(r, s.q);
        let (p, g) = (&self.phi, &self.gamma);
        let x = [s.q, s.qd, s.qdd];
        let row = |i: usize| p[i][0] * x[0] + p[i][1] * x[1] + p[i][2] * x[2] + g[i] * r;
        *s = ReferenceState {
            q: row(0),
            qd: row(1),
            qdd: row(2),
        };
    }
}
