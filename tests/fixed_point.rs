//! The fixed-point controller (`I8F24`) against the f64 one: commands on the same inputs, and
//! whole closed loops (plant in f64) on `nominal` and `paper-sim`.

use ce150_core::{Controller, ControllerConfig, I8F24, Params, Preset, Scalar};
use ce150_sim::metrics::{self, AxisMetrics};
use ce150_sim::simulate::{controller_config, simulate_in};

fn metrics_of<S: Scalar>(name: &str, preset: Preset) -> [AxisMetrics; 2] {
    let sc = ce150_sim::builtin(name).unwrap();
    let cfg = controller_config(&sc, Some(preset)).unwrap();
    let tr = simulate_in::<S>(&sc, &Params::default(), &cfg, None).unwrap();
    [0, 1].map(|a| metrics::axis(&tr, &sc.reference[a], a, sc.dt, sc.duration))
}

/// Largest |u_fixed − u_f64| when both controllers see the measurements and references of the
/// f64 closed loop on `name`.
fn command_error(name: &str, preset: Preset) -> f64 {
    let sc = ce150_sim::builtin(name).unwrap();
    let tr = ce150_sim::simulate(&sc, Some(preset)).unwrap();
    let cfg = ControllerConfig::preset(preset, &Params::default());
    let (a, b) = (
        Controller::<f64>::new(&cfg, sc.dt).unwrap(),
        Controller::<I8F24>::new(&cfg, sc.dt).unwrap(),
    );
    let (q0, u0) = ([tr.q[0][0], tr.q[1][0]], Params::default().trim(0.0));
    let mut sa = a.init(q0, [u0.0, u0.1]);
    let f = I8F24::from_f64;
    let mut sb = b.init([f(q0[0]), f(q0[1])], [f(u0.0), f(u0.1)]);
    let mut worst: f64 = 0.0;
    for k in 0..tr.len() {
        let (y, r) = (
            [tr.measured[0][k], tr.measured[1][k]],
            [tr.r[0][k], tr.r[1][k]],
        );
        let ua = a.step(&mut sa, y, r).u;
        let ub = b.step(&mut sb, [f(y[0]), f(y[1])], [f(r[0]), f(r[1])]).u;
        for i in 0..2 {
            worst = worst.max((ua[i] - ub[i].to_f64()).abs());
        }
    }
    worst
}

/// Bound on |u_fixed − u_f64| on the same inputs: 10⁻³ MU, 0.1 % of full scale (measured
/// with the actuator-aware preset 3.6·10⁻⁴ on `nominal` and 5.5·10⁻⁴ on `paper-sim`, largest
/// where σ ≈ 0 and |σ|^½ magnifies rounding; `dob` and `pid` stay below 2·10⁻⁴).
const COMMAND_BOUND: f64 = 1e-3;

/// The presets whose laws are continuous in σ. The paper's sign law is not: where σ is within
/// rounding of 0 the two arithmetics may pick opposite signs, so its commands differ by the
/// switching amplitude at those samples, and it is compared on its closed loop's IAE instead.
const CONTINUOUS: [Preset; 3] = [Preset::ActuatorAware, Preset::Dob, Preset::Pid];

#[test]
fn fixed_point_commands_stay_within_the_stated_bound_of_f64() {
    for preset in CONTINUOUS {
        for name in ["nominal", "paper-sim"] {
            let e = command_error(name, preset);
            eprintln!("{} {name}: max |Δu| = {e:e} MU", preset.name());
            assert!(e < COMMAND_BOUND, "{} {name}: {e}", preset.name());
        }
    }
}

/// The sign law limit-cycles, and the cycle's phase is as sensitive as the sign itself; the
/// integral of its error is not.
#[test]
fn fixed_point_sign_law_closed_loops_have_the_f64_iae_within_5_percent() {
    for name in ["nominal", "paper-sim"] {
        let (a, b) = (
            metrics_of::<f64>(name, Preset::Paper),
            metrics_of::<I8F24>(name, Preset::Paper),
        );
        for axis in 0..2 {
            let rel = (a[axis].iae - b[axis].iae).abs() / a[axis].iae;
            eprintln!("paper {name} axis {axis} iae: {:.3} %", 100.0 * rel);
            assert!(
                rel < 0.05,
                "paper {name} axis {axis}: {} vs {}",
                a[axis].iae,
                b[axis].iae
            );
        }
    }
}

#[test]
fn fixed_point_closed_loops_are_within_5_percent_of_f64() {
    for (preset, name) in CONTINUOUS
        .iter()
        .flat_map(|p| ["nominal", "paper-sim"].map(|n| (*p, n)))
    {
        let (a, b) = (
            metrics_of::<f64>(name, preset),
            metrics_of::<I8F24>(name, preset),
        );
        for axis in 0..2 {
            let (x, y) = (&a[axis], &b[axis]);
            for (what, p, q) in [
                ("iae", x.iae, y.iae),
                ("ise", x.ise, y.ise),
                ("overshoot", x.overshoot, y.overshoot),
                ("settling", x.settling, y.settling),
                ("sse_mean", x.sse_mean, y.sse_mean),
                ("sse_max", x.sse_max, y.sse_max),
                ("total_variation", x.total_variation, y.total_variation),
            ] {
                let rel = (p - q).abs() / p.abs().max(1e-12);
                let n = preset.name();
                eprintln!(
                    "{n} {name} axis {axis} {what}: f64 {p:.6e} fixed {q:.6e} ({:.3} %)",
                    100.0 * rel
                );
                // Steady-state errors of the nominal run are ~1e-5 rad, where the finite-time law
                // (|σ|^½, infinite gain at σ = 0) amplifies any rounding: there a floor of
                // 1e-5 rad (1/150 of a 4096-count encoder step) applies instead.
                let floor = if what.starts_with("sse") { 1e-5 } else { 0.0 };
                assert!(
                    rel < 0.05 || (p - q).abs() < floor,
                    "{n} {name} axis {axis} {what}: {p} vs {q}"
                );
            }
        }
    }
}
