//! Python bindings of uavcomp: the Rust library itself behind `import uavcomp`, numpy arrays in
//! and out.
//!
//! This crate is the extension module `uavcomp._uavcomp`; the Python package `uavcomp`
//! (`python/uavcomp/`) re-exports it, wraps results into objects with `to_dataframe()` and
//! `to_json()`, and ships type stubs. Everything a Python call does is a call of the Rust API
//! with the same validation; the exception types are those numpy and scipy users expect
//! ([`errors`]); arguments are read without silent coercion ([`args`]); long calls release the
//! GIL and stop within a second on Ctrl-C ([`interrupt`]).
//!
//! Units as in the library: metres, seconds, m/s; densities per km² at this edge (the keyword
//! `density_per_km2`), thresholds in dB at this edge, rates in nats.
//!
//! Modules: [`network`] (`Network`), [`channel`] (`Channel`), [`value`] (hash and pickling), [`evaluator`] (`Evaluator`), [`simulate`]
//! (the Monte Carlo run), [`studies`] (studies and the case studies), [`optimize`] (network
//! design through the CLI's `optimize`).

mod args;
mod channel;
mod errors;
mod evaluator;
mod interrupt;
mod network;
mod optimize;
mod simulate;
mod studies;
mod value;

use pyo3::prelude::*;

/// The extension module `uavcomp._uavcomp`.
#[pymodule]
fn _uavcomp(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<network::Network>()?;
    m.add_class::<channel::Channel>()?;
    m.add_class::<evaluator::Evaluator>()?;
    m.add_function(wrap_pyfunction!(simulate::_simulate, m)?)?;
    m.add_function(wrap_pyfunction!(studies::_study, m)?)?;
    m.add_function(wrap_pyfunction!(optimize::_optimize, m)?)?;
    m.add_function(wrap_pyfunction!(studies::_formation_case_study, m)?)?;
    m.add_function(wrap_pyfunction!(studies::_tracking_case_study, m)?)?;
    m.add(
        "UnsupportedError",
        py.get_type::<errors::UnsupportedError>(),
    )?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // The limits shared with the CLI, for the Python package's docstrings and checks.
    let limits = pyo3::types::PyDict::new(py);
    limits.set_item("max_drops", args::MAX_DROPS)?;
    limits.set_item("max_seed", args::MAX_SEED)?;
    limits.set_item("max_thresholds", args::MAX_THRESHOLDS)?;
    limits.set_item("max_threshold_db", args::MAX_THRESHOLD_DB)?;
    limits.set_item("max_threads", args::MAX_THREADS)?;
    m.add("LIMITS", limits)?;
    Ok(())
}
