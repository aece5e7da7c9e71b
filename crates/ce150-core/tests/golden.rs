//! Golden vectors: a short closed-loop trajectory checked in as a table, so that any change of
//! numerics shows. The actuator-aware preset (a continuous law, no sign switching) steps in f64
//! from hover toward (20°, 60°); every 100 ms the table holds t, ψ, φ (rad), u₁, u₂ (MU), σ_ψ
//! (rad/s) and the elevation disturbance estimate (rad/s²).
//!
//! Tolerance 1e-9 in every column: the arithmetic is IEEE f64 with libm's correctly rounded
//! pure-Rust functions and no fused operations, so the table reproduces to the last bits on every
//! target; 1e-9 leaves room for a compiler's different summation order only.
//! Regenerate (after a deliberate change, stated in the commit) with
//! `CE150_BLESS=1 cargo test -p ce150-core --test golden`.

mod common;

use ce150_core::{ControllerConfig, DEG, Params, Preset};

const PATH: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/golden_actuator_aware.csv"
);
const TOL: f64 = 1e-9;

fn trajectory() -> Vec<[f64; 7]> {
    let p = Params::default();
    let cfg = ControllerConfig::preset(Preset::ActuatorAware, &p);
    let (lp, mut s) = common::hover_loop::<f64>(p, &cfg);
    let mut rows = vec![];
    for k in 0..6000 {
        let out = lp.step(
            &mut s,
            [20.0 * DEG, 60.0 * DEG],
            |q| q,
            |t| [0.3 * t.sin(), 0.0],
        );
        if (k + 1) % 100 == 0 {
            let e = out.axes[0];
            rows.push([
                s.t,
                s.plant[0],
                s.plant[2],
                out.u[0],
                out.u[1],
                e.sigma,
                e.disturbance,
            ]);
        }
    }
    rows
}

#[test]
fn closed_loop_matches_the_checked_in_table() {
    let rows = trajectory();
    if std::env::var_os("CE150_BLESS").is_some() {
        let mut text = String::from("t,psi,phi,u1,u2,sigma_psi,disturbance_psi\n");
        for r in &rows {
            let cells: Vec<String> = r.iter().map(|v| format!("{v:.17e}")).collect();
            text.push_str(&cells.join(","));
            text.push('\n');
        }
        std::fs::write(PATH, text).unwrap();
        return;
    }
    let text = std::fs::read_to_string(PATH).expect("golden table missing: run with CE150_BLESS=1");
    let table: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    assert_eq!(table.len(), rows.len());
    for (i, (want, got)) in table.iter().zip(&rows).enumerate() {
        for (j, (w, g)) in want.iter().zip(got).enumerate() {
            assert!(
                (w - g).abs() <= TOL,
                "row {i} column {j}: table {w:e}, now {g:e}"
            );
        }
    }
    // The table is a trajectory, not zeros: the step was tracked and a disturbance estimated.
    let last = table.last().unwrap();
    assert!((last[1] - 20.0 * DEG).abs() < 0.5 * DEG && (last[2] - 60.0 * DEG).abs() < 0.5 * DEG);
    assert!(table.iter().any(|r| r[6].abs() > 0.1));
}
