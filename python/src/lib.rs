//! The Python package `furuta`'s extension module `furuta._furuta`: the binding of the
//! workspace's crates (the identifier, the simulator, the linearisation, the FMU packer) with
//! no physics and no estimator of its own. `furuta/__init__.py` re-exports it, and takes
//! pandas frames and other array-likes apart into float64 arrays before they reach it.
//!
//! Errors are the command line's messages as Python exceptions: `ValueError` for bad input (the
//! log's file, line and column, or its channel and sample), `FileNotFoundError` for a missing
//! file, `OSError` for another failure to read or write, `furuta.PoorFit` (a `ValueError`) for a
//! fit whose numbers mean nothing, carrying the fit as its `fit`.

use pyo3::prelude::*;

mod design;
mod errors;
mod fit;
mod fmu;
mod log;
mod rig;
mod tools;

/// The module `furuta._furuta`.
#[pymodule]
fn _furuta(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("PoorFit", m.py().get_type::<errors::PoorFit>())?;
    m.add_class::<rig::Rig>()?;
    m.add_class::<log::Log>()?;
    m.add_class::<fit::Fit>()?;
    m.add_function(wrap_pyfunction!(fit::identify, m)?)?;
    m.add_function(wrap_pyfunction!(tools::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(tools::linearize, m)?)?;
    m.add_function(wrap_pyfunction!(tools::synth, m)?)?;
    m.add_function(wrap_pyfunction!(tools::validate, m)?)?;
    m.add_function(wrap_pyfunction!(fmu::fmu, m)?)?;
    m.add_function(wrap_pyfunction!(design::design, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
