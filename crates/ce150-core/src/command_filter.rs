//! A first-order low-pass on the desired rotor speed, ahead of the lag compensator: it bounds
//! the compensator's gain above its corner, where encoder quantisation and noise live and the
//! motors cannot follow anyway.

use crate::error::{ConfigError, gain, non_negative};
use crate::scalar::Scalar;

/// The filter 1/(T_n s + 1), ZOH-exact and stepped in deviation form,
/// y⁺ = y − (1 − p)(y − x), p = e^(−dt/T_n): one product on a small difference, and a constant
/// input is reached exactly in any arithmetic.
///
/// ```
/// use ce150_core::CommandFilter;
/// let f = CommandFilter::<f64>::new(0.02, 1e-3).unwrap();
/// let mut y = 0.0;
/// for _ in 0..20 { f.advance(&mut y, 1.0); }
/// // After one time constant a step has reached 1 − e⁻¹.
/// assert!((y - (1.0 - (-1.0f64).exp())).abs() < 1e-12);
/// assert!(CommandFilter::<f64>::new(-1.0, 1e-3).is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CommandFilter<S: Scalar> {
    /// 1 − p.
    c: S::Gain,
}

impl<S: Scalar> CommandFilter<S> {
    /// Builds the filter of time constant `time_constant` (s, > 0; validated by the caller's
    /// config as `filter_time_constant`) for sample time `dt` (s).
    pub fn new(time_constant: f64, dt: f64) -> Result<Self, ConfigError> {
        let field = "filter_time_constant";
        if non_negative(time_constant, field)? == 0.0 {
            return Err(ConfigError::NonPositive(field));
        }
        Ok(Self {
            c: gain::<S>(1.0 - libm::exp(-dt / time_constant), field)?,
        })
    }

    /// Advances `y` (MU) one sample toward the input `x` (MU) and returns it.
    #[inline(always)]
    pub fn advance(&self, y: &mut S, x: S) -> S {
        *y = *y - (*y - x).scale(self.c);
        *y
    }
}
