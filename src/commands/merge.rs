//! `canopy merge`.

use crate::failure::{Failure, input, runs_failed};
use anyhow::anyhow;
use std::path::Path;

/// `canopy merge`.
pub fn merge(dir: &Path) -> Result<(), Failure> {
    let r = canopy_campaign::merge(dir, &crate::build_identity::build()).map_err(|e| input(anyhow!(e)))?;
    let ranges = |v: &[(u64, u64)]| {
        v.iter()
            .map(|(a, b)| {
                if a == b {
                    a.to_string()
                } else {
                    format!("{a}-{b}")
                }
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    if !r.missing.is_empty() || !r.duplicated.is_empty() {
        if !r.missing.is_empty() {
            say!("missing runs: {}", ranges(&r.missing));
        }
        if !r.duplicated.is_empty() {
            say!("runs in more than one part file: {}", ranges(&r.duplicated));
        }
        return Err(input(anyhow!(
            "{}: the part files do not cover runs 0..{} exactly once",
            dir.display(),
            r.runs
        )));
    }
    // the merged campaign must carry its own inputs, as every reader uses that copy
    let m = super::check::manifest(dir)?;
    super::check::stored(dir, &m)?;
    say!(
        "{}: complete, {} runs in {} part files ({} ok, {} failed); wrote manifest.json",
        dir.display(),
        r.runs,
        r.parts,
        r.counts.0,
        r.counts.1
    );
    if r.counts.1 > 0 {
        return Err(runs_failed(anyhow!(
            "{} of {} runs failed (their reasons are in the summary's `error` column; `{} report {}` lists them)",
            r.counts.1,
            r.runs,
            crate::shell::command_name(),
            crate::shell::shell_word(&dir.display().to_string())
        )));
    }
    Ok(())
}
