//! The disturbance observer against its analytic transfer function (35).

use ce150_core::{DisturbanceObserver, ObserverConfig};

/// Gain and phase (rad) of the estimate for a disturbance d = sin(ωt) on the exact double
/// integrator q̈ = a − d with a = 0, so q = sin(ωt)/ω², sampled every `dt`.
fn measured_response(cfg: &ObserverConfig, w: f64, dt: f64) -> (f64, f64) {
    let dob = DisturbanceObserver::<f64>::new(cfg, dt).unwrap();
    let q = |t: f64| (w * t).sin() / (w * w);
    let mut s = dob.rest_state(q(0.0));
    let period = 2.0 * std::f64::consts::PI / w;
    let settle = 30.0; // > 20 time constants of the observer's slower pole
    let n_settle = (settle / dt).round() as usize;
    let n_fit = (3.0 * period / dt).round() as usize;
    let (mut ss, mut sc, mut cc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for k in 0..n_settle + n_fit {
        let t = k as f64 * dt;
        let e = dob.step(&mut s, q(t), 0.0);
        if k >= n_settle {
            let (sn, cs) = (w * t).sin_cos();
            ss += sn * sn;
            sc += sn * cs;
            cc += cs * cs;
            ys += e.disturbance * sn;
            yc += e.disturbance * cs;
        }
    }
    // Least squares y ≈ A sin + B cos, then G = |A + jB|, phase = atan2(B, A).
    let det = ss * cc - sc * sc;
    let a = (ys * cc - yc * sc) / det;
    let b = (yc * ss - ys * sc) / det;
    ((a * a + b * b).sqrt(), b.atan2(a))
}

#[test]
fn sinusoidal_response_matches_l1_over_s2_l2s_l1() {
    for cfg in [
        ObserverConfig { l1: 0.6, l2: 1.7 },
        ObserverConfig { l1: 1.2, l2: 1.7 },
        ObserverConfig { l1: 25.0, l2: 10.0 },
    ] {
        for w in [0.1, 0.3, 1.0, 2.0, 5.0] {
            let (g, ph) = measured_response(&cfg, w, 1e-3);
            // H(jω) = l₁ / (l₁ − ω² + j l₂ ω)
            let (re, im) = (cfg.l1 - w * w, cfg.l2 * w);
            let g_ref = cfg.l1 / (re * re + im * im).sqrt();
            let ph_ref = -im.atan2(re);
            assert!(
                (g - g_ref).abs() / g_ref < 0.02,
                "{cfg:?} ω={w}: gain {g} vs {g_ref}"
            );
            let dph = (ph - ph_ref).to_degrees();
            assert!(dph.abs() < 2.0, "{cfg:?} ω={w}: phase error {dph}°");
        }
    }
}

#[test]
fn constant_disturbance_is_estimated_exactly() {
    // At rest at q = 0.3 rad under d = 2.5 rad/s², cancelled by a = 2.5 (q̈ = a − d = 0), the
    // observer started knowing nothing must converge to d and zero velocity exactly (the
    // discretisation keeps the continuous equilibrium), here to rounding.
    for cfg in [
        ObserverConfig { l1: 0.6, l2: 1.7 },
        ObserverConfig { l1: 25.0, l2: 10.0 },
    ] {
        let dob = DisturbanceObserver::<f64>::new(&cfg, 1e-3).unwrap();
        let (q, d) = (0.3, 2.5);
        let mut s = dob.rest_state(0.0);
        for _ in 0..60_000 {
            dob.step(&mut s, q, d);
        }
        let e = dob.estimate(&s, q);
        assert!(
            (e.disturbance - d).abs() < 1e-12,
            "{cfg:?}: estimate {}",
            e.disturbance
        );
        assert!(e.velocity.abs() < 1e-12, "{cfg:?}: velocity {}", e.velocity);
    }
}

#[test]
fn velocity_estimate_follows_a_ramp() {
    // q = v t with no disturbance and a = 0: the FOH discretisation is exact for a ramp, so
    // the velocity estimate converges to v and the disturbance estimate to 0.
    let dob = DisturbanceObserver::<f64>::new(&ObserverConfig { l1: 0.6, l2: 1.7 }, 1e-3).unwrap();
    let v = 0.8;
    let mut s = dob.rest_state(0.0);
    let mut last = None;
    for k in 0..80_000 {
        last = Some(dob.step(&mut s, v * k as f64 * 1e-3, 0.0));
    }
    let e = last.unwrap();
    assert!(
        (e.velocity - v).abs() < 1e-9 && e.disturbance.abs() < 1e-9,
        "{e:?}"
    );
}

#[test]
fn ill_conditioned_or_invalid_gains_are_rejected() {
    let ok = ObserverConfig { l1: 0.6, l2: 1.7 };
    assert!(DisturbanceObserver::<f32>::new(&ok, 1e-3).is_ok());
    for (cfg, dt) in [
        (
            ObserverConfig {
                l1: f64::NAN,
                l2: 1.7,
            },
            1e-3,
        ),
        (ObserverConfig { l1: 0.6, l2: -1.0 }, 1e-3),
        (ObserverConfig { l1: 1e8, l2: 1.7 }, 1e-3),
        (ObserverConfig { l1: 0.6, l2: 1e4 }, 1e-3),
        (ok, 0.0),
    ] {
        assert!(
            DisturbanceObserver::<f64>::new(&cfg, dt).is_err(),
            "{cfg:?} dt={dt}"
        );
    }
}
