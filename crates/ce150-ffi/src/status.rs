//! Status codes, and the error record that names the field a configuration error is about.

use core::ffi::{CStr, c_char};

use ce150_core::ConfigError;

/// What a call did: `CE150_OK` (0), or why it refused. Codes 1–19 are the boundary's (pointers,
/// storage, arguments), 20–29 the core constructors' configuration errors, which name a field
/// in [`ce150_error`].
pub type ce150_status = i32;

/// Done.
pub const CE150_OK: ce150_status = 0;
/// A pointer argument that must not be null was null.
pub const CE150_ERR_NULL: ce150_status = 1;
/// The storage size passed is not the library's (the header and library disagree).
pub const CE150_ERR_SIZE: ce150_status = 2;
/// A storage block is not aligned to `CE150_ALIGN` bytes.
pub const CE150_ERR_ALIGNMENT: ce150_status = 3;
/// A storage block was never initialised (or was initialised as another kind of block): its
/// magic word is wrong.
pub const CE150_ERR_NOT_INITIALISED: ce150_status = 4;
/// A number argument is NaN or infinite. `ce150_*_step` still steps (the measurement is
/// bridged, the reference held) and its outputs are valid; other functions change nothing.
pub const CE150_ERR_NON_FINITE: ce150_status = 5;
/// No preset has this name.
pub const CE150_ERR_UNKNOWN_PRESET: ce150_status = 6;
/// No parameter or gain has this name (the field names it).
pub const CE150_ERR_UNKNOWN_NAME: ce150_status = 7;
/// The axis is neither 0 (elevation) nor 1 (azimuth).
pub const CE150_ERR_AXIS: ce150_status = 8;
/// The preset's law on this axis has no such gain (the field names it).
pub const CE150_ERR_GAIN_NOT_IN_LAW: ce150_status = 9;
/// The state was made by another controller configuration: the step commanded zero thrust and
/// left the state as it was; start again with `ce150_*_reset`.
pub const CE150_ERR_FOREIGN_STATE: ce150_status = 10;
/// The field is NaN or infinite.
pub const CE150_ERR_CONFIG_NON_FINITE: ce150_status = 20;
/// The field must be greater than zero.
pub const CE150_ERR_CONFIG_NON_POSITIVE: ce150_status = 21;
/// The field must not be negative.
pub const CE150_ERR_CONFIG_NEGATIVE: ce150_status = 22;
/// The field lies outside its documented range.
pub const CE150_ERR_CONFIG_OUT_OF_RANGE: ce150_status = 23;
/// Two limits are out of order (the field is the upper one).
pub const CE150_ERR_CONFIG_LIMITS_OUT_OF_ORDER: ce150_status = 24;
/// The sample time is too long for the dynamics the field sets.
pub const CE150_ERR_CONFIG_SAMPLE_TIME_TOO_LONG: ce150_status = 25;
/// The field gives a coefficient the number type cannot hold (Q7.24: a magnitude of 128 or
/// more).
pub const CE150_ERR_CONFIG_UNREPRESENTABLE: ce150_status = 26;

/// Length of [`ce150_error::field`], terminating NUL included.
pub const CE150_FIELD_LENGTH: usize = 32;

/// What a refused call was about: the status and the field, parameter or gain it names
/// (NUL-terminated, empty when the status names none).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct ce150_error {
    /// The status the call returned.
    pub status: ce150_status,
    /// The field, as the Rust structs, scenario files and Python name it (`"k1"`, `"dt"`,
    /// `"a_psi"`), NUL-terminated.
    pub field: [c_char; CE150_FIELD_LENGTH],
}

/// A refusal: the status and the field it names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Refusal {
    /// The status code.
    pub status: ce150_status,
    /// The field, or `""`.
    pub field: &'static str,
}

impl Refusal {
    /// A refusal naming no field.
    pub const fn bare(status: ce150_status) -> Self {
        Self { status, field: "" }
    }
}

impl From<ConfigError> for Refusal {
    fn from(e: ConfigError) -> Self {
        let status = match e {
            ConfigError::NonFinite(_) => CE150_ERR_CONFIG_NON_FINITE,
            ConfigError::NonPositive(_) => CE150_ERR_CONFIG_NON_POSITIVE,
            ConfigError::Negative(_) => CE150_ERR_CONFIG_NEGATIVE,
            ConfigError::OutOfRange(_) => CE150_ERR_CONFIG_OUT_OF_RANGE,
            ConfigError::LimitsOutOfOrder(_) => CE150_ERR_CONFIG_LIMITS_OUT_OF_ORDER,
            ConfigError::SampleTimeTooLong(_) => CE150_ERR_CONFIG_SAMPLE_TIME_TOO_LONG,
            ConfigError::Unrepresentable(_) => CE150_ERR_CONFIG_UNREPRESENTABLE,
        };
        Self {
            status,
            field: e.field(),
        }
    }
}

/// Writes `r` to `err` (when not null) and returns its status.
///
/// # Safety
/// `err` is null or points to a writable `ce150_error`.
pub(crate) unsafe fn report(err: *mut ce150_error, r: Result<(), Refusal>) -> ce150_status {
    let r = r.err().unwrap_or(Refusal::bare(CE150_OK));
    if !err.is_null() {
        let mut field = [0 as c_char; CE150_FIELD_LENGTH];
        for (d, s) in field
            .iter_mut()
            .zip(r.field.bytes().take(CE150_FIELD_LENGTH - 1))
        {
            *d = s as c_char;
        }
        // SAFETY: the caller's contract: `err` is null (checked) or a writable record; `write`
        // does not read the old contents, which may be uninitialised.
        unsafe {
            err.write(ce150_error {
                status: r.status,
                field,
            })
        };
    }
    r.status
}

/// A short message for `status` (static, NUL-terminated; "unknown status" for a code that is
/// none of the above).
#[unsafe(no_mangle)]
pub extern "C" fn ce150_status_message(status: ce150_status) -> *const c_char {
    message(status).as_ptr()
}

/// The message of `status`.
pub fn message(status: ce150_status) -> &'static CStr {
    match status {
        CE150_OK => c"ok",
        CE150_ERR_NULL => c"a pointer argument is null",
        CE150_ERR_SIZE => c"storage size is not the library's (header and library differ)",
        CE150_ERR_ALIGNMENT => c"storage is not aligned to CE150_ALIGN",
        CE150_ERR_NOT_INITIALISED => c"storage block was never initialised (wrong magic word)",
        CE150_ERR_NON_FINITE => c"a number argument is NaN or infinite",
        CE150_ERR_UNKNOWN_PRESET => c"no preset has this name",
        CE150_ERR_UNKNOWN_NAME => c"no parameter or gain has this name",
        CE150_ERR_AXIS => c"axis must be 0 (elevation) or 1 (azimuth)",
        CE150_ERR_GAIN_NOT_IN_LAW => c"the axis's law has no such gain",
        CE150_ERR_FOREIGN_STATE => c"state made by another controller configuration",
        CE150_ERR_CONFIG_NON_FINITE => c"field must be finite",
        CE150_ERR_CONFIG_NON_POSITIVE => c"field must be greater than zero",
        CE150_ERR_CONFIG_NEGATIVE => c"field must not be negative",
        CE150_ERR_CONFIG_OUT_OF_RANGE => c"field is outside its allowed range",
        CE150_ERR_CONFIG_LIMITS_OUT_OF_ORDER => c"lower limit is not below upper limit",
        CE150_ERR_CONFIG_SAMPLE_TIME_TOO_LONG => {
            c"sample time too long for the dynamics the field sets"
        }
        CE150_ERR_CONFIG_UNREPRESENTABLE => {
            c"field gives a coefficient the number type cannot hold"
        }
        _ => c"unknown status",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every configuration error maps to its own code, and the field is carried.
    #[test]
    fn config_errors_keep_kind_and_field() {
        let all = [
            ConfigError::NonFinite("a"),
            ConfigError::NonPositive("b"),
            ConfigError::Negative("c"),
            ConfigError::OutOfRange("d"),
            ConfigError::LimitsOutOfOrder("e"),
            ConfigError::SampleTimeTooLong("f"),
            ConfigError::Unrepresentable("g"),
        ];
        let codes: std::vec::Vec<_> = all.iter().map(|&e| Refusal::from(e).status).collect();
        let mut dedup = codes.clone();
        dedup.sort();
        dedup.dedup();
        assert_eq!(dedup.len(), all.len());
        for (e, c) in all.iter().zip(&codes) {
            assert_eq!(Refusal::from(*e).field, e.field());
            assert_ne!(message(*c), c"unknown status");
        }
        assert_eq!(message(999), c"unknown status");
    }

    /// A long field name is truncated and still terminated.
    #[test]
    fn the_field_is_terminated() {
        let mut e = ce150_error {
            status: 0,
            field: [1; CE150_FIELD_LENGTH],
        };
        let long = Refusal {
            status: CE150_ERR_UNKNOWN_NAME,
            field: "a_field_name_longer_than_thirty_one_bytes",
        };
        // SAFETY: `e` is a local record.
        let s = unsafe { report(&mut e, Err(long)) };
        assert_eq!(s, CE150_ERR_UNKNOWN_NAME);
        assert_eq!(e.field[CE150_FIELD_LENGTH - 1], 0);
        assert_eq!(e.field[0] as u8, b'a');
    }
}
