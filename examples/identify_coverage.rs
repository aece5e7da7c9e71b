//! The identification's accuracy and coverage figures over 20 plants: each a ±30 % draw on the
//! 13 default-free parameters, a 60 s `ident-excitation` log (4096-count quantisation, 0.02°
//! noise), fitted from the published parameters and validated on the `nominal` scenario's steps
//! under the same sensor. Prints one row per seed and the totals.
//!
//!     cargo run --release --example identify_coverage [SEEDS [FIRST]]

use ce150_core::Params;
use ce150_sim::identify::{self, IdLog, IdentifyConfig};
use ce150_sim::scenario::{Deviation, Scenario};

fn deviation(seed: u64) -> Deviation {
    let mut d = Deviation::uniform(0.3, seed);
    for n in ["a_psi", "c_cf", "c_psi", "c_phi"] {
        let i = Params::PHYSICAL_NAMES.iter().position(|p| *p == n).unwrap();
        d.relative[i] = Some(0.0);
    }
    d
}

fn log_of(mut sc: Scenario, seed: u64, noise: u64) -> (IdLog, Params) {
    sc.deviation = deviation(seed);
    sc.sensor.seed = noise;
    let truth = sc.plant_params(&Params::default());
    let tr = ce150_sim::simulate(&sc, None).unwrap();
    let log = IdLog::new(&sc.name, &tr.t, tr.u.clone(), tr.measured.clone(), 1.0).unwrap();
    (log, truth)
}

fn main() {
    let seeds: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let first: u64 = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let excitation = ce150_sim::builtin("ident-excitation").unwrap();
    let mut validation = ce150_sim::builtin("nominal").unwrap();
    validation.sensor = excitation.sensor;
    let (mut inside, mut total, mut determined, mut within) = (0, 0, 0, 0);
    let mut worst_fit = f64::INFINITY;
    println!(
        "| seed | determined | within 2 % (5 % t_z, t_p) | truth in 95 % interval | worst error of a determined one | validation fit (elevation, azimuth) | time |"
    );
    println!("| ---: | ---: | ---: | ---: | --- | --- | ---: |");
    for seed in first..first + seeds {
        let (log, truth) = log_of(excitation.clone(), seed, 1000 + seed);
        let (val, _) = log_of(validation.clone(), seed, 2000 + seed);
        let t = std::time::Instant::now();
        let id =
            identify::identify(std::slice::from_ref(&log), &IdentifyConfig::default()).unwrap();
        let time = t.elapsed().as_secs_f64();
        let (fit, _) =
            identify::simulate_log(&id.params, &val, &IdentifyConfig::default()).unwrap();
        worst_fit = worst_fit.min(fit[0]).min(fit[1]);
        let (mut d, mut w, mut ins) = (0, 0, 0);
        let mut worst = (0.0f64, "");
        for e in &id.estimates {
            let want = (Params::field(e.name).unwrap().get)(&truth);
            let rel = (e.value - want) / want;
            ins += usize::from(e.interval.0 <= want && want <= e.interval.1);
            if e.determined {
                d += 1;
                let bound = if matches!(e.name, "t_z" | "t_p") {
                    0.05
                } else {
                    0.02
                };
                w += usize::from(rel.abs() <= bound);
                if rel.abs() > worst.0.abs() {
                    worst = (rel, e.name);
                }
            }
        }
        let n = id.estimates.len();
        println!(
            "| {seed} | {d}/{n} | {w}/{d} | {ins}/{n} | {} {:+.3} % | {:.2} %, {:.2} % | {time:.1} s |",
            worst.1,
            100.0 * worst.0,
            fit[0],
            fit[1]
        );
        inside += ins;
        total += n;
        determined += d;
        within += w;
    }
    println!(
        "\ntruth inside the 95 % interval: {inside}/{total} ({:.1} %); determined parameters within bound: {within}/{determined}; worst validation fit {worst_fit:.2} %",
        100.0 * inside as f64 / total as f64
    );
}
