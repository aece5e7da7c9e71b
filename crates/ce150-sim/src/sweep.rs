//! Monte Carlo over parameter draws: every draw is the scenario with a fresh uniform ±x % draw
//! of the plant's coefficients (the scenario's named per-parameter deviations stay as they are),
//! run on all cores. A draw that fails (diverges, is rejected, panics) is recorded with its
//! parameters and the sweep goes on; a cancel stops it with the draws finished so far.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use ce150_core::{Params, Preset};

use crate::metrics::AxisMetrics;
use crate::rng::Rng;
use crate::scenario::Scenario;
use crate::simulate::SimError;

/// Most draws a sweep may ask for.
pub const MAX_DRAWS: usize = 10_000_000;

/// How to sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepConfig {
    /// Number of draws.
    pub n: usize,
    /// Half-width of the uniform relative draw of every coefficient (0.3 = ±30 %).
    pub uncertainty: f64,
    /// Seed; draw i uses [`draw_seed`]`(seed, i)`.
    pub seed: u64,
    /// Preset (the scenario's own if `None`).
    pub preset: Option<Preset>,
    /// Worker threads (0 = one per core).
    pub threads: usize,
}

/// Widest uniform draw a sweep may ask for (±90 %: every coefficient stays positive).
pub const MAX_UNCERTAINTY: f64 = 0.9;

/// A sweep setting that cannot run.
#[derive(Clone, Debug, PartialEq)]
pub enum SweepError {
    /// The draw count is outside `1..=MAX_DRAWS`.
    Draws(usize),
    /// The uncertainty is outside `[0, MAX_UNCERTAINTY]` or not finite.
    Uncertainty(f64),
    /// A draw range ends before it starts.
    Range(usize, usize),
    /// The scenario itself cannot run.
    Scenario(crate::validate::Invalid),
}

impl std::fmt::Display for SweepError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Draws(n) => write!(f, "the draw count must be in 1..={MAX_DRAWS} (got {n})"),
            Self::Uncertainty(u) => write!(
                f,
                "the uncertainty must be in [0, {MAX_UNCERTAINTY}] (got {u})"
            ),
            Self::Range(a, b) => write!(f, "the draw range {a}..{b} ends before it starts"),
            Self::Scenario(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for SweepError {}

impl SweepConfig {
    /// Checks the settings and that `sc` can run, before hundreds of copies of it do.
    pub fn validate(&self, sc: &Scenario) -> Result<(), SweepError> {
        if self.n == 0 || self.n > MAX_DRAWS {
            return Err(SweepError::Draws(self.n));
        }
        if !(0.0..=MAX_UNCERTAINTY).contains(&self.uncertainty) {
            return Err(SweepError::Uncertainty(self.uncertainty));
        }
        sc.validate(&Params::default())
            .map_err(SweepError::Scenario)
    }

    /// [`Self::validate`] for a part `range` of the draws (an executor's chunk).
    pub fn validate_range(
        &self,
        sc: &Scenario,
        range: std::ops::Range<usize>,
    ) -> Result<(), SweepError> {
        if range.end < range.start {
            return Err(SweepError::Range(range.start, range.end));
        }
        Self {
            n: range.end,
            ..*self
        }
        .validate(sc)
    }
}

/// The index in `metrics` of the worst run: the largest IAE summed over both axes (rad·s).
pub fn worst_index(metrics: &[[AxisMetrics; 2]]) -> Option<usize> {
    metrics
        .iter()
        .enumerate()
        .map(|(i, m)| (i, m[0].iae + m[1].iae))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}

/// One draw's outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct Draw {
    /// Index in the sweep.
    pub index: usize,
    /// Seed of its parameter draw.
    pub seed: u64,
    /// Relative deviation of each coefficient, order of [`Params::PHYSICAL_NAMES`].
    pub relative: [f64; 17],
    /// Metrics (elevation, azimuth), or why the draw failed.
    pub outcome: Result<[AxisMetrics; 2], String>,
}

/// The seed of draw `index` of a sweep seeded `seed`: one SplitMix64 output of a mix of both,
/// so neighbouring seeds and indices give unrelated draws.
pub fn draw_seed(seed: u64, index: usize) -> u64 {
    Rng::new(seed ^ (index as u64).wrapping_mul(0xD1B5_4A32_D192_ED03)).next_u64()
}

/// The scenario of draw `index`.
pub fn draw_scenario(sc: &Scenario, cfg: &SweepConfig, index: usize) -> Scenario {
    let mut s = sc.clone();
    s.deviation.uniform = cfg.uncertainty;
    s.deviation.seed = draw_seed(cfg.seed, index);
    s
}

/// Runs draw `index`; never panics.
pub fn run_draw(
    sc: &Scenario,
    cfg: &SweepConfig,
    index: usize,
    cancel: Option<&AtomicBool>,
) -> Draw {
    let s = draw_scenario(sc, cfg, index);
    let outcome = catch_unwind(AssertUnwindSafe(|| -> Result<[AxisMetrics; 2], String> {
        let m = match crate::run::run_summary(&s, cfg.preset, cancel) {
            Ok(r) => r.metrics,
            Err(SimError::Cancelled(_)) => return Err("cancelled".into()),
            Err(e) => return Err(e.to_string()),
        };
        if m.iter().all(AxisMetrics::is_finite) {
            Ok(m)
        } else {
            Err("diverged (non-finite metrics)".into())
        }
    }))
    .unwrap_or_else(|p| {
        let msg = p
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        Err(format!("panicked: {msg}"))
    });
    Draw {
        index,
        seed: s.deviation.seed,
        relative: s.deviation.relative_deviations(),
        outcome,
    }
}

/// A sweep's draws, sorted by index.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepResult {
    /// Draws that finished (including failed ones).
    pub draws: Vec<Draw>,
    /// Draws asked for.
    pub requested: usize,
    /// Stopped early by a cancel.
    pub cancelled: bool,
}

/// Runs draws `range` on `threads` workers (0 = one per core); `done` counts finished draws for
/// a progress display; `cancel` stops it.
pub fn run_range(
    sc: &Scenario,
    cfg: &SweepConfig,
    range: std::ops::Range<usize>,
    done: &AtomicUsize,
    cancel: Option<&AtomicBool>,
) -> Vec<Draw> {
    let threads = if cfg.threads == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        cfg.threads
    }
    .min(range.len().max(1));
    let next = AtomicUsize::new(range.start);
    let out = Mutex::new(Vec::with_capacity(range.len().min(1 << 16)));
    let cancelled = || cancel.is_some_and(|c| c.load(Ordering::Relaxed));
    let work = || {
        let mut local = Vec::new();
        loop {
            if cancelled() {
                break;
            }
            let i = next.fetch_add(1, Ordering::Relaxed);
            if i >= range.end {
                break;
            }
            let d = run_draw(sc, cfg, i, cancel);
            if d.outcome.as_ref().is_err_and(|e| e == "cancelled") {
                break;
            }
            local.push(d);
            done.fetch_add(1, Ordering::Relaxed);
        }
        out.lock().unwrap_or_else(|e| e.into_inner()).extend(local);
    };
    std::thread::scope(|s| {
        // Threads the system refuses (a process or memory limit) are simply not used; the
        // draws are shared out among those that started, and this thread works too.
        for _ in 1..threads {
            if std::thread::Builder::new().spawn_scoped(s, work).is_err() {
                break;
            }
        }
        work();
    });
    let mut v = out.into_inner().unwrap_or_else(|e| e.into_inner());
    v.sort_by_key(|d| d.index);
    v
}

/// Runs the whole sweep.
pub fn sweep(
    sc: &Scenario,
    cfg: &SweepConfig,
    done: &AtomicUsize,
    cancel: Option<&AtomicBool>,
) -> SweepResult {
    let draws = run_range(sc, cfg, 0..cfg.n.min(MAX_DRAWS), done, cancel);
    SweepResult {
        cancelled: draws.len() < cfg.n,
        requested: cfg.n,
        draws,
    }
}

/// Median, 95th percentile and worst (largest) of one metric over the successful draws.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Distribution {
    /// Median.
    pub median: f64,
    /// 95th percentile (nearest rank).
    pub p95: f64,
    /// Largest.
    pub worst: f64,
}

/// The distribution of `values` (empty: all NaN).
pub fn distribution(values: &mut [f64]) -> Distribution {
    if values.is_empty() {
        return Distribution {
            median: f64::NAN,
            p95: f64::NAN,
            worst: f64::NAN,
        };
    }
    values.sort_by(f64::total_cmp);
    let n = values.len();
    let median = if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    };
    // Nearest rank: the smallest value with at least 95 % of the draws at or below it.
    let rank = ((0.95 * n as f64).ceil() as usize).clamp(1, n);
    Distribution {
        median,
        p95: values[rank - 1],
        worst: values[n - 1],
    }
}

impl SweepResult {
    /// Distribution of metric `pick` of axis `axis` over the successful draws.
    pub fn distribution(&self, axis: usize, pick: impl Fn(&AxisMetrics) -> f64) -> Distribution {
        let mut v: Vec<f64> = self
            .draws
            .iter()
            .filter_map(|d| d.outcome.as_ref().ok().map(|m| pick(&m[axis])))
            .collect();
        distribution(&mut v)
    }

    /// The worst successful draw: the largest IAE summed over both axes (rad·s).
    pub fn worst(&self) -> Option<&Draw> {
        let ok: Vec<&Draw> = self.draws.iter().filter(|d| d.outcome.is_ok()).collect();
        let metrics: Vec<[AxisMetrics; 2]> =
            ok.iter().filter_map(|d| d.outcome.clone().ok()).collect();
        worst_index(&metrics).map(|i| ok[i])
    }

    /// The draws that failed.
    pub fn failures(&self) -> impl Iterator<Item = &Draw> {
        self.draws.iter().filter(|d| d.outcome.is_err())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distribution_uses_nearest_rank() {
        let mut v: Vec<f64> = (1..=100).rev().map(f64::from).collect();
        let d = distribution(&mut v);
        assert_eq!((d.median, d.p95, d.worst), (50.5, 95.0, 100.0));
        let d = distribution(&mut [3.0]);
        assert_eq!((d.median, d.p95, d.worst), (3.0, 3.0, 3.0));
        assert!(distribution(&mut []).median.is_nan());
    }

    #[test]
    fn draw_seeds_differ_across_indices_and_seeds() {
        let a: Vec<u64> = (0..1000).map(|i| draw_seed(0, i)).collect();
        let mut s = a.clone();
        s.sort_unstable();
        s.dedup();
        assert_eq!(s.len(), 1000);
        assert_ne!(draw_seed(1, 0), draw_seed(0, 1));
    }
}
