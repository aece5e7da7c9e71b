#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]

pub mod builtin;
pub mod file;
pub mod gains;
pub mod identify;
pub mod log;
pub mod metrics;
pub mod output;
pub mod param_file;
pub mod pil;
pub mod report;
pub mod rng;
pub mod run;
pub mod scenario;
pub mod simulate;
pub mod sweep;
pub mod trace;
pub mod validate;

pub use builtin::builtin;
pub use run::{ResolveError, Run, Summary, compare, resolve, run, run_logged, run_summary};
pub use scenario::Scenario;
pub use simulate::{SimError, simulate};
pub use trace::{AXES, CHANNELS, Trace};
