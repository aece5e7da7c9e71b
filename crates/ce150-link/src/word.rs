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
    /// (float), saturated to the 16 bits (NaN: 0). `frac_bits` above [`MAX_FRAC_BITS`] is taken
    /// as it (an `i16` has no more value bits), so no shift can overflow.
    fn to_telemetry(self, frac_bits: u32) -> i16;
}

/// The most fractional bits a telemetry word can carry: the value bits of an `i16`.
pub const MAX_FRAC_BITS: u32 = 15;

/// A float as telemetry (`as` saturates and takes NaN to 0).
pub fn float_telemetry(x: f32, frac_bits: u32) -> i16 {
    (x * (1u32 << frac_bits.min(MAX_FRAC_BITS)) as f32) as i16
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
        let v = self.to_raw() >> (24 - frac_bits.min(MAX_FRAC_BITS));
        v.clamp(i32::from(i16::MIN), i32::from(i16::MAX)) as i16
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
        // Any frac_bits is total: beyond 15 it is taken as 15 in both scalars.
        for bits in [15, 16, 31, 32, 33, u32::MAX] {
            assert_eq!(0.5f32.to_telemetry(bits), 1 << 14, "{bits}");
            assert_eq!(I8F24::from_f64(0.5).to_telemetry(bits), 1 << 14, "{bits}");
        }
    }
}
