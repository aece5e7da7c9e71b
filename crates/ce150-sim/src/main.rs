//! `ce150-sim`: run scenarios (built-in or TOML), compare the controller presets, sweep over
//! parameter draws, and write MCAP logs.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use ce150_core::{Params, Preset};
use ce150_sim::log::LogError;
use ce150_sim::metrics::METRICS;
use ce150_sim::sweep::{SweepConfig, SweepResult};
use ce150_sim::{AXES, Run, Scenario, SimError, output, report};

const USAGE: &str = "usage:
  ce150-sim list
      list the built-in scenarios
  ce150-sim run SCENARIO [--preset NAME] [--out FILE.mcap] [--no-log] [--force]
      run a scenario, print its metrics and write an MCAP log
      (default log: runs/SCENARIO-PRESET.mcap, never overwriting)
  ce150-sim compare SCENARIO [--csv FILE] [--md FILE] [--force]
      run every preset on a scenario and print one table
  ce150-sim sweep SCENARIO [-n N] [--uncertainty F] [--seed S] [--preset NAME]
                  [--threads T] [--csv FILE] [--force]
      Monte Carlo over uniform ±F parameter draws (default N = 100, F = 0.3, S = 0)
SCENARIO is a built-in name or a path to a .toml scenario file (see scenarios/example.toml).
presets: paper, dob, pid, actuator-aware";

/// Appended to a usage error: one line, the usage itself is `--help`'s.
const SEE_HELP: &str = " (see ce150-sim --help)";

/// Set by SIGINT/SIGTERM; every long loop checks it.
static CANCEL: AtomicBool = AtomicBool::new(false);

enum Failure {
    /// Bad arguments or input: exit 2.
    Usage(String),
    /// Could not finish (I/O): exit 1.
    Runtime(String),
    /// Interrupted: exit 130.
    Cancelled(String),
}

use Failure::{Cancelled, Runtime, Usage};

fn main() -> ExitCode {
    let _ = ctrlc::set_handler(|| CANCEL.store(true, Ordering::SeqCst));
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Usage(msg)) => {
            eprintln!("ce150-sim: {msg}");
            ExitCode::from(2)
        }
        Err(Runtime(msg)) => {
            eprintln!("ce150-sim: {msg}");
            ExitCode::from(1)
        }
        Err(Cancelled(msg)) => {
            eprintln!("ce150-sim: {msg}");
            ExitCode::from(130)
        }
    }
}

fn run(args: &[String]) -> Result<(), Failure> {
    let (cmd, rest) = match args.split_first() {
        Some((c, r)) => (c.as_str(), r),
        None => return Err(Usage(format!("missing command{SEE_HELP}"))),
    };
    match cmd {
        "list" => {
            if let Some(a) = rest.first() {
                return Err(Usage(format!("unexpected argument {a:?}{SEE_HELP}")));
            }
            for name in ce150_sim::builtin::NAMES {
                let sc = ce150_sim::builtin(name).expect("listed scenarios exist");
                println!("{name:18} {}", sc.description);
            }
            Ok(())
        }
        "run" => cmd_run(&Opts::parse(
            rest,
            &["--preset", "--out"],
            &["--no-log", "--force"],
        )?),
        "compare" => cmd_compare(&Opts::parse(rest, &["--csv", "--md"], &["--force"])?),
        "sweep" => cmd_sweep(&Opts::parse(
            rest,
            &[
                "-n",
                "--uncertainty",
                "--seed",
                "--preset",
                "--threads",
                "--csv",
            ],
            &["--force"],
        )?),
        "-h" | "--help" | "help" => {
            println!("{USAGE}");
            Ok(())
        }
        other => Err(Usage(format!("unknown command {other:?}{SEE_HELP}"))),
    }
}

/// A command's arguments: one positional (the scenario) and options.
struct Opts {
    scenario: String,
    values: Vec<(String, String)>,
    flags: Vec<String>,
}

impl Opts {
    fn parse(args: &[String], with_value: &[&str], flags: &[&str]) -> Result<Self, Failure> {
        let mut o = Opts {
            scenario: String::new(),
            values: vec![],
            flags: vec![],
        };
        let mut it = args.iter();
        while let Some(a) = it.next() {
            if with_value.contains(&a.as_str()) {
                let v = it
                    .next()
                    .ok_or_else(|| Usage(format!("{a} needs a value{SEE_HELP}")))?;
                o.values.push((a.clone(), v.clone()));
            } else if flags.contains(&a.as_str()) {
                o.flags.push(a.clone());
            } else if a.starts_with('-') {
                return Err(Usage(format!("unexpected option {a:?}{SEE_HELP}")));
            } else if o.scenario.is_empty() {
                o.scenario = a.clone();
            } else {
                return Err(Usage(format!("unexpected argument {a:?}{SEE_HELP}")));
            }
        }
        if o.scenario.is_empty() {
            return Err(Usage(format!("missing scenario{SEE_HELP}")));
        }
        Ok(o)
    }

    fn value(&self, name: &str) -> Option<&str> {
        self.values
            .iter()
            .rev()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }

    fn flag(&self, name: &str) -> bool {
        self.flags.iter().any(|f| f == name)
    }

    fn parsed<T: std::str::FromStr>(
        &self,
        name: &str,
        default: T,
        what: &str,
    ) -> Result<T, Failure> {
        match self.value(name) {
            None => Ok(default),
            Some(v) => v
                .parse()
                .map_err(|_| Usage(format!("{name} needs {what} (got {v:?})"))),
        }
    }

    fn preset(&self) -> Result<Option<Preset>, Failure> {
        self.value("--preset")
            .map(|n| {
                Preset::from_name(n).ok_or_else(|| {
                    Usage(format!(
                        "unknown preset {n:?} (presets: {})",
                        Preset::ALL.map(|p| p.name()).join(", ")
                    ))
                })
            })
            .transpose()
    }

    fn scenario(&self) -> Result<Scenario, Failure> {
        ce150_sim::resolve(&self.scenario).map_err(|e| Usage(e.to_string()))
    }
}

fn sim_failure(e: SimError) -> Failure {
    match e {
        SimError::Cancelled(_) => Cancelled("interrupted; nothing written".into()),
        e => Usage(e.to_string()),
    }
}

fn run_scenario(sc: &Scenario, preset: Option<Preset>) -> Result<Run, Failure> {
    ce150_sim::run(sc, preset, Some(&CANCEL)).map_err(sim_failure)
}

/// Fails if `path` exists and `force` is not given, before any work is done.
fn refuse_existing(path: Option<&Path>, force: bool) -> Result<(), Failure> {
    match path {
        Some(p) if !force && p.symlink_metadata().is_ok() => Err(Usage(format!(
            "{} exists; not overwritten (pass --force to replace it)",
            p.display()
        ))),
        _ => Ok(()),
    }
}

fn cmd_run(o: &Opts) -> Result<(), Failure> {
    let sc = o.scenario()?;
    let preset = o.preset()?.unwrap_or(sc.preset);
    let force = o.flag("--force");
    if o.flag("--no-log") && o.value("--out").is_some() {
        return Err(Usage("--out and --no-log exclude each other".into()));
    }
    let out: Option<PathBuf> = if o.flag("--no-log") {
        None
    } else if let Some(p) = o.value("--out") {
        Some(PathBuf::from(p))
    } else {
        let dir = Path::new("runs");
        std::fs::create_dir_all(dir)
            .map_err(|e| Runtime(format!("cannot create {}: {e}", dir.display())))?;
        Some(output::unused_path(
            dir,
            &format!("{}-{}", sc.name, preset.name()),
            "mcap",
        ))
    };
    // Refuse before the run, not after it: an existing target, or one that cannot be created.
    refuse_existing(out.as_deref(), force)?;
    let file = out
        .as_deref()
        .map(|p| output::AtomicFile::create(p, force))
        .transpose()
        .map_err(|e| Runtime(e.to_string()))?;
    let run = run_scenario(&sc, Some(preset))?;
    println!("scenario {}: {}", sc.name, sc.description);
    print!("{}", run.table());
    if let Some(file) = file {
        match ce150_sim::log::write_log_to(file, &sc, &run, Some(&CANCEL)) {
            Ok(p) => println!("log: {} ({} samples)", p.display(), run.trace.len()),
            Err(LogError::Cancelled) => {
                return Err(Cancelled("interrupted; no log written".into()));
            }
            Err(e) => return Err(Runtime(e.to_string())),
        }
    }
    Ok(())
}

fn cmd_compare(o: &Opts) -> Result<(), Failure> {
    let sc = o.scenario()?;
    let force = o.flag("--force");
    for f in ["--csv", "--md"] {
        refuse_existing(o.value(f).map(Path::new), force)?;
    }
    let runs = ce150_sim::compare(&sc, Some(&CANCEL)).map_err(|(p, e)| match sim_failure(e) {
        Usage(msg) => Usage(format!("preset {:?}: {msg}", p.name())),
        e => e,
    })?;
    let rows: Vec<report::Row> = runs.iter().flat_map(Run::rows).collect();
    let md = report::markdown(&rows);
    println!("scenario {}: {}", sc.name, sc.description);
    print!("{md}");
    let write = |flag: &str, text: String| -> Result<(), Failure> {
        if let Some(p) = o.value(flag) {
            let p = output::write_file(Path::new(p), text.as_bytes(), force)
                .map_err(|e| Runtime(e.to_string()))?;
            println!("table: {}", p.display());
        }
        Ok(())
    };
    write("--csv", report::csv(&rows))?;
    write(
        "--md",
        format!("scenario {}: {}\n\n{md}", sc.name, sc.description),
    )?;
    Ok(())
}

fn cmd_sweep(o: &Opts) -> Result<(), Failure> {
    let sc = o.scenario()?;
    let cfg = SweepConfig {
        n: o.parsed("-n", 100usize, "a count")?,
        uncertainty: o.parsed("--uncertainty", 0.3f64, "a fraction such as 0.3")?,
        seed: o.parsed("--seed", 0u64, "a non-negative integer")?,
        preset: o.preset()?,
        threads: o.parsed("--threads", 0usize, "a count")?,
    };
    cfg.validate(&sc).map_err(|e| {
        Usage(match e {
            ce150_sim::sweep::SweepError::Draws(_) => format!("-n: {e}"),
            ce150_sim::sweep::SweepError::Uncertainty(_) => format!("--uncertainty: {e}"),
            e => e.to_string(),
        })
    })?;
    let force = o.flag("--force");
    refuse_existing(o.value("--csv").map(Path::new), force)?;
    let done = AtomicUsize::new(0);
    let start = Instant::now();
    let finished = AtomicBool::new(false);
    let result = std::thread::scope(|s| {
        let bar = std::io::stderr().is_terminal().then(|| {
            s.spawn(|| {
                while !finished.load(Ordering::Relaxed) {
                    progress(done.load(Ordering::Relaxed), cfg.n, start.elapsed());
                    std::thread::sleep(Duration::from_millis(100));
                }
                progress(done.load(Ordering::Relaxed), cfg.n, start.elapsed());
                eprintln!();
            })
        });
        let r = ce150_sim::sweep::sweep(&sc, &cfg, &done, Some(&CANCEL));
        finished.store(true, Ordering::Relaxed);
        if let Some(b) = bar {
            let _ = b.join();
        }
        r
    });
    let preset = cfg.preset.unwrap_or(sc.preset);
    println!(
        "sweep {} with {}: {} of {} draws, ±{} % parameters, seed {}, {:.2} s",
        sc.name,
        preset.name(),
        result.draws.len(),
        result.requested,
        cfg.uncertainty * 100.0,
        cfg.seed,
        start.elapsed().as_secs_f64()
    );
    print_sweep(&result);
    if let Some(p) = o.value("--csv") {
        let p = output::write_file(Path::new(p), sweep_csv(&result).as_bytes(), force)
            .map_err(|e| Runtime(e.to_string()))?;
        println!("draws: {}", p.display());
    }
    if result.cancelled {
        return Err(Cancelled(format!(
            "interrupted after {} of {} draws (results above are for those)",
            result.draws.len(),
            result.requested
        )));
    }
    Ok(())
}

fn progress(done: usize, n: usize, elapsed: Duration) {
    const W: usize = 30;
    let filled = (done * W).checked_div(n).unwrap_or(0);
    let eta = if done > 0 {
        elapsed.as_secs_f64() * (n - done.min(n)) as f64 / done as f64
    } else {
        f64::NAN
    };
    eprint!(
        "\r[{}{}] {done}/{n} draws, {:.1} s, eta {:.1} s   ",
        "#".repeat(filled),
        " ".repeat(W - filled),
        elapsed.as_secs_f64(),
        eta
    );
}

fn print_sweep(r: &SweepResult) {
    print!("{}", report::sweep_markdown(r));
    let failures: Vec<_> = r.failures().collect();
    println!("failed draws: {}", failures.len());
    for d in failures.iter().take(10) {
        println!(
            "  draw {} (seed {}): {}",
            d.index,
            d.seed,
            d.outcome.as_ref().err().map_or("", String::as_str)
        );
    }
    if let Some(w) = r.worst() {
        let m = w.outcome.as_ref().expect("worst is a success");
        println!(
            "worst draw (largest IAE elevation + azimuth): {} (seed {}), IAE {:.3} + {:.3} °s; its deviations:",
            w.index,
            w.seed,
            m[0].iae.to_degrees(),
            m[1].iae.to_degrees()
        );
        let cells: Vec<String> = Params::PHYSICAL_NAMES
            .iter()
            .zip(w.relative)
            .map(|(n, r)| format!("{n} {:+.1} %", 100.0 * r))
            .collect();
        for chunk in cells.chunks(6) {
            println!("  {}", chunk.join(", "));
        }
    }
}

fn sweep_csv(r: &SweepResult) -> String {
    let mut header = vec!["draw".to_string(), "seed".into(), "status".into()];
    header.extend(Params::PHYSICAL_NAMES.iter().map(|n| format!("rel_{n}")));
    for axis in AXES {
        header.extend(METRICS.iter().map(|m| ce150_sim::log::metric_key(axis, m)));
    }
    let mut out = header.join(",");
    out.push('\n');
    for d in &r.draws {
        let mut cells = vec![d.index.to_string(), d.seed.to_string()];
        match &d.outcome {
            Ok(_) => cells.push("ok".into()),
            Err(e) => cells.push(format!("\"{}\"", e.replace('"', "'"))),
        }
        cells.extend(d.relative.iter().map(|v| format!("{v:?}")));
        match &d.outcome {
            Ok(m) => {
                for a in m {
                    cells.extend(a.values().iter().map(|v| format!("{v:?}")));
                }
            }
            Err(_) => cells.extend(std::iter::repeat_n(
                String::new(),
                AXES.len() * METRICS.len(),
            )),
        }
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}
