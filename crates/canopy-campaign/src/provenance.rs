//! What a campaign records about itself: the build that ran it, the scenario's whole input
//! closure (the YAML and every table it loads), the dispersions, the seed and size, as Parquet
//! key-value metadata in every part file and as JSON in the manifest. A directory or a set of
//! part files that differ in any identity key is another campaign: never resumed into, never
//! merged, with the difference named.

use crate::manifest::{DispersedInput, InputFile, Manifest};
use crate::{Campaign, CampaignError, Settings};
use canopy_summary::provenance::{SCHEMA_VERSION, identity_changes, key};
use canopy_summary::sha256_hex;
use std::path::Path;

impl Campaign<'_> {
    /// Key-value provenance for part files.
    pub fn provenance(&self, settings: &Settings) -> Vec<(String, String)> {
        let base = self.source.base();
        let mut m = self.build.metadata();
        m.extend([
            (key::SCHEMA_VERSION.into(), SCHEMA_VERSION.into()),
            (key::SEED.into(), settings.seed.to_string()),
            (key::RUNS.into(), settings.runs.to_string()),
            (key::SCENARIO.into(), base.scenario.name.clone()),
            (
                key::SCENARIO_FILE.into(),
                self.source.file.display().to_string(),
            ),
            (key::SCENARIO_SHA256.into(), sha256_hex(&self.source.text)),
            (key::SCENARIO_INPUTS.into(), base.inputs_listing()),
            (key::SCENARIO_INPUTS_SHA256.into(), base.inputs_sha256()),
        ]);
        if let Some(d) = self.dispersions {
            m.push((key::DISPERSIONS_FILE.into(), d.file.display().to_string()));
            m.push((key::DISPERSIONS_SHA256.into(), sha256_hex(&d.text)));
        }
        if !self.overrides.is_empty() {
            let list = serde_json::to_string(&self.overrides).unwrap_or_default();
            m.push((key::OVERRIDES.into(), list));
        }
        if let Some(w) = self.max_run_wall_s {
            // part of the identity: shards run under different limits are different campaigns
            m.push((key::MAX_RUN_WALL_S.into(), w.to_string()));
        }
        m
    }

    /// A manifest of this campaign as `settings` run it, with nothing run yet: the writers
    /// fill in the counts, parts and times.
    pub(crate) fn manifest(&self, settings: &Settings, meta: &[(String, String)]) -> Manifest {
        let base = self.source.base();
        Manifest {
            manifest_version: crate::manifest::MANIFEST_VERSION,
            schema_version: SCHEMA_VERSION.to_string(),
            method: crate::manifest::Method::MonteCarlo,
            seed: settings.seed,
            runs: settings.runs,
            batch_size: settings.batch_size,
            max_run_wall_s: self.max_run_wall_s,
            scenario_file: self.source.file.display().to_string(),
            scenario_sha256: sha256_hex(&self.source.text),
            scenario_inputs_sha256: base.inputs_sha256(),
            scenario_inputs: base
                .inputs
                .iter()
                .map(|(path, sha256)| InputFile {
                    path: path.clone(),
                    sha256: sha256.clone(),
                    stored: crate::stored::stored_path(sha256, path),
                })
                .collect(),
            dispersions_file: self.dispersions.map(|d| d.file.display().to_string()),
            dispersions_sha256: self.dispersions.map(|d| sha256_hex(&d.text)),
            dispersions_stored: self.dispersions.map(|d| {
                crate::stored::stored_path(&sha256_hex(&d.text), &d.file.display().to_string())
            }),
            dispersed_inputs: self.dispersed_inputs(),
            overrides: self.overrides.clone(),
            build: self.build.clone(),
            shard: settings
                .shard
                .map(|(index, count)| crate::manifest::Shard { index, count }),
            threads: None,
            started_utc: None,
            finished_utc: None,
            wall_time_s: None,
            complete: false,
            resumed_batches: 0,
            counts: Default::default(),
            parts: Vec::new(),
            provenance: meta.iter().cloned().collect(),
            subset: None,
            merge: None,
        }
    }

    /// The dispersed inputs, in column order.
    fn dispersed_inputs(&self) -> Vec<DispersedInput> {
        let sources = self
            .dispersions
            .map(|d| d.input_sources())
            .unwrap_or_default();
        let specs = self
            .columns
            .iter()
            .filter(|c| matches!(c.kind, crate::schema::ColumnKind::Input(_)));
        specs
            .zip(sources)
            .map(|(c, (path, apply))| DispersedInput {
                column: c.name.clone(),
                path,
                apply: apply.to_string(),
                unit: c.unit.to_string(),
            })
            .collect()
    }
}

/// Refuses to resume into `out` when its manifest at `path` records another campaign than the
/// one with part-file provenance `meta` and `batch_size`, naming every difference; a manifest
/// this build cannot read is refused as well.
pub(crate) fn check_same_campaign(
    out: &Path,
    path: &Path,
    meta: &[(String, String)],
    batch_size: u64,
) -> Result<(), CampaignError> {
    if !path.exists() {
        return Ok(());
    }
    let refuse = |why: String| {
        Err(CampaignError::Settings(format!(
            "{} holds another campaign: {why}; choose another directory, or --force to start over",
            out.display()
        )))
    };
    let old = match Manifest::read(path) {
        Ok(m) => m,
        Err(e) => return refuse(e.to_string()),
    };
    let mut changes = identity_changes(&old.provenance_pairs(), meta);
    if old.batch_size != batch_size {
        changes.push(format!(
            "batch_size changed (was {}, now {batch_size})",
            old.batch_size
        ));
    }
    if changes.is_empty() {
        Ok(())
    } else {
        refuse(changes.join(", "))
    }
}
