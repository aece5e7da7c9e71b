//! Gain overrides on a preset, per axis: what a scenario file's `[controller.elevation]` table
//! and Python's `Controller(**gains)` set. Validation stays in the core's constructors.

use ce150_core::axis::LawConfig;
use ce150_core::{AxisConfig, ControllerConfig};
use serde::{Deserialize, Serialize};

/// Overrides for one axis; `None` keeps the preset's value.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Gains {
    /// Switching gain k, rad/s² (DOB-SMC).
    pub k: Option<f64>,
    /// Surface slope k₁, 1/s (DOB-SMC).
    pub k1: Option<f64>,
    /// Reaching-law exponent α ∈ [½, 1] (DOB-SMC).
    pub alpha: Option<f64>,
    /// Boundary layer of the saturated sign, rad/s (DOB-SMC; 0 = pure sign).
    pub boundary_layer: Option<f64>,
    /// Observer gain l₁, 1/s (DOB-SMC).
    pub l1: Option<f64>,
    /// Observer gain l₂, 1/s² (DOB-SMC).
    pub l2: Option<f64>,
    /// Proportional gain, MU/rad (PID).
    pub kp: Option<f64>,
    /// Integral gain, MU/(rad·s) (PID).
    pub ki: Option<f64>,
    /// Derivative gain, MU·s/rad (PID).
    pub kd: Option<f64>,
    /// Reference-smoothing bandwidth, rad/s (every law).
    pub reference_bandwidth: Option<f64>,
}

/// Names of the fields of [`Gains`], as files and Python spell them.
pub const GAIN_NAMES: [&str; 10] = [
    "k",
    "k1",
    "alpha",
    "boundary_layer",
    "l1",
    "l2",
    "kp",
    "ki",
    "kd",
    "reference_bandwidth",
];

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
    /// Sets gain `name` (one of [`GAIN_NAMES`]); false if there is no such gain.
    pub fn set(&mut self, name: &str, value: f64) -> bool {
        let slot = match name {
            "k" => &mut self.k,
            "k1" => &mut self.k1,
            "alpha" => &mut self.alpha,
            "boundary_layer" => &mut self.boundary_layer,
            "l1" => &mut self.l1,
            "l2" => &mut self.l2,
            "kp" => &mut self.kp,
            "ki" => &mut self.ki,
            "kd" => &mut self.kd,
            "reference_bandwidth" => &mut self.reference_bandwidth,
            _ => return false,
        };
        *slot = Some(value);
        true
    }

    /// True if nothing is overridden.
    pub fn is_empty(&self) -> bool {
        *self == Self::default()
    }

    /// Writes the overrides into `axis`.
    pub fn apply(&self, axis: &mut AxisConfig) -> Result<(), NotInLaw> {
        if let Some(b) = self.reference_bandwidth {
            axis.reference.bandwidth = b;
        }
        match &mut axis.law {
            LawConfig::DobSmc(c) => {
                let pid = [("kp", self.kp), ("ki", self.ki), ("kd", self.kd)];
                if let Some((gain, _)) = pid.iter().find(|g| g.1.is_some()) {
                    return Err(NotInLaw {
                        gain,
                        law: "DOB-SMC",
                    });
                }
                let s = &mut c.sliding;
                set(&mut s.k, self.k);
                set(&mut s.k1, self.k1);
                set(&mut s.alpha, self.alpha);
                set(&mut s.boundary_layer, self.boundary_layer);
                set(&mut c.observer.l1, self.l1);
                set(&mut c.observer.l2, self.l2);
                Ok(())
            }
            LawConfig::Pid(c) => {
                let smc = [
                    ("k", self.k),
                    ("k1", self.k1),
                    ("alpha", self.alpha),
                    ("boundary_layer", self.boundary_layer),
                    ("l1", self.l1),
                    ("l2", self.l2),
                ];
                if let Some((gain, _)) = smc.iter().find(|g| g.1.is_some()) {
                    return Err(NotInLaw { gain, law: "PID" });
                }
                set(&mut c.kp, self.kp);
                set(&mut c.ki, self.ki);
                set(&mut c.kd, self.kd);
                Ok(())
            }
        }
    }
}

fn set(slot: &mut f64, v: Option<f64>) {
    if let Some(v) = v {
        *slot = v;
    }
}

/// Applies per-axis overrides (elevation, azimuth) to a whole configuration.
pub fn apply(cfg: &mut ControllerConfig, gains: &[Gains; 2]) -> Result<(), (usize, NotInLaw)> {
    gains[0].apply(&mut cfg.elevation).map_err(|e| (0, e))?;
    gains[1].apply(&mut cfg.azimuth).map_err(|e| (1, e))
}
