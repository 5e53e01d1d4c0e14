//! One run's output directory (`canopy sim`, `canopy replay`): summary.json, history.parquet and
//! figures, written to a temporary sibling and renamed into place.

use crate::{figures, provenance, summary};
use canopy_campaign::history;
use anyhow::Context;
use std::path::{Path, PathBuf};

/// Writes one run's summary.json, history.parquet and figures into `dir`; `extra` adds
/// provenance (a replay's seed and run index).
pub(crate) fn write_outputs(
    dir: &Path,
    loaded: &canopy_config::LoadedScenario,
    run: &canopy_sim::RunOutput,
    wall_s: f64,
    extra: &[(String, String)],
) -> anyhow::Result<()> {
    if dir.exists() {
        std::fs::remove_dir_all(dir)
            .with_context(|| format!("removing stale {}", dir.display()))?;
    }
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut json = summary::json(loaded, run, wall_s);
    for (k, v) in extra {
        json[k.as_str()] = serde_json::Value::String(v.clone());
    }
    let text = serde_json::to_string_pretty(&json)?;
    std::fs::write(dir.join("summary.json"), text + "\n")
        .with_context(|| format!("writing {}", dir.join("summary.json").display()))?;
    if let Some(h) = &run.history {
        let mut meta = provenance::metadata(loaded);
        meta.extend(extra.iter().cloned());
        canopy_parquet::write_columns(&dir.join("history.parquet"), &history::columns(h), &meta)?;
        let figs = dir.join("figures");
        std::fs::create_dir_all(&figs)?;
        figures::write_all(&figs, &loaded.scenario, run, h)?;
    }
    Ok(())
}

/// `out` with a hidden temporary name beside it, so a failed write never leaves `out` torn.
pub(crate) fn temp_sibling(out: &Path) -> PathBuf {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    out.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

pub(crate) fn replace_dir(tmp: &Path, out: &Path) -> anyhow::Result<()> {
    if out.exists() {
        std::fs::remove_dir_all(out).with_context(|| format!("removing old {}", out.display()))?;
    }
    std::fs::rename(tmp, out)
        .with_context(|| format!("moving {} to {}", tmp.display(), out.display()))
}
