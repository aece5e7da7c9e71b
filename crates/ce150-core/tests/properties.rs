//! Property tests: whatever the measurements and references (finite, huge, NaN, ±∞), every
//! controller output is finite and the command inside ±1 MU, in f64, f32 and fixed point, for
//! every preset; a non-finite measurement always sets the fault flag (in fixed point too: the
//! f64 step checks before converting); after bad samples the controller recovers by itself;
//! fixed-point arithmetic saturates instead of wrapping. `robust` also runs with the ESO's
//! rate state, which no preset has.

use ce150_core::{
    Controller, ControllerConfig, DobSmcConfig, I8F24, LawConfig, Params, Preset, Scalar,
};
use proptest::prelude::*;

/// A measurement or reference: mostly plausible, sometimes absurd.
fn sample() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -1.0f64..1.0,
        1 => -1e6f64..1e6,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(f64::MAX),
        1 => Just(-0.0),
    ]
}

/// A preset, and whether `robust` gets the ESO's rate state (3 rad/s on both axes).
fn preset() -> impl Strategy<Value = (Preset, bool)> {
    (prop::sample::select(Preset::ALL.to_vec()), any::<bool>())
}

fn config((p, rate): (Preset, bool)) -> ControllerConfig {
    let mut cfg = ControllerConfig::preset(p, &Params::default());
    for a in [&mut cfg.elevation, &mut cfg.azimuth] {
        // No let-chain: the core's MSRV (1.85) has none.
        if let (LawConfig::DobSmc(DobSmcConfig { eso: Some(e), .. }), true) = (&mut a.law, rate) {
            e.rate_bandwidth = 3.0;
        }
    }
    cfg
}

fn finite<S: Scalar>(x: S) -> bool {
    x.to_f64().is_finite()
}

fn check<S: Scalar>(p: (Preset, bool), samples: &[[f64; 4]]) -> Result<(), TestCaseError> {
    let cfg = config(p);
    let ctl = Controller::<S>::new(&cfg, 1e-3).unwrap();
    let c = S::from_f64;
    let mut s = ctl.init([S::ZERO; 2], [c(0.56), c(0.03)]);
    let step = |s: &mut _, v: &[f64; 4]| ctl.step_f64(s, [v[0], v[1]], [v[2], v[3]]);
    for v in samples {
        let out = step(&mut s, v);
        if !(v[0].is_finite() && v[1].is_finite()) {
            prop_assert!(
                out.fault,
                "{p:?} {v:?}: a non-finite measurement was accepted"
            );
        }
        for (i, a) in out.axes.iter().enumerate() {
            prop_assert!(
                finite(out.u[i]) && out.u[i].to_f64().abs() <= 1.0,
                "{p:?} {v:?} u {:?}",
                out.u
            );
            for x in [
                a.q_ref,
                a.qd_ref,
                a.qdd_ref,
                a.sigma,
                a.disturbance,
                a.velocity,
                a.acc_demand,
                a.acc_applied,
            ] {
                prop_assert!(finite(x), "{p:?} {v:?}: {a:?}");
            }
        }
    }
    // Good samples again: the fault clears and the loop is bounded and finite.
    let mut last = None;
    for _ in 0..200 {
        last = Some(step(&mut s, &[0.0, 0.0, 0.0, 0.0]));
    }
    let out = last.unwrap();
    prop_assert!(!out.fault, "{p:?}: fault did not clear");
    prop_assert!(out.u.iter().all(|u| finite(*u) && u.to_f64().abs() <= 1.0));
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn every_output_is_finite_and_bounded(
        p in preset(),
        samples in prop::collection::vec([sample(), sample(), sample(), sample()], 1..200),
    ) {
        check::<f64>(p, &samples)?;
        check::<f32>(p, &samples)?;
        check::<I8F24>(p, &samples)?;
    }

    #[test]
    fn fixed_point_arithmetic_saturates(a in any::<i32>(), b in any::<i32>()) {
        let (x, y) = (I8F24::from_raw(a), I8F24::from_raw(b));
        let clamp = |v: i64| v.clamp(i32::MIN as i64, i32::MAX as i64) as i32;
        prop_assert_eq!((x + y).to_raw(), clamp(a as i64 + b as i64));
        prop_assert_eq!((x - y).to_raw(), clamp(a as i64 - b as i64));
        let p = a as i64 * b as i64;
        let m = (p.unsigned_abs() + (1 << 23)) >> 24;
        let exact = if p < 0 { -(m as i128) } else { m as i128 };
        prop_assert_eq!((x * y).to_raw() as i128, exact.clamp(i32::MIN as i128, i32::MAX as i128));
        prop_assert_eq!((-x).to_raw(), clamp(-(a as i64)));
        let r = x.sqrt().to_raw() as i64;
        if a > 0 {
            let n = (a as i128) << 24;
            prop_assert!((r as i128) * (r as i128) <= n && ((r + 1) as i128) * ((r + 1) as i128) > n);
        } else {
            prop_assert_eq!(r, 0);
        }
    }
}
