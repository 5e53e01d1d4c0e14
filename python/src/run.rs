//! `canopy.run`: a campaign run from Python, on a worker thread with the GIL released, while
//! the calling thread draws progress and watches for Ctrl-C.

use crate::{campaign_error, scenario_error};
use canopy_campaign::{Campaign, CampaignError, Progress, Settings};
use canopy_dispersion::DispersionFile;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// Runs a dispersed Monte Carlo campaign into `out` (resuming the same campaign there, as
/// `canopy run` does) and returns `out`. `progress`, if given, is called with a dict (`done`,
/// `total`, `failed`, `elapsed_s`, `kept`) after each batch. Ctrl-C stops it after the runs
/// in flight: the complete part files stay, the same call resumes, and KeyboardInterrupt is
/// raised.
#[pyfunction]
#[pyo3(signature = (scenario=None, *, dispersions=None, n=500, seed=1, threads=None, out=PathBuf::from("out/campaign"), batch_size=100, force=false, max_run_wall_s=None, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn run(
    py: Python<'_>,
    scenario: Option<PathBuf>,
    dispersions: Option<PathBuf>,
    n: u64,
    seed: u64,
    threads: Option<usize>,
    out: PathBuf,
    batch_size: u64,
    force: bool,
    max_run_wall_s: Option<f64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<PathBuf> {
    if n == 0 || batch_size == 0 || threads == Some(0) {
        return Err(campaign_error("n, batch_size and threads must be > 0"));
    }
    let disp = resolve_dispersions(py, scenario.as_deref(), dispersions.as_deref())?;
    let scenario_path = scenario.unwrap_or_else(|| disp.scenario.clone());
    let source =
        canopy_config::load_source(&scenario_path).map_err(|e| scenario_error(py, &e))?;
    disp.check_against(&source.document)
        .map_err(|e| scenario_error(py, &e))?;
    if force && out.exists() {
        std::fs::remove_dir_all(&out)
            .map_err(|e| campaign_error(format!("removing {}: {e}", out.display())))?;
    }
    let cancel = AtomicBool::new(false);
    let mut campaign = Campaign::new(&source, Some(&disp), crate::build());
    campaign
        .set_max_run_wall_s(max_run_wall_s)
        .map_err(campaign_error)?;
    campaign.cancel_on(&cancel);
    let settings = Settings {
        seed,
        runs: n,
        batch_size,
        threads,
        shard: None,
    };
    let latest: Mutex<Option<Progress>> = Mutex::new(None);
    let result = std::thread::scope(|s| -> PyResult<_> {
        let (c, settings, out, latest) = (&campaign, &settings, &out, &latest);
        let worker = s.spawn(move || {
            c.run(settings, out, &mut |p| {
                if let Ok(mut l) = latest.lock() {
                    *l = Some(p);
                }
            })
        });
        let mut raised: Option<PyErr> = None;
        loop {
            let finished = worker.is_finished();
            if let Some(p) = latest.lock().ok().and_then(|mut l| l.take())
                && let Some(cb) = &progress
                && raised.is_none()
                && let Err(e) = report(py, cb, &p)
            {
                cancel.store(true, Ordering::Relaxed);
                raised = Some(e);
            }
            if finished {
                break;
            }
            if raised.is_none()
                && let Err(e) = py.check_signals()
            {
                cancel.store(true, Ordering::Relaxed);
                raised = Some(e);
            }
            py.detach(|| std::thread::sleep(Duration::from_millis(50)));
        }
        let result = worker
            .join()
            .map_err(|_| campaign_error("the campaign's thread panicked"))?;
        match raised {
            // an interrupt that stopped the campaign is reported below, with where it stands
            Some(e)
                if e.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py)
                    && matches!(result, Err(CampaignError::Interrupted)) =>
            {
                Ok(result)
            }
            Some(e) => Err(e),
            None => Ok(result),
        }
    })?;
    match result {
        Ok(_) => Ok(out),
        Err(CampaignError::Interrupted) => Err(pyo3::exceptions::PyKeyboardInterrupt::new_err(
            format!(
                "campaign interrupted; the part files in {} are complete, and the same call resumes from them",
                out.display()
            ),
        )),
        Err(e) => Err(campaign_error(format!(
            "campaign stopped: {e}; the part files already in {} are complete, and the same call resumes from them",
            out.display()
        ))),
    }
}

/// Calls the progress callback with a dict of the counts.
fn report(py: Python<'_>, cb: &Py<PyAny>, p: &Progress) -> PyResult<()> {
    let d = PyDict::new(py);
    d.set_item("done", p.done)?;
    d.set_item("total", p.total)?;
    d.set_item("failed", p.failed)?;
    d.set_item("elapsed_s", p.elapsed_s)?;
    d.set_item("kept", p.kept)?;
    cb.call1(py, (d,))?;
    Ok(())
}

/// The dispersion file: the one named, or the one in `dispersions/` (beside the scenario's
/// folder, or in the working directory) whose `scenario:` names the scenario, preferring one
/// with the scenario's own file name, as `canopy run SCENARIO` chooses it.
fn resolve_dispersions(
    py: Python<'_>,
    scenario: Option<&Path>,
    dispersions: Option<&Path>,
) -> PyResult<DispersionFile> {
    let load = |p: &Path| canopy_dispersion::load_dispersions(p).map_err(|e| scenario_error(py, &e));
    if let Some(d) = dispersions {
        return load(d);
    }
    let Some(scenario) = scenario else {
        return Err(campaign_error(
            "name a scenario, or a dispersion file with dispersions=",
        ));
    };
    canopy_config::read_text(scenario).map_err(|e| scenario_error(py, &e))?;
    match canopy_dispersion::find_for_scenario(scenario) {
        Ok(one) => load(&one),
        Err((dirs, found)) => Err(campaign_error(format!(
            "{}: no dispersions= given, and {} dispersion files in {} name it; pass dispersions=FILE",
            scenario.display(),
            found.len(),
            dirs.iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ))),
    }
}
