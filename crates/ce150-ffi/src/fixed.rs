//! Conversions between Q7.24 words (`int32_t`, value = word / 2²⁴, range ±128) and floating
//! point, exactly as the core's `I8F24` converts (rounding to nearest, saturating).

use ce150_core::{I8F24, Scalar};

use crate::status::{CE150_ERR_NON_FINITE, CE150_ERR_NULL, CE150_OK, ce150_status};

/// `x` as a Q7.24 word, rounded to nearest and saturated to ±128, into `q`. NaN or ±∞:
/// `CE150_ERR_NON_FINITE` and `q` unchanged (a NaN would otherwise read as 0).
///
/// # Safety
/// `q` is null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ce150_q24_from_f64(x: f64, q: *mut i32) -> ce150_status {
    if q.is_null() {
        return CE150_ERR_NULL;
    }
    if !x.is_finite() {
        return CE150_ERR_NON_FINITE;
    }
    // SAFETY: non-null (checked) and writable (the caller's contract).
    unsafe { q.write(I8F24::from_f64(x).to_raw()) };
    CE150_OK
}

/// `x` (a `float`, widened exactly) as a Q7.24 word, as `ce150_q24_from_f64`.
///
/// # Safety
/// `q` is null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ce150_q24_from_f32(x: f32, q: *mut i32) -> ce150_status {
    // SAFETY: the caller's contract.
    unsafe { ce150_q24_from_f64(f64::from(x), q) }
}

/// The Q7.24 word `q` as a `double` (exact).
#[unsafe(no_mangle)]
pub extern "C" fn ce150_q24_to_f64(q: i32) -> f64 {
    I8F24::from_raw(q).to_f64()
}

/// The Q7.24 word `q` as a `float` (through `double`, rounded to nearest: what the Rust
/// firmware applies to its plant).
#[unsafe(no_mangle)]
pub extern "C" fn ce150_q24_to_f32(q: i32) -> f32 {
    I8F24::from_raw(q).to_f64() as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Round trips, saturation, and NaN refused.
    #[test]
    fn conversions() {
        let mut q = 7;
        // SAFETY: a local.
        unsafe {
            assert_eq!(ce150_q24_from_f64(1.5, &mut q), CE150_OK);
            assert_eq!(q, 3 << 23);
            assert_eq!(ce150_q24_to_f64(q), 1.5);
            assert_eq!(ce150_q24_from_f64(1e9, &mut q), CE150_OK);
            assert_eq!(q, i32::MAX);
            assert_eq!(ce150_q24_from_f64(f64::NAN, &mut q), CE150_ERR_NON_FINITE);
            assert_eq!(q, i32::MAX);
            assert_eq!(
                ce150_q24_from_f64(0.0, core::ptr::null_mut()),
                CE150_ERR_NULL
            );
        }
        assert_eq!(ce150_q24_to_f32(-(1 << 24)), -1.0);
    }
}
