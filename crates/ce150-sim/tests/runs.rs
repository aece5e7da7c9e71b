//! Scenario features end to end: separate plant and controller rates, ramps and sines against
//! the reference filter's analytic response, compare's files, and sweeps.

mod support;

use std::sync::atomic::{AtomicBool, AtomicUsize};

use ce150_sim::scenario::{Disturbance, Program, Segment};
use ce150_sim::sweep::{SweepConfig, run_range, sweep};
use ce150_sim::{Scenario, builtin, metrics, simulate};

use ce150_core::DEG;

fn short(name: &str, duration: f64) -> Scenario {
    Scenario {
        duration,
        ..builtin(name).unwrap()
    }
}

#[test]
fn plant_substeps_converge_and_the_controller_keeps_its_rate() {
    let base = short("nominal", 14.0);
    let run = |substeps| {
        simulate(
            &Scenario {
                substeps,
                ..base.clone()
            },
            None,
        )
        .unwrap()
    };
    let (one, four, sixteen) = (run(1), run(4), run(16));
    assert_eq!(
        one.len(),
        14_000,
        "one record per controller sample whatever the substeps"
    );
    let diff = |a: &ce150_sim::Trace, b: &ce150_sim::Trace| {
        a.q[0]
            .iter()
            .zip(&b.q[0])
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    // The plant's step changes the answer a little and converges: RK4 at 1 ms is already
    // fine, the differences shrink with the substep and stay far below the 0.0022° sse.
    let (d1, d4) = (diff(&one, &sixteen), diff(&four, &sixteen));
    assert!(d1 > 0.0 && d4 > 0.0, "substeps must change the integration");
    assert!(d4 < d1, "{d4} vs {d1}");
    assert!(d1 < 1e-6, "{d1}");
    // A 5 ms controller with the plant at 1 ms: the command is held for 5 plant steps and
    // the loop still tracks.
    let slow = Scenario {
        dt: 5e-3,
        substeps: 5,
        ..base.clone()
    };
    let tr = simulate(&slow, None).unwrap();
    assert_eq!(tr.len(), 2800);
    let m = metrics::axis(&tr, &slow.reference[0], 0, slow.dt, slow.duration);
    assert!(m.sse_max < 0.05 * DEG, "{m:?}");
}

#[test]
fn a_slow_sine_comes_out_as_the_reference_filter_predicts() {
    // The reference filter is ω³/(s + ω)³ with ω = 2 rad/s; the loop follows q_ref closely,
    // so ψ's steady amplitude and phase at 0.05 Hz are the filter's: |H| = (1 + (w/ω)²)^(-3/2),
    // ∠H = −3 atan(w/ω).
    let mut sc = short("nominal", 60.0);
    let (a, f) = (10.0 * DEG, 0.05);
    sc.reference = [
        Program {
            segments: vec![Segment::Sine {
                at: 0.0,
                amplitude: a,
                frequency: f,
            }],
        },
        Program::constant(0.0),
    ];
    let tr = simulate(&sc, None).unwrap();
    let w = 2.0 * std::f64::consts::PI * f;
    let gain = (1.0 + (w / 2.0f64).powi(2)).powf(-1.5);
    let phase = -3.0 * (w / 2.0f64).atan();
    // Fit ψ = c·sin(wt) + s·cos(wt) over the last two periods (t ≥ 20 s).
    let (mut c, mut s, mut k) = (0.0, 0.0, 0.0);
    for (i, &t) in tr.t.iter().enumerate() {
        if t >= 20.0 {
            c += tr.q[0][i] * (w * t).sin();
            s += tr.q[0][i] * (w * t).cos();
            k += 1.0;
        }
    }
    let (c, s) = (2.0 * c / k, 2.0 * s / k);
    let amp = c.hypot(s) / a;
    let ph = s.atan2(c);
    assert!((amp - gain).abs() < 0.02 * gain, "gain {amp} vs {gain}");
    assert!(
        (ph - phase).abs() < 2.0 * DEG,
        "phase {} vs {}°",
        ph / DEG,
        phase / DEG
    );
    // A ramp is followed to its end level.
    sc.reference[0] = Program {
        segments: vec![
            Segment::Hold {
                at: 0.0,
                value: 0.0,
            },
            Segment::Ramp {
                at: 1.0,
                duration: 10.0,
                to: 20.0 * DEG,
            },
        ],
    };
    sc.duration = 20.0;
    let tr = simulate(&sc, None).unwrap();
    assert!((tr.q[0].last().unwrap() - 20.0 * DEG).abs() < 0.01 * DEG);
}

#[test]
fn filtered_noise_torques_reach_the_plant_linearly() {
    // Hovering at (0, 0): anything that moves the azimuth comes from the noise.
    let run = |std: f64| {
        let mut sc = Scenario::new("hover", "", 13.0);
        sc.disturbance[1] = vec![Disturbance::Noise {
            std,
            bandwidth: 2.0,
            seed: 11,
        }];
        simulate(&sc, None).unwrap()
    };
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    let (small, large) = (run(0.25), run(0.5));
    // The applied signal has the asked-for spread (13 s of a 0.5 s correlation time).
    let d = rms(&large.disturbance[1]);
    assert!((d - 0.5).abs() < 0.15, "applied rms {d}");
    // Rejected: the azimuth moves by about a degree, not tens of degrees.
    let (es, el) = (rms(&small.q[1]) / DEG, rms(&large.q[1]) / DEG);
    assert!(el > 0.1 && el < 3.0, "{el}°");
    // Twice the noise, about twice the motion (measured 2.26: the α = 0.75 reaching law and the
    // propeller law are not linear).
    assert!(el / es > 1.6 && el / es < 3.0, "{el} / {es}");
    // The elevation barely notices (only through the coupling).
    assert!(rms(&large.q[0]) / DEG < 0.2 * el);
}

#[test]
fn compare_writes_csv_and_markdown_with_every_preset() {
    let dir = support::fresh_dir("compare-files");
    std::fs::write(dir.join("s.toml"), "base = \"nominal\"\nduration = 3.0\n").unwrap();
    let out = support::cli_in(
        &dir,
        &["compare", "s.toml", "--csv", "t.csv", "--md", "t.md"],
    );
    let (stdout, stderr) = support::text(&out);
    assert!(out.status.success(), "{stderr}");
    let csv = std::fs::read_to_string(dir.join("t.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + 2 * ce150_core::Preset::ALL.len(), "{csv}");
    assert!(lines[0].starts_with("preset,axis,IAE [°s]"));
    for p in ce150_core::Preset::ALL.map(|p| p.name()) {
        assert_eq!(
            lines
                .iter()
                .filter(|l| l.starts_with(&format!("{p},")))
                .count(),
            2
        );
    }
    let md = std::fs::read_to_string(dir.join("t.md")).unwrap();
    let table: String = stdout
        .lines()
        .filter(|l| l.starts_with('|'))
        .map(|l| format!("{l}\n"))
        .collect();
    assert!(md.contains(&table), "the file holds the printed table");
    // The CSV cells are the table's cells.
    let first_row: Vec<&str> = table
        .lines()
        .nth(2)
        .unwrap()
        .split('|')
        .map(str::trim)
        .collect();
    assert_eq!(
        lines[1].split(',').collect::<Vec<_>>(),
        first_row[1..first_row.len() - 1]
    );
    // Not overwritten without --force.
    let again = support::cli_in(&dir, &["compare", "s.toml", "--csv", "t.csv"]);
    assert_eq!(again.status.code(), Some(2));
}

#[test]
fn sweeps_are_deterministic_whatever_the_thread_count() {
    let sc = short("paper-sim", 4.0);
    let cfg = |threads| SweepConfig {
        n: 12,
        uncertainty: 0.3,
        seed: 5,
        preset: None,
        threads,
    };
    let done = AtomicUsize::new(0);
    let a = sweep(&sc, &cfg(1), &done, None);
    let b = sweep(&sc, &cfg(3), &AtomicUsize::new(0), None);
    assert_eq!(done.into_inner(), 12);
    assert_eq!(a, b);
    assert!(!a.cancelled && a.draws.len() == 12);
    // Draw i is the scenario with draw i's parameters: the same numbers run on their own.
    let one = ce150_sim::sweep::run_draw(&sc, &cfg(1), 7, None);
    assert_eq!(one, a.draws[7]);
    // Chunks (as Python's executors send them) put together give the whole sweep.
    let mut chunks = run_range(&sc, &cfg(2), 0..5, &AtomicUsize::new(0), None);
    chunks.extend(run_range(&sc, &cfg(2), 5..12, &AtomicUsize::new(0), None));
    assert_eq!(chunks, a.draws);
    // Different draws differ, all within ±30 %.
    assert_ne!(a.draws[0].relative, a.draws[1].relative);
    assert!(
        a.draws
            .iter()
            .all(|d| d.relative.iter().all(|r| r.abs() <= 0.3))
    );
    let d = a.distribution(0, |m| m.iae);
    assert!(d.median <= d.p95 && d.p95 <= d.worst);
    let w = a.worst().unwrap();
    let wm = w.outcome.as_ref().unwrap();
    assert_eq!(
        wm[0].iae + wm[1].iae,
        a.draws
            .iter()
            .map(|d| {
                let m = d.outcome.as_ref().unwrap();
                m[0].iae + m[1].iae
            })
            .fold(0.0, f64::max)
    );
}

#[test]
fn failing_draws_are_recorded_and_a_cancel_stops_the_sweep() {
    // Every draw of an unrunnable scenario fails with the reason, and the sweep goes on.
    let mut sc = short("nominal", 1.0);
    sc.dt = 0.5;
    let cfg = SweepConfig {
        n: 4,
        uncertainty: 0.3,
        seed: 0,
        preset: None,
        threads: 2,
    };
    let r = sweep(&sc, &cfg, &AtomicUsize::new(0), None);
    assert_eq!(r.draws.len(), 4);
    assert_eq!(r.failures().count(), 4);
    assert!(r.draws[0].outcome.as_ref().unwrap_err().contains("`dt`"));
    assert!(r.worst().is_none());
    // Cancelled before it starts: nothing run, marked cancelled.
    let cancel = AtomicBool::new(true);
    let r = sweep(
        &short("nominal", 1.0),
        &cfg,
        &AtomicUsize::new(0),
        Some(&cancel),
    );
    assert!(r.cancelled && r.draws.is_empty());
}

#[test]
fn the_sweep_command_reports_distributions_and_the_worst_draw() {
    let dir = support::fresh_dir("sweep-cli");
    std::fs::write(dir.join("s.toml"), "base = \"paper-sim\"\nduration = 3.0\n").unwrap();
    let args = [
        "sweep", "s.toml", "-n", "6", "--seed", "3", "--csv", "d.csv",
    ];
    let out = support::cli_in(&dir, &args);
    let (stdout, stderr) = support::text(&out);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stdout.contains("6 of 6 draws, ±30 % parameters, seed 3"),
        "{stdout}"
    );
    assert!(stdout.contains("| elevation | IAE [°s] |"), "{stdout}");
    assert!(
        stdout.contains("worst draw (largest IAE elevation + azimuth)"),
        "{stdout}"
    );
    assert!(stdout.contains("failed draws: 0"), "{stdout}");
    let csv = std::fs::read_to_string(dir.join("d.csv")).unwrap();
    assert_eq!(csv.lines().count(), 7);
    assert_eq!(csv.lines().next().unwrap().split(',').count(), 3 + 17 + 20);
    // Same arguments, same numbers (the timing line aside).
    std::fs::remove_file(dir.join("d.csv")).unwrap();
    let again = support::text(&support::cli_in(&dir, &args)).0;
    let strip = |s: &str| s.lines().skip(1).map(String::from).collect::<Vec<_>>();
    assert_eq!(strip(&stdout), strip(&again));
}

#[cfg(unix)]
#[test]
fn ctrl_c_stops_a_sweep_within_a_second_and_reports_the_draws_so_far() {
    use std::process::{Command, Stdio};
    use std::time::{Duration, Instant};
    let dir = support::fresh_dir("sweep-sigint");
    let child = Command::new(env!("CARGO_BIN_EXE_ce150-sim"))
        .current_dir(&dir)
        .args(["sweep", "paper-sim", "-n", "100000", "--csv", "d.csv"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(700));
    let t = Instant::now();
    assert!(
        Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status()
            .unwrap()
            .success()
    );
    let out = child.wait_with_output().unwrap();
    assert!(t.elapsed() < Duration::from_secs(1), "{:?}", t.elapsed());
    let (stdout, stderr) = support::text(&out);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("interrupted after"), "{stderr}");
    // The draws finished before the signal are reported, and their CSV is complete.
    let done: usize = stdout
        .split(" of 100000 draws")
        .next()
        .and_then(|s| s.rsplit(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{stdout}"));
    assert!(done > 0 && done < 100_000, "{done}");
    assert!(stdout.contains("| elevation | IAE [°s] |"));
    let csv = std::fs::read_to_string(dir.join("d.csv")).unwrap();
    assert_eq!(csv.lines().count(), done + 1);
}
