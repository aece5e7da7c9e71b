//! `ce150-sim`: run the built-in scenarios and compare the controller presets.

use std::process::ExitCode;

use ce150_core::Preset;
use ce150_sim::{builtin, metrics, report, simulate};

const USAGE: &str = "usage:
  ce150-sim list                             list the built-in scenarios
  ce150-sim run SCENARIO [--preset NAME]     run one scenario and print its metrics
  ce150-sim compare SCENARIO                 run every preset on a scenario, one table
presets: paper, dob, pid, actuator-aware";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("ce150-sim: {msg}");
            ExitCode::from(2)
        }
    }
}

fn scenario(name: Option<&String>) -> Result<ce150_sim::Scenario, String> {
    let name = name.ok_or_else(|| format!("missing scenario name\n{USAGE}"))?;
    builtin(name).ok_or_else(|| {
        format!(
            "unknown scenario `{name}` (built-in: {})",
            ce150_sim::builtin::NAMES.join(", ")
        )
    })
}

fn rows_for(sc: &ce150_sim::Scenario, preset: Preset) -> Result<Vec<[String; 12]>, String> {
    let tr = simulate(sc, Some(preset)).map_err(|e| format!("preset `{}`: {e}", preset.name()))?;
    Ok((0..2)
        .map(|axis| {
            let m = metrics::axis(&tr, &sc.reference[axis], axis, sc.dt, sc.duration);
            report::row(preset.name(), ["elevation", "azimuth"][axis], &m)
        })
        .collect())
}

fn run(args: &[String]) -> Result<(), String> {
    match args.first().map(String::as_str) {
        Some("list") => {
            for name in ce150_sim::builtin::NAMES {
                let sc = builtin(name).expect("listed scenarios exist");
                println!("{name:18} {}", sc.description);
            }
            Ok(())
        }
        Some("run") => {
            let sc = scenario(args.get(1))?;
            let mut preset = sc.preset;
            let mut rest = args[2..].iter();
            while let Some(a) = rest.next() {
                match a.as_str() {
                    "--preset" => {
                        let n = rest.next().ok_or("--preset needs a name")?;
                        preset =
                            Preset::from_name(n).ok_or_else(|| format!("unknown preset `{n}`"))?;
                    }
                    other => return Err(format!("unexpected argument `{other}`\n{USAGE}")),
                }
            }
            println!("scenario {}: {}", sc.name, sc.description);
            print!("{}", report::markdown(&rows_for(&sc, preset)?));
            Ok(())
        }
        Some("compare") => {
            let sc = scenario(args.get(1))?;
            if args.len() > 2 {
                return Err(format!("unexpected argument `{}`\n{USAGE}", args[2]));
            }
            println!("scenario {}: {}", sc.name, sc.description);
            let mut rows = Vec::new();
            for p in Preset::ALL {
                rows.extend(rows_for(&sc, p)?);
            }
            print!("{}", report::markdown(&rows));
            Ok(())
        }
        Some("-h" | "--help" | "help") => {
            println!("{USAGE}");
            Ok(())
        }
        Some(other) => Err(format!("unknown command `{other}`\n{USAGE}")),
        None => Err(format!("missing command\n{USAGE}")),
    }
}
