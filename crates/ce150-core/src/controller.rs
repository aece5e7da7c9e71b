//! The two-axis controller: elevation and azimuth cascades, and the measurement-fault policy.

use crate::axis::{Axis, AxisConfig, AxisOutput, AxisState};
use crate::error::{ConfigError, gain, in_range, positive};
use crate::scalar::Scalar;

/// What the controller does when a measurement is non-finite or outside the operating range by
/// more than `tolerance`: it holds the last good command for `hold_samples` samples, then lets
/// the commands decay to zero thrust with time constant `cut_time_constant`. The faulty sample
/// never reaches the observer, the differentiator or σ; the controller re-initialises itself from
/// the first good sample after a fault.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaultPolicy {
    /// How far past the reference range a measurement may lie and still count, rad. Default 5°.
    pub tolerance: f64,
    /// Samples the last command is held for. Default 50 (50 ms at 1 kHz).
    pub hold_samples: u32,
    /// Time constant of the decay to zero thrust after the hold, s. Default 0.5.
    pub cut_time_constant: f64,
}

impl Default for FaultPolicy {
    fn default() -> Self {
        Self {
            tolerance: 5.0 * crate::DEG,
            hold_samples: 50,
            cut_time_constant: 0.5,
        }
    }
}

/// Configuration of the two-axis controller, in physical units. Build one from a
/// [`Preset`](crate::Preset) with [`ControllerConfig::preset`] and adjust fields as needed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerConfig {
    /// Elevation ψ (main rotor, u₁).
    pub elevation: AxisConfig,
    /// Azimuth φ (tail rotor, u₂).
    pub azimuth: AxisConfig,
    /// Measurement-fault handling.
    pub fault: FaultPolicy,
}

/// The two-axis controller, coefficients precomputed for one sample time.
///
/// ```
/// use ce150_core::{Controller, ControllerConfig, Params, Preset};
/// let cfg = ControllerConfig::preset(Preset::Paper, &Params::default());
/// let ctl = Controller::<f32>::new(&cfg, 1e-3).unwrap();
/// let mut st = ctl.init([0.0, 0.0], [0.56, 0.0]);
/// let out = ctl.step(&mut st, [0.0, 0.0], [0.1, 0.0]);
/// assert!(out.u[0].abs() <= 1.0 && !out.fault);
/// assert!(Controller::<f32>::new(&cfg, 0.5).is_err()); // far too slow a sample time
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Controller<S: Scalar> {
    axes: [Axis<S>; 2],
    /// Each axis's accepted measurement range (the reference range widened by the tolerance),
    /// rad.
    lo: [S; 2],
    hi: [S; 2],
    hold_samples: u32,
    decay: S::Gain,
}

/// The controller's state: both axes and the fault counter. `Copy`, no heap.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ControllerState<S> {
    /// Elevation then azimuth.
    pub axes: [AxisState<S>; 2],
    /// Consecutive faulty samples (0 = healthy).
    pub fault_count: u32,
}

/// The controller's output at one sample.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ControllerOutput<S> {
    /// (u₁, u₂), MU, always inside ±u_max and finite.
    pub u: [S; 2],
    /// Internals per axis (elevation, azimuth); left at the last good values during a fault.
    pub axes: [AxisOutput<S>; 2],
    /// This sample's measurement was rejected.
    pub fault: bool,
}

impl ControllerConfig {
    /// Checks both axes and the fault policy for sample time `dt` (s, in (0, 20 ms]).
    pub fn validate(&self, dt: f64) -> Result<(), ConfigError> {
        positive(dt, "dt")?;
        if dt > 0.02 {
            return Err(ConfigError::SampleTimeTooLong("dt"));
        }
        self.elevation.validate(dt)?;
        self.azimuth.validate(dt)?;
        in_range(self.fault.tolerance, 0.0, 1.0, "fault_tolerance")?;
        positive(self.fault.cut_time_constant, "cut_time_constant")?;
        Ok(())
    }
}

impl<S: Scalar> Controller<S> {
    /// Builds the controller for sample time `dt`, s.
    pub fn new(cfg: &ControllerConfig, dt: f64) -> Result<Self, ConfigError> {
        cfg.validate(dt)?;
        let tol = cfg.fault.tolerance;
        let (e, a) = (&cfg.elevation.reference, &cfg.azimuth.reference);
        Ok(Self {
            axes: [Axis::new(&cfg.elevation, dt)?, Axis::new(&cfg.azimuth, dt)?],
            lo: [e, a].map(|c| S::from_f64(c.min - tol)),
            hi: [e, a].map(|c| S::from_f64(c.max + tol)),
            hold_samples: cfg.fault.hold_samples,
            decay: gain::<S>(
                libm::exp(-dt / cfg.fault.cut_time_constant),
                "cut_time_constant",
            )?,
        })
    }

    /// Bumpless start at measured (ψ, φ) (rad) with the motors running at `u` (MU).
    pub fn init(&self, q: [S; 2], u: [S; 2]) -> ControllerState<S> {
        ControllerState {
            axes: [self.axes[0].init(q[0], u[0]), self.axes[1].init(q[1], u[1])],
            fault_count: 0,
        }
    }

    fn valid(&self, q: [S; 2]) -> bool {
        // False for NaN (every comparison with it is) and ±∞ too; `&` rather than `&&` keeps
        // it free of branches for floats.
        (q[0] >= self.lo[0]) & (q[0] <= self.hi[0]) & (q[1] >= self.lo[1]) & (q[1] <= self.hi[1])
    }

    /// One sample: measured (ψ, φ) and raw references (ψ_ref, φ_ref), rad. Total: any input
    /// gives finite commands inside the limits.
    #[inline]
    pub fn step(&self, s: &mut ControllerState<S>, q: [S; 2], r: [S; 2]) -> ControllerOutput<S> {
        if !self.valid(q) {
            s.fault_count = s.fault_count.saturating_add(1);
            let mut u = [s.axes[0].u, s.axes[1].u];
            if s.fault_count > self.hold_samples {
                for (i, ui) in u.iter_mut().enumerate() {
                    *ui = ui.scale(self.decay);
                    s.axes[i].u = *ui;
                }
            }
            return ControllerOutput {
                u,
                fault: true,
                ..ControllerOutput::default()
            };
        }
        if s.fault_count > 0 {
            // Recover from the first good sample, bumpless from the command now running.
            for (axis, (st, qi)) in self.axes.iter().zip(s.axes.iter_mut().zip(q)) {
                axis.reset(st, qi, st.u);
            }
            s.fault_count = 0;
        }
        let e = self.axes[0].step(&mut s.axes[0], q[0], r[0]);
        let a = self.axes[1].step(&mut s.axes[1], q[1], r[1]);
        ControllerOutput {
            u: [e.u, a.u],
            axes: [e, a],
            fault: false,
        }
    }
}
