//! The configuration block: a preset by name, the nominal parameters and per-axis gain
//! overrides, by name too; turned into the core's `ControllerConfig` (and validated by the
//! core's constructors) when a controller is built from it.

use core::ffi::c_char;

use ce150_core::gains::GAINS;
use ce150_core::{ControllerConfig, Params, Preset};

use crate::status::{
    CE150_ERR_AXIS, CE150_ERR_GAIN_NOT_IN_LAW, CE150_ERR_NON_FINITE, CE150_ERR_NULL,
    CE150_ERR_UNKNOWN_NAME, CE150_ERR_UNKNOWN_PRESET, Refusal, ce150_error, ce150_status, report,
};
use crate::storage::{self, Kind};

/// 64-bit words of a [`ce150_config`].
pub const CE150_CONFIG_WORDS: usize = 56;

/// A controller configuration: preset, nominal parameters, gain overrides. Opaque; declare one
/// (static or on the stack) and fill it with `ce150_config_init`.
#[repr(C)]
pub struct ce150_config {
    /// Opaque.
    pub opaque: [u64; CE150_CONFIG_WORDS],
}

/// Axis 0: elevation ψ (main rotor, u₁).
pub const CE150_ELEVATION: u32 = 0;
/// Axis 1: azimuth φ (tail rotor, u₂).
pub const CE150_AZIMUTH: u32 = 1;

/// The longest preset, parameter or gain name read, bytes (a name is read up to its NUL or
/// this many bytes, never further).
pub const CE150_NAME_LENGTH: usize = 64;

/// What a configuration block holds. Every bit pattern of it is a valid value (integers and
/// floats only): the preset is an index into `Preset::ALL`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Config {
    preset: u32,
    /// Bit i: gain `GAINS[i]` is overridden on this axis.
    set: [u32; 2],
    gains: [[f64; GAINS.len()]; 2],
    pub params: Params,
}

impl Config {
    /// The core's configuration: parameters checked, preset built from them, overrides
    /// applied. The controller's constructor checks the rest.
    pub(crate) fn controller(&self) -> Result<ControllerConfig, Refusal> {
        self.params.validate()?;
        let Some(&preset) = Preset::ALL.get(self.preset as usize) else {
            return Err(Refusal {
                status: CE150_ERR_UNKNOWN_PRESET,
                field: "preset",
            });
        };
        let mut c = ControllerConfig::preset(preset, &self.params);
        for (axis, cfg) in [&mut c.elevation, &mut c.azimuth].into_iter().enumerate() {
            for (i, g) in GAINS.iter().enumerate() {
                if (self.set[axis] >> i) & 1 == 1 && !g.write(cfg, self.gains[axis][i]) {
                    return Err(Refusal {
                        status: CE150_ERR_GAIN_NOT_IN_LAW,
                        field: g.name,
                    });
                }
            }
        }
        Ok(c)
    }
}

/// A NUL-terminated name read at most [`CE150_NAME_LENGTH`] bytes far.
///
/// # Safety
/// `p` is null or points to a NUL-terminated string or to at least `CE150_NAME_LENGTH`
/// readable bytes.
unsafe fn name<'a>(p: *const c_char, what: &'static str) -> Result<&'a str, Refusal> {
    if p.is_null() {
        return Err(Refusal {
            status: CE150_ERR_NULL,
            field: what,
        });
    }
    let mut n = 0;
    // SAFETY: the caller's contract: bytes up to the NUL, or the first CE150_NAME_LENGTH, are
    // readable; the loop stops at whichever comes first.
    while n < CE150_NAME_LENGTH && unsafe { p.add(n).read() } != 0 {
        n += 1;
    }
    // SAFETY: the `n` bytes just read are readable and not written during the call.
    let bytes = unsafe { core::slice::from_raw_parts(p.cast::<u8>(), n) };
    match core::str::from_utf8(bytes) {
        Ok(s) if n < CE150_NAME_LENGTH => Ok(s),
        _ => Err(Refusal {
            status: CE150_ERR_UNKNOWN_NAME,
            field: what,
        }),
    }
}

/// The configuration in block `cfg`, checked.
///
/// # Safety
/// `cfg` is null or points to a readable `ce150_config`.
pub(crate) unsafe fn get<'a>(cfg: *const ce150_config) -> Result<&'a Config, Refusal> {
    // SAFETY: the caller's contract.
    let b = unsafe { storage::check::<_, Config>(cfg, Kind::Config) }.map_err(Refusal::bare)?;
    // SAFETY: `check` found the magic word an initialiser writes, and every bit pattern of a
    // `Config` is valid; the block is not written during the call (C's contract: no call on a
    // block runs concurrently with one that writes it).
    Ok(unsafe { &(*b).body })
}

/// As [`get`], writable.
///
/// # Safety
/// `cfg` is null or points to a writable `ce150_config`.
unsafe fn get_mut<'a>(cfg: *mut ce150_config) -> Result<&'a mut Config, Refusal> {
    // SAFETY: the caller's contract.
    let b = unsafe { storage::check::<_, Config>(cfg, Kind::Config) }.map_err(Refusal::bare)?;
    // SAFETY: as in `get`; the block is the caller's to write.
    Ok(unsafe { &mut (*b.cast_mut()).body })
}

/// Fills `cfg` with the preset named `preset` (`"paper"`, `"dob"`, `"pid"`, `"actuator-aware"`,
/// and any preset the core adds: the names its `Preset::from_name` knows), the published
/// nominal parameters, and no gain overrides. `size` is `sizeof(ce150_config)`.
///
/// # Safety
/// `cfg` is null or points to `size` writable bytes; `preset` is null or NUL-terminated (or
/// `CE150_NAME_LENGTH` readable bytes); `err` is null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ce150_config_init(
    cfg: *mut ce150_config,
    size: usize,
    preset: *const c_char,
    err: *mut ce150_error,
) -> ce150_status {
    let r = (|| {
        // SAFETY: the caller's contract on `preset`.
        let name = unsafe { name(preset, "preset") }?;
        let Some(index) =
            Preset::from_name(name).and_then(|p| Preset::ALL.iter().position(|&q| q == p))
        else {
            return Err(Refusal {
                status: CE150_ERR_UNKNOWN_PRESET,
                field: "preset",
            });
        };
        let c = Config {
            preset: index as u32,
            set: [0; 2],
            gains: [[0.0; GAINS.len()]; 2],
            params: Params::default(),
        };
        // SAFETY: the caller's contract on `cfg` and `size`.
        unsafe { storage::init(cfg, size, Kind::Config, c) }
    })();
    // SAFETY: the caller's contract on `err`.
    unsafe { report(err, r) }
}

/// Sets the nominal parameter `name` (a field of the core's `Params`, as `docs/model.md` and
/// scenario files name it: `"a_psi"` in kg·m², `"t1"` in s, ...; SI units) to `value`. It is
/// checked, with the others, when a controller or plant is built from `cfg`.
///
/// # Safety
/// `cfg` is null or points to a writable `ce150_config`; `name` as in `ce150_config_init`;
/// `err` is null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ce150_config_set_param(
    cfg: *mut ce150_config,
    name: *const c_char,
    value: f64,
    err: *mut ce150_error,
) -> ce150_status {
    let r = (|| {
        // SAFETY: the caller's contract on `cfg`.
        let c = unsafe { get_mut(cfg) }?;
        // SAFETY: the caller's contract on `name`.
        let n = unsafe { self::name(name, "name") }?;
        let Some(field) = Params::field(n) else {
            return Err(Refusal {
                status: CE150_ERR_UNKNOWN_NAME,
                field: "name",
            });
        };
        (field.set)(&mut c.params, value);
        Ok(())
    })();
    // SAFETY: the caller's contract on `err`.
    unsafe { report(err, r) }
}

/// Overrides gain `name` of axis `axis` (`CE150_ELEVATION` or `CE150_AZIMUTH`): `"k"` (rad/s²),
/// `"k1"` (1/s), `"alpha"`, `"boundary_layer"` (rad/s), `"l1"` (1/s²), `"l2"` (1/s),
/// `"eso_bandwidth"`, `"eso_rate_bandwidth"` (rad/s), `"compensator_time_constant"`,
/// `"filter_time_constant"` (s) for DOB-SMC; `"kp"` (MU/rad), `"ki"` (MU/(rad·s)), `"kd"` (MU·s/rad) for PID;
/// `"reference_bandwidth"` (rad/s) for every law. Range checks are the core constructors', when
/// a controller is built; a gain the preset's law lacks is refused then too.
///
/// # Safety
/// As [`ce150_config_set_param`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ce150_config_set_gain(
    cfg: *mut ce150_config,
    axis: u32,
    name: *const c_char,
    value: f64,
    err: *mut ce150_error,
) -> ce150_status {
    let r = (|| {
        // SAFETY: the caller's contract on `cfg`.
        let c = unsafe { get_mut(cfg) }?;
        // SAFETY: the caller's contract on `name`.
        let n = unsafe { self::name(name, "name") }?;
        if axis > CE150_AZIMUTH {
            return Err(Refusal {
                status: CE150_ERR_AXIS,
                field: "axis",
            });
        }
        let Some(i) = ce150_core::gains::index(n) else {
            return Err(Refusal {
                status: CE150_ERR_UNKNOWN_NAME,
                field: "name",
            });
        };
        let a = axis as usize;
        c.gains[a][i] = value;
        c.set[a] |= 1 << i;
        Ok(())
    })();
    // SAFETY: the caller's contract on `err`.
    unsafe { report(err, r) }
}

/// The trim commands (u₁, u₂) in MU that hold the nominal plant of `cfg` at elevation `psi`
/// (rad): what a bumpless start (`ce150_*_reset`) takes while hovering there.
///
/// # Safety
/// `cfg` is null or points to a readable `ce150_config`; `u1` and `u2` are null or writable;
/// `err` is null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ce150_config_trim(
    cfg: *const ce150_config,
    psi: f64,
    u1: *mut f64,
    u2: *mut f64,
    err: *mut ce150_error,
) -> ce150_status {
    let r = (|| {
        // SAFETY: the caller's contract on `cfg`.
        let c = unsafe { get(cfg) }?;
        if u1.is_null() || u2.is_null() {
            return Err(Refusal::bare(CE150_ERR_NULL));
        }
        if !psi.is_finite() {
            return Err(Refusal {
                status: CE150_ERR_NON_FINITE,
                field: "psi",
            });
        }
        c.params.validate()?;
        let (a, b) = c.params.trim(psi);
        // SAFETY: both non-null (checked) and writable (the caller's contract).
        unsafe {
            u1.write(a);
            u2.write(b);
        }
        Ok(())
    })();
    // SAFETY: the caller's contract on `err`.
    unsafe { report(err, r) }
}

// A bit of `Config::set` per gain.
const _: () = assert!(GAINS.len() <= u32::BITS as usize);

#[cfg(test)]
mod tests {
    use super::*;
    use core::mem::MaybeUninit;

    /// Every gain of the core's table is set through the C call by its name and reaches the
    /// configuration a controller is built from as the table writes it, or is refused naming
    /// it where the preset's law lacks it; an unknown name and axis are refused.
    #[test]
    fn every_gain_of_the_table_reaches_the_configuration() {
        let mut cfg = MaybeUninit::<ce150_config>::uninit();
        let cfg = cfg.as_mut_ptr();
        let mut err = MaybeUninit::<ce150_error>::uninit();
        let err = err.as_mut_ptr();
        for preset in Preset::ALL {
            let base = ControllerConfig::preset(preset, &Params::default());
            for (i, g) in GAINS.iter().enumerate() {
                let mut name = [0u8; CE150_NAME_LENGTH];
                name[..g.name.len()].copy_from_slice(g.name.as_bytes());
                let mut preset_name = [0u8; CE150_NAME_LENGTH];
                preset_name[..preset.name().len()].copy_from_slice(preset.name().as_bytes());
                let value = 0.25 + i as f64;
                // SAFETY: storage of the right size, NUL-terminated names.
                let c = unsafe {
                    let size = core::mem::size_of::<ce150_config>();
                    assert_eq!(
                        ce150_config_init(cfg, size, preset_name.as_ptr().cast(), err),
                        0
                    );
                    let n = name.as_ptr().cast();
                    assert_eq!(ce150_config_set_gain(cfg, CE150_AZIMUTH, n, value, err), 0);
                    assert_eq!(ce150_config_set_gain(cfg, 2, n, value, err), CE150_ERR_AXIS);
                    get(cfg).unwrap().controller()
                };
                let mut want = base;
                if g.write(&mut want.azimuth, value) {
                    let c = c.unwrap();
                    assert_eq!(c, want, "{preset:?} {}", g.name);
                    assert_ne!(c.azimuth, base.azimuth, "{preset:?} {}", g.name);
                } else {
                    let e = c.unwrap_err();
                    assert_eq!((e.status, e.field), (CE150_ERR_GAIN_NOT_IN_LAW, g.name));
                }
            }
        }
        // SAFETY: as above.
        unsafe {
            let size = core::mem::size_of::<ce150_config>();
            assert_eq!(ce150_config_init(cfg, size, c"paper".as_ptr(), err), 0);
            let s = ce150_config_set_gain(cfg, CE150_ELEVATION, c"mass".as_ptr(), 1.0, err);
            assert_eq!(s, CE150_ERR_UNKNOWN_NAME);
        }
    }
}
