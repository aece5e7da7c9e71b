//! What a link end counts: one list of counters, kept the same way on the target and the host.

/// One counter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Counter {
    /// Frames received and decoded.
    Frames,
    /// Frames whose CRC did not match.
    CrcErrors,
    /// Frames of another format version.
    BadVersion,
    /// Frames of an unknown kind, of the wrong length for their kind, or with a field out of
    /// its type's range (also: too short to hold a header and a CRC, bad COBS).
    Malformed,
    /// Frames longer than the receive buffer (discarded up to the next delimiter).
    Oversize,
    /// Frames of a kind this end does not expect (a host frame at the host, say).
    Unexpected,
    /// Samples missing: sequence numbers skipped (the target steps each as missing).
    Missing,
    /// Frames whose sequence number repeats or goes back (ignored).
    Stale,
    /// Samples the deadline watchdog stepped as missing (no frame in time).
    Timeouts,
    /// Steps longer than the sample time.
    DeadlineMisses,
}

impl Counter {
    /// Every counter, in the order of the Status frame and of the logs.
    pub const ALL: [Counter; 10] = [
        Counter::Frames,
        Counter::CrcErrors,
        Counter::BadVersion,
        Counter::Malformed,
        Counter::Oversize,
        Counter::Unexpected,
        Counter::Missing,
        Counter::Stale,
        Counter::Timeouts,
        Counter::DeadlineMisses,
    ];

    /// The name in logs and reports.
    pub const fn name(self) -> &'static str {
        match self {
            Counter::Frames => "frames",
            Counter::CrcErrors => "crc_errors",
            Counter::BadVersion => "bad_version",
            Counter::Malformed => "malformed",
            Counter::Oversize => "oversize",
            Counter::Unexpected => "unexpected",
            Counter::Missing => "missing",
            Counter::Stale => "stale",
            Counter::Timeouts => "timeouts",
            Counter::DeadlineMisses => "deadline_misses",
        }
    }
}

/// The counters of one link end, saturating at `u32::MAX`.
///
/// ```
/// use ce150_link::{Counter, Counters, DecodeError};
/// let mut c = Counters::default();
/// c.count_error(DecodeError::Crc);
/// c.add(Counter::Missing, 3);
/// assert_eq!((c.get(Counter::CrcErrors), c.get(Counter::Missing)), (1, 3));
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters([u32; Counter::ALL.len()]);

impl Counters {
    /// All zero.
    pub const fn new() -> Self {
        Self([0; Counter::ALL.len()])
    }

    /// The counter `c`.
    pub const fn get(&self, c: Counter) -> u32 {
        self.0[c as usize]
    }

    /// Sets counter `c`.
    pub fn set(&mut self, c: Counter, v: u32) {
        self.0[c as usize] = v;
    }

    /// Adds `n` to counter `c`.
    pub fn add(&mut self, c: Counter, n: u32) {
        self.0[c as usize] = self.0[c as usize].saturating_add(n);
    }

    /// Counts a decoding error under its counter.
    pub fn count_error(&mut self, e: crate::DecodeError) {
        self.add(e.counter(), 1);
    }

    /// Every value, in the order of [`Counter::ALL`].
    pub const fn values(&self) -> [u32; Counter::ALL.len()] {
        self.0
    }
}
