//! Configuration errors: small, `Copy`, naming the offending field.

use core::fmt;

/// Why a configuration was rejected. The `&'static str` names the field, as in the struct.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConfigError {
    /// The field is NaN or infinite.
    NonFinite(&'static str),
    /// The field must be strictly positive.
    NonPositive(&'static str),
    /// The field must be zero or positive.
    Negative(&'static str),
    /// The field lies outside its documented range.
    OutOfRange(&'static str),
    /// Two limits are out of order (the field named is the upper one).
    LimitsOutOfOrder(&'static str),
    /// The sample time is too long for the dynamics the field sets (the discretisation would be
    /// ill-conditioned or alias).
    SampleTimeTooLong(&'static str),
    /// The field gives a coefficient the controller's number type cannot hold (`I8F24`: a
    /// magnitude of 128 or more).
    Unrepresentable(&'static str),
}

impl ConfigError {
    /// The field the error is about.
    pub const fn field(&self) -> &'static str {
        match *self {
            Self::NonFinite(f)
            | Self::NonPositive(f)
            | Self::Negative(f)
            | Self::OutOfRange(f)
            | Self::LimitsOutOfOrder(f)
            | Self::SampleTimeTooLong(f)
            | Self::Unrepresentable(f) => f,
        }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::NonFinite(n) => write!(f, "`{n}` must be finite"),
            Self::NonPositive(n) => write!(f, "`{n}` must be greater than zero"),
            Self::Negative(n) => write!(f, "`{n}` must not be negative"),
            Self::OutOfRange(n) => write!(f, "`{n}` is outside its allowed range"),
            Self::LimitsOutOfOrder(n) => write!(f, "`{n}`: lower limit is not below upper limit"),
            Self::SampleTimeTooLong(n) => {
                write!(f, "sample time too long for the dynamics set by `{n}`")
            }
            Self::Unrepresentable(n) => write!(
                f,
                "`{n}` gives a coefficient outside the range of the controller's number type"
            ),
        }
    }
}

impl core::error::Error for ConfigError {}

/// A constant of the step (a limit, an offset, an added term) in scalar `S`, or
/// [`ConfigError::Unrepresentable`] naming `field` when `S` cannot hold it (a fixed-point type
/// would saturate it silently otherwise). Multiplying coefficients are [`gain`]s.
pub(crate) fn coefficient<S: crate::scalar::Scalar>(
    x: f64,
    field: &'static str,
) -> Result<S, ConfigError> {
    if S::holds(x) {
        Ok(S::from_f64(x))
    } else {
        Err(ConfigError::Unrepresentable(field))
    }
}

/// A multiplying coefficient as `S`'s gain, or `Unrepresentable(field)`.
pub(crate) fn gain<S: crate::scalar::Scalar>(
    x: f64,
    field: &'static str,
) -> Result<S::Gain, ConfigError> {
    S::gain(x).ok_or(ConfigError::Unrepresentable(field))
}

/// Checks that `v` is finite and `> 0`.
pub(crate) fn positive(v: f64, name: &'static str) -> Result<f64, ConfigError> {
    if !v.is_finite() {
        Err(ConfigError::NonFinite(name))
    } else if v <= 0.0 {
        Err(ConfigError::NonPositive(name))
    } else {
        Ok(v)
    }
}

/// Checks that `v` is finite and `>= 0`.
pub(crate) fn non_negative(v: f64, name: &'static str) -> Result<f64, ConfigError> {
    if !v.is_finite() {
        Err(ConfigError::NonFinite(name))
    } else if v < 0.0 {
        Err(ConfigError::Negative(name))
    } else {
        Ok(v)
    }
}

/// Checks that `v` is finite and inside `[lo, hi]`.
pub(crate) fn in_range(v: f64, lo: f64, hi: f64, name: &'static str) -> Result<f64, ConfigError> {
    if !v.is_finite() {
        Err(ConfigError::NonFinite(name))
    } else if v < lo || v > hi {
        Err(ConfigError::OutOfRange(name))
    } else {
        Ok(v)
    }
}
