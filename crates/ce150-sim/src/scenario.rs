//! What a scenario is: duration and rates, initial state, references, controller, disturbances,
//! plant deviations and the sensor model.

use ce150_core::Preset;

/// Where the run starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Initial {
    /// At rest on the lower elevation stop, motors off, at azimuth `phi` (rad).
    Rest {
        /// Azimuth, rad.
        phi: f64,
    },
    /// Hovering at rest at (ψ, φ) (rad), motors at the trim of the *plant's* parameters.
    Trimmed {
        /// Elevation, rad.
        psi: f64,
        /// Azimuth, rad.
        phi: f64,
    },
}

/// A reference program for one axis: each `(t, value)` holds from time `t` (s) on, value in rad.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    /// Breakpoints, sorted by time; before the first, its value holds.
    pub steps: Vec<(f64, f64)>,
}

impl Program {
    /// The raw reference at time `t`.
    pub fn at(&self, t: f64) -> f64 {
        let mut v = self.steps.first().map_or(0.0, |s| s.1);
        for &(ts, val) in &self.steps {
            if t >= ts {
                v = val;
            } else {
                break;
            }
        }
        v
    }
}

/// One additive disturbance term on one axis, in rad/s².
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Disturbance {
    /// The paper's wind gust `low·sin(0.5 t) + high·sin(50 t)`.
    Gust {
        /// Amplitude of the 0.5 rad/s component, rad/s².
        low: f64,
        /// Amplitude of the 50 rad/s component, rad/s².
        high: f64,
    },
    /// A constant.
    Constant(f64),
    /// `value` from time `at` (s) on.
    Step {
        /// Onset, s.
        at: f64,
        /// Size, rad/s².
        value: f64,
    },
}

impl Disturbance {
    /// Value at time `t`, rad/s².
    pub fn at(&self, t: f64) -> f64 {
        match *self {
            Self::Gust { low, high } => low * (0.5 * t).sin() + high * (50.0 * t).sin(),
            Self::Constant(v) => v,
            Self::Step { at, value } => {
                if t >= at {
                    value
                } else {
                    0.0
                }
            }
        }
    }
}

/// How the plant's parameters differ from the controller's nominal ones.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Deviation {
    /// The plant is the nominal model.
    None,
    /// Every physical coefficient scaled by an independent draw from U(1 − f, 1 + f).
    Uniform {
        /// Fraction f, e.g. 0.3 for ±30 %.
        fraction: f64,
        /// Seed of the draw.
        seed: u64,
    },
}

/// The sensor model: quantisation then additive Gaussian noise, per axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sensor {
    /// Quantisation step, rad (0 = none).
    pub quantization: f64,
    /// Noise standard deviation, rad (0 = none).
    pub noise_std: f64,
    /// Seed of the noise.
    pub seed: u64,
}

/// A complete scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Name, for reports.
    pub name: String,
    /// One line saying what it is.
    pub description: String,
    /// Simulated time, s.
    pub duration: f64,
    /// Controller sample time, s (default 1 ms).
    pub dt: f64,
    /// Plant RK4 steps per controller sample.
    pub substeps: u32,
    /// Initial state.
    pub initial: Initial,
    /// Reference programs (elevation, azimuth).
    pub reference: [Program; 2],
    /// Controller preset.
    pub preset: Preset,
    /// Disturbances (elevation, azimuth), summed per axis.
    pub disturbance: [Vec<Disturbance>; 2],
    /// Plant parameter deviations.
    pub deviation: Deviation,
    /// Unmodelled Coulomb friction added to the plant (C_ψ, C_φ), N·m.
    pub coulomb: [f64; 2],
    /// Sensor model.
    pub sensor: Sensor,
    /// One-sample computation delay.
    pub delay: bool,
}

impl Scenario {
    /// Total disturbance (d_ψ, d_φ) at time `t`, rad/s².
    pub fn disturbance_at(&self, t: f64) -> [f64; 2] {
        [
            self.disturbance[0].iter().map(|d| d.at(t)).sum(),
            self.disturbance[1].iter().map(|d| d.at(t)).sum(),
        ]
    }

    /// Raw references at time `t`, rad.
    pub fn reference_at(&self, t: f64) -> [f64; 2] {
        [self.reference[0].at(t), self.reference[1].at(t)]
    }
}
