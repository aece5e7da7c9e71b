//! Reference smoothing: a critically damped third-order prefilter ω³/(s + ω)³, discretised
//! exactly, whose state supplies q_ref, q̇_ref and q̈_ref (continuous, so the motors can follow).
//!
//! The state is the cascade of three first-order lags, x₁ → x₂ → x₃ = q_ref, advanced in
//! deviation form x⁺ = r + Φ(x − r). That is the exact zero-order-hold solution, its equilibrium
//! is exact in any arithmetic (a fixed-point Φ cannot leave a steady offset), and every
//! coefficient is at least (ωdt)²/2, so a Q7.24 scalar resolves it; the companion form
//! (q, q̇, q̈) has input coefficients of (ωdt)³/6 ≈ 10⁻⁹ that fixed point rounds to zero.

use crate::error::{ConfigError, coefficient, gain, positive};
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
pub struct ReferenceFilter<S: Scalar> {
    /// Φ = e^{A·dt} of the cascade: p = e^{−ωdt} on the diagonal (stored as c = 1 − p), ωdt·p
    /// below it, (ωdt)²/2·p in the corner.
    c: S::Gain,
    ap: S::Gain,
    a2p: S::Gain,
    w: S::Gain,
    w2: S::Gain,
    min: S,
    max: S,
}

/// Filter state: the three cascaded lags, rad (x₃ is q_ref), and the last good raw reference.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ReferenceState<S> {
    /// x₁, x₂, x₃, rad.
    pub lags: [S; 3],
    /// The last good raw reference after clamping, rad: what a non-finite (or flagged)
    /// reference is replaced by.
    pub last: S,
}

/// What the filter supplies at a sample.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Smoothed<S> {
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
        let a = w * dt;
        let p = libm::exp(-a);
        let (b, lo, hi) = ("reference_bandwidth", "reference_min", "reference_max");
        Ok(Self {
            c: gain::<S>(1.0 - p, b)?,
            ap: gain::<S>(a * p, b)?,
            a2p: gain::<S>(0.5 * a * a * p, b)?,
            w: gain::<S>(w, b)?,
            w2: gain::<S>(w * w, b)?,
            min: coefficient(cfg.min, lo)?,
            max: coefficient(cfg.max, hi)?,
        })
    }

    /// At rest at `q` (clamped to the range), which is also the reference held until a good
    /// one arrives.
    pub fn rest_state(&self, q: S) -> ReferenceState<S> {
        let q = q.clamp_to(self.min, self.max);
        ReferenceState {
            lags: [q; 3],
            last: q,
        }
    }

    /// The range references are clamped to, (min, max), rad.
    #[inline(always)]
    pub fn range(&self) -> (S, S) {
        (self.min, self.max)
    }

    /// q_ref, q̇_ref, q̈_ref of a state: q = x₃, q̇ = ω(x₂ − x₃), q̈ = ω²(x₁ − 2x₂ + x₃).
    #[inline(always)]
    pub fn output(&self, s: &ReferenceState<S>) -> Smoothed<S> {
        let [x1, x2, x3] = s.lags;
        Smoothed {
            q: x3,
            qd: (x2 - x3).scale(self.w),
            qdd: ((x1 - x2) - (x2 - x3)).scale(self.w2),
        }
    }

    /// Clamps a raw reference to the range; a non-finite one (floats) becomes `fallback`.
    #[inline(always)]
    pub fn clamp(&self, r: S, fallback: S) -> S {
        // In range (the common case) costs two comparisons, which NaN fails.
        if (r >= self.min) & (r <= self.max) {
            r
        } else if !r.is_finite() {
            fallback
        } else if r > self.max {
            self.max
        } else {
            self.min
        }
    }

    /// Advances the filter by one sample toward the raw reference `r` (clamped here; a
    /// non-finite one holds the last good reference) and returns the new q_ref, q̇_ref, q̈_ref.
    #[inline(always)]
    pub fn advance(&self, s: &mut ReferenceState<S>, r: S) -> Smoothed<S> {
        self.advance_checked(s, r, true)
    }

    /// [`ReferenceFilter::advance`], with `r_ok = false` marking `r` as bad whatever its value
    /// (a fixed-point reference converted from a NaN reads 0 rad, inside the range): the last
    /// good reference is held.
    #[inline(always)]
    pub fn advance_checked(&self, s: &mut ReferenceState<S>, r: S, r_ok: bool) -> Smoothed<S> {
        let r = if r_ok { self.clamp(r, s.last) } else { s.last };
        s.last = r;
        let [x1, x2, x3] = s.lags;
        let (d1, d2, d3) = (x1 - r, x2 - r, x3 - r);
        // r + p·d written as x − d.decay_step(1 − p): in fixed point each lag settles on r
        // exactly.
        s.lags = [
            x1 - d1.decay_step(self.c),
            x2 - d2.decay_step(self.c) + d1.scale(self.ap),
            x3 - d3.decay_step(self.c) + d1.scale(self.a2p) + d2.scale(self.ap),
        ];
        self.output(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The step response of ω³/(s + ω)³ at the samples, exactly (the hold is exact for a
    /// constant input): q = 1 − e^{−ωt}(1 + ωt + (ωt)²/2), q̇ = ω(ωt)²/2 e^{−ωt},
    /// q̈ = ω²(ωt − (ωt)²/2) e^{−ωt}.
    #[test]
    fn step_response_is_the_analytic_one() {
        let (w, dt) = (2.0, 1e-3);
        let f = ReferenceFilter::<f64>::new(
            &ReferenceConfig {
                bandwidth: w,
                min: -10.0,
                max: 10.0,
            },
            dt,
        )
        .unwrap();
        let mut s = f.rest_state(0.0);
        for k in 1..=5000 {
            let o = f.advance(&mut s, 1.0);
            let x = w * k as f64 * dt;
            let e = (-x).exp();
            assert!(
                (o.q - (1.0 - e * (1.0 + x + 0.5 * x * x))).abs() < 1e-12,
                "{k}"
            );
            assert!((o.qd - w * 0.5 * x * x * e).abs() < 1e-11, "{k}");
            assert!((o.qdd - w * w * (x - 0.5 * x * x) * e).abs() < 1e-10, "{k}");
        }
        // Clamped, and a NaN holds the last good (clamped) reference, not the filter's output.
        let o = f.advance(&mut s, 50.0);
        assert!(o.q < 10.0);
        let mut held = s;
        let _ = f.advance(&mut held, f64::NAN);
        let _ = f.advance(&mut s, 10.0);
        assert_eq!(held, s);
        let _ = f.advance_checked(&mut held, 0.0, false);
        let _ = f.advance(&mut s, 10.0);
        assert_eq!(held, s);
        assert_eq!(s.last, 10.0);
    }
}
