mod common;
use ce150_core::Preset;
use common::*;

#[test]
#[ignore]
fn explore() {
    for p in Preset::ALL {
        let tr = run_preset(p);
        for axis in 0..2 {
            let w = worst(&step_metrics(&tr, axis));
            println!("{:15} axis {axis}: os {:6.1}% ts {:5.2}s sse {:.4}° max {:.4}°", p.name(), w.overshoot*100.0, w.settling, w.sse_mean/DEG, w.sse_max/DEG);
        }
    }
}

#[test]
#[ignore]
fn trace_paper() {
    for p in [Preset::Paper, Preset::Dob, Preset::Pid] {
        let tr = run_preset(p);
        println!("{}", p.name());
        for w in [(0.0,1.0),(1.0, 5.0), (5.0, 9.0), (9.0, 13.0), (17.0,25.0), (29.0, 37.0)] {
            let idx: Vec<usize> = (0..tr.t.len()).filter(|&i| tr.t[i] >= w.0 && tr.t[i] < w.1).collect();
            let mn = idx.iter().map(|&i| tr.q[0][i]).fold(f64::INFINITY, f64::min) / DEG;
            let mx = idx.iter().map(|&i| tr.q[0][i]).fold(f64::NEG_INFINITY, f64::max) / DEG;
            let umn = idx.iter().map(|&i| tr.u[0][i]).fold(f64::INFINITY, f64::min);
            let umx = idx.iter().map(|&i| tr.u[0][i]).fold(f64::NEG_INFINITY, f64::max);
            let amn = idx.iter().map(|&i| tr.q[1][i]).fold(f64::INFINITY, f64::min) / DEG;
            let amx = idx.iter().map(|&i| tr.q[1][i]).fold(f64::NEG_INFINITY, f64::max) / DEG;
            println!("  {:?}: psi [{mn:.2}, {mx:.2}]  u1 [{umn:.3}, {umx:.3}]  phi [{amn:.2}, {amx:.2}]", w);
        }
    }
}

#[test]
#[ignore]
fn lag_cause() {
    use ce150_core::*;
    let nominal = Params::default();
    for t in [0.3, 0.1, 0.03, 0.01] {
        for p in [Preset::Paper, Preset::Dob] {
            let mut pp = nominal; pp.t1 = t; pp.t2 = t * 0.25 / 0.3;
            let cfg = ControllerConfig::preset(p, &pp);
            let dt = 1e-3;
            let plant = Plant::<f64>::new(pp).unwrap();
            let lp = ClosedLoop::new(plant, Controller::<f64>::new(&cfg, dt).unwrap(), dt, 1, false).unwrap();
            let (u1, u2) = pp.trim(0.0);
            let mut s = lp.start(plant.trimmed_state(0.0, 0.0), [u1, u2]);
            let (mut mn, mut mx) = (f64::INFINITY, f64::NEG_INFINITY);
            let (mut amn, mut amx) = (f64::INFINITY, f64::NEG_INFINITY);
            for k in 0..40000 {
                lp.step(&mut s, [10.0 * DEG, 30.0*DEG], |q| q, |_| [0.0, 0.0]);
                if k > 20000 { mn = mn.min(s.plant[0]); mx = mx.max(s.plant[0]); amn = amn.min(s.plant[2]); amx = amx.max(s.plant[2]); }
            }
            println!("T1={t:5.2} {:6}: psi p-p {:7.3}° [{:.2},{:.2}]  phi p-p {:7.3}°", p.name(), (mx-mn)/DEG, mn/DEG, mx/DEG, (amx-amn)/DEG);
        }
    }
}

#[test]
#[ignore]
fn tune_pid() {
    use ce150_core::*;
    let nominal = Params::default();
    let mut best = vec![];
    for axis in 0..2 {
        for kp in [0.05, 0.1, 0.2, 0.4, 0.8] {
            for ratio in [1.0, 2.0, 3.0, 5.0, 8.0] {
                for ki_ratio in [0.1, 0.3, 1.0] {
                    let mut cfg = ControllerConfig::preset(Preset::Pid, &nominal);
                    let pid = PidConfig { kp, kd: kp * ratio, ki: kp * ki_ratio, derivative_time_constant: 0.02, tracking_time_constant: 0.5 };
                    if axis == 0 { cfg.elevation.law = LawConfig::Pid(pid); } else { cfg.azimuth.law = LawConfig::Pid(pid); }
                    let tr = run(&cfg, nominal, |_| [0.0, 0.0]);
                    let w = worst(&step_metrics(&tr, axis));
                    let iae: f64 = (0..tr.t.len()).map(|i| (tr.q[axis][i]-tr.r[axis][i]).abs()).sum::<f64>() * 1e-3;
                    best.push((axis, iae, kp, ratio, ki_ratio, w));
                }
            }
        }
    }
    best.sort_by(|a, b| (a.0, a.1).partial_cmp(&(b.0, b.1)).unwrap());
    for b in best.iter().filter(|b| b.0 == 0).take(5).chain(best.iter().filter(|b| b.0 == 1).take(5)) {
        println!("axis {} iae {:.3} kp {} kd/kp {} ki/kp {} os {:.1}% ts {:.2} sse {:.4}°", b.0, b.1, b.2, b.3, b.4, b.5.overshoot*100.0, b.5.settling, b.5.sse_mean/DEG);
    }
}

#[test]
#[ignore]
fn per_step() {
    for p in Preset::ALL {
        let tr = run_preset(p);
        for axis in 0..2 {
            for (k, m) in step_metrics(&tr, axis).iter().enumerate() {
                println!("{:15} ax{axis} step{k}: os {:6.1}% ts {:5.2}s sse {:.4}° max {:.4}°", p.name(), m.overshoot*100.0, m.settling, m.sse_mean/DEG, m.sse_max/DEG);
            }
        }
    }
}
