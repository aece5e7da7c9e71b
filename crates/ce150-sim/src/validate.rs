//! Checks a [`Scenario`] before it runs. Field paths are those of the TOML format
//! ([`crate::file`]), so a file's error points at the key the user wrote.

use ce150_core::{ControllerConfig, Params};

use crate::scenario::{Disturbance, Initial, MAX_SAMPLES, Scenario, Segment};
use crate::trace::AXES;

/// A scenario setting that cannot run.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Invalid {
    /// Dotted path of the setting, e.g. `reference.elevation[2].at`.
    pub field: String,
    /// What is wrong, e.g. `must be > 0 (got -1)`.
    pub message: String,
}

impl std::fmt::Display for Invalid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "`{}` {}", self.field, self.message)
    }
}

impl std::error::Error for Invalid {}

use ce150_core::DEG;

/// Shortest controller sample time, s (a 1 MHz loop; shorter ones only overflow the counts).
pub const MIN_DT: f64 = 1e-6;

/// A number as messages show it: plain when short, in exponent form when plain would be long
/// (`1e308`, not 309 digits).
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = self.0;
        if v != 0.0 && v.is_finite() && !(1e-4..1e15).contains(&v.abs()) {
            write!(f, "{v:e}")
        } else {
            write!(f, "{v}")
        }
    }
}

fn bad(field: impl Into<String>, message: String) -> Invalid {
    Invalid {
        field: field.into(),
        message,
    }
}

fn finite(v: f64, field: impl Into<String>) -> Result<f64, Invalid> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(bad(
            field,
            format!("must be a finite number (got {})", Num(v)),
        ))
    }
}

fn within(v: f64, lo: f64, hi: f64, field: impl Into<String>, unit: &str) -> Result<(), Invalid> {
    let field = field.into();
    finite(v, field.clone())?;
    if v < lo || v > hi {
        return Err(bad(
            field,
            format!("must be in [{lo}, {hi}]{unit} (got {}{unit})", Num(v)),
        ));
    }
    Ok(())
}

fn positive(v: f64, field: impl Into<String>, unit: &str) -> Result<(), Invalid> {
    let field = field.into();
    finite(v, field.clone())?;
    if v <= 0.0 {
        return Err(bad(field, format!("must be > 0 (got {}{unit})", Num(v))));
    }
    Ok(())
}

fn non_negative(v: f64, field: impl Into<String>, unit: &str) -> Result<(), Invalid> {
    let field = field.into();
    finite(v, field.clone())?;
    if v < 0.0 {
        return Err(bad(field, format!("must be ≥ 0 (got {}{unit})", Num(v))));
    }
    Ok(())
}

impl Scenario {
    /// Checks every setting against `nominal` (the parameters the plant deviates from), and
    /// the controller the scenario's preset and gain overrides make, as the core checks it at
    /// the scenario's sample time. Files, built-ins and Python's `Scenario.replace` all pass here.
    pub fn validate(&self, nominal: &Params) -> Result<(), Invalid> {
        positive(self.dt, "dt", " s")?;
        if self.dt < MIN_DT {
            return Err(bad(
                "dt",
                format!(
                    "must be at least {} s (got {} s)",
                    Num(MIN_DT),
                    Num(self.dt)
                ),
            ));
        }
        if self.dt > 0.02 {
            return Err(bad(
                "dt",
                format!(
                    "must be ≤ 0.02 s, the motors' lag is 0.1 s (got {} s)",
                    Num(self.dt)
                ),
            ));
        }
        positive(self.duration, "duration", " s")?;
        if self.samples() == 0 {
            return Err(bad(
                "duration",
                format!(
                    "gives no sample at dt = {} s (got {} s; at least dt / 2)",
                    Num(self.dt),
                    Num(self.duration)
                ),
            ));
        }
        if self.samples() > MAX_SAMPLES {
            return Err(bad(
                "duration",
                format!(
                    "gives {} samples at dt = {} s; a run has at most {MAX_SAMPLES}",
                    Num(self.duration / self.dt),
                    Num(self.dt)
                ),
            ));
        }
        if !(1..=1000).contains(&self.substeps) {
            return Err(bad(
                "substeps",
                format!("must be in 1..=1000 (got {})", self.substeps),
            ));
        }
        let azimuth_stops = |phi: f64| {
            within(
                phi / DEG,
                nominal.phi_min / DEG,
                nominal.phi_max / DEG,
                "initial.azimuth_deg",
                "°",
            )
        };
        match self.initial {
            Initial::Rest { phi } => {
                azimuth_stops(phi)?;
            }
            Initial::Trimmed { psi, phi } => {
                within(
                    psi / DEG,
                    nominal.psi_min / DEG,
                    nominal.psi_max / DEG,
                    "initial.elevation_deg",
                    "°",
                )?;
                azimuth_stops(phi)?;
            }
        }
        for (axis, name) in AXES.iter().enumerate() {
            self.validate_program(axis, name, nominal)?;
            for (i, d) in self.disturbance[axis].iter().enumerate() {
                let at = |f: &str| format!("disturbance.{name}[{i}].{f}");
                match *d {
                    Disturbance::Gust { low, high } => {
                        finite(low, at("low"))?;
                        finite(high, at("high"))?;
                    }
                    Disturbance::Constant(v) => {
                        finite(v, at("value"))?;
                    }
                    Disturbance::Step { at: t, value } => {
                        finite(t, at("at"))?;
                        finite(value, at("value"))?;
                    }
                    Disturbance::Pulse {
                        at: t,
                        duration,
                        every,
                        value,
                    } => {
                        finite(t, at("at"))?;
                        positive(duration, at("duration"), " s")?;
                        positive(every, at("every"), " s")?;
                        if every <= duration {
                            return Err(bad(
                                at("every"),
                                format!(
                                    "must be longer than the pulse's duration {} s (got {} s)",
                                    Num(duration),
                                    Num(every)
                                ),
                            ));
                        }
                        finite(value, at("value"))?;
                    }
                    Disturbance::Noise { std, bandwidth, .. } => {
                        non_negative(std, at("std"), " rad/s²")?;
                        positive(bandwidth, at("bandwidth"), " rad/s")?;
                    }
                }
            }
        }
        within(self.deviation.uniform, 0.0, 0.9, "plant.uniform", "")?;
        for (i, r) in self.deviation.relative.iter().enumerate() {
            if let Some(r) = *r {
                within(
                    r,
                    -0.9,
                    10.0,
                    format!("plant.deviation.{}", Params::PHYSICAL_NAMES[i]),
                    "",
                )?;
            }
        }
        non_negative(self.coulomb[0], "plant.coulomb_elevation", " N·m")?;
        non_negative(self.coulomb[1], "plant.coulomb_azimuth", " N·m")?;
        for (i, f) in self.faults.iter().enumerate() {
            let at = |k: &str| format!("fault[{i}].{k}");
            non_negative(f.at, at("at"), " s")?;
            positive(f.duration, at("duration"), " s")?;
            if let Some(p) = f.every {
                positive(p, at("every"), " s")?;
                if p <= f.duration {
                    return Err(bad(
                        at("every"),
                        format!(
                            "must be longer than the fault's duration {} s (got {} s)",
                            Num(f.duration),
                            Num(p)
                        ),
                    ));
                }
            }
        }
        non_negative(self.sensor.quantization, "sensor.encoder_counts", " rad")?;
        non_negative(self.sensor.noise_std, "sensor.noise_deg", " rad")?;
        // The deviated plant must itself be a valid model.
        self.plant_params(nominal).validate().map_err(|e| {
            // Named by the deviation that set the parameter, so a file's error has its line.
            bad(
                format!("plant.deviation.{}", e.field()),
                format!("gives an invalid plant: {e}"),
            )
        })?;
        self.validate_controller()
    }

    /// The scenario's own preset with its gain overrides, each axis checked by the core.
    fn validate_controller(&self) -> Result<(), Invalid> {
        let mut cfg = ControllerConfig::preset(self.preset, &self.model_params(&Params::default()));
        let axes = [&mut cfg.elevation, &mut cfg.azimuth];
        for (i, (axis, gains)) in axes.into_iter().zip(&self.gains).enumerate() {
            let name = AXES[i];
            gains.apply(axis).map_err(|e| {
                bad(
                    format!("controller.{name}.{}", e.gain),
                    format!("cannot be set: {e}"),
                )
            })?;
            axis.validate(self.dt).map_err(|e| {
                bad(
                    format!("controller.{name}.{}", e.field()),
                    format!("is rejected by the controller: {e}"),
                )
            })?;
        }
        Ok(())
    }

    /// A program's times in order and its levels within the axis's stops (beyond them the
    /// reference cannot be tracked, and a huge one makes every metric infinite).
    fn validate_program(&self, axis: usize, name: &str, nominal: &Params) -> Result<(), Invalid> {
        let (lo, hi) = if axis == 0 {
            (nominal.psi_min / DEG, nominal.psi_max / DEG)
        } else {
            (nominal.phi_min / DEG, nominal.phi_max / DEG)
        };
        let mut level = 0.0;
        let mut last = f64::NEG_INFINITY;
        for (i, s) in self.reference[axis].segments.iter().enumerate() {
            let at = |f: &str| format!("reference.{name}[{i}].{f}");
            let t = finite(s.start(), at("at"))?;
            if t <= last {
                return Err(bad(
                    at("at"),
                    format!(
                        "must be later than the previous segment's start (got {t} after {last})"
                    ),
                ));
            }
            last = t;
            match *s {
                Segment::Hold { value, .. } => {
                    within(value / DEG, lo, hi, at("hold_deg"), "°")?;
                    level = value;
                }
                Segment::Ramp { duration, to, .. } => {
                    within(to / DEG, lo, hi, at("ramp_to_deg"), "°")?;
                    positive(duration, at("duration"), " s")?;
                    level = to;
                }
                Segment::Sine {
                    amplitude,
                    frequency,
                    ..
                } => {
                    finite(amplitude, at("sine_deg"))?;
                    let (a, l) = (amplitude.abs() / DEG, level / DEG);
                    if l - a < lo || l + a > hi {
                        return Err(bad(
                            at("sine_deg"),
                            format!(
                                "takes the reference {}° ± {}° beyond the stops [{lo}, {hi}]°",
                                Num(l),
                                Num(a)
                            ),
                        ));
                    }
                    positive(frequency, at("frequency_hz"), " Hz")?;
                    let nyquist = 0.5 / self.dt;
                    if frequency >= nyquist {
                        return Err(bad(
                            at("frequency_hz"),
                            format!(
                                "must be below the sampling's Nyquist {nyquist} Hz (got {} Hz)",
                                Num(frequency)
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}
