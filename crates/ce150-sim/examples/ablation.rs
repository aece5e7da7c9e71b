//! The ablation and the paper's claims of `docs/results.md`, measured: every table there under
//! "Ablation" and "The paper's claims" is this program's output.
//!
//! ```sh
//! cargo run --release -p ce150-sim --example ablation
//! ```
//!
//! Each configuration is a preset with some of its parts changed, run on the built-in scenarios
//! by the same simulation as `ce150-sim compare` (f64, the published nominal parameters).

use ce150_core::axis::LawConfig;
use ce150_core::{
    ActuatorConfig, AxisConfig, ControllerConfig, DEG, DobSmcConfig, ObserverConfig, Params,
    Preset, VelocitySource,
};
use ce150_sim::Scenario;
use ce150_sim::metrics::{self, AxisMetrics};
use ce150_sim::scenario::Program;
use ce150_sim::simulate::simulate_each;
use ce150_sim::sweep::SweepConfig;

/// One part of a configuration that the ablation switches.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Part {
    /// The observer's velocity estimate instead of the filtered difference.
    ObserverVelocity,
    /// The observer fed the acceleration a motor model predicts.
    MotorModel,
    /// The lag compensator (Ts + 1)²/(0.05 s + 1)² (needs the motor model).
    Compensator,
    /// The observer at l₁ = 25, l₂ = 10 instead of the paper's.
    Bandwidth,
    /// The reaching law of `actuator-aware`: α = 0.75, boundary layer 0.05 rad/s.
    Law,
}

const PARTS: [(Part, &str); 5] = [
    (Part::ObserverVelocity, "V"),
    (Part::MotorModel, "M"),
    (Part::Compensator, "C"),
    (Part::Bandwidth, "B"),
    (Part::Law, "L"),
];

fn smc(a: &mut AxisConfig) -> &mut DobSmcConfig {
    match &mut a.law {
        LawConfig::DobSmc(c) => c,
        LawConfig::Pid(_) | LawConfig::Lqi(_) => {
            unreachable!("the ablation changes DOB-SMC axes only")
        }
    }
}

/// `paper` with `parts` switched to what `actuator-aware` has.
fn paper_with(parts: &[Part]) -> ControllerConfig {
    let p = Params::default();
    let mut cfg = ControllerConfig::preset(Preset::Paper, &p);
    for (axis, t) in [(&mut cfg.elevation, p.t1), (&mut cfg.azimuth, p.t2)] {
        let c = smc(axis);
        for part in parts {
            match part {
                Part::ObserverVelocity => c.velocity = VelocitySource::Observer,
                Part::MotorModel => {
                    c.actuator.get_or_insert(ActuatorConfig {
                        time_constant: t,
                        compensator_time_constant: 0.0,
                        filter_time_constant: 0.0,
                    });
                }
                Part::Compensator => {
                    if let Some(a) = &mut c.actuator {
                        a.compensator_time_constant = 0.05;
                    }
                }
                Part::Bandwidth => c.observer = ObserverConfig { l1: 25.0, l2: 10.0 },
                Part::Law => {
                    c.sliding.alpha = 0.75;
                    c.sliding.boundary_layer = 0.05;
                }
            }
        }
    }
    cfg
}

/// A robust part, switched off (to what `actuator-aware` has) in a leave-one-out.
#[derive(Clone, Copy, Debug, PartialEq)]
enum RobustPart {
    Eso,
    Filter,
    Gains,
}

/// `robust` with `off` switched back to `actuator-aware`'s.
fn robust_without(off: &[RobustPart]) -> ControllerConfig {
    let p = Params::default();
    let mut cfg = ControllerConfig::preset(Preset::Robust, &p);
    let aa = ControllerConfig::preset(Preset::ActuatorAware, &p);
    for (axis, base) in [
        (&mut cfg.elevation, &aa.elevation),
        (&mut cfg.azimuth, &aa.azimuth),
    ] {
        let mut b = *base;
        let (c, b) = (smc(axis), smc(&mut b));
        for part in off {
            match part {
                RobustPart::Eso => c.eso = None,
                RobustPart::Filter => {
                    if let Some(a) = &mut c.actuator {
                        a.filter_time_constant = 0.0;
                    }
                }
                RobustPart::Gains => {
                    c.sliding = b.sliding;
                    c.observer = b.observer;
                    if let (Some(a), Some(ba)) = (&mut c.actuator, &b.actuator) {
                        a.compensator_time_constant = ba.compensator_time_constant;
                    }
                }
            }
        }
    }
    cfg
}

fn run(sc: &Scenario, cfg: &ControllerConfig) -> Option<[AxisMetrics; 2]> {
    let mut acc = metrics::accumulators(sc);
    simulate_each::<f64, ()>(sc, &Params::default(), cfg, None, |s| {
        metrics::push(&mut acc, s);
        Ok(())
    })
    .ok()?;
    Some(acc.map(|a| a.finish()))
}

fn builtin(name: &str) -> Scenario {
    ce150_sim::builtin(name).expect("a built-in scenario")
}

fn deg(x: f64) -> String {
    if x >= 10.0 {
        format!("{x:.0}")
    } else if x >= 0.1 {
        format!("{x:.2}")
    } else {
        format!("{x:.3}")
    }
}

fn row(label: &str, cfg: &ControllerConfig) {
    let mut cells = vec![label.to_string()];
    for name in ["nominal", "paper-sim", "rig"] {
        match run(&builtin(name), cfg) {
            Some(m) => {
                cells.push(format!(
                    "{} / {}",
                    deg(m[0].sse_max / DEG),
                    deg(m[1].sse_max / DEG)
                ));
                if name == "rig" {
                    cells.push(format!(
                        "{:.0} / {:.0}",
                        m[0].total_variation, m[1].total_variation
                    ));
                }
            }
            None => cells.push("rejected".into()),
        }
    }
    println!("| {} |", cells.join(" | "));
}

const HEADER: &str = "| configuration | `nominal` SSE max ψ / φ [°] | `paper-sim` SSE max ψ / φ [°] | `rig` SSE max ψ / φ [°] | `rig` TV ψ / φ [MU] |\n| --- | --- | --- | --- | --- |";

/// The elevation held at `level` (rad) from hover at 0 for 20 s, azimuth at 0; motors `speed`
/// times faster than published (the plant's; the controller keeps the published model).
fn hold(level: f64, speed: f64) -> Scenario {
    let mut sc = Scenario {
        duration: 20.0,
        ..builtin("nominal")
    };
    sc.reference = [
        Program::steps(&[(0.0, 0.0), (1.0, level)]),
        Program::constant(0.0),
    ];
    for name in ["t1", "t2"] {
        let i = Params::PHYSICAL_NAMES
            .iter()
            .position(|n| *n == name)
            .expect("a parameter");
        sc.deviation.relative[i] = Some(1.0 / speed - 1.0);
    }
    sc
}

/// Peak-to-peak elevation over the last 5 s of `hold`, °, or "stop" if it rests on a stop.
fn swing(sc: &Scenario, cfg: &ControllerConfig) -> String {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let from = sc.duration - 5.0;
    let r = simulate_each::<f64, ()>(sc, &Params::default(), cfg, None, |s| {
        if s.t >= from {
            lo = lo.min(s.q[0]);
            hi = hi.max(s.q[0]);
        }
        Ok(())
    });
    let p = Params::default();
    if r.is_err() {
        "rejected".into()
    } else if hi - lo < 0.01 * DEG && (lo <= p.psi_min + 1e-6 || hi >= p.psi_max - 1e-6) {
        "stop".into()
    } else {
        deg((hi - lo) / DEG)
    }
}

fn velocity_source() {
    println!("\n### The paper's gains against the velocity source\n");
    println!(
        "Elevation held at each level for 20 s from hover; peak-to-peak elevation over the last \
         5 s, ° (< 0.5: settled; \"stop\": resting on a stop). `obs.`: the observer's velocity estimate, `diff.`: the filtered \
         difference; ×10: the plant's motors 10 times faster (T₁ = 30 ms, T₂ = 25 ms).\n"
    );
    let levels = [
        -40.0, -30.0, -20.0, -10.0, -5.0, 0.0, 5.0, 10.0, 15.0, 20.0, 30.0, 40.0,
    ];
    let head: Vec<String> = levels.iter().map(|l| format!("{l:+.0}°")).collect();
    println!("| `paper` | {} |", head.join(" | "));
    println!("| --- |{}", " --- |".repeat(levels.len()));
    for (label, parts, speed) in [
        ("diff.", &[][..], 1.0),
        ("diff. ×10", &[][..], 10.0),
        ("obs.", &[Part::ObserverVelocity][..], 1.0),
        ("obs. ×10", &[Part::ObserverVelocity][..], 10.0),
        (
            "obs., l₁ = 25, l₂ = 10",
            &[Part::ObserverVelocity, Part::Bandwidth][..],
            1.0,
        ),
    ] {
        let cfg = paper_with(parts);
        let cells: Vec<String> = levels
            .iter()
            .map(|l| swing(&hold(l * DEG, speed), &cfg))
            .collect();
        println!("| {label} | {} |", cells.join(" | "));
    }
}

fn ablation() {
    println!("\n### From `paper` to `actuator-aware`, one part at a time\n");
    println!(
        "V: the observer's velocity; M: the motor model feeding the observer; C: the lag \
         compensator (needs M); B: observer at l₁ = 25, l₂ = 10; L: α = 0.75 with a 0.05 rad/s \
         layer. `paper` + VMCBL is `actuator-aware`.\n"
    );
    println!("{HEADER}");
    for mask in 0u32..32 {
        let parts: Vec<Part> = PARTS
            .iter()
            .enumerate()
            .filter(|(i, _)| mask & (1 << i) != 0)
            .map(|(_, (p, _))| *p)
            .collect();
        if parts.contains(&Part::Compensator) && !parts.contains(&Part::MotorModel) {
            continue;
        }
        // The law alone and with everything: the four parts are the study, L is shown at the
        // ends only.
        if parts.contains(&Part::Law) && parts.len() != 1 && parts.len() != PARTS.len() {
            continue;
        }
        let name: String = PARTS
            .iter()
            .filter(|(p, _)| parts.contains(p))
            .map(|(_, n)| *n)
            .collect();
        let label = if name.is_empty() {
            "`paper`".to_string()
        } else {
            format!("`paper` + {name}")
        };
        row(&label, &paper_with(&parts));
    }
    println!("\n### What `robust` adds to `actuator-aware`\n");
    println!(
        "E: the extended-state observer in place of the paper's; F: the low-pass ahead of the \
         compensator; G: `robust`'s gains (k, k₁, α, layer, T_f; l₁, l₂ where E is off). \
         `actuator-aware` + EFG is `robust`.\n"
    );
    println!("{HEADER}");
    use RobustPart::{Eso, Filter, Gains};
    for (label, off) in [
        ("`actuator-aware`", &[Eso, Filter, Gains][..]),
        ("`actuator-aware` + E", &[Filter, Gains][..]),
        ("`actuator-aware` + F", &[Eso, Gains][..]),
        ("`actuator-aware` + G", &[Eso, Filter][..]),
        ("`actuator-aware` + EF", &[Gains][..]),
        ("`actuator-aware` + EG", &[Filter][..]),
        ("`actuator-aware` + FG", &[Eso][..]),
        ("`robust`", &[][..]),
    ] {
        row(label, &robust_without(off));
    }
}

/// The paper's claims: α = ½ against α = 1, chattering with and without the observer, the
/// cross-coupling, and the steps near the top of the elevation range.
fn claims() {
    let p = Params::default();
    println!("\n### Chattering with and without the observer\n");
    println!(
        "\"Without\": the observer slowed to l₁ = 10⁻⁴, l₂ = 0.02 (its estimate stays at the \
         trim it starts from, gravity at hover). Chatter: RMS of u above 10 Hz, MU, ψ / φ; \
         SSE max, °.\n"
    );
    println!(
        "| preset | observer | `nominal` chatter | `nominal` SSE max | `rig` chatter | `rig` SSE max |"
    );
    println!("| --- | --- | --- | --- | --- | --- |");
    for preset in [Preset::Paper, Preset::Dob, Preset::ActuatorAware] {
        for with in [true, false] {
            let mut cfg = ControllerConfig::preset(preset, &p);
            if !with {
                for a in [&mut cfg.elevation, &mut cfg.azimuth] {
                    smc(a).observer = ObserverConfig { l1: 1e-4, l2: 0.02 };
                }
            }
            let mut cells = vec![
                format!("`{}`", preset.name()),
                if with { "with" } else { "without" }.to_string(),
            ];
            for name in ["nominal", "rig"] {
                match run(&builtin(name), &cfg) {
                    Some(m) => {
                        cells.push(format!("{:.4} / {:.4}", m[0].chatter_rms, m[1].chatter_rms));
                        cells.push(format!(
                            "{} / {}",
                            deg(m[0].sse_max / DEG),
                            deg(m[1].sse_max / DEG)
                        ));
                    }
                    None => cells.extend(["rejected".into(), "rejected".into()]),
                }
            }
            println!("| {} |", cells.join(" | "));
        }
    }

    println!("\n### Cross-coupling\n");
    println!(
        "On the exact model: the elevation steps 0 → 20° at 1 s with the azimuth held at 0 (the \
         main rotor's reaction torque), and the azimuth steps 0 → 90° at 11 s with the \
         elevation held at 20° (gyroscopic and centrifugal torques, which vanish at ψ = 0); the \
         held axis's largest |error| after the other's step, °. Decoupled loops would read 0.\n"
    );
    println!(
        "| preset | φ held, ψ steps: max \\|e_φ\\| | ψ held at 20°, φ steps: max \\|e_ψ\\| after 11 s |"
    );
    println!("| --- | --- | --- |");
    for preset in Preset::ALL {
        let cfg = ControllerConfig::preset(preset, &p);
        let mut cells = vec![format!("`{}`", preset.name())];
        let elevation = Program::steps(&[(0.0, 0.0), (1.0, 20.0 * DEG)]);
        for (held, azimuth, from) in [
            (1usize, Program::constant(0.0), 0.0),
            (0, Program::steps(&[(0.0, 0.0), (11.0, 90.0 * DEG)]), 11.0),
        ] {
            let mut sc = Scenario {
                duration: 25.0,
                ..builtin("nominal")
            };
            sc.reference = [elevation.clone(), azimuth];
            let mut worst = 0.0f64;
            let r = simulate_each::<f64, ()>(&sc, &p, &cfg, None, |s| {
                if s.t >= from {
                    worst = worst.max((s.q[held] - s.r[held]).abs());
                }
                Ok(())
            });
            cells.push(if r.is_ok() {
                deg(worst / DEG)
            } else {
                "rejected".into()
            });
        }
        println!("| {} |", cells.join(" | "));
    }

    println!("\n### Near the top of the elevation range (Fig. 7–9)\n");
    println!(
        "`rig` with the elevation stepping 30° → 40° → 44° (13 s each) and the azimuth held: \
         overshoot (worst step) and SSE max over the steps.\n"
    );
    println!(
        "| preset | OS ψ [%] | SSE max ψ [°] | OS ψ, same steps at −30° → −40° → −44° [%] | SSE max [°] |"
    );
    println!("| --- | --- | --- | --- | --- |");
    for preset in Preset::ALL {
        let cfg = ControllerConfig::preset(preset, &p);
        let mut cells = vec![format!("`{}`", preset.name())];
        for sign in [1.0, -1.0] {
            let mut sc = Scenario {
                duration: 39.0,
                ..builtin("rig")
            };
            sc.reference = [
                Program::steps(&[
                    (0.0, 0.0),
                    (1.0, sign * 30.0 * DEG),
                    (13.0, sign * 40.0 * DEG),
                    (26.0, sign * 44.0 * DEG),
                ]),
                Program::constant(0.0),
            ];
            match run(&sc, &cfg) {
                Some(m) => {
                    cells.push(format!("{:.1}", m[0].overshoot));
                    cells.push(deg(m[0].sse_max / DEG));
                }
                None => cells.extend(["rejected".into(), "rejected".into()]),
            }
        }
        println!("| {} |", cells.join(" | "));
    }
}

/// The 200-draw sweep of `paper-sim` for every preset: SSE max p95 and worst, and the draws
/// with a command on its limit for more than 1 s.
fn sweeps() {
    println!("\n### `paper-sim`, 200 draws of ±30 %, every preset\n");
    println!(
        "| preset | SSE max ψ median / p95 / worst [°] | SSE max φ median / p95 / worst [°] | draws on a limit > 1 s |"
    );
    println!("| --- | --- | --- | --- |");
    for preset in Preset::ALL {
        let mut sc = builtin("paper-sim");
        sc.preset = preset;
        let (cells, limited) = sweep_cells(&sc);
        println!(
            "| `{}` | {} | {limited} |",
            preset.name(),
            cells.join(" | ")
        );
    }
}

/// The 200-draw sweep of `sc` with its own preset and gains: "median / p95 / worst" of the
/// SSE max per axis (°), and the draws with a command on its limit for more than 1 s (or
/// failed).
fn sweep_cells(sc: &Scenario) -> ([String; 2], usize) {
    let cfg = SweepConfig {
        n: 200,
        uncertainty: 0.3,
        seed: 0,
        preset: None,
        threads: 0,
    };
    let done = std::sync::atomic::AtomicUsize::new(0);
    let res = ce150_sim::sweep::sweep(sc, &cfg, &done, None);
    let cells = [0, 1].map(|axis| {
        let d = res.distribution(axis, |m| m.sse_max / DEG);
        format!("{} / {} / {}", deg(d.median), deg(d.p95), deg(d.worst))
    });
    let limited = res
        .draws
        .iter()
        .filter(|d| {
            d.outcome
                .as_ref()
                .map_or(true, |m| m.iter().any(|a| a.saturated_time > 1.0))
        })
        .count();
    (cells, limited)
}

/// `robust` with the ESO's rate state at a few bandwidths (rad/s, both axes; `robust`'s own
/// ω_o, or the one given, nothing else changed): what it gains on `paper-sim` and what it
/// costs on `rig` and in the sweep.
fn rate() {
    println!("\n### The ESO's rate state on `robust`\n");
    println!(
        "| ω_o, ω_r [rad/s] | `paper-sim` SSE max ψ / φ [°] | `rig` chatter ψ / φ [MU] | `rig` SSE max ψ / φ [°] | sweep SSE max ψ median / p95 / worst [°] | sweep SSE max φ median / p95 / worst [°] | draws on a limit > 1 s |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- |");
    let own = [0.0, 0.3, 0.7, 1.5, 3.0].map(|r| (None, r));
    let front = [(10.0, 8.0), (12.0, 4.0), (14.0, 12.0)].map(|(o, r)| (Some(o), r));
    for (bandwidth, rate) in own.into_iter().chain(front) {
        let cfg = robust_at(bandwidth, rate, None);
        let pair = |m: &Option<[AxisMetrics; 2]>, f: fn(&AxisMetrics) -> String| match m {
            Some(m) => format!("{} / {}", f(&m[0]), f(&m[1])),
            None => "rejected".into(),
        };
        let ps = run(&builtin("paper-sim"), &cfg);
        let rig = run(&builtin("rig"), &cfg);
        let mut sc = builtin("paper-sim");
        sc.preset = Preset::Robust;
        for g in &mut sc.gains {
            g.eso_rate_bandwidth = Some(rate);
            g.eso_bandwidth = bandwidth;
        }
        let (cells, limited) = sweep_cells(&sc);
        let label = match bandwidth {
            Some(o) => format!("{o}, {rate}"),
            None => format!("`robust`'s, {rate}"),
        };
        println!(
            "| {label} | {} | {} | {} | {} | {limited} |",
            pair(&ps, |m| deg(m.sse_max / DEG)),
            pair(&rig, |m| format!("{:.4}", m.chatter_rms)),
            pair(&rig, |m| deg(m.sse_max / DEG)),
            cells.join(" | ")
        );
    }
}

/// `robust` with its ESO's rate bandwidth (rad/s, 0: no rate state) and, when given, its ESO
/// bandwidth (rad/s) and low-pass T_n (s) on both axes replaced; `robust`'s own where not.
fn robust_at(bandwidth: Option<f64>, rate_bandwidth: f64, tn: Option<f64>) -> ControllerConfig {
    let mut cfg = ControllerConfig::preset(Preset::Robust, &Params::default());
    for a in [&mut cfg.elevation, &mut cfg.azimuth] {
        let c = smc(a);
        if let Some(e) = &mut c.eso {
            e.rate_bandwidth = rate_bandwidth;
            e.bandwidth = bandwidth.unwrap_or(e.bandwidth);
        }
        if let (Some(act), Some(tn)) = (&mut c.actuator, tn) {
            act.filter_time_constant = tn;
        }
    }
    cfg
}

/// (label, `paper-sim` SSE max of the worse axis °, `rig` chatter of the worse axis MU, `rig`
/// TV of the worse axis MU) of `robust` over a grid of its two noise parameters, of `robust`
/// with the ESO's rate state over a grid of its two bandwidths (its own T_n), and of the other
/// presets.
fn pareto_points() -> Vec<(String, f64, f64, f64)> {
    let mut configs: Vec<(String, ControllerConfig)> = Vec::new();
    for bw in [8.0, 12.0, 16.0, 21.0, 28.0] {
        for tn in [0.0, 0.006, 0.012, 0.02, 0.03] {
            configs.push((
                format!("ω_o {bw}, T_n {tn}"),
                robust_at(Some(bw), 0.0, Some(tn)),
            ));
        }
    }
    for bw in [10.0, 12.0, 14.0, 16.0, 20.0] {
        for rate in [4.0, 8.0, 12.0] {
            configs.push((
                format!("ω_o {bw}, ω_r {rate}"),
                robust_at(Some(bw), rate, None),
            ));
        }
    }
    for preset in [Preset::ActuatorAware, Preset::Robust, Preset::Pid] {
        configs.push((
            preset.name().to_string(),
            ControllerConfig::preset(preset, &Params::default()),
        ));
    }
    configs
        .into_iter()
        .filter_map(|(label, cfg)| {
            let ps = run(&builtin("paper-sim"), &cfg)?;
            let rig = run(&builtin("rig"), &cfg)?;
            let worst = |m: &[AxisMetrics; 2], f: fn(&AxisMetrics) -> f64| f(&m[0]).max(f(&m[1]));
            Some((
                label,
                worst(&ps, |m| m.sse_max / DEG),
                worst(&rig, |m| m.chatter_rms),
                worst(&rig, |m| m.total_variation),
            ))
        })
        .collect()
}

/// Non-dominated: no other point has both a smaller SSE and a smaller chatter.
fn dominated(p: &(String, f64, f64, f64), all: &[(String, f64, f64, f64)]) -> bool {
    all.iter()
        .any(|q| q.1 <= p.1 && q.2 <= p.2 && (q.1 < p.1 || q.2 < p.2))
}

fn pareto_table() {
    println!("\n### Steady-state error against chatter\n");
    println!(
        "`robust` with its ESO bandwidth ω_o (rad/s) and low-pass T_n (s) varied on both axes; \
         with the ESO's rate state (ω_r, rad/s; `robust`'s own T_n); and three presets; the \
         worse axis of each. `*`: on the Pareto front. Targets: SSE max ≤ 1° on `paper-sim`, \
         chatter ≤ 0.02 MU and TV ≤ 1 000 MU on `rig`.\n"
    );
    println!(
        "| configuration | `paper-sim` SSE max [°] | `rig` chatter [MU] | `rig` TV [MU] | front |"
    );
    println!("| --- | --- | --- | --- | --- |");
    let pts = pareto_points();
    for p in &pts {
        let front = if dominated(p, &pts) { "" } else { "*" };
        println!(
            "| {} | {} | {:.4} | {:.0} | {front} |",
            p.0,
            deg(p.1),
            p.2,
            p.3
        );
    }
}

/// The same points as an SVG scatter on stdout (`docs/figures/pareto.svg`).
fn pareto_svg() {
    let pts = pareto_points();
    let (w, h, m) = (640.0, 420.0, 60.0);
    let (x_max, y_max) = (0.2f64, 6.0f64);
    let x = |v: f64| m + (v.min(x_max) / x_max) * (w - 2.0 * m);
    let y = |v: f64| h - m - (v.min(y_max) / y_max) * (h - 2.0 * m);
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    );
    // The target box.
    out += &format!(
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#d8f0d8\"/>\n",
        x(0.0),
        y(1.0),
        x(0.02) - x(0.0),
        y(0.0) - y(1.0)
    );
    out += &format!(
        "<line x1=\"{m}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"black\"/>\n<line x1=\"{m}\" y1=\"{m}\" x2=\"{m}\" y2=\"{}\" stroke=\"black\"/>\n",
        h - m,
        w - m,
        h - m,
        h - m
    );
    for i in 0..=4 {
        let v = x_max * f64::from(i) / 4.0;
        out += &format!(
            "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{v:.2}</text>\n",
            x(v),
            h - m + 16.0
        );
        let v = y_max * f64::from(i) / 4.0;
        out += &format!(
            "<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{v:.1}</text>\n",
            m - 6.0,
            y(v) + 4.0
        );
    }
    out += &format!(
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">rig chatter, worse axis [MU] (target ≤ 0.02, shaded)</text>\n",
        w / 2.0,
        h - 20.0
    );
    out += &format!(
        "<text x=\"16\" y=\"{}\" transform=\"rotate(-90 16 {})\" text-anchor=\"middle\">paper-sim SSE max, worse axis [°] (target ≤ 1)</text>\n",
        h / 2.0,
        h / 2.0
    );
    for p in &pts {
        let front = !dominated(p, &pts);
        let preset = !p.0.starts_with('ω');
        let rate = p.0.contains("ω_r");
        let colour = if preset {
            "#c03030"
        } else if front && rate {
            "#208040"
        } else if front {
            "#2050c0"
        } else {
            "#909090"
        };
        out += &format!(
            "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"4\" fill=\"{colour}\"/>\n",
            x(p.2),
            y(p.1)
        );
        // The rate points crowd one corner: the legend names them, the table gives each.
        if preset || (front && !rate) {
            out += &format!(
                "<text x=\"{:.1}\" y=\"{:.1}\" fill=\"{colour}\">{}</text>\n",
                x(p.2) + 6.0,
                y(p.1) - 6.0,
                p.0
            );
        }
    }
    for (i, (colour, what)) in [
        ("#2050c0", "on the front, three-state ESO (ω_o, T_n)"),
        ("#208040", "on the front, with the rate state (ω_o, ω_r)"),
        ("#909090", "off the front"),
        ("#c03030", "presets"),
    ]
    .iter()
    .enumerate()
    {
        let y0 = 160.0 + 16.0 * i as f64;
        out += &format!(
            "<circle cx=\"{}\" cy=\"{}\" r=\"4\" fill=\"{colour}\"/>\n<text x=\"{}\" y=\"{}\">{what}</text>\n",
            w - m - 250.0,
            y0 - 4.0,
            w - m - 240.0,
            y0
        );
    }
    out += "</svg>\n";
    print!("{out}");
}

fn main() {
    let what: Vec<String> = std::env::args().skip(1).collect();
    let all = what.is_empty();
    let want = |s: &str| all || what.iter().any(|w| w == s);
    if want("velocity") {
        velocity_source();
    }
    if want("ablation") {
        ablation();
    }
    if want("claims") {
        claims();
    }
    if want("pareto") {
        pareto_table();
    }
    if want("sweeps") {
        sweeps();
    }
    if want("rate") {
        rate();
    }
    // Not part of the default output: an SVG for docs/figures/pareto.svg.
    if what.iter().any(|w| w == "pareto-svg") {
        pareto_svg();
    }
}
