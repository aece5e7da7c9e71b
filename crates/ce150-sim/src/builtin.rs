//! The built-in scenarios.

use crate::scenario::{Deviation, Disturbance, Program, Scenario, Sensor};

use ce150_core::DEG;

/// Gust amplitude of `paper-sim`, rad/s² on each component and axis. The paper's 10 is read
/// as rad/s² by model.md; on the azimuth that is a_ψ·10 = 0.044 N·m at 0.5 rad/s, 70 % of the
/// tail rotor's full torque (0.062 N·m), leaving almost nothing to track with. 2 rad/s² is the
/// largest round value at which the actuator-aware design keeps both axes off their limits.
pub const PAPER_SIM_GUST: f64 = 2.0;

/// Names of the built-in scenarios, in listing order.
pub const NAMES: [&str; 6] = [
    "nominal",
    "paper-sim",
    "paper-sim-strong",
    "rig",
    "ident-excitation",
    "ident-statics",
];

/// Elevation levels of `ident-excitation`, deg, one every 2 s: a multilevel pseudo-random
/// sequence over the operating range (every level, both signs, steps of every size).
pub const EXCITATION_ELEVATION: [f64; 30] = [
    0.0, 15.0, -10.0, 30.0, 5.0, -25.0, 20.0, 35.0, -5.0, 10.0, -20.0, 25.0, 0.0, 30.0, -15.0,
    15.0, -30.0, 5.0, 25.0, -10.0, 20.0, -5.0, 35.0, 0.0, 10.0, -25.0, 30.0, 15.0, -15.0, 0.0,
];

/// Azimuth levels of `ident-excitation`, deg, one every 3 s.
pub const EXCITATION_AZIMUTH: [f64; 20] = [
    0.0, 40.0, -30.0, 80.0, 10.0, -60.0, 60.0, -20.0, 100.0, 30.0, -80.0, 20.0, -40.0, 70.0, -10.0,
    50.0, -90.0, 0.0, 45.0, -45.0,
];

/// Elevations of the static holds of `ident-statics`, deg, 8 s each.
pub const STATIC_ELEVATIONS: [f64; 6] = [-30.0, -15.0, 0.0, 15.0, 30.0, 40.0];

/// The 4096-count encoders and 0.02° of noise the rig stand-ins assume.
fn rig_sensor(seed: u64) -> Sensor {
    Sensor {
        quantization: 2.0 * std::f64::consts::PI / 4096.0,
        noise_std: 0.02 * DEG,
        seed,
    }
}

fn every(period: f64, levels: &[f64]) -> Program {
    let steps: Vec<(f64, f64)> = levels
        .iter()
        .enumerate()
        .map(|(i, &v)| (i as f64 * period, v))
        .collect();
    program(&steps)
}

fn program(steps: &[(f64, f64)]) -> Program {
    let rad: Vec<(f64, f64)> = steps.iter().map(|&(t, v)| (t, v * DEG)).collect();
    Program::steps(&rad)
}

fn base(name: &str, description: &str, duration: f64) -> Scenario {
    Scenario::new(name, description, duration)
}

/// The built-in scenario `name`, if there is one.
pub fn builtin(name: &str) -> Option<Scenario> {
    let whole_range = [
        program(&[
            (0.0, 0.0),
            (1.0, 40.0),
            (13.0, -40.0),
            (25.0, 30.0),
            (37.0, -20.0),
            (49.0, 0.0),
        ]),
        program(&[
            (0.0, 0.0),
            (1.0, 120.0),
            (13.0, -120.0),
            (25.0, 60.0),
            (37.0, -60.0),
            (49.0, 0.0),
        ]),
    ];
    let gust = |a: f64| vec![Disturbance::Gust { low: a, high: a }];
    let sc = match name {
        "nominal" => Scenario {
            reference: [
                program(&[
                    (0.0, 0.0),
                    (1.0, 20.0),
                    (13.0, -25.0),
                    (25.0, 38.0),
                    (37.0, -35.0),
                    (49.0, 0.0),
                ]),
                program(&[
                    (0.0, 0.0),
                    (1.0, 60.0),
                    (13.0, -40.0),
                    (25.0, 100.0),
                    (37.0, -100.0),
                    (49.0, 0.0),
                ]),
            ],
            ..base(
                "nominal",
                "smoothed steps over both ranges, exact model, no disturbance",
                61.0,
            )
        },
        "paper-sim" => Scenario {
            reference: whole_range,
            disturbance: [gust(PAPER_SIM_GUST), gust(PAPER_SIM_GUST)],
            deviation: Deviation::uniform(0.3, 1),
            ..base(
                "paper-sim",
                "paper Fig. 5-6: simultaneous steps over the whole range, gusts 2 sin(0.5t) + 2 sin(50t) rad/s², ±30 % parameters",
                61.0,
            )
        },
        "paper-sim-strong" => Scenario {
            reference: whole_range,
            disturbance: [gust(10.0), gust(10.0)],
            deviation: Deviation::uniform(0.3, 1),
            ..base(
                "paper-sim-strong",
                "paper-sim with the paper's gust amplitude 10 rad/s² (beyond the tail rotor's authority)",
                61.0,
            )
        },
        "rig" => Scenario {
            reference: [
                program(&[
                    (0.0, 0.0),
                    (1.0, 20.0),
                    (13.0, 40.0),
                    (25.0, 10.0),
                    (37.0, 30.0),
                    (49.0, 0.0),
                ]),
                program(&[
                    (0.0, 0.0),
                    (1.0, 90.0),
                    (13.0, -90.0),
                    (25.0, 45.0),
                    (37.0, -45.0),
                    (49.0, 0.0),
                ]),
            ],
            deviation: Deviation::uniform(0.1, 2),
            coulomb: [5e-4, 5e-4],
            // 4096-count encoders and 0.02° of noise: a stand-in, the rig's figures are unpublished.
            sensor: Sensor {
                quantization: 2.0 * std::f64::consts::PI / 4096.0,
                noise_std: 0.02 * DEG,
                seed: 3,
            },
            delay: true,
            ..base(
                "rig",
                "stand-in for the paper's experiments (Fig. 7-9): quantisation, noise, Coulomb friction, delay, ±10 % parameters",
                61.0,
            )
        },
        "ident-excitation" => Scenario {
            reference: [
                every(2.0, &EXCITATION_ELEVATION),
                every(3.0, &EXCITATION_AZIMUTH),
            ],
            sensor: rig_sensor(5),
            ..base(
                "ident-excitation",
                "identification data: closed loop over the operating range, pseudo-random multilevel steps on both references (record on the rig, then `identify`)",
                60.0,
            )
        },
        "ident-statics" => Scenario {
            reference: [every(8.0, &STATIC_ELEVATIONS), Program::constant(0.0)],
            sensor: rig_sensor(6),
            ..base(
                "ident-statics",
                "identification data: static holds at six elevations for the gravity torque and the main motor's static characteristic",
                48.0,
            )
        },
        _ => return None,
    };
    Some(sc)
}
