//! `canopy._canopy`: the native half of the `canopy` Python package (the Python half,
//! `python/canopy/__init__.py`, wraps it in the `Campaign` class and draws progress).
//!
//! Every table crosses into Python through the Arrow C data interface (`arrow-pyarrow`), so
//! pyarrow, pandas and polars read the buffers Rust filled without a copy. Errors are Python
//! exceptions carrying the same located message as the CLI: [`ScenarioError`] (with `file`,
//! `line`, `column`, `field`), `CampaignError` for a campaign that cannot be run, read or
//! written, `SimulationError` for a replayed run that fails. Long work runs with the GIL
//! released (`Python::detach`), and Ctrl-C stops a campaign as a SIGINT stops the CLI: the part
//! files already written stay, and the same call resumes from them.

mod arrow;
mod campaign;
mod run;

use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

pyo3::create_exception!(
    _canopy,
    ScenarioError,
    PyException,
    "A scenario or dispersion file is invalid: `file`, `line` and `column` (1-based; 0 when the file could not be read) and `field` (the field path, empty for a syntax error) locate it; str() is the CLI's message."
);
pyo3::create_exception!(
    _canopy,
    CampaignError,
    PyException,
    "A campaign could not be run, read or written (bad settings, another campaign in the directory, an unwritable output)."
);
pyo3::create_exception!(
    _canopy,
    SimulationError,
    PyException,
    "A replayed run failed (numerical failure, a limit reached): the message says why."
);

/// A located configuration error as a [`ScenarioError`] with its attributes set.
pub(crate) fn scenario_error(py: Python<'_>, e: &canopy_config::ConfigError) -> PyErr {
    let err = ScenarioError::new_err(e.to_string());
    let value = err.value(py);
    let set = || -> PyResult<()> {
        value.setattr("file", e.file.display().to_string())?;
        value.setattr("line", e.line)?;
        value.setattr("column", e.column)?;
        value.setattr("field", e.path.clone())?;
        value.setattr("message", e.message.clone())
    };
    match set() {
        Ok(()) => err,
        Err(other) => other,
    }
}

/// Any displayable error as a [`CampaignError`].
pub(crate) fn campaign_error(e: impl std::fmt::Display) -> PyErr {
    CampaignError::new_err(e.to_string())
}

/// Checks a scenario file without running it; returns what it holds (counts of parts,
/// bodies, lines, nodes and events), or raises `ScenarioError` located at the problem.
#[pyfunction]
fn validate<'py>(py: Python<'py>, scenario: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let loaded = canopy_config::load_scenario(&scenario).map_err(|e| scenario_error(py, &e))?;
    let s = &loaded.scenario;
    let d = PyDict::new(py);
    d.set_item("file", scenario.display().to_string())?;
    d.set_item("parts", s.parts.len())?;
    d.set_item("bodies", s.bodies.len())?;
    d.set_item("lines", s.lines.len())?;
    d.set_item("nodes", s.nodes.len())?;
    d.set_item("events", s.events.len())?;
    Ok(d)
}

/// The build identity this module records in every campaign it writes (the same as the
/// canopy binary built from the same sources).
#[pyfunction]
fn build_id() -> String {
    build().id
}

pub(crate) fn build() -> canopy_campaign::Build {
    canopy_campaign::this_build!()
}

#[pymodule]
fn _canopy(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("CampaignError", py.get_type::<CampaignError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add_function(wrap_pyfunction!(validate, m)?)?;
    m.add_function(wrap_pyfunction!(build_id, m)?)?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(arrow::summary_table, m)?)?;
    m.add_function(wrap_pyfunction!(campaign::manifest_json, m)?)?;
    m.add_function(wrap_pyfunction!(campaign::replay, m)?)?;
    m.add_function(wrap_pyfunction!(campaign::check, m)?)?;
    m.add_function(wrap_pyfunction!(campaign::report, m)?)?;
    Ok(())
}
