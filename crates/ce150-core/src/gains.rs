//! The gains a preset may be given by name, per axis: what a scenario file's
//! `[controller.elevation]` table, Python's `Controller(**gains)` and the C API's
//! `ce150_config_set_gain` set. One table, [`GAINS`]: name, unit, law, description and where the
//! value goes in an [`AxisConfig`]; range checks stay in the constructors.
//!
//! The table is written once, in [`for_each_gain!`](crate::for_each_gain), which hands every
//! entry to a macro of the caller's: [`GAINS`] is built from it here, and `ce150-sim` builds its
//! `Gains` struct (a field per gain) from it, so that a gain added here is everywhere.
//!
//! ```
//! use ce150_core::gains::{self, GAINS};
//! use ce150_core::{ControllerConfig, Params, Preset};
//! let mut cfg = ControllerConfig::preset(Preset::Paper, &Params::default());
//! assert!(gains::gain("k1").unwrap().write(&mut cfg.elevation, 2.0));
//! assert!(!gains::gain("kp").unwrap().write(&mut cfg.elevation, 1.0)); // not a DOB-SMC gain
//! assert_eq!(GAINS[gains::index("k1").unwrap()].unit, "1/s");
//! ```

use crate::AxisConfig;

/// The law of the DOB-SMC gains ([`Gain::law`]).
pub const DOB_SMC: Option<&str> = Some("DOB-SMC");
/// The law of the PID gains ([`Gain::law`]).
pub const PID: Option<&str> = Some("PID");

/// One gain: its name in files, Python and C, unit, law, and where it goes.
#[derive(Clone, Copy, Debug)]
pub struct Gain {
    /// Name, as scenario files, Python and the C API spell it.
    pub name: &'static str,
    /// Unit.
    pub unit: &'static str,
    /// The law that has it ([`DOB_SMC`], [`PID`]; `None`: every law).
    pub law: Option<&'static str>,
    /// What it sets.
    pub description: &'static str,
    write: fn(&mut AxisConfig, f64) -> bool,
}

impl Gain {
    /// Writes `value` into `axis`; false (and `axis` unchanged) if its law has no such gain,
    /// or the part it belongs to (a motor model, the paper's observer).
    pub fn write(&self, axis: &mut AxisConfig, value: f64) -> bool {
        (self.write)(axis, value)
    }
}

/// The one list of gains: calls `$m!` with every gain as
/// `name, "unit", law, "description", |axis, value| -> bool;` (the writer, false if the axis's
/// law lacks the gain), in the order of [`GAINS`].
#[macro_export]
#[rustfmt::skip]
macro_rules! for_each_gain {
    ($m:ident) => {
        $m! {
            k, "rad/s²", $crate::gains::DOB_SMC, "switching gain of the reaching law",
                |a, v| $crate::gains::dob_smc(a, |c| c.sliding.k = v);
            k1, "1/s", $crate::gains::DOB_SMC, "slope of the sliding surface",
                |a, v| $crate::gains::dob_smc(a, |c| c.sliding.k1 = v);
            alpha, "", $crate::gains::DOB_SMC, "reaching-law exponent, in [½, 1]",
                |a, v| $crate::gains::dob_smc(a, |c| c.sliding.alpha = v);
            boundary_layer, "rad/s", $crate::gains::DOB_SMC,
                "boundary layer of the saturated sign (0 = pure sign)",
                |a, v| $crate::gains::dob_smc(a, |c| c.sliding.boundary_layer = v);
            // The paper's observer's gains: not gains of an axis that runs the extended-state one.
            l1, "1/s²", $crate::gains::DOB_SMC, "observer gain l₁",
                |a, v| $crate::gains::reduced_observer(a, |o| o.l1 = v);
            l2, "1/s", $crate::gains::DOB_SMC, "observer gain l₂",
                |a, v| $crate::gains::reduced_observer(a, |o| o.l2 = v);
            eso_bandwidth, "rad/s", $crate::gains::DOB_SMC,
                "bandwidth of the extended-state observer (replaces the paper's observer)",
                |a, v| $crate::gains::dob_smc(a, |c| {
                    let rate_bandwidth = c.eso.map_or(0.0, |e| e.rate_bandwidth);
                    c.eso = Some($crate::EsoConfig { bandwidth: v, rate_bandwidth });
                });
            // Only where an axis runs the extended-state observer.
            eso_rate_bandwidth, "rad/s", $crate::gains::DOB_SMC,
                "pole of the extended-state observer's disturbance-rate state (0 = constant disturbance)",
                |a, v| $crate::gains::eso(a, |e| e.rate_bandwidth = v);
            // Gains of the motor model: only where an axis has one.
            compensator_time_constant, "s", $crate::gains::DOB_SMC,
                "lag compensator's filter time constant T_f (0 = no compensation)",
                |a, v| $crate::gains::motor(a, |m| m.compensator_time_constant = v);
            filter_time_constant, "s", $crate::gains::DOB_SMC,
                "low-pass ahead of the lag compensator T_n (0 = none)",
                |a, v| $crate::gains::motor(a, |m| m.filter_time_constant = v);
            kp, "MU/rad", $crate::gains::PID, "proportional gain",
                |a, v| $crate::gains::pid(a, |c| c.kp = v);
            ki, "MU/(rad·s)", $crate::gains::PID, "integral gain",
                |a, v| $crate::gains::pid(a, |c| c.ki = v);
            kd, "MU·s/rad", $crate::gains::PID, "derivative gain",
                |a, v| $crate::gains::pid(a, |c| c.kd = v);
            reference_bandwidth, "rad/s", None, "bandwidth of the reference smoothing",
                |a, v| { a.reference.bandwidth = v; true };
        }
    };
}

macro_rules! table {
    ($($name:ident, $unit:literal, $law:expr, $description:literal, $write:expr;)*) => {
        /// Every gain, in the order of [`for_each_gain!`](crate::for_each_gain).
        pub const GAINS: [Gain; [$(stringify!($name)),*].len()] = [$(Gain {
            name: stringify!($name),
            unit: $unit,
            law: $law,
            description: $description,
            write: $write,
        }),*];
    };
}

for_each_gain!(table);

/// The gain named `name`.
pub fn gain(name: &str) -> Option<&'static Gain> {
    GAINS.iter().find(|g| g.name == name)
}

/// Where the gain named `name` is in [`GAINS`].
pub fn index(name: &str) -> Option<usize> {
    GAINS.iter().position(|g| g.name == name)
}

/// Applies `f` to a DOB-SMC axis's law; false for another law.
#[doc(hidden)]
pub fn dob_smc(a: &mut AxisConfig, f: impl FnOnce(&mut crate::DobSmcConfig)) -> bool {
    match &mut a.law {
        crate::LawConfig::DobSmc(c) => {
            f(c);
            true
        }
        crate::LawConfig::Pid(_) | crate::LawConfig::Lqi(_) => false,
    }
}

/// Applies `f` to a DOB-SMC axis's extended-state observer; false without one or for another
/// law.
#[doc(hidden)]
pub fn eso(a: &mut AxisConfig, f: impl FnOnce(&mut crate::EsoConfig)) -> bool {
    match &mut a.law {
        crate::LawConfig::DobSmc(crate::DobSmcConfig { eso: Some(e), .. }) => {
            f(e);
            true
        }
        _ => false,
    }
}

/// Applies `f` to a DOB-SMC axis's paper observer; false without one (the extended-state
/// observer replaces it) or for another law.
#[doc(hidden)]
pub fn reduced_observer(a: &mut AxisConfig, f: impl FnOnce(&mut crate::ObserverConfig)) -> bool {
    match &mut a.law {
        crate::LawConfig::DobSmc(c) if c.eso.is_none() => {
            f(&mut c.observer);
            true
        }
        _ => false,
    }
}

/// Applies `f` to a DOB-SMC axis's motor model; false without one or for another law.
#[doc(hidden)]
pub fn motor(a: &mut AxisConfig, f: impl FnOnce(&mut crate::ActuatorConfig)) -> bool {
    match &mut a.law {
        crate::LawConfig::DobSmc(crate::DobSmcConfig {
            actuator: Some(m), ..
        }) => {
            f(m);
            true
        }
        _ => false,
    }
}

/// Applies `f` to a PID axis's law; false for another law.
#[doc(hidden)]
pub fn pid(a: &mut AxisConfig, f: impl FnOnce(&mut crate::PidConfig)) -> bool {
    match &mut a.law {
        crate::LawConfig::Pid(c) => {
            f(c);
            true
        }
        crate::LawConfig::DobSmc(_) | crate::LawConfig::Lqi(_) => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ControllerConfig, LawConfig, Params, Preset};

    /// Every gain changes exactly the field its name says on every preset whose law has it,
    /// read back through the configuration's own structure (not through the table), and
    /// changes nothing on the others.
    #[test]
    fn every_gain_writes_its_own_field_or_nothing() {
        // The field each name means, read from a configuration (None: the axis lacks it).
        fn read(a: &AxisConfig, name: &str) -> Option<f64> {
            let r = a.reference.bandwidth;
            match (&a.law, name) {
                (_, "reference_bandwidth") => Some(r),
                (LawConfig::DobSmc(c), _) => match name {
                    "k" => Some(c.sliding.k),
                    "k1" => Some(c.sliding.k1),
                    "alpha" => Some(c.sliding.alpha),
                    "boundary_layer" => Some(c.sliding.boundary_layer),
                    "l1" if c.eso.is_none() => Some(c.observer.l1),
                    "l2" if c.eso.is_none() => Some(c.observer.l2),
                    "eso_bandwidth" => Some(c.eso.map_or(f64::NAN, |e| e.bandwidth)),
                    "eso_rate_bandwidth" => c.eso.map(|e| e.rate_bandwidth),
                    "compensator_time_constant" => c.actuator.map(|m| m.compensator_time_constant),
                    "filter_time_constant" => c.actuator.map(|m| m.filter_time_constant),
                    _ => None,
                },
                (LawConfig::Pid(c), _) => match name {
                    "kp" => Some(c.kp),
                    "ki" => Some(c.ki),
                    "kd" => Some(c.kd),
                    _ => None,
                },
                (LawConfig::Lqi(_), _) => None,
            }
        }
        let mut written = [0usize; GAINS.len()];
        for preset in Preset::ALL {
            let base = ControllerConfig::preset(preset, &Params::default()).elevation;
            for (i, g) in GAINS.iter().enumerate() {
                let mut a = base;
                let value = 0.123 + i as f64;
                let ok = g.write(&mut a, value);
                assert_eq!(ok, read(&base, g.name).is_some(), "{preset:?} {}", g.name);
                if ok {
                    written[i] += 1;
                    assert_eq!(read(&a, g.name), Some(value), "{preset:?} {}", g.name);
                    // Nothing else moved.
                    for other in GAINS.iter().filter(|o| o.name != g.name) {
                        let (was, is) = (read(&base, other.name), read(&a, other.name));
                        // Setting the ESO's bandwidth gives an axis an ESO: the paper's
                        // observer's gains go, the rate's (zero) comes.
                        let comes_or_goes =
                            matches!(other.name, "l1" | "l2" | "eso_rate_bandwidth");
                        if !comes_or_goes || g.name != "eso_bandwidth" {
                            assert_eq!(
                                was.map(f64::to_bits),
                                is.map(f64::to_bits),
                                "{preset:?} {} moved {}",
                                g.name,
                                other.name
                            );
                        }
                    }
                } else {
                    assert_eq!(a, base, "{preset:?} {}", g.name);
                }
                // The law says which presets take it.
                let law = match base.law {
                    LawConfig::DobSmc(_) => DOB_SMC,
                    LawConfig::Pid(_) => PID,
                    LawConfig::Lqi(_) => Some("LQI"),
                };
                if ok {
                    assert!(g.law.is_none() || g.law == law, "{preset:?} {}", g.name);
                }
            }
        }
        // Every gain is some preset's.
        assert!(written.iter().all(|&n| n > 0), "{written:?}");
        // Names are unique and `gain`/`index` find them.
        for (i, g) in GAINS.iter().enumerate() {
            assert_eq!(index(g.name), Some(i));
            assert_eq!(gain(g.name).map(|h| h.name), Some(g.name));
        }
        assert!(gain("mass").is_none() && index("").is_none());
    }
}
