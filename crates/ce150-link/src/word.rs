//! Scalars as the link's raw 32-bit words: what the host sends is what the target's step reads,
//! bit for bit. One definition for both ends (the host's `ce150-sim pil`, the target's firmware).

use ce150_core::{I8F24, Scalar};

use crate::ScalarKind;

/// A scalar as the link's raw 32-bit word.
pub trait Word: Scalar {
    /// What the words mean.
    const KIND: ScalarKind;
    /// The raw word.
    fn to_word(self) -> u32;
    /// From the raw word.
    fn from_word(w: u32) -> Self;
    /// As telemetry: in units of 2^-`frac_bits`, rounded toward −∞ (fixed point) or zero
    /// (float), saturated to the 16 bits (NaN: 0). Total for any `frac_bits` (no shift can
    /// overflow); exact units up to 127 fractional bits for floats, for any in fixed point.
    fn to_telemetry(self, frac_bits: u32) -> i16;
}

/// A float as telemetry (`as` saturates and takes NaN to 0). The scale 2^`frac_bits` is built
/// from its exponent bits, exact up to 2^127 (beyond, it stays 2^127: every value that is not
/// tiny saturates there anyway).
pub fn float_telemetry(x: f32, frac_bits: u32) -> i16 {
    let scale = f32::from_bits((127 + frac_bits.min(127)) << 23);
    (x * scale) as i16
}

impl Word for f32 {
    const KIND: ScalarKind = ScalarKind::F32;
    fn to_word(self) -> u32 {
        self.to_bits()
    }
    fn from_word(w: u32) -> Self {
        f32::from_bits(w)
    }
    fn to_telemetry(self, frac_bits: u32) -> i16 {
        float_telemetry(self, frac_bits)
    }
}

/// The firmware's `f32` with the FPU's square root: the same words as `f32`.
impl Word for ce150_scalar_f32::F32 {
    const KIND: ScalarKind = ScalarKind::F32;
    fn to_word(self) -> u32 {
        self.0.to_bits()
    }
    fn from_word(w: u32) -> Self {
        Self(f32::from_bits(w))
    }
    fn to_telemetry(self, frac_bits: u32) -> i16 {
        float_telemetry(self.0, frac_bits)
    }
}

impl Word for I8F24 {
    const KIND: ScalarKind = ScalarKind::I8F24;
    fn to_word(self) -> u32 {
        self.to_raw() as u32
    }
    fn from_word(w: u32) -> Self {
        I8F24::from_raw(w as i32)
    }
    fn to_telemetry(self, frac_bits: u32) -> i16 {
        let raw = i64::from(self.to_raw());
        // Fewer fractional bits than the scalar's 24: a shift right (toward −∞); more: a shift
        // left, capped at 32, past which any nonzero word saturates anyway.
        let v = if frac_bits <= 24 {
            raw >> (24 - frac_bits)
        } else {
            raw << (frac_bits - 24).min(32)
        };
        v.clamp(i64::from(i16::MIN), i64::from(i16::MAX)) as i16
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_round_trip_every_bit() {
        for w in [0u32, 1, 0x7f80_0000, 0x8000_0000, 0xdead_beef, u32::MAX] {
            assert_eq!(f32::from_word(w).to_bits(), w);
            assert_eq!(I8F24::from_word(w).to_word(), w);
            assert_eq!(ce150_scalar_f32::F32::from_word(w).to_word(), w);
        }
        assert_eq!(ce150_scalar_f32::F32::KIND, f32::KIND);
        assert_eq!(1.5f32.to_word(), 0x3fc0_0000);
        assert_eq!(I8F24::from_f64(1.0).to_word(), 1 << 24);
    }

    #[test]
    fn telemetry_is_scaled_and_saturated() {
        // 1.5 with 10 fractional bits is 1536 in both scalars; 100 saturates; -0.25 is exact.
        assert_eq!(1.5f32.to_telemetry(10), 1536);
        assert_eq!(I8F24::from_f64(1.5).to_telemetry(10), 1536);
        assert_eq!(100f32.to_telemetry(10), i16::MAX);
        assert_eq!(I8F24::from_f64(100.0).to_telemetry(10), i16::MAX);
        assert_eq!(I8F24::from_f64(-100.0).to_telemetry(10), i16::MIN);
        assert_eq!((-0.25f32).to_telemetry(8), -64);
        assert_eq!(I8F24::from_f64(-0.25).to_telemetry(8), -64);
        assert_eq!(f32::NAN.to_telemetry(8), 0);
        // The fixed-point scalar's whole range fits 8 fractional bits.
        assert_eq!(I8F24::from_raw(i32::MAX).to_telemetry(8), i16::MAX);
        // More fractional bits than an i16's 15 value bits keep their units: 0.25 in units of
        // 2^-16 is 16 384, 0.5 saturates; any frac_bits is total, in both scalars.
        assert_eq!(0.25f32.to_telemetry(16), 16_384);
        assert_eq!(I8F24::from_f64(0.25).to_telemetry(16), 16_384);
        assert_eq!(0.5f32.to_telemetry(16), i16::MAX);
        assert_eq!(I8F24::from_f64(0.5).to_telemetry(16), i16::MAX);
        // The fixed point's smallest step, 2^-24, in units of 2^-26 and 2^-40.
        assert_eq!(I8F24::from_raw(1).to_telemetry(26), 4);
        assert_eq!(I8F24::from_raw(-1).to_telemetry(40), i16::MIN);
        assert_eq!((2f32.powi(-30)).to_telemetry(40), 1024);
        for bits in [31, 32, 33, 127, 128, u32::MAX] {
            assert_eq!(0.5f32.to_telemetry(bits), i16::MAX, "{bits}");
            assert_eq!(0f32.to_telemetry(bits), 0, "{bits}");
            assert_eq!(I8F24::from_f64(-0.5).to_telemetry(bits), i16::MIN, "{bits}");
            assert_eq!(I8F24::from_raw(0).to_telemetry(bits), 0, "{bits}");
        }
    }
}
