//! An extended-state observer (ESO) for quantised, noisy encoders: position, velocity and the
//! generalised disturbance as three states, the measurement entering only through the
//! innovation. Unlike the paper's reduced-order observer (`observer.rs`), whose velocity and
//! disturbance estimates follow the measured position with a flat gain at high frequency (l₂ and
//! l₁: every encoder count is passed on in full), the ESO's estimates roll off as 1/ω above its
//! bandwidth, so quantisation and noise reach the command attenuated.

use nalgebra::{Matrix3, RowVector3, Vector3};

use crate::error::{ConfigError, gain, positive};
use crate::observer::{Estimate, ObserverState};
use crate::scalar::Scalar;

/// ESO settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EsoConfig {
    /// ω_o, rad/s: the observer's three error poles sit at e^(−ω_o·dt) (a continuous triple
    /// pole at −ω_o).
    pub bandwidth: f64,
}

/// The discrete ESO, gains computed once.
///
/// Model q̈ = a − d, ḋ = 0 with the applied acceleration a held over the sample. Each sample
/// predicts x⁻ = A x + B a with x = (q̂, v̂, d̂) and corrects with the innovation
/// ε = q − q̂⁻: x = x⁻ + G ε. G places the three eigenvalues of (I − G C)A at e^(−ω_o·dt)
/// (Ackermann's formula on the pair (A, CA)). At rest with a = d̂ the prediction is exact, so
/// the equilibrium holds in any arithmetic.
///
/// ```
/// use ce150_core::{Eso, EsoConfig};
/// let eso = Eso::<f64>::new(&EsoConfig { bandwidth: 20.0 }, 1e-3).unwrap();
/// let mut s = eso.state_at(0.2, 0.0);
/// // A constant disturbance of 0.5 rad/s² (q̈ = a − 0.5), cancelled by a = 0.5: q stays.
/// for _ in 0..5_000 { eso.update(&mut s, 0.2); eso.apply(&mut s, 0.5); }
/// assert!((eso.estimate(&s).disturbance - 0.5).abs() < 1e-9);
/// assert!(Eso::<f64>::new(&EsoConfig { bandwidth: 0.0 }, 1e-3).is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Eso<S: Scalar> {
    /// dt, s.
    dt: S::Gain,
    /// dt²/2, s².
    half_dt2: S::Gain,
    /// Innovation gains on q̂, v̂ (1/s) and d̂ (1/s², sign included: d̂ += g_d·ε).
    g_q: S::Gain,
    g_v: S::Gain,
    g_d: S::Gain,
}

impl EsoConfig {
    /// Checks the bandwidth: finite, positive, resolved by `dt` (ω_o·dt ≤ 0.5).
    pub fn validate(&self, dt: f64) -> Result<(), ConfigError> {
        positive(self.bandwidth, "eso_bandwidth")?;
        positive(dt, "dt")?;
        if self.bandwidth * dt > 0.5 {
            return Err(ConfigError::SampleTimeTooLong("eso_bandwidth"));
        }
        Ok(())
    }

    /// The innovation gains (q̂, v̂, d̂) for sample time `dt`, f64.
    pub fn gains(&self, dt: f64) -> [f64; 3] {
        let a = Matrix3::new(1.0, dt, -0.5 * dt * dt, 0.0, 1.0, -dt, 0.0, 0.0, 1.0);
        let c = RowVector3::new(1.0, 0.0, 0.0);
        // Eigenvalues of A − G(CA): Ackermann on (A, CA), G = φ(A) O⁻¹ e₃,
        // O = [CA; CA²; CA³], φ(z) = (z − p)³.
        let ca = c * a;
        let o = Matrix3::from_rows(&[ca, ca * a, ca * a * a]);
        let p = libm::exp(-self.bandwidth * dt);
        let m = a - Matrix3::identity() * p;
        let phi = m * m * m;
        let g = match o.try_inverse() {
            Some(oi) => phi * oi * Vector3::new(0.0, 0.0, 1.0),
            None => Vector3::zeros(),
        };
        [g[0], g[1], g[2]]
    }
}

impl<S: Scalar> Eso<S> {
    /// Builds the observer for sample time `dt` (s), validating the bandwidth.
    pub fn new(cfg: &EsoConfig, dt: f64) -> Result<Self, ConfigError> {
        cfg.validate(dt)?;
        let [g_q, g_v, g_d] = cfg.gains(dt);
        let field = "eso_bandwidth";
        Ok(Self {
            dt: gain::<S>(dt, "dt")?,
            half_dt2: gain::<S>(0.5 * dt * dt, "dt")?,
            g_q: gain::<S>(g_q, field)?,
            g_v: gain::<S>(g_v, field)?,
            g_d: gain::<S>(g_d, field)?,
        })
    }

    /// The steady state at rest at `q` under a constant `disturbance` (rad/s², paper sign),
    /// balanced by an equal applied acceleration. `q` of the state is the position estimate.
    pub fn state_at(&self, q: S, disturbance: S) -> ObserverState<S> {
        ObserverState {
            velocity: S::ZERO,
            disturbance,
            q,
            a: disturbance,
        }
    }

    /// The estimates held in the state.
    #[inline(always)]
    pub fn estimate(&self, s: &ObserverState<S>) -> Estimate<S> {
        Estimate {
            disturbance: s.disturbance,
            velocity: s.velocity,
        }
    }

    /// Predicts over the sample just ended and corrects with the position `q` (rad) measured
    /// now; returns the estimates.
    #[inline(always)]
    pub fn update(&self, s: &mut ObserverState<S>, q: S) -> Estimate<S> {
        let net = s.a - s.disturbance;
        let q_pred = s.q + s.velocity.scale(self.dt) + net.scale(self.half_dt2);
        let v_pred = s.velocity + net.scale(self.dt);
        let innovation = q - q_pred;
        s.q = q_pred + innovation.scale(self.g_q);
        s.velocity = v_pred + innovation.scale(self.g_v);
        s.disturbance = s.disturbance + innovation.scale(self.g_d);
        self.estimate(s)
    }

    /// Records `a`, the acceleration applied from this sample to the next (rad/s², after
    /// saturation).
    #[inline(always)]
    pub fn apply(&self, s: &mut ObserverState<S>, a: S) {
        s.a = a;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Controller, ControllerConfig, DobSmcConfig, LawConfig, Params, Preset};

    /// The `robust` preset's new settings are refused by name, like every other.
    #[test]
    fn bad_settings_are_refused_by_name() {
        let base = ControllerConfig::preset(Preset::Robust, &Params::default());
        let with = |f: &dyn Fn(&mut DobSmcConfig)| {
            let mut c = base;
            if let LawConfig::DobSmc(d) = &mut c.azimuth.law {
                f(d);
            }
            Controller::<f64>::new(&c, 1e-3).err()
        };
        let eso = |bandwidth| move |d: &mut DobSmcConfig| d.eso = Some(EsoConfig { bandwidth });
        let filter = |tn| {
            move |d: &mut DobSmcConfig| {
                if let Some(a) = &mut d.actuator {
                    a.filter_time_constant = tn;
                }
            }
        };
        assert_eq!(with(&|_| {}), None);
        assert_eq!(
            with(&eso(-1.0)),
            Some(ConfigError::NonPositive("eso_bandwidth"))
        );
        assert_eq!(
            with(&eso(f64::NAN)),
            Some(ConfigError::NonFinite("eso_bandwidth"))
        );
        assert_eq!(
            with(&eso(600.0)),
            Some(ConfigError::SampleTimeTooLong("eso_bandwidth"))
        );
        assert_eq!(
            with(&filter(-0.01)),
            Some(ConfigError::Negative("filter_time_constant"))
        );
        assert_eq!(
            with(&filter(f64::INFINITY)),
            Some(ConfigError::NonFinite("filter_time_constant"))
        );
        assert_eq!(
            with(&filter(1.5e-3)),
            Some(ConfigError::SampleTimeTooLong("filter_time_constant"))
        );
    }

    /// The error dynamics' eigenvalues are where the design put them: the characteristic
    /// polynomial of (I − GC)A is (z − p)³.
    #[test]
    fn the_poles_are_placed() {
        let dt = 1e-3;
        let cfg = EsoConfig { bandwidth: 30.0 };
        let [g0, g1, g2] = cfg.gains(dt);
        let a = Matrix3::new(1.0, dt, -0.5 * dt * dt, 0.0, 1.0, -dt, 0.0, 0.0, 1.0);
        let g = Vector3::new(g0, g1, g2);
        let c = RowVector3::new(1.0, 0.0, 0.0);
        let f = (Matrix3::identity() - g * c) * a;
        let p = libm::exp(-30.0 * dt);
        let m = f - Matrix3::identity() * p;
        // Cayley–Hamilton: (F − pI)³ = 0 when every eigenvalue is p.
        let r = m * m * m;
        assert!(r.norm() < 1e-12, "{r}");
        // A disturbance step is learned: d̂ takes the sign of the paper's τ_dis.
        let eso = Eso::<f64>::new(&cfg, dt).unwrap();
        let mut s = eso.state_at(0.0, 0.0);
        let (mut q, mut v) = (0.0, 0.0);
        for _ in 0..2000 {
            eso.apply(&mut s, 0.0);
            // q̈ = a − d with d = 1 rad/s² and a = 0, over one sample.
            q += v * dt - 0.5 * dt * dt;
            v -= dt;
            eso.update(&mut s, q);
        }
        assert!((eso.estimate(&s).disturbance - 1.0).abs() < 1e-6);
        assert!((s.velocity - v).abs() < 1e-6);
    }
}
