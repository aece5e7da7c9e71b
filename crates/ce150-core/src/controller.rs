//! The two-axis controller: elevation and azimuth cascades, and the measurement-fault policy
//! (`docs/fault-policy.md` in the repository has the state machine and its derivation).

use crate::axis::{Axis, AxisConfig, AxisOutput, AxisState, LawConfig};
use crate::error::{ConfigError, coefficient, gain, in_range, non_negative, positive};
use crate::params::Params;
use crate::scalar::Scalar;

/// How the controller screens measurements and what it does with bad ones.
///
/// A measurement of one axis is **bad** when it is non-finite, outside the reference range by
/// more than `tolerance`, an implausible jump (farther from the position the law's velocity
/// predicts than the rig can move in a sample, see `jump_tolerance`), or the same value for
/// longer than `stuck_time` while what drives the rig has moved away by
/// `stuck_command_change` (a stuck encoder). A bad measurement is **bridged**: it is replaced by the model's
/// prediction, so the observer, the differentiator and σ keep evolving and the law keeps
/// running; the next good sample continues from that state (no restart).
///
/// Bad samples fill a leaky bucket (one per sample with a bad axis, drained by one per good
/// sample, capped at `hold_samples`). When it is full the commands are **cut**: they decay to
/// zero thrust with time constant `cut_time_constant`, and stay cut until the bucket has
/// drained empty. So a burst of `hold_samples` bad samples, or any sustained share of bad
/// samples above one half (49 bad and 1 good, repeated), cuts; one in two or fewer never does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaultPolicy {
    /// How far past the reference range a measurement may lie and still count, rad. Also the
    /// margin inside the range's ends (the stops) where a reading that does not change is not
    /// taken for a stuck encoder. Default 5°.
    pub tolerance: f64,
    /// Capacity of the bad-sample bucket: bad samples (net of good ones) before the commands
    /// are cut. Default 50 (50 ms at 1 kHz).
    pub hold_samples: u32,
    /// Time constant of the decay to zero thrust once cut, s. Default 0.5.
    pub cut_time_constant: f64,
    /// What a good measurement may differ from the one-sample prediction by, rad: encoder
    /// resolution and noise on a difference, plus the law's velocity error over one sample.
    /// The jump gate is this plus `max_acceleration`·dt², opened by both for every sample
    /// bridged. Default 1° (6 encoder counts of a 4096-count encoder).
    pub jump_tolerance: f64,
    /// The largest acceleration the rig can have (elevation, azimuth), rad/s²: full thrust
    /// and gravity ([`FaultPolicy::for_plant`]). Default: the published CE150's, 35 and 25.
    pub max_acceleration: [f64; 2],
    /// How long a reading may stay the same while what drives the rig has moved away from
    /// what drove it when the reading last changed, s; 0 disables the stuck-encoder check.
    /// What drives the rig is the rotor speed the motor model predicts where the law has one
    /// (the actuator-aware laws, and LQI's estimator: the command through the motors' double
    /// lag, without the command's chatter, which on a noise-free quantised encoder moved the
    /// raw command by 0.3 MU for seconds on a still rig), else the command. Default
    /// 4·max(T₁, T₂) + 0.1 s = 1.3 s: the motors' double lag delivers 91 % of a change in 4 T,
    /// and the rig then moves one count within 0.1 s.
    pub stuck_time: f64,
    /// The change of what drives the rig (see `stuck_time`) that must move it (elevation,
    /// azimuth), MU: more than the coupling torques and friction a still rig's controller may
    /// be compensating, and than the sign law's chatter of the laws without a motor model.
    /// Default 0.1 and 0.2 (`docs/fault-policy.md`).
    pub stuck_command_change: [f64; 2],
    /// [`Controller::step_f64_timed`]: how far the elapsed time may be from the sample time,
    /// as a fraction of it, before the sample counts as bad. Default 0.25.
    pub timing_tolerance: f64,
}

impl Default for FaultPolicy {
    fn default() -> Self {
        Self::for_plant(&Params::PUBLISHED)
    }
}

impl FaultPolicy {
    /// The policy for a rig with parameters `p`: `max_acceleration` from full thrust against
    /// gravity (elevation: (τ₁(u_max) + mgl)/a_ψ; azimuth: (τ₂(u_max) + the largest reaction
    /// torque K(1 + 2T_z/T_p)u_max)/(a_ψ cos ψ_max)), `stuck_time` from the slower motor.
    pub fn for_plant(p: &Params) -> Self {
        let u = p.u_max;
        let elevation = (p.main_propeller().torque(u) + p.mgl) / p.a_psi;
        let reaction = p.k_r.abs() * (1.0 + 2.0 * p.t_z / p.t_p) * u;
        let cos_max = libm::cos(p.psi_min.abs().max(p.psi_max.abs()));
        let azimuth = (p.tail_propeller().torque(u) + reaction) / (p.a_psi * cos_max);
        Self {
            tolerance: 5.0 * crate::DEG,
            hold_samples: 50,
            cut_time_constant: 0.5,
            jump_tolerance: 1.0 * crate::DEG,
            max_acceleration: [elevation, azimuth],
            stuck_time: 4.0 * p.t1.max(p.t2) + 0.1,
            stuck_command_change: [0.1, 0.2],
            timing_tolerance: 0.25,
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        in_range(self.tolerance, 0.0, 1.0, "fault_tolerance")?;
        if self.hold_samples == 0 {
            return Err(ConfigError::OutOfRange("hold_samples"));
        }
        positive(self.cut_time_constant, "cut_time_constant")?;
        positive(self.jump_tolerance, "jump_tolerance")?;
        in_range(self.jump_tolerance, 0.0, 1.0, "jump_tolerance")?;
        for a in self.max_acceleration {
            positive(a, "max_acceleration")?;
            in_range(a, 0.0, 1e4, "max_acceleration")?;
        }
        non_negative(self.stuck_time, "stuck_time")?;
        for du in self.stuck_command_change {
            positive(du, "stuck_command_change")?;
            in_range(du, 0.0, 2.0, "stuck_command_change")?;
        }
        in_range(self.timing_tolerance, 0.0, 1.0, "timing_tolerance")?;
        Ok(())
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

/// Per-axis constants of the measurement screen, in scalar `S`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Screen<S> {
    /// Accepted measurement range (the reference range widened by the tolerance), rad.
    lo: S,
    hi: S,
    /// Where a reading that does not change may be a stuck encoder: the reference range
    /// narrowed by the tolerance (off the stops), rad.
    stuck_lo: S,
    stuck_hi: S,
    /// The command change that must move the rig, MU.
    stuck_change: S,
    /// The jump gate after a good sample: jump_tolerance + a_max·dt², rad.
    gate: S,
    /// What each bridged sample adds to the gate: jump_tolerance, and a_max·dt² times the
    /// number of samples bridged, rad.
    gate_tolerance: S,
    gate_acceleration: S,
    /// Bridged samples after which the gate covers the whole range, and the gate then (as
    /// large as `S` goes): no jump check.
    open_after: u32,
    open: S,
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
    screen: [Screen<S>; 2],
    stuck_samples: u32,
    hold_samples: u32,
    /// 1 − e^(−dt/τ_cut): the cut's decay per sample.
    decay: S::Gain,
    /// Sample time and the accepted deviation of an elapsed time from it, s.
    dt: f64,
    timing_tolerance: f64,
    tag: u32,
}

/// What the measurement screen keeps for one axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MonitorState<S> {
    /// The last accepted reading, rad.
    pub last: S,
    /// What drove the rig (the motor model's rotor speed, or the command) when the reading last
    /// changed, MU.
    pub command_at_change: S,
    /// 0 when the reading just changed; then 1 plus the samples it has stayed the same with
    /// what drives the rig moved away from `command_at_change` by the policy's
    /// `stuck_command_change`.
    pub unchanged: u32,
    /// Consecutive samples bridged (0 = the last sample was good).
    pub bridged: u32,
    /// Where the next measurement should be: the position used, moved by the law's velocity
    /// over a sample, rad.
    pub expected: S,
    /// How far the next measurement may lie from `expected`, rad: the policy's gate, opened
    /// while bridging.
    pub gate: S,
    /// Growth of the gate per bridged sample, rad.
    pub gate_step: S,
}

/// The controller's state: both axes, the measurement screen and the fault bucket. `Copy`, no
/// heap. There is no `Default`: the one valid start is [`Controller::init`], and the state
/// carries a tag of the configuration it was made for, which [`Controller::step`] checks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerState<S> {
    /// Elevation then azimuth.
    pub axes: [AxisState<S>; 2],
    /// Elevation then azimuth.
    pub monitor: [MonitorState<S>; 2],
    /// Fill of the bad-sample bucket, 0 to `hold_samples`.
    pub fault_level: u32,
    /// Nonzero while the commands are cut (decaying to zero thrust), until the bucket has
    /// drained; the controller writes 0 or 1. A word, not a `bool`, so that every bit pattern
    /// of the state is one (a copy restored by C from bytes cannot hold an invalid value).
    pub cut: u32,
    /// The configuration's tag ([`Controller::tag`]).
    pub tag: u32,
}

/// What the fault policy did at a sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FaultMode {
    /// Every measurement accepted, commands from the law.
    #[default]
    Tracking,
    /// A measurement was rejected and replaced by the model's prediction; commands from the
    /// law.
    Bridging,
    /// The bucket filled: commands decaying to zero thrust (the state follows the model, or
    /// the measurements where they are good, until the bucket has drained).
    Cut,
    /// The state was made for another configuration: zero thrust, the state left as it was.
    /// Start again with [`Controller::init`].
    ForeignState,
}

/// The controller's output at one sample.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ControllerOutput<S> {
    /// (u₁, u₂), MU, always inside ±u_max and finite.
    pub u: [S; 2],
    /// Internals per axis (elevation, azimuth). On a rejected measurement they are computed on
    /// the bridged (predicted) position; with a foreign state they are zero.
    pub axes: [AxisOutput<S>; 2],
    /// This sample's measurement was rejected on some axis (or the state was foreign).
    pub fault: bool,
    /// Which axes' measurements were rejected.
    pub rejected: [bool; 2],
    /// What the policy did.
    pub mode: FaultMode,
}

/// The longest sample time at which every preset settles (the dt sweep in
/// `docs/fault-policy.md`), s.
pub const MAX_DT: f64 = 0.02;

impl ControllerConfig {
    /// Checks both axes and the fault policy for sample time `dt` (s, in (0, 20 ms]).
    pub fn validate(&self, dt: f64) -> Result<(), ConfigError> {
        positive(dt, "dt")?;
        if dt > MAX_DT {
            return Err(ConfigError::SampleTimeTooLong("dt"));
        }
        self.elevation.validate(dt)?;
        self.azimuth.validate(dt)?;
        self.fault.validate()?;
        Ok(())
    }

    /// A tag of this configuration at sample time `dt`: FNV-1a over every field's bits.
    pub fn tag(&self, dt: f64) -> u32 {
        let mut h = Fnv(0x811c_9dc5);
        h.f(dt);
        for a in [&self.elevation, &self.azimuth] {
            h.axis(a);
        }
        let f = &self.fault;
        for x in [
            f.tolerance,
            f.cut_time_constant,
            f.jump_tolerance,
            f.max_acceleration[0],
            f.max_acceleration[1],
            f.stuck_time,
            f.stuck_command_change[0],
            f.stuck_command_change[1],
            f.timing_tolerance,
        ] {
            h.f(x);
        }
        h.word(f.hold_samples);
        h.0
    }
}

struct Fnv(u32);

impl Fnv {
    fn word(&mut self, w: u32) {
        for b in w.to_le_bytes() {
            self.0 = (self.0 ^ u32::from(b)).wrapping_mul(0x0100_0193);
        }
    }
    fn f(&mut self, x: f64) {
        let b = x.to_bits();
        self.word(b as u32);
        self.word((b >> 32) as u32);
    }
    fn axis(&mut self, a: &AxisConfig) {
        for x in [
            a.a_n,
            a.propeller.a,
            a.propeller.b,
            a.u_max,
            a.reference.bandwidth,
            a.reference.min,
            a.reference.max,
        ] {
            self.f(x);
        }
        match &a.law {
            LawConfig::DobSmc(c) => {
                self.word(1);
                let s = &c.sliding;
                for x in [
                    s.k,
                    s.k1,
                    s.alpha,
                    s.boundary_layer,
                    c.observer.l1,
                    c.observer.l2,
                ] {
                    self.f(x);
                }
                match &c.eso {
                    // Without the rate state the words of before, so every tag stays.
                    Some(e) if e.rate_bandwidth == 0.0 => {
                        self.word(1);
                        self.f(e.bandwidth);
                    }
                    Some(e) => {
                        self.word(2);
                        self.f(e.bandwidth);
                        self.f(e.rate_bandwidth);
                    }
                    None => self.word(0),
                }
                match c.velocity {
                    crate::VelocitySource::FilteredDifference { time_constant } => {
                        self.word(1);
                        self.f(time_constant);
                    }
                    crate::VelocitySource::Observer => self.word(2),
                }
                match &c.actuator {
                    Some(act) => {
                        self.word(1);
                        self.f(act.time_constant);
                        self.f(act.compensator_time_constant);
                        self.f(act.filter_time_constant);
                    }
                    None => self.word(0),
                }
            }
            LawConfig::Lqi(c) => {
                self.word(3);
                for x in [
                    c.position,
                    c.command,
                    c.motor_time_constant,
                    c.stiffness,
                    c.damping,
                    c.thrust,
                    c.ki,
                    c.tracking_time_constant,
                ]
                .into_iter()
                .chain(c.k)
                .chain(c.observer)
                {
                    self.f(x);
                }
            }
            LawConfig::Pid(c) => {
                self.word(2);
                for x in [
                    c.kp,
                    c.ki,
                    c.kd,
                    c.derivative_time_constant,
                    c.tracking_time_constant,
                ] {
                    self.f(x);
                }
            }
        }
    }
}

impl<S: Scalar> Controller<S> {
    /// Builds the controller for sample time `dt`, s.
    pub fn new(cfg: &ControllerConfig, dt: f64) -> Result<Self, ConfigError> {
        cfg.validate(dt)?;
        let f = &cfg.fault;
        envelope::<S>(&cfg.elevation, f.tolerance, f.max_acceleration[0])?;
        envelope::<S>(&cfg.azimuth, f.tolerance, f.max_acceleration[1])?;
        let tol = f.tolerance;
        let screen = |a: &AxisConfig, acc: f64, du: f64| -> Result<Screen<S>, ConfigError> {
            let (min, max) = (a.reference.min, a.reference.max);
            let j = "jump_tolerance";
            // Bridged samples until the gate, (m + 1)·tol + a·dt²(m + 1)(m + 2)/2, spans the
            // whole accepted range.
            let span = max - min + 2.0 * tol;
            let mut open_after = 0u32;
            let mut g = f.jump_tolerance + acc * dt * dt;
            while g < span && open_after < u32::MAX {
                open_after += 1;
                let m = f64::from(open_after) + 1.0;
                g = m * f.jump_tolerance + acc * dt * dt * m * (m + 1.0) / 2.0;
            }
            Ok(Screen {
                lo: coefficient(min - tol, "reference_min")?,
                hi: coefficient(max + tol, "reference_max")?,
                stuck_lo: S::from_f64(min + tol),
                stuck_hi: S::from_f64(max - tol),
                stuck_change: coefficient(du, "stuck_command_change")?,
                gate: coefficient(f.jump_tolerance + acc * dt * dt, j)?,
                gate_tolerance: coefficient(f.jump_tolerance, j)?,
                gate_acceleration: coefficient(acc * dt * dt, "max_acceleration")?,
                open_after,
                open: S::from_f64(1e30),
            })
        };
        let stuck_samples = if f.stuck_time > 0.0 {
            // Rounded up; beyond u32 (hours) it is as good as off.
            let n = libm::ceil(f.stuck_time / dt);
            if n < f64::from(u32::MAX) {
                n as u32
            } else {
                u32::MAX
            }
        } else {
            u32::MAX
        };
        Ok(Self {
            axes: [Axis::new(&cfg.elevation, dt)?, Axis::new(&cfg.azimuth, dt)?],
            screen: [
                screen(
                    &cfg.elevation,
                    f.max_acceleration[0],
                    f.stuck_command_change[0],
                )?,
                screen(
                    &cfg.azimuth,
                    f.max_acceleration[1],
                    f.stuck_command_change[1],
                )?,
            ],
            stuck_samples,
            hold_samples: f.hold_samples,
            decay: gain::<S>(
                1.0 - libm::exp(-dt / f.cut_time_constant),
                "cut_time_constant",
            )?,
            dt,
            timing_tolerance: f.timing_tolerance * dt,
            tag: cfg.tag(dt),
        })
    }

    /// The tag of the configuration this controller was built from ([`ControllerConfig::tag`]);
    /// every state [`Controller::init`] makes carries it.
    pub const fn tag(&self) -> u32 {
        self.tag
    }

    /// The sample time the coefficients were computed for, s.
    pub const fn dt(&self) -> f64 {
        self.dt
    }

    /// Bumpless start at measured (ψ, φ) (rad) with the motors running at `u` (MU).
    pub fn init(&self, q: [S; 2], u: [S; 2]) -> ControllerState<S> {
        let axes = [self.axes[0].init(q[0], u[0]), self.axes[1].init(q[1], u[1])];
        let monitor = |i: usize| MonitorState {
            last: q[i],
            command_at_change: self.axes[i].drive(&axes[i]),
            unchanged: 0,
            bridged: 0,
            expected: q[i],
            gate: self.screen[i].gate,
            gate_step: self.screen[i].gate_acceleration,
        };
        ControllerState {
            axes,
            monitor: [monitor(0), monitor(1)],
            fault_level: 0,
            cut: 0,
            tag: self.tag,
        }
    }

    /// One sample: measured (ψ, φ) and raw references (ψ_ref, φ_ref), rad. Total: any input
    /// gives finite commands inside the limits. In a float scalar a NaN is caught here; a
    /// fixed-point value cannot be NaN, so convert from `f64` with [`Controller::step_f64`]
    /// (which checks before converting), or pass your own checks to
    /// [`Controller::step_checked`].
    #[inline]
    pub fn step(&self, s: &mut ControllerState<S>, q: [S; 2], r: [S; 2]) -> ControllerOutput<S> {
        self.step_checked(s, q, r, [true; 2], [true; 2])
    }

    /// One sample from `f64` measurements and references (rad), checked before they are
    /// converted to `S`: in fixed point a NaN would read 0 rad, inside the range. A non-finite
    /// measurement is rejected, a non-finite reference holds the last good one.
    #[inline]
    pub fn step_f64(
        &self,
        s: &mut ControllerState<S>,
        q: [f64; 2],
        r: [f64; 2],
    ) -> ControllerOutput<S> {
        self.step_checked(
            s,
            q.map(S::from_f64),
            r.map(S::from_f64),
            q.map(f64::is_finite),
            r.map(f64::is_finite),
        )
    }

    /// [`Controller::step_f64`] with the time elapsed since the last step, s: a sample whose
    /// elapsed time is off the sample time by more than the policy's `timing_tolerance` (or
    /// not finite) counts as bad on both axes, so a controller called at the wrong rate is
    /// bridged, then cut. The step cannot see time by itself: without this the caller must
    /// keep the rate.
    #[inline]
    pub fn step_f64_timed(
        &self,
        s: &mut ControllerState<S>,
        q: [f64; 2],
        r: [f64; 2],
        elapsed: f64,
    ) -> ControllerOutput<S> {
        let on_time = (elapsed - self.dt).abs() <= self.timing_tolerance;
        self.step_checked(
            s,
            q.map(S::from_f64),
            r.map(S::from_f64),
            q.map(|x| x.is_finite() & on_time),
            r.map(f64::is_finite),
        )
    }

    /// One sample with the caller's own checks: `q_ok[i] = false` rejects axis i's measurement
    /// whatever its value (an encoder's error bit, a late sample), `r_ok[i] = false` holds its
    /// last good reference.
    #[inline(always)]
    pub fn step_checked(
        &self,
        s: &mut ControllerState<S>,
        q: [S; 2],
        r: [S; 2],
        q_ok: [bool; 2],
        r_ok: [bool; 2],
    ) -> ControllerOutput<S> {
        if s.tag != self.tag {
            // Built here rather than in a function of its own: returning a whole output from
            // one would pull a `memcpy` into the step.
            return ControllerOutput {
                u: [S::ZERO; 2],
                fault: true,
                rejected: [true; 2],
                mode: FaultMode::ForeignState,
                ..ControllerOutput::default()
            };
        }
        let [m0, m1] = &mut s.monitor;
        let [a0, a1] = &mut s.axes;
        let bad0 = self.screen_axis(0, a0, m0, q[0], q_ok[0]);
        let bad1 = self.screen_axis(1, a1, m1, q[1], q_ok[1]);
        let fault = bad0 | bad1;
        // One test on the common path (both good, nothing bridged, the bucket empty); the
        // bucket and the bridges out of line.
        let (q0, q1) = if (u32::from(fault) | s.fault_level | m0.bridged | m1.bridged) != 0 {
            let level = &mut s.fault_level;
            self.faulted(level, &mut s.cut, [a0, a1], [m0, m1], q, [bad0, bad1])
        } else {
            (q[0], q[1])
        };
        let cut = if s.cut != 0 { Some(self.decay) } else { None };
        let [ax0, ax1] = &self.axes;
        let e = ax0.step_applying(a0, q0, r[0], r_ok[0], cut);
        let a = ax1.step_applying(a1, q1, r[1], r_ok[1], cut);
        m0.expected = ax0.expected_next(q0, &e);
        m1.expected = ax1.expected_next(q1, &a);
        ControllerOutput {
            u: [e.u, a.u],
            axes: [e, a],
            fault,
            rejected: [bad0, bad1],
            mode: if s.cut != 0 {
                FaultMode::Cut
            } else if fault {
                FaultMode::Bridging
            } else {
                FaultMode::Tracking
            },
        }
    }

    /// Whether axis `i`'s measurement `q` is bad.
    #[inline(always)]
    fn screen_axis(
        &self,
        i: usize,
        st: &AxisState<S>,
        m: &mut MonitorState<S>,
        q: S,
        ok: bool,
    ) -> bool {
        let sc = &self.screen[i];
        // False for NaN (every comparison with it is) and ±∞ too; `&` rather than `&&` keeps
        // it free of branches for floats.
        let in_range = ok & (q >= sc.lo) & (q <= sc.hi);
        // NaN fails this too.
        let near = (q - m.expected).abs() <= m.gate;
        if !in_range | !near {
            return true;
        }
        // A stuck encoder: the same reading, off the stops, for longer than the rig can sit
        // still once the command has moved away from the one that held it there.
        if q == m.last {
            // The first repeat records what drives the rig (the motor model's speed, or the
            // command applied since the reading last changed); then samples are counted only
            // while it is away from that. Past the stuck time the reading stays bad until it
            // changes.
            let drive = self.axes[i].drive(st);
            if m.unchanged == 0 {
                m.command_at_change = drive;
                m.unchanged = 1;
            } else if (drive - m.command_at_change).abs() >= sc.stuck_change {
                count_unchanged(m);
            }
            (m.unchanged > self.stuck_samples) & (q > sc.stuck_lo) & (q < sc.stuck_hi)
        } else {
            m.last = q;
            m.unchanged = 0;
            false
        }
    }

    /// The fault bucket and the positions both axes step with, when a measurement is bad or
    /// was (or the bucket is not empty): a bad measurement replaced by the model's prediction
    /// (and the jump gate opened); after a bridge, a good one far from the prediction moves
    /// the position history instead of reading as a velocity.
    #[inline(never)]
    fn faulted(
        &self,
        level: &mut u32,
        cut: &mut u32,
        st: [&mut AxisState<S>; 2],
        m: [&mut MonitorState<S>; 2],
        q: [S; 2],
        bad: [bool; 2],
    ) -> (S, S) {
        if bad[0] | bad[1] {
            *level = if *level < self.hold_samples {
                *level + 1
            } else {
                self.hold_samples
            };
            if *level >= self.hold_samples {
                *cut = 1;
            }
        } else if *level > 0 {
            *level -= 1;
            if *level == 0 {
                *cut = 0;
            }
        }
        let [s0, s1] = st;
        let [m0, m1] = m;
        let used = |i: usize, s: &mut AxisState<S>, m: &mut MonitorState<S>| {
            if bad[i] | (m.bridged != 0) {
                bridge_slow(&self.axes[i], &self.screen[i], s, m, q[i], bad[i])
            } else {
                q[i]
            }
        };
        (used(0, s0, m0), used(1, s1, m1))
    }
}

#[cold]
#[inline(never)]
fn count_unchanged<S>(m: &mut MonitorState<S>) {
    m.unchanged = m.unchanged.saturating_add(1);
}

/// [`Controller::bridge`] off the common path: a bad sample, or the first good one after
/// bad ones.
#[inline(never)]
fn bridge_slow<S: Scalar>(
    axis: &Axis<S>,
    sc: &Screen<S>,
    st: &mut AxisState<S>,
    m: &mut MonitorState<S>,
    q: S,
    bad: bool,
) -> S {
    if bad {
        m.bridged = m.bridged.saturating_add(1);
        m.gate_step = m.gate_step + sc.gate_acceleration;
        m.gate = if m.bridged >= sc.open_after {
            // The model is no longer trusted: the ESO's disturbance stops ramping and holds.
            st.observer.disturbance_change = S::ZERO;
            sc.open
        } else {
            m.gate + m.gate_step + sc.gate_tolerance
        };
        return axis.predict(st, m.expected);
    }
    let delta = q - m.expected;
    let explained = delta.abs() <= sc.gate;
    if m.bridged >= sc.open_after {
        // The gate had opened to the whole range: the model's velocity is not worth keeping.
        axis.settle_at(st, q);
    } else if !explained {
        // What one sample can explain is taken as a velocity correction; the rest moves the
        // position history, so that the velocity estimates see at most the gate.
        axis.shift(st, delta - delta.clamp_to(-sc.gate, sc.gate));
    }
    m.bridged = 0;
    m.gate = sc.gate;
    m.gate_step = sc.gate_acceleration;
    q
}

/// Checks that scalar `S` holds every intermediate term of axis `a`'s law over the operating
/// envelope, so that a bounded scalar (`I8F24`, ±128) cannot saturate two terms that should
/// cancel: errors up to the accepted range's span E = max − min + 2·tolerance, velocities up
/// to the fastest the rig can move across it from rest, V = √(2·a_max·E), q̈_ref up to ω²E.
/// Floats hold every finite value, so this rejects nothing for them.
fn envelope<S: Scalar>(
    a: &AxisConfig,
    tolerance: f64,
    max_acceleration: f64,
) -> Result<(), ConfigError> {
    let e = a.reference.max - a.reference.min + 2.0 * tolerance;
    let v = libm::sqrt(2.0 * max_acceleration * e);
    let holds = |x: f64, field| {
        if S::holds(x) {
            Ok(())
        } else {
            Err(ConfigError::Unrepresentable(field))
        }
    };
    match &a.law {
        LawConfig::DobSmc(c) => {
            let (k, k1) = (c.sliding.k, c.sliding.k1);
            // σ = ė + k₁e and k₁ė.
            holds(k1 * e, "k1")?;
            holds(k1 * v, "k1")?;
            let sigma = v + k1 * e;
            holds(sigma, "k1")?;
            // The reaching term at the largest σ: k for the sign law, k·σ for the linear one,
            // k·σ^(2α−1) between (the boundary layer only lowers it).
            let beta = 2.0 * c.sliding.alpha - 1.0;
            let reaching = k * libm::pow(sigma.max(1.0), beta);
            holds(reaching, "k")?;
            // q̈_des = q̈_ref − k₁ė − reaching.
            let qdd_ref = a.reference.bandwidth * a.reference.bandwidth * e;
            if !S::holds(qdd_ref + k1 * v + reaching) {
                return Err(ConfigError::Unrepresentable(if k1 * v >= reaching {
                    "k1"
                } else {
                    "k"
                }));
            }
        }
        LawConfig::Pid(c) => {
            // u = k_p e + i + k_d ė, the integrator within a few u_max of the command.
            holds(c.kp * e, "kp")?;
            holds(c.kd * v, "kd")?;
            if !S::holds(c.kp * e + c.kd * v + 4.0 * a.u_max) {
                return Err(ConfigError::Unrepresentable(if c.kp * e >= c.kd * v {
                    "kp"
                } else {
                    "kd"
                }));
            }
        }
        LawConfig::Lqi(c) => {
            // u = [k_q(r − q̂) + k_v(ṙ − v̂)] + [u₀ + i − k_x δx̂ − k_ω δω̂], summed in that
            // order (lqi.rs): each product of the first bracket must hold, and the second
            // (motor states within ±2u_max of the trim, the integral term within a few u_max)
            // stay 1 MU inside the scalar's range, so that a saturated first bracket keeps the command's sign.
            holds(c.k[0].abs() * e, "lqi_k")?;
            holds(c.k[1].abs() * v, "lqi_k")?;
            let rest = 5.0 * a.u_max + 2.0 * a.u_max * (c.k[2].abs() + c.k[3].abs());
            // One MU of room: a command on its limit.
            if !S::holds(rest + 1.0) {
                return Err(ConfigError::Unrepresentable("lqi_k"));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{I8F24, Preset};

    fn cfg(p: Preset) -> ControllerConfig {
        ControllerConfig::preset(p, &Params::default())
    }

    /// Gains that make I8F24 saturate inside the operating envelope are refused, naming the
    /// gain; f64 takes them.
    #[test]
    fn fixed_point_refuses_gains_that_saturate_in_the_envelope() {
        let mut c = cfg(Preset::ActuatorAware);
        let LawConfig::DobSmc(e) = &mut c.elevation.law else {
            unreachable!()
        };
        e.sliding.k1 = 500.0;
        assert!(Controller::<f64>::new(&c, 1e-3).is_ok());
        assert_eq!(
            Controller::<I8F24>::new(&c, 1e-3),
            Err(ConfigError::Unrepresentable("k1"))
        );
        let mut c = cfg(Preset::ActuatorAware);
        let LawConfig::DobSmc(e) = &mut c.elevation.law else {
            unreachable!()
        };
        e.sliding.k = 16383.0;
        assert_eq!(
            Controller::<I8F24>::new(&c, 1e-3),
            Err(ConfigError::Unrepresentable("k"))
        );
        for p in Preset::ALL {
            assert!(Controller::<I8F24>::new(&cfg(p), 1e-3).is_ok(), "{p:?}");
        }
    }

    /// Once cut, the fixed-point commands decay to exactly zero.
    #[test]
    fn the_fixed_point_decay_ends_at_zero() {
        let ctl = Controller::<I8F24>::new(&cfg(Preset::ActuatorAware), 1e-3).unwrap();
        let c = I8F24::from_f64;
        let mut s = ctl.init([I8F24::ZERO; 2], [c(0.56), c(0.03)]);
        let mut out = ctl.step_f64(&mut s, [0.0; 2], [0.0; 2]);
        for _ in 0..20_000 {
            out = ctl.step_f64(&mut s, [f64::NAN; 2], [0.0; 2]);
        }
        assert_eq!(out.mode, FaultMode::Cut);
        assert_eq!(out.u, [I8F24::ZERO; 2]);
    }

    /// A bad policy field is named.
    #[test]
    fn policy_fields_are_validated_by_name() {
        let base = cfg(Preset::Pid);
        let with = |f: FaultPolicy| ControllerConfig { fault: f, ..base }.validate(1e-3);
        let p = base.fault;
        assert_eq!(
            with(FaultPolicy {
                hold_samples: 0,
                ..p
            }),
            Err(ConfigError::OutOfRange("hold_samples"))
        );
        assert_eq!(
            with(FaultPolicy {
                jump_tolerance: 0.0,
                ..p
            }),
            Err(ConfigError::NonPositive("jump_tolerance"))
        );
        assert_eq!(
            with(FaultPolicy {
                stuck_time: -1.0,
                ..p
            }),
            Err(ConfigError::Negative("stuck_time"))
        );
        assert_eq!(
            with(FaultPolicy {
                max_acceleration: [f64::NAN, 1.0],
                ..p
            }),
            Err(ConfigError::NonFinite("max_acceleration"))
        );
        // The published rig: 35 and 25 rad/s².
        let a = FaultPolicy::default().max_acceleration;
        assert!(
            (a[0] - 34.9).abs() < 0.1 && (a[1] - 24.5).abs() < 0.1,
            "{a:?}"
        );
    }
}
