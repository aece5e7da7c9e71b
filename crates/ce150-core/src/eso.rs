//! An extended-state observer (ESO) for quantised, noisy encoders: position, velocity and the
//! generalised disturbance as three states, the measurement entering only through the
//! innovation. Unlike the paper's reduced-order observer (`observer.rs`), whose velocity and
//! disturbance estimates follow the measured position with a flat gain at high frequency (l₂ and
//! l₁: every encoder count is passed on in full), the ESO's estimates roll off as 1/ω above its
//! bandwidth, so quantisation and noise reach the command attenuated.
//!
//! With `rate_bandwidth` set the disturbance is modelled as a ramp (a fourth state, its rate):
//! the generalised-PI observer. On a disturbance of low frequency ω a constant model's estimate
//! is off by about 3ω/ω_o of it, the ramp model's (poles (s + ω_o)³(s + ω_r)) by about
//! 3ω²(ω_o + ω_r)/(ω_o²ω_r), so a slow gust is followed at a bandwidth low enough to keep the
//! encoder's quantum out of the command (when ω_r is not far below the gust's frequency).

use nalgebra::{Matrix3, Matrix4, RowVector3, RowVector4, Vector3, Vector4};

use crate::error::{ConfigError, gain, non_negative, positive};
use crate::observer::{Estimate, ObserverState};
use crate::scalar::Scalar;

/// ESO settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EsoConfig {
    /// ω_o, rad/s: the observer's three error poles sit at e^(−ω_o·dt) (a continuous triple
    /// pole at −ω_o).
    pub bandwidth: f64,
    /// ω_r, rad/s: with a positive value the disturbance is a ramp (ḋ = r, ṙ = 0), its rate
    /// estimated as a fourth state whose error pole sits at e^(−ω_r·dt); 0 models it as a
    /// constant (three states). Default 0.
    pub rate_bandwidth: f64,
}

/// The discrete ESO, gains computed once.
///
/// Model q̈ = a − d, ḋ = 0 with the applied acceleration a held over the sample. Each sample
/// predicts x⁻ = A x + B a with x = (q̂, v̂, d̂) and corrects with the innovation
/// ε = q − q̂⁻: x = x⁻ + G ε. G places the three eigenvalues of (I − G C)A at e^(−ω_o·dt)
/// (Ackermann's formula on the pair (A, CA)). At rest with a = d̂ the prediction is exact, so
/// the equilibrium holds in any arithmetic.
///
/// With a rate (`rate_bandwidth` > 0) the state has a fourth entry, Δd̂, the disturbance's
/// change over one sample (rad/s², so that it needs no product): d̂⁻ = d̂ + Δd̂, Δd̂⁻ = Δd̂,
/// and the fourth eigenvalue sits at e^(−ω_r·dt). Within the sample the position and velocity
/// see the disturbance held (a model error per sample of r·dt²/2 in v̂ and r·dt³/6 in q̂:
/// at r = 10 rad/s³ and 1 kHz, 5·10⁻⁶ rad/s and 2·10⁻⁹ rad). Without a rate the update is the
/// three-state one.
///
/// ```
/// use ce150_core::{Eso, EsoConfig};
/// let eso = Eso::<f64>::new(&EsoConfig::constant(20.0), 1e-3).unwrap();
/// let mut s = eso.state_at(0.2, 0.0);
/// // A constant disturbance of 0.5 rad/s² (q̈ = a − 0.5), cancelled by a = 0.5: q stays.
/// for _ in 0..5_000 { eso.update(&mut s, 0.2); eso.apply(&mut s, 0.5); }
/// assert!((eso.estimate(&s).disturbance - 0.5).abs() < 1e-9);
/// assert!(Eso::<f64>::new(&EsoConfig::constant(0.0), 1e-3).is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Eso<S: Scalar> {
    /// dt, s.
    dt: S::Gain,
    /// dt²/2, s².
    half_dt2: S::Gain,
    /// Innovation gains on q̂, v̂ (1/s), d̂ (1/s², sign included: d̂ += g_d·ε) and Δd̂ (1/s²).
    g_q: S::Gain,
    g_v: S::Gain,
    g_d: S::Gain,
    g_r: S::Gain,
    /// Whether the rate state runs (ω_r > 0): without it the three-state update skips its
    /// product.
    rate: bool,
}

impl EsoConfig {
    /// The three-state observer of bandwidth ω_o (rad/s), the disturbance held constant.
    pub const fn constant(bandwidth: f64) -> Self {
        Self {
            bandwidth,
            rate_bandwidth: 0.0,
        }
    }

    /// Checks the bandwidths: finite, ω_o positive and ω_r ≥ 0, resolved by `dt`
    /// (ω·dt ≤ 0.5).
    pub fn validate(&self, dt: f64) -> Result<(), ConfigError> {
        positive(self.bandwidth, "eso_bandwidth")?;
        non_negative(self.rate_bandwidth, "eso_rate_bandwidth")?;
        positive(dt, "dt")?;
        if self.bandwidth * dt > 0.5 {
            return Err(ConfigError::SampleTimeTooLong("eso_bandwidth"));
        }
        if self.rate_bandwidth * dt > 0.5 {
            return Err(ConfigError::SampleTimeTooLong("eso_rate_bandwidth"));
        }
        Ok(())
    }

    /// The innovation gains (q̂, v̂, d̂, Δd̂) for sample time `dt`, f64.
    pub fn gains(&self, dt: f64) -> [f64; 4] {
        if self.rate_bandwidth > 0.0 {
            self.gains_with_rate(dt)
        } else {
            let [g0, g1, g2] = self.gains_constant(dt);
            [g0, g1, g2, 0.0]
        }
    }

    /// The four-state design: Ackermann on (A, CA), φ(z) = (z − p)³(z − p_r).
    fn gains_with_rate(&self, dt: f64) -> [f64; 4] {
        #[rustfmt::skip]
        let a = Matrix4::new(
            1.0, dt, -0.5 * dt * dt, 0.0,
            0.0, 1.0, -dt, 0.0,
            0.0, 0.0, 1.0, 1.0,
            0.0, 0.0, 0.0, 1.0,
        );
        let ca = RowVector4::new(1.0, 0.0, 0.0, 0.0) * a;
        let o = Matrix4::from_rows(&[ca, ca * a, ca * a * a, ca * a * a * a]);
        let p = libm::exp(-self.bandwidth * dt);
        let pr = libm::exp(-self.rate_bandwidth * dt);
        let m = a - Matrix4::identity() * p;
        let phi = m * m * m * (a - Matrix4::identity() * pr);
        let g = match o.try_inverse() {
            Some(oi) => phi * oi * Vector4::new(0.0, 0.0, 0.0, 1.0),
            None => Vector4::zeros(),
        };
        [g[0], g[1], g[2], g[3]]
    }

    fn gains_constant(&self, dt: f64) -> [f64; 3] {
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
        let [g_q, g_v, g_d, g_r] = cfg.gains(dt);
        // The rate's pole moves all four gains: where the three-state observer's would fit
        // `S`, a gain that does not is the rate's doing.
        let fits = |g: [f64; 3]| g.iter().all(|&g| gain::<S>(g, "").is_ok());
        let field = if cfg.rate_bandwidth > 0.0
            && fits(EsoConfig::constant(cfg.bandwidth).gains_constant(dt))
        {
            "eso_rate_bandwidth"
        } else {
            "eso_bandwidth"
        };
        Ok(Self {
            dt: gain::<S>(dt, "dt")?,
            half_dt2: gain::<S>(0.5 * dt * dt, "dt")?,
            g_q: gain::<S>(g_q, field)?,
            g_v: gain::<S>(g_v, field)?,
            g_d: gain::<S>(g_d, field)?,
            g_r: gain::<S>(g_r, "eso_rate_bandwidth")?,
            rate: cfg.rate_bandwidth > 0.0,
        })
    }

    /// The steady state at rest at `q` under a constant `disturbance` (rad/s², paper sign),
    /// balanced by an equal applied acceleration. `q` of the state is the position estimate.
    pub fn state_at(&self, q: S, disturbance: S) -> ObserverState<S> {
        ObserverState {
            velocity: S::ZERO,
            disturbance,
            disturbance_change: S::ZERO,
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
        if self.rate {
            s.disturbance = s.disturbance + s.disturbance_change;
            s.disturbance_change = s.disturbance_change + innovation.scale(self.g_r);
        }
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
        let eso =
            |bandwidth| move |d: &mut DobSmcConfig| d.eso = Some(EsoConfig::constant(bandwidth));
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
        let cfg = EsoConfig::constant(30.0);
        let [g0, g1, g2, _] = cfg.gains(dt);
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

    /// With the rate state: the four eigenvalues of (I − GC)A are the three at e^(−ω_o·dt)
    /// and one at e^(−ω_r·dt) ((F − pI)³(F − p_r I) = 0); the constant design has no rate
    /// gain.
    #[test]
    fn the_rate_pole_is_placed() {
        let dt = 1e-3;
        let cfg = EsoConfig {
            bandwidth: 20.0,
            rate_bandwidth: 5.0,
        };
        let g = cfg.gains(dt);
        // The model written out again from the update's equations, not taken from the design:
        // the e⁺ = F e check below then ties the update to it independently.
        #[rustfmt::skip]
        let a = Matrix4::new(
            1.0, dt, -0.5 * dt * dt, 0.0,
            0.0, 1.0, -dt, 0.0,
            0.0, 0.0, 1.0, 1.0,
            0.0, 0.0, 0.0, 1.0,
        );
        let c = RowVector4::new(1.0, 0.0, 0.0, 0.0);
        let f = (Matrix4::identity() - Vector4::new(g[0], g[1], g[2], g[3]) * c) * a;
        let m = f - Matrix4::identity() * libm::exp(-20.0 * dt);
        let r = m * m * m * (f - Matrix4::identity() * libm::exp(-5.0 * dt));
        assert!(r.norm() < 1e-12, "{r}");
        // (F − pI)³(F − p_r I) = 0 does not fix which root is triple: the trace does.
        let trace = 3.0 * libm::exp(-20.0 * dt) + libm::exp(-5.0 * dt);
        assert!((f.trace() - trace).abs() < 1e-12, "{}", f.trace());
        // The update is that design: an initial estimation error of a plant at rest
        // (q = v = d = 0, a = 0, so the model is exact) evolves as e⁺ = F e.
        let eso = Eso::<f64>::new(&cfg, dt).unwrap();
        let mut s = eso.state_at(0.0, 0.0);
        (s.q, s.velocity, s.disturbance, s.disturbance_change) = (1e-3, 0.1, 0.5, 0.01);
        let mut e = Vector4::new(1e-3, 0.1, 0.5, 0.01);
        for _ in 0..50 {
            eso.apply(&mut s, 0.0);
            eso.update(&mut s, 0.0);
            e = f * e;
            let got = Vector4::new(s.q, s.velocity, s.disturbance, s.disturbance_change);
            assert!(
                (got - e).norm() <= 1e-12 * (1.0 + e.norm()),
                "{got} against {e}"
            );
        }
        // The rate is corrected the way d̂ is: a position above the prediction is less
        // disturbance (q̈ = a − d).
        assert!(g[3] < 0.0 && g[2] < 0.0);
        assert_eq!(EsoConfig::constant(20.0).gains(dt)[3], 0.0);
    }

    /// A disturbance ramping at 2 rad/s³ (q̈ = a − d, d = 2t, a = 0): the rate model follows it
    /// with no lag and learns its rate, the constant model lags it by r·3/ω_o (its type-1 error;
    /// 0.3 rad/s² at ω_o = 20).
    #[test]
    fn a_ramp_is_followed_without_lag() {
        let dt = 1e-3;
        let run = |cfg: EsoConfig| {
            let eso = Eso::<f64>::new(&cfg, dt).unwrap();
            let mut s = eso.state_at(0.0, 0.0);
            let (mut q, mut v, mut t) = (0.0, 0.0, 0.0);
            for _ in 0..4000 {
                eso.apply(&mut s, 0.0);
                // Exact over the sample: d = 2t, so q̈ = −2t.
                q += v * dt - 2.0 * (t * dt * dt / 2.0 + dt * dt * dt / 6.0);
                v -= 2.0 * (t * dt + dt * dt / 2.0);
                t += dt;
                eso.update(&mut s, q);
            }
            (
                eso.estimate(&s).disturbance - 2.0 * t,
                s.disturbance_change / dt,
            )
        };
        let (lag_rate, rate) = run(EsoConfig {
            bandwidth: 20.0,
            rate_bandwidth: 5.0,
        });
        // The model's held disturbance within a sample leaves a residual of order r·dt.
        assert!(lag_rate.abs() < 5e-3, "{lag_rate}");
        assert!((rate - 2.0).abs() < 1e-3, "{rate}");
        let (lag_constant, rate_constant) = run(EsoConfig::constant(20.0));
        assert!((lag_constant + 0.3).abs() < 0.01, "{lag_constant}");
        assert_eq!(rate_constant, 0.0);
    }

    /// The rate's bandwidth is refused by its own name.
    #[test]
    fn a_bad_rate_bandwidth_is_refused_by_name() {
        let with = |rate_bandwidth| {
            Eso::<f64>::new(
                &EsoConfig {
                    bandwidth: 20.0,
                    rate_bandwidth,
                },
                1e-3,
            )
            .err()
        };
        assert_eq!(with(0.0), None);
        assert_eq!(
            with(-1.0),
            Some(ConfigError::Negative("eso_rate_bandwidth"))
        );
        assert_eq!(
            with(f64::NAN),
            Some(ConfigError::NonFinite("eso_rate_bandwidth"))
        );
        assert_eq!(
            with(600.0),
            Some(ConfigError::SampleTimeTooLong("eso_rate_bandwidth"))
        );
        // In I8F24 a gain past its range is the rate's doing where the three-state observer
        // of the same bandwidth fits (its d̂ gain at 150 rad/s is −2 703, with the rate at
        // 300 rad/s −16 738, past 2¹⁴), and the bandwidth's where that does not fit either.
        let fixed = |bandwidth, rate_bandwidth| {
            Eso::<crate::I8F24>::new(
                &EsoConfig {
                    bandwidth,
                    rate_bandwidth,
                },
                1e-3,
            )
            .err()
        };
        assert_eq!(fixed(150.0, 0.0), None);
        assert_eq!(
            fixed(150.0, 300.0),
            Some(ConfigError::Unrepresentable("eso_rate_bandwidth"))
        );
        assert_eq!(
            fixed(450.0, 0.0),
            Some(ConfigError::Unrepresentable("eso_bandwidth"))
        );
    }
}
