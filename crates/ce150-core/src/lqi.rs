//! Linear-quadratic state feedback with integral action (LQI) for one axis, on the
//! linearisation about a trim with the motors' double lag, and the estimator of the states the
//! controller cannot measure: the rate (a steady-state Kalman gain on the position) and the
//! motor's two lags (its model, run on the command applied). Coefficients come from the host
//! (`python -m ce150 lqr-coefficients`, `docs/linear.md`); here they are validated and
//! discretised once.
//!
//! The design model about the trim (q₀, u₀), in deviations δq = q − q₀, δx = x − u₀,
//! δω = ω − u₀ of the position, the motor's first lag and its rotor speed:
//!
//! δq̇ = v,  v̇ = a_q δq + a_v v + a_ω δω,  T δẋ = δu − δx,  T δω̇ = δx − δω.
//!
//! The law is u = u₀ + i − k_q (q̂ − r) − k_v (v̂ − ṙ) − k_x δx̂ − k_ω δω̂ with the integral term
//! i̇ = k_i (r − q) (MU), r and ṙ the smoothed reference, and back-calculation anti-windup
//! i̇ += (u_sat − u)/T_t. The estimator is the continuous observer
//!
//! q̂̇ = v̂ + l_q (q − q̂),  v̂̇ = a_q δq̂ + a_v v̂ + a_ω δω̂ + l_v (q − q̂),
//!
//! with the motor model (x̂, ω̂) driven by the applied command only, discretised exactly with
//! the command held over the sample and the position linear between samples (as the
//! disturbance observer of `observer.rs`). Its poles are those of the Kalman pair and the
//! motor's −1/T twice; by separation the linearised loop's poles are the state feedback's and
//! the estimator's.

use nalgebra::SMatrix;

use crate::actuator::MotorLag;
use crate::axis::AxisState;
use crate::discretize::zoh;
use crate::error::{ConfigError, coefficient, gain, in_range, positive};
use crate::scalar::Scalar;

/// LQI settings of one axis: the design point, the model the estimator runs and the gains, all
/// from the host's design (`python -m ce150 lqr-coefficients`).
///
/// ```
/// use ce150_core::{Lqi, LqiConfig, Params};
/// use ce150_core::presets::LQR;
/// let cfg: LqiConfig = LQR[0];
/// assert!(Lqi::<f32>::new(&cfg, 1e-3, 1.0).is_ok());
/// let bad = LqiConfig { k: [f64::NAN, 0.0, 0.0, 0.0], ..cfg };
/// assert_eq!(Lqi::<f32>::new(&bad, 1e-3, 1.0).unwrap_err().field(), "lqi_k");
/// # let _ = Params::default();
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LqiConfig {
    /// q₀, the design point's angle, rad.
    pub position: f64,
    /// u₀, the trim command that holds the design point, MU.
    pub command: f64,
    /// T, time constant of each of the motor's two lags, s.
    pub motor_time_constant: f64,
    /// a_q = ∂q̈/∂q at the design point, 1/s² (gravity's stiffness on the elevation).
    pub stiffness: f64,
    /// a_v = ∂q̈/∂q̇, 1/s (viscous friction, negative).
    pub damping: f64,
    /// a_ω = ∂q̈/∂ω, rad/s² per MU (the propeller law's slope at the trim speed).
    pub thrust: f64,
    /// State feedback (k_q, k_v, k_x, k_ω) on (q̂ − r, v̂ − ṙ, δx̂, δω̂): MU/rad, MU·s/rad, and
    /// MU/MU twice.
    pub k: [f64; 4],
    /// k_i, the integral gain, MU/(rad·s).
    pub ki: f64,
    /// The estimator's gains (l_q, l_v) on the position's innovation: 1/s and 1/s².
    pub observer: [f64; 2],
    /// T_t, the back-calculation time constant: the integral term is pulled toward the
    /// saturated command at rate 1/T_t, s.
    pub tracking_time_constant: f64,
}

/// The LQI law of one axis, coefficients precomputed for a sample time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lqi<S: Scalar> {
    /// q₀, rad, and u₀, MU.
    q0: S,
    u0: S,
    /// The motor model (the exact double lag of `actuator.rs`).
    motor: MotorLag<S>,
    /// The estimator's position and rate rows, by column: the increments over one sample of
    /// (q̂, v̂) per unit of (δq̂, v̂, δx̂, δω̂, δu, q − q̂ at the sample's start, the position's
    /// change over the sample). By column so that the step forms both rows in one pass: on the
    /// M0 86 instructions a step fewer than two passes (2026-12-15).
    rows: [[S::Gain; 2]; COLUMNS],
    /// The first column whose products are not both zero for every input: a fixed-point step
    /// skips the columns before it (the same bits). The δq̂ column's are at a design without
    /// stiffness (its two gains, e(i,0) − δᵢ₀ + e(i,5), are a float residue of about 2⁻⁴⁸):
    /// on the M0 (with [`crate::fixed::Gain`]'s shift as an enum) 188 instructions a step off
    /// `lqr` (2026-12-15). Floats never skip (a float gain's product is never zero for all
    /// inputs), and their step keeps a constant column count.
    first: S::Skip,
    /// k_q, k_v, k_x, k_ω.
    k: [S::Gain; 4],
    /// k_i·dt.
    ki_dt: S::Gain,
    /// dt/T_t.
    track_dt: S::Gain,
}

/// Number of columns of the estimator's rows.
const COLUMNS: usize = 7;

impl LqiConfig {
    /// Checks every coefficient for sample time `dt` (s) and command limit `u_max` (MU):
    /// finite; T > 0 and resolved by dt (dt ≤ T/2), T_t ≥ 2dt, the observer's gains positive and
    /// its fastest pole resolved (l_q·dt ≤ 0.5, √l_v·dt ≤ 0.5), the trim inside ±u_max.
    pub fn validate(&self, dt: f64, u_max: f64) -> Result<(), ConfigError> {
        in_range(
            self.position,
            -core::f64::consts::FRAC_PI_2,
            core::f64::consts::FRAC_PI_2,
            "lqi_position",
        )?;
        in_range(self.command, -u_max, u_max, "lqi_command")?;
        positive(self.motor_time_constant, "motor_time_constant")?;
        if dt > 0.5 * self.motor_time_constant {
            return Err(ConfigError::SampleTimeTooLong("motor_time_constant"));
        }
        for (v, name) in [
            (self.stiffness, "lqi_stiffness"),
            (self.damping, "lqi_damping"),
            (self.thrust, "lqi_thrust"),
        ] {
            in_range(v, -1e4, 1e4, name)?;
        }
        for v in self.k {
            in_range(v, -1e4, 1e4, "lqi_k")?;
        }
        in_range(self.ki, 0.0, 1e4, "lqi_ki")?;
        let [lq, lv] = self.observer;
        positive(lq, "lqi_observer")?;
        positive(lv, "lqi_observer")?;
        if lq * dt > 0.5 || libm::sqrt(lv) * dt > 0.5 {
            return Err(ConfigError::SampleTimeTooLong("lqi_observer"));
        }
        positive(self.tracking_time_constant, "tracking_time_constant")?;
        if self.tracking_time_constant < 2.0 * dt {
            return Err(ConfigError::SampleTimeTooLong("tracking_time_constant"));
        }
        Ok(())
    }

    /// The estimator over one sample `dt` (s): the exact solution for the command held and the
    /// position linear between samples, as the increments of (q̂, v̂) per unit of each input
    /// (see [`Lqi`]'s `rows`).
    pub fn estimator_rows(&self, dt: f64) -> [[f64; COLUMNS]; 2] {
        // States δq̂, v̂, δx̂, δω̂, then the held command δu, the position δy at the start and its
        // rate s (constant over the sample): y(t) = y₀ + s·t.
        let [lq, lv] = self.observer;
        let r = 1.0 / self.motor_time_constant;
        let mut m = SMatrix::<f64, 7, 7>::zeros();
        m[(0, 0)] = -lq;
        m[(0, 1)] = 1.0;
        m[(0, 5)] = lq;
        m[(1, 0)] = self.stiffness - lv;
        m[(1, 1)] = self.damping;
        m[(1, 3)] = self.thrust;
        m[(1, 5)] = lv;
        m[(2, 2)] = -r;
        m[(2, 4)] = r;
        m[(3, 2)] = r;
        m[(3, 3)] = -r;
        m[(5, 6)] = 1.0;
        let (e, _) = zoh(&m, dt);
        // In the inputs the step uses: δq̂, v̂, δx̂, δω̂, δu, e₀ = δy₀ − δq̂ and Δy = s·dt. The
        // row's weight on δy₀ moves to e₀, and what it leaves on δq̂ is the stiffness's part.
        let mut rows = [[0.0; COLUMNS]; 2];
        for i in 0..2 {
            let diag = if i == 0 { 1.0 } else { 0.0 };
            rows[i] = [
                e[(i, 0)] - diag + e[(i, 5)],
                e[(i, 1)] - (1.0 - diag),
                e[(i, 2)],
                e[(i, 3)],
                e[(i, 4)],
                e[(i, 5)],
                e[(i, 6)] / dt,
            ];
        }
        rows
    }
}

impl<S: Scalar> Lqi<S> {
    /// Builds the law for sample time `dt` (s) and command limit `u_max` (MU), validating the
    /// configuration.
    pub fn new(cfg: &LqiConfig, dt: f64, u_max: f64) -> Result<Self, ConfigError> {
        cfg.validate(dt, u_max)?;
        let motor = MotorLag::new(cfg.motor_time_constant, dt)?;
        let r = cfg.estimator_rows(dt);
        let zero = gain::<S>(0.0, "lqi_observer")?;
        let mut rows = [[zero; 2]; COLUMNS];
        for (j, column) in rows.iter_mut().enumerate() {
            for (i, g) in column.iter_mut().enumerate() {
                *g = gain::<S>(r[i][j], "lqi_observer")?;
            }
        }
        // A product that is zero for every input: the word's two ends give zero (the product is
        // monotone in the input; in floating point the infinities never give zero).
        let null = |g: S::Gain| {
            [f64::INFINITY, f64::NEG_INFINITY]
                .into_iter()
                .all(|x| S::from_f64(x).scale(g) == S::ZERO)
        };
        let first = rows
            .iter()
            .position(|c| !c.iter().all(|&g| null(g)))
            .unwrap_or(COLUMNS);
        let k = |j: usize| gain::<S>(cfg.k[j], "lqi_k");
        Ok(Self {
            q0: coefficient(cfg.position, "lqi_position")?,
            u0: coefficient(cfg.command, "lqi_command")?,
            motor,
            rows,
            first: S::skip(first),
            k: [k(0)?, k(1)?, k(2)?, k(3)?],
            ki_dt: gain::<S>(cfg.ki * dt, "lqi_ki")?,
            track_dt: gain::<S>(dt / cfg.tracking_time_constant, "tracking_time_constant")?,
        })
    }

    /// Rest at position `q` (rad) under command `u` (MU): the estimates at q and zero rate,
    /// the motor model at u, the integral term making the law's command u.
    pub fn reset(&self, s: &mut AxisState<S>, q: S, u: S) {
        s.observer.q = q;
        s.observer.velocity = S::ZERO;
        s.difference.q_prev = q;
        s.actuator.motor = [u, u];
        s.integrator = u - self.u0;
    }

    /// Advances the estimator to the sample whose measured (or bridged) position is `q` (rad),
    /// with the command applied since (`s.u`), and returns the unsaturated command for the
    /// smoothed reference `r`, `rd` (rad, rad/s).
    // Inlined everywhere: its one caller, `Axis::step_applying`, is already the one copy both
    // axes share on the M0; out of line there it cost 50 instructions a step (`lqr`) and 98 B
    // of flash more (2026-12-15).
    #[inline(always)]
    pub fn command(&self, s: &mut AxisState<S>, q: S, r: S, rd: S) -> S {
        let q_hat = s.observer.q;
        let v_hat = s.observer.velocity;
        let [x, w] = s.actuator.motor;
        let inputs = [
            q_hat - self.q0,
            v_hat,
            x - self.u0,
            w - self.u0,
            s.u - self.u0,
            s.difference.q_prev - q_hat,
            q - s.difference.q_prev,
        ];
        // Both rows in one pass over the columns, each summed in column order: in fixed point
        // from the first column not skipped, by index (on the M0 cheaper than the iterators);
        // floats over every column, their loop unrolled on the M4F.
        let (mut dq, mut dv) = (S::ZERO, S::ZERO);
        if S::FIXED {
            for j in S::skipped(self.first)..COLUMNS {
                let (g, x) = (self.rows[j], inputs[j]);
                dq = dq + x.scale(g[0]);
                dv = dv + x.scale(g[1]);
            }
        } else {
            for (g, &x) in self.rows.iter().zip(&inputs) {
                dq = dq + x.scale(g[0]);
                dv = dv + x.scale(g[1]);
            }
        }
        let q_hat = q_hat + dq;
        let v_hat = v_hat + dv;
        s.observer.q = q_hat;
        s.observer.velocity = v_hat;
        s.difference.q_prev = q;
        self.motor.advance(&mut s.actuator.motor, s.u);
        let [x, w] = s.actuator.motor;
        // The two terms that can be large first, then the bounded rest: in a saturating
        // scalar a saturated sum of the first two is then at least 127 − |rest| > 1 MU, the
        // command's sign right (the envelope check in `controller.rs` bounds the rest).
        let feedback = (r - q_hat).scale(self.k[0]) + (rd - v_hat).scale(self.k[1]);
        let rest = self.u0 + s.integrator
            - (x - self.u0).scale(self.k[2])
            - (w - self.u0).scale(self.k[3]);
        feedback + rest
    }

    /// Advances the integral term with the position error `r − q` (rad) and back-calculation
    /// from the unsaturated command `u` to the one applied, `u_sat` (MU).
    #[inline(always)]
    pub fn integrate(&self, s: &mut AxisState<S>, r: S, q: S, u: S, u_sat: S) {
        s.integrator = s.integrator + (r - q).scale(self.ki_dt) + (u_sat - u).scale(self.track_dt);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Axis, AxisConfig, ControllerConfig, I8F24, Params, Preset};

    fn axis_cfg(i: usize) -> AxisConfig {
        let c = ControllerConfig::preset(Preset::Lqr, &Params::default());
        [c.elevation, c.azimuth][i]
    }

    fn lqi(i: usize) -> LqiConfig {
        match axis_cfg(i).law {
            crate::LawConfig::Lqi(c) => c,
            _ => unreachable!(),
        }
    }

    /// Every bad coefficient is refused, naming the field.
    #[test]
    fn bad_coefficients_name_the_field() {
        let c = lqi(0);
        let err = |c: LqiConfig| Lqi::<f64>::new(&c, 1e-3, 1.0).unwrap_err();
        assert_eq!(
            err(LqiConfig {
                k: [0.0, f64::NAN, 0.0, 0.0],
                ..c
            }),
            ConfigError::NonFinite("lqi_k")
        );
        assert_eq!(
            err(LqiConfig { ki: -1.0, ..c }),
            ConfigError::OutOfRange("lqi_ki")
        );
        assert_eq!(
            err(LqiConfig {
                observer: [0.0, 1.0],
                ..c
            }),
            ConfigError::NonPositive("lqi_observer")
        );
        assert_eq!(
            err(LqiConfig {
                thrust: f64::INFINITY,
                ..c
            }),
            ConfigError::NonFinite("lqi_thrust")
        );
        assert_eq!(
            err(LqiConfig { command: 1.5, ..c }),
            ConfigError::OutOfRange("lqi_command")
        );
        assert_eq!(
            err(LqiConfig {
                motor_time_constant: 0.0,
                ..c
            }),
            ConfigError::NonPositive("motor_time_constant")
        );
        assert_eq!(
            err(LqiConfig {
                tracking_time_constant: 1e-3,
                ..c
            }),
            ConfigError::SampleTimeTooLong("tracking_time_constant")
        );
        assert_eq!(
            Lqi::<f64>::new(
                &LqiConfig {
                    observer: [400.0, 1.0],
                    ..c
                },
                2e-3,
                1.0
            )
            .unwrap_err(),
            ConfigError::SampleTimeTooLong("lqi_observer")
        );
        // Through the axis too.
        let mut a = axis_cfg(1);
        a.law = crate::LawConfig::Lqi(LqiConfig {
            damping: f64::NAN,
            ..lqi(1)
        });
        assert_eq!(
            Axis::<f32>::new(&a, 1e-3).unwrap_err(),
            ConfigError::NonFinite("lqi_damping")
        );
    }

    /// The estimator's discretisation is exact where the position is linear between samples:
    /// on a constant rate v₀ (the motor holding the speed that balances the friction,
    /// δω = −a_v v₀/a_ω) it converges to the true angle and rate, from a wrong start, at every
    /// sample time.
    #[test]
    fn the_estimator_converges_to_a_constant_rate_exactly() {
        for i in 0..2 {
            let c = lqi(i);
            assert_eq!(c.stiffness, 0.0, "designed at the hover");
            for dt in [1e-3, 5e-3, 1e-2] {
                let est = Lqi::<f64>::new(&c, dt, 1.0).unwrap();
                let v0 = 0.3;
                let u = c.command - c.damping * v0 / c.thrust;
                let ax = Axis::<f64>::new(&axis_cfg(i), dt).unwrap();
                let mut s = ax.init(0.1, u);
                s.observer.q = 0.0; // wrong position and rate
                let n = (5.0 / dt) as usize;
                for k in 1..=n {
                    let q = 0.1 + v0 * k as f64 * dt;
                    s.u = u;
                    est.command(&mut s, q, 0.0, 0.0);
                }
                let q = 0.1 + v0 * n as f64 * dt;
                assert!(
                    (s.observer.q - q).abs() < 1e-9,
                    "axis {i} dt {dt}: {} vs {q}",
                    s.observer.q
                );
                assert!(
                    (s.observer.velocity - v0).abs() < 1e-9,
                    "axis {i} dt {dt}: {}",
                    s.observer.velocity
                );
            }
        }
    }

    /// The stuck-encoder check is fed what the estimator's motor model predicts, not the raw
    /// command: after a reference step the command moves, the modelled rotor speed follows
    /// through the double lag.
    #[test]
    fn the_stuck_check_sees_the_motor_model_not_the_command() {
        let c = lqi(1);
        let ax = Axis::<f64>::new(&axis_cfg(1), 1e-3).unwrap();
        let mut s = ax.init(0.0, c.command);
        // 0.2 s into the filtered reference's rise (2026-12-15: the command 0.090 MU off its
        // start, the modelled rotor speed 0.0043).
        for _ in 0..200 {
            ax.step(&mut s, 0.0, 0.3);
        }
        let (u, drive) = (s.u, ax.drive(&s));
        assert_eq!(drive, s.actuator.motor[1]);
        assert!((u - c.command).abs() > 0.05, "the command has moved: {u}");
        assert!(
            (drive - c.command).abs() < 0.2 * (u - c.command).abs(),
            "the rotor speed lags: {drive} vs {u}"
        );
    }

    /// Anti-windup: with the angle held away from the reference the command saturates, and the
    /// back-calculation settles the integral term where k_i e = (u − u_sat)/T_t, instead of
    /// winding up without bound.
    #[test]
    fn back_calculation_bounds_the_integral_term() {
        let c = lqi(0);
        let ax = Axis::<f64>::new(&axis_cfg(0), 1e-3).unwrap();
        let mut s = ax.init(-0.5, c.command);
        let mut out = ax.step(&mut s, -0.5, 0.5);
        for _ in 0..60_000 {
            out = ax.step(&mut s, -0.5, 0.5);
        }
        assert!(out.saturated && out.u == 1.0);
        // The raw command once the estimates and the reference have settled.
        let e = out.q_ref - (-0.5);
        let lq = Lqi::<f64>::new(&c, 1e-3, 1.0).unwrap();
        let raw = lq.command(&mut s.clone(), -0.5, out.q_ref, 0.0);
        let want = c.ki * e * c.tracking_time_constant;
        assert!(
            ((raw - 1.0) - want).abs() < 1e-3 * want,
            "{} vs {want}",
            raw - 1.0
        );
    }

    /// The skipped columns change no bit: at this design (no stiffness) the fixed-point step
    /// skips the δq̂ column, floats skip nothing, a design with stiffness keeps the column; and
    /// the step with the column skipped gives the same estimates and commands, bit for bit, as
    /// the step forming every column, over random positions, references and commands.
    #[test]
    fn skipped_columns_change_no_bit() {
        use crate::test_rng::XorShift64;
        let mut rng = XorShift64::new(0x5eed_1e55_c01d_cafe);
        let mut draw = |scale: f64| {
            I8F24::from_f64(scale * ((rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 - 0.5))
        };
        for i in 0..2 {
            let c = lqi(i);
            let fixed = Lqi::<I8F24>::new(&c, 1e-3, 1.0).unwrap();
            assert_eq!(fixed.first, 1usize, "axis {i}");
            assert_eq!(Lqi::<f32>::new(&c, 1e-3, 1.0).unwrap().first, ());
            let stiff = LqiConfig {
                stiffness: -2.0,
                ..c
            };
            assert_eq!(Lqi::<I8F24>::new(&stiff, 1e-3, 1.0).unwrap().first, 0usize);
            let every = Lqi { first: 0, ..fixed };
            let ax = Axis::<I8F24>::new(&axis_cfg(i), 1e-3).unwrap();
            let mut a = ax.init(I8F24::ZERO, I8F24::from_f64(c.command));
            let mut b = a;
            let mut differ = 0;
            for k in 0..20_000 {
                // Wide draws now and then, to reach the saturating sums.
                let wide = if k % 97 == 0 { 250.0 } else { 2.0 };
                let (q, r, rd, u) = (draw(wide), draw(2.0), draw(8.0), draw(2.0));
                a.u = u;
                b.u = u;
                let ua = fixed.command(&mut a, q, r, rd);
                let ub = every.command(&mut b, q, r, rd);
                assert_eq!(ua, ub, "axis {i} step {k}");
                assert_eq!(a, b, "axis {i} step {k}");
                differ += usize::from(a.observer.q != I8F24::ZERO);
            }
            // The estimator moved: the comparison is not of two idle states.
            assert!(differ > 10_000, "axis {i}: {differ}");
        }
    }

    /// The step is total in fixed point: extreme inputs give commands inside the limits.
    #[test]
    fn fixed_point_step_is_total() {
        for i in 0..2 {
            let ax = Axis::<I8F24>::new(&axis_cfg(i), 1e-3).unwrap();
            let mut s = ax.init(I8F24::ZERO, I8F24::ZERO);
            for k in 0..5000 {
                let q = if k % 2 == 0 { I8F24::MAX } else { I8F24::MIN };
                let out = ax.step(&mut s, q, I8F24::from_f64(0.3));
                assert!(out.u.to_f64().abs() <= 1.0);
            }
        }
    }
}
