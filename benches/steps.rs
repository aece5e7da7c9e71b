//! Criterion benchmarks of the inner loops: the controller step (both axes) in f64, f32 and
//! fixed point, the observer and the sliding law alone, one plant RK4 step, the closed loop per
//! simulated second of `paper-sim`, and a 1 000-draw sweep. Inputs come from a seeded sequence
//! and pass through `black_box`, so nothing is constant-folded. Per-step figures come from one
//! tight loop of criterion's chosen number of steps (`iter_custom`), so they exclude its
//! per-iteration closure call.

use std::hint::black_box;
use std::sync::atomic::AtomicUsize;
use std::time::Instant;

use ce150_core::{
    Controller, ControllerConfig, DisturbanceObserver, I8F24, ObserverConfig, Params, Plant,
    Preset, Scalar, SlidingConfig, SlidingSurface,
};
use criterion::{Criterion, criterion_group, criterion_main};

/// 1024 measurement/reference quadruples around hover.
fn inputs() -> Vec<[f64; 4]> {
    ce150_suite::seeded_inputs(1024)
}

/// Times `iters` calls of `step(i)` (i cycling through the 1024 inputs) in one tight loop, so
/// the figure is the step's own cost, without criterion's per-iteration closure call.
fn per_step(c: &mut Criterion, name: &str, mut step: impl FnMut(usize)) {
    c.bench_function(name, |b| {
        b.iter_custom(|iters| {
            let t = Instant::now();
            for i in 0..iters as usize {
                step(i & 1023);
            }
            t.elapsed()
        })
    });
}

fn controller_step<S: Scalar>(c: &mut Criterion, name: &str, preset: Preset) {
    let cfg = ControllerConfig::preset(preset, &Params::default());
    let ctl = Controller::<S>::new(&cfg, 1e-3).unwrap();
    let data: Vec<[S; 4]> = inputs().iter().map(|v| v.map(S::from_f64)).collect();
    let mut s = ctl.init([S::ZERO; 2], [S::from_f64(0.56), S::from_f64(0.03)]);
    per_step(
        c,
        &format!("controller step, both axes, {name}, {}", preset.name()),
        |i| {
            let d = &data[i];
            black_box(
                ctl.step(&mut s, black_box([d[0], d[1]]), black_box([d[2], d[3]]))
                    .u,
            );
        },
    );
}

fn parts(c: &mut Criterion) {
    let data = inputs();
    let dob =
        DisturbanceObserver::<f64>::new(&ObserverConfig { l1: 25.0, l2: 10.0 }, 1e-3).unwrap();
    let mut s = dob.rest_state(0.0);
    per_step(c, "observer step, f64", |i| {
        let d = &data[i];
        black_box(dob.step(&mut s, black_box(d[0]), black_box(d[1])));
    });
    let smc = SlidingSurface::<f64>::new(&SlidingConfig {
        alpha: 0.75,
        boundary_layer: 0.05,
        ..SlidingConfig::PAPER_ELEVATION
    })
    .unwrap();
    per_step(c, "sliding law, f64", |i| {
        let d = &data[i];
        black_box(smc.desired_acceleration(black_box(d[0]), black_box(d[1]), black_box(d[2])));
    });
}

fn plant_step<T: nalgebra::RealField + Copy>(c: &mut Criterion, name: &str) {
    let plant = Plant::<T>::new(Params::default()).unwrap();
    let data = inputs();
    let mut x = plant.trimmed_state(0.0, 0.0);
    let conv = |v: f64| nalgebra::convert::<f64, T>(v);
    per_step(c, &format!("plant RK4 step, {name}"), |i| {
        let d = &data[i];
        let u = [conv(0.56 + 0.1 * d[0]), conv(0.03 + 0.1 * d[1])];
        black_box(plant.step(&mut x, black_box(u), [conv(0.0), conv(0.0)], conv(1e-3)));
    });
}

fn runs(c: &mut Criterion) {
    let sc = ce150_sim::builtin("paper-sim").unwrap();
    let one_second = ce150_sim::Scenario {
        duration: 1.0,
        ..sc.clone()
    };
    c.bench_function("closed loop, paper-sim, per simulated second", |b| {
        b.iter(|| black_box(ce150_sim::simulate(black_box(&one_second), None).unwrap()))
    });
    let nominal40 = ce150_sim::Scenario {
        duration: 40.0,
        preset: Preset::Paper,
        ..ce150_sim::builtin("nominal").unwrap()
    };
    let mut g = c.benchmark_group("closed loop");
    g.sample_size(20);
    g.bench_function("nominal, 40 s, paper preset (the comparison's loop)", |b| {
        b.iter(|| black_box(ce150_sim::simulate(black_box(&nominal40), None).unwrap()))
    });
    // What Python's `simulate` does in Rust: the run, both axes' metrics and the table.
    g.bench_function("nominal, 40 s, paper preset, with metrics and table", |b| {
        b.iter(|| {
            let sc = black_box(&nominal40);
            let tr = ce150_sim::simulate(sc, None).unwrap();
            let m = [0, 1]
                .map(|a| ce150_sim::metrics::axis(&tr, &sc.reference[a], a, sc.dt, sc.duration));
            let table = ce150_sim::report::markdown(&ce150_sim::report::rows("paper", &m));
            black_box((tr, table))
        })
    });
    g.finish();
    let forty = ce150_sim::Scenario {
        duration: 40.0,
        ..ce150_sim::builtin("nominal").unwrap()
    };
    let cfg = ce150_sim::sweep::SweepConfig {
        n: 1000,
        uncertainty: 0.3,
        seed: 0,
        preset: None,
        threads: 0,
    };
    let mut g = c.benchmark_group("sweep");
    g.sample_size(10);
    g.bench_function("1000 draws x 40 s, all cores", |b| {
        b.iter(|| {
            black_box(ce150_sim::sweep::sweep(
                &forty,
                &cfg,
                &AtomicUsize::new(0),
                None,
            ))
        })
    });
    g.finish();
    // Metrics of a long reference program: 100 000 holds of 10 ms over 1 000 s at 1 kHz. They
    // cost samples × holds before (seconds, with Ctrl-C waiting on them); samples + holds now.
    let holds: Vec<(f64, f64)> = (0..100_000)
        .map(|i| (i as f64 * 0.01, if i % 2 == 0 { 0.1 } else { -0.1 }))
        .collect();
    let program = ce150_sim::scenario::Program::steps(&holds);
    let mut tr = ce150_sim::Trace::with_capacity(1_000_000);
    for k in 0..1_000_000 {
        let t = k as f64 * 1e-3;
        tr.push(&ce150_sim::trace::Sample {
            t,
            q: [0.05 * (t * 7.0).sin(), 0.0],
            r: [program.at(t), 0.0],
            u: [0.3 * (t * 3.0).cos(), 0.0],
            ..Default::default()
        });
    }
    let mut g = c.benchmark_group("metrics");
    g.sample_size(10);
    g.bench_function("1 000 000 samples, 100 000 holds, one axis", |b| {
        b.iter(|| black_box(ce150_sim::metrics::axis(&tr, &program, 0, 1e-3, 1000.0)))
    });
    g.finish();
}

fn all(c: &mut Criterion) {
    for p in [Preset::Paper, Preset::ActuatorAware] {
        controller_step::<f64>(c, "f64", p);
        controller_step::<f32>(c, "f32", p);
        controller_step::<I8F24>(c, "I8F24", p);
    }
    parts(c);
    plant_step::<f64>(c, "f64");
    plant_step::<f32>(c, "f32");
    runs(c);
}

criterion_group!(benches, all);
criterion_main!(benches);
