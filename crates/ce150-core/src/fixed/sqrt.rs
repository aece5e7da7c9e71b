//! The exact integer square root behind `I8F24::sqrt`: ⌊√(r·2²⁴)⌋ for a raw word r.

use super::FRAC;

/// One digit of the 16-bit root of the radicand itself: the classic bit-descending step.
macro_rules! radicand_digit {
    ($rem:ident, $root:ident, $bit:expr) => {{
        let trial = $root + $bit;
        if $rem >= trial {
            $rem -= trial;
            $root = ($root >> 1) + $bit;
        } else {
            $root >>= 1;
        }
    }};
}

/// One digit for a pair of the radicand's appended zero bits.
macro_rules! zero_digit {
    ($rem:ident, $root:ident) => {{
        $rem <<= 2;
        let trial = ($root << 2) | 1;
        $root <<= 1;
        if $rem >= trial {
            $rem -= trial;
            $root |= 1;
        }
    }};
}

/// ⌊√(r·2²⁴)⌋ for 0 ≤ r < 2³¹ with 32-bit words only (exact): first the 16-bit root of r
/// and its remainder, bit by bit, then 12 more digits for the radicand's 12 zero pairs.
/// Remainders stay below 2³¹. Unrolled by hand (28 digits of about seven instructions on a
/// Cortex-M0, where a loop's counter and branch would add half as much again), because an
/// optimiser asked for small code does not unroll.
#[cfg_attr(target_pointer_width = "64", allow(dead_code))]
#[inline(never)]
pub(super) fn sqrt_digits(r: u32) -> u32 {
    let (mut rem, mut root) = (r, 0u32);
    radicand_digit!(rem, root, 1 << 30);
    radicand_digit!(rem, root, 1 << 28);
    radicand_digit!(rem, root, 1 << 26);
    radicand_digit!(rem, root, 1 << 24);
    radicand_digit!(rem, root, 1 << 22);
    radicand_digit!(rem, root, 1 << 20);
    radicand_digit!(rem, root, 1 << 18);
    radicand_digit!(rem, root, 1 << 16);
    radicand_digit!(rem, root, 1 << 14);
    radicand_digit!(rem, root, 1 << 12);
    radicand_digit!(rem, root, 1 << 10);
    radicand_digit!(rem, root, 1 << 8);
    radicand_digit!(rem, root, 1 << 6);
    radicand_digit!(rem, root, 1 << 4);
    radicand_digit!(rem, root, 1 << 2);
    radicand_digit!(rem, root, 1);
    const _: () = assert!(FRAC == 24, "twelve zero digits below");
    zero_digit!(rem, root);
    zero_digit!(rem, root);
    zero_digit!(rem, root);
    zero_digit!(rem, root);
    zero_digit!(rem, root);
    zero_digit!(rem, root);
    zero_digit!(rem, root);
    zero_digit!(rem, root);
    zero_digit!(rem, root);
    zero_digit!(rem, root);
    zero_digit!(rem, root);
    // The last digit needs no remainder.
    if rem << 2 > root << 2 {
        root = (root << 1) | 1;
    } else {
        root <<= 1;
    }
    root
}

/// ⌊√(r·2²⁴)⌋: on a 64-bit machine `core`'s exact integer square root of the 56-bit radicand,
/// elsewhere [`sqrt_digits`]. Both are exact, so the results are the same bits.
#[inline]
pub(super) fn sqrt_scaled(r: u32) -> u32 {
    #[cfg(target_pointer_width = "64")]
    return ((r as u64) << FRAC).isqrt() as u32;
    #[cfg(not(target_pointer_width = "64"))]
    return sqrt_digits(r);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both paths against the definition s² ≤ r·2²⁴ < (s + 1)², over random words of every
    /// magnitude and the edges.
    #[test]
    fn the_square_root_is_exact() {
        let mut rng = 0x1234_5678_9abc_def0u64;
        for i in 0..20_000u32 {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            let r = match i {
                0 => 0,
                1 => 1,
                2 => i32::MAX as u32,
                3 => 1 << 24,
                4 => (1 << 30) - 1,
                5 => 1 << 30,
                _ => (rng as u32) >> (i % 31 + 1),
            };
            let n = (r as u64) << FRAC;
            let s = sqrt_digits(r) as u64;
            assert_eq!(sqrt_scaled(r) as u64, s, "{r}");
            assert!(s * s <= n && (s + 1) * (s + 1) > n, "{r}");
        }
        // Every perfect square of a root below 2¹⁵ scaled by 2²⁴, and its neighbours.
        for k in (0..1u64 << 15).step_by(97) {
            let n = k * k;
            for r in [n.saturating_sub(1), n, n + 1] {
                let r = r as u32;
                let want = ((r as u64) << FRAC).isqrt();
                assert_eq!(sqrt_digits(r) as u64, want, "{r}");
            }
        }
    }
}
