//! Arbitrary bytes into the link's decoder and its stream splitter: never a panic, every frame
//! decoded re-encodes to bytes that decode to it again, and the splitter's buffer stays bounded.
#![no_main]

use ce150_link::{Deframer, MAX_ENCODED, decode, encode};
use libfuzzer_sys::fuzz_target;

#[cfg(feature = "planted-failure")]
mod planted;

fuzz_target!(|data: &[u8]| {
    #[cfg(feature = "planted-failure")]
    planted::trigger(data);
    if let Ok(f) = decode(data) {
        let mut out = [0u8; MAX_ENCODED];
        let n = encode(&f, &mut out).expect("MAX_ENCODED suffices");
        assert_eq!(decode(&out[..n]), Ok(f));
    }
    let mut rx = Deframer::<MAX_ENCODED>::new();
    for &b in data {
        if let Some(Ok(f)) = rx.push(b) {
            let mut out = [0u8; MAX_ENCODED];
            let n = encode(&f, &mut out).expect("MAX_ENCODED suffices");
            assert_eq!(decode(&out[..n]), Ok(f));
        }
        assert!(rx.pending() <= MAX_ENCODED);
    }
});
