//! The Python bindings (`empathy_runtime._native`): the in-process engine
//! with Python-played slots ([`env::Env`]), an agent over zenoh played
//! from Python ([`agent::AgentLink`]), and their errors. Nothing of the
//! wire, the signatures or the worlds is written again here: it calls the
//! `agent`, `local-engine` and `worlds` crates.

mod agent;
mod encode;
mod env;
mod errors;

use pyo3::prelude::*;

/// Every world's name.
#[pyfunction]
#[pyo3(name = "worlds")]
fn world_names() -> Vec<&'static str> {
    ::worlds::names()
}

/// The kinds table, as `agent kinds` prints it (markdown).
#[pyfunction]
fn kinds_markdown() -> String {
    ::worlds::tables::kinds_markdown()
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<env::Env>()?;
    m.add_class::<agent::AgentLink>()?;
    m.add_function(wrap_pyfunction!(world_names, m)?)?;
    m.add_function(wrap_pyfunction!(kinds_markdown, m)?)?;
    m.add_function(wrap_pyfunction!(agent::check_agent_args, m)?)?;
    m.add("SOFTWARE_VERSION", protocol::SOFTWARE_VERSION)?;
    errors::register(m)?;
    Ok(())
}
