//! The controller in three number types: `float` (`ce150_f32_*`, the FPU's square root on a
//! Cortex-M4F), `double` (`ce150_f64_*`) and Q7.24 words (`ce150_q24_*`, the core's `I8F24`,
//! for FPU-less cores). Each has a controller block (coefficients, built once from a
//! configuration and a sample time), a state block (`memcpy`-able: copy it out to log or keep
//! it, copy it back to restore), `reset` (a bumpless start) and `step`.

use ce150_core::{
    AxisOutput, Controller, ControllerOutput, ControllerState, FaultMode, I8F24, Scalar,
};

use ce150_scalar_f32::F32;

use crate::config::{self, ce150_config};
use crate::status::{
    CE150_ERR_FOREIGN_STATE, CE150_ERR_NON_FINITE, CE150_ERR_NOT_INITIALISED, CE150_ERR_NULL,
    CE150_OK, Refusal, ce150_error, ce150_status, report,
};
use crate::storage::{self, Block, CE150_ALIGN, Kind};

/// 64-bit words of a `float` controller block.
pub const CE150_F32_CONTROLLER_WORDS: usize = 72;
/// 64-bit words of a `float` state block.
pub const CE150_F32_STATE_WORDS: usize = 32;
/// 64-bit words of a `double` controller block.
pub const CE150_F64_CONTROLLER_WORDS: usize = 136;
/// 64-bit words of a `double` state block.
pub const CE150_F64_STATE_WORDS: usize = 56;
/// 64-bit words of a Q7.24 controller block.
pub const CE150_Q24_CONTROLLER_WORDS: usize = 136;
/// 64-bit words of a Q7.24 state block.
pub const CE150_Q24_STATE_WORDS: usize = 32;

/// Every measurement accepted, commands from the law.
pub const CE150_MODE_TRACKING: u8 = 0;
/// A measurement was rejected and replaced by the model's prediction; commands from the law.
pub const CE150_MODE_BRIDGING: u8 = 1;
/// Too many bad samples: commands decaying to zero thrust until the bad-sample bucket drains.
pub const CE150_MODE_CUT: u8 = 2;
/// The state was made by another configuration: zero thrust (status `CE150_ERR_FOREIGN_STATE`).
pub const CE150_MODE_FOREIGN_STATE: u8 = 3;

/// A `float` controller: coefficients for one configuration and sample time. Opaque; filled by
/// `ce150_f32_new`, read-only afterwards.
#[repr(C)]
pub struct ce150_f32_controller {
    /// Opaque.
    pub opaque: [u64; CE150_F32_CONTROLLER_WORDS],
}

/// A `float` controller's state. Opaque, filled by `ce150_f32_reset`, advanced by
/// `ce150_f32_step`; plain bytes, so `memcpy` copies it (logging, restore).
#[repr(C)]
pub struct ce150_f32_state {
    /// Opaque.
    pub opaque: [u64; CE150_F32_STATE_WORDS],
}

/// A `double` controller (see `ce150_f32_controller`).
#[repr(C)]
pub struct ce150_f64_controller {
    /// Opaque.
    pub opaque: [u64; CE150_F64_CONTROLLER_WORDS],
}

/// A `double` controller's state (see `ce150_f32_state`).
#[repr(C)]
pub struct ce150_f64_state {
    /// Opaque.
    pub opaque: [u64; CE150_F64_STATE_WORDS],
}

/// A Q7.24 controller (see `ce150_f32_controller`).
#[repr(C)]
pub struct ce150_q24_controller {
    /// Opaque.
    pub opaque: [u64; CE150_Q24_CONTROLLER_WORDS],
}

/// A Q7.24 controller's state (see `ce150_f32_state`).
#[repr(C)]
pub struct ce150_q24_state {
    /// Opaque.
    pub opaque: [u64; CE150_Q24_STATE_WORDS],
}

/// What a `float` step commands.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ce150_f32_output {
    /// Main-rotor command u₁, MU, finite and within ±u_max.
    pub u1: f32,
    /// Tail-rotor command u₂, MU, finite and within ±u_max.
    pub u2: f32,
    /// This sample's measurement was rejected on some axis (or the state was foreign).
    pub fault: bool,
    /// The elevation measurement was rejected (bridged by the model's prediction).
    pub rejected_elevation: bool,
    /// The azimuth measurement was rejected.
    pub rejected_azimuth: bool,
    /// What the fault policy did: a `CE150_MODE_*`.
    pub mode: u8,
}

/// What a `double` step commands (see `ce150_f32_output`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ce150_f64_output {
    /// Main-rotor command u₁, MU.
    pub u1: f64,
    /// Tail-rotor command u₂, MU.
    pub u2: f64,
    /// A measurement was rejected (or the state was foreign).
    pub fault: bool,
    /// The elevation measurement was rejected.
    pub rejected_elevation: bool,
    /// The azimuth measurement was rejected.
    pub rejected_azimuth: bool,
    /// A `CE150_MODE_*`.
    pub mode: u8,
}

/// What a Q7.24 step commands (see `ce150_f32_output`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ce150_q24_output {
    /// Main-rotor command u₁, MU, as a Q7.24 word (`ce150_q24_to_f32`).
    pub u1: i32,
    /// Tail-rotor command u₂, MU, Q7.24.
    pub u2: i32,
    /// A measurement was rejected (or the state was foreign).
    pub fault: bool,
    /// The elevation measurement was rejected.
    pub rejected_elevation: bool,
    /// The azimuth measurement was rejected.
    pub rejected_azimuth: bool,
    /// A `CE150_MODE_*`.
    pub mode: u8,
}

/// One axis's internals at a `float` step (PID: σ is the error rate, the disturbance 0).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ce150_f32_axis {
    /// Smoothed reference q_ref, rad.
    pub q_ref: f32,
    /// Its rate q̇_ref, rad/s.
    pub qd_ref: f32,
    /// Sliding variable σ, rad/s.
    pub sigma: f32,
    /// Disturbance estimate τ̂_dis/a_N, rad/s².
    pub disturbance: f32,
    /// Velocity estimate the law used, rad/s.
    pub velocity: f32,
}

/// Both axes' internals at a `float` step.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ce150_f32_internals {
    /// Elevation ψ.
    pub elevation: ce150_f32_axis,
    /// Azimuth φ.
    pub azimuth: ce150_f32_axis,
}

/// One axis's internals at a `double` step (see `ce150_f32_axis`; same units).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ce150_f64_axis {
    /// q_ref, rad.
    pub q_ref: f64,
    /// q̇_ref, rad/s.
    pub qd_ref: f64,
    /// σ, rad/s.
    pub sigma: f64,
    /// τ̂_dis/a_N, rad/s².
    pub disturbance: f64,
    /// Velocity estimate, rad/s.
    pub velocity: f64,
}

/// Both axes' internals at a `double` step.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ce150_f64_internals {
    /// Elevation ψ.
    pub elevation: ce150_f64_axis,
    /// Azimuth φ.
    pub azimuth: ce150_f64_axis,
}

/// One axis's internals at a Q7.24 step, as Q7.24 words (see `ce150_f32_axis`; same units).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ce150_q24_axis {
    /// q_ref, rad.
    pub q_ref: i32,
    /// q̇_ref, rad/s.
    pub qd_ref: i32,
    /// σ, rad/s.
    pub sigma: i32,
    /// τ̂_dis/a_N, rad/s².
    pub disturbance: i32,
    /// Velocity estimate, rad/s.
    pub velocity: i32,
}

/// Both axes' internals at a Q7.24 step.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ce150_q24_internals {
    /// Elevation ψ.
    pub elevation: ce150_q24_axis,
    /// Azimuth φ.
    pub azimuth: ce150_q24_axis,
}

/// A number type of the API: the core's scalar, the C type that carries it, and the C structs.
pub(crate) trait Flavour {
    type S: Scalar;
    type C: Copy + Default;
    type Output;
    type Axis;
    type Internals;
    const CONTROLLER: Kind;
    const STATE: Kind;
    fn s(c: Self::C) -> Self::S;
    fn c(s: Self::S) -> Self::C;
    fn finite(c: Self::C) -> bool;
    /// Both are finite (cheaper than two `finite`s where the FPU can say it at once).
    fn both_finite(x: [Self::C; 2]) -> bool;
    fn output(u: [Self::C; 2], fault: bool, rejected: [bool; 2], mode: u8) -> Self::Output;
    fn axis(
        q_ref: Self::C,
        qd_ref: Self::C,
        sigma: Self::C,
        dist: Self::C,
        v: Self::C,
    ) -> Self::Axis;
    fn internals(e: Self::Axis, a: Self::Axis) -> Self::Internals;
}

macro_rules! flavour {
    ($f:ident, $s:ty, $c:ty, $out:ident, $axis:ident, $int:ident, $ck:ident, $sk:ident,
     |$x:ident| $to_s:expr, |$y:ident| $to_c:expr, |$z:ident| $finite:expr,
     |$q:ident| $both:expr) => {
        pub(crate) struct $f;
        impl Flavour for $f {
            type S = $s;
            type C = $c;
            type Output = $out;
            type Axis = $axis;
            type Internals = $int;
            const CONTROLLER: Kind = Kind::$ck;
            const STATE: Kind = Kind::$sk;
            #[inline(always)]
            fn s($x: $c) -> $s {
                $to_s
            }
            #[inline(always)]
            fn c($y: $s) -> $c {
                $to_c
            }
            #[inline(always)]
            fn finite($z: $c) -> bool {
                $finite
            }
            #[inline(always)]
            // `x − x` is the point: 0 or NaN.
            #[allow(clippy::eq_op)]
            fn both_finite($q: [$c; 2]) -> bool {
                $both
            }
            #[inline(always)]
            fn output(u: [$c; 2], fault: bool, rejected: [bool; 2], mode: u8) -> $out {
                $out {
                    u1: u[0],
                    u2: u[1],
                    fault,
                    rejected_elevation: rejected[0],
                    rejected_azimuth: rejected[1],
                    mode,
                }
            }
            #[inline(always)]
            fn axis(q_ref: $c, qd_ref: $c, sigma: $c, disturbance: $c, velocity: $c) -> $axis {
                $axis {
                    q_ref,
                    qd_ref,
                    sigma,
                    disturbance,
                    velocity,
                }
            }
            #[inline(always)]
            fn internals(elevation: $axis, azimuth: $axis) -> $int {
                $int { elevation, azimuth }
            }
        }
    };
}

flavour!(
    Float,
    F32,
    f32,
    ce150_f32_output,
    ce150_f32_axis,
    ce150_f32_internals,
    ControllerF32,
    StateF32,
    |x| F32(x),
    |y| y.0,
    |z| z.is_finite(),
    // x − x is 0 for a finite x and NaN for NaN or ±∞ (which equals nothing): one comparison
    // for both.
    |x| (x[0] - x[0]) == (x[1] - x[1])
);
flavour!(
    Double,
    f64,
    f64,
    ce150_f64_output,
    ce150_f64_axis,
    ce150_f64_internals,
    ControllerF64,
    StateF64,
    |x| x,
    |y| y,
    |z| z.is_finite(),
    |x| (x[0] - x[0]) == (x[1] - x[1])
);
flavour!(
    Q24,
    I8F24,
    i32,
    ce150_q24_output,
    ce150_q24_axis,
    ce150_q24_internals,
    ControllerQ24,
    StateQ24,
    |x| I8F24::from_raw(x),
    |y| y.to_raw(),
    |_z| true,
    |_x| true
);

/// Builds a controller of flavour `F` into `ctl` from `cfg` at sample time `dt` (s).
///
/// # Safety
/// `ctl` is null or `size` writable bytes; `cfg` is null or a readable `ce150_config`.
unsafe fn new<F: Flavour, O>(
    ctl: *mut O,
    size: usize,
    cfg: *const ce150_config,
    dt: f64,
) -> Result<(), Refusal> {
    if ctl.is_null() {
        return Err(Refusal::bare(CE150_ERR_NULL));
    }
    // SAFETY: the caller's contract on `cfg`.
    let c = unsafe { config::get(cfg) }?.controller()?;
    let controller = Controller::<F::S>::new(&c, dt)?;
    // SAFETY: the caller's contract on `ctl` and `size`.
    unsafe { storage::init(ctl, size, F::CONTROLLER, controller) }
}

/// The controller in block `ctl`.
///
/// # Safety
/// `ctl` is null or points to a readable block of type `O`.
#[inline(always)]
unsafe fn controller<'a, F: Flavour, O>(
    ctl: *const O,
) -> Result<&'a Controller<F::S>, ce150_status> {
    // SAFETY: the caller's contract.
    let b = unsafe { storage::check::<O, Controller<F::S>>(ctl, F::CONTROLLER) }?;
    // SAFETY: the magic word and kind are those `new` writes, with the controller after them;
    // controller blocks are only ever written by `new` (the header documents them read-only),
    // and are not written during the call.
    Ok(unsafe { &(*b).body })
}

/// Why a step was refused (a null pointer, misaligned or uninitialised blocks, a corrupted
/// state), with zero thrust and `fault` written to `out` when it is not null.
///
/// # Safety
/// As [`step`].
#[cold]
#[inline(never)]
unsafe fn refuse<F: Flavour, OC, OS>(
    ctl: *const OC,
    st: *mut OS,
    out: *mut F::Output,
) -> ce150_status {
    if out.is_null() {
        return CE150_ERR_NULL;
    }
    // SAFETY: the caller's contracts.
    let status = match unsafe { controller::<F, OC>(ctl) }
        .and_then(|_| unsafe { storage::check::<OS, ControllerState<F::S>>(st, F::STATE) })
    {
        Err(e) => e,
        // Both blocks initialised and of this flavour, which the step's test already said
        // they are not: only a caller writing them during the call gets here.
        Ok(_) => CE150_ERR_NOT_INITIALISED,
    };
    let zero = F::output(
        [F::C::default(); 2],
        true,
        [true; 2],
        CE150_MODE_FOREIGN_STATE,
    );
    // SAFETY: non-null (checked), writable (the caller's contract).
    unsafe { out.write(zero) };
    status
}

/// A bumpless start at measured (ψ, φ) with the motors at (u₁, u₂), written to `st`.
///
/// # Safety
/// `ctl` is null or a readable controller block of `F`; `st` null or `size` writable bytes.
unsafe fn reset<F: Flavour, OC, OS>(
    ctl: *const OC,
    st: *mut OS,
    size: usize,
    q: [F::C; 2],
    u: [F::C; 2],
) -> Result<(), Refusal> {
    // SAFETY: the caller's contract on `ctl`.
    let c = unsafe { controller::<F, OC>(ctl) }.map_err(Refusal::bare)?;
    if !(q.iter().chain(&u).all(|&x| F::finite(x))) {
        return Err(Refusal::bare(CE150_ERR_NON_FINITE));
    }
    let s = c.init(q.map(F::s), u.map(F::s));
    // SAFETY: the caller's contract on `st` and `size`.
    unsafe { storage::init(st, size, F::STATE, s) }
}

/// One step of the controller in `ctl` on the state in `st`; the output and, when `internals`
/// is not null, the internals written.
///
/// # Safety
/// `ctl` is null or a readable controller block of `F`, `st` null or a writable state block
/// of `F`, `out` null or writable, `internals` null or writable.
#[inline(always)]
unsafe fn step<F: Flavour, OC, OS, const INTERNALS: bool>(
    ctl: *const OC,
    st: *mut OS,
    q: [F::C; 2],
    r: [F::C; 2],
    out: *mut F::Output,
    internals: *mut F::Internals,
) -> ce150_status {
    // The checks of `controller` and `storage::check` folded into two branches to a cold path
    // that works out which failed: as separate branches they cost the step a fifth more
    // instructions on a Cortex-M4F (the compiler spilled around them).
    let pointers = !out.is_null()
        & !ctl.is_null()
        & !st.is_null()
        & ((ctl as usize | st as usize) & (CE150_ALIGN - 1) == 0);
    if !pointers {
        // SAFETY: the caller's contracts.
        return unsafe { refuse::<F, OC, OS>(ctl, st, out) };
    }
    let c = ctl.cast::<Block<Controller<F::S>>>();
    let s = st.cast::<Block<ControllerState<F::S>>>();
    // SAFETY: both non-null and aligned (above) and, by the caller's contract, readable for
    // at least a block header, which every kind of block starts with (asserted in `storage`).
    // The magic words are read as plain integers (every bit pattern is one), no reference
    // formed, before anything else of either block is trusted. Once they say the blocks are
    // of this kind, the state needs no further test: it has no field with invalid bit
    // patterns (`ControllerState::cut` is a word, not a `bool`), so any bytes a caller
    // restored are a state, at worst with wrong numbers, which the step is total for.
    let valid = unsafe { storage::pair(F::CONTROLLER, storage::magic(c), storage::magic(s)) == 0 };
    if !valid {
        // SAFETY: the caller's contracts.
        return unsafe { refuse::<F, OC, OS>(ctl, st, out) };
    }
    // SAFETY: the controller block holds what `new` wrote (its magic word), and controller
    // blocks are only ever written by `new` (documented read-only), not during the call.
    let c = unsafe { &(*c).body };
    // SAFETY: the state is valid (above), the block is the caller's to write, and nothing else
    // refers to it during the call (C's contract: no concurrent call on one state).
    let state = unsafe { &mut (*s).body };
    // The core's plain step, as the Rust firmware calls it (`step_checked` with every flag
    // set is `step`, which is only `#[inline]`: at opt-level "z" it stays a call returning the
    // whole output through memory, 200 instructions more on a Cortex-M0; so are
    // `array::map`s). Its screen is the finiteness test: in a float a non-finite measurement
    // fails the range check and is rejected (`fault`), a non-finite reference fails the
    // clamp's and holds the last good one; a Q7.24 word is always a number.
    let o: ControllerOutput<F::S> = c.step_checked(
        state,
        [F::s(q[0]), F::s(q[1])],
        [F::s(r[0]), F::s(r[1])],
        [true; 2],
        [true; 2],
    );
    // SAFETY: `out` is non-null (checked) and writable (the caller's contract).
    unsafe {
        out.write(F::output(
            [F::c(o.u[0]), F::c(o.u[1])],
            o.fault,
            o.rejected,
            mode(o.mode),
        ))
    };
    if INTERNALS && !internals.is_null() {
        let axis = |a: &AxisOutput<F::S>| {
            F::axis(
                F::c(a.q_ref),
                F::c(a.qd_ref),
                F::c(a.sigma),
                F::c(a.disturbance),
                F::c(a.velocity),
            )
        };
        // SAFETY: non-null (checked) and writable (the caller's contract).
        unsafe { internals.write(F::internals(axis(&o.axes[0]), axis(&o.axes[1]))) };
    }
    // A sample with nothing rejected had finite measurements (the screen rejects any other),
    // so only the references are left to test; anything else is worked out off the common
    // path.
    if o.fault | !F::both_finite(r) {
        return unusual::<F>(o.mode, q, r);
    }
    CE150_OK
}

/// The API's mode for the core's.
#[inline(always)]
fn mode(m: FaultMode) -> u8 {
    match m {
        FaultMode::Tracking => CE150_MODE_TRACKING,
        FaultMode::Bridging => CE150_MODE_BRIDGING,
        FaultMode::Cut => CE150_MODE_CUT,
        FaultMode::ForeignState => CE150_MODE_FOREIGN_STATE,
    }
}

/// The status of a step that rejected a measurement or was handed a non-finite reference:
/// `CE150_ERR_FOREIGN_STATE` for a state of another configuration, `CE150_ERR_NON_FINITE` if
/// an argument is not finite, else `CE150_OK` (a finite measurement the screen rejected: the
/// fault policy's business, reported by `fault`, `rejected_*` and `mode`).
#[cold]
#[inline(never)]
fn unusual<F: Flavour>(m: FaultMode, q: [F::C; 2], r: [F::C; 2]) -> ce150_status {
    if m == FaultMode::ForeignState {
        CE150_ERR_FOREIGN_STATE
    } else if !(F::both_finite(q) & F::both_finite(r)) {
        CE150_ERR_NON_FINITE
    } else {
        CE150_OK
    }
}

/// Builds a `float` controller into `ctl` (`size` = `sizeof(ce150_f32_controller)`) from the
/// configuration `cfg` at sample time `dt`, s (in (0, 20 ms], and short enough for the
/// observer's gains). Errors are the core constructors', naming the field in `err`.
///
/// # Safety
/// `ctl` is null or `size` writable bytes; `cfg` is null or readable; `err` null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ce150_f32_new(
    ctl: *mut ce150_f32_controller,
    size: usize,
    cfg: *const ce150_config,
    dt: f64,
    err: *mut ce150_error,
) -> ce150_status {
    // SAFETY: the caller's contracts.
    unsafe { report(err, new::<Float, _>(ctl, size, cfg, dt)) }
}

/// Starts (or restarts) `st` (`size` = `sizeof(ce150_f32_state)`) bumplessly: measured
/// elevation `psi` and azimuth `phi` (rad), the motors at `u1`, `u2` (MU, e.g. from
/// `ce150_config_trim`). Non-finite arguments: `CE150_ERR_NON_FINITE`, `st` unchanged.
///
/// # Safety
/// `ctl` is null or readable; `st` is null or `size` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ce150_f32_reset(
    ctl: *const ce150_f32_controller,
    st: *mut ce150_f32_state,
    size: usize,
    psi: f32,
    phi: f32,
    u1: f32,
    u2: f32,
) -> ce150_status {
    // SAFETY: the caller's contracts.
    let r = unsafe { reset::<Float, _, _>(ctl, st, size, [psi, phi], [u1, u2]) };
    r.err().map_or(CE150_OK, |e| e.status)
}

/// One sample: measured elevation `psi` and azimuth `phi`, raw references `psi_ref`,
/// `phi_ref` (rad) in; the commands and fault flags to `out` (the internals: use
/// `ce150_f32_step_internals`). Total: `out` always holds finite commands within the limits when the
/// status is `CE150_OK`, `CE150_ERR_NON_FINITE` (a NaN measurement bridged, a NaN reference
/// held) or `CE150_ERR_FOREIGN_STATE` (zero thrust); after any other status, zero thrust and
/// `fault` set.
///
/// # Safety
/// `ctl` null or readable, `st` null or writable, `out` null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ce150_f32_step(
    ctl: *const ce150_f32_controller,
    st: *mut ce150_f32_state,
    psi: f32,
    phi: f32,
    psi_ref: f32,
    phi_ref: f32,
    out: *mut ce150_f32_output,
) -> ce150_status {
    let none = core::ptr::null_mut();
    // SAFETY: the caller's contracts.
    unsafe { step::<Float, _, _, false>(ctl, st, [psi, phi], [psi_ref, phi_ref], out, none) }
}

/// `ce150_f32_step`, with the internals (σ, the disturbance and velocity estimates, the
/// smoothed reference) of both axes written to `internals` unless it is null.
///
/// # Safety
/// As `ce150_f32_step`; `internals` null or writable.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ce150_f32_step_internals(
    ctl: *const ce150_f32_controller,
    st: *mut ce150_f32_state,
    psi: f32,
    phi: f32,
    psi_ref: f32,
    phi_ref: f32,
    out: *mut ce150_f32_output,
    internals: *mut ce150_f32_internals,
) -> ce150_status {
    // SAFETY: the caller's contracts.
    unsafe { step::<Float, _, _, true>(ctl, st, [psi, phi], [psi_ref, phi_ref], out, internals) }
}

/// `double` version of `ce150_f32_new`.
///
/// # Safety
/// As `ce150_f32_new`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ce150_f64_new(
    ctl: *mut ce150_f64_controller,
    size: usize,
    cfg: *const ce150_config,
    dt: f64,
    err: *mut ce150_error,
) -> ce150_status {
    // SAFETY: the caller's contracts.
    unsafe { report(err, new::<Double, _>(ctl, size, cfg, dt)) }
}

/// `double` version of `ce150_f32_reset`.
///
/// # Safety
/// As `ce150_f32_reset`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ce150_f64_reset(
    ctl: *const ce150_f64_controller,
    st: *mut ce150_f64_state,
    size: usize,
    psi: f64,
    phi: f64,
    u1: f64,
    u2: f64,
) -> ce150_status {
    // SAFETY: the caller's contracts.
    let r = unsafe { reset::<Double, _, _>(ctl, st, size, [psi, phi], [u1, u2]) };
    r.err().map_or(CE150_OK, |e| e.status)
}

/// `double` version of `ce150_f32_step`.
///
/// # Safety
/// As `ce150_f32_step`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ce150_f64_step(
    ctl: *const ce150_f64_controller,
    st: *mut ce150_f64_state,
    psi: f64,
    phi: f64,
    psi_ref: f64,
    phi_ref: f64,
    out: *mut ce150_f64_output,
) -> ce150_status {
    let none = core::ptr::null_mut();
    // SAFETY: the caller's contracts.
    unsafe { step::<Double, _, _, false>(ctl, st, [psi, phi], [psi_ref, phi_ref], out, none) }
}

/// `ce150_f64_step`, with the internals (σ, the disturbance and velocity estimates, the
/// smoothed reference) of both axes written to `internals` unless it is null.
///
/// # Safety
/// As `ce150_f64_step`; `internals` null or writable.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ce150_f64_step_internals(
    ctl: *const ce150_f64_controller,
    st: *mut ce150_f64_state,
    psi: f64,
    phi: f64,
    psi_ref: f64,
    phi_ref: f64,
    out: *mut ce150_f64_output,
    internals: *mut ce150_f64_internals,
) -> ce150_status {
    // SAFETY: the caller's contracts.
    unsafe { step::<Double, _, _, true>(ctl, st, [psi, phi], [psi_ref, phi_ref], out, internals) }
}

/// Q7.24 version of `ce150_f32_new`: the same configuration, plus the check that every
/// coefficient and every intermediate term over the operating envelope fits Q7.24
/// (`CE150_ERR_CONFIG_UNREPRESENTABLE` naming the gain otherwise).
///
/// # Safety
/// As `ce150_f32_new`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ce150_q24_new(
    ctl: *mut ce150_q24_controller,
    size: usize,
    cfg: *const ce150_config,
    dt: f64,
    err: *mut ce150_error,
) -> ce150_status {
    // SAFETY: the caller's contracts.
    unsafe { report(err, new::<Q24, _>(ctl, size, cfg, dt)) }
}

/// Q7.24 version of `ce150_f32_reset`: angles (rad) and commands (MU) as Q7.24 words
/// (`ce150_q24_from_f64`).
///
/// # Safety
/// As `ce150_f32_reset`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ce150_q24_reset(
    ctl: *const ce150_q24_controller,
    st: *mut ce150_q24_state,
    size: usize,
    psi: i32,
    phi: i32,
    u1: i32,
    u2: i32,
) -> ce150_status {
    // SAFETY: the caller's contracts.
    let r = unsafe { reset::<Q24, _, _>(ctl, st, size, [psi, phi], [u1, u2]) };
    r.err().map_or(CE150_OK, |e| e.status)
}

/// Q7.24 version of `ce150_f32_step`: measurements and references (rad) as Q7.24 words. A word
/// cannot be NaN: convert with `ce150_q24_from_f64`, which refuses one.
///
/// # Safety
/// As `ce150_f32_step`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ce150_q24_step(
    ctl: *const ce150_q24_controller,
    st: *mut ce150_q24_state,
    psi: i32,
    phi: i32,
    psi_ref: i32,
    phi_ref: i32,
    out: *mut ce150_q24_output,
) -> ce150_status {
    let none = core::ptr::null_mut();
    // SAFETY: the caller's contracts.
    unsafe { step::<Q24, _, _, false>(ctl, st, [psi, phi], [psi_ref, phi_ref], out, none) }
}

/// `ce150_q24_step`, with the internals (σ, the disturbance and velocity estimates, the
/// smoothed reference) of both axes written to `internals` unless it is null.
///
/// # Safety
/// As `ce150_q24_step`; `internals` null or writable.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ce150_q24_step_internals(
    ctl: *const ce150_q24_controller,
    st: *mut ce150_q24_state,
    psi: i32,
    phi: i32,
    psi_ref: i32,
    phi_ref: i32,
    out: *mut ce150_q24_output,
    internals: *mut ce150_q24_internals,
) -> ce150_status {
    // SAFETY: the caller's contracts.
    unsafe { step::<Q24, _, _, true>(ctl, st, [psi, phi], [psi_ref, phi_ref], out, internals) }
}
