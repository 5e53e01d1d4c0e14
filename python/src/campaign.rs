//! An existing campaign directory from Python: its manifest, a run replayed with its time
//! history, the requirement verdicts and the HTML report, as `canopy replay`, `canopy check`
//! and `canopy report` give them.

use crate::arrow::columns_table;
use crate::{SimulationError, campaign_error, scenario_error};
use arrow_pyarrow::{PyArrowType, Table};
use canopy_campaign::manifest::{Manifest, Method};
use canopy_campaign::Campaign;
use canopy_parquet::{TypedColumn, Values};
use canopy_summary::check as req;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::{Path, PathBuf};

fn manifest(dir: &Path) -> PyResult<Manifest> {
    Manifest::read(&dir.join("manifest.json")).map_err(campaign_error)
}

/// The campaign's `manifest.json`, as text (the Python side parses it).
#[pyfunction]
pub fn manifest_json(dir: PathBuf) -> PyResult<String> {
    std::fs::read_to_string(dir.join("manifest.json"))
        .map_err(|e| campaign_error(format!("{}: {e}", dir.join("manifest.json").display())))
}

/// Reruns run `run` of the campaign in `dir` alone, with its time history sampled at
/// `history_rate` Hz. Returns `(history, row, differences)`: the history as a table (one
/// column per quantity, units in the field metadata), the rerun's summary row as a one-row
/// table with the campaign's columns, and the columns in which that row differs from the
/// campaign's (empty: identical bit for bit).
#[pyfunction]
#[pyo3(signature = (dir, run, history_rate=50.0))]
pub fn replay(
    py: Python<'_>,
    dir: PathBuf,
    run: u64,
    history_rate: f64,
) -> PyResult<(PyArrowType<Table>, PyArrowType<Table>, Vec<String>)> {
    if !(history_rate > 0.0 && history_rate.is_finite()) {
        return Err(campaign_error(format!(
            "history_rate must be > 0, got {history_rate}"
        )));
    }
    let m = manifest(&dir)?;
    if run >= m.runs {
        return Err(campaign_error(format!(
            "run {run} is not in this campaign of {} runs",
            m.runs
        )));
    }
    if m.method == Method::Subset {
        return Err(campaign_error(
            "a subset-simulation row is replayed from its recorded coordinates by `canopy replay DIR --run K`",
        ));
    }
    let source = canopy_config::load_source(Path::new(&m.scenario_file))
        .map_err(|e| scenario_error(py, &e))?;
    let disp = match m.dispersions_file.as_deref() {
        Some(d) => Some(
            canopy_dispersion::load_dispersions(Path::new(d)).map_err(|e| scenario_error(py, &e))?,
        ),
        None => None,
    };
    let mut changed = Vec::new();
    if m.scenario_inputs_sha256 != source.base().inputs_sha256() {
        changed.push("the scenario inputs");
    }
    if disp.as_ref().is_some_and(|d| {
        m.dispersions_sha256.as_deref() != Some(canopy_summary::sha256_hex(&d.text).as_str())
    }) {
        changed.push("the dispersions");
    }
    if !changed.is_empty() {
        return Err(campaign_error(format!(
            "{} changed since the campaign ran (SHA-256 differs from manifest.json); replay needs the inputs the campaign ran",
            changed.join(" and ")
        )));
    }
    let mut campaign = Campaign::new(&source, disp.as_ref(), crate::build());
    campaign
        .set_max_run_wall_s(m.max_run_wall_s)
        .map_err(campaign_error)?;
    let record = py.detach(|| campaign.run_one(m.seed, run, Some(history_rate)));
    let row = campaign.table(std::slice::from_ref(&record));
    let differences = compare_row(&dir, &m, run, &row).map_err(campaign_error)?;
    let output = record
        .result
        .map_err(|e| SimulationError::new_err(format!("run {run} failed: {e}")))?;
    let history = output
        .history
        .as_ref()
        .map(canopy_campaign::history::columns)
        .unwrap_or_default();
    let typed: Vec<TypedColumn> = history
        .into_iter()
        .map(|c| TypedColumn {
            name: c.name,
            unit: c.unit.to_string(),
            values: Values::F64(c.values),
        })
        .collect();
    let meta = vec![
        ("campaign_seed".to_string(), m.seed.to_string()),
        ("campaign_run".to_string(), run.to_string()),
        ("history_rate_hz".to_string(), history_rate.to_string()),
    ];
    let history = columns_table(&typed, &meta).map_err(campaign_error)?;
    let row = columns_table(&row, &[]).map_err(campaign_error)?;
    Ok((PyArrowType(history), PyArrowType(row), differences))
}

/// The columns (`name (campaign X, replay Y)`) in which `row` differs from run `run`'s row in
/// the campaign's part file, bit for bit.
fn compare_row(dir: &Path, m: &Manifest, run: u64, row: &[TypedColumn]) -> Result<Vec<String>, String> {
    let part = m
        .part_holding(run)
        .ok_or_else(|| format!("no part file of {} holds run {run}", dir.display()))?;
    let t = canopy_parquet::read_table(&dir.join(&part.file)).map_err(|e| e.to_string())?;
    let i = t
        .columns
        .iter()
        .find(|c| c.name == canopy_summary::columns::RUN_ID)
        .and_then(|c| match &c.values {
            Values::U64(v) => v.iter().position(|r| *r == run),
            _ => None,
        })
        .ok_or_else(|| format!("{} has no row for run {run}", part.file))?;
    let cell = |v: &Values, i: usize| match v {
        Values::F64(v) => v.get(i).map(|x| format!("{:e} (bits {:016x})", x, x.to_bits())),
        Values::U64(v) => v.get(i).map(u64::to_string),
        Values::Text(v) => v.get(i).map(|x| format!("{x:?}")),
    };
    let mut diffs = Vec::new();
    for c in &t.columns {
        let new = row.iter().find(|r| r.name == c.name).and_then(|r| cell(&r.values, 0));
        let old = cell(&c.values, i);
        if old != new {
            diffs.push(format!(
                "{} (campaign {}, replay {})",
                c.name,
                old.unwrap_or_else(|| "absent".into()),
                new.unwrap_or_else(|| "absent".into())
            ));
        }
    }
    Ok(diffs)
}

/// The scenario's requirements judged on the campaign's rows (a subset campaign's on its
/// level 0), one dict per check: `requirement`, `passed`, `column`, `unit`, `statistic`,
/// `value`, `op`, `bound`, `margin`, `n`, `worst_run`.
#[pyfunction]
pub fn check<'py>(py: Python<'py>, dir: PathBuf) -> PyResult<Bound<'py, PyList>> {
    let m = manifest(&dir)?;
    let scenario = PathBuf::from(&m.scenario_file);
    let loaded = canopy_config::load_scenario(&scenario).map_err(|e| scenario_error(py, &e))?;
    let reqs = match &loaded.requirements {
        Some(v) => req::parse(v).map_err(|e| campaign_error(format!("{}: {e}", scenario.display())))?,
        None => Vec::new(),
    };
    let verdicts = py.detach(|| -> Result<Vec<req::Verdict>, String> {
        let mut table = canopy_summary::read_summary(&dir).map_err(|e| e.to_string())?;
        if let Some(level0) = canopy_summary::parts::subset_level_zero(&table) {
            table = level0;
        }
        Ok(req::evaluate(&reqs, &table))
    });
    let list = PyList::empty(py);
    for v in verdicts.map_err(campaign_error)? {
        let d = PyDict::new(py);
        d.set_item("requirement", &v.what)?;
        d.set_item("passed", v.pass)?;
        d.set_item("column", &v.column)?;
        d.set_item("unit", &v.unit)?;
        d.set_item("statistic", &v.statistic)?;
        d.set_item("value", v.value)?;
        d.set_item("op", &v.op)?;
        d.set_item("bound", v.bound)?;
        d.set_item("margin", v.margin)?;
        d.set_item("n", v.n)?;
        d.set_item("worst_run", v.worst_run)?;
        list.append(d)?;
    }
    Ok(list)
}

/// Writes the campaign's HTML report (with report.md, report.json and the figures) into
/// `out` (default `dir/report`, replaced when it is an earlier report) and returns the path
/// of its `index.html`. The requirements come from the scenario the campaign ran, when it is
/// unchanged.
#[pyfunction]
#[pyo3(signature = (dir, out=None))]
pub fn report(py: Python<'_>, dir: PathBuf, out: Option<PathBuf>) -> PyResult<PathBuf> {
    let out = out.unwrap_or_else(|| dir.join("report"));
    if out.exists() && !out.join("report.json").exists() {
        return Err(campaign_error(format!(
            "{} exists and is not a canopy report (no report.json); refusing to replace it",
            out.display()
        )));
    }
    let m = manifest(&dir)?;
    if m.method == Method::Subset {
        return Err(campaign_error(
            "the report of a subset-simulation campaign is written by `canopy report DIR`",
        ));
    }
    let mut notes = Vec::new();
    let (requirements, settings) = match canopy_config::load_scenario(Path::new(&m.scenario_file)) {
        Ok(loaded) if canopy_summary::sha256_hex(&loaded.text) == m.scenario_sha256 => {
            let reqs = match &loaded.requirements {
                Some(v) => req::parse(v).map_err(campaign_error)?,
                None => Vec::new(),
            };
            (reqs, loaded.report.clone())
        }
        _ => {
            notes.push(format!("{} is not readable or has changed since the campaign ran, so its requirements, envelopes and target are not shown", m.scenario_file));
            Default::default()
        }
    };
    let tmp = out.with_file_name(format!(
        ".{}.tmp-{}",
        out.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
        std::process::id()
    ));
    let written = py.detach(|| -> Result<(), String> {
        let table = canopy_summary::read_campaign(&dir).map_err(|e| e.to_string())?;
        let input = canopy_report::Input {
            table: (&table.columns).into(),
            metadata: &table.metadata,
            parts: table.parts,
            campaign_dir: dir.display().to_string(),
            command: "canopy".into(),
            requirements,
            settings,
            notes,
            finished_utc: m.finished_utc.clone().or_else(|| m.merge.as_ref().map(|r| r.merged_utc.clone())),
            generated_utc: canopy_campaign::time::now_rfc3339(),
            report_version: crate::build().id,
            subset: None,
        };
        let _ = std::fs::remove_dir_all(&tmp);
        if let Err(e) = canopy_report::write(&input, &tmp) {
            let _ = std::fs::remove_dir_all(&tmp);
            return Err(e.to_string());
        }
        if out.exists() {
            std::fs::remove_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
        }
        std::fs::rename(&tmp, &out).map_err(|e| format!("{}: {e}", out.display()))
    });
    written.map_err(campaign_error)?;
    Ok(out.join("index.html"))
}
