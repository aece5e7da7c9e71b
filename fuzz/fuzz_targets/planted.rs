//! Planted failures for the negative control of `scripts/fuzz.sh`, compiled only with the
//! `planted-failure` feature (never into the binaries that fuzz): an input starting with one of
//! these markers crashes, hangs or exhausts memory, so the control can check that the script
//! reports each kind of failure.

use std::time::Duration;

pub fn trigger(data: &[u8]) {
    if data.starts_with(b"CE150-PLANTED-CRASH") {
        panic!("planted failure (negative control)");
    }
    if data.starts_with(b"CE150-PLANTED-TIMEOUT") {
        // Longer than the control's -timeout; the watchdog ends the process first.
        std::thread::sleep(Duration::from_secs(60));
    }
    if data.starts_with(b"CE150-PLANTED-OOM") {
        // 512 MiB, touched, held past the control's -rss_limit_mb until libFuzzer's RSS thread
        // (checked every second) ends the process.
        let v = std::hint::black_box(vec![1u8; 512 << 20]);
        std::thread::sleep(Duration::from_secs(60));
        drop(v);
    }
}
