//! The link's wire format against published references (the CRC's check value, COBS's worked
//! example), property-tested round trips, and every kind of bad input.

use ce150_link::{
    Command, Counter, Counters, DecodeError, Deframer, Frame, Kind, MAX_ENCODED, MAX_RAW,
    Measurement, Ready, ScalarKind, Start, Status, decode, decode_raw, encode, encode_raw,
};
use proptest::prelude::*;

fn frames() -> impl Strategy<Value = Frame> {
    let w = || any::<[u32; 2]>();
    prop_oneof![
        Just(Frame::Hello),
        Just(Frame::Stop),
        (0..2u8, any::<u8>(), any::<u32>()).prop_map(|(s, status, clock_hz)| {
            Frame::Ready(Ready {
                scalar: ScalarKind::from_code(s).unwrap(),
                status,
                clock_hz,
            })
        }),
        (any::<u8>(), any::<u32>(), any::<u32>(), w(), w()).prop_map(
            |(preset, dt_us, timeout_us, q, u)| Frame::Start(Start {
                preset,
                dt_us,
                timeout_us,
                q,
                u
            })
        ),
        (any::<u32>(), w(), w(), any::<u8>())
            .prop_map(|(seq, q, r, flags)| Frame::Measurement(Measurement { seq, q, r, flags })),
        (any::<u32>(), w(), w(), w(), any::<u16>(), any::<u32>()).prop_map(
            |(seq, u, sigma, disturbance, flags, cycles)| Frame::Command(Command {
                seq,
                u,
                sigma,
                disturbance,
                flags,
                cycles
            })
        ),
        any::<[u32; 10]>().prop_map(|v| {
            let mut counters = Counters::default();
            for (c, x) in Counter::ALL.into_iter().zip(v) {
                counters.set(c, x);
            }
            Frame::Status(Status { counters })
        }),
    ]
}

fn wire(f: &Frame) -> Vec<u8> {
    let mut out = [0u8; MAX_ENCODED];
    let n = encode(f, &mut out).unwrap();
    out[..n].to_vec()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn round_trip(f in frames()) {
        let w = wire(&f);
        // One delimiter, at the end: the frame cannot be split by its own bytes.
        prop_assert_eq!(w.iter().filter(|&&b| b == 0).count(), 1);
        prop_assert_eq!(*w.last().unwrap(), 0);
        prop_assert!(w.len() <= MAX_ENCODED);
        prop_assert_eq!(decode(&w), Ok(f));
        let mut rx = Deframer::<MAX_ENCODED>::new();
        let got: Vec<_> = w.iter().filter_map(|&b| rx.push(b)).collect();
        prop_assert_eq!(got, vec![Ok(f)]);
    }

    #[test]
    fn stream_of_frames_with_garbage_between(fs in proptest::collection::vec(frames(), 1..8),
                                              junk in proptest::collection::vec(1..=255u8, 0..40)) {
        // Junk (no zero in it) ends in a delimiter of its own: one error, then every frame.
        let mut bytes = junk.clone();
        if !junk.is_empty() { bytes.push(0); }
        for f in &fs { bytes.extend(wire(f)); }
        let mut rx = Deframer::<MAX_ENCODED>::new();
        let got: Vec<_> = bytes.iter().filter_map(|&b| rx.push(b)).collect();
        let skip = usize::from(!junk.is_empty());
        prop_assert_eq!(got.len(), fs.len() + skip);
        if skip == 1 { prop_assert!(got[0].is_err()); }
        for (g, f) in got[skip..].iter().zip(&fs) { prop_assert_eq!(g, &Ok(*f)); }
    }

    #[test]
    fn any_bytes_give_a_frame_or_an_error(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        let _ = decode(&bytes);
        let _ = decode_raw(&bytes);
        let mut rx = Deframer::<MAX_ENCODED>::new();
        for b in bytes { let _ = rx.push(b); }
        prop_assert!(rx.pending() <= MAX_ENCODED);
    }

    #[test]
    fn every_one_and_two_bit_error_is_detected(f in frames(), i in 0usize..1000, j in 0usize..1000) {
        let mut raw = [0u8; MAX_RAW];
        let n = encode_raw(&f, &mut raw).unwrap();
        let (i, j) = (i % (8 * n), j % (8 * n));
        raw[i / 8] ^= 1 << (i % 8);
        if j != i { raw[j / 8] ^= 1 << (j % 8); }
        prop_assert_eq!(decode_raw(&raw[..n]), Err(DecodeError::Crc));
    }
}

#[test]
fn crc_is_the_published_ccitt_false() {
    // CRC-16/IBM-3740's check value (the CRC of the ASCII digits "123456789") is 0x29B1 in
    // every CRC catalogue; a frame's last two bytes are the CRC of the rest, low byte first.
    let f = Frame::Hello;
    let mut raw = [0u8; MAX_RAW];
    let n = encode_raw(&f, &mut raw).unwrap();
    assert_eq!(n, 4);
    assert_eq!(raw[..2], [ce150_link::VERSION, Kind::Hello.code()]);
    let c = crc::Crc::<u16>::new(&crc::CRC_16_IBM_3740);
    assert_eq!(c.checksum(b"123456789"), 0x29B1);
    assert_eq!(u16::from_le_bytes([raw[2], raw[3]]), c.checksum(&raw[..2]));
}

#[test]
fn cobs_is_the_published_encoding() {
    // Cheshire and Baker's example: 11 22 00 33 encodes as 03 11 22 02 33.
    let mut out = [0u8; 8];
    let n = cobs::encode(&[0x11, 0x22, 0x00, 0x33], &mut out);
    assert_eq!(out[..n], [0x03, 0x11, 0x22, 0x02, 0x33]);
}

#[test]
fn layouts_are_the_documented_sizes() {
    // Little-endian fields, no padding: the sums of the fields' sizes.
    let lens: Vec<_> = Kind::ALL.iter().map(|k| k.payload_len()).collect();
    assert_eq!(
        lens,
        [
            0,
            1 + 1 + 4,
            1 + 4 + 4 + 8 + 8,
            4 + 8 + 8 + 1,
            4 + 24 + 2 + 4,
            0,
            40
        ]
    );
    let m = Frame::Measurement(Measurement {
        seq: 0x0403_0201,
        q: [0x0807_0605, 0x0c0b_0a09],
        r: [0x100f_0e0d, 0x1413_1211],
        flags: 0x15,
    });
    let mut raw = [0u8; MAX_RAW];
    let n = encode_raw(&m, &mut raw).unwrap();
    assert_eq!(n, 2 + 21 + 2);
    assert_eq!(raw[2..23], (1..=21).collect::<Vec<u8>>()[..]);
}

#[test]
fn bad_frames_are_named_and_counted() {
    let mut raw = [0u8; MAX_RAW];
    let n = encode_raw(&Frame::Stop, &mut raw).unwrap();
    let reframe = |body: &[u8]| {
        let c = crc::Crc::<u16>::new(&crc::CRC_16_IBM_3740);
        let mut v = body.to_vec();
        v.extend(c.checksum(body).to_le_bytes());
        v
    };
    // Another version, an unknown kind, a wrong length, an unknown scalar.
    let cases = [
        (reframe(&[2, Kind::Stop.code()]), DecodeError::Version(2)),
        (reframe(&[1, 99]), DecodeError::Kind(99)),
        (
            reframe(&[1, Kind::Measurement.code(), 0]),
            DecodeError::Length(Kind::Measurement, 1),
        ),
        (
            reframe(&[1, Kind::Ready.code(), 7, 0, 0, 0, 0, 0]),
            DecodeError::Field(Kind::Ready),
        ),
        (raw[..n - 1].to_vec(), DecodeError::Short),
    ];
    let mut counters = Counters::default();
    for (bytes, want) in cases {
        assert_eq!(decode_raw(&bytes), Err(want));
        counters.count_error(want);
        // Through COBS too, and through the stream splitter.
        let mut w = vec![0u8; bytes.len() + 2];
        let m = cobs::encode(&bytes, &mut w);
        assert_eq!(decode(&w[..m]), Err(want));
        let mut rx = Deframer::<MAX_ENCODED>::new();
        let got: Vec<_> = w[..m]
            .iter()
            .chain(&[0])
            .filter_map(|&b| rx.push(b))
            .collect();
        assert_eq!(got, [Err(want)]);
        assert!(!want.to_string().is_empty());
    }
    assert_eq!(counters.get(Counter::BadVersion), 1);
    assert_eq!(counters.get(Counter::Malformed), 4);
    // Not COBS: a code byte pointing past the end.
    assert_eq!(decode(&[5, 1]), Err(DecodeError::Cobs));
    assert_eq!(decode(&[]), Err(DecodeError::Cobs));
}

#[test]
fn oversize_frames_are_dropped_to_the_next_delimiter() {
    let mut rx = Deframer::<MAX_ENCODED>::new();
    let mut got = vec![];
    for _ in 0..3 * MAX_ENCODED {
        got.extend(rx.push(0x55));
    }
    assert!(got.is_empty());
    assert_eq!(rx.push(0), Some(Err(DecodeError::Oversize)));
    // And the next frame comes through whole.
    let w = wire(&Frame::Hello);
    let after: Vec<_> = w.iter().filter_map(|&b| rx.push(b)).collect();
    assert_eq!(after, [Ok(Frame::Hello)]);
    assert_eq!(decode(&[0x55; 2 * MAX_ENCODED]), Err(DecodeError::Oversize));
}

#[test]
fn a_short_buffer_is_an_error_not_a_panic() {
    let f = Frame::Command(Command {
        seq: 1,
        u: [1, 2],
        sigma: [3, 4],
        disturbance: [5, 6],
        flags: 7,
        cycles: 8,
    });
    for len in 0..MAX_ENCODED {
        let mut out = vec![0u8; len];
        let need = wire(&f).len();
        assert_eq!(encode(&f, &mut out).is_ok(), len >= need, "buffer of {len}");
    }
}

#[test]
fn frames_written_by_an_independent_encoder_decode() {
    // The fuzz seeds were written from the documented layout by a separate Python encoder (a
    // bitwise CRC-16/IBM-3740 and a textbook COBS), not by this crate.
    let seeds: [(&[u8], Frame); 3] = [
        (
            include_bytes!("../../../fuzz/corpus/link_frame/hello"),
            Frame::Hello,
        ),
        (
            include_bytes!("../../../fuzz/corpus/link_frame/measurement"),
            Frame::Measurement(Measurement {
                seq: 5,
                q: [1, 2],
                r: [3, 4],
                flags: 15,
            }),
        ),
        (
            include_bytes!("../../../fuzz/corpus/link_frame/command"),
            Frame::Command(Command {
                seq: 5,
                u: [1, 2],
                sigma: [3, 4],
                disturbance: [5, 6],
                flags: 9,
                cycles: 1234,
            }),
        ),
    ];
    for (bytes, want) in seeds {
        assert_eq!(decode(bytes), Ok(want));
        assert_eq!(wire(&want), bytes);
    }
}
