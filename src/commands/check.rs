//! `canopy check`: a campaign's rows against its scenario's requirements.

use crate::failure::{Failure, input, requirement_failure};
use crate::shell::{command_name, shell_word};
use anyhow::anyhow;
use canopy_campaign::Manifest;
use canopy_summary::check as req;
use std::path::Path;

/// A campaign directory's manifest.
pub(crate) fn manifest(dir: &Path) -> Result<Manifest, Failure> {
    Manifest::read(&dir.join("manifest.json")).map_err(|e| input(anyhow!(e)))
}

/// The inputs a campaign ran, from its directory's own copy (wherever the directory is, and
/// whatever became of the original files), with the overrides it ran under applied as it
/// applied them.
pub(crate) fn stored(dir: &Path, m: &Manifest) -> Result<canopy_campaign::StoredInputs, Failure> {
    let mut inputs = canopy_campaign::read_stored(dir, m).map_err(|e| input(anyhow!(e)))?;
    let overrides = crate::inputs::recorded_overrides(&m.overrides)?;
    if !overrides.is_empty() {
        let (source, dispersions) =
            canopy_dispersion::apply_overrides(inputs.source, inputs.dispersions, &overrides)
                .map_err(input)?;
        inputs.source = source;
        inputs.dispersions = dispersions;
    }
    Ok(inputs)
}

/// `canopy check`.
pub fn check(dir: &Path) -> Result<(), Failure> {
    if super::sweep::is_sweep(dir) {
        return super::sweep::check(dir);
    }
    let m = manifest(dir)?;
    let inputs = stored(dir, &m)?;
    let loaded = inputs.source.base();
    let reqs = match &loaded.requirements {
        Some(v) => req::parse(v).map_err(|e| {
            input(anyhow!(
                "{} (the campaign's copy of {}): {e}",
                inputs.scenario_file.display(),
                m.scenario_file
            ))
        })?,
        None => Vec::new(),
    };
    let mut table = canopy_summary::read_summary(dir).map_err(|e| input(anyhow!(e)))?;
    // a subset campaign's requirements are judged on level 0, its sample of the inputs
    if let Some(level0) = canopy_summary::parts::subset_level_zero(&table) {
        say!(
            "subset simulation campaign: requirements judged on its level-0 runs (the others are conditional samples)"
        );
        table = level0;
    }
    let verdicts = req::evaluate(&reqs, &table);
    let mut failed = 0;
    for v in &verdicts {
        let worst = v
            .worst_run
            .map(|r| {
                format!(
                    "  (worst run {r}: {} replay {} --run {r})",
                    command_name(),
                    shell_word(&dir.display().to_string())
                )
            })
            .unwrap_or_default();
        say!(
            "{} {}{}",
            if v.pass { "PASS" } else { "FAIL" },
            v.what,
            worst
        );
        failed += usize::from(!v.pass);
    }
    if failed > 0 {
        return Err(requirement_failure(anyhow!(
            "{failed} of {} requirements failed",
            verdicts.len()
        )));
    }
    say!("all {} requirements passed", verdicts.len());
    Ok(())
}
