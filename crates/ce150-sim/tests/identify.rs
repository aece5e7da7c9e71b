//! Identification against logs of the core's plant: a plant off by up to ±30 % on the 13
//! default-free parameters runs the `ident-excitation` scenario (closed loop, 4096-count
//! quantisation, 0.02° noise); the fit starts from the published parameters and is checked
//! against the plant the log came from, an independent truth the fit never sees. (The Python
//! tests do the same against an independent scipy DOP853 integration of the equations.)

mod support;

use ce150_core::{Params, Preset};
use ce150_sim::identify::{self, IdLog, Identification, IdentifyConfig, IdentifyError};
use ce150_sim::scenario::{Deviation, Scenario};

/// ±30 % on the 13 default-free parameters; none on the inertia (which fixes the scale), c_cf
/// or the Coulomb frictions.
fn deviation(seed: u64) -> Deviation {
    let mut d = Deviation::uniform(0.3, seed);
    for n in ["a_psi", "c_cf", "c_psi", "c_phi"] {
        let i = Params::PHYSICAL_NAMES.iter().position(|p| *p == n).unwrap();
        d.relative[i] = Some(0.0);
    }
    d
}

/// A log of `sc` on the plant deviated by `seed`, with sensor noise seed `noise`: the log and
/// the true plant.
fn log_of(sc: &Scenario, seed: u64, noise: u64) -> (IdLog, Params) {
    let mut sc = sc.clone();
    sc.deviation = deviation(seed);
    sc.sensor.seed = noise;
    let truth = sc.plant_params(&Params::default());
    let tr = ce150_sim::simulate(&sc, None).unwrap();
    let name = format!("{} seed {seed}", sc.name);
    let log = IdLog::new(&name, &tr.t, tr.u.clone(), tr.measured.clone(), 1.0).unwrap();
    (log, truth)
}

fn builtin(name: &str, duration: f64) -> Scenario {
    Scenario {
        duration,
        ..ce150_sim::builtin(name).unwrap()
    }
}

fn truth_of(name: &str, truth: &Params) -> f64 {
    (Params::field(name).unwrap().get)(truth)
}

/// Relative error of every estimate against the truth.
fn errors(id: &Identification, truth: &Params) -> Vec<(&'static str, f64, bool)> {
    id.estimates
        .iter()
        .map(|e| {
            let want = truth_of(e.name, truth);
            let inside = e.interval.0 <= want && want <= e.interval.1;
            (e.name, (e.value - want) / want, inside)
        })
        .collect()
}

#[test]
fn a_minute_of_closed_loop_log_gives_every_determined_parameter_within_two_percent() {
    let (log, truth) = log_of(&builtin("ident-excitation", 60.0), 11, 5);
    let id = identify::identify(std::slice::from_ref(&log), &IdentifyConfig::default()).unwrap();
    let report = identify::report::text(&id, &[]);
    assert_eq!(id.estimates.len(), 13, "{report}");
    // The residual is the sensor's: quantisation (1.53 mrad / √12 = 0.44 mrad) and noise
    // (0.35 mrad), 0.56 mrad together; a wrong model would leave more.
    let sensor = ((2.0 * std::f64::consts::PI / 4096.0).powi(2) / 12.0
        + (0.02 * ce150_core::DEG).powi(2))
    .sqrt();
    assert!(
        (id.sigma / sensor - 1.0).abs() < 0.05,
        "σ {} vs {sensor}",
        id.sigma
    );
    let mut determined = 0;
    for (name, rel, _) in errors(&id, &truth) {
        let e = id.estimates.iter().find(|e| e.name == name).unwrap();
        let bound = if matches!(name, "t_z" | "t_p") {
            0.05
        } else {
            0.02
        };
        if e.determined {
            determined += 1;
            assert!(
                rel.abs() <= bound,
                "{name}: {:+.3} %\n{report}",
                100.0 * rel
            );
        } else {
            assert!(
                id.warnings.iter().any(|w| w.starts_with(name)),
                "{name} undetermined without a warning\n{report}"
            );
        }
    }
    // Most of them are determined by this minute (the test would pass vacuously otherwise).
    assert!(determined >= 11, "{determined} determined\n{report}");
    for (_, f) in &id.fit {
        assert!(f[0] > 99.0 && f[1] > 99.0, "{report}");
    }
    // Validation on a second log: other references (the `nominal` scenario's steps over both
    // ranges, under the same sensor), other noise.
    let mut other = builtin("nominal", 61.0);
    other.sensor = builtin("ident-excitation", 1.0).sensor;
    let (val, _) = log_of(&other, 11, 8);
    let (fit, sim) = identify::simulate_log(&id.params, &val, &IdentifyConfig::default()).unwrap();
    assert!(fit[0] >= 98.0 && fit[1] >= 98.0, "validation {fit:?}");
    assert_eq!(sim[0].len(), val.len());
    assert!(
        sim[0][..5000].iter().all(|v| v.is_nan()),
        "warm-up is not simulated"
    );
}

/// The 95 % intervals hold the truth for most parameters over several plants and noises (the
/// full 20-seed figure comes from `cargo run --release --example identify-coverage`).
#[test]
fn the_intervals_cover_the_truth() {
    let (mut inside, mut total) = (0, 0);
    for seed in [21, 22, 23] {
        let (log, truth) = log_of(&builtin("ident-excitation", 60.0), seed, seed + 100);
        let id =
            identify::identify(std::slice::from_ref(&log), &IdentifyConfig::default()).unwrap();
        for (_, _, ok) in errors(&id, &truth) {
            inside += usize::from(ok);
            total += 1;
        }
    }
    let frac = inside as f64 / total as f64;
    assert!(frac >= 0.85, "{inside}/{total} intervals hold the truth");
}

#[test]
fn the_scale_is_fixed_by_a_psi_and_freeing_every_torque_is_refused() {
    let cfg = IdentifyConfig {
        free: vec!["a_psi".into()],
        ..IdentifyConfig::default()
    };
    // c_cf is still fixed (and non-zero): the scale is set, a_psi may be free.
    assert!(identify::selection(&cfg).is_ok());
    let cfg = IdentifyConfig {
        free: vec!["a_psi".into(), "c_cf".into()],
        ..IdentifyConfig::default()
    };
    assert_eq!(
        identify::selection(&cfg).unwrap_err(),
        IdentifyError::NoScale
    );
    let cfg = IdentifyConfig {
        fix: vec![("mgl".into(), Some(0.04)), ("t_z".into(), None)],
        ..IdentifyConfig::default()
    };
    let (start, free) = identify::selection(&cfg).unwrap();
    assert_eq!(start.mgl, 0.04);
    assert_eq!(free.len(), 11);
    let cfg = IdentifyConfig {
        free: vec!["mass".into()],
        ..IdentifyConfig::default()
    };
    let e = identify::selection(&cfg).unwrap_err();
    assert!(e.to_string().contains("unknown parameter \"mass\""), "{e}");
}

/// The fitted parameter file is one key away from being the controller's model or the plant,
/// and the controller built on it tracks the real plant about as well as the nominal design
/// tracks the nominal plant.
#[test]
fn the_controller_built_on_the_fitted_model_tracks_the_real_plant() {
    let seed = 11;
    let (log, truth) = log_of(&builtin("ident-excitation", 60.0), seed, 5);
    let id = identify::identify(std::slice::from_ref(&log), &IdentifyConfig::default()).unwrap();
    let dir = support::fresh_dir("identify-model");
    std::fs::write(
        dir.join("fitted.toml"),
        identify::report::toml(&id, &["log".into()]),
    )
    .unwrap();
    // The tracking test: the `nominal` scenario's steps over both ranges.
    let scenario = |extra: &str| {
        let src = format!("base = \"nominal\"\n{extra}");
        std::fs::write(dir.join("s.toml"), src).unwrap();
        ce150_sim::file::load(&dir.join("s.toml")).unwrap()
    };
    let as_model = scenario("[controller]\nmodel = \"fitted.toml\"\n");
    assert_eq!(as_model.model_params(&Params::default()), id.params);
    assert_eq!(as_model.plant_params(&Params::default()), Params::default());
    let as_plant = scenario("[plant]\nparams = \"fitted.toml\"\n");
    assert_eq!(as_plant.plant_params(&Params::default()), id.params);
    assert_eq!(as_plant.model_params(&Params::default()), Params::default());

    let sse = |sc: &Scenario| {
        let run = ce150_sim::run(sc, Some(Preset::ActuatorAware), None).unwrap();
        let m = &run.metrics;
        eprintln!(
            "  iae {:.4} {:.4} rad·s, overshoot {:.2} {:.2} %",
            m[0].iae, m[1].iae, m[0].overshoot, m[1].overshoot
        );
        [m[0].sse_mean, m[1].sse_mean]
    };
    let base = ce150_sim::builtin("nominal").unwrap();
    let nominal = sse(&base);
    let mut real = base.clone();
    real.deviation = deviation(seed);
    assert_eq!(real.plant_params(&Params::default()), truth);
    let published = sse(&real);
    real.model = as_model.model;
    let fitted = sse(&real);
    eprintln!(
        "sse (rad): nominal {nominal:?}, published model {published:?}, fitted model {fitted:?}"
    );
    for axis in 0..2 {
        assert!(
            fitted[axis] <= 1.5 * nominal[axis],
            "axis {axis}: fitted {fitted:?} vs nominal {nominal:?}"
        );
    }
}

fn write(dir: &std::path::Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).unwrap();
}

/// A CSV log of `n` rows at 1 kHz with moving commands, the row `bad` (1-based, header = 1)
/// replaced by `line`.
fn csv(n: usize, replace: Option<(usize, &str)>) -> String {
    let mut s = String::from("t,u1,u2,psi,phi,extra\n");
    for k in 0..n {
        let row = k + 2;
        if let Some((r, line)) = replace
            && r == row
        {
            s.push_str(line);
            s.push('\n');
            continue;
        }
        let t = k as f64 * 1e-3;
        let u = 0.55 + 0.05 * (t * 7.0).sin();
        // Angles the plant cannot produce from these commands: fast oscillations.
        s.push_str(&format!(
            "{t:.6},{u},{},{},{},9\n",
            0.3 * u,
            0.2 * (40.0 * t).sin(),
            0.3 * (30.0 * t).sin()
        ));
    }
    s
}

#[test]
fn bad_logs_and_options_are_one_line_naming_the_file_row_or_parameter_and_write_nothing() {
    let dir = support::fresh_dir("identify-bad");
    let n = 7000;
    let cases: Vec<(&str, String, Vec<&str>, &str)> = vec![
        (
            "missing.csv",
            "t,u1,u2,psi\n0,0,0,0\n".into(),
            vec![],
            "missing column \"phi\"",
        ),
        (
            "dup.csv",
            "t,u1,u1,u2,psi,phi\n".into(),
            vec![],
            "column \"u1\" appears more than once",
        ),
        (
            "noheader.csv",
            "0,0,0,0,0\n".into(),
            vec![],
            "no header line",
        ),
        (
            "nan.csv",
            csv(n, Some((40, "0.038,0.5,NaN,0,0,9"))),
            vec![],
            "row 40: u2 is not finite",
        ),
        (
            "inf.csv",
            csv(n, Some((41, "0.039,0.5,0.1,inf,0,9"))),
            vec![],
            "row 41: psi is not finite",
        ),
        (
            "back.csv",
            csv(n, Some((50, "0.01,0.5,0.1,0,0,9"))),
            vec![],
            "row 50: time does not increase",
        ),
        (
            "irregular.csv",
            csv(n, Some((60, "0.0585,0.5,0.1,0,0,9"))),
            vec![],
            "row 60: irregular time step",
        ),
        (
            "range.csv",
            csv(n, Some((70, "0.068,1.5,0.1,0,0,9"))),
            vec![],
            "row 70: u1 = 1.5 is outside",
        ),
        (
            "text.csv",
            csv(n, Some((80, "0.078,abc,0.1,0,0,9"))),
            vec![],
            "row 80: column \"u1\"",
        ),
        ("short.csv", csv(3000, None), vec![], "too short"),
        (
            "flat.csv",
            {
                let mut s = String::from("t,u1,u2,psi,phi\n");
                for k in 0..n {
                    s.push_str(&format!("{},0.5,0.1,0,0\n", k as f64 * 1e-3));
                }
                s
            },
            vec![],
            "no excitation",
        ),
        (
            "ok.csv",
            csv(n, None),
            vec!["--fix", "mass"],
            "unknown parameter \"mass\"",
        ),
        (
            "ok2.csv",
            csv(n, None),
            vec!["--free", "psi_max"],
            "unknown parameter \"psi_max\"",
        ),
        (
            "ok3.csv",
            csv(n, None),
            vec!["--fix", "t1=abc"],
            "--fix t1 needs a number",
        ),
        // A log the plant cannot explain (the angles do not follow the commands).
        ("junk.csv", csv(n, None), vec![], "fit ends at"),
    ];
    for (name, text, extra, want) in cases {
        write(&dir, name, &text);
        let mut args = vec!["identify", name, "--out", "p.toml"];
        args.extend(extra);
        let out = support::cli_in(&dir, &args);
        let (stdout, stderr) = support::text(&out);
        assert_eq!(out.status.code(), Some(2), "{name}: {stdout} {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{name}: {stderr}");
        assert!(stderr.contains(want), "{name}: {stderr}");
        if !want.starts_with("--") && !want.starts_with("unknown") {
            assert!(stderr.contains(name), "{name}: {stderr}");
        }
        assert!(!dir.join("p.toml").exists(), "{name} wrote the output");
    }
    // Not a file at all.
    let out = support::cli_in(&dir, &["identify", "nothing.mcap"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(support::text(&out).1.contains("nothing.mcap: cannot read"));
}

/// The whole path on the command line: `run` records an MCAP log, `identify` fits it and
/// writes a parameter file a scenario loads.
#[test]
fn run_then_identify_on_the_command_line() {
    let dir = support::fresh_dir("identify-cli");
    write(
        &dir,
        "exc.toml",
        "base = \"ident-excitation\"\nduration = 30.0\n[plant]\nuniform = 0.2\nseed = 4\n[plant.deviation]\na_psi = 0.0\nc_cf = 0.0\n",
    );
    let out = support::cli_in(&dir, &["run", "exc.toml", "--out", "exc.mcap"]);
    assert!(out.status.success(), "{}", support::text(&out).1);
    let out = support::cli_in(
        &dir,
        &[
            "identify",
            "exc.mcap",
            "--validate",
            "exc.mcap",
            "--out",
            "fitted.toml",
        ],
    );
    let (stdout, stderr) = support::text(&out);
    assert!(out.status.success(), "{stderr}");
    assert!(stdout.contains("| mgl |"), "{stdout}");
    assert!(stdout.contains("validation exc.mcap"), "{stdout}");
    let fitted = ce150_sim::param_file::load(&dir.join("fitted.toml")).unwrap();
    let p = fitted.apply(&Params::default());
    let sc = ce150_sim::file::load(&dir.join("exc.toml")).unwrap();
    let truth = sc.plant_params(&Params::default());
    assert!(
        (p.mgl / truth.mgl - 1.0).abs() < 0.02,
        "{} vs {}",
        p.mgl,
        truth.mgl
    );
    // Refused to overwrite without --force, and the file is untouched.
    let before = std::fs::read(dir.join("fitted.toml")).unwrap();
    let out = support::cli_in(&dir, &["identify", "exc.mcap", "--out", "fitted.toml"]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(std::fs::read(dir.join("fitted.toml")).unwrap(), before);
}

#[test]
fn a_bad_parameter_file_is_one_line_naming_the_scenario_key_and_the_parameter() {
    let dir = support::fresh_dir("identify-param-file");
    write(&dir, "p.toml", "mgl = 0.04\nmass = 1.0\n");
    write(
        &dir,
        "s.toml",
        "base = \"nominal\"\n[controller]\nmodel = \"p.toml\"\n",
    );
    let e = ce150_sim::file::load(&dir.join("s.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("s.toml:3:9: `controller.model`"), "{e}");
    assert!(e.contains("p.toml:2:1: unknown parameter \"mass\""), "{e}");
    write(&dir, "p.toml", "t1 = -1.0\n");
    write(
        &dir,
        "s.toml",
        "base = \"nominal\"\n[plant]\nparams = \"p.toml\"\n",
    );
    let e = ce150_sim::file::load(&dir.join("s.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("p.toml:1:1: invalid parameters: `t1`"), "{e}");
    write(
        &dir,
        "s.toml",
        "base = \"nominal\"\n[plant]\nparams = \"absent.toml\"\n",
    );
    let e = ce150_sim::file::load(&dir.join("s.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("absent.toml: cannot read"), "{e}");
}

#[test]
fn several_logs_are_fitted_together_and_scored_each() {
    let (a, truth) = log_of(&builtin("ident-excitation", 30.0), 31, 1);
    let mut statics = builtin("ident-statics", 30.0);
    statics.sensor = builtin("ident-excitation", 1.0).sensor;
    let (b, same) = log_of(&statics, 31, 2);
    assert_eq!(truth, same);
    let id = identify::identify(&[a, b], &IdentifyConfig::default()).unwrap();
    let names: Vec<&str> = id.fit.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["ident-excitation seed 31", "ident-statics seed 31"]);
    let mgl = id.estimates.iter().find(|e| e.name == "mgl").unwrap();
    assert!((mgl.value / truth.mgl - 1.0).abs() < 0.02, "{}", mgl.value);
    // One segment count over both logs: (30 − 5) s of each, 1 s segments.
    assert_eq!(id.segments, 50);
}
