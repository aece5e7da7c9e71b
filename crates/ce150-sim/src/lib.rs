//! # ce150-sim
//!
//! Scenarios, metrics and the `ce150-sim` command-line tool around [`ce150_core`]: the core
//! does the math, this crate does everything with time series, randomness and I/O.
#![forbid(unsafe_code)]

pub mod builtin;
pub mod file;
pub mod gains;
pub mod log;
pub mod metrics;
pub mod output;
pub mod report;
pub mod rng;
pub mod scenario;
pub mod simulate;
pub mod sweep;
pub mod validate;

pub use builtin::builtin;
pub use scenario::Scenario;
pub use simulate::{SimError, Trace, simulate};
