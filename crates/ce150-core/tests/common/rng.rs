//! The one pseudo-random generator of the core's tests (integration tests through
//! `common`, unit tests through a `#[path]` module in `lib.rs`): fixed seeds, so every run
//! draws the same numbers.

/// xorshift64 (Marsaglia 2003, shifts 13, 7, 17): full period 2⁶⁴ − 1 over non-zero states,
/// three operations a draw. For spreading test points over a word, not for statistics.
pub struct XorShift64(u64);

impl XorShift64 {
    /// A generator starting from `seed` (non-zero: zero is a fixed point).
    pub const fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next state, which is the draw.
    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        self.0 = x;
        x
    }
}
