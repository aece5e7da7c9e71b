//! The workloads whose instruction counts `scripts/check-instructions.sh` measures under
//! Callgrind: each `count_*` function runs `N` steps on seeded, varied inputs and is the only
//! code Callgrind collects (`--toggle-collect`). Usage: `instructions NAME`.

use std::hint::black_box;

use ce150_core::{
    Controller, ControllerConfig, DisturbanceObserver, I8F24, ObserverConfig, Params, Plant,
    PlantState, Preset, Scalar, SlidingConfig, SlidingSurface,
};

/// Steps per measurement.
const N: usize = 10_000;

fn inputs() -> Vec<[f64; 4]> {
    ce150_suite::seeded_inputs(N)
}

fn convert<S: Scalar>(data: &[[f64; 4]]) -> Vec<[S; 4]> {
    data.iter().map(|d| d.map(S::from_f64)).collect()
}

#[inline(never)]
fn count_controller<S: Scalar>(ctl: &Controller<S>, data: &[[S; 4]]) -> S {
    let mut s = ctl.init([S::ZERO; 2], [S::ZERO; 2]);
    let mut acc = S::ZERO;
    for d in data {
        acc = acc + ctl.step(&mut s, [d[0], d[1]], [d[2], d[3]]).u[0];
    }
    acc
}

/// Builds the controller in `S` at 1 kHz and counts it on `data` converted to `S`.
fn controller<S: Scalar>(cfg: &ControllerConfig, data: &[[f64; 4]]) {
    let ctl = Controller::<S>::new(cfg, 1e-3).unwrap();
    black_box(count_controller(&ctl, &convert::<S>(data)));
}

#[inline(never)]
fn count_observer(dob: &DisturbanceObserver<f64>, data: &[[f64; 4]]) -> f64 {
    let mut s = dob.rest_state(0.0);
    data.iter()
        .map(|d| dob.step(&mut s, d[0], d[1]).disturbance)
        .sum()
}

#[inline(never)]
fn count_sliding(smc: &SlidingSurface<f64>, data: &[[f64; 4]]) -> f64 {
    data.iter()
        .map(|d| smc.desired_acceleration(d[0], d[1], d[2]).1)
        .sum()
}

#[inline(never)]
fn count_plant<T: nalgebra::RealField + Copy>(
    plant: &Plant<T>,
    x: &mut PlantState<T>,
    data: &[[f64; 4]],
) {
    let c = |v: f64| nalgebra::convert::<f64, T>(v);
    for d in data {
        plant.step(
            x,
            [c(0.56 + 0.1 * d[0]), c(0.03 + 0.1 * d[1])],
            [c(0.0), c(0.0)],
            c(1e-3),
        );
    }
}

#[inline(never)]
fn count_closed_loop_second(sc: &ce150_sim::Scenario) -> usize {
    ce150_sim::simulate(sc, None).map_or(0, |t| t.len())
}

fn main() {
    let name = std::env::args().nth(1).unwrap_or_default();
    let data = inputs();
    let cfg = ControllerConfig::preset(Preset::ActuatorAware, &Params::default());
    let paper = ControllerConfig::preset(Preset::Paper, &Params::default());
    match name.as_str() {
        "controller_f64_paper" => controller::<f64>(&paper, &data),
        "controller_i8f24_paper" => controller::<I8F24>(&paper, &data),
        "controller_f64" => controller::<f64>(&cfg, &data),
        "controller_f32" => controller::<f32>(&cfg, &data),
        "controller_i8f24" => controller::<I8F24>(&cfg, &data),
        "observer_f64" => {
            let dob =
                DisturbanceObserver::new(&ObserverConfig { l1: 25.0, l2: 10.0 }, 1e-3).unwrap();
            black_box(count_observer(&dob, &data));
        }
        "sliding_f64" => {
            let smc = SlidingSurface::new(&SlidingConfig {
                alpha: 0.75,
                boundary_layer: 0.05,
                ..SlidingConfig::PAPER_ELEVATION
            })
            .unwrap();
            black_box(count_sliding(&smc, &data));
        }
        "plant_f64" => {
            let p = Plant::<f64>::new(Params::default()).unwrap();
            let mut x = p.trimmed_state(0.0, 0.0);
            count_plant(&p, &mut x, &data);
            black_box(x);
        }
        "plant_f32" => {
            let p = Plant::<f32>::new(Params::default()).unwrap();
            let mut x = p.trimmed_state(0.0, 0.0);
            count_plant(&p, &mut x, &data);
            black_box(x);
        }
        "closed_loop_second" => {
            // Ten simulated seconds of paper-sim; the script divides by 10 000 samples.
            let sc = ce150_sim::Scenario {
                duration: 10.0,
                ..ce150_sim::builtin("paper-sim").unwrap()
            };
            black_box(count_closed_loop_second(&sc));
        }
        _ => {
            eprintln!("usage: instructions NAME");
            std::process::exit(2);
        }
    }
}
