//! Gain overrides on a preset, per axis: what a scenario file's `[controller.elevation]` table
//! and Python's `Controller(**gains)` set. Validation stays in the core's constructors.

use ce150_core::axis::{DobSmcConfig, LawConfig};
use ce150_core::gains::DOB_SMC;
use ce150_core::{AxisConfig, ControllerConfig};
use serde::{Deserialize, Serialize};

pub use ce150_core::gains::{GAINS, Gain, gain};

macro_rules! gains_struct {
    ($($name:ident, $unit:literal, $law:expr, $description:literal, $write:expr;)*) => {
        /// Overrides for one axis, a field per gain of the core's table
        /// ([`ce150_core::gains::GAINS`]); `None` keeps the preset's value.
        #[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
        pub struct Gains {
            $(
                #[doc = concat!("The ", stringify!($name), " gain, ", $unit, ": ", $description, ".")]
                pub $name: Option<f64>,
            )*
        }

        /// Each gain's field, in the order of [`GAINS`].
        const SLOTS: [fn(&mut Gains) -> &mut Option<f64>; GAINS.len()] =
            [$(|g| &mut g.$name),*];
    };
}

ce150_core::for_each_gain!(gains_struct);

/// The law a DOB-SMC axis without a motor model (`paper`, `dob`) is named by when a gain of the
/// motor model is set on it.
pub const NO_MOTOR_LAW: &str = "DOB-SMC (no motor model)";
/// The law a DOB-SMC axis with an extended-state observer (`robust`) is named by when a gain of
/// the paper's observer it does not run is set on it.
pub const ESO_LAW: &str = "DOB-SMC (extended-state observer)";
/// The law a DOB-SMC axis without an extended-state observer is named by when a gain of the
/// ESO's rate state is set on it.
pub const NO_ESO_LAW: &str = "DOB-SMC (no extended-state observer)";

/// The gains' names, comma-separated (for messages).
pub fn names() -> String {
    GAINS.map(|g| g.name).join(", ")
}

/// A gain that does not exist in the axis's law.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NotInLaw {
    /// The gain's name.
    pub gain: &'static str,
    /// The law's name.
    pub law: &'static str,
}

impl std::fmt::Display for NotInLaw {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "`{}` is not a gain of the {} law", self.gain, self.law)
    }
}

impl Gains {
    /// Sets gain `name` (one of [`GAINS`]); false if there is no such gain.
    pub fn set(&mut self, name: &str, value: f64) -> bool {
        ce150_core::gains::index(name).is_some_and(|i| {
            *SLOTS[i](self) = Some(value);
            true
        })
    }

    /// True if nothing is overridden.
    pub fn is_empty(&self) -> bool {
        *self == Self::default()
    }

    /// Writes the overrides into `axis`; the first one its law does not have is an error.
    pub fn apply(&self, axis: &mut AxisConfig) -> Result<(), NotInLaw> {
        let law = match axis.law {
            LawConfig::DobSmc(_) => "DOB-SMC",
            LawConfig::Pid(_) => "PID",
            LawConfig::Lqi(_) => "LQI",
        };
        let mut g = *self;
        for (gain, slot) in GAINS.iter().zip(SLOTS) {
            if let Some(v) = *slot(&mut g)
                && !gain.write(axis, v)
            {
                // A DOB-SMC gain refused by a DOB-SMC axis: a part it does not have.
                let law = match &axis.law {
                    LawConfig::DobSmc(DobSmcConfig { eso: Some(_), .. }) if gain.law == DOB_SMC => {
                        ESO_LAW
                    }
                    LawConfig::DobSmc(_) if gain.name == "eso_rate_bandwidth" => NO_ESO_LAW,
                    LawConfig::DobSmc(_) if gain.law == DOB_SMC => NO_MOTOR_LAW,
                    _ => law,
                };
                return Err(NotInLaw {
                    gain: gain.name,
                    law,
                });
            }
        }
        Ok(())
    }
}

/// Applies per-axis overrides (elevation, azimuth) to a whole configuration.
pub fn apply(cfg: &mut ControllerConfig, gains: &[Gains; 2]) -> Result<(), (usize, NotInLaw)> {
    gains[0].apply(&mut cfg.elevation).map_err(|e| (0, e))?;
    gains[1].apply(&mut cfg.azimuth).map_err(|e| (1, e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use ce150_core::{EsoConfig, Params, Preset};

    fn on(preset: Preset, name: &str, value: f64) -> Result<ControllerConfig, NotInLaw> {
        let mut cfg = ControllerConfig::preset(preset, &Params::default());
        let mut g = Gains::default();
        assert!(g.set(name, value), "{name}");
        g.apply(&mut cfg.elevation)?;
        Ok(cfg)
    }

    /// The new gains land where they belong, and a law without the part says so by name.
    #[test]
    fn the_robust_gains_reach_their_parts_or_name_the_missing_one() {
        let cfg = on(Preset::ActuatorAware, "eso_bandwidth", 15.0).unwrap();
        let LawConfig::DobSmc(c) = cfg.elevation.law else {
            unreachable!()
        };
        assert_eq!(c.eso, Some(EsoConfig::constant(15.0)));
        let cfg = on(Preset::Robust, "filter_time_constant", 0.02).unwrap();
        let LawConfig::DobSmc(c) = cfg.elevation.law else {
            unreachable!()
        };
        assert_eq!(c.actuator.unwrap().filter_time_constant, 0.02);
        let err = |p, n| on(p, n, 1.0).unwrap_err().to_string();
        assert_eq!(
            err(Preset::Paper, "filter_time_constant"),
            "`filter_time_constant` is not a gain of the DOB-SMC (no motor model) law"
        );
        assert_eq!(
            err(Preset::Robust, "l1"),
            "`l1` is not a gain of the DOB-SMC (extended-state observer) law"
        );
        assert_eq!(
            err(Preset::Paper, "kp"),
            "`kp` is not a gain of the DOB-SMC law"
        );
        assert_eq!(
            err(Preset::Pid, "eso_bandwidth"),
            "`eso_bandwidth` is not a gain of the PID law"
        );
        assert_eq!(
            err(Preset::ActuatorAware, "eso_rate_bandwidth"),
            "`eso_rate_bandwidth` is not a gain of the DOB-SMC (no extended-state observer) law"
        );
        let cfg = on(Preset::Robust, "eso_rate_bandwidth", 3.0).unwrap();
        let LawConfig::DobSmc(c) = cfg.elevation.law else {
            unreachable!()
        };
        assert_eq!(c.eso.map(|e| e.rate_bandwidth), Some(3.0));
    }

    /// Each gain is set by its name and lands in the field scenario files and logs call by
    /// that name.
    #[test]
    fn each_gain_is_the_field_of_its_name() {
        for (i, g) in GAINS.iter().enumerate() {
            let mut gains = Gains::default();
            assert!(gains.set(g.name, i as f64 + 0.5), "{}", g.name);
            let json = serde_json::to_value(gains).unwrap();
            let set: Vec<_> = json
                .as_object()
                .unwrap()
                .iter()
                .filter(|(_, v)| !v.is_null())
                .collect();
            assert_eq!(set.len(), 1, "{}", g.name);
            assert_eq!(set[0].0, g.name);
            assert_eq!(set[0].1.as_f64(), Some(i as f64 + 0.5));
        }
        assert_eq!(
            serde_json::to_value(Gains::default())
                .unwrap()
                .as_object()
                .unwrap()
                .len(),
            GAINS.len()
        );
        assert!(!Gains::default().set("mass", 1.0));
    }
}
