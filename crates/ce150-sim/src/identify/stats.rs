//! What the fit says about itself: standard errors, 95 % intervals and correlations from the
//! Jacobian at the optimum, which parameters the data determine, and the fit per channel.

use ce150_core::Params;
use nalgebra::DMatrix;

use super::input::IdLog;
use super::segments::Segment;

/// Two-sided 95 % quantile of the normal distribution (the residuals number in the tens of
/// thousands, so Student's t is the normal).
pub const Z95: f64 = 1.959_963_984_540_054;

/// A parameter whose standard error exceeds this fraction of its estimate is reported as not
/// determined by the data.
pub const DETERMINED_REL_SE: f64 = 0.01;

/// Correlations above this in magnitude are reported.
pub const CORRELATION_WARNING: f64 = 0.95;

/// The channels the fit is scored on, as reports name them.
pub const FIT_CHANNELS: [&str; 2] = ["elevation", "azimuth"];

/// What excites a parameter, for the warning when the data do not determine it.
pub fn excitation_hint(name: &str) -> &'static str {
    match name {
        "mgl" | "a1" | "b1" => {
            "static holds at several elevations (the gravity torque against the main rotor's static characteristic) and elevation steps"
        }
        "b_psi" | "c_psi" => {
            "elevation moves at several speeds (a multisine on the elevation reference)"
        }
        "k_g" => "azimuth moves at speed while the main rotor runs away from the horizontal",
        "c_cf" => "fast azimuth rotation away from the horizontal (φ̇² sin ψ cos ψ)",
        "b_phi" | "c_phi" => {
            "azimuth moves at several speeds (a multisine on the azimuth reference)"
        }
        "a2" | "b2" => "azimuth steps of both signs and sizes (the tail rotor over its range)",
        "t1" | "t2" => "fast command changes (PRBS or a multisine to several Hz)",
        "k_r" | "t_z" | "t_p" => {
            "main-rotor command changes while the azimuth is free to react (elevation steps with the azimuth held)"
        }
        _ => "more varied excitation",
    }
}

/// The estimate of one free parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// Field name in [`Params::FIELDS`].
    pub name: &'static str,
    /// Unit.
    pub unit: &'static str,
    /// Estimate, in the unit.
    pub value: f64,
    /// Standard error, in the unit (infinite if the data do not determine it).
    pub stderr: f64,
    /// 95 % interval.
    pub interval: (f64, f64),
    /// Whether the data determine it (standard error at most [`DETERMINED_REL_SE`] of it).
    pub determined: bool,
}

/// Estimates, covariance and correlation of the free parameters.
pub fn estimates(
    params: &Params,
    free: &[usize],
    scale: &[f64],
    schur_inverse: &DMatrix<f64>,
    sigma2: f64,
) -> (Vec<Estimate>, DMatrix<f64>) {
    let g = free.len();
    let cov = DMatrix::from_fn(g, g, |i, j| {
        sigma2 * schur_inverse[(i, j)] * scale[i] * scale[j]
    });
    let est = free
        .iter()
        .enumerate()
        .map(|(k, &i)| {
            let f = &Params::FIELDS[i];
            let value = (f.get)(params);
            let se = cov[(k, k)].max(0.0).sqrt();
            let se = if se.is_finite() { se } else { f64::INFINITY };
            Estimate {
                name: f.name,
                unit: f.unit,
                value,
                stderr: se,
                interval: (value - Z95 * se, value + Z95 * se),
                determined: se <= DETERMINED_REL_SE * value.abs(),
            }
        })
        .collect();
    let corr = DMatrix::from_fn(g, g, |i, j| {
        let d = (cov[(i, i)] * cov[(j, j)]).sqrt();
        if i == j {
            1.0
        } else if d.is_finite() && d > 0.0 {
            cov[(i, j)] / d
        } else {
            0.0
        }
    });
    (est, corr)
}

/// Standard deviation of `y`.
pub fn spread(y: &[f64]) -> f64 {
    let n = y.len().max(1) as f64;
    let mean = y.iter().sum::<f64>() / n;
    (y.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n).sqrt()
}

/// NRMSE fit, %, per channel (elevation, azimuth) of each log: 100 (1 − ‖y − ŷ‖ / ‖y − ȳ‖)
/// over the samples the segments cover.
pub fn fit_percent(logs: &[IdLog], segments: &[Segment], predicted: &[Vec<f64>]) -> Vec<[f64; 2]> {
    let mut err = vec![[0.0f64; 2]; logs.len()];
    let mut covered: Vec<[Vec<f64>; 2]> = vec![[Vec::new(), Vec::new()]; logs.len()];
    for (seg, p) in segments.iter().zip(predicted) {
        for k in 0..seg.len {
            for c in 0..2 {
                let y = logs[seg.log].y[c][seg.start + k];
                let e = y - p[2 * k + c];
                err[seg.log][c] += e * e;
                covered[seg.log][c].push(y);
            }
        }
    }
    covered
        .iter()
        .zip(&err)
        .map(|(ys, e)| {
            std::array::from_fn(|c| {
                let y = &ys[c];
                let mean = y.iter().sum::<f64>() / y.len().max(1) as f64;
                let var: f64 = y.iter().map(|v| (v - mean) * (v - mean)).sum();
                if var > 0.0 {
                    100.0 * (1.0 - (e[c] / var).sqrt())
                } else {
                    f64::NAN
                }
            })
        })
        .collect()
}
