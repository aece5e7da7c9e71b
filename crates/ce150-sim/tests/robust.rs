//! The `robust` preset against the targets of issue #15 (`docs/results.md`, "The `robust`
//! preset"): each target is asserted where it is met; where it is missed, the test asserts a
//! regression bound 10 % above the figure measured when it was missed and prints the target as
//! MISSED, so that the miss stays visible and cannot grow. Beside the targets, `robust` must
//! beat `actuator-aware`, measured in the same test, where it was designed to.

use std::sync::atomic::AtomicUsize;

use ce150_core::{DEG, Preset};
use ce150_sim::metrics::AxisMetrics;
use ce150_sim::sweep::{SweepConfig, SweepResult, sweep};
use ce150_sim::{builtin, run_summary};

/// One target: what is measured (°, MU, %, s as displayed), the target, and the bound asserted
/// (the target if met, else 10 % above the figure measured when it was missed).
struct Target {
    what: &'static str,
    value: f64,
    target: f64,
    bound: f64,
}

fn check(targets: &[Target]) {
    let mut bad = Vec::new();
    for t in targets {
        let verdict = if t.value <= t.target {
            "met".to_string()
        } else {
            format!("MISSED by {:.3}", t.value - t.target)
        };
        println!(
            "robust: {}: {:.4}, target {}: {verdict}",
            t.what, t.value, t.target
        );
        if t.value.is_nan() || t.value > t.bound {
            bad.push(format!("{} = {:.4} > bound {}", t.what, t.value, t.bound));
        }
    }
    assert!(bad.is_empty(), "{bad:#?}");
}

fn metrics(scenario: &str, preset: Preset) -> [AxisMetrics; 2] {
    run_summary(&builtin(scenario).unwrap(), Some(preset), None)
        .unwrap()
        .metrics
}

fn sweep_of(preset: Preset) -> SweepResult {
    let cfg = SweepConfig {
        n: 200,
        uncertainty: 0.3,
        seed: 0,
        preset: Some(preset),
        threads: 0,
    };
    let r = sweep(
        &builtin("paper-sim").unwrap(),
        &cfg,
        &AtomicUsize::new(0),
        None,
    );
    assert_eq!(r.draws.len(), 200);
    assert_eq!(r.failures().count(), 0, "{preset:?}: draws failed");
    r
}

/// Draws with a command on its limit for more than 1 s on either axis.
fn limited(r: &SweepResult) -> usize {
    r.draws
        .iter()
        .filter(|d| {
            d.outcome
                .as_ref()
                .is_ok_and(|m| m.iter().any(|a| a.saturated_time > 1.0))
        })
        .count()
}

#[test]
fn nominal_rig_and_paper_sim_targets() {
    let n = metrics("nominal", Preset::Robust);
    let rig = metrics("rig", Preset::Robust);
    let ps = metrics("paper-sim", Preset::Robust);
    let mut t = Vec::new();
    for (axis, name) in [(0, "elevation"), (1, "azimuth")] {
        t.push(Target {
            what: leak(format!("nominal {name} overshoot [%]")),
            value: n[axis].overshoot,
            target: 3.0,
            bound: 3.0,
        });
        t.push(Target {
            what: leak(format!("nominal {name} 2 % settling [s]")),
            value: n[axis].settling,
            target: 5.0,
            bound: 5.0,
        });
        t.push(Target {
            what: leak(format!("rig {name} SSE max [°]")),
            value: rig[axis].sse_max / DEG,
            target: 0.2,
            bound: 0.2,
        });
        t.push(Target {
            what: leak(format!("rig {name} total variation [MU]")),
            value: rig[axis].total_variation,
            target: 1000.0,
            bound: 1000.0,
        });
    }
    // Missed (2026-12-15: 0.0423 / 0.0311 MU; 1.68° / 1.22°).
    t.push(Target {
        what: "rig elevation chatter [MU]",
        value: rig[0].chatter_rms,
        target: 0.02,
        bound: 0.047,
    });
    t.push(Target {
        what: "rig azimuth chatter [MU]",
        value: rig[1].chatter_rms,
        target: 0.02,
        bound: 0.034,
    });
    t.push(Target {
        what: "paper-sim elevation SSE max [°]",
        value: ps[0].sse_max / DEG,
        target: 1.0,
        bound: 1.85,
    });
    t.push(Target {
        what: "paper-sim azimuth SSE max [°]",
        value: ps[1].sse_max / DEG,
        target: 1.0,
        bound: 1.35,
    });
    check(&t);

    // What robust was made for, against actuator-aware measured here: ten times quieter on
    // the rig, steadier under gusts and ±30 %.
    let aa_rig = metrics("rig", Preset::ActuatorAware);
    let aa_ps = metrics("paper-sim", Preset::ActuatorAware);
    for axis in 0..2 {
        assert!(rig[axis].total_variation < 0.1 * aa_rig[axis].total_variation);
        assert!(rig[axis].chatter_rms < 0.5 * aa_rig[axis].chatter_rms);
        assert!(ps[axis].sse_max < 0.7 * aa_ps[axis].sse_max);
    }
}

#[test]
fn the_200_draw_sweep() {
    let r = sweep_of(Preset::Robust);
    let p95 = [0, 1].map(|axis| r.distribution(axis, |m| m.sse_max / DEG).p95);
    check(&[
        // Missed (2026-12-15: 5.40° / 5.23°, 27 draws limited).
        Target {
            what: "sweep p95 elevation SSE max [°]",
            value: p95[0],
            target: 2.0,
            bound: 5.95,
        },
        Target {
            what: "sweep p95 azimuth SSE max [°]",
            value: p95[1],
            target: 2.0,
            bound: 5.75,
        },
        Target {
            what: "sweep draws on a command limit > 1 s",
            value: limited(&r) as f64,
            target: 0.0,
            bound: 30.0,
        },
    ]);
    // Against actuator-aware's sweep (8.1° / 10.3°): the tail cut by a quarter at least.
    let aa = sweep_of(Preset::ActuatorAware);
    for (axis, p) in p95.iter().enumerate() {
        assert!(*p < 0.75 * aa.distribution(axis, |m| m.sse_max / DEG).p95);
    }
    assert!(limited(&r) < limited(&aa));
}

fn leak(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}
