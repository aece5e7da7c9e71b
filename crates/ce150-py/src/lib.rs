#![doc = include_str!("../README.md")]

use pyo3::prelude::*;

mod arrays;
mod control;
mod errors;
mod gym;
mod identify;
mod linearize;
mod params;
mod plant;
mod run;
mod scenario;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<params::PyParams>()?;
    m.add_class::<plant::PyPlant>()?;
    m.add_class::<control::PyObserver>()?;
    m.add_class::<control::PyController>()?;
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<gym::PyEpisode>()?;
    m.add_class::<identify::PyIdentification>()?;
    m.add_function(wrap_pyfunction!(identify::identify, m)?)?;
    m.add_function(wrap_pyfunction!(run::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(run::write_mcap, m)?)?;
    m.add_function(wrap_pyfunction!(run::sweep_range, m)?)?;
    m.add_function(wrap_pyfunction!(run::distribution, m)?)?;
    m.add_function(wrap_pyfunction!(run::worst, m)?)?;
    m.add(
        "PRESETS",
        ce150_core::Preset::ALL.map(|p| p.name()).to_vec(),
    )?;
    m.add(
        "PARAMETER_NAMES",
        ce150_core::Params::PHYSICAL_NAMES.to_vec(),
    )?;
    m.add("AXES", ce150_sim::AXES.to_vec())?;
    m.add("STATE_NAMES", ce150_core::linearize::STATE_NAMES.to_vec())?;
    m.add("INPUT_NAMES", ce150_core::linearize::INPUT_NAMES.to_vec())?;
    // The tables, as (name, unit, ..., description) tuples: the Python layer and the stubs
    // derive their names from these.
    let channels: Vec<_> = ce150_sim::CHANNELS
        .iter()
        .map(|c| {
            let kind = match c.kind {
                ce150_sim::trace::Kind::Number => "float64",
                ce150_sim::trace::Kind::Boolean => "bool",
            };
            (c.name, c.unit, c.topic, kind, c.description)
        })
        .collect();
    m.add("CHANNELS", channels)?;
    let metrics: Vec<_> = ce150_sim::metrics::METRICS
        .iter()
        .map(|x| (x.name, x.unit, x.description))
        .collect();
    m.add("METRICS", metrics)?;
    m.add(
        "METRIC_NAMES",
        ce150_sim::metrics::METRICS.map(|x| x.name).to_vec(),
    )?;
    let gains: Vec<_> = ce150_sim::gains::GAINS
        .iter()
        .map(|g| (g.name, g.unit, g.law, g.description))
        .collect();
    m.add("GAINS", gains)?;
    m.add(
        "GAIN_NAMES",
        ce150_sim::gains::GAINS.map(|g| g.name).to_vec(),
    )?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
