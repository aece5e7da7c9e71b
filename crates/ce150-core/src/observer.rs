//! The disturbance observer of eqs (28)–(35), in acceleration units, discretised exactly.
//!
//! Exact under the signals' real hold: the applied acceleration a is held over the sample by
//! the controller (zero-order hold), while the position q is a continuous signal, taken as
//! linear between samples (first-order hold). The update from k to k+1 therefore has a term in
//! q_{k+1}, applied when that sample arrives; a plain ZOH of q would leave the state half a
//! sample behind the l₁q feedthrough (7° of phase at l₁ = 25, ω = 0.1 rad/s).

use nalgebra::Matrix2;

use crate::discretize::foh;
use crate::error::{ConfigError, positive};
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

/// Discrete disturbance observer, coefficients computed once:
/// z_{k+1} = Φz_k + Γ₀q_k + Γ₁q_{k+1} + Γ_a a_k.
///
/// Continuous form (32)–(33) with a = τ/a_N the acceleration applied over the sample:
/// ż₁ = −l₁(z₂ + l₂q), ż₂ = z₁ − l₂z₂ + (l₁ − l₂²)q + a. The estimates are
/// ϑ̂ = z₁ + l₁q (so the disturbance τ̂_dis/a_N = −ϑ̂) and v̂ = z₂ + l₂q.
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
pub struct DisturbanceObserver<S> {
    phi: [[S; 2]; 2],
    /// Γ₀ (q_k), Γ_a (a_k) columns: [[q0, a], [q0, a]].
    gamma: [[S; 2]; 2],
    /// Γ₁, the q_{k+1} column.
    gamma_next: [S; 2],
    l1: S,
    l2: S,
}

/// Observer state: (z₁, z₂) propagated to the current sample except for the Γ₁q term of the
/// sample not yet seen.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ObserverState<S> {
    /// z₁ − Γ₁[0]·q, where z₁ = ϑ̂ − l₁q, rad/s².
    pub z1: S,
    /// z₂ − Γ₁[1]·q, where z₂ = v̂ − l₂q, rad/s.
    pub z2: S,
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
        let a = Matrix2::new(0.0, -l1, 1.0, -l2);
        let b = Matrix2::new(-l1 * l2, 0.0, l1 - l2 * l2, 1.0);
        let (phi, psi, lam) = foh(&a, dt);
        // q enters first-order held, a zero-order held.
        let g_q0 = (psi - lam) * b.column(0);
        let g_q1 = lam * b.column(0);
        let g_a = psi * b.column(1);
        let c = S::from_f64;
        Ok(Self {
            phi: [
                [c(phi[(0, 0)]), c(phi[(0, 1)])],
                [c(phi[(1, 0)]), c(phi[(1, 1)])],
            ],
            gamma: [[c(g_q0[0]), c(g_a[0])], [c(g_q0[1]), c(g_a[1])]],
            gamma_next: [c(g_q1[0]), c(g_q1[1])],
            l1: c(l1),
            l2: c(l2),
        })
    }

    /// The state that reads zero velocity and zero disturbance at position `q`.
    pub fn rest_state(&self, q: S) -> ObserverState<S> {
        self.state_at(q, S::ZERO)
    }

    /// The steady state at rest at `q` under a constant `disturbance` (rad/s², paper sign).
    pub fn state_at(&self, q: S, disturbance: S) -> ObserverState<S> {
        let g = &self.gamma_next;
        ObserverState {
            z1: -(disturbance + self.l1 * q) - g[0] * q,
            z2: -(self.l2 * q) - g[1] * q,
        }
    }

    /// (z₁, z₂) at the sample whose position is `q`.
    #[inline]
    fn z(&self, s: &ObserverState<S>, q: S) -> (S, S) {
        (s.z1 + self.gamma_next[0] * q, s.z2 + self.gamma_next[1] * q)
    }

    /// The estimates at the current sample, from the state and the measured position `q`.
    #[inline]
    pub fn estimate(&self, s: &ObserverState<S>, q: S) -> Estimate<S> {
        let (z1, z2) = self.z(s, q);
        Estimate {
            disturbance: -(z1 + self.l1 * q),
            velocity: z2 + self.l2 * q,
        }
    }

    /// Advances the state over one sample with `q` the measured position and `a` the
    /// acceleration applied over the sample (rad/s², after saturation).
    #[inline]
    pub fn advance(&self, s: &mut ObserverState<S>, q: S, a: S) {
        let (z1, z2) = self.z(s, q);
        let (p, g) = (&self.phi, &self.gamma);
        let n1 = p[0][0] * z1 + p[0][1] * z2 + g[0][0] * q + g[0][1] * a;
        let n2 = p[1][0] * z1 + p[1][1] * z2 + g[1][0] * q + g[1][1] * a;
        *s = ObserverState { z1: n1, z2: n2 };
    }

    /// [`estimate`](Self::estimate) at this sample, then [`advance`](Self::advance).
    #[inline]
    pub fn step(&self, s: &mut ObserverState<S>, q: S, a: S) -> Estimate<S> {
        let e = self.estimate(s, q);
        self.advance(s, q, a);
        e
    }
}
