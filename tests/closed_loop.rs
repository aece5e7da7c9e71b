//! Closed loop on the nominal plant: every preset over a program of smoothed steps spanning
//! both ranges (ce150-sim's `nominal`), with bounds measured on this implementation (see each constant).
//!
//! Findings these tests pin down (docs/results.md, "Findings"):
//! - The paper's design (and its α = 1 baseline) limit-cycles in elevation on this model even
//!   without disturbances, because the motors' double lag (T₁ = 0.3 s) lies outside the nominal
//!   double integrator; with T₁ ≤ 30 ms the same controller settles.
//! - A fixed-gain PID cannot stabilise the elevation over its range (linear analysis: the
//!   gravity stiffness changes sign at the horizontal); the preset is stable below ~+15°.
//! - The actuator-aware DOB-SMC tracks every step with < 3 % overshoot and steady-state errors of
//!   thousandths of a degree.

mod common;

use ce150_core::{ControllerConfig, Params, Preset};
use common::*;

#[test]
fn actuator_aware_tracks_every_step() {
    let tr = run_preset(Preset::ActuatorAware);
    // Measured: elevation os 2.5 %, ts 4.46 s, sse 0.0008°/0.0022°; azimuth os 1.8 %,
    // ts 3.37 s, sse 0.0006°/0.0026°. Bounds: ~1.5× the overshoot, +0.5–1 s, ~5× the errors.
    for (axis, os, ts, sse, sse_max) in [(0, 0.04, 5.0, 0.005, 0.01), (1, 0.03, 4.5, 0.005, 0.015)]
    {
        for (k, m) in step_metrics(&tr, axis).iter().enumerate() {
            assert!(m.overshoot <= os, "axis {axis} step {k}: overshoot {m:?}");
            assert!(m.settling <= ts, "axis {axis} step {k}: settling {m:?}");
            assert!(m.sse_mean <= sse * DEG, "axis {axis} step {k}: sse {m:?}");
            assert!(
                m.sse_max <= sse_max * DEG,
                "axis {axis} step {k}: sse max {m:?}"
            );
        }
    }
    // Commands stay inside the limits.
    assert!(tr.u.iter().flatten().all(|u| u.abs() <= 1.0));
}

#[test]
fn paper_and_dob_limit_cycle_in_elevation_on_the_nominal_plant() {
    for p in [Preset::Paper, Preset::Dob] {
        let tr = run_preset(p);
        let e = worst(&step_metrics(&tr, 0));
        let a = worst(&step_metrics(&tr, 1));
        // Measured (paper / dob): elevation steady-state max |e| 45° / 45° (stop to stop), mean
        // 22.2° / 22.4°; azimuth max 7.7° / 7.1°.
        assert!(
            e.sse_max > 5.0 * DEG,
            "{}: elevation settled ({e:?}): the finding changed",
            p.name()
        );
        assert!(e.sse_max <= 45.5 * DEG, "{}: {e:?}", p.name());
        assert!(a.sse_max <= 10.0 * DEG, "{}: azimuth {a:?}", p.name());
    }
}

/// Peak-to-peak ψ over the last 20 s of 40 s at a constant reference (10°, 30°), from hover.
fn limit_cycle_amplitude(preset: Preset, motor_scale: f64) -> f64 {
    let nominal = Params::default();
    let plant_params = Params {
        t1: nominal.t1 * motor_scale,
        t2: nominal.t2 * motor_scale,
        ..nominal
    };
    let cfg = ControllerConfig::preset(preset, &nominal);
    let (lp, mut s) = hover_loop::<f64>(plant_params, &cfg);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..40_000 {
        lp.step(&mut s, [10.0 * DEG, 30.0 * DEG], |q| q, |_| [0.0, 0.0]);
        if k >= 20_000 {
            lo = lo.min(s.plant[0]);
            hi = hi.max(s.plant[0]);
        }
    }
    hi - lo
}

#[test]
fn the_motor_lag_is_what_breaks_the_paper_design() {
    // Measured peak-to-peak ψ (paper / dob): T₁ = 0.3 s: 77° / 90°; 0.1 s: 5.8° / 0.000°;
    // 0.03 s: 0.54° / 0.001°. The same controllers, only the plant's motors faster.
    for p in [Preset::Paper, Preset::Dob] {
        assert!(limit_cycle_amplitude(p, 1.0) > 30.0 * DEG, "{}", p.name());
        assert!(limit_cycle_amplitude(p, 0.1) < 1.0 * DEG, "{}", p.name());
    }
    assert!(limit_cycle_amplitude(Preset::ActuatorAware, 1.0) < 0.01 * DEG);
}

#[test]
fn pid_baseline() {
    let tr = run_preset(Preset::Pid);
    // Azimuth, measured: os 9.0 %, ts 5.89 s, sse max 1.22°.
    let a = worst(&step_metrics(&tr, 1));
    assert!(
        a.overshoot <= 0.12 && a.settling <= 7.0 && a.sse_max <= 1.5 * DEG,
        "{a:?}"
    );
    // Elevation: unstable above ~+15° (it rides the upper stop when asked for +20°), and the
    // error stays bounded by the stops.
    // Step 0 is the initial hold at 0°, step 1 the one to +20°.
    let e = step_metrics(&tr, 0);
    assert!(
        e[1].sse_mean > 20.0 * DEG,
        "PID elevation held +20°: the finding changed {:?}",
        e[1]
    );
    assert!(e.iter().all(|m| m.sse_max <= 45.5 * DEG));
}

#[test]
fn actuator_aware_is_strictly_better_than_paper() {
    let aa = run_preset(Preset::ActuatorAware);
    let pa = run_preset(Preset::Paper);
    for axis in 0..2 {
        let (a, p) = (
            worst(&step_metrics(&aa, axis)),
            worst(&step_metrics(&pa, axis)),
        );
        assert!(a.overshoot < p.overshoot, "axis {axis}: {a:?} vs {p:?}");
        assert!(a.settling < p.settling, "axis {axis}");
        assert!(
            a.sse_mean < p.sse_mean && a.sse_max < p.sse_max,
            "axis {axis}"
        );
        let iae = |tr: &Trace| {
            (0..tr.t.len())
                .map(|i| (tr.q[axis][i] - tr.r[axis][i]).abs())
                .sum::<f64>()
        };
        assert!(iae(&aa) < iae(&pa), "axis {axis}");
    }
}

#[test]
fn f32_controller_tracks_like_f64() {
    // The same loop with the controller stepping in f32 (plant in f64).
    let nominal = Params::default();
    let cfg = ControllerConfig::preset(Preset::ActuatorAware, &nominal);
    let (lp, mut s) = hover_loop::<f32>(nominal, &cfg);
    let dt = lp.dt();
    let mut max_e = [0.0f64; 2];
    for k in 0..30_000 {
        let t = k as f64 * dt;
        lp.step(&mut s, reference_at(t), |q| q, |_| [0.0, 0.0]);
        if (10.0..13.0).contains(&t) || (22.0..25.0).contains(&t) {
            for i in 0..2 {
                max_e[i] = max_e[i].max((s.plant[2 * i] - reference_at(t)[i]).abs());
            }
        }
    }
    assert!(max_e[0] < 0.02 * DEG && max_e[1] < 0.02 * DEG, "{max_e:?}");
}
