//! The disturbance observer of eqs (28)–(35), in acceleration units, discretised exactly.
//!
//! Exact under the signals' real hold: the applied acceleration a is held over the sample by
//! the controller (zero-order hold), while the position q is a continuous signal, taken as
//! linear between samples (first-order hold). The update from k to k+1 therefore uses q_{k+1},
//! applied when that sample arrives; a plain ZOH of q would leave the state half a sample
//! behind the l₁q feedthrough (7° of phase at l₁ = 25, ω = 0.1 rad/s).

use nalgebra::Matrix2;

use crate::discretize::zoh;
use crate::error::{ConfigError, gain, positive};
use crate::scalar::Scalar;

/// Observer gains and sample time, in physical units.
///
/// The estimate follows the true disturbance through l₁/(s² + l₂s + l₁) (eq. 35): a
/// second-order low-pass with ω₀ = √l₁ and damping l₂/(2√l₁).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObserverConfig {
    /// l₁, 1/s². Paper: 0.6 (elevation), 1.2 (azimuth).
    pub l1: f64,
    /// l₂, 1/s. Paper: 1.7 on both axes.
    pub l2: f64,
}

/// Discrete disturbance observer, coefficients computed once.
///
/// Continuous form (32)–(33) with a = τ/a_N the acceleration applied over the sample, written
/// in the estimates themselves: with v̂ = z₂ + l₂q and ϑ̂ = z₁ + l₁q (the disturbance
/// τ̂_dis/a_N = −ϑ̂ =: d̂),
///
/// v̂' = a − d̂ + l₂(q̇ − v̂),   d̂' = −l₁(q̇ − v̂).
///
/// Over a sample q is first-order held (q̇ = Δq/dt, a continuous signal) and a zero-order held,
/// so the inputs are constant and the exact solution is x⁺ = x* + Φ(x − x*) with x = (v̂, d̂),
/// Φ = e^{A·dt} and the equilibrium x* = (Δq/dt, a). The deviation form keeps the equilibrium
/// exact in any arithmetic: at rest a fixed-point observer reads v̂ = 0 and d̂ = a, not a
/// value off by the rounding of Φ divided by its distance from 1. 1/dt only appears folded into
/// coefficients of order l₁, l₂.
///
/// ```
/// use ce150_core::{DisturbanceObserver, ObserverConfig};
/// let dob = DisturbanceObserver::<f64>::new(&ObserverConfig { l1: 0.6, l2: 1.7 }, 1e-3).unwrap();
/// let mut s = dob.rest_state(0.2);
/// // A constant disturbance of 0.5 rad/s² (so q̈ = a − 0.5), cancelled by a = 0.5:
/// for _ in 0..60_000 { dob.step(&mut s, 0.2, 0.5); }
/// assert!((dob.estimate(&s, 0.2).disturbance - 0.5).abs() < 1e-9);
/// assert!(DisturbanceObserver::<f64>::new(&ObserverConfig { l1: 0.0, l2: 1.7 }, 1e-3).is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisturbanceObserver<S: Scalar> {
    /// 1/dt, 1/s: the mean velocity w = Δq/dt over the sample.
    inv_dt: S::Gain,
    /// 1 − Φ₀₀.
    c_v: S::Gain,
    /// Φ₀₁.
    p_vd: S::Gain,
    /// Φ₁₀.
    p_dv: S::Gain,
    /// 1 − Φ₁₁.
    c_d: S::Gain,
}

/// Observer state at the last sample seen.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ObserverState<S> {
    /// v̂, rad/s.
    pub velocity: S,
    /// d̂ = τ̂_dis/a_N, rad/s².
    pub disturbance: S,
    /// Δd̂, the disturbance's change over one sample, rad/s²: the extended-state observer's
    /// rate state ([`crate::EsoConfig::rate_bandwidth`]); zero otherwise.
    pub disturbance_change: S,
    /// Position at that sample, rad.
    pub q: S,
    /// Acceleration applied since, rad/s².
    pub a: S,
}

/// What the observer says at one sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate<S> {
    /// τ̂_dis/a_N, rad/s²: the paper's sign, so the commanded acceleration is
    /// q̈_des + `disturbance`.
    pub disturbance: S,
    /// Velocity estimate ẑ₂ + l₂q, rad/s.
    pub velocity: S,
}

impl ObserverConfig {
    /// Checks gains and sample time: finite, positive, and poles well resolved by `dt`
    /// (|λ|·dt ≤ 0.5 for both observer poles).
    pub fn validate(&self, dt: f64) -> Result<(), ConfigError> {
        positive(self.l1, "l1")?;
        positive(self.l2, "l2")?;
        positive(dt, "dt")?;
        // The faster pole of s² + l₂s + l₁ has modulus ≤ max(l₂, √l₁).
        if self.l2 * dt > 0.5 {
            return Err(ConfigError::SampleTimeTooLong("l2"));
        }
        if libm::sqrt(self.l1) * dt > 0.5 {
            return Err(ConfigError::SampleTimeTooLong("l1"));
        }
        Ok(())
    }
}

impl<S: Scalar> DisturbanceObserver<S> {
    /// Builds the observer for sample time `dt` (s), validating the gains.
    pub fn new(cfg: &ObserverConfig, dt: f64) -> Result<Self, ConfigError> {
        cfg.validate(dt)?;
        let (l1, l2) = (cfg.l1, cfg.l2);
        let (phi, _) = zoh(&Matrix2::new(-l2, -1.0, l1, 0.0), dt);
        Ok(Self {
            inv_dt: gain::<S>(1.0 / dt, "dt")?,
            c_v: gain::<S>(1.0 - phi[(0, 0)], "l2")?,
            p_vd: gain::<S>(phi[(0, 1)], "l2")?,
            p_dv: gain::<S>(phi[(1, 0)], "l1")?,
            c_d: gain::<S>(1.0 - phi[(1, 1)], "l1")?,
        })
    }

    /// The state that reads zero velocity and zero disturbance at position `q`.
    pub fn rest_state(&self, q: S) -> ObserverState<S> {
        self.state_at(q, S::ZERO)
    }

    /// The steady state at rest at `q` under a constant `disturbance` (rad/s², paper sign),
    /// balanced by an equal applied acceleration.
    pub fn state_at(&self, q: S, disturbance: S) -> ObserverState<S> {
        ObserverState {
            velocity: S::ZERO,
            disturbance,
            disturbance_change: S::ZERO,
            q,
            a: disturbance,
        }
    }

    /// (v̂, d̂) at the sample whose position is `q`.
    #[inline(always)]
    fn propagate(&self, s: &ObserverState<S>, q: S) -> (S, S) {
        // v̂⁺ = w + Φ₀₀(v̂ − w) + Φ₀₁(d̂ − a), d̂⁺ = a + Φ₁₀(v̂ − w) + Φ₁₁(d̂ − a), w = Δq/dt,
        // in the deviations dv = v̂ − w and dd = d̂ − a: every coefficient multiplies a small
        // difference, none of two nearly cancelling products, and Φᵢᵢ·x is written as
        // x − x.decay_step(1 − Φᵢᵢ) so that deviations die out exactly in fixed point.
        let dv = s.velocity - (q - s.q).scale(self.inv_dt);
        let dd = s.disturbance - s.a;
        let v = s.velocity - dv.decay_step(self.c_v) + dd.scale(self.p_vd);
        let d = s.disturbance - dd.decay_step(self.c_d) + dv.scale(self.p_dv);
        (v, d)
    }

    /// The estimates at the sample whose position is `q`, without changing the state.
    #[inline(always)]
    pub fn estimate(&self, s: &ObserverState<S>, q: S) -> Estimate<S> {
        let (velocity, disturbance) = self.propagate(s, q);
        Estimate {
            disturbance,
            velocity,
        }
    }

    /// Moves the state to the sample whose position is `q` and returns the estimates there.
    #[inline(always)]
    pub fn update(&self, s: &mut ObserverState<S>, q: S) -> Estimate<S> {
        let e = self.estimate(s, q);
        s.velocity = e.velocity;
        s.disturbance = e.disturbance;
        s.q = q;
        e
    }

    /// Records `a`, the acceleration applied from this sample to the next (rad/s², after
    /// saturation).
    #[inline(always)]
    pub fn apply(&self, s: &mut ObserverState<S>, a: S) {
        s.a = a;
    }

    /// The estimates at `q`, then `a` applied: one whole sample.
    #[inline(always)]
    pub fn step(&self, s: &mut ObserverState<S>, q: S, a: S) -> Estimate<S> {
        let e = self.update(s, q);
        self.apply(s, a);
        e
    }
}
