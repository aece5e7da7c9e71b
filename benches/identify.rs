//! Criterion benchmark of the identification: all 13 default-free parameters from a 60 s, 1 kHz
//! closed-loop log (`ident-excitation` on a ±30 % plant, 4096-count quantisation, 0.02° noise),
//! started from the published parameters, on every core. Target: ≤ 10 s on a 2-core machine.

use ce150_core::Params;
use ce150_sim::identify::{self, IdLog, IdentifyConfig};
use ce150_sim::scenario::{Deviation, Scenario};
use criterion::{Criterion, criterion_group, criterion_main};

fn log() -> IdLog {
    let mut d = Deviation::uniform(0.3, 11);
    for n in ["a_psi", "c_cf", "c_psi", "c_phi"] {
        let i = Params::PHYSICAL_NAMES.iter().position(|p| *p == n).unwrap();
        d.relative[i] = Some(0.0);
    }
    let sc = Scenario {
        deviation: d,
        ..ce150_sim::builtin("ident-excitation").unwrap()
    };
    let tr = ce150_sim::simulate(&sc, None).unwrap();
    IdLog::new("bench", &tr.t, tr.u.clone(), tr.measured.clone(), 1.0).unwrap()
}

fn identify_minute(c: &mut Criterion) {
    let log = log();
    let mut g = c.benchmark_group("identify");
    g.sample_size(10);
    g.bench_function("13 parameters, 60 s at 1 kHz", |b| {
        b.iter(|| {
            let id =
                identify::identify(std::slice::from_ref(&log), &IdentifyConfig::default()).unwrap();
            assert_eq!(id.estimates.len(), 13);
            id
        })
    });
    g.finish();
}

criterion_group!(benches, identify_minute);
criterion_main!(benches);
