//! The propeller law τ = a ω|ω| + b ω (model.md §2: the paper's quadratic made odd) and its
//! static inverse, the map from a torque demand to a motor command.

use crate::error::{ConfigError, coefficient, gain};
use crate::scalar::Scalar;

/// Propeller torque law τ(ω) = a ω|ω| + b ω; `a` in N·m/MU², `b` in N·m/MU.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Propeller {
    /// Quadratic coefficient, N·m/MU² (> 0).
    pub a: f64,
    /// Linear coefficient, N·m/MU (≥ 0).
    pub b: f64,
}

impl Propeller {
    /// Torque at speed `w` (MU), N·m.
    pub fn torque(&self, w: f64) -> f64 {
        self.a * w * w.abs() + self.b * w
    }

    /// The speed (MU) whose torque is `tau` (N·m): the exact inverse of [`Propeller::torque`].
    pub fn speed_for(&self, tau: f64) -> f64 {
        let m = (libm::sqrt(self.b * self.b + 4.0 * self.a * tau.abs()) - self.b) / (2.0 * self.a);
        if tau < 0.0 { -m } else { m }
    }

    /// Precomputed coefficients of the law and its inverse in scalar `S`, scaled so that they
    /// act on torques expressed as accelerations of inertia `a_n` (τ / a_N, rad/s²).
    /// [`ConfigError::Unrepresentable`] (`propeller_a`) when `S` cannot hold a coefficient.
    pub fn in_acceleration_units<S: Scalar>(
        &self,
        a_n: f64,
    ) -> Result<PropellerMap<S>, ConfigError> {
        // τ/a_N = (a/a_N) ω|ω| + (b/a_N) ω. The inverse ω = (√(b² + 4a·a_N·acc) − b)/2a is
        // written as √(h + g·acc) − off with h = (b/2a)², g = a_N/a and off = b/2a: one
        // product, and the root's argument is (b/2a + ω)², at most (off + 2)² since demands are
        // clamped to the acceleration at twice full speed (the command saturates long before).
        let limit = (4.0 * self.a + 2.0 * self.b) / a_n;
        let off = self.b / (2.0 * self.a);
        let (h, g) = (off * off, a_n / self.a);
        let (k, q) = (
            |x: f64| coefficient::<S>(x, "propeller_a"),
            |x: f64| gain::<S>(x, "propeller_a"),
        );
        Ok(PropellerMap {
            qa: q(self.a / a_n)?,
            qb: k(self.b / a_n)?,
            qa_sum: q(0.25 * self.a / a_n)?,
            qb_sum: k(0.5 * self.b / a_n)?,
            h: k(h)?,
            g: q(g)?,
            off: k(off)?,
            limit: k(limit)?,
        })
    }
}

/// The propeller law and its inverse between speed (MU) and acceleration (rad/s²) for one axis,
/// with no run-time division.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PropellerMap<S: Scalar> {
    qa: S::Gain,
    qb: S,
    /// qa/4 and qb/2: the acceleration at the mean of two speeds from their sum.
    qa_sum: S::Gain,
    qb_sum: S,
    h: S,
    g: S::Gain,
    off: S,
    limit: S,
}

impl<S: Scalar> PropellerMap<S> {
    /// Acceleration produced at speed `w`: (a ω|ω| + b ω)/a_N, rad/s².
    #[inline(always)]
    pub fn acceleration(&self, w: S) -> S {
        (w.abs().scale(self.qa) + self.qb) * w
    }

    /// Acceleration at the mean speed (w₀ + w₁)/2, from the sum with the halving folded into
    /// the coefficients, rad/s².
    #[inline(always)]
    pub fn mean_acceleration(&self, w0: S, w1: S) -> S {
        let s = w0 + w1;
        (s.abs().scale(self.qa_sum) + self.qb_sum) * s
    }

    /// Speed (MU) that produces acceleration `acc` (rad/s²): the exact inverse for demands up
    /// to the acceleration at twice full speed; beyond, that speed (the command saturates).
    #[inline(always)]
    pub fn speed_for(&self, acc: S) -> S {
        // |acc| ≥ 0; the comparison also sends NaN to the limit.
        let x = acc.abs();
        let x = if x < self.limit { x } else { self.limit };
        let m = (self.h + x.scale(self.g)).sqrt() - self.off;
        m.with_sign_of(acc)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_is_exact_both_signs() {
        let p = Propeller {
            a: 0.105,
            b: 0.00936,
        };
        for w in [-1.0, -0.4, -1e-3, 0.0, 1e-3, 0.2, 0.561, 1.0] {
            assert!((p.speed_for(p.torque(w)) - w).abs() < 1e-12);
            let m = p.in_acceleration_units::<f64>(4.37e-3).unwrap();
            let acc = m.acceleration(w);
            assert!((acc - p.torque(w) / 4.37e-3).abs() < 1e-9);
            assert!((m.speed_for(acc) - w).abs() < 1e-12);
        }
        // Beyond the clamp: twice full speed, either sign.
        let m = p.in_acceleration_units::<f64>(4.37e-3).unwrap();
        assert!((m.speed_for(1e6) - 2.0).abs() < 1e-12);
        assert!((m.speed_for(-1e6) + 2.0).abs() < 1e-12);
    }

    #[test]
    fn mean_acceleration_is_the_acceleration_at_the_mean_speed() {
        let p = Propeller {
            a: 0.105,
            b: 0.00936,
        };
        let m = p.in_acceleration_units::<f64>(4.37e-3).unwrap();
        for (w0, w1) in [
            (0.0, 0.0),
            (0.3, 0.5),
            (-0.2, 0.6),
            (-1.0, -0.9),
            (1.0, 1.0),
        ] {
            let want = m.acceleration(0.5 * (w0 + w1));
            assert!((m.mean_acceleration(w0, w1) - want).abs() <= 1e-12 * want.abs().max(1.0));
        }
    }

    #[test]
    fn a_purely_quadratic_law_inverts_too() {
        let p = Propeller { a: 0.05, b: 0.0 };
        let m = p.in_acceleration_units::<f64>(4.37e-3).unwrap();
        for w in [-1.5, -0.3, 0.0, 0.7, 1.0] {
            assert!((m.speed_for(m.acceleration(w)) - w).abs() < 1e-12, "{w}");
        }
    }
}
