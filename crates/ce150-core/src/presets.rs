//! Named controller configurations: the paper's, its α = 1 baseline, a classical PID, and the
//! actuator-aware DOB-SMC of this project with its rig-ready variant `robust`.

use crate::actuator::ActuatorConfig;
use crate::axis::{AxisConfig, DobSmcConfig, LawConfig};
use crate::controller::{ControllerConfig, FaultPolicy};
use crate::eso::EsoConfig;
use crate::observer::ObserverConfig;
use crate::params::Params;
use crate::pid::PidConfig;
use crate::reference::ReferenceConfig;
use crate::sliding::SlidingConfig;
use crate::velocity::VelocitySource;

mod lqr;
pub use lqr::LQR;

/// A named controller configuration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Preset {
    /// The paper's DOB-SMC with the gains of §III exactly (sign law, α = ½).
    Paper,
    /// The same with α = 1: the exponential law of reference \[13\], the paper's "DOB" baseline.
    Dob,
    /// A classical PID per axis (filtered derivative, back-calculation anti-windup).
    Pid,
    /// DOB-SMC aware of the motors' double lag: the observer is fed the acceleration a motor
    /// model predicts, the lag is compensated, and gains and observer bandwidth are retuned.
    ActuatorAware,
    /// The actuator-aware structure made fit for a rig (`docs/results.md`): an extended-state
    /// observer whose estimates roll off above its bandwidth replaces the paper's, a low-pass
    /// ahead of the lag compensator bounds its gain where encoder quantisation and noise live,
    /// and the gains are tuned for noise, gusts and ±30 % parameters at once ([`ROBUST`]).
    Robust,
    /// Linear-quadratic state feedback with integral action per axis (LQI), designed on the
    /// linearisation about the hover with the motors' double lag; the rate and the motor
    /// states from an estimator (a steady-state Kalman gain and the motor model), back-calculation
    /// anti-windup ([`LQR`], `docs/linear.md`).
    Lqr,
}

impl Preset {
    /// Every preset, in the order tables list them.
    pub const ALL: [Preset; 6] = [
        Preset::Paper,
        Preset::Dob,
        Preset::Pid,
        Preset::ActuatorAware,
        Preset::Robust,
        Preset::Lqr,
    ];

    /// The preset's name as scenarios, the CLI and Python spell it.
    pub const fn name(self) -> &'static str {
        match self {
            Preset::Paper => "paper",
            Preset::Dob => "dob",
            Preset::Pid => "pid",
            Preset::ActuatorAware => "actuator-aware",
            Preset::Robust => "robust",
            Preset::Lqr => "lqr",
        }
    }

    /// The preset named `name` (see [`Preset::name`]).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }
}

/// Reference smoothing bandwidths used by every preset, rad/s (elevation, azimuth).
pub const REFERENCE_BANDWIDTH: [f64; 2] = [2.0, 2.0];
/// Velocity filter time constant of the filtered difference, s.
pub const VELOCITY_TIME_CONSTANT: f64 = 0.005;

/// The `robust` preset's settings of one axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobustAxis {
    /// Outer loop.
    pub sliding: SlidingConfig,
    /// The extended-state observer that replaces the paper's.
    pub eso: EsoConfig,
    /// T_f, the lag compensator's filter time constant, s.
    pub compensator_time_constant: f64,
    /// T_n, the low-pass ahead of the compensator, s.
    pub filter_time_constant: f64,
}

/// The `robust` preset (elevation, azimuth): found by a random search over these numbers
/// against the targets of `docs/results.md` (`rig`, `paper-sim` and 30 draws of its sweep,
/// `nominal`) at once, rounded.
pub const ROBUST: [RobustAxis; 2] = [
    RobustAxis {
        sliding: SlidingConfig {
            k: 1.22,
            k1: 2.89,
            alpha: 0.75,
            boundary_layer: 0.091,
        },
        eso: EsoConfig::constant(21.4),
        compensator_time_constant: 0.052,
        filter_time_constant: 0.0119,
    },
    RobustAxis {
        sliding: SlidingConfig {
            k: 2.22,
            k1: 1.95,
            alpha: 0.75,
            boundary_layer: 0.0194,
        },
        eso: EsoConfig::constant(20.7),
        compensator_time_constant: 0.146,
        filter_time_constant: 0.0085,
    },
];

impl ControllerConfig {
    /// The configuration of `preset` for a plant whose nominal parameters are `nominal`.
    ///
    /// ```
    /// use ce150_core::{ControllerConfig, LawConfig, Params, Preset};
    /// let cfg = ControllerConfig::preset(Preset::Paper, &Params::default());
    /// let LawConfig::DobSmc(e) = cfg.elevation.law else { unreachable!() };
    /// assert_eq!((e.sliding.k, e.sliding.k1, e.observer.l1, e.observer.l2), (4.0, 1.8, 0.6, 1.7));
    /// ```
    pub fn preset(preset: Preset, nominal: &Params) -> Self {
        let p = nominal;
        let axis = |propeller, min, max, bw, law| AxisConfig {
            a_n: p.a_psi,
            propeller,
            u_max: p.u_max,
            reference: ReferenceConfig {
                bandwidth: bw,
                min,
                max,
            },
            law,
        };
        let diff = VelocitySource::FilteredDifference {
            time_constant: VELOCITY_TIME_CONSTANT,
        };
        let smc = |sliding, observer, eso, actuator: Option<ActuatorConfig>| {
            // The actuator-aware designs take the observer's velocity: a second-order low-pass
            // of the position, far quieter under quantisation than a filtered difference.
            let velocity = if actuator.is_some() {
                VelocitySource::Observer
            } else {
                diff
            };
            LawConfig::DobSmc(DobSmcConfig {
                sliding,
                observer,
                eso,
                velocity,
                actuator,
            })
        };
        let (le, la) = match preset {
            Preset::Paper | Preset::Dob => {
                let alpha = if preset == Preset::Paper { 0.5 } else { 1.0 };
                (
                    smc(
                        SlidingConfig {
                            alpha,
                            ..SlidingConfig::PAPER_ELEVATION
                        },
                        ObserverConfig { l1: 0.6, l2: 1.7 },
                        None,
                        None,
                    ),
                    smc(
                        SlidingConfig {
                            alpha,
                            ..SlidingConfig::PAPER_AZIMUTH
                        },
                        ObserverConfig { l1: 1.2, l2: 1.7 },
                        None,
                        None,
                    ),
                )
            }
            // Gains from a linear analysis of the elevation about ψ ∈ [−45°, 45°] with the
            // motors' double lag: no fixed PID stabilises the whole range (the gravity stiffness
            // changes sign at the horizontal); these are stable on [−45°, +15°] only.
            Preset::Pid => (
                LawConfig::Pid(PidConfig {
                    kp: 0.1,
                    ki: 0.01,
                    kd: 0.1,
                    derivative_time_constant: 0.01,
                    tracking_time_constant: 0.5,
                }),
                LawConfig::Pid(PidConfig {
                    kp: 0.66,
                    ki: 0.3,
                    kd: 0.35,
                    derivative_time_constant: 0.02,
                    tracking_time_constant: 0.5,
                }),
            ),
            Preset::ActuatorAware => (
                smc(
                    SlidingConfig {
                        k: 4.0,
                        k1: 1.8,
                        alpha: 0.75,
                        boundary_layer: 0.05,
                    },
                    ObserverConfig { l1: 25.0, l2: 10.0 },
                    None,
                    Some(ActuatorConfig {
                        time_constant: p.t1,
                        compensator_time_constant: 0.05,
                        filter_time_constant: 0.0,
                    }),
                ),
                smc(
                    SlidingConfig {
                        k: 1.0,
                        k1: 4.0,
                        alpha: 0.75,
                        boundary_layer: 0.05,
                    },
                    ObserverConfig { l1: 25.0, l2: 10.0 },
                    None,
                    Some(ActuatorConfig {
                        time_constant: p.t2,
                        compensator_time_constant: 0.05,
                        filter_time_constant: 0.0,
                    }),
                ),
            ),
            Preset::Robust => {
                let robust = |r: &RobustAxis, t| {
                    // The paper's observer's gains stay those of `actuator-aware`; the ESO
                    // replaces it.
                    smc(
                        r.sliding,
                        ObserverConfig { l1: 25.0, l2: 10.0 },
                        Some(r.eso),
                        Some(ActuatorConfig {
                            time_constant: t,
                            compensator_time_constant: r.compensator_time_constant,
                            filter_time_constant: r.filter_time_constant,
                        }),
                    )
                };
                (robust(&ROBUST[0], p.t1), robust(&ROBUST[1], p.t2))
            }
            // Designed for the published rig's model: a nominal model other than it keeps
            // these coefficients (the design is the host's, `python -m ce150 lqr-coefficients`).
            Preset::Lqr => (LawConfig::Lqi(LQR[0]), LawConfig::Lqi(LQR[1])),
        };
        Self {
            elevation: axis(
                p.main_propeller(),
                p.psi_min,
                p.psi_max,
                REFERENCE_BANDWIDTH[0],
                le,
            ),
            azimuth: axis(
                p.tail_propeller(),
                p.phi_min,
                p.phi_max,
                REFERENCE_BANDWIDTH[1],
                la,
            ),
            fault: FaultPolicy::for_plant(nominal),
        }
    }
}
