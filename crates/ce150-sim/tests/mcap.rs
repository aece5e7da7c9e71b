//! MCAP logs read back with the `mcap` crate: every topic, count, schema, time stamp and
//! metadata record; files appear whole or not at all.

mod support;

use std::collections::BTreeMap;

use ce150_sim::log::METRICS_TOPIC;
use ce150_sim::metrics::METRICS;

/// A short scenario file (3 s, so the test is quick) based on paper-sim.
const SHORT: &str = "base = \"paper-sim\"\nname = \"short\"\nduration = 3.0\n";

#[test]
fn a_run_log_has_every_topic_schema_sample_and_record() {
    let dir = support::fresh_dir("mcap-roundtrip");
    std::fs::write(dir.join("short.toml"), SHORT).unwrap();
    let out = support::cli_in(&dir, &["run", "short.toml", "--out", "log.mcap"]);
    let (stdout, stderr) = support::text(&out);
    assert!(out.status.success(), "{stderr}");
    assert!(stdout.contains("log: log.mcap (3000 samples)"), "{stdout}");
    assert_eq!(support::entries(&dir), ["log.mcap", "short.toml"]);

    let bytes = std::fs::read(dir.join("log.mcap")).unwrap();
    let n = 3000;
    let mut per_topic: BTreeMap<String, Vec<(u64, serde_json::Value)>> = BTreeMap::new();
    let mut schemas = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m
            .channel
            .schema
            .as_ref()
            .expect("every channel has a schema");
        assert_eq!(schema.encoding, "jsonschema");
        assert_eq!(m.channel.message_encoding, "json");
        let s: serde_json::Value = serde_json::from_slice(&schema.data).unwrap();
        schemas.insert(m.channel.topic.clone(), s);
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        per_topic
            .entry(m.channel.topic.clone())
            .or_default()
            .push((m.log_time, v));
    }
    // Every channel of the table but the time is a field of its topic, named as in the table.
    let topics = ce150_sim::trace::topics();
    let mut expected: Vec<String> = topics.iter().map(|t| t.0.to_string()).collect();
    expected.push(METRICS_TOPIC.into());
    expected.sort();
    assert_eq!(per_topic.keys().cloned().collect::<Vec<_>>(), expected);
    let fields: usize = topics.iter().map(|t| t.1.len()).sum();
    assert_eq!(fields, ce150_sim::CHANNELS.len() - 1, "every channel but t");
    for (topic, channels) in &topics {
        let msgs = &per_topic[*topic];
        assert_eq!(msgs.len(), n, "{topic}");
        let schema = &schemas[*topic];
        let props = schema["properties"].as_object().unwrap();
        let names: Vec<&str> = channels.iter().map(|c| c.name).collect();
        let mut got: Vec<&str> = props.keys().map(String::as_str).collect();
        got.sort_unstable();
        let mut want = names.clone();
        want.sort_unstable();
        assert_eq!(got, want, "{topic}");
        for (k, (ns, v)) in msgs.iter().enumerate() {
            // Log time is simulated time in ns: sample k at k ms.
            assert_eq!(*ns, k as u64 * 1_000_000, "{topic}");
            let obj = v.as_object().unwrap();
            assert_eq!(obj.len(), names.len());
            for (name, p) in props {
                let want = p["type"].as_str().unwrap();
                let ok = match want {
                    "number" => obj[name].is_number(),
                    "boolean" => obj[name].is_boolean(),
                    _ => false,
                };
                assert!(ok, "{topic} {name}: {} is not {want}", obj[name]);
            }
        }
    }
    // The state starts trimmed at rest at (0, 0) and follows the first step to +40°.
    let state = &per_topic["/state"];
    assert_eq!(state[0].1["elevation"], 0.0);
    let r = &per_topic["/reference"];
    assert!(
        (r[2000].1["elevation_reference"].as_f64().unwrap() - 40f64.to_radians()).abs() < 1e-12
    );
    // The gust applied: 2 sin(0.5 t) + 2 sin(50 t) at t = 1 s.
    let d = per_topic["/disturbance"][1000].1["elevation_disturbance"]
        .as_f64()
        .unwrap();
    assert!(
        (d - (2.0 * 0.5f64.sin() + 2.0 * 50f64.sin())).abs() < 1e-12,
        "{d}"
    );

    // The metrics message at the end equals what the library computes for the same run.
    let metrics_msgs = &per_topic[METRICS_TOPIC];
    assert_eq!(metrics_msgs.len(), 1);
    assert_eq!(metrics_msgs[0].0, (n as u64 - 1) * 1_000_000);
    let sc = ce150_sim::file::load(&dir.join("short.toml")).unwrap();
    let tr = ce150_sim::simulate(&sc, None).unwrap();
    let m0 = ce150_sim::metrics::axis(&tr, &sc.reference[0], 0, sc.dt, sc.duration);
    assert_eq!(metrics_msgs[0].1["elevation_iae"].as_f64().unwrap(), m0.iae);
    assert_eq!(
        metrics_msgs[0].1.as_object().unwrap().len(),
        2 * METRICS.len()
    );
    // The log's state is the library's trace, bit for bit (JSON keeps the shortest exact form).
    for k in [0, 1234, n - 1] {
        assert_eq!(state[k].1["azimuth"].as_f64().unwrap(), tr.q[1][k]);
        assert_eq!(
            per_topic["/command"][k].1["u1"].as_f64().unwrap(),
            tr.u[0][k]
        );
    }

    // Metadata records and compressed chunks, at the record level.
    let mut meta = BTreeMap::new();
    let mut chunks = 0;
    for rec in mcap::read::LinearReader::new(&bytes).unwrap() {
        match rec.unwrap() {
            mcap::records::Record::Metadata(m) => {
                meta.insert(m.name.clone(), m.metadata.clone());
            }
            mcap::records::Record::Chunk { header, .. } => {
                assert_eq!(header.compression, "zstd");
                chunks += 1;
            }
            _ => {}
        }
    }
    assert!(chunks > 0);
    assert_eq!(
        meta.keys().cloned().collect::<Vec<_>>(),
        [
            "metrics",
            "nominal_parameters",
            "plant_parameters",
            "scenario"
        ]
    );
    assert_eq!(meta["scenario"]["name"], "short");
    assert_eq!(meta["scenario"]["preset"], "actuator-aware");
    let a_psi = format!("{:?}", ce150_core::Params::default().a_psi);
    assert_eq!(meta["nominal_parameters"]["a_psi"], a_psi);
    assert_ne!(meta["plant_parameters"]["a_psi"], a_psi, "±30 % draw");
    assert_eq!(meta["metrics"].len(), 20);
    // Compression: under half the JSON text (full-precision floats compress about 2.2×).
    let raw: usize = per_topic
        .values()
        .flatten()
        .map(|(_, v)| v.to_string().len())
        .sum();
    assert!(
        bytes.len() * 2 < raw,
        "{} bytes for {raw} of JSON",
        bytes.len()
    );
}

#[test]
fn existing_files_are_kept_unless_forced_and_defaults_never_collide() {
    let dir = support::fresh_dir("mcap-force");
    std::fs::write(dir.join("short.toml"), SHORT).unwrap();
    std::fs::write(dir.join("log.mcap"), b"precious").unwrap();
    let out = support::cli_in(&dir, &["run", "short.toml", "--out", "log.mcap"]);
    let (stdout, stderr) = support::text(&out);
    assert_eq!(out.status.code(), Some(2));
    assert!(stdout.is_empty(), "refused before running: {stdout}");
    assert!(
        stderr.contains("log.mcap exists") && stderr.contains("--force"),
        "{stderr}"
    );
    assert_eq!(std::fs::read(dir.join("log.mcap")).unwrap(), b"precious");

    let out = support::cli_in(&dir, &["run", "short.toml", "--out", "log.mcap", "--force"]);
    assert!(out.status.success());
    assert!(
        std::fs::read(dir.join("log.mcap"))
            .unwrap()
            .starts_with(b"\x89MCAP0\r\n")
    );

    // Without --out: runs/NAME-PRESET.mcap, then -2, -3: never overwritten, never refused.
    for _ in 0..2 {
        assert!(
            support::cli_in(&dir, &["run", "short.toml"])
                .status
                .success()
        );
    }
    assert_eq!(
        support::entries(&dir.join("runs")),
        ["short-actuator-aware-2.mcap", "short-actuator-aware.mcap"]
    );
    assert_eq!(support::entries(&dir), ["log.mcap", "runs", "short.toml"]);
}

#[test]
fn an_unwritable_target_gives_a_clear_error_and_leaves_nothing() {
    let dir = support::fresh_dir("mcap-unwritable");
    std::fs::write(dir.join("short.toml"), SHORT).unwrap();
    let out = support::cli_in(
        &dir,
        &["run", "short.toml", "--out", "no/such/dir/log.mcap"],
    );
    let (_, stderr) = support::text(&out);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.starts_with("ce150-sim: cannot write no/such/dir/log.mcap"),
        "{stderr}"
    );
    assert_eq!(stderr.lines().count(), 1);
    assert_eq!(support::entries(&dir), ["short.toml"]);
}

#[cfg(unix)]
#[test]
fn an_interrupted_run_leaves_no_file_and_no_temporary() {
    use std::process::{Command, Stdio};
    use std::time::{Duration, Instant};
    let dir = support::fresh_dir("mcap-sigint");
    // 20 simulated minutes: about 0.6 s of simulation, then some 11 s of writing the log (on
    // the 2-core VM), so the first signal lands mid-run and the others mid-write even on a
    // machine several times faster.
    std::fs::write(dir.join("long.toml"), "base = \"rig\"\nduration = 1200.0\n").unwrap();
    for (signal, delay_ms) in [("INT", 100), ("TERM", 1000), ("INT", 2000)] {
        let child = Command::new(env!("CARGO_BIN_EXE_ce150-sim"))
            .current_dir(&dir)
            .args(["run", "long.toml", "--out", "log.mcap"])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(delay_ms));
        let t = Instant::now();
        let ok = Command::new("kill")
            .args([format!("-{signal}"), child.id().to_string()])
            .status()
            .unwrap();
        assert!(ok.success());
        let out = child.wait_with_output().unwrap();
        let stopped = t.elapsed();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            stopped < Duration::from_secs(1),
            "{signal}: took {stopped:?}"
        );
        assert_eq!(out.status.code(), Some(130), "{signal}: {stderr}");
        assert!(stderr.contains("interrupted"), "{stderr}");
        assert_eq!(
            support::entries(&dir),
            ["long.toml"],
            "{signal} after {delay_ms} ms"
        );
    }
}

#[cfg(target_os = "linux")]
#[test]
fn a_full_disk_or_a_read_only_place_gives_a_clear_error_and_no_file() {
    use std::process::Command;
    let dir = support::fresh_dir("mcap-full");
    // A full disk, as the writer sees it: a 100 KiB file-size limit (RLIMIT_FSIZE) with
    // SIGXFSZ ignored, so writes fail with EFBIG part-way through the log.
    let exe = env!("CARGO_BIN_EXE_ce150-sim");
    let out = Command::new("bash")
        .current_dir(&dir)
        .args([
            "-c",
            &format!("trap '' XFSZ; ulimit -f 100; exec '{exe}' run nominal --out log.mcap"),
        ])
        .output()
        .unwrap();
    let (_, stderr) = support::text(&out);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("cannot write log.mcap") && stderr.contains("File too large"),
        "{stderr}"
    );
    assert!(
        support::entries(&dir).is_empty(),
        "{:?}",
        support::entries(&dir)
    );
    // A place nothing can be created in, even by root (sysfs): refused before the run.
    let out = support::cli_in(&dir, &["run", "nominal", "--out", "/sys/ce150-test.mcap"]);
    let (stdout, stderr) = support::text(&out);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stdout.is_empty(), "failed before running: {stdout}");
    assert!(
        stderr.starts_with("ce150-sim: cannot write /sys/ce150-test.mcap: "),
        "{stderr}"
    );
}
