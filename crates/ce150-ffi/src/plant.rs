//! The nonlinear CE150 plant (the core's `Plant`), so that a C program can close the loop the
//! way the Rust firmware and simulator do: `float` (what the firmware integrates, also on the
//! FPU-less Cortex-M0 in software) and `double`.

use core::ffi::c_void;

use ce150_core::Plant;
use ce150_core::plant::PlantState;

use crate::config::{self, ce150_config};
use crate::status::{
    CE150_ERR_NON_FINITE, CE150_ERR_NULL, CE150_OK, ce150_error, ce150_status, report,
};
use crate::storage::{self, Kind};

/// Number of plant states: ψ (rad), ψ̇ (rad/s), φ (rad), φ̇ (rad/s), the main motor's two lag
/// states x₁, ω₁ (MU), the tail motor's x₂, ω₂ (MU), and the reaction-torque filter x_r (MU),
/// in that order.
pub const CE150_PLANT_STATES: usize = 9;
/// Index of ψ, the elevation (rad), in a plant state.
pub const CE150_PSI: usize = 0;
/// Index of φ, the azimuth (rad), in a plant state.
pub const CE150_PHI: usize = 2;

/// 64-bit words of a plant block (either number type).
pub const CE150_PLANT_WORDS: usize = 56;

/// A `float` plant. Opaque; filled by `ce150_f32_plant_new`.
#[repr(C)]
pub struct ce150_f32_plant {
    /// Opaque.
    pub opaque: [u64; CE150_PLANT_WORDS],
}

/// A `double` plant. Opaque; filled by `ce150_f64_plant_new`.
#[repr(C)]
pub struct ce150_f64_plant {
    /// Opaque.
    pub opaque: [u64; CE150_PLANT_WORDS],
}

/// The disturbances (d_ψ, d_φ) in rad/s² at time `t` (s), written to `d[0]`, `d[1]`; `user`
/// is what the caller passed along.
pub type ce150_disturbance_fn =
    Option<unsafe extern "C" fn(t: f64, user: *mut c_void, d: *mut f64)>;

/// The plant in block `plant`.
///
/// # Safety
/// `plant` is null or a readable block of type `O`.
unsafe fn get<'a, O, T>(plant: *const O, kind: Kind) -> Result<&'a Plant<T>, ce150_status> {
    // SAFETY: the caller's contract.
    let b = unsafe { storage::check::<O, Plant<T>>(plant, kind) }?;
    // SAFETY: the magic word and kind are those `*_plant_new` writes, the plant after them
    // (floats only: every bit pattern is valid), not written during the call.
    Ok(unsafe { &(*b).body })
}

/// Reads the state array `x`.
///
/// # Safety
/// `x` is null or points to `CE150_PLANT_STATES` readable values.
unsafe fn read_state<T: Copy>(x: *const T) -> Result<[T; CE150_PLANT_STATES], ce150_status> {
    if x.is_null() {
        return Err(CE150_ERR_NULL);
    }
    // SAFETY: non-null, and the caller's contract: the array is readable (C arrays of `float`
    // or `double` are aligned for them).
    Ok(unsafe { x.cast::<[T; CE150_PLANT_STATES]>().read_unaligned() })
}

/// Writes the state array `x`.
///
/// # Safety
/// `x` is non-null and points to `CE150_PLANT_STATES` writable values.
unsafe fn write_state<T>(x: *mut T, v: [T; CE150_PLANT_STATES]) {
    // SAFETY: the caller's contract.
    unsafe { x.cast::<[T; CE150_PLANT_STATES]>().write_unaligned(v) }
}

/// Builds a `float` plant into `plant` (`size` = `sizeof(ce150_f32_plant)`) with the
/// parameters of `cfg` (the true plant's, which may differ from a controller's nominal ones).
/// A bad parameter is refused naming it, as the core's `Plant::new` does.
///
/// # Safety
/// `plant` null or `size` writable bytes, `cfg` null or readable, `err` null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ce150_f32_plant_new(
    plant: *mut ce150_f32_plant,
    size: usize,
    cfg: *const ce150_config,
    err: *mut ce150_error,
) -> ce150_status {
    let r = (|| {
        // SAFETY: the caller's contract on `cfg`.
        let p = unsafe { config::get(cfg) }?.params;
        let value = Plant::<f32>::new(p)?;
        // SAFETY: the caller's contract on `plant` and `size`.
        unsafe { storage::init(plant, size, Kind::PlantF32, value) }
    })();
    // SAFETY: the caller's contract on `err`.
    unsafe { report(err, r) }
}

/// `double` version of `ce150_f32_plant_new`.
///
/// # Safety
/// As `ce150_f32_plant_new`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ce150_f64_plant_new(
    plant: *mut ce150_f64_plant,
    size: usize,
    cfg: *const ce150_config,
    err: *mut ce150_error,
) -> ce150_status {
    let r = (|| {
        // SAFETY: the caller's contract on `cfg`.
        let p = unsafe { config::get(cfg) }?.params;
        let value = Plant::<f64>::new(p)?;
        // SAFETY: the caller's contract on `plant` and `size`.
        unsafe { storage::init(plant, size, Kind::PlantF64, value) }
    })();
    // SAFETY: the caller's contract on `err`.
    unsafe { report(err, r) }
}

/// The state at rest at elevation `psi`, azimuth `phi` (rad, clamped to the stops) with the
/// motors at the trim that holds it there, into `x[CE150_PLANT_STATES]`.
///
/// # Safety
/// `plant` null or readable, `x` null or `CE150_PLANT_STATES` writable floats.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ce150_f32_plant_hover(
    plant: *const ce150_f32_plant,
    psi: f64,
    phi: f64,
    x: *mut f32,
) -> ce150_status {
    // SAFETY: the caller's contract on `plant`.
    let p = match unsafe { get::<_, f32>(plant, Kind::PlantF32) } {
        Ok(p) => p,
        Err(e) => return e,
    };
    if x.is_null() {
        return CE150_ERR_NULL;
    }
    if !(psi.is_finite() && phi.is_finite()) {
        return CE150_ERR_NON_FINITE;
    }
    // SAFETY: non-null (checked), writable (the caller's contract).
    unsafe { write_state(x, p.trimmed_state(psi, phi).into()) };
    CE150_OK
}

/// `double` version of `ce150_f32_plant_hover`.
///
/// # Safety
/// As `ce150_f32_plant_hover`, `x` of doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ce150_f64_plant_hover(
    plant: *const ce150_f64_plant,
    psi: f64,
    phi: f64,
    x: *mut f64,
) -> ce150_status {
    // SAFETY: the caller's contract on `plant`.
    let p = match unsafe { get::<_, f64>(plant, Kind::PlantF64) } {
        Ok(p) => p,
        Err(e) => return e,
    };
    if x.is_null() {
        return CE150_ERR_NULL;
    }
    if !(psi.is_finite() && phi.is_finite()) {
        return CE150_ERR_NON_FINITE;
    }
    // SAFETY: non-null (checked), writable (the caller's contract).
    unsafe { write_state(x, p.trimmed_state(psi, phi).into()) };
    CE150_OK
}

/// One RK4 step of `dt` seconds of the state `x[CE150_PLANT_STATES]` with commands `u1`, `u2`
/// (MU, saturated to ±u_max) and constant disturbances `d_psi`, `d_phi` (rad/s²), then the
/// hard stops. Total as the core's: a non-finite command or disturbance counts as 0; a
/// non-finite or non-positive `dt`, or a state that is not finite, leaves `x` unchanged and
/// returns `CE150_ERR_NON_FINITE`.
///
/// # Safety
/// `plant` null or readable, `x` null or `CE150_PLANT_STATES` readable and writable floats.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ce150_f32_plant_step(
    plant: *const ce150_f32_plant,
    x: *mut f32,
    u1: f32,
    u2: f32,
    d_psi: f32,
    d_phi: f32,
    dt: f32,
) -> ce150_status {
    // SAFETY: the caller's contract on `plant`.
    let p = match unsafe { get::<_, f32>(plant, Kind::PlantF32) } {
        Ok(p) => p,
        Err(e) => return e,
    };
    // SAFETY: the caller's contract on `x`.
    let mut s: PlantState<f32> = match unsafe { read_state(x) } {
        Ok(v) => v.into(),
        Err(e) => return e,
    };
    if !(dt.is_finite() && dt > 0.0 && s.iter().all(|v| v.is_finite())) {
        return CE150_ERR_NON_FINITE;
    }
    p.step(&mut s, [u1, u2], [d_psi, d_phi], dt);
    // SAFETY: non-null (read above), writable (the caller's contract).
    unsafe { write_state(x, s.into()) };
    CE150_OK
}

/// `double` version of `ce150_f32_plant_step`, with the disturbances from `dist` at each RK4
/// stage's time t ∈ {t0, t0 + dt/2, t0 + dt} (s) when it is not null (`user` passed along),
/// constant `d_psi`, `d_phi` otherwise.
///
/// # Safety
/// `plant` null or readable, `x` null or `CE150_PLANT_STATES` readable and writable doubles;
/// `dist`, when not null, a function that writes two doubles to its `d`.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ce150_f64_plant_step(
    plant: *const ce150_f64_plant,
    x: *mut f64,
    u1: f64,
    u2: f64,
    d_psi: f64,
    d_phi: f64,
    t0: f64,
    dt: f64,
    dist: ce150_disturbance_fn,
    user: *mut c_void,
) -> ce150_status {
    // SAFETY: the caller's contract on `plant`.
    let p = match unsafe { get::<_, f64>(plant, Kind::PlantF64) } {
        Ok(p) => p,
        Err(e) => return e,
    };
    // SAFETY: the caller's contract on `x`.
    let mut s: PlantState<f64> = match unsafe { read_state(x) } {
        Ok(v) => v.into(),
        Err(e) => return e,
    };
    if !(dt.is_finite() && dt > 0.0 && t0.is_finite() && s.iter().all(|v| v.is_finite())) {
        return CE150_ERR_NON_FINITE;
    }
    match dist {
        Some(f) => {
            p.step_with(&mut s, [u1, u2], t0, dt, |t| {
                let mut d = [0.0f64; 2];
                // SAFETY: the caller's contract on `dist`; `d` is a local of two doubles.
                unsafe { f(t, user, d.as_mut_ptr()) };
                d
            });
        }
        None => {
            p.step(&mut s, [u1, u2], [d_psi, d_phi], dt);
        }
    }
    // SAFETY: non-null (read above), writable (the caller's contract).
    unsafe { write_state(x, s.into()) };
    CE150_OK
}
