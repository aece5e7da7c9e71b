//! What a scenario is: duration and rates, initial state, references, controller, disturbances,
//! plant deviations and the sensor model. Built-in scenarios are made in code ([`mod@crate::builtin`]),
//! others are read from TOML ([`crate::file`]); both end up as this one type.

use ce150_core::{Params, Preset};
use serde::{Deserialize, Serialize};

use crate::gains::Gains;
use crate::param_file::ParamSet;
use crate::rng::Rng;

/// Where the run starts.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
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

/// One piece of a reference program, starting at `at` (s) and lasting until the next one.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Segment {
    /// Jump to `value` (rad) and hold it: a step.
    Hold {
        /// Start, s.
        at: f64,
        /// Level, rad.
        value: f64,
    },
    /// Move linearly from the level reached so far to `to` (rad) in `duration` (s), then hold.
    Ramp {
        /// Start, s.
        at: f64,
        /// Time to reach `to`, s.
        duration: f64,
        /// End level, rad.
        to: f64,
    },
    /// Oscillate about the level reached so far: `level + amplitude·sin(2π·frequency·(t − at))`.
    Sine {
        /// Start, s.
        at: f64,
        /// Amplitude, rad.
        amplitude: f64,
        /// Frequency, Hz.
        frequency: f64,
    },
}

impl Segment {
    /// Start time, s.
    pub fn start(&self) -> f64 {
        match *self {
            Self::Hold { at, .. } | Self::Ramp { at, .. } | Self::Sine { at, .. } => at,
        }
    }

    /// Value at `t ≥ start` given the level `level` the program had reached before it.
    fn value(&self, level: f64, t: f64) -> f64 {
        match *self {
            Self::Hold { value, .. } => value,
            Self::Ramp { at, duration, to } => {
                let s = ((t - at) / duration).clamp(0.0, 1.0);
                level + (to - level) * s
            }
            Self::Sine {
                at,
                amplitude,
                frequency,
            } => level + amplitude * libm::sin(2.0 * std::f64::consts::PI * frequency * (t - at)),
        }
    }

    /// The level the segment leaves for the next one.
    fn end_level(&self, level: f64) -> f64 {
        match *self {
            Self::Hold { value, .. } => value,
            Self::Ramp { to, .. } => to,
            Self::Sine { .. } => level,
        }
    }
}

/// A reference program for one axis: segments sorted by start time. Before the first segment
/// the program sits at the first segment's starting level (a hold's value, otherwise 0).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Program {
    /// Segments, sorted by start time.
    pub segments: Vec<Segment>,
}

/// One step of a program, for the per-step metrics.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Step {
    /// Start, s.
    pub t0: f64,
    /// End (the next segment's start or the run's end), s.
    pub t1: f64,
    /// Level before the step (`None` for the first segment: the run's initial value), rad.
    pub from: Option<f64>,
    /// Level held, rad.
    pub to: f64,
}

impl Program {
    /// A program of steps: each `(t, value)` holds from time `t` (s) on, value in rad.
    pub fn steps(steps: &[(f64, f64)]) -> Self {
        Self {
            segments: steps
                .iter()
                .map(|&(at, value)| Segment::Hold { at, value })
                .collect(),
        }
    }

    /// A constant.
    pub fn constant(value: f64) -> Self {
        Self::steps(&[(0.0, value)])
    }

    fn initial_level(&self) -> f64 {
        match self.segments.first() {
            Some(Segment::Hold { value, .. }) => *value,
            _ => 0.0,
        }
    }

    /// The raw reference at time `t`, rad.
    pub fn at(&self, t: f64) -> f64 {
        let mut level = self.initial_level();
        let mut v = level;
        for s in &self.segments {
            if t < s.start() {
                break;
            }
            v = s.value(level, t);
            level = s.end_level(level);
        }
        v
    }

    /// A cursor that answers [`Program::at`] in constant time for times that do not decrease
    /// (a run's), so a long program costs its length once, not once a sample.
    pub fn cursor(&self) -> ProgramCursor<'_> {
        ProgramCursor {
            program: self,
            next: 0,
            level: self.initial_level(),
            current: None,
            last_t: f64::NEG_INFINITY,
        }
    }

    /// The holds of the program with their extent, for overshoot and settling metrics; ramps
    /// and sines count only in the integral metrics.
    pub fn holds(&self, duration: f64) -> Vec<Step> {
        let mut out = Vec::new();
        let mut level = self.initial_level();
        for (k, s) in self.segments.iter().enumerate() {
            let t1 = self.segments.get(k + 1).map_or(duration, Segment::start);
            if let Segment::Hold { at, value } = *s {
                out.push(Step {
                    t0: at,
                    t1,
                    from: (k > 0).then_some(level),
                    to: value,
                });
            }
            level = s.end_level(level);
        }
        out
    }
}

/// [`Program::at`] for non-decreasing times, walking the segments once (an earlier time starts
/// the walk again). The same values, bit for bit.
#[derive(Clone, Debug)]
pub struct ProgramCursor<'a> {
    program: &'a Program,
    /// The next segment not yet started.
    next: usize,
    /// The level the started segments leave.
    level: f64,
    /// The last started segment and the level before it.
    current: Option<(usize, f64)>,
    last_t: f64,
}

impl ProgramCursor<'_> {
    /// The raw reference at time `t`, rad.
    pub fn at(&mut self, t: f64) -> f64 {
        if t < self.last_t {
            *self = self.program.cursor();
        }
        self.last_t = t;
        let segments = &self.program.segments;
        while self.next < segments.len() && t >= segments[self.next].start() {
            self.current = Some((self.next, self.level));
            self.level = segments[self.next].end_level(self.level);
            self.next += 1;
        }
        match self.current {
            Some((i, level)) => segments[i].value(level, t),
            None => self.program.initial_level(),
        }
    }
}

/// One additive disturbance term on one axis, in rad/s² (torque divided by a_ψ).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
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
    /// `value` for `duration` (s) from `at` (s), again every `every` (s): a gust that comes back
    /// on a schedule, one term however long the run.
    Pulse {
        /// First onset, s.
        at: f64,
        /// How long each lasts, s.
        duration: f64,
        /// Period, s.
        every: f64,
        /// Size, rad/s².
        value: f64,
    },
    /// First-order filtered white noise (an Ornstein–Uhlenbeck process): stationary standard
    /// deviation `std`, corner `bandwidth`, drawn at the controller's rate from `seed` and
    /// interpolated linearly in between so the integrator sees a continuous signal.
    Noise {
        /// Stationary standard deviation, rad/s².
        std: f64,
        /// Corner frequency, rad/s.
        bandwidth: f64,
        /// Seed of the draw.
        seed: u64,
    },
}

/// One first-order (Ornstein-Uhlenbeck) noise term, drawn forward one sample at a time.
#[derive(Clone, Debug)]
struct NoiseTerm {
    a: f64,
    b: f64,
    rng: Rng,
    x: f64,
    /// How it starts (to draw again from the beginning).
    start: (Rng, f64),
}

/// The sum of a scenario axis's noise terms at each sample index, drawn as the run advances:
/// memory stays the same whatever the duration. The few latest values are kept; an earlier
/// index (never asked for by a run, which moves forward) draws again from the start.
#[derive(Clone, Debug)]
struct LazyNoise {
    terms: Vec<NoiseTerm>,
    /// Index of the next value to draw.
    next: usize,
    /// The last values drawn, `recent[i]` at index `next - RECENT + i`.
    recent: [f64; LazyNoise::RECENT],
}

impl LazyNoise {
    const RECENT: usize = 8;

    fn value(&mut self, k: usize) -> f64 {
        if k + Self::RECENT < self.next {
            for t in &mut self.terms {
                (t.rng, t.x) = t.start;
            }
            self.next = 0;
        }
        while self.next <= k {
            // The terms' sum in the order they are listed, as the whole-run draw added them.
            let mut s = 0.0;
            for t in &mut self.terms {
                s += t.x;
                t.x = t.a * t.x + t.b * t.rng.normal();
            }
            self.recent.rotate_left(1);
            self.recent[Self::RECENT - 1] = s;
            self.next += 1;
        }
        self.recent[Self::RECENT - (self.next - k)]
    }
}

/// A scenario's disturbances made ready to evaluate; the noise terms are drawn as the run goes.
#[derive(Clone, Debug)]
pub struct DisturbanceSignal {
    terms: [Vec<Disturbance>; 2],
    noise: [Option<core::cell::RefCell<LazyNoise>>; 2],
    /// Last sample index the noise is drawn for (the run's sample count).
    last: usize,
    dt: f64,
}

impl DisturbanceSignal {
    /// The disturbances of `sc`.
    pub fn new(sc: &Scenario) -> Self {
        let noise = std::array::from_fn(|axis| {
            let terms: Vec<NoiseTerm> = sc.disturbance[axis]
                .iter()
                .filter_map(|d| match *d {
                    Disturbance::Noise {
                        std,
                        bandwidth,
                        seed,
                    } => {
                        // Exact discretisation of dx = −ω x dt + σ√(2ω) dW, started stationary.
                        let a = libm::exp(-bandwidth * sc.dt);
                        let b = std * (1.0 - a * a).sqrt();
                        let mut rng = Rng::new(seed);
                        let x = std * rng.normal();
                        Some(NoiseTerm {
                            a,
                            b,
                            rng,
                            x,
                            start: (rng, x),
                        })
                    }
                    _ => None,
                })
                .collect();
            (!terms.is_empty()).then(|| {
                core::cell::RefCell::new(LazyNoise {
                    terms,
                    next: 0,
                    recent: [0.0; LazyNoise::RECENT],
                })
            })
        });
        Self {
            terms: sc.disturbance.clone(),
            noise,
            last: sc.samples(),
            dt: sc.dt,
        }
    }

    /// Total disturbance (d_ψ, d_φ) at time `t`, rad/s².
    pub fn at(&self, t: f64) -> [f64; 2] {
        // Every gust term has the same two sines; they are taken once for all terms and axes.
        let gusts = self.terms.iter().flatten();
        let sines = if gusts.clone().any(|d| matches!(d, Disturbance::Gust { .. })) {
            Disturbance::gust_sines(t)
        } else {
            [0.0; 2]
        };
        std::array::from_fn(|axis| {
            let mut d: f64 = self.terms[axis].iter().map(|d| d.value(t, sines)).sum();
            if let Some(w) = &self.noise[axis] {
                // Linear between the samples' values.
                let x = (t / self.dt).max(0.0);
                let k = (x as usize).min(self.last);
                let f = (x - k as f64).clamp(0.0, 1.0);
                let mut w = w.borrow_mut();
                let (w1, w0) = (w.value(k + 1), w.value(k));
                d += w0 + f * (w1 - w0);
            }
            d
        })
    }
}

/// [`DisturbanceSignal::at`] remembering its last three times: RK4 asks for t, t + h/2 twice
/// and t + h, and the next sample starts at that t + h, so a sample costs two evaluations
/// instead of five (the gusts' sines are a third of a `paper-sim` run otherwise). Same values,
/// bit for bit.
#[derive(Debug)]
pub struct MemoDisturbance<'a> {
    signal: &'a DisturbanceSignal,
    // Times and values apart, so a lookup compares three floats without copying the values.
    times: [core::cell::Cell<f64>; 3],
    values: [core::cell::Cell<[f64; 2]>; 3],
    next: core::cell::Cell<usize>,
}

impl<'a> MemoDisturbance<'a> {
    /// Wraps `signal`.
    pub fn new(signal: &'a DisturbanceSignal) -> Self {
        Self {
            signal,
            // NaN equals nothing: no time is remembered yet.
            times: std::array::from_fn(|_| core::cell::Cell::new(f64::NAN)),
            values: Default::default(),
            next: core::cell::Cell::new(0),
        }
    }

    /// The disturbance at `t`, rad/s².
    pub fn at(&self, t: f64) -> [f64; 2] {
        for (k, v) in self.times.iter().zip(&self.values) {
            if k.get() == t {
                return v.get();
            }
        }
        let v = self.signal.at(t);
        let i = self.next.get();
        self.times[i].set(t);
        self.values[i].set(v);
        self.next.set(if i == 2 { 0 } else { i + 1 });
        v
    }
}

impl Disturbance {
    /// Value at time `t` of the deterministic terms, rad/s² (noise: 0, see
    /// [`DisturbanceSignal`]).
    pub fn at(&self, t: f64) -> f64 {
        self.value(t, Self::gust_sines(t))
    }

    /// sin(0.5 t) and sin(50 t), the gust's two components.
    fn gust_sines(t: f64) -> [f64; 2] {
        // libm, like the plant: the same values on every platform.
        [libm::sin(0.5 * t), libm::sin(50.0 * t)]
    }

    /// [`Disturbance::at`] given the gust's sines at `t`.
    fn value(&self, t: f64, gust: [f64; 2]) -> f64 {
        match *self {
            Self::Gust { low, high } => low * gust[0] + high * gust[1],
            Self::Constant(v) => v,
            Self::Step { at, value } => {
                if t >= at {
                    value
                } else {
                    0.0
                }
            }
            Self::Pulse {
                at,
                duration,
                every,
                value,
            } => {
                if t >= at && (t - at) % every < duration {
                    value
                } else {
                    0.0
                }
            }
            Self::Noise { .. } => 0.0,
        }
    }
}

/// How the plant's parameters differ from the controller's nominal ones: an optional uniform
/// draw for every physical coefficient, then per-parameter relative deviations on top (a named
/// parameter's deviation replaces its draw).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Deviation {
    /// Every physical coefficient scaled by an independent draw from U(1 − f, 1 + f); 0 = none.
    pub uniform: f64,
    /// Seed of the draw.
    pub seed: u64,
    /// Relative deviations by parameter, in the order of [`Params::PHYSICAL_NAMES`]
    /// (0.1 = +10 %).
    pub relative: [Option<f64>; 17],
}

impl Deviation {
    /// No deviation: the plant is the nominal model.
    pub const NONE: Self = Self {
        uniform: 0.0,
        seed: 0,
        relative: [None; 17],
    };

    /// A uniform ±`fraction` draw with `seed`.
    pub fn uniform(fraction: f64, seed: u64) -> Self {
        Self {
            uniform: fraction,
            seed,
            ..Self::NONE
        }
    }

    /// The relative deviations this gives, in the order of [`Params::PHYSICAL_NAMES`].
    pub fn relative_deviations(&self) -> [f64; 17] {
        let mut rng = Rng::new(self.seed);
        let f = self.uniform;
        std::array::from_fn(|i| {
            // Always draw, so naming one parameter does not shift the others' draws.
            let drawn = if f > 0.0 { rng.range(-f, f) } else { 0.0 };
            self.relative[i].unwrap_or(drawn)
        })
    }

    /// `nominal` with these deviations applied.
    pub fn apply(&self, nominal: &Params) -> Params {
        nominal.scaled(&self.relative_deviations())
    }
}

/// The sensor model: quantisation then additive Gaussian noise, per axis.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sensor {
    /// Quantisation step, rad (0 = none).
    pub quantization: f64,
    /// Noise standard deviation, rad (0 = none).
    pub noise_std: f64,
    /// Seed of the noise.
    pub seed: u64,
}

impl Sensor {
    /// A perfect sensor.
    pub const PERFECT: Self = Self {
        quantization: 0.0,
        noise_std: 0.0,
        seed: 0,
    };
}

/// A complete scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scenario {
    /// Name, for reports.
    pub name: String,
    /// One line saying what it is.
    pub description: String,
    /// Simulated time, s.
    pub duration: f64,
    /// Controller sample time, s (default 1 ms).
    pub dt: f64,
    /// Plant RK4 steps per controller sample (the plant's step is `dt / substeps`).
    pub substeps: u32,
    /// Initial state.
    pub initial: Initial,
    /// Reference programs (elevation, azimuth).
    pub reference: [Program; 2],
    /// Controller preset.
    #[serde(with = "preset_name")]
    pub preset: Preset,
    /// Gain overrides on the preset (elevation, azimuth); applied only when the scenario runs
    /// with its own preset.
    pub gains: [Gains; 2],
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
    /// Sensor faults injected into the measurements (to try the controller's fault policy).
    #[serde(default)]
    pub faults: Vec<SensorFault>,
    /// The controller's nominal model: these values over the published parameters (a fitted
    /// model from `identify`, say). The plant does not follow it.
    #[serde(default)]
    pub model: ParamSet,
    /// The plant's parameters before the deviation: these values over the published ones (a
    /// fitted model as the plant, say).
    #[serde(default)]
    pub plant: ParamSet,
}

/// What an injected sensor fault does to a measurement.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum FaultKind {
    /// The measurement is NaN (a read error, a broken cable).
    Nan,
    /// The measurement repeats the last one before the fault (a dropout, a stuck encoder).
    Stuck,
    /// The motors keep the last command they received before the fault (a lost link to the
    /// drive); the controller goes on computing and does not know. `axis` is ignored: a link
    /// carries both commands.
    CommandLoss,
}

/// A fault on one axis or both (a sensor's) or on the command link, from `at` for `duration`
/// seconds, repeated every `every` seconds if given (a schedule for long runs).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SensorFault {
    /// What it does.
    pub kind: FaultKind,
    /// The axis it hits (0 elevation, 1 azimuth), or both if `None`.
    pub axis: Option<usize>,
    /// First start, s.
    pub at: f64,
    /// How long each occurrence lasts, s.
    pub duration: f64,
    /// Period of the repetition, s (`None`: once).
    pub every: Option<f64>,
}

impl SensorFault {
    /// Whether it is on at time `t` (s) on axis `axis`.
    pub fn active(&self, t: f64, axis: usize) -> bool {
        if self.axis.is_some_and(|a| a != axis) || t < self.at {
            return false;
        }
        let since = match self.every {
            Some(p) => (t - self.at) % p,
            None => t - self.at,
        };
        since < self.duration
    }
}

/// Presets by name in serialised scenarios (the core has no serde).
mod preset_name {
    use ce150_core::Preset;
    use serde::{Deserialize, Deserializer, Serializer, de::Error};

    pub fn serialize<S: Serializer>(p: &Preset, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(p.name())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Preset, D::Error> {
        let name = String::deserialize(d)?;
        Preset::from_name(&name).ok_or_else(|| D::Error::custom(format!("unknown preset {name:?}")))
    }
}

impl Scenario {
    /// The scenario as JSON, exact to the last bit of every number (for pickling).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a scenario always serialises")
    }

    /// The scenario from [`Scenario::to_json`]'s output.
    pub fn from_json(s: &str) -> Result<Self, String> {
        serde_json::from_str(s).map_err(|e| e.to_string())
    }
}

/// Most controller samples a run may have: about three years at 1 kHz. Runs stream their log
/// and metrics, so memory sets no limit; this only keeps a typo in `duration` or `dt` from
/// starting a run that never ends.
pub const MAX_SAMPLES: usize = 100_000_000_000;

impl Scenario {
    /// A scenario with the defaults: 1 ms sample, one plant step per sample, trimmed start at
    /// (0, 0), zero references, the actuator-aware preset, nothing disturbing.
    pub fn new(name: &str, description: &str, duration: f64) -> Self {
        Self {
            name: name.into(),
            description: description.into(),
            duration,
            dt: 1e-3,
            substeps: 1,
            initial: Initial::Trimmed { psi: 0.0, phi: 0.0 },
            reference: [Program::constant(0.0), Program::constant(0.0)],
            preset: Preset::ActuatorAware,
            gains: [Gains::default(); 2],
            disturbance: [vec![], vec![]],
            deviation: Deviation::NONE,
            coulomb: [0.0, 0.0],
            sensor: Sensor::PERFECT,
            delay: false,
            faults: Vec::new(),
            model: ParamSet::default(),
            plant: ParamSet::default(),
        }
    }

    /// Number of controller samples.
    pub fn samples(&self) -> usize {
        (self.duration / self.dt).round() as usize
    }

    /// Raw references at time `t`, rad.
    pub fn reference_at(&self, t: f64) -> [f64; 2] {
        [self.reference[0].at(t), self.reference[1].at(t)]
    }

    /// The controller's nominal model: `published` with the scenario's `model` values.
    pub fn model_params(&self, published: &Params) -> Params {
        self.model.apply(published)
    }

    /// The plant's parameters: `nominal` (the published ones) with the scenario's `plant`
    /// values, deviated, plus the unmodelled friction.
    pub fn plant_params(&self, nominal: &Params) -> Params {
        let mut p = self.deviation.apply(&self.plant.apply(nominal));
        p.c_psi += self.coulomb[0];
        p.c_phi += self.coulomb[1];
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn programs_compose_holds_ramps_and_sines() {
        let p = Program {
            segments: vec![
                Segment::Hold {
                    at: 0.0,
                    value: 1.0,
                },
                Segment::Ramp {
                    at: 2.0,
                    duration: 2.0,
                    to: 3.0,
                },
                Segment::Sine {
                    at: 6.0,
                    amplitude: 0.5,
                    frequency: 0.25,
                },
                Segment::Hold {
                    at: 10.0,
                    value: -1.0,
                },
            ],
        };
        assert_eq!(p.at(-1.0), 1.0);
        assert_eq!(p.at(1.0), 1.0);
        assert!((p.at(3.0) - 2.0).abs() < 1e-12);
        assert_eq!(p.at(5.0), 3.0);
        // A quarter period after the sine's start: level + amplitude.
        assert!((p.at(7.0) - 3.5).abs() < 1e-12);
        assert_eq!(p.at(11.0), -1.0);
        let h = p.holds(12.0);
        assert_eq!(h.len(), 2);
        assert_eq!(
            h[1],
            Step {
                t0: 10.0,
                t1: 12.0,
                from: Some(3.0),
                to: -1.0
            }
        );
    }

    #[test]
    fn filtered_noise_has_its_stationary_spread_and_corner() {
        let mut sc = Scenario::new("n", "", 400.0);
        sc.disturbance[0].push(Disturbance::Noise {
            std: 0.5,
            bandwidth: 5.0,
            seed: 7,
        });
        let sig = DisturbanceSignal::new(&sc);
        let xs: Vec<f64> = (0..sc.samples())
            .map(|k| sig.at(k as f64 * sc.dt)[0])
            .collect();
        let n = xs.len() as f64;
        let mean = xs.iter().sum::<f64>() / n;
        let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n;
        assert!((var.sqrt() - 0.5).abs() < 0.03, "std {}", var.sqrt());
        // Autocorrelation of an OU process at lag τ: e^{−ωτ}; τ = 0.2 s → e^{−1}.
        let lag = 200;
        let c = xs
            .windows(lag + 1)
            .map(|w| (w[0] - mean) * (w[lag] - mean))
            .sum::<f64>()
            / (n - lag as f64)
            / var;
        assert!((c - (-1.0f64).exp()).abs() < 0.05, "autocorrelation {c}");
        assert_eq!(sig.at(0.3)[1], 0.0);
    }

    #[test]
    fn naming_one_parameter_keeps_the_others_draws() {
        let a = Deviation::uniform(0.3, 5);
        let mut b = a;
        b.relative[2] = Some(0.1);
        let (ra, rb) = (a.relative_deviations(), b.relative_deviations());
        for i in 0..17 {
            if i == 2 {
                assert_eq!(rb[i], 0.1);
            } else {
                assert_eq!(ra[i], rb[i]);
                assert!(ra[i].abs() <= 0.3);
            }
        }
    }
}
