//! A campaign directory's `manifest.json`: one typed record shared by the writers (`run`, the
//! subset method, `merge`) and every reader (`check`, `replay`, `report`, resume).
//!
//! The manifest is versioned ([`MANIFEST_VERSION`]); a manifest of another version is refused
//! with the version named, never read by guesswork. What identifies a campaign is its part
//! files' provenance ([`Manifest::provenance`]), which the manifest carries whole, plus the
//! batch size.

use crate::CampaignError;
use crate::identity::Build;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// The manifest layout this build writes and reads. Version 3 added the campaign's stored
/// copy of its inputs ([`InputFile::stored`], [`Manifest::dispersions_stored`]) and the
/// overrides it ran under ([`Manifest::overrides`]); a version-2 campaign, which has no copy, is
/// refused with its version named.
pub const MANIFEST_VERSION: u32 = 3;

/// How a campaign's runs were drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Runs `0..runs` from the per-parameter streams of (seed, run).
    MonteCarlo,
    /// Subset simulation of a failure condition.
    Subset,
}

/// One of the scenario's input files: the YAML first, then every table it loads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InputFile {
    /// The path as the scenario (or the command line) named it.
    pub path: String,
    /// SHA-256 of its bytes, hex.
    pub sha256: String,
    /// The campaign's copy, relative to the campaign directory
    /// (`inputs/<sha256>/<file name>`), which the readers use.
    pub stored: String,
}

/// One dispersed input: its summary column, the scenario path it writes, how, and the unit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DispersedInput {
    /// Summary column (`in.<path>`).
    pub column: String,
    /// Scenario path the value is applied to.
    pub path: String,
    /// `absolute`, `delta` or `scale`.
    pub apply: String,
    /// Unit of the column.
    pub unit: String,
}

/// A shard of a campaign run on its own (`--shard I/N`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// `I`.
    pub index: u64,
    /// `N`.
    pub count: u64,
}

/// Rows by status.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Counts {
    /// Runs that finished.
    pub ok: u64,
    /// Runs that failed, each with its reason in its row.
    pub failed: u64,
}

/// One part file and the runs it holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Part {
    /// Path relative to the campaign directory (`summary/part-NNNNNN.parquet`).
    pub file: String,
    /// First run id.
    pub first_run: u64,
    /// Last run id (inclusive).
    pub last_run: u64,
    /// Subset simulation: the level the file holds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub level: Option<u32>,
    /// Subset simulation: the level's threshold (none at level 0, where it is minus infinity).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threshold: Option<f64>,
}

impl Part {
    /// Whether the file holds run `run`.
    pub fn holds(&self, run: u64) -> bool {
        self.first_run <= run && run <= self.last_run
    }
}

/// A subset-simulation campaign's settings, and its estimate once finished.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SubsetRecord {
    /// The failure condition, as given.
    pub failure: String,
    /// Level probability.
    pub p0: f64,
    /// Runs per level.
    pub samples_per_level: usize,
    /// Levels after which it stops unconverged.
    pub max_levels: usize,
    /// How chains move.
    pub sampler: canopy_subset::Sampler,
    /// The estimate, when the campaign has finished.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub estimate: Option<canopy_subset::Estimate>,
    /// Plain Monte Carlo runs that would give the estimate's coefficient of variation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plain_monte_carlo_runs_same_cov: Option<f64>,
}

/// What `merge` adds: who merged the shards, when, and from which shard manifests.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MergeRecord {
    /// The build that merged (the rows' build is [`Manifest::build`]).
    pub merged_by: Build,
    /// When, UTC.
    pub merged_utc: String,
    /// The shard manifests found beside the part files.
    pub shard_manifests: Vec<String>,
}

/// `manifest.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`MANIFEST_VERSION`] of the build that wrote it.
    pub manifest_version: u32,
    /// Summary-table schema version (`canopy_summary::provenance::SCHEMA_VERSION`).
    pub schema_version: String,
    /// How the runs were drawn.
    pub method: Method,
    /// Campaign seed.
    pub seed: u64,
    /// Runs in the campaign (subset simulation: runs evaluated so far).
    pub runs: u64,
    /// Runs per part file.
    pub batch_size: u64,
    /// Wall-clock limit per run, s, if one was set.
    pub max_run_wall_s: Option<f64>,
    /// The scenario file as named when the campaign ran.
    pub scenario_file: String,
    /// SHA-256 of the scenario file.
    pub scenario_sha256: String,
    /// SHA-256 of the input listing (the scenario and every table it loads).
    pub scenario_inputs_sha256: String,
    /// The scenario's input files, scenario first.
    pub scenario_inputs: Vec<InputFile>,
    /// The dispersion file as named, if any.
    pub dispersions_file: Option<String>,
    /// SHA-256 of the dispersion file.
    pub dispersions_sha256: Option<String>,
    /// The campaign's copy of the dispersion file, relative to the campaign directory.
    pub dispersions_stored: Option<String>,
    /// The dispersed inputs, in column order.
    pub dispersed_inputs: Vec<DispersedInput>,
    /// Overrides applied to the scenario and the dispersion file before any draw
    /// (`--set PATH=VALUE`, the value in JSON), in the order applied.
    #[serde(default)]
    pub overrides: Vec<String>,
    /// The build that computed the rows.
    pub build: Build,
    /// The shard this manifest describes, if it is a shard's.
    pub shard: Option<Shard>,
    /// Worker threads used (none for a merged campaign).
    pub threads: Option<usize>,
    /// When the run started, UTC.
    pub started_utc: Option<String>,
    /// When it finished, UTC (none while running).
    pub finished_utc: Option<String>,
    /// Wall-clock time, s.
    pub wall_time_s: Option<f64>,
    /// Whether every run is in a part file.
    pub complete: bool,
    /// Part files kept from an earlier, interrupted run of the same campaign.
    pub resumed_batches: u64,
    /// Rows by status.
    pub counts: Counts,
    /// The part files, in run order.
    pub parts: Vec<Part>,
    /// The part files' key-value provenance (without their run ranges).
    pub provenance: BTreeMap<String, String>,
    /// Subset simulation's settings and estimate.
    pub subset: Option<SubsetRecord>,
    /// How the shards were merged, for a merged campaign.
    pub merge: Option<MergeRecord>,
}

impl Manifest {
    /// Reads `path`: a clear error for an unreadable file, a manifest of another version, or a
    /// field that does not parse.
    pub fn read(path: &Path) -> Result<Manifest, CampaignError> {
        let err = |message: String| CampaignError::Io {
            path: path.to_path_buf(),
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
        let value: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| err(format!("not JSON: {e}")))?;
        match value
            .get("manifest_version")
            .and_then(serde_json::Value::as_u64)
        {
            Some(v) if v == u64::from(MANIFEST_VERSION) => {}
            found => {
                let found = found.map_or("none (an older layout)".to_string(), |v| v.to_string());
                return Err(err(format!(
                    "manifest version {found}, but this build reads version {MANIFEST_VERSION}: the directory holds a campaign written by another canopy; read it with that build, or run the campaign again"
                )));
            }
        }
        serde_json::from_value(value).map_err(|e| err(format!("invalid manifest: {e}")))
    }

    /// The part file that holds run `run`, by the manifest's list.
    pub fn part_holding(&self, run: u64) -> Option<&Part> {
        self.parts.iter().find(|p| p.holds(run))
    }

    /// The provenance as key-value pairs.
    pub fn provenance_pairs(&self) -> Vec<(String, String)> {
        self.provenance
            .iter()
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect()
    }
}
