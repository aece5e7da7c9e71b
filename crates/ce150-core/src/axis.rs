//! The cascade for one axis: reference smoothing, velocity, sliding-mode outer loop,
//! disturbance-observer inner loop, τ = a_N q̈_des + τ̂_dis, and the propeller-law inverse.

use crate::actuator::{Actuator, ActuatorConfig, ActuatorState};
use crate::error::{ConfigError, gain, in_range, positive};
use crate::eso::{Eso, EsoConfig};
use crate::lqi::{Lqi, LqiConfig};
use crate::observer::{DisturbanceObserver, Estimate, ObserverConfig, ObserverState};
use crate::pid::{Pid, PidConfig};
use crate::propeller::{Propeller, PropellerMap};
use crate::reference::{ReferenceConfig, ReferenceFilter, ReferenceState};
use crate::scalar::Scalar;
use crate::sliding::{SlidingConfig, SlidingSurface};
use crate::velocity::{DifferenceState, FilteredDifference, VelocitySource};

/// Settings of one axis, in physical units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisConfig {
    /// a_N, nominal inertia, kg·m² (a_ψ for both axes: the azimuth's a_φ(0)).
    pub a_n: f64,
    /// The nominal propeller law the torque demand is inverted through.
    pub propeller: Propeller,
    /// Command limit, MU.
    pub u_max: f64,
    /// Reference smoothing and the range references are clamped to.
    pub reference: ReferenceConfig,
    /// The control law.
    pub law: LawConfig,
}

/// Which law an axis runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LawConfig {
    /// Disturbance-observer-based sliding-mode control (the paper's method).
    DobSmc(DobSmcConfig),
    /// Classical PID in machine units.
    Pid(PidConfig),
    /// Linear-quadratic state feedback with integral action and an estimator.
    Lqi(LqiConfig),
}

/// DOB-SMC settings of one axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DobSmcConfig {
    /// Outer loop.
    pub sliding: SlidingConfig,
    /// Inner loop: the paper's reduced-order observer (unless `eso` replaces it).
    pub observer: ObserverConfig,
    /// `Some`: a full-order extended-state observer replaces the paper's (`observer` is then
    /// unused), and its velocity estimate is the law's (`velocity` is then unused).
    pub eso: Option<EsoConfig>,
    /// Velocity for σ.
    pub velocity: VelocitySource,
    /// `None`: the paper's design (the observer is fed the commanded acceleration). `Some`: the
    /// observer is fed the acceleration a motor model predicts, and the lag is compensated.
    pub actuator: Option<ActuatorConfig>,
}

/// The disturbance estimator of a DOB-SMC axis.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Estimator<S: Scalar> {
    Reduced(DisturbanceObserver<S>),
    Eso(Eso<S>),
}

impl<S: Scalar> Estimator<S> {
    fn state_at(&self, q: S, disturbance: S) -> ObserverState<S> {
        match self {
            Self::Reduced(o) => o.state_at(q, disturbance),
            Self::Eso(o) => o.state_at(q, disturbance),
        }
    }

    // Inlined into the one `Axis::step_applying` of each target (on the M0 that one is out of
    // line, so the observers' code is in flash once).
    #[inline(always)]
    fn update(&self, s: &mut ObserverState<S>, q: S) -> Estimate<S> {
        match self {
            Self::Reduced(o) => o.update(s, q),
            Self::Eso(o) => o.update(s, q),
        }
    }

    #[inline(always)]
    fn apply(&self, s: &mut ObserverState<S>, a: S) {
        // Both record the applied acceleration the same way.
        s.a = a;
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Law<S: Scalar> {
    DobSmc {
        smc: SlidingSurface<S>,
        dob: Estimator<S>,
        use_observer_velocity: bool,
        actuator: Option<Actuator<S>>,
    },
    Pid(Pid<S>),
    Lqi(Lqi<S>),
}

/// One axis's controller, coefficients precomputed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axis<S: Scalar> {
    reference: ReferenceFilter<S>,
    prop: PropellerMap<S>,
    diff: FilteredDifference<S>,
    u_max: S,
    u_min: S,
    /// dt (the prediction) and dt²/2 (its acceleration term).
    dt: S::Gain,
    half_dt2: S::Gain,
    law: Law<S>,
}

/// One axis's state. Every law uses the same layout (unused parts stay zero). No `Default`:
/// the one valid start is [`Axis::init`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisState<S> {
    /// Reference filter.
    pub reference: ReferenceState<S>,
    /// Disturbance observer (LQI: its estimates q̂ in `q` and v̂ in `velocity`).
    pub observer: ObserverState<S>,
    /// Filtered-difference differentiator (of q for DOB-SMC, of the error for PID; LQI: the
    /// last position in `q_prev`).
    pub difference: DifferenceState<S>,
    /// Motor model and lag compensator.
    pub actuator: ActuatorState<S>,
    /// PID integrator, or LQI's integral term, MU.
    pub integrator: S,
    /// Last command sent, MU.
    pub u: S,
}

/// What one axis computed at one sample, for logging and analysis.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct AxisOutput<S> {
    /// Command, MU, inside ±u_max.
    pub u: S,
    /// The command was limited.
    pub saturated: bool,
    /// Smoothed reference q_ref, rad.
    pub q_ref: S,
    /// q̇_ref, rad/s.
    pub qd_ref: S,
    /// q̈_ref, rad/s².
    pub qdd_ref: S,
    /// Sliding variable σ, rad/s (PID: the error rate).
    pub sigma: S,
    /// Disturbance estimate τ̂_dis/a_N, rad/s² (PID: 0).
    pub disturbance: S,
    /// Velocity used by the law, rad/s.
    pub velocity: S,
    /// Acceleration demanded, q̈_des + τ̂_dis/a_N, rad/s² (PID: 0).
    pub acc_demand: S,
    /// Acceleration fed to the observer (what the actuator delivers), rad/s².
    pub acc_applied: S,
}

impl AxisConfig {
    /// Checks every setting for sample time `dt`.
    pub fn validate(&self, dt: f64) -> Result<(), ConfigError> {
        positive(self.a_n, "a_n")?;
        positive(self.propeller.a, "propeller_a")?;
        in_range(self.propeller.b, 0.0, 1.0, "propeller_b")?;
        in_range(self.u_max, 1e-6, 1.0, "u_max")?;
        self.reference.validate(dt)?;
        match &self.law {
            LawConfig::DobSmc(c) => {
                c.sliding.validate()?;
                c.observer.validate(dt)?;
                if let Some(e) = &c.eso {
                    e.validate(dt)?;
                }
                if let VelocitySource::FilteredDifference { time_constant } = c.velocity {
                    in_range(time_constant, 0.0, 1.0, "velocity_time_constant")?;
                }
                if let Some(a) = &c.actuator {
                    a.validate(dt)?;
                }
                // The outer loop's poles (k₁, and k for the linear law) must be resolved too.
                if c.sliding.k1 * dt > 0.5 {
                    return Err(ConfigError::SampleTimeTooLong("k1"));
                }
                Ok(())
            }
            LawConfig::Pid(c) => c.validate(dt),
            LawConfig::Lqi(c) => c.validate(dt, self.u_max),
        }
    }
}

impl<S: Scalar> Axis<S> {
    /// Builds the axis for sample time `dt` (s), validating the configuration.
    pub fn new(cfg: &AxisConfig, dt: f64) -> Result<Self, ConfigError> {
        cfg.validate(dt)?;
        let (law, diff_tc) = match &cfg.law {
            LawConfig::DobSmc(c) => {
                let tc = match c.velocity {
                    VelocitySource::FilteredDifference { time_constant } => time_constant,
                    VelocitySource::Observer => 0.0,
                };
                let actuator = match &c.actuator {
                    Some(a) => Some(Actuator::new(a, dt)?),
                    None => None,
                };
                let dob = match &c.eso {
                    Some(e) => Estimator::Eso(Eso::new(e, dt)?),
                    None => Estimator::Reduced(DisturbanceObserver::new(&c.observer, dt)?),
                };
                let law = Law::DobSmc {
                    smc: SlidingSurface::new(&c.sliding)?,
                    dob,
                    use_observer_velocity: c.eso.is_some()
                        || c.velocity == VelocitySource::Observer,
                    actuator,
                };
                (law, tc)
            }
            LawConfig::Pid(c) => (Law::Pid(Pid::new(c, dt)?), c.derivative_time_constant),
            // The difference's state holds the last position, for the estimator's hold.
            LawConfig::Lqi(c) => (Law::Lqi(Lqi::new(c, dt, cfg.u_max)?), 0.0),
        };
        Ok(Self {
            reference: ReferenceFilter::new(&cfg.reference, dt)?,
            prop: cfg.propeller.in_acceleration_units(cfg.a_n)?,
            diff: FilteredDifference::new(diff_tc, dt)?,
            u_max: S::from_f64(cfg.u_max),
            u_min: S::from_f64(-cfg.u_max),
            dt: gain::<S>(dt, "dt")?,
            half_dt2: gain::<S>(0.5 * dt * dt, "dt")?,
            law,
        })
    }

    /// The range references are clamped to, (min, max), rad.
    pub fn range(&self) -> (S, S) {
        self.reference.range()
    }

    /// Where the next measurement should be, from this sample's position `q` (rad) and what
    /// the law computed there: q + v·dt with v the law's velocity (`out.velocity`), rad.
    #[inline(always)]
    pub fn expected_next(&self, q: S, out: &AxisOutput<S>) -> S {
        q + out.velocity.scale(self.dt)
    }

    /// The position the model predicts for this sample from `expected` ([`Axis::expected_next`]
    /// of the last): DOB-SMC also moves it by the observer's net acceleration a − d̂ over half a
    /// sample squared; clamped to the reference range (the stops), rad. What a rejected
    /// measurement is replaced by, so that the observer, the differentiator and σ keep evolving
    /// on the model.
    #[inline]
    pub fn predict(&self, s: &AxisState<S>, expected: S) -> S {
        let (lo, hi) = self.reference.range();
        let q = match &self.law {
            Law::DobSmc { .. } => {
                let o = &s.observer;
                expected + (o.a - o.disturbance).scale(self.half_dt2)
            }
            Law::Pid(_) | Law::Lqi(_) => expected,
        };
        q.clamp_to(lo, hi)
    }

    /// What drives the rig, MU: the rotor speed the motor model predicts where the law has
    /// one (the actuator-aware DOB-SMC's, and LQI's estimator's: the command through the
    /// motors' double lag, what a still rig's encoder must follow once it moves, without the
    /// command's chatter), else the last command.
    #[inline(always)]
    pub fn drive(&self, s: &AxisState<S>) -> S {
        match &self.law {
            Law::DobSmc {
                actuator: Some(_), ..
            }
            | Law::Lqi(_) => s.actuator.motor[1],
            _ => s.u,
        }
    }

    /// Moves the position history by `delta` (rad) without touching any velocity, so that the
    /// next measurement, `delta` away from the prediction, is taken as a position correction
    /// and not as a velocity of delta/dt: the first good sample after a long bridge.
    #[inline]
    pub fn shift(&self, s: &mut AxisState<S>, delta: S) {
        match &self.law {
            Law::DobSmc { .. } | Law::Lqi(_) => {
                s.observer.q = s.observer.q + delta;
                s.difference.q_prev = s.difference.q_prev + delta;
            }
            // The differentiator holds e = q_ref − q.
            Law::Pid(_) => s.difference.q_prev = s.difference.q_prev - delta,
        }
    }

    /// Puts the position history at `q` and the velocity estimates at zero, keeping every
    /// other estimate (disturbance, motor model, integrator, reference): the first good sample
    /// after a bridge so long that the model's velocity is no longer worth keeping.
    #[inline]
    pub fn settle_at(&self, s: &mut AxisState<S>, q: S) {
        match &self.law {
            Law::DobSmc { .. } | Law::Lqi(_) => {
                s.observer.q = q;
                s.observer.velocity = S::ZERO;
                s.observer.disturbance_change = S::ZERO;
                s.difference.q_prev = q;
            }
            Law::Pid(_) => s.difference.q_prev = s.reference.lags[2] - q,
        }
        s.difference.v = S::ZERO;
    }

    /// Bumpless start: at rest at the measured position `q`, with `u` (MU) the command the
    /// motor is running at now (0 with the motors off, the trim when hovering). The reference
    /// filter starts at `q`; the observer's estimate starts consistent with rest under `u`.
    pub fn init(&self, q: S, u: S) -> AxisState<S> {
        let mut s = AxisState {
            reference: self.reference.rest_state(q),
            observer: ObserverState::default(),
            difference: self.diff.rest_state(q),
            actuator: ActuatorState::default(),
            integrator: S::ZERO,
            u: S::ZERO,
        };
        self.reset(&mut s, q, u);
        s
    }

    /// [`Axis::init`] in place, field by field. The controller's step never calls it: a
    /// rejected measurement is bridged on the model, not restarted from.
    pub fn reset(&self, s: &mut AxisState<S>, q: S, u: S) {
        let u = u.clamp_to(self.u_min, self.u_max);
        s.reference = self.reference.rest_state(q);
        s.difference = self.diff.rest_state(q);
        s.u = u;
        s.integrator = S::ZERO;
        s.observer = ObserverState::default();
        s.actuator = ActuatorState::default();
        match &self.law {
            Law::DobSmc { dob, actuator, .. } => {
                // At rest q̈ = a − d = 0, so the disturbance reads d = a.
                s.observer = dob.state_at(q, self.prop.acceleration(u));
                if let Some(act) = actuator {
                    s.actuator = act.rest_state(u);
                }
            }
            Law::Pid(_) => {
                s.difference = self.diff.rest_state(S::ZERO);
                s.integrator = u;
            }
            Law::Lqi(lqi) => lqi.reset(s, q, u),
        }
    }

    /// One control sample: measured position `q` (rad, finite) and raw reference `r` (rad).
    // Always inlined into the controller step, so a caller that reads only the commands does not
    // pay for storing the internals.
    #[inline(always)]
    pub fn step(&self, s: &mut AxisState<S>, q: S, r: S) -> AxisOutput<S> {
        self.step_applying(s, q, r, true, None)
    }

    /// [`Axis::step`] with the controller's fault handling: `r_ok = false` holds the last good
    /// reference whatever `r` is; `cut = Some(c)` applies not the law's command but the last
    /// one decayed toward zero, u ← u − c·u (at least one step in fixed point, so it ends at
    /// zero), and every model (observer, motor model, PID integrator) is told the command
    /// actually applied.
    // On the M0 (ARM without a hardware float ABI) out of line, one copy shared by both axes,
    // with everything it calls inlined into it (the observers, the motor model and the
    // compensator): 6 754 B of controller flash instead of 8 590 B for two inlined copies, for
    // 19 instructions a step (the call and its output in memory). Elsewhere inlined: the
    // M4F's flash is far from its target and a caller reading only the commands does not pay
    // for storing the internals.
    #[cfg_attr(all(target_arch = "arm", not(target_abi = "eabihf")), inline(never))]
    #[cfg_attr(
        not(all(target_arch = "arm", not(target_abi = "eabihf"))),
        inline(always)
    )]
    pub fn step_applying(
        &self,
        s: &mut AxisState<S>,
        q: S,
        r: S,
        r_ok: bool,
        cut: Option<S::Gain>,
    ) -> AxisOutput<S> {
        let rf = self.reference.advance_checked(&mut s.reference, r, r_ok);
        let u_cut = match cut {
            Some(c) => Some(s.u.decay(c)),
            None => None,
        };
        let mut out = AxisOutput {
            q_ref: rf.q,
            qd_ref: rf.qd,
            qdd_ref: rf.qdd,
            ..AxisOutput::default()
        };
        let u_raw = match &self.law {
            Law::DobSmc {
                smc,
                dob,
                use_observer_velocity,
                actuator,
            } => {
                let est = dob.update(&mut s.observer, q);
                let v = if *use_observer_velocity {
                    est.velocity
                } else {
                    self.diff.step(&mut s.difference, q)
                };
                let (sigma, qdd_des) = smc.desired_acceleration(q - rf.q, v - rf.qd, rf.qdd);
                let acc = qdd_des + est.disturbance;
                let w_des = self.prop.speed_for(acc);
                let (u_raw, u_sat) = match actuator {
                    Some(act) => {
                        let u_raw = act.command(&mut s.actuator, w_des);
                        let u_sat = u_raw.clamp_to(self.u_min, self.u_max);
                        let u_sat = u_cut.unwrap_or(u_sat);
                        let [w0, w1] = act.predict(&mut s.actuator, u_sat);
                        out.acc_applied = self.prop.mean_acceleration(w0, w1);
                        (u_raw, u_sat)
                    }
                    None => {
                        let u_sat = w_des.clamp_to(self.u_min, self.u_max);
                        let u_sat = u_cut.unwrap_or(u_sat);
                        out.acc_applied = self.prop.acceleration(u_sat);
                        (w_des, u_sat)
                    }
                };
                dob.apply(&mut s.observer, out.acc_applied);
                out.sigma = sigma;
                out.disturbance = est.disturbance;
                out.velocity = v;
                out.acc_demand = acc;
                out.u = u_sat;
                u_raw
            }
            Law::Pid(pid) => {
                let e = rf.q - q;
                let e_dot = self.diff.step(&mut s.difference, e);
                let u_raw = pid.command(e, e_dot, s.integrator);
                let u_sat = u_raw.clamp_to(self.u_min, self.u_max);
                // During a cut the integrator tracks the command applied (back-calculation).
                let u_sat = u_cut.unwrap_or(u_sat);
                pid.integrate(&mut s.integrator, e, u_raw, u_sat);
                out.sigma = e_dot;
                out.velocity = -e_dot + rf.qd;
                out.acc_applied = self.prop.acceleration(u_sat);
                out.u = u_sat;
                u_raw
            }
            Law::Lqi(lqi) => {
                let u_raw = lqi.command(s, q, rf.q, rf.qd);
                let u_sat = u_raw.clamp_to(self.u_min, self.u_max);
                // During a cut the integral term tracks the command applied, as the PID's.
                let u_sat = u_cut.unwrap_or(u_sat);
                lqi.integrate(s, rf.q, q, u_raw, u_sat);
                out.sigma = s.observer.velocity - rf.qd;
                out.velocity = s.observer.velocity;
                out.acc_applied = self.prop.acceleration(u_sat);
                out.u = u_sat;
                u_raw
            }
        };
        out.saturated = out.u != u_raw;
        s.u = out.u;
        out
    }
}
