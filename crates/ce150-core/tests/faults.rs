//! The fault policy judged at the rig: the core's f64 plant in closed loop at 1 kHz with the
//! controller in f64, f32 or I8F24, stepping from hover at (0, 0) to (10°, 60°) at 0.5 s, with
//! bad samples injected into the measurement, against the same run without them. What is
//! asserted is the rig's outcome (how far the commands and angles move from the clean run, how
//! many samples at full scale the faults add, where the rig ends up), not only that the
//! outputs are finite. Figures: `docs/fault-policy.md`.
//!
//! `CE150_FAULT_REPORT=1 cargo test --release -p ce150-core --test faults -- --nocapture`
//! prints every figure.

mod common;

use ce150_core::{
    ClosedLoop, Controller, ControllerConfig, DEG, DobSmcConfig, FaultMode, I8F24, LawConfig,
    Params, Plant, Preset, Scalar,
};

const DT: f64 = 1e-3;
/// Samples per run: 20 s.
const N: usize = 20_000;
const STEP_AT: usize = 500;
const TARGET: [f64; 2] = [10.0 * DEG, 60.0 * DEG];

fn reference(k: usize) -> [f64; 2] {
    if k < STEP_AT { [0.0, 0.0] } else { TARGET }
}

fn report() -> bool {
    std::env::var_os("CE150_FAULT_REPORT").is_some()
}

/// One run's record: commands and true angles at every sample, and the modes.
struct Run {
    u: Vec<[f64; 2]>,
    q: Vec<[f64; 2]>,
    faults: usize,
    cut: usize,
    /// Whether each sample was flagged.
    fault_at: Vec<bool>,
}

/// The loop with `measure(k, q)` between the plant and the controller.
fn run_with<S: Scalar>(
    preset: Preset,
    n: usize,
    measure: impl FnMut(usize, [f64; 2]) -> [f64; 2],
) -> Run {
    run_configured::<S>(preset, n, |_| {}, measure)
}

fn run_configured<S: Scalar>(
    preset: Preset,
    n: usize,
    configure: impl FnOnce(&mut ControllerConfig),
    mut measure: impl FnMut(usize, [f64; 2]) -> [f64; 2],
) -> Run {
    let p = Params::default();
    let mut cfg = ControllerConfig::preset(preset, &p);
    configure(&mut cfg);
    let (lp, mut s) = common::hover_loop::<S>(p, &cfg);
    let mut run = Run {
        u: Vec::with_capacity(n),
        q: Vec::with_capacity(n),
        faults: 0,
        cut: 0,
        fault_at: Vec::with_capacity(n),
    };
    for k in 0..n {
        let out = lp.step(&mut s, reference(k), |q| measure(k, q), |_| [0.0, 0.0]);
        run.u.push([out.u[0].to_f64(), out.u[1].to_f64()]);
        run.q.push([s.plant[0], s.plant[2]]);
        run.faults += usize::from(out.fault);
        run.fault_at.push(out.fault);
        run.cut += usize::from(out.mode == FaultMode::Cut);
    }
    run
}

/// How a faulty run compares with the clean one.
#[derive(Debug)]
struct Compare {
    /// Largest |u − u_clean|, MU, and |q − q_clean|, deg, over the run.
    du: f64,
    dq: f64,
    /// Samples (either axis) at full scale in the faulty run that are not at full scale in the
    /// clean run.
    extra_full_scale: usize,
    /// Of those, the samples where the clean command is not within 0.01 MU of full scale: a
    /// saturation the faults made, not the edge of one the clean run has moved by a sample.
    extra_full_scale_far: usize,
    /// Samples (either axis) at full scale, faulty and clean.
    full_scale: usize,
    full_scale_clean: usize,
    /// |q − r| at the end, deg, both axes' worst, faulty and clean.
    final_error: f64,
    final_error_clean: f64,
    /// The first sample at which one run is on a stop and the other is not (either axis): an
    /// inelastic contact reached a sample earlier or later, which shifts a limit cycle's phase
    /// by a sample for good. `None` when the runs meet every stop together.
    split_at: Option<usize>,
    /// Largest |q − q_clean| before `split_at` (the whole run without one), deg.
    dq_until_split: f64,
}

fn full(u: f64) -> bool {
    u.abs() >= 1.0 - 1e-6
}

/// Whether axis `i` is on one of its stops (the plant puts it exactly there).
fn on_stop(q: [f64; 2], i: usize) -> bool {
    let p = Params::default();
    let (lo, hi) = if i == 0 {
        (p.psi_min, p.psi_max)
    } else {
        (p.phi_min, p.phi_max)
    };
    q[i] == lo || q[i] == hi
}

fn compare(clean: &Run, faulty: &Run) -> Compare {
    let (mut du, mut dq, mut extra, mut fs, mut fs_clean) = (0.0f64, 0.0f64, 0, 0, 0);
    let (mut far, mut split_at, mut dq_until_split) = (0, None, 0.0f64);
    for k in 0..clean.u.len() {
        for i in 0..2 {
            if split_at.is_none() && on_stop(clean.q[k], i) != on_stop(faulty.q[k], i) {
                split_at = Some(k);
            }
        }
        for i in 0..2 {
            if split_at.is_none() {
                dq_until_split = dq_until_split.max((faulty.q[k][i] - clean.q[k][i]).abs() / DEG);
            }
            du = du.max((faulty.u[k][i] - clean.u[k][i]).abs());
            dq = dq.max((faulty.q[k][i] - clean.q[k][i]).abs() / DEG);
            extra += usize::from(full(faulty.u[k][i]) && !full(clean.u[k][i]));
            far += usize::from(full(faulty.u[k][i]) && clean.u[k][i].abs() < 0.99);
            fs += usize::from(full(faulty.u[k][i]));
            fs_clean += usize::from(full(clean.u[k][i]));
        }
    }
    let err = |r: &Run| {
        let q = r.q.last().unwrap();
        (0..2)
            .map(|i| (q[i] - TARGET[i]).abs() / DEG)
            .fold(0.0, f64::max)
    };
    Compare {
        du,
        dq,
        extra_full_scale: extra,
        extra_full_scale_far: far,
        full_scale: fs,
        full_scale_clean: fs_clean,
        final_error: err(faulty),
        final_error_clean: err(clean),
        split_at,
        dq_until_split,
    }
}

/// NaN on both axes at the samples `bad(k)` says.
fn nan_at(bad: impl Fn(usize) -> bool) -> impl FnMut(usize, [f64; 2]) -> [f64; 2] {
    move |k, q| if bad(k) { [f64::NAN; 2] } else { q }
}

fn scalar_name<S: Scalar>() -> &'static str {
    match core::mem::size_of::<S>() {
        8 => "f64",
        _ if S::from_f64(f64::NAN).to_f64().is_nan() => "f32",
        _ => "I8F24",
    }
}

/// One bad sample at 1 s, and one in 10, 60 and 500 from then on.
fn bridging<S: Scalar>(preset: Preset) -> [Compare; 4] {
    let clean = run_with::<S>(preset, N, |_, q| q);
    let one = run_with::<S>(preset, N, nan_at(|k| k == 1000));
    let every = |m: usize| run_with::<S>(preset, N, nan_at(move |k| k >= 1000 && k % m == 0));
    let c = [
        compare(&clean, &one),
        compare(&clean, &every(10)),
        compare(&clean, &every(60)),
        compare(&clean, &every(500)),
    ];
    if report() {
        for (what, c) in ["1 bad", "1 in 10", "1 in 60", "1 in 500"].iter().zip(&c) {
            eprintln!(
                "{:<15} {:<6} {what:<9} max|Δu| {:.4} MU  max|Δq| {:.4}°  extra full-scale {:>4} ({} far from it; of {:>5}, clean {:>5})  final error {:.4}° (clean {:.4}°)  stop contact apart at {:?}, max|Δq| before {:.4}°",
                preset.name(),
                scalar_name::<S>(),
                c.du,
                c.dq,
                c.extra_full_scale,
                c.extra_full_scale_far,
                c.full_scale,
                c.full_scale_clean,
                c.final_error,
                c.final_error_clean,
                c.split_at,
                c.dq_until_split
            );
        }
    }
    c
}

/// The targets of the fault policy for bridged samples: one bad sample in 10, 60 and 500 adds
/// no sample at full scale that the clean run does not have, every preset and scalar.
///
/// The presets whose clean run settles (actuator-aware, robust, lqr, and pid, whose elevation
/// is stable at 10°) are held to it outright, and to staying within 0.02 MU and 0.005° of the
/// clean run (f64: 0.011 MU and 0.0005° at most). The paper's design and its α = 1 baseline
/// limit-cycle in elevation on this model even without faults (the finding of
/// `tests/closed_loop.rs`), so there the faulty run is held to the clean one's own cycle: the
/// same final error within 0.5°.
///
/// The target is missed by `dob` in I8F24 (1 sample at 1 in 10, 3 at 1 in 60, of 832 at full
/// scale), not by the bridge: up to the stop contact the two runs reach a sample apart (at
/// 16.97 s, the clean run's apex grazes the 45° stop) the I8F24 run is as close to its clean
/// run as f64's is (asserted below), and after it the cycle runs a sample early (an
/// inelastic stop keeps no memory of the contact's timing); the extra samples are edges of the
/// clean run's full-scale intervals (clean command 0.9975–0.9998 MU). Held to those counts,
/// and (every preset and scalar) to no extra full-scale sample where the clean command is
/// below 0.99 MU.
///
/// The fixed-point bridge against f64's, for every preset but `paper` (whose sign law in I8F24
/// is moved as far by one sample 1.7 resolution steps off as by a bridge,
/// `the_fixed_point_sign_law_moves_on_one_resolution_step`): max|Δq| up to any stop contact
/// reached apart within 1.25 × f64's max|Δq| + 0.002° (0.002° = 35 µrad, 1/44 of a
/// 4096-count encoder's step).
fn check_bridging<S: Scalar>(preset: Preset) {
    let [one, ten, sixty, five_hundred] = bridging::<S>(preset);
    let name = (preset.name(), scalar_name::<S>());
    let settles = matches!(
        preset,
        Preset::ActuatorAware | Preset::Pid | Preset::Robust | Preset::Lqr
    );
    let fixed = scalar_name::<S>() == "I8F24";
    if settles {
        assert!(
            one.du <= 0.1 && one.dq <= 0.1,
            "{name:?} one bad sample: {one:?}"
        );
    }
    // The target missed: dob in I8F24 at 1 in 10 and 1 in 60 (see above).
    let missed = |i: usize| match (preset, fixed, i) {
        (Preset::Dob, true, 1) => 1,
        (Preset::Dob, true, 2) => 3,
        _ => 0,
    };
    for (i, c) in [&one, &ten, &sixty, &five_hundred].into_iter().enumerate() {
        assert_eq!(c.extra_full_scale_far, 0, "{name:?}: {c:?}");
        assert!(c.extra_full_scale <= missed(i), "{name:?}: {c:?}");
        if settles {
            assert!(c.du <= 0.02 && c.dq <= 0.005, "{name:?}: {c:?}");
            assert!(c.final_error <= 0.5, "{name:?}: {c:?}");
        } else {
            assert!(
                c.final_error <= c.final_error_clean + 0.5 || c.final_error <= 0.5,
                "{name:?}: {c:?}"
            );
        }
    }
    if fixed && preset != Preset::Paper {
        let reference = bridging::<f64>(preset);
        for (c, r) in [&one, &ten, &sixty, &five_hundred].iter().zip(&reference) {
            assert!(
                c.dq_until_split <= 1.25 * r.dq + 0.002,
                "{name:?}: {c:?} against f64's {r:?}"
            );
        }
    }
}

/// The paper's sign law in I8F24 switches on σ's sign, and σ carries the measurement's
/// resolution (2⁻²⁴ rad) through the differentiator times 1/dt: one sample's measurement
/// 1.7 resolution steps off (10⁻⁷ rad, no fault, nothing bridged) moves the run by as much as
/// bridging one sample in 500 does (0.357°), while in f64 it moves it by less than 10⁻⁴°. What
/// sets the paper's I8F24 figures is this, not the bridge's accuracy. (A sign law made less
/// sensitive would fail this test: an improvement, to be taken with `paper`'s exemption from
/// the bridge bound above.)
#[test]
fn the_fixed_point_sign_law_moves_on_one_resolution_step() {
    fn off_by<S: Scalar>(by: f64) -> Compare {
        let clean = run_with::<S>(Preset::Paper, N, |_, q| q);
        let nudged = run_with::<S>(Preset::Paper, N, move |k, q| {
            if k == 1000 { q.map(|x| x + by) } else { q }
        });
        compare(&clean, &nudged)
    }
    let fixed = off_by::<I8F24>(1e-7);
    let float = off_by::<f64>(1e-7);
    if report() {
        eprintln!("paper, one sample 1e-7 rad off: I8F24 {fixed:?}\n  f64 {float:?}");
    }
    assert!(fixed.dq >= 0.1, "{fixed:?}");
    assert!(float.dq <= 1e-4, "{float:?}");
}

#[test]
fn bridged_samples_keep_the_clean_run_f64() {
    for p in Preset::ALL {
        check_bridging::<f64>(p);
    }
}

#[test]
fn bridged_samples_keep_the_clean_run_f32() {
    for p in Preset::ALL {
        check_bridging::<f32>(p);
    }
}

#[test]
fn bridged_samples_keep_the_clean_run_fixed_point() {
    for p in Preset::ALL {
        check_bridging::<I8F24>(p);
    }
}

/// 49 bad samples and 1 good, repeated: the bucket fills (one good sample does not empty it),
/// the commands are cut to zero thrust and stay cut.
#[test]
fn a_good_sample_in_fifty_does_not_defeat_the_cut() {
    for p in Preset::ALL {
        let r = run_with::<f64>(p, 3000, nan_at(|k| k >= 1000 && k % 50 != 0));
        let tail = &r.u[2500..];
        assert!(
            tail.iter().all(|u| u[0].abs() < 0.2 && u[1].abs() < 0.2),
            "{}: {:?}",
            p.name(),
            tail.last()
        );
        assert!(r.cut > 1500, "{}: cut {} samples", p.name(), r.cut);
    }
}

/// A second of NaN on both axes (the commands cut, the rig left to fall) and then good samples
/// again, `robust` with and without the ESO's rate state: both settle within 0.5° of the
/// reference by the end (20 s), the rate state's run with no more samples at full scale than
/// twice the three-state one's (573 against 402). And the rate is held at zero once the bridge
/// has run past the gate's opening, so the disturbance estimate does not ramp on over a fault.
#[test]
fn a_long_fault_does_not_ramp_the_rate_state() {
    let with_rate = |c: &mut ControllerConfig, rate: f64| {
        for a in [&mut c.elevation, &mut c.azimuth] {
            // No let-chain: the core's MSRV (1.85) has none.
            if let LawConfig::DobSmc(DobSmcConfig { eso: Some(e), .. }) = &mut a.law {
                e.rate_bandwidth = rate;
            }
        }
    };
    let long = |rate: f64| {
        run_configured::<f64>(
            Preset::Robust,
            N,
            |c| with_rate(c, rate),
            nan_at(|k| (1000..2000).contains(&k)),
        )
    };
    let err = |r: &Run| {
        let q = r.q.last().unwrap();
        (0..2)
            .map(|i| (q[i] - TARGET[i]).abs() / DEG)
            .fold(0.0, f64::max)
    };
    let full_scale = |r: &Run| r.u.iter().flatten().filter(|u| full(**u)).count();
    let (without, with) = (long(0.0), long(3.0));
    if report() {
        eprintln!(
            "robust, 1 s of NaN: final error {:.4}° / with the rate state {:.4}°; full scale {} / {}; cut {} / {}",
            err(&without),
            err(&with),
            full_scale(&without),
            full_scale(&with),
            without.cut,
            with.cut
        );
    }
    assert!(without.cut > 900 && with.cut > 900);
    assert!(err(&without) <= 0.5 && err(&with) <= 0.5);
    assert!(full_scale(&with) <= 2 * full_scale(&without).max(1));

    // The hold itself: a learned rate of 0.01 rad/s² a sample (10 rad/s³) and two seconds of
    // NaN. Held, the rate ends near zero (< 10⁻³: each bridged sample past the gate's opening
    // zeroes it, and the update then adds its correction of that sample's innovation, the
    // prediction clamped at the range's end); ramping on, it ends at −0.18 rad/s² a sample.
    let p = Params::default();
    let mut cfg = ControllerConfig::preset(Preset::Robust, &p);
    with_rate(&mut cfg, 3.0);
    let ctl = Controller::<f64>::new(&cfg, DT).unwrap();
    let trim = p.trim(0.0);
    let mut s = ctl.init([0.0, 0.0], [trim.0, trim.1]);
    s.axes[0].observer.disturbance_change = 0.01;
    for _ in 0..2000 {
        ctl.step_f64(&mut s, [f64::NAN; 2], [0.0, 0.0]);
    }
    let o = s.axes[0].observer;
    assert!(o.disturbance_change.abs() < 1e-3, "{o:?}");
}

/// A finite glitch inside the range, +45° on ψ or +90° on φ for one sample: rejected as a
/// jump and bridged, so the run stays with the clean one.
#[test]
fn an_in_range_glitch_is_rejected_as_a_jump() {
    for p in [
        Preset::ActuatorAware,
        Preset::Pid,
        Preset::Dob,
        Preset::Paper,
    ] {
        let clean = run_with::<f64>(p, 5000, |_, q| q);
        for (axis, by) in [(0, 45.0 * DEG), (1, 90.0 * DEG)] {
            let r = run_with::<f64>(p, 5000, |k, mut q| {
                if k == 3000 {
                    q[axis] += by;
                }
                q
            });
            assert_eq!(r.faults, 1, "{} axis {axis}", p.name());
            let c = compare(&clean, &r);
            if report() {
                eprintln!("glitch {} axis {axis}: {c:?}", p.name());
            }
            if matches!(p, Preset::ActuatorAware | Preset::Pid) {
                assert!(
                    c.du <= 0.1 && c.dq <= 0.1 && c.extra_full_scale == 0,
                    "{c:?}"
                );
            }
        }
    }
}

/// The elevation encoder sticks at 0.6 s (it keeps reading the value it had) while the rig is
/// commanded on: with the default policy, detected once what drives the rig (the motor model's
/// rotor speed where the law has one, `lqr`'s estimator's too, else the command) has moved
/// away and the reading has not followed for the stuck time, then bridged and cut, so the
/// motors do not sit at full scale against a stop. Detected 2.5 s after sticking
/// (actuator-aware), 3.0 s (lqr) and 7.1 s (dob, whose α = 1 law winds slowly); the PID's
/// command moves too slowly to be detected in 12 s.
#[test]
fn a_stuck_encoder_is_detected_and_cut() {
    let policy = ce150_core::FaultPolicy::default();
    assert!((policy.stuck_time - 1.3).abs() < 1e-12, "on by default");
    for (p, within) in [
        (Preset::ActuatorAware, 3.0),
        (Preset::Dob, 7.5),
        (Preset::Lqr, 3.5),
        (Preset::Pid, f64::INFINITY),
    ] {
        let mut held = None;
        let r = run_configured::<f64>(
            p,
            12_000,
            |_| {},
            |k, q| {
                if k >= 600 {
                    [*held.get_or_insert(q[0]), q[1]]
                } else {
                    q
                }
            },
        );
        // The first sample flagged, as a time after sticking.
        let first = r
            .fault_at
            .iter()
            .position(|&f| f)
            .map(|k| (k as f64 - 600.0) * DT);
        let full_scale = r.u.iter().filter(|u| full(u[0])).count();
        if report() {
            eprintln!(
                "stuck {}: detected after {:?} s, faults {} cut {} full-scale u1 {} final u {:?}",
                p.name(),
                first,
                r.faults,
                r.cut,
                full_scale,
                r.u.last()
            );
        }
        assert_eq!(full_scale, 0, "{}", p.name());
        if within.is_infinite() {
            // The PID's command moves too slowly (k_i = 0.01 MU/(rad·s)) to reach the stuck
            // threshold within the run; it never winds to full scale either.
            continue;
        }
        let t = first.unwrap_or(f64::INFINITY);
        assert!(t > 1.3 && t <= within, "{}: detected after {t} s", p.name());
        assert!(r.cut > 0, "{}: never cut", p.name());
        assert!(r.u.last().unwrap()[0].abs() < 0.05, "{}", p.name());
    }
}

/// A controller built for 1 kHz and stepped every 2 ms, told the elapsed time: every sample
/// counts as bad, so the commands are cut instead of riding a stop.
#[test]
fn a_wrong_sample_rate_is_caught_when_the_time_is_supplied() {
    let p = Params::default();
    let cfg = ControllerConfig::preset(Preset::ActuatorAware, &p);
    let ctl = Controller::<f64>::new(&cfg, DT).unwrap();
    let plant = Plant::<f64>::new(p).unwrap();
    let (u1, u2) = p.trim(0.0);
    let mut x = plant.trimmed_state(0.0, 0.0);
    let mut s = ctl.init([0.0, 0.0], [u1, u2]);
    let mut cut = 0;
    for _ in 0..2000 {
        let out = ctl.step_f64_timed(&mut s, [x[0], x[2]], TARGET, 2e-3);
        cut += usize::from(out.mode == FaultMode::Cut);
        plant.step(&mut x, out.u, [0.0, 0.0], 2e-3);
    }
    assert!(cut > 1900, "{cut}");
    // On time, nothing is flagged.
    let mut s = ctl.init([x[0], x[2]], [0.0, 0.0]);
    let out = ctl.step_f64_timed(&mut s, [x[0], x[2]], TARGET, 1.05e-3);
    assert!(!out.fault);
}

/// In fixed point a NaN cannot be represented (it would read 0 rad, inside the range): the
/// f64 step checks before converting, so the fault flag is set and the rig stays with the
/// clean run; a NaN reference holds the last good one.
#[test]
fn fixed_point_nan_is_caught_before_conversion() {
    let p = Params::default();
    let cfg = ControllerConfig::preset(Preset::ActuatorAware, &p);
    let ctl = Controller::<I8F24>::new(&cfg, DT).unwrap();
    let c = I8F24::from_f64;
    let (u1, u2) = p.trim(20.0 * DEG);
    let q = [20.0 * DEG, 60.0 * DEG];
    let mut s = ctl.init(q.map(c), [c(u1), c(u2)]);
    let mut t = s;
    for _ in 0..100 {
        ctl.step_f64(&mut s, q, q);
        ctl.step_f64(&mut t, q, q);
    }
    let out = ctl.step_f64(&mut s, [f64::NAN, q[1]], q);
    assert!(out.fault && out.rejected == [true, false]);
    let clean = ctl.step_f64(&mut t, q, q);
    assert!(
        (out.u[0].to_f64() - clean.u[0].to_f64()).abs() < 1e-3,
        "{out:?}"
    );
    // References: NaN holds the last good, every other sample.
    let mut a = s;
    let mut b = s;
    for k in 0..2000 {
        let r = if k % 2 == 0 { [f64::NAN; 2] } else { q };
        ctl.step_f64(&mut a, q, r);
        ctl.step_f64(&mut b, q, q);
    }
    assert_eq!(a.axes[0].reference.lags, b.axes[0].reference.lags);
    for scalar_run in [
        reference_hold::<f64>(&cfg),
        reference_hold::<f32>(&cfg),
        reference_hold::<I8F24>(&cfg),
    ] {
        assert!(scalar_run < 1e-6, "{scalar_run}");
    }
}

/// |q_ref(NaN every other sample) − q_ref(clean)| after 2 s, rad.
fn reference_hold<S: Scalar>(cfg: &ControllerConfig) -> f64 {
    let ctl = Controller::<S>::new(cfg, DT).unwrap();
    let q = [0.1, 0.5];
    let mut a = ctl.init(q.map(S::from_f64), [S::ZERO; 2]);
    let mut b = a;
    let (mut qa, mut qb) = (0.0, 0.0);
    for k in 0..2000 {
        let r = if k % 2 == 1 {
            [f64::NAN; 2]
        } else {
            [0.3, 1.0]
        };
        qa = ctl.step_f64(&mut a, q, r).axes[1].q_ref.to_f64();
        qb = ctl.step_f64(&mut b, q, [0.3, 1.0]).axes[1].q_ref.to_f64();
    }
    (qa - qb).abs()
}

/// A state from another configuration is refused: zero thrust, the fault flag, and the state
/// left alone.
#[test]
fn a_foreign_state_is_refused() {
    let p = Params::default();
    let a =
        Controller::<f64>::new(&ControllerConfig::preset(Preset::ActuatorAware, &p), DT).unwrap();
    let b = Controller::<f64>::new(&ControllerConfig::preset(Preset::Dob, &p), DT).unwrap();
    assert_ne!(a.tag(), b.tag());
    let mut s = b.init([0.0, 0.0], [0.56, 0.03]);
    let before = s;
    let out = a.step(&mut s, [0.0, 0.0], [0.0, 0.0]);
    assert_eq!(out.mode, FaultMode::ForeignState);
    assert!(out.fault && out.u == [0.0, 0.0]);
    assert_eq!(s, before);
    // The ESO's rate state is part of the configuration a state belongs to.
    let mut cfg = ControllerConfig::preset(Preset::Robust, &p);
    let plain = Controller::<f64>::new(&cfg, DT).unwrap();
    for a in [&mut cfg.elevation, &mut cfg.azimuth] {
        if let LawConfig::DobSmc(DobSmcConfig { eso: Some(e), .. }) = &mut a.law {
            e.rate_bandwidth = 3.0;
        }
    }
    let with_rate = Controller::<f64>::new(&cfg, DT).unwrap();
    assert_ne!(plain.tag(), with_rate.tag());
    let mut s = with_rate.init([0.0, 0.0], [0.56, 0.03]);
    assert_eq!(
        plain.step(&mut s, [0.0, 0.0], [0.0, 0.0]).mode,
        FaultMode::ForeignState
    );
}

/// The closed loop with the controller at sample time `dt` (the plant integrated at 1 ms
/// steps), 20 s of the step: full-scale reversals (a command going from +1 to −1 or back),
/// samples at full scale, final error and the peak-to-peak of each angle over the last 5 s, deg.
fn at_sample_time(preset: Preset, dt: f64) -> Option<(usize, usize, f64, [f64; 2])> {
    let p = Params::default();
    let cfg = ControllerConfig::preset(preset, &p);
    let ctl = Controller::<f64>::new(&cfg, dt).ok()?;
    let plant = Plant::<f64>::new(p).unwrap();
    let sub = (dt / 1e-3).round() as u32;
    let lp = ClosedLoop::new(plant, ctl, dt, sub, false).unwrap();
    let (u1, u2) = p.trim(0.0);
    let mut s = lp.start(plant.trimmed_state(0.0, 0.0), [u1, u2]);
    let n = (20.0 / dt).round() as usize;
    let (mut reversals, mut full_scale, mut last_sat) = (0, 0, [0i8; 2]);
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for k in 0..n {
        let r = if (k as f64) * dt < 0.5 {
            [0.0, 0.0]
        } else {
            TARGET
        };
        let out = lp.step(&mut s, r, |q| q, |_| [0.0, 0.0]);
        for i in 0..2 {
            let u = out.u[i];
            if full(u) {
                full_scale += 1;
                let sgn = if u > 0.0 { 1 } else { -1 };
                if last_sat[i] == -sgn {
                    reversals += 1;
                }
                last_sat[i] = sgn;
            }
            if (k as f64) * dt >= 15.0 {
                let q = s.plant[2 * i];
                lo[i] = lo[i].min(q);
                hi[i] = hi[i].max(q);
            }
        }
    }
    let e = (0..2)
        .map(|i| (s.plant[2 * i] - TARGET[i]).abs() / DEG)
        .fold(0.0, f64::max);
    Some((
        reversals,
        full_scale,
        e,
        [(hi[0] - lo[0]) / DEG, (hi[1] - lo[1]) / DEG],
    ))
}

/// Sample-rate limits: every preset settles at the dt validation accepts (closed loop on the
/// core plant, integrated at 1 ms, the controller at dt).
#[test]
fn every_accepted_sample_time_settles() {
    for preset in Preset::ALL {
        let base = at_sample_time(preset, 1e-3).unwrap();
        for dt in [2e-3, 5e-3, 10e-3, 20e-3] {
            let r = at_sample_time(preset, dt);
            if report() {
                eprintln!("dt {:>4.0} ms {:<15} {r:?}", dt * 1e3, preset.name());
            }
            // Rejected by validation, or no worse than at 1 ms: no full-scale reversals the
            // 1 ms loop does not have, the same peak-to-peak over the last 5 s within 0.1° (and
            // 10 % of the limit cycle the paper's design and its α = 1 baseline have anyway).
            if let Some((reversals, _, _, ptp)) = r {
                assert!(reversals <= base.0, "{} at {dt}: {r:?}", preset.name());
                for i in 0..2 {
                    assert!(
                        ptp[i] <= 1.1 * base.3[i] + 0.1,
                        "{} at {dt}: {r:?} vs {base:?}",
                        preset.name()
                    );
                }
            }
        }
    }
    // The actuator-aware preset limit-cycles at 20 ms: rejected, naming the field that sets
    // the bound.
    let cfg = ControllerConfig::preset(Preset::ActuatorAware, &Params::default());
    assert_eq!(
        Controller::<f64>::new(&cfg, 20e-3).unwrap_err(),
        ce150_core::ConfigError::SampleTimeTooLong("compensator_time_constant")
    );
    assert!(Controller::<f64>::new(&cfg, 10e-3).is_ok());
}
