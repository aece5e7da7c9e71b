//! The plant against model.md's sanity figures, RK4's convergence order, the stops and totality.

use ce150_core::plant::{PHI, PHI_DOT, PSI, PSI_DOT, W1, X1};
use ce150_core::{DEG, Params, Plant, PlantState};
use nalgebra::Matrix2;

#[test]
fn trim_holds_the_horizontal_at_rest() {
    let p = Params::default();
    let (u1, u2) = p.trim(0.0);
    assert!(
        (u1 - 0.561).abs() < 5e-4,
        "trim u1 = {u1}, model.md says 0.561"
    );
    let plant = Plant::<f64>::new(p).unwrap();
    let mut x = plant.trimmed_state(0.0, 0.0);
    for _ in 0..20_000 {
        plant.step(&mut x, [u1, u2], [0.0, 0.0], 1e-3);
    }
    assert!(
        x[PSI].abs() < 1e-9 && x[PSI_DOT].abs() < 1e-9,
        "ψ drifted to {}",
        x[PSI]
    );
    assert!(
        x[PHI].abs() < 1e-9,
        "φ drifted to {} (reaction torque not balanced)",
        x[PHI]
    );
    // A slightly lower command lets the body fall: the trim is the balance, not an artefact.
    let mut y = plant.trimmed_state(0.0, 0.0);
    for _ in 0..1000 {
        plant.step(&mut y, [u1 - 0.01, u2], [0.0, 0.0], 1e-3);
    }
    assert!(y[PSI] < -1e-3);
}

/// Eigenvalues of the 2×2 (ψ, ψ̇) block of the plant's Jacobian, found by central differences
/// of `derivatives` at rest at ψ with the rotor at trim (the body's poles, motors held).
fn body_poles(psi: f64) -> [(f64, f64); 2] {
    let p = Params::default();
    let plant = Plant::<f64>::new(p).unwrap();
    let x0 = plant.trimmed_state(psi, 0.0);
    let (u1, u2) = p.trim(psi);
    let h = 1e-6;
    let mut j = Matrix2::zeros();
    for (col, idx) in [PSI, PSI_DOT].into_iter().enumerate() {
        let (mut a, mut b): (PlantState<f64>, PlantState<f64>) = (x0, x0);
        a[idx] += h;
        b[idx] -= h;
        let da = plant.derivatives(&a, [u1, u2], [0.0, 0.0]);
        let db = plant.derivatives(&b, [u1, u2], [0.0, 0.0]);
        j[(0, col)] = (da[PSI] - db[PSI]) / (2.0 * h);
        j[(1, col)] = (da[PSI_DOT] - db[PSI_DOT]) / (2.0 * h);
    }
    let (tr, det) = (j.trace(), j.determinant());
    let disc = tr * tr / 4.0 - det;
    if disc >= 0.0 {
        [(tr / 2.0 + disc.sqrt(), 0.0), (tr / 2.0 - disc.sqrt(), 0.0)]
    } else {
        [(tr / 2.0, (-disc).sqrt()), (tr / 2.0, -(-disc).sqrt())]
    }
}

#[test]
fn linearised_elevation_poles_match_model_md() {
    // ψ = +30°: a real unstable pole near +1.9 s⁻¹.
    let up = body_poles(30.0 * DEG);
    assert_eq!(up[0].1, 0.0);
    assert!(
        (up[0].0 - 1.9).abs() / 1.9 < 0.02,
        "unstable pole {:?}",
        up[0]
    );
    // ψ = −30°: a lightly damped stable pair near −0.21 ± 2.08j s⁻¹.
    let down = body_poles(-30.0 * DEG);
    let (re, im) = down[0];
    assert!((re - (-0.21)).abs() / 0.21 < 0.02, "real part {re}");
    assert!((im.abs() - 2.08).abs() / 2.08 < 0.02, "imaginary part {im}");
}

#[test]
fn full_thrust_is_2_99_times_gravity() {
    let p = Params::default();
    let r = p.main_propeller().torque(1.0) / p.mgl;
    assert!((r - 2.99).abs() < 0.01, "{r}");
}

/// A smooth trajectory (no stops, rotor speed away from 0, no Coulomb friction) from t = 0 to 2 s.
fn integrate(dt: f64) -> PlantState<f64> {
    let plant = Plant::<f64>::new(Params::default()).unwrap();
    let mut x = plant.trimmed_state(0.1, 0.0);
    x[PHI_DOT] = 0.5;
    x[X1] = 0.5;
    x[W1] = 0.45;
    let n = (2.0 / dt).round() as usize;
    for k in 0..n {
        let t0 = k as f64 * dt;
        plant.step_with(&mut x, [0.62, 0.2], t0, dt, |t| {
            [0.5 * (3.0 * t).sin(), 0.2 * t.cos()]
        });
    }
    x
}

#[test]
fn rk4_is_fourth_order() {
    let reference = integrate(1e-4);
    let err = |dt| (integrate(dt) - reference).norm();
    let (e1, e2, e3) = (err(0.02), err(0.01), err(0.005));
    for (a, b) in [(e1, e2), (e2, e3)] {
        let ratio = a / b;
        assert!(
            (ratio - 16.0).abs() <= 3.0,
            "error ratio {ratio} (errors {a:e}, {b:e})"
        );
    }
}

#[test]
fn stops_are_inelastic_and_the_body_rests_on_the_lower_one() {
    let p = Params::default();
    let plant = Plant::<f64>::new(p).unwrap();
    // Motors off: the body falls onto the lower stop and stays there, at rest.
    let mut x = plant.trimmed_state(0.0, 0.0);
    for _ in 0..5000 {
        plant.step(&mut x, [0.0, 0.0], [0.0, 0.0], 1e-3);
    }
    assert_eq!(x[PSI], p.psi_min);
    assert!(x[PSI_DOT] >= 0.0 && x[PSI_DOT] < 1e-12);
    // Full thrust: it rises onto the upper stop and does not bounce off.
    for _ in 0..5000 {
        plant.step(&mut x, [1.0, 0.0], [0.0, 0.0], 1e-3);
    }
    assert_eq!(x[PSI], p.psi_max);
    assert_eq!(x[PSI_DOT], 0.0);
    // The azimuth stop, driven by the tail rotor.
    for _ in 0..20_000 {
        plant.step(&mut x, [0.5, 1.0], [0.0, 0.0], 1e-3);
    }
    assert_eq!(x[PHI], p.phi_max);
}

#[test]
fn step_is_total() {
    let plant = Plant::<f32>::new(Params::default()).unwrap();
    let mut x = plant.trimmed_state(0.0, 0.0);
    let bad = [f32::NAN, f32::INFINITY, -f32::INFINITY, 1e30, -1e30];
    for (i, &v) in bad.iter().enumerate() {
        let applied = plant.step(&mut x, [v, 0.3], [v, -v], 1e-3);
        assert!(
            applied.u.iter().all(|u| u.is_finite() && u.abs() <= 1.0),
            "case {i}"
        );
        plant.step(&mut x, [0.5, 0.0], [0.0, 0.0], v);
        assert!(x.iter().all(|s| s.is_finite()), "case {i}: {x:?}");
    }
    assert!(x[PSI] >= -45.0 * DEG as f32 - 1e-6 && x[PSI] <= 45.0 * DEG as f32 + 1e-6);
}
