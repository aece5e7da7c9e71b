//! Arbitrary text as a scenario file: parsing returns a scenario or a one-line error naming the
//! file, free of control characters, never panics; a parsed scenario validates and (kept short)
//! runs.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[cfg(feature = "planted-failure")]
mod planted;

fuzz_target!(|data: &[u8]| {
    #[cfg(feature = "planted-failure")]
    planted::trigger(data);
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match ce150_sim::file::parse(text, "fuzz.toml", "fuzz") {
        Ok(mut sc) => {
            sc.validate(&ce150_core::Params::default())
                .expect("parse validates");
            sc.duration = sc.duration.min(0.05);
            let _ = ce150_sim::simulate(&sc, None);
        }
        Err(e) => {
            let line = e.to_string();
            // One line, and no control character a file could use to forge or hide log lines
            // (issue 20: a preset name with a TOML `\n` escape broke the line).
            assert!(
                line.starts_with("fuzz.toml") && !line.chars().any(char::is_control),
                "{line:?}"
            );
        }
    }
});
