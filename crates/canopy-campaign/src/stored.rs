//! A campaign directory's own copy of its inputs, so that it travels: at the start of a
//! campaign the scenario, every table it loads and the dispersion file are copied into
//! `inputs/<sha256>/<file name>` (content-addressed: shards writing the same file into one
//! directory write the same bytes to the same name), and `check`, `replay`, `report` and
//! `merge` read that copy, from any working directory, after the originals are edited, moved
//! or gone. The manifest records each file's stored path beside its original path and hash.

use crate::manifest::Manifest;
use crate::output::Output;
use crate::{Campaign, CampaignError};
use canopy_config::ScenarioSource;
use canopy_dispersion::DispersionFile;
use canopy_summary::sha256_hex;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The folder of a campaign directory that holds its inputs.
pub const INPUTS_DIR: &str = "inputs";

/// Where a file of SHA-256 `sha256` named `name` is stored, relative to the campaign directory.
pub fn stored_path(sha256: &str, name: &str) -> String {
    let base = Path::new(name)
        .file_name()
        .map_or_else(|| "input".to_string(), |n| n.to_string_lossy().into_owned());
    format!("{INPUTS_DIR}/{sha256}/{base}")
}

/// Writes `bytes` to `dir/rel` unless a file with those bytes is already there (atomically,
/// through the campaign's writer, so a full disk fails here as it does for a part file).
fn store(output: &Output, dir: &Path, rel: &str, bytes: &[u8]) -> Result<(), CampaignError> {
    let path = dir.join(rel);
    if std::fs::read(&path).is_ok_and(|b| b == bytes) {
        return Ok(());
    }
    let parent = path.parent().unwrap_or(dir);
    std::fs::create_dir_all(parent).map_err(|e| CampaignError::Io {
        path: parent.to_path_buf(),
        message: e.to_string(),
    })?;
    Ok(output.write(dir, &path, bytes)?)
}

impl Campaign<'_> {
    /// Copies the campaign's input closure into `out` under [`stored_path`]; a table whose file
    /// has changed since the scenario read it is refused (the copy would not be what runs).
    pub(crate) fn store_inputs(&self, out: &Path) -> Result<(), CampaignError> {
        let text = &self.source.text;
        let name = self.source.file.display().to_string();
        store(
            &self.output,
            out,
            &stored_path(&sha256_hex(text), &name),
            text.as_bytes(),
        )?;
        for (name, file, sha256) in self.source.table_files() {
            let bytes = std::fs::read(&file).map_err(|e| CampaignError::Io {
                path: file.clone(),
                message: format!("cannot copy into the campaign directory: {e}"),
            })?;
            if sha256_hex(&bytes) != sha256 {
                return Err(CampaignError::Settings(format!(
                    "{}: changed while the campaign started (its SHA-256 is no longer the one read); start again",
                    file.display()
                )));
            }
            store(&self.output, out, &stored_path(&sha256, &name), &bytes)?;
        }
        if let Some(d) = self.dispersions {
            let name = d.file.display().to_string();
            store(
                &self.output,
                out,
                &stored_path(&sha256_hex(&d.text), &name),
                d.text.as_bytes(),
            )?;
        }
        Ok(())
    }
}

/// The inputs a campaign ran, read from its directory's stored copy.
#[derive(Debug)]
pub struct StoredInputs {
    /// The scenario, its tables read from the copy.
    pub source: ScenarioSource,
    /// The dispersions, checked against the scenario.
    pub dispersions: Option<DispersionFile>,
    /// The stored scenario file (for messages).
    pub scenario_file: PathBuf,
}

/// Reads the inputs `manifest` records from the copy in `dir`, checking every hash: the
/// campaign's own scenario, tables and dispersions, wherever the directory now is and whatever
/// became of the originals.
pub fn read_stored(dir: &Path, manifest: &Manifest) -> Result<StoredInputs, CampaignError> {
    let missing = |rel: &str, what: &str| CampaignError::Io {
        path: dir.join(rel),
        message: format!(
            "the campaign's copy of its {what} is missing or altered (SHA-256 differs from manifest.json); the campaign directory is incomplete"
        ),
    };
    let read = |rel: &str, sha256: &str, what: &str| -> Result<String, CampaignError> {
        let path = dir.join(rel);
        let text = canopy_config::read_text(&path).map_err(|_| missing(rel, what))?;
        if sha256_hex(&text) != sha256 {
            return Err(missing(rel, what));
        }
        Ok(text)
    };
    let mut files = manifest.scenario_inputs.iter();
    let scenario = files.next().ok_or_else(|| CampaignError::Io {
        path: dir.join("manifest.json"),
        message: "lists no scenario input".into(),
    })?;
    let text = read(&scenario.stored, &scenario.sha256, "scenario")?;
    let mut tables = HashMap::new();
    for t in files {
        read(&t.stored, &t.sha256, &format!("table {}", t.path))?;
        tables.insert(t.path.clone(), dir.join(&t.stored));
    }
    let scenario_file = dir.join(&scenario.stored);
    let source = ScenarioSource::with_tables(&text, &scenario_file, tables)
        .map_err(|e| CampaignError::Settings(format!("the campaign's stored scenario: {e}")))?;
    if source.base().inputs_sha256() != manifest.scenario_inputs_sha256 {
        return Err(missing(&scenario.stored, "scenario inputs"));
    }
    let dispersions = match (&manifest.dispersions_stored, &manifest.dispersions_sha256) {
        (Some(rel), Some(sha256)) => {
            let text = read(rel, sha256, "dispersion file")?;
            let d = canopy_dispersion::parse_dispersions_bytes(text.as_bytes(), &dir.join(rel))
                .map_err(|e| CampaignError::Settings(e.to_string()))?;
            d.check_against(&source.document)
                .map_err(|e| CampaignError::Settings(e.to_string()))?;
            Some(d)
        }
        _ => None,
    };
    Ok(StoredInputs {
        source,
        dispersions,
        scenario_file,
    })
}
