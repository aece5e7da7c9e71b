//! Frames on the wire: header, payload and CRC, COBS-encoded and ended by a zero byte.

use crc::{CRC_16_IBM_3740, Crc};

use crate::counters::Counter;
use crate::frame::{Frame, Kind};

/// CRC-16/IBM-3740 (CCITT-FALSE: polynomial 0x1021, initial 0xFFFF): every error of up to 3
/// bits and every burst up to 16 bits in frames of this size is detected. A 256-entry table
/// (512 B of flash), one lookup a byte.
const CRC: Crc<u16> = Crc::<u16>::new(&CRC_16_IBM_3740);

const fn max_payload() -> usize {
    let mut i = 0;
    let mut m = 0;
    while i < Kind::ALL.len() {
        let n = Kind::ALL[i].payload_len();
        if n > m {
            m = n;
        }
        i += 1;
    }
    m
}

/// The longest frame before COBS: version, kind, the longest payload, CRC, bytes.
pub const MAX_RAW: usize = 2 + max_payload() + 2;
/// The longest frame on the wire: COBS adds one byte (frames are under 254 bytes), and the
/// delimiter.
pub const MAX_ENCODED: usize = MAX_RAW + 2;

/// Why a frame could not be encoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EncodeError {
    /// The output buffer is shorter than the frame needs ([`MAX_ENCODED`] always suffices).
    BufferTooSmall,
}

impl core::fmt::Display for EncodeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("output buffer too small for the frame")
    }
}

impl core::error::Error for EncodeError {}

/// Why bytes are not a frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DecodeError {
    /// Not valid COBS (a code byte pointing past the end), or empty.
    Cobs,
    /// Shorter than a header and a CRC.
    Short,
    /// The CRC does not match.
    Crc,
    /// Another format version (the one found).
    Version(u8),
    /// No kind has this code.
    Kind(u8),
    /// The payload's length is not its kind's (kind, length found).
    Length(Kind, usize),
    /// A field holds a value its type does not have (the frame's kind).
    Field(Kind),
    /// Longer than the receive buffer.
    Oversize,
}

impl DecodeError {
    /// The counter this error is counted under.
    pub const fn counter(self) -> Counter {
        match self {
            DecodeError::Crc => Counter::CrcErrors,
            DecodeError::Version(_) => Counter::BadVersion,
            DecodeError::Oversize => Counter::Oversize,
            DecodeError::Cobs
            | DecodeError::Short
            | DecodeError::Kind(_)
            | DecodeError::Length(..)
            | DecodeError::Field(_) => Counter::Malformed,
        }
    }
}

impl core::fmt::Display for DecodeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            DecodeError::Cobs => f.write_str("not a COBS frame"),
            DecodeError::Short => f.write_str("frame too short for a header and a CRC"),
            DecodeError::Crc => f.write_str("CRC mismatch"),
            DecodeError::Version(v) => write!(
                f,
                "frame format version {v} (this end speaks {})",
                crate::VERSION
            ),
            DecodeError::Kind(k) => write!(f, "unknown frame kind {k}"),
            DecodeError::Length(k, n) => write!(
                f,
                "{} frame with a {n}-byte payload (expected {})",
                k.name(),
                k.payload_len()
            ),
            DecodeError::Field(k) => write!(f, "{} frame with a field out of range", k.name()),
            DecodeError::Oversize => write!(f, "frame longer than {MAX_ENCODED} bytes"),
        }
    }
}

impl core::error::Error for DecodeError {}

/// The frame before COBS (header, payload, CRC) into `out`; returns its length.
pub fn encode_raw(frame: &Frame, out: &mut [u8]) -> Result<usize, EncodeError> {
    let kind = frame.kind();
    let n = 2 + kind.payload_len();
    let Some(raw) = out.get_mut(..n + 2) else {
        return Err(EncodeError::BufferTooSmall);
    };
    raw[0] = crate::VERSION;
    raw[1] = kind.code();
    frame.write_payload(&mut raw[2..n]);
    let crc = CRC.checksum(&raw[..n]);
    raw[n..].copy_from_slice(&crc.to_le_bytes());
    Ok(n + 2)
}

/// The frame as it goes on the wire (COBS, then the zero delimiter) into `out`; returns its
/// length. [`MAX_ENCODED`] bytes always suffice.
pub fn encode(frame: &Frame, out: &mut [u8]) -> Result<usize, EncodeError> {
    let mut raw = [0u8; MAX_RAW];
    let n = encode_raw(frame, &mut raw)?;
    let Ok(m) = cobs::try_encode(&raw[..n], out) else {
        return Err(EncodeError::BufferTooSmall);
    };
    let Some(end) = out.get_mut(m) else {
        return Err(EncodeError::BufferTooSmall);
    };
    *end = 0;
    Ok(m + 1)
}

/// A frame from its bytes before COBS (header, payload, CRC): the CRC first, then the version,
/// then the kind and its length.
pub fn decode_raw(raw: &[u8]) -> Result<Frame, DecodeError> {
    let Some(body_len) = raw.len().checked_sub(2).filter(|&n| n >= 2) else {
        return Err(DecodeError::Short);
    };
    let (body, crc) = raw.split_at(body_len);
    if CRC.checksum(body).to_le_bytes() != [crc[0], crc[1]] {
        return Err(DecodeError::Crc);
    }
    if body[0] != crate::VERSION {
        return Err(DecodeError::Version(body[0]));
    }
    let Some(kind) = Kind::from_code(body[1]) else {
        return Err(DecodeError::Kind(body[1]));
    };
    let payload = &body[2..];
    if payload.len() != kind.payload_len() {
        return Err(DecodeError::Length(kind, payload.len()));
    }
    Frame::read_payload(kind, payload).ok_or(DecodeError::Field(kind))
}

/// A frame from its wire bytes (COBS, with or without the delimiter). Total: any bytes give a
/// frame or an error.
pub fn decode(wire: &[u8]) -> Result<Frame, DecodeError> {
    let wire = match wire.split_last() {
        Some((0, rest)) => rest,
        _ => wire,
    };
    if wire.len() > MAX_ENCODED {
        return Err(DecodeError::Oversize);
    }
    let mut raw = [0u8; MAX_ENCODED];
    match cobs::decode(wire, &mut raw) {
        Ok(r) if r.parsed_size() == wire.len() => {
            decode_raw(raw.get(..r.frame_size()).unwrap_or(&[]))
        }
        _ => Err(DecodeError::Cobs),
    }
}

/// Splits a byte stream into frames at the zero delimiters, with a buffer of `N` bytes: a
/// frame longer than that is an [`DecodeError::Oversize`] at its delimiter. Empty frames (two
/// delimiters in a row, as a sender may use to resynchronise) are skipped.
#[derive(Clone, Debug)]
pub struct Deframer<const N: usize> {
    buf: [u8; N],
    len: usize,
    overflow: bool,
}

impl<const N: usize> Default for Deframer<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> Deframer<N> {
    /// Empty.
    pub const fn new() -> Self {
        Self {
            buf: [0; N],
            len: 0,
            overflow: false,
        }
    }

    /// Takes one byte; at a delimiter, returns the frame it ended (or why it is not one).
    #[inline]
    pub fn push(&mut self, b: u8) -> Option<Result<Frame, DecodeError>> {
        if b != 0 {
            match self.buf.get_mut(self.len) {
                Some(slot) => {
                    *slot = b;
                    self.len += 1;
                }
                None => self.overflow = true,
            }
            return None;
        }
        let (len, overflow) = (self.len, self.overflow);
        self.len = 0;
        self.overflow = false;
        if overflow {
            return Some(Err(DecodeError::Oversize));
        }
        if len == 0 {
            return None;
        }
        Some(decode(self.buf.get(..len).unwrap_or(&[])))
    }

    /// Bytes of an unfinished frame held.
    pub const fn pending(&self) -> usize {
        self.len
    }

    /// Drops an unfinished frame.
    pub fn clear(&mut self) {
        self.len = 0;
        self.overflow = false;
    }
}
