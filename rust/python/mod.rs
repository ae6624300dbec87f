//! The binding layer `drysusp._core`: converts arguments, releases the interpreter lock around
//! long calls, maps Rust errors to Python exceptions. No physics here.

// A Python signature with keyword arguments becomes one Rust argument per keyword.
#![allow(clippy::too_many_arguments)]

use pyo3::create_exception;
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

use crate::error::Error;

mod drying;
mod front;
mod material;
mod records;
mod scene_options;
mod simulation;
mod specimen;

create_exception!(
    drysusp,
    SimulationError,
    PyRuntimeError,
    "A numerical failure during a run; the message names the quantity, particle and step."
);

/// Maps a core error to the Python exception a user expects.
pub(crate) fn to_py_err(error: Error) -> PyErr {
    match &error {
        Error::InvalidInput { .. } => PyValueError::new_err(error.to_string()),
        Error::Simulation { .. } => SimulationError::new_err(error.to_string()),
        Error::Interrupted { .. } => PyKeyboardInterrupt::new_err(error.to_string()),
        Error::Order { .. } => PyRuntimeError::new_err(error.to_string()),
    }
}

impl From<Error> for PyErr {
    fn from(error: Error) -> PyErr {
        to_py_err(error)
    }
}

/// Raises the exception a core error of `kind` maps to; lets tests check the mapping without
/// building a failing simulation.
#[pyfunction]
fn _raise_error(kind: &str) -> PyResult<()> {
    let error = match kind {
        "invalid" => Error::invalid("parameter", "deliberately bad value"),
        "simulation" => Error::simulation("velocity", Some(3), Some(7), "deliberate failure"),
        "interrupted" => Error::Interrupted { step: 5 },
        other => Error::invalid("kind", format!("unknown error kind {other:?}")),
    };
    Err(to_py_err(error))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("build_profile", if cfg!(debug_assertions) { "debug" } else { "release" })?;
    m.add("SimulationError", m.py().get_type::<SimulationError>())?;
    m.add_function(wrap_pyfunction!(_raise_error, m)?)?;
    material::register(m)?;
    specimen::register(m)?;
    front::register(m)?;
    simulation::register(m)?;
    drying::register(m)?;
    Ok(())
}
