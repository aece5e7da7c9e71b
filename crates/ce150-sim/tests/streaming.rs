//! Runs of any length and many at once (issue 19): the log streams as the run goes, so memory
//! does not grow with the duration; runs started together in one folder each get a log; logs can
//! be decimated and cut to some channels with the metrics still at the full rate.

mod support;

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use support::{cli_in, entries, fresh_dir, text};

fn spawn_in(dir: &Path, args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_ce150-sim"))
        .current_dir(dir)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Peak resident memory of a running child, kB (VmHWM), polled until it exits.
fn peak_rss_kb(mut child: Child) -> (u64, std::process::Output) {
    let status = format!("/proc/{}/status", child.id());
    let mut peak = 0;
    loop {
        if let Ok(s) = std::fs::read_to_string(&status)
            && let Some(line) = s.lines().find(|l| l.starts_with("VmHWM:"))
        {
            let kb: u64 = line
                .split_whitespace()
                .nth(1)
                .and_then(|v| v.parse().ok())
                .unwrap_or(0);
            peak = peak.max(kb);
        }
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    (peak, child.wait_with_output().unwrap())
}

#[test]
fn memory_does_not_grow_with_the_duration() {
    let dir = fresh_dir("stream-memory");
    let mut peaks = Vec::new();
    for seconds in [30, 600] {
        std::fs::write(
            dir.join("long.toml"),
            format!("base = \"nominal\"\nname = \"long\"\nduration = {seconds}.0\n"),
        )
        .unwrap();
        let out = format!("long-{seconds}.mcap");
        let child = spawn_in(
            &dir,
            &["run", "long.toml", "--out", &out, "--channels", "/state"],
        );
        let (peak, output) = peak_rss_kb(child);
        assert!(output.status.success(), "{:?}", text(&output));
        let (stdout, _) = text(&output);
        assert!(
            stdout.contains(&format!("({} samples)", seconds * 1000)),
            "{stdout}"
        );
        peaks.push(peak);
    }
    // A whole trace of 600 s is 600 000 × 28 × 8 B = 134 MB; streamed, the peak stays that of a
    // 30 s run (within a few MB of allocator noise), far below the trace.
    assert!(peaks[1] < 60_000, "600 s peaked at {} kB", peaks[1]);
    assert!(
        peaks[1] < peaks[0] + 8_000,
        "30 s: {} kB, 600 s: {} kB",
        peaks[0],
        peaks[1]
    );
}

#[test]
fn eight_runs_started_at_once_in_one_folder_give_eight_logs_and_no_temporary() {
    let dir = fresh_dir("stream-eight");
    std::fs::write(
        dir.join("short.toml"),
        "base = \"nominal\"\nname = \"short\"\nduration = 2.0\n",
    )
    .unwrap();
    let children: Vec<Child> = (0..8)
        .map(|_| spawn_in(&dir, &["run", "short.toml"]))
        .collect();
    for c in children {
        let out = c.wait_with_output().unwrap();
        assert!(out.status.success(), "{:?}", text(&out));
    }
    let logs = entries(&dir.join("runs"));
    assert_eq!(logs.len(), 8, "{logs:?}");
    assert!(
        logs.iter()
            .all(|l| l.ends_with(".mcap") && !l.starts_with('.')),
        "{logs:?}"
    );
    for l in &logs {
        let bytes = std::fs::read(dir.join("runs").join(l)).unwrap();
        let n = mcap::MessageStream::new(&bytes).unwrap().count();
        assert_eq!(n, 6 * 2000 + 1, "{l}: {n} messages");
    }
}

#[test]
fn an_explicit_target_another_run_is_writing_fails_before_the_run() {
    let dir = fresh_dir("stream-reserved");
    std::fs::write(
        dir.join("long.toml"),
        "base = \"nominal\"\nname = \"long\"\nduration = 120.0\n",
    )
    .unwrap();
    let first = spawn_in(&dir, &["run", "long.toml", "--out", "x.mcap"]);
    let lock = dir.join(".x.mcap.lock");
    let start = Instant::now();
    while !lock.exists() {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "no reservation appeared"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    let out = cli_in(&dir, &["run", "long.toml", "--out", "x.mcap", "--force"]);
    let (stdout, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("being written by another run"), "{stderr}");
    assert!(stdout.is_empty(), "it ran before failing: {stdout}");
    let first = first.wait_with_output().unwrap();
    assert!(first.status.success(), "{:?}", text(&first));
    assert_eq!(entries(&dir), ["long.toml", "x.mcap"]);
}

#[test]
fn a_decimated_log_of_some_channels_keeps_full_rate_metrics() {
    let dir = fresh_dir("stream-decimated");
    std::fs::write(
        dir.join("s.toml"),
        "base = \"nominal\"\nname = \"s\"\nduration = 5.0\n",
    )
    .unwrap();
    let full = cli_in(&dir, &["run", "s.toml", "--out", "full.mcap"]);
    assert!(full.status.success());
    let dec = cli_in(
        &dir,
        &[
            "run",
            "s.toml",
            "--out",
            "dec.mcap",
            "--log-rate",
            "100",
            "--channels",
            "elevation,/command",
        ],
    );
    let (stdout, stderr) = text(&dec);
    assert!(dec.status.success(), "{stderr}");
    assert!(stdout.contains("(500 samples)"), "{stdout}");
    // The same table: the metrics are computed at the full rate.
    let table = |o: &std::process::Output| -> Vec<String> {
        text(o)
            .0
            .lines()
            .filter(|l| l.starts_with('|'))
            .map(String::from)
            .collect()
    };
    assert_eq!(table(&full), table(&dec));
    let bytes = std::fs::read(dir.join("dec.mcap")).unwrap();
    let mut topics = std::collections::BTreeMap::<String, usize>::new();
    let mut state_fields = None;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        *topics.entry(m.channel.topic.clone()).or_default() += 1;
        if m.channel.topic == "/state" {
            let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            state_fields = Some(v.as_object().unwrap().keys().cloned().collect::<Vec<_>>());
            // Every 10th sample: 10 ms apart.
            assert_eq!(m.log_time % 10_000_000, 0, "{}", m.log_time);
        }
    }
    assert_eq!(topics["/state"], 500);
    assert_eq!(topics["/command"], 500);
    assert_eq!(topics["/metrics"], 1);
    assert_eq!(topics.len(), 3, "{topics:?}");
    assert_eq!(state_fields.unwrap(), ["elevation"]);
}

#[test]
fn bad_log_options_are_one_line_and_write_nothing() {
    let dir = fresh_dir("stream-bad");
    for (args, words) in [
        (
            vec!["--log-rate", "3000"],
            "sample rate 1000 Hz divided by a whole number",
        ),
        (vec!["--log-rate", "300"], "divided by a whole number"),
        (vec!["--log-every", "0"], "at least 1"),
        (
            vec!["--log-every", "2", "--log-rate", "10"],
            "exclude each other",
        ),
        (
            vec!["--channels", "elevation,bogus"],
            "unknown channel \"bogus\"",
        ),
    ] {
        let mut a = vec!["run", "nominal", "--out", "x.mcap"];
        a.extend(&args);
        let out = cli_in(&dir, &a);
        let (_, stderr) = text(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(words), "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
    }
    // A log far larger than any disk: refused before the run.
    std::fs::write(
        dir.join("huge.toml"),
        "base = \"nominal\"\nduration = 1e8\n",
    )
    .unwrap();
    let out = cli_in(&dir, &["run", "huge.toml", "--out", "huge.mcap"]);
    let (stdout, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("GB free"), "{stderr}");
    assert!(stdout.is_empty());
    assert_eq!(entries(&dir), ["huge.toml"]);
}

#[test]
fn online_metrics_equal_the_metrics_of_the_recorded_trace_bit_for_bit() {
    for name in ce150_sim::builtin::NAMES {
        let mut sc = ce150_sim::builtin(name).unwrap();
        sc.duration = sc.duration.min(20.0);
        let streamed = ce150_sim::run_summary(&sc, None, None).unwrap();
        let tr = ce150_sim::simulate(&sc, None).unwrap();
        for a in 0..2 {
            let offline = ce150_sim::metrics::axis(&tr, &sc.reference[a], a, sc.dt, sc.duration);
            assert_eq!(streamed.metrics[a], offline, "{name} axis {a}");
        }
        assert_eq!(streamed.samples, tr.len());
    }
}

#[test]
fn injected_sensor_faults_are_counted_and_every_nan_is_rejected() {
    let dir = fresh_dir("stream-faults");
    // NaN bursts of 4.5 ms (5 samples) every second on both axes, from t = 1 s, over 10 s.
    std::fs::write(
        dir.join("f.toml"),
        "base = \"nominal\"\nname = \"f\"\nduration = 10.0\n\
         [[fault]]\nkind = \"nan\"\nat = 1.0\nduration = 0.0045\nevery = 1.0\n",
    )
    .unwrap();
    let sc = ce150_sim::file::load(&dir.join("f.toml")).unwrap();
    let s = ce150_sim::run_summary(&sc, None, None).unwrap();
    // Sample times k·1 ms in [1 + j, 1 + j + 0.0045): 5 samples a burst, 9 bursts (j = 0..8).
    assert_eq!(s.injected, 45, "{s:?}");
    assert!(s.rejected >= s.injected, "{s:?}");
    let out = cli_in(&dir, &["run", "f.toml", "--no-log"]);
    assert!(
        text(&out).0.contains("with an injected sensor fault"),
        "{:?}",
        text(&out)
    );
    for (body, words) in [
        (
            "[[fault]]\nkind = \"fire\"\nat = 1.0\nduration = 1.0\n",
            "unknown fault kind \"fire\"",
        ),
        (
            "[[fault]]\nkind = \"nan\"\naxis = \"roll\"\nat = 1.0\nduration = 1.0\n",
            "unknown axis",
        ),
        (
            "[[fault]]\nkind = \"stuck\"\nat = 1.0\nduration = 2.0\nevery = 1.0\n",
            "fault[0].every",
        ),
        (
            "[[fault]]\nkind = \"nan\"\nat = -1.0\nduration = 1.0\n",
            "fault[0].at",
        ),
    ] {
        std::fs::write(dir.join("bad.toml"), format!("duration = 5.0\n{body}")).unwrap();
        let out = cli_in(&dir, &["run", "bad.toml", "--no-log"]);
        let (_, stderr) = text(&out);
        assert_eq!(out.status.code(), Some(2), "{body}: {stderr}");
        assert!(stderr.contains(words), "{body}: {stderr}");
        assert!(stderr.starts_with("ce150-sim: bad.toml:"), "{stderr}");
    }
}

#[test]
fn a_lost_command_link_holds_the_motors_and_the_loop_recovers() {
    // 200 ms without commands reaching the motors, 1 s into the first step of `nominal`.
    let clean = ce150_sim::builtin("nominal").unwrap();
    let clean = ce150_sim::Scenario {
        duration: 12.0,
        ..clean
    };
    let mut lost = clean.clone();
    lost.faults.push(ce150_sim::scenario::SensorFault {
        kind: ce150_sim::scenario::FaultKind::CommandLoss,
        axis: None,
        at: 1.0,
        duration: 0.2,
        every: None,
    });
    let a = ce150_sim::simulate(&clean, None).unwrap();
    let b = ce150_sim::simulate(&lost, None).unwrap();
    // Identical before the loss; during it the plant answers held commands, so it departs.
    assert_eq!(a.q[0][..1000], b.q[0][..1000]);
    let during = (1000..1200)
        .map(|k| (a.q[0][k] - b.q[0][k]).abs())
        .fold(0.0, f64::max);
    let later = (1200..1700)
        .map(|k| (a.q[0][k] - b.q[0][k]).abs())
        .fold(0.0, f64::max);
    assert!(during > 0.0 && later > during, "{during} {later}");
    // The controller never learns of it and brings the rig back: within 0.1° by the end.
    let end = (a.q[0][11_999] - b.q[0][11_999]).abs();
    assert!(
        end < 0.1f64.to_radians(),
        "{} deg apart at 12 s",
        end.to_degrees()
    );
    let s = ce150_sim::run_summary(&lost, None, None).unwrap();
    assert_eq!(s.injected, 0, "a lost link is not a sensor fault");
}

#[test]
fn the_program_cursor_gives_program_at_bit_for_bit() {
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/example.toml");
    let mut scenarios: Vec<ce150_sim::Scenario> = ce150_sim::builtin::NAMES
        .iter()
        .map(|n| ce150_sim::builtin(n).unwrap())
        .collect();
    scenarios.push(ce150_sim::file::load(Path::new(example)).unwrap());
    for sc in &scenarios {
        for p in &sc.reference {
            let mut c = p.cursor();
            let times = (0..70_000)
                .map(|k| k as f64 * 1e-3 - 1.0)
                .chain([5.0, 3.0, 60.0, 0.0]);
            for t in times {
                assert_eq!(c.at(t).to_bits(), p.at(t).to_bits(), "{} at {t}", sc.name);
            }
        }
    }
}

#[test]
fn a_pulse_is_the_sum_of_its_steps() {
    // One `pulse` term against the pairs of steps it stands for: the same run, bit for bit.
    let mut steps = ce150_sim::builtin("nominal").unwrap();
    steps.duration = 20.0;
    let mut pulse = steps.clone();
    for c in 0..4 {
        let t = 1.0 + 5.0 * f64::from(c);
        steps.disturbance[0].push(ce150_sim::scenario::Disturbance::Step { at: t, value: 3.0 });
        steps.disturbance[0].push(ce150_sim::scenario::Disturbance::Step {
            at: t + 0.25,
            value: -3.0,
        });
    }
    pulse.disturbance[0].push(ce150_sim::scenario::Disturbance::Pulse {
        at: 1.0,
        duration: 0.25,
        every: 5.0,
        value: 3.0,
    });
    let (a, b) = (
        ce150_sim::simulate(&steps, None).unwrap(),
        ce150_sim::simulate(&pulse, None).unwrap(),
    );
    assert_eq!(a.disturbance[0], b.disturbance[0]);
    assert_eq!(a.q, b.q);
}
