//! The core's linearisation and trim, and a single plant step, for `Plant` (whose methods
//! delegate here): numpy matrices out, the core's errors as `ValueError`s naming the value.

use ce150_core::linearize::{LinearizeError, OperatingPoint};
use ce150_core::{Plant, PlantState};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::arrays;
use crate::errors;

/// (A, B, C) as numpy float64 arrays of shapes (9, 9), (9, 2) and (2, 9).
pub type Matrices<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
);

/// A state and the inputs that hold it.
pub type Trim<'py> = (Bound<'py, PyArray1<f64>>, (f64, f64));

fn error(e: LinearizeError) -> PyErr {
    errors::value(e.to_string())
}

fn matrix<'py>(
    py: Python<'py>,
    shape: (usize, usize),
    get: impl Fn((usize, usize)) -> f64,
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn(shape, get).into_pyarray(py)
}

/// The state (9,) float64 array `obj`, named `name` in errors.
pub fn state_from(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<PlantState<f64>> {
    let (_, v) = arrays::float64(obj, name, "(9,)", |s| s == [9])?;
    Ok(PlantState::from_column_slice(&v))
}

fn input_from(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; 2]> {
    let (_, v) = arrays::float64(obj, name, "(2,)", |s| s == [2])?;
    Ok([v[0], v[1]])
}

/// The operating point at rest at (`elevation`, `azimuth`), rad.
pub fn operating_point(
    plant: &Plant<f64>,
    elevation: f64,
    azimuth: f64,
) -> PyResult<OperatingPoint> {
    plant.operating_point(elevation, azimuth).map_err(error)
}

/// The trim at (`elevation`, `azimuth`) as numpy: the state and (u₁, u₂).
pub fn trim_arrays<'py>(
    py: Python<'py>,
    plant: &Plant<f64>,
    elevation: f64,
    azimuth: f64,
) -> PyResult<Trim<'py>> {
    let op = operating_point(plant, elevation, azimuth)?;
    Ok((
        op.state.as_slice().to_vec().into_pyarray(py),
        (op.u[0], op.u[1]),
    ))
}

/// A, B, C about `state` and `u` if given (both or neither), else about the trim at
/// (`elevation`, `azimuth`).
pub fn linearize<'py>(
    py: Python<'py>,
    plant: &Plant<f64>,
    elevation: f64,
    azimuth: f64,
    state: Option<&Bound<'py, PyAny>>,
    u: Option<&Bound<'py, PyAny>>,
) -> PyResult<Matrices<'py>> {
    let (x, u) = match (state, u) {
        (Some(s), Some(u)) => (state_from(s, "state")?, input_from(u, "u")?),
        (None, None) => {
            let op = operating_point(plant, elevation, azimuth)?;
            (op.state, op.u)
        }
        _ => {
            return Err(errors::value(
                "state and u: give both (linearise about them) or neither (about the trim)",
            ));
        }
    };
    let lin = plant.linearize(&x, u).map_err(error)?;
    Ok((
        matrix(py, lin.a.shape(), |ij| lin.a[ij]),
        matrix(py, lin.b.shape(), |ij| lin.b[ij]),
        matrix(py, lin.c.shape(), |ij| lin.c[ij]),
    ))
}

/// One plant step of `dt` s from `state` with inputs `u` (saturated by the plant) and optional
/// disturbances `d` (rad/s²); the next state.
pub fn step<'py>(
    py: Python<'py>,
    plant: &Plant<f64>,
    state: &Bound<'py, PyAny>,
    u: &Bound<'py, PyAny>,
    dt: f64,
    d: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let mut x = state_from(state, "state")?;
    let u = input_from(u, "u")?;
    let d = match d {
        Some(d) => input_from(d, "d")?,
        None => [0.0, 0.0],
    };
    if !(dt.is_finite() && dt > 0.0 && dt <= 0.1) {
        return Err(errors::value(format!(
            "dt must be in (0, 0.1] s (got {dt})"
        )));
    }
    plant.step(&mut x, u, d, dt);
    Ok(x.as_slice().to_vec().into_pyarray(py))
}
