//! Arbitrary bytes as a preset, a scalar type and a sequence of (ψ, φ, ψ_ref, φ_ref) samples (any
//! f64 bit pattern): the step must not panic, every command must be finite and in ±1 MU, and a
//! non-finite reading must be flagged as a fault in every scalar. The head byte's top bit gives
//! the presets with an extended-state observer its rate state (no preset has it).
#![no_main]

use ce150_core::{
    Controller, ControllerConfig, DobSmcConfig, I8F24, LawConfig, Params, Preset, Scalar,
};
use libfuzzer_sys::fuzz_target;

#[cfg(feature = "planted-failure")]
mod planted;

fn run<S: Scalar>(p: Preset, rate: bool, data: &[u8]) {
    let mut cfg = ControllerConfig::preset(p, &Params::default());
    for a in [&mut cfg.elevation, &mut cfg.azimuth] {
        if let (LawConfig::DobSmc(DobSmcConfig { eso: Some(e), .. }), true) = (&mut a.law, rate) {
            e.rate_bandwidth = 3.0;
        }
    }
    let ctl = Controller::<S>::new(&cfg, 1e-3).expect("presets are valid");
    let mut s = ctl.init([S::ZERO; 2], [S::ZERO; 2]);
    for chunk in data.chunks_exact(32) {
        let v: [f64; 4] = core::array::from_fn(|i| {
            f64::from_le_bytes(chunk[8 * i..8 * i + 8].try_into().expect("8 bytes"))
        });
        // The f64 entry checks the raw readings before the conversion to `S` (a fixed-point NaN
        // would otherwise read as 0 rad): a non-finite one must be flagged.
        let out = ctl.step_f64(&mut s, [v[0], v[1]], [v[2], v[3]]);
        if !(v[0].is_finite() && v[1].is_finite()) {
            assert!(out.fault, "{p:?}: non-finite reading {v:?} not flagged");
        }
        for u in out.u {
            let u = u.to_f64();
            assert!(
                u.is_finite() && u.abs() <= 1.0,
                "{p:?}: u = {u} after {v:?}"
            );
        }
    }
}

fuzz_target!(|data: &[u8]| {
    #[cfg(feature = "planted-failure")]
    planted::trigger(data);
    let Some((&head, rest)) = data.split_first() else {
        return;
    };
    let rate = head & 0x80 != 0;
    let head = usize::from(head & 0x7F);
    let p = Preset::ALL[head % Preset::ALL.len()];
    match (head / Preset::ALL.len()) % 3 {
        0 => run::<f64>(p, rate, rest),
        1 => run::<f32>(p, rate, rest),
        _ => run::<I8F24>(p, rate, rest),
    }
});
