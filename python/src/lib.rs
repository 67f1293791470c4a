//! bondkit in Python: the native module `bondkit._native`, built by maturin
//! (`pip install ./python`) and re-exported by the pure-Python package `bondkit`.
//!
//! The bindings are a thin layer over the library crates: a [`model::Model`] wraps
//! a `bondgraph::model::BondGraph` (read from a file or built call by call, as in
//! Rust), [`equations::Equations`] the derived `bondgraph::equations::Equations`,
//! [`trajectory::Trajectory`] a simulation's `bondgraph::simulation::Trajectory`
//! and [`formation::Run`] a `formation::Run`. Nothing here derives, integrates or
//! checks anything itself: every number comes from the Rust crates, so that the
//! Python results are the command line's to the last bit.
//!
//! Errors cross the boundary as Python exceptions ([`errors`]): bad input is a
//! `ModelError` with the line and column it was found at, a failed integration a
//! `SolverError` with its time. Every entry point runs under
//! [`errors::guarded`], which turns a panic — a bug, never bad input — into an
//! ordinary exception instead of unwinding into the interpreter.

mod equations;
mod errors;
mod formation;
mod model;
mod trajectory;

use pyo3::prelude::*;

/// The compiled core of bondkit (import `bondkit`, not this module).
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ModelError", py.get_type::<errors::ModelError>())?;
    m.add("SolverError", py.get_type::<errors::SolverError>())?;
    m.add("InternalError", py.get_type::<errors::InternalError>())?;
    m.add_class::<model::ElementKind>()?;
    m.add_class::<model::Model>()?;
    m.add_class::<equations::Equations>()?;
    m.add_class::<trajectory::Trajectory>()?;
    m.add_class::<formation::Run>()?;
    m.add_function(wrap_pyfunction!(model::load, m)?)?;
    m.add_function(wrap_pyfunction!(model::loads, m)?)?;
    m.add_function(wrap_pyfunction!(formation::run, m)?)?;
    Ok(())
}
