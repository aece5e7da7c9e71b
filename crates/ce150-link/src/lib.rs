//! The serial link between the ce150 controller on a microcontroller and a PC: the simulator
//! playing the plant (processor in the loop), or a logger beside a rig.
//!
//! A frame is `[version][kind][payload][check, 4 bytes]`, the payload a fixed little-endian
//! layout per kind ([`Kind::ALL`] lists them with their lengths), the check a 32-bit linear
//! code over the frame's words ([`check`]: Hamming distance 4, bursts up to 29 bits at each
//! kind's length), every byte XORed with [`SCRAMBLE`], the whole COBS-encoded and ended by a
//! zero byte. Scalars travel as the controller's raw 32 bits (the `f32` bits on a Cortex-M4F,
//! the `I8F24` integer on a Cortex-M0, as [`Ready::scalar`] announces), so what
//! the host sends is what the step reads, bit for bit.
//!
//! Decoding is total: [`decode`] (and [`decode_in_place`], in the receive buffer itself) gives
//! a [`Frame`] or a [`DecodeError`] for any bytes, and the [`Deframer`] splits any byte stream
//! into frames and errors with a bounded buffer.
//!
//! ```
//! use ce150_link::{Frame, Measurement, Deframer, encode, MAX_ENCODED};
//! let m = Measurement { seq: 7, q: [1, 2], r: [3, 4], flags: Measurement::ALL_OK };
//! let mut wire = [0u8; MAX_ENCODED];
//! let n = encode(&Frame::Measurement(m), &mut wire).unwrap();
//! let mut rx = Deframer::<64>::new();
//! let got: Vec<_> = wire[..n].iter().filter_map(|&b| rx.push(b)).collect();
//! assert_eq!(got, [Ok(Frame::Measurement(m))]);
//! ```
#![no_std]
#![forbid(unsafe_code)]

mod check;
mod counters;
mod frame;
mod sequence;
mod wire;
mod word;

pub use check::check;
pub use counters::{Counter, Counters};
pub use frame::{Command, Frame, Kind, Measurement, Ready, ScalarKind, Start, Status};
pub use sequence::{Arrival, Sequence};
pub use wire::{
    CHECK_LEN, DecodeError, Deframer, EncodeError, MAX_ENCODED, MAX_RAW, SCRAMBLE, decode,
    decode_in_place, decode_raw, encode, encode_raw, encode_wire,
};
pub use word::{Word, float_telemetry};

/// The frame format's version, the first byte of every frame. A frame of another version is
/// rejected ([`DecodeError::Version`]). Version 1 ended frames with a CRC-16; version 2 with
/// the 32-bit word check ([`check`]), the layouts unchanged.
pub const VERSION: u8 = 2;
