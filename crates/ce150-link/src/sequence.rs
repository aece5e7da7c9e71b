//! Sequence numbers: in order, skipped, or stale.

/// How a sequence number arrived.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Arrival {
    /// The one expected.
    InOrder,
    /// Later than expected: this many numbers were skipped.
    Skipped(u32),
    /// A repeat, or older than the last one taken (ignore the frame).
    Stale,
}

/// The next sequence number expected. Numbers are taken as they come, and more than half the
/// number space ahead counts as behind (the wrap of a `u32` at 1 kHz takes 50 days).
///
/// ```
/// use ce150_link::{Arrival, Sequence};
/// let mut s = Sequence::new(0);
/// assert_eq!(s.take(0), Arrival::InOrder);
/// assert_eq!(s.take(3), Arrival::Skipped(2));
/// assert_eq!(s.take(3), Arrival::Stale);
/// assert_eq!(s.take(1), Arrival::Stale);
/// assert_eq!(s.next(), 4);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sequence {
    next: u32,
}

impl Sequence {
    /// Expecting `first` next.
    pub const fn new(first: u32) -> Self {
        Self { next: first }
    }

    /// The number expected next.
    pub const fn next(&self) -> u32 {
        self.next
    }

    /// Takes `seq`: in order or skipped moves the expectation past it; stale leaves it.
    pub fn take(&mut self, seq: u32) -> Arrival {
        let ahead = seq.wrapping_sub(self.next);
        if ahead > u32::MAX / 2 {
            return Arrival::Stale;
        }
        self.next = seq.wrapping_add(1);
        if ahead == 0 {
            Arrival::InOrder
        } else {
            Arrival::Skipped(ahead)
        }
    }

    /// A sample stepped without its frame (the deadline watchdog): expect the one after.
    pub fn skip(&mut self) {
        self.next = self.next.wrapping_add(1);
    }
}
