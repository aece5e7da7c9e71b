//! `float` with the FPU's square root, as the Rust firmware steps (`crates/ce150-firmware`'s
//! `F32`, of which this is a copy: that crate is its own workspace, built for the targets only).
//!
//! On a Cortex-M4F, `f32`'s [`Scalar::sqrt`] is libm's software routine, because `core` has no
//! `f32::sqrt` and the core crate forbids the `unsafe` an instruction needs; this wrapper uses
//! `vsqrt.f32`. Both are correctly rounded (IEEE 754), so the results are bit for bit `f32`'s.
//! Elsewhere it is `f32`'s own `sqrt`.

use ce150_core::Scalar;

/// `f32` whose square root is the FPU's instruction on a Cortex-M4F.
#[derive(Clone, Copy, Debug, Default, PartialEq, PartialOrd)]
pub struct F32(pub f32);

impl core::ops::Add for F32 {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self(self.0 + o.0)
    }
}

impl core::ops::Sub for F32 {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self(self.0 - o.0)
    }
}

impl core::ops::Mul for F32 {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Self(self.0 * o.0)
    }
}

impl core::ops::Neg for F32 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self(-self.0)
    }
}

impl Scalar for F32 {
    const ZERO: Self = Self(0.0);
    const ONE: Self = Self(1.0);
    #[inline]
    fn from_f64(x: f64) -> Self {
        Self(x as f32)
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self.0 as f64
    }
    #[inline]
    fn abs(self) -> Self {
        Self(self.0.abs())
    }
    #[inline]
    fn sqrt(self) -> Self {
        if self.0 > 0.0 {
            Self(hardware_sqrt(self.0))
        } else {
            Self(0.0)
        }
    }
    #[inline]
    fn powf(self, e: Self) -> Self {
        Self(<f32 as Scalar>::powf(self.0, e.0))
    }
    #[inline]
    fn is_finite(self) -> bool {
        self.0.is_finite()
    }
    type Gain = F32;
    fn gain(x: f64) -> Option<Self> {
        <f32 as Scalar>::gain(x).map(Self)
    }
    #[inline(always)]
    fn scale(self, g: Self) -> Self {
        Self(g.0 * self.0)
    }
    #[inline]
    fn signum0(self) -> Self {
        Self(<f32 as Scalar>::signum0(self.0))
    }
    #[inline]
    fn with_sign_of(self, s: Self) -> Self {
        Self(<f32 as Scalar>::with_sign_of(self.0, s.0))
    }
    #[inline]
    fn clamp_to(self, lo: Self, hi: Self) -> Self {
        Self(<f32 as Scalar>::clamp_to(self.0, lo.0, hi.0))
    }
}

#[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
#[inline(always)]
fn hardware_sqrt(x: f32) -> f32 {
    let r: u32;
    // Rust's `sreg` operand class needs the double-precision `vfp2` feature, which a
    // single-precision FPU lacks, so the operands travel in core registers and s0 is saved
    // around the instruction (the compiler may be holding a value in it).
    // SAFETY: touches only s0 (restored) and the two declared core registers; no memory, no
    // stack, no flags other than the FPU's cumulative exception bits.
    unsafe {
        core::arch::asm!(
            "vmov {saved}, s0",
            "vmov s0, {x}",
            "vsqrt.f32 s0, s0",
            "vmov {r}, s0",
            "vmov s0, {saved}",
            x = in(reg) x.to_bits(),
            r = lateout(reg) r,
            saved = out(reg) _,
            options(pure, nomem, nostack),
        );
    }
    f32::from_bits(r)
}

#[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
#[inline(always)]
fn hardware_sqrt(x: f32) -> f32 {
    <f32 as Scalar>::sqrt(x)
}
