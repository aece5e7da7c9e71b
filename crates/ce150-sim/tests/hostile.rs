//! Untrusted scenario files and hostile environments: each test reproduces one defect of the
//! red-team pass (issue 21) as it was written, and asserts it is gone. Device nodes are private
//! `mknod` copies in a test folder, never the system's.

mod support;

use std::os::unix::fs::FileTypeExt;
use std::path::Path;
use std::process::{Command, Stdio};

use support::{cli_in, entries, fresh_dir, text};

/// A short run (0.2 s of `nominal`), written as a file into `dir`.
fn short_scenario(dir: &Path, name: &str) -> String {
    let file = format!("{}.toml", name.replace(['/', '\n'], "_"));
    let body = format!("base = \"nominal\"\nname = {name:?}\nduration = 0.2\n");
    std::fs::write(dir.join(&file), body).unwrap();
    file
}

/// A character device with the numbers of /dev/null at `path`, if this process may make one.
fn private_null(path: &Path) -> bool {
    Command::new("mknod")
        .arg(path)
        .args(["c", "1", "3"])
        .status()
        .is_ok_and(|s| s.success())
}

#[test]
fn force_never_replaces_a_device_or_a_symbolic_link() {
    let dir = fresh_dir("hostile-force");
    let sc = short_scenario(&dir, "short");
    let dev = dir.join("null");
    if private_null(&dev) {
        // Written through, as `> /dev/null` would be: the node stays a device.
        let out = cli_in(&dir, &["run", &sc, "--out", "null", "--force"]);
        assert!(out.status.success(), "{:?}", text(&out));
        let ty = dev.symlink_metadata().unwrap().file_type();
        assert!(ty.is_char_device(), "the device was replaced: {ty:?}");
    } else {
        eprintln!("mknod refused (not root?): device case not tried");
    }
    // A link to a regular file is refused, with or without --force, before any work.
    std::fs::write(dir.join("real.csv"), "keep me").unwrap();
    std::os::unix::fs::symlink("real.csv", dir.join("link.csv")).unwrap();
    let out = cli_in(&dir, &["compare", &sc, "--csv", "link.csv", "--force"]);
    let (stdout, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("symbolic link"), "{stderr}");
    assert!(stdout.is_empty(), "it ran before refusing: {stdout}");
    assert!(
        dir.join("link.csv")
            .symlink_metadata()
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("real.csv")).unwrap(),
        "keep me"
    );
    // A folder as --out fails up front and leaves no temporary beside it.
    std::fs::create_dir(dir.join("folder.mcap")).unwrap();
    let out = cli_in(&dir, &["run", &sc, "--out", "folder.mcap", "--force"]);
    assert_eq!(out.status.code(), Some(2), "{:?}", text(&out));
    assert!(text(&out).1.contains("is a directory"));
    assert!(
        !entries(&dir).iter().any(|e| e.ends_with(".tmp")),
        "{:?}",
        entries(&dir)
    );
}

#[test]
fn scenario_names_cannot_steer_the_default_log_out_of_runs() {
    let dir = fresh_dir("hostile-name");
    let work = dir.join("work");
    std::fs::create_dir(&work).unwrap();
    for name in [
        "../../escape",
        "/tmp/ce150-absolute",
        "two\nlines",
        ".hidden",
    ] {
        let sc = short_scenario(&work, name);
        let out = cli_in(&work, &["run", &sc]);
        assert!(out.status.success(), "{name:?}: {:?}", text(&out));
    }
    // Everything landed in runs/, under names of the safe set [A-Za-z0-9._-], none hidden.
    assert_eq!(entries(&dir), ["work"]);
    let logs = entries(&work.join("runs"));
    assert_eq!(logs.len(), 4, "{logs:?}");
    for l in &logs {
        assert!(!l.starts_with('.'), "{l}");
        assert!(
            l.chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-')),
            "{l}"
        );
    }
    assert!(!Path::new("/tmp/ce150-absolute-actuator-aware.mcap").exists());
}

#[test]
fn a_closed_or_full_stdout_loses_no_file_and_never_panics() {
    let dir = fresh_dir("hostile-stdout");
    let sc = short_scenario(&dir, "short");
    // `run … --out x.mcap | true`: the reader is gone before anything is printed.
    let mut child = Command::new(env!("CARGO_BIN_EXE_ce150-sim"))
        .current_dir(&dir)
        .args(["run", &sc, "--out", "x.mcap"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_ne!(out.status.code(), Some(101), "panicked: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(dir.join("x.mcap").exists(), "the log was lost");
    // `compare --csv c.csv > /dev/full` and `list > /dev/full`: one clear line, exit 1.
    let full = dir.join("full");
    let Ok(status) = Command::new("mknod")
        .arg(&full)
        .args(["c", "1", "7"])
        .status()
    else {
        return;
    };
    if !status.success() {
        eprintln!("mknod refused (not root?): full-disk stdout not tried");
        return;
    }
    for args in [vec!["compare", sc.as_str(), "--csv", "c.csv"], vec!["list"]] {
        let out = Command::new(env!("CARGO_BIN_EXE_ce150-sim"))
            .current_dir(&dir)
            .args(&args)
            .stdout(std::fs::File::options().write(true).open(&full).unwrap())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(
            stderr.contains("cannot write to standard output"),
            "{stderr}"
        );
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
    }
    assert!(dir.join("c.csv").exists(), "the table was lost");
}

#[test]
fn scenario_paths_that_are_not_regular_files_are_refused_at_once() {
    let dir = fresh_dir("hostile-load");
    // `run /dev/zero` grew without bound; a FIFO blocked with signals swallowed.
    let fifo = dir.join("pipe.toml");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    for path in ["/dev/zero", "pipe.toml", "."] {
        let out = cli_in(&dir, &["run", path, "--no-log"]);
        let (_, stderr) = text(&out);
        assert_eq!(out.status.code(), Some(2), "{path}: {stderr}");
        assert!(stderr.contains("not a regular file"), "{path}: {stderr}");
    }
    // Larger than the cap (4 MiB): refused, not parsed.
    let big = dir.join("big.toml");
    let mut body = String::from("duration = 1.0\n");
    body.push_str(&"# padding\n".repeat(500_000));
    std::fs::write(&big, body).unwrap();
    let out = cli_in(&dir, &["run", "big.toml", "--no-log"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out).1.contains("larger than 4 MiB"),
        "{:?}",
        text(&out)
    );
}

#[test]
fn every_output_is_opened_before_the_work() {
    let dir = fresh_dir("hostile-late");
    let sc = short_scenario(&dir, "short");
    for args in [
        vec![
            "sweep",
            sc.as_str(),
            "-n",
            "3",
            "--csv",
            "/nonexistent/d.csv",
        ],
        vec!["compare", sc.as_str(), "--md", "/nonexistent/c.md"],
        vec!["run", sc.as_str(), "--out", "/nonexistent/x.mcap"],
    ] {
        let out = cli_in(&dir, &args);
        let (stdout, stderr) = text(&out);
        assert!(!out.status.success(), "{args:?}");
        // Nothing was computed: no table was printed.
        assert!(stdout.is_empty(), "{args:?} ran before failing: {stdout}");
        assert!(stderr.contains("/nonexistent/"), "{stderr}");
    }
    // --csv and --md naming one file: refused up front, nothing written.
    let out = cli_in(
        &dir,
        &["compare", &sc, "--csv", "t", "--md", "t", "--force"],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out).1.contains("name the same file"),
        "{:?}",
        text(&out)
    );
    assert!(!dir.join("t").exists());
}

#[test]
fn temporaries_of_killed_processes_are_removed_by_the_next_run() {
    let dir = fresh_dir("hostile-stale");
    let sc = short_scenario(&dir, "short");
    std::fs::create_dir(dir.join("runs")).unwrap();
    // A process id above Linux's largest possible one (2²²) cannot be running.
    let stale = dir.join("runs/.short-actuator-aware.mcap.4194305-0.tmp");
    std::fs::write(&stale, "half a log").unwrap();
    let mine = dir.join("runs/notes.txt");
    std::fs::write(&mine, "not ours").unwrap();
    let out = cli_in(&dir, &["run", &sc]);
    assert!(out.status.success(), "{:?}", text(&out));
    assert!(!stale.exists(), "the stale temporary is still there");
    assert!(mine.exists(), "a file that is not a temporary was removed");
}

#[test]
fn impossible_settings_are_refused_with_a_short_line_at_the_key() {
    let dir = fresh_dir("hostile-values");
    for (body, key) in [
        // Below dt/2: zero samples, all-zero metrics.
        ("duration = 1e-4\n", "`duration`"),
        // A hold far beyond the stops made every metric infinite.
        (
            "duration = 1\n[[reference.elevation]]\nat = 0.0\nhold_deg = 1e308\n",
            "hold_deg",
        ),
        // A start azimuth far beyond the stops was accepted.
        (
            "duration = 1\n[initial]\nstate = \"trimmed\"\nazimuth_deg = 1e300\n",
            "initial.azimuth_deg",
        ),
        // dt = 1e-300 blamed `duration` in 416 characters.
        ("duration = 1\ndt = 1e-300\n", "`dt`"),
        // A deviation that makes the plant invalid had no position.
        (
            "duration = 1\n[plant.deviation]\nmgl = 10.0\n",
            "plant.deviation.mgl",
        ),
    ] {
        std::fs::write(dir.join("s.toml"), body).unwrap();
        let out = cli_in(&dir, &["run", "s.toml", "--no-log"]);
        let (stdout, stderr) = text(&out);
        assert_eq!(out.status.code(), Some(2), "{body:?}: {stdout}{stderr}");
        assert!(stderr.contains(key), "{body:?}: {stderr}");
        assert!(
            stderr.starts_with("ce150-sim: s.toml:"),
            "no position: {stderr}"
        );
        assert!(stderr.len() < 200, "{} characters: {stderr}", stderr.len());
    }
}

#[test]
fn control_characters_in_a_scenario_file_stay_escaped_in_its_error() {
    let dir = fresh_dir("hostile-escape");
    // The fuzzer's find: a TOML escape puts a newline into the preset's name.
    std::fs::write(
        dir.join("crash.toml"),
        "duration = 1\n[controller]\npreset = \"ac\\nnnnn\\u001b[2J\"\n",
    )
    .unwrap();
    let out = cli_in(&dir, &["run", "crash.toml", "--no-log"]);
    let (_, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains(r"ac\nnnnn"), "{stderr}");
    assert!(!stderr.contains('\u{1b}'), "{stderr}");
}

#[test]
fn every_kind_of_user_string_is_escaped_in_its_one_line_error() {
    let dir = fresh_dir("hostile-kinds");
    let bad = "a\nb\u{1b}[2J\u{7}";
    // From the command line: a preset and a channel name.
    for args in [
        vec!["run", "nominal", "--no-log", "--preset", bad],
        vec!["run", "nominal", "--out", "x.mcap", "--channels", bad],
    ] {
        let out = cli_in(&dir, &args);
        let (_, stderr) = text(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(
            !stderr.chars().any(|c| c.is_control() && c != '\n'),
            "{stderr:?}"
        );
    }
    // From a file: a gain key, a parameter key, a base scenario, a fault kind.
    for body in [
        "duration = 1\n[controller.elevation]\n\"k\\nx\\u001b\" = 1.0\n",
        "duration = 1\n[plant.deviation]\n\"m\\ngl\\u0007\" = 0.1\n",
        "base = \"nom\\ninal\\u001b\"\n",
        "duration = 1\n[[fault]]\nkind = \"n\\nan\"\nat = 0.0\nduration = 1.0\n",
    ] {
        std::fs::write(dir.join("k.toml"), body).unwrap();
        let out = cli_in(&dir, &["run", "k.toml", "--no-log"]);
        let (_, stderr) = text(&out);
        assert_eq!(out.status.code(), Some(2), "{body}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{body}: {stderr}");
        assert!(
            !stderr.chars().any(|c| c.is_control() && c != '\n'),
            "{stderr:?}"
        );
        assert!(
            stderr.contains("\\n"),
            "the newline is not shown escaped: {stderr}"
        );
    }
}
