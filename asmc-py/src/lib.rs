//! Python bindings of asmc (module `asmc._asmc`, wrapped by the `asmc` package in
//! `python/asmc`): the programs' work as functions ([`formation`]), a first-order plant from
//! Python callables under the paper's laws ([`user_plant`]) and the verification library
//! ([`verify`]).
//!
//! Parameter errors become `ValueError` with the Rust message (name, value, rule); a run that
//! stops (constraint violated, state not finite, ...) returns its stop as data.
#![warn(missing_docs)]

pub mod formation;
pub mod user_plant;
pub mod verify;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// A Rust error as a Python `ValueError` carrying its message.
pub(crate) fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The extension module `asmc._asmc`.
#[pymodule]
fn _asmc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(formation::formation_run, m)?)?;
    m.add_function(wrap_pyfunction!(formation::table1_rows, m)?)?;
    m.add_function(wrap_pyfunction!(user_plant::simulate_plant, m)?)?;
    m.add_function(wrap_pyfunction!(verify::verify_random, m)?)?;
    m.add_function(wrap_pyfunction!(verify::verify_case, m)?)?;
    m.add_function(wrap_pyfunction!(verify::falsify, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
