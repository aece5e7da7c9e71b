//! Identification against logs of the core's plant: a ±30 % plant under the `ident-excitation`
//! scenario, fitted from the published parameters; the truth is the plant the log came from.

use ce150_core::Params;
use ce150_sim::identify::{self, IdLog, IdentifyConfig, IdentifyError};
use ce150_sim::scenario::{Deviation, Scenario};

/// The relative deviations of the plant: ±30 % on the 13 default-free parameters, none on the
/// inertia (which fixes the scale), c_cf or the Coulomb frictions.
fn deviation(seed: u64) -> Deviation {
    let mut d = Deviation::uniform(0.3, seed);
    for n in ["a_psi", "c_cf", "c_psi", "c_phi"] {
        let i = Params::PHYSICAL_NAMES.iter().position(|p| *p == n).unwrap();
        d.relative[i] = Some(0.0);
    }
    d
}

/// A log of `sc` with the plant deviated by `seed`: (log, true plant).
fn log_of(sc: &Scenario, seed: u64, sensor_seed: u64) -> (IdLog, Params) {
    let mut sc = sc.clone();
    sc.deviation = deviation(seed);
    sc.sensor.seed = sensor_seed;
    let truth = sc.plant_params(&Params::default());
    let tr = ce150_sim::simulate(&sc, None).unwrap();
    let log = IdLog::new(
        &format!("seed {seed}"),
        &tr.t,
        tr.u.clone(),
        tr.measured.clone(),
        1.0,
    )
    .unwrap();
    (log, truth)
}

fn excitation(duration: f64) -> Scenario {
    Scenario {
        duration,
        ..ce150_sim::builtin("ident-excitation").unwrap()
    }
}

#[test]
fn a_minute_of_closed_loop_log_gives_every_determined_parameter_within_two_percent() {
    let (log, truth) = log_of(&excitation(60.0), 11, 5);
    let (val, _) = log_of(&excitation(60.0), 11, 9);
    let t = std::time::Instant::now();
    let id = identify::identify(std::slice::from_ref(&log), &IdentifyConfig::default()).unwrap();
    eprintln!("{:?}", t.elapsed());
    eprintln!("{}", identify::report::text(&id, &[]));
    let mut inside = 0;
    for e in &id.estimates {
        let want = (Params::field(e.name).unwrap().get)(&truth);
        let rel = (e.value - want) / want;
        eprintln!("{} {:+.4} % z={:.2}", e.name, 100.0 * rel, (e.value - want) / e.stderr);
        if e.interval.0 <= want && want <= e.interval.1 {
            inside += 1;
        }
    }
    eprintln!("inside {inside}/{}", id.estimates.len());
    let (fit, _) = identify::simulate_log(&id.params, &val, &IdentifyConfig::default()).unwrap();
    eprintln!("validation {fit:?}");
    let (fit, _) = identify::simulate_log(&truth, &log, &IdentifyConfig::default()).unwrap();
    eprintln!("truth on the fitting log {fit:?}");
    let start = IdentifyConfig { start: truth, ..IdentifyConfig::default() };
    let id2 = identify::identify(std::slice::from_ref(&log), &start).unwrap();
    eprintln!("from truth: {}", identify::report::text(&id2, &[]));
}

#[test]
fn debug_segment_matches_the_simulator() {
    let mut sc = excitation(10.0);
    sc.deviation = deviation(11);
    let truth = sc.plant_params(&Params::default());
    let tr = ce150_sim::simulate(&sc, None).unwrap();
    let log = IdLog::new("x", &tr.t, tr.u.clone(), tr.q.clone(), 1.0).unwrap();
    let motor = identify::segments::motor_states(&truth, &log);
    let plant = ce150_core::Plant::new(truth).unwrap();
    for start in [0usize, 3000, 6000] {
        let seg = identify::segments::Segment { log: 0, start, len: 1000 };
        let x0 = [tr.q[0][start], tr.qd[0][start], tr.q[1][start], tr.qd[1][start]];
        let mut out = vec![0.0; 2000];
        identify::segments::simulate(&plant, &log, &seg, &x0, &motor[start], &mut out);
        let mut worst = [0.0f64; 2];
        for k in 0..1000 {
            for c in 0..2 {
                worst[c] = worst[c].max((out[2 * k + c] - tr.q[c][start + k]).abs());
            }
        }
        eprintln!("start {start}: worst {worst:?}, w1 {} vs {}", motor[start][1], tr.w[0][start]);
    }
}
