//! Levenberg–Marquardt on the output error of every segment, with the block-arrow structure of
//! multiple shooting exploited: each segment's residuals depend on the free parameters and on
//! its own four initial states only, so the normal equations are accumulated segment by segment
//! (in parallel, on every core) and solved by the Schur complement on the parameters. Memory is
//! the segments' small blocks, never the whole Jacobian (120 000 × 250 for a minute at 1 kHz).

use ce150_core::{Params, Plant};
use nalgebra::{DMatrix, DVector, Matrix4, Vector4};

use super::input::IdLog;
use super::segments::{self, MotorState, SEGMENT_STATES, Segment};

/// Most Levenberg–Marquardt iterations.
pub const MAX_ITERATIONS: usize = 100;

/// Relative decrease of the cost below which an accepted step ends the iteration.
pub const TOLERANCE: f64 = 1e-9;

/// Largest change of a parameter in one step, as a fraction of its scale (its start value).
pub const MAX_PARAMETER_STEP: f64 = 0.2;

/// Finite-difference step in the scaled unknowns (parameters relative to their scale, initial
/// states in rad and rad/s).
const FD_STEP: f64 = 1e-6;

/// What is fitted: the logs, their segments, which parameters are free and their scales.
#[derive(Clone, Debug)]
pub struct Problem<'a> {
    /// The logs.
    pub logs: &'a [IdLog],
    /// Their segments.
    pub segments: Vec<Segment>,
    /// The parameters at the start (the fixed ones keep these values).
    pub base: Params,
    /// Free parameters, as indices into [`Params::FIELDS`].
    pub free: Vec<usize>,
    /// Scale of each free parameter (its unit in the unknowns), in its own unit.
    pub scale: Vec<f64>,
    /// Worker threads.
    pub threads: usize,
    /// Relative decrease of the cost below which an undamped step ends the iteration
    /// ([`TOLERANCE`] for the final fit).
    pub tolerance: f64,
}

/// Why the fit stopped without a result.
#[derive(Clone, Debug, PartialEq)]
pub enum SolveError {
    /// The starting parameters are invalid (the field named).
    Start(&'static str),
    /// The cost is not finite at the start: the simulation of some segment diverged.
    Diverged,
}

/// The normal-equation blocks of one segment.
#[derive(Clone, Debug)]
struct Block {
    /// Jg'Jg.
    a: DMatrix<f64>,
    /// Jg'Jx.
    b: DMatrix<f64>,
    /// Jx'Jx.
    c: Matrix4<f64>,
    /// Jg'r.
    bg: DVector<f64>,
    /// Jx'r.
    bx: Vector4<f64>,
    /// r'r.
    ssr: f64,
}

/// The fit's result.
#[derive(Clone, Debug)]
pub struct Solution {
    /// Fitted parameters.
    pub params: Params,
    /// Fitted initial states per segment.
    pub x0: Vec<[f64; SEGMENT_STATES]>,
    /// Sum of squared residuals, rad².
    pub ssr: f64,
    /// Number of residuals (two per sample).
    pub residuals: usize,
    /// The parameters' block of the inverse of J'J (in the scaled unknowns, undamped, at the
    /// optimum): the Schur complement's inverse. Empty without free parameters.
    pub schur: DMatrix<f64>,
    /// Iterations taken.
    pub iterations: usize,
    /// Simulated (ψ, φ) per segment at the optimum, interleaved.
    pub predicted: Vec<Vec<f64>>,
}

/// More workers than this gain nothing on the segment counts a log gives, and a thread count
/// from the command line must not exhaust the system's.
const MAX_THREADS: usize = 256;

/// Runs `f(i)` for `i` in `0..n` on `threads` threads (at most `MAX_THREADS`), results in
/// order. A worker the system cannot start leaves its share to the calling thread; a worker's
/// panic is the caller's (results are never silently dropped and misaligned).
pub fn par_map<T: Send>(n: usize, threads: usize, f: impl Fn(usize) -> T + Sync) -> Vec<T> {
    let threads = threads.clamp(1, n.clamp(1, MAX_THREADS));
    if threads == 1 {
        return (0..n).map(f).collect();
    }
    let chunk = n.div_ceil(threads);
    let f = &f;
    let part = move |t: usize| {
        (t * chunk..((t + 1) * chunk).min(n))
            .map(f)
            .collect::<Vec<T>>()
    };
    std::thread::scope(|s| {
        let handles: Vec<_> = (1..threads)
            .map(|t| {
                (
                    t,
                    std::thread::Builder::new().spawn_scoped(s, move || part(t)),
                )
            })
            .collect();
        let mut out = part(0);
        for (t, h) in handles {
            match h {
                Ok(h) => match h.join() {
                    Ok(v) => out.extend(v),
                    Err(panic) => std::panic::resume_unwind(panic),
                },
                Err(_) => out.extend(part(t)),
            }
        }
        out
    })
}

/// What one evaluation needs: the plants and motor states at the point and at each perturbed
/// parameter.
struct Point {
    plant: Plant<f64>,
    motor: Vec<Vec<MotorState>>,
    /// Per free parameter: its plant, the step taken (signed) and, if it moves the lags, the
    /// motor states.
    perturbed: Vec<Perturbed>,
}

/// A free parameter moved by one finite-difference step.
struct Perturbed {
    plant: Plant<f64>,
    /// The step, signed (backwards at a bound).
    step: f64,
    /// The motor states per log, if the parameter is a lag's.
    motor: Option<Vec<Vec<MotorState>>>,
}

const LAG_FIELDS: [&str; 3] = ["t1", "t2", "t_p"];

impl Problem<'_> {
    /// The parameters at scaled unknowns `delta`.
    pub fn params_at(&self, delta: &[f64]) -> Params {
        let mut p = self.base;
        for ((&i, &s), &d) in self.free.iter().zip(&self.scale).zip(delta) {
            let f = &Params::FIELDS[i];
            (f.set)(&mut p, (f.get)(&self.base) + s * d);
        }
        p
    }

    fn motors(&self, p: &Params) -> Vec<Vec<MotorState>> {
        self.logs
            .iter()
            .map(|l| segments::motor_states(p, l))
            .collect()
    }

    fn point(&self, delta: &[f64], with_perturbed: bool) -> Option<Point> {
        let p = self.params_at(delta);
        let plant = Plant::new(p).ok()?;
        let motor = self.motors(&p);
        let mut perturbed = Vec::new();
        if with_perturbed {
            for (j, &i) in self.free.iter().enumerate() {
                let mut d = delta.to_vec();
                let (pl, h) = [FD_STEP, -FD_STEP].into_iter().find_map(|h| {
                    d[j] = delta[j] + h;
                    Plant::new(self.params_at(&d)).ok().map(|pl| (pl, h))
                })?;
                let m = LAG_FIELDS
                    .contains(&Params::FIELDS[i].name)
                    .then(|| self.motors(pl.params()));
                perturbed.push(Perturbed {
                    plant: pl,
                    step: h,
                    motor: m,
                });
            }
        }
        Some(Point {
            plant,
            motor,
            perturbed,
        })
    }

    fn motor0(m: &[Vec<MotorState>], seg: &Segment) -> MotorState {
        m[seg.log][seg.start]
    }

    /// Sum of squared residuals at (`delta`, `x0`), `None` if the parameters are invalid or the
    /// cost not finite.
    fn cost(&self, delta: &[f64], x0: &[[f64; SEGMENT_STATES]]) -> Option<f64> {
        let pt = self.point(delta, false)?;
        let parts = par_map(self.segments.len(), self.threads, |s| {
            let seg = &self.segments[s];
            let log = &self.logs[seg.log];
            let mut out = vec![0.0; 2 * seg.len];
            segments::simulate(
                &pt.plant,
                log,
                seg,
                &x0[s],
                &Self::motor0(&pt.motor, seg),
                &mut out,
            );
            let y = segments::measured(log, seg);
            y.iter()
                .zip(&out)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
        });
        let c: f64 = parts.iter().sum();
        c.is_finite().then_some(c)
    }

    fn linearize(&self, delta: &[f64], x0: &[[f64; SEGMENT_STATES]]) -> Option<(Vec<Block>, f64)> {
        let pt = self.point(delta, true)?;
        let g = self.free.len();
        let blocks = par_map(self.segments.len(), self.threads, |s| {
            let seg = &self.segments[s];
            let log = &self.logs[seg.log];
            let n = 2 * seg.len;
            let m0 = Self::motor0(&pt.motor, seg);
            let mut base = vec![0.0; n];
            segments::simulate(&pt.plant, log, seg, &x0[s], &m0, &mut base);
            let y = segments::measured(log, seg);
            let r: Vec<f64> = y.iter().zip(&base).map(|(a, b)| a - b).collect();
            let mut cols: Vec<Vec<f64>> = Vec::with_capacity(g + SEGMENT_STATES);
            let mut buf = vec![0.0; n];
            for pj in &pt.perturbed {
                let m0j = pj.motor.as_ref().map_or(m0, |m| Self::motor0(m, seg));
                segments::simulate(&pj.plant, log, seg, &x0[s], &m0j, &mut buf);
                let h = pj.step;
                cols.push(buf.iter().zip(&base).map(|(a, b)| (a - b) / h).collect());
            }
            for i in 0..SEGMENT_STATES {
                let mut xi = x0[s];
                xi[i] += FD_STEP;
                segments::simulate(&pt.plant, log, seg, &xi, &m0, &mut buf);
                cols.push(
                    buf.iter()
                        .zip(&base)
                        .map(|(a, b)| (a - b) / FD_STEP)
                        .collect(),
                );
            }
            let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
            let mut blk = Block {
                a: DMatrix::zeros(g, g),
                b: DMatrix::zeros(g, SEGMENT_STATES),
                c: Matrix4::zeros(),
                bg: DVector::zeros(g),
                bx: Vector4::zeros(),
                ssr: dot(&r, &r),
            };
            for i in 0..g + SEGMENT_STATES {
                for j in i..g + SEGMENT_STATES {
                    let v = dot(&cols[i], &cols[j]);
                    match (i < g, j < g) {
                        (true, true) => {
                            blk.a[(i, j)] = v;
                            blk.a[(j, i)] = v;
                        }
                        (true, false) => blk.b[(i, j - g)] = v,
                        _ => {
                            blk.c[(i - g, j - g)] = v;
                            blk.c[(j - g, i - g)] = v;
                        }
                    }
                }
                let v = dot(&cols[i], &r);
                if i < g {
                    blk.bg[i] = v;
                } else {
                    blk.bx[i - g] = v;
                }
            }
            blk
        });
        let ssr: f64 = blocks.iter().map(|b| b.ssr).sum();
        ssr.is_finite().then_some((blocks, ssr))
    }

    /// Fits the free parameters and every segment's initial state.
    pub fn solve(&self) -> Result<Solution, SolveError> {
        self.base
            .validate()
            .map_err(|e| SolveError::Start(e.field()))?;
        let g = self.free.len();
        let mut delta = vec![0.0; g];
        let mut x0: Vec<[f64; SEGMENT_STATES]> = self
            .segments
            .iter()
            .map(|s| segments::initial_guess(&self.logs[s.log], s))
            .collect();
        let (mut blocks, mut ssr) = self.linearize(&delta, &x0).ok_or(SolveError::Diverged)?;
        let mut lambda = 1e-3;
        let mut iterations = 0;
        while iterations < MAX_ITERATIONS {
            iterations += 1;
            let Some((dg, dx)) = step(&blocks, g, lambda) else {
                lambda *= 10.0;
                if lambda > 1e12 {
                    break;
                }
                continue;
            };
            // A trust region on the parameters: no step moves one by more than
            // MAX_PARAMETER_STEP of its scale (the segments' states follow the same factor),
            // so an early step from a poor start cannot throw the fit into a far basin.
            let big = dg.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let shrink = if big > MAX_PARAMETER_STEP {
                MAX_PARAMETER_STEP / big
            } else {
                1.0
            };
            let dx: Vec<Vector4<f64>> = dx.iter().map(|d| d * shrink).collect();
            let cand: Vec<f64> = delta
                .iter()
                .zip(dg.iter())
                .map(|(a, b)| a + b * shrink)
                .collect();
            let cand_x: Vec<[f64; SEGMENT_STATES]> = x0
                .iter()
                .zip(&dx)
                .map(|(a, b)| std::array::from_fn(|i| a[i] + b[i]))
                .collect();
            match self.cost(&cand, &cand_x) {
                Some(c) if c < ssr => {
                    // Small decrease at small damping: a Gauss–Newton step that no longer
                    // helps. (A small decrease under heavy damping is only a short step.)
                    let done = ssr - c <= self.tolerance * ssr && lambda <= 1e-2;
                    if std::env::var_os("CE150_IDENTIFY_TRACE").is_some() {
                        eprintln!("iteration {iterations}: cost {c:.6e}, lambda {lambda:.1e}");
                    }
                    delta = cand;
                    x0 = cand_x;
                    (blocks, ssr) = self.linearize(&delta, &x0).ok_or(SolveError::Diverged)?;
                    lambda = (lambda / 3.0).max(1e-12);
                    if done {
                        break;
                    }
                }
                _ => {
                    lambda *= 4.0;
                    if lambda > 1e12 {
                        break;
                    }
                }
            }
        }
        let schur = schur_inverse(&blocks, g);
        let params = self.params_at(&delta);
        let plant = Plant::new(params).map_err(|e| SolveError::Start(e.field()))?;
        let motor = self.motors(&params);
        let predicted = par_map(self.segments.len(), self.threads, |s| {
            let seg = &self.segments[s];
            let mut out = vec![0.0; 2 * seg.len];
            segments::simulate(
                &plant,
                &self.logs[seg.log],
                seg,
                &x0[s],
                &Self::motor0(&motor, seg),
                &mut out,
            );
            out
        });
        Ok(Solution {
            params,
            x0,
            ssr,
            residuals: self.segments.iter().map(|s| 2 * s.len).sum(),
            schur,
            iterations,
            predicted,
        })
    }
}

/// Marquardt's scaling: λ·diag(M), with a floor so that an undetermined direction stays
/// invertible.
fn damp(d: f64, lambda: f64, floor: f64) -> f64 {
    d + lambda * d.max(floor)
}

/// The damped Gauss–Newton step (parameters, each segment's initial state), by the Schur
/// complement; `None` if the reduced system is not positive definite.
fn step(blocks: &[Block], g: usize, lambda: f64) -> Option<(DVector<f64>, Vec<Vector4<f64>>)> {
    let mut s = DMatrix::<f64>::zeros(g, g);
    let mut rhs = DVector::<f64>::zeros(g);
    let mut cinv = Vec::with_capacity(blocks.len());
    for blk in blocks {
        s += &blk.a;
        rhs += &blk.bg;
        let mut c = blk.c;
        let floor = 1e-12 * c.diagonal().max();
        for i in 0..SEGMENT_STATES {
            c[(i, i)] = damp(c[(i, i)], lambda, floor);
        }
        let ci = c.cholesky()?.inverse();
        if g > 0 {
            let bc = &blk.b * ci;
            s -= &bc * blk.b.transpose();
            rhs -= &bc * blk.bx;
        }
        cinv.push(ci);
    }
    if g > 0 {
        let diag_a: DVector<f64> = blocks
            .iter()
            .fold(DVector::zeros(g), |acc, b| acc + b.a.diagonal());
        let floor = 1e-12 * diag_a.max();
        for i in 0..g {
            s[(i, i)] += lambda * diag_a[i].max(floor);
        }
    }
    let dg = if g > 0 {
        s.cholesky()?.solve(&rhs)
    } else {
        DVector::zeros(0)
    };
    let dx = blocks
        .iter()
        .zip(&cinv)
        .map(|(blk, ci)| {
            let r = if g > 0 {
                blk.bx - blk.b.transpose() * &dg
            } else {
                blk.bx
            };
            ci * r
        })
        .collect();
    Some((dg, dx))
}

/// The parameters' block of (J'J)⁻¹: the inverse of the Schur complement
/// Σ A − Σ B C⁻¹ Bᵀ, by a symmetric eigendecomposition; directions the data do not determine
/// (eigenvalues below 1e-12 of the largest) give infinite variance to the parameters in them.
fn schur_inverse(blocks: &[Block], g: usize) -> DMatrix<f64> {
    let mut s = DMatrix::<f64>::zeros(g, g);
    if g == 0 {
        return s;
    }
    for blk in blocks {
        s += &blk.a;
        if let Some(ch) = blk.c.cholesky() {
            let bc = &blk.b * ch.inverse();
            s -= &bc * blk.b.transpose();
        }
    }
    let s = (&s + s.transpose()) * 0.5;
    let eig = s.symmetric_eigen();
    let top = eig.eigenvalues.iter().cloned().fold(0.0, f64::max);
    let mut inv = DMatrix::<f64>::zeros(g, g);
    let mut lost = vec![false; g];
    for (k, &l) in eig.eigenvalues.iter().enumerate() {
        let v = eig.eigenvectors.column(k);
        if l > 1e-12 * top && l > 0.0 {
            inv += v * v.transpose() / l;
        } else {
            for i in 0..g {
                if v[i].abs() > 1e-3 {
                    lost[i] = true;
                }
            }
        }
    }
    for i in 0..g {
        if lost[i] {
            inv[(i, i)] = f64::INFINITY;
        }
    }
    inv
}
