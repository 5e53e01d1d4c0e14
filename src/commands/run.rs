//! `canopy run` (plain Monte Carlo; subset simulation is [`super::subset`]).

use crate::failure::{Failure, input, output};
use crate::inputs::{RunArgs, load_inputs};
use crate::progress::Reporter;
use crate::shell::{command_name, shell_word};
use anyhow::{Context, anyhow};
use canopy_campaign::{Campaign, Settings};
use std::io::IsTerminal;

/// `canopy run`.
pub fn run(a: RunArgs) -> Result<(), Failure> {
    if a.runs == 0 || a.batch_size == 0 || a.threads == Some(0) {
        return Err(input(anyhow!(
            "--runs, --batch-size and --threads must be > 0"
        )));
    }
    let (disp, source) = load_inputs(&a)?;
    let mut rep = Reporter::new(a.quiet, std::io::stderr().is_terminal());
    let manifest = execute(&a, &disp, &source, &mut |p| rep.report(p))?;
    if !a.quiet {
        tell(&a, &manifest);
    }
    if a.shard.is_some() {
        // a shard's failed runs are counted when the shards are merged
        return Ok(());
    }
    if a.check {
        super::check::check(&a.out)?;
    }
    failed_runs_status(&manifest, &a.out)
}

/// Runs (or resumes) the campaign `a` describes on inputs already loaded and overridden;
/// `progress` is told after each batch.
pub(crate) fn execute(
    a: &RunArgs,
    disp: &canopy_dispersion::DispersionFile,
    source: &canopy_config::ScenarioSource,
    progress: &mut dyn FnMut(canopy_campaign::Progress),
) -> Result<canopy_campaign::Manifest, Failure> {
    if a.force && a.out.exists() {
        std::fs::remove_dir_all(&a.out)
            .with_context(|| format!("removing {}", a.out.display()))
            .map_err(output)?;
    }
    // an existing directory with the same campaign is resumed; another campaign is refused
    let mut campaign = Campaign::new(source, Some(disp), crate::build_identity::build());
    campaign.set_overrides(&a.overrides);
    campaign
        .set_max_run_wall_s(a.max_run_wall_s)
        .map_err(|e| input(anyhow!(e)))?;
    let settings = Settings {
        seed: a.seed,
        runs: a.runs,
        batch_size: a.batch_size,
        threads: a.threads,
        shard: a.shard,
    };
    campaign.run(&settings, &a.out, progress).map_err(|e| match e {
        canopy_campaign::CampaignError::Settings(m) => input(anyhow!(m)),
        e @ canopy_campaign::CampaignError::AllFailed { .. } => input(anyhow!(e)),
        other => output(anyhow!(
            "campaign stopped, output not writable: {other}; the part files already in {} are complete, and the same command resumes from them",
            a.out.display()
        )),
    })
}

/// What a finished `canopy run` says.
fn tell(a: &RunArgs, manifest: &canopy_campaign::Manifest) {
    {
        let resumed = manifest.resumed_batches;
        let parts = manifest.parts.len() as u64;
        let done = manifest.counts.ok + manifest.counts.failed;
        if resumed > 0 && resumed == parts {
            say!(
                "already complete: all {done} runs ({} ok, {} failed) were in {} from before, nothing was run (--force to start over)",
                manifest.counts.ok,
                manifest.counts.failed,
                a.out.display()
            );
        } else {
            say!(
                "{} runs ({} ok, {} failed) in {:.2} s{} -> {}",
                done,
                manifest.counts.ok,
                manifest.counts.failed,
                manifest.wall_time_s.unwrap_or(0.0),
                if resumed > 0 {
                    format!(", {resumed} of {parts} batches kept from before")
                } else {
                    String::new()
                },
                a.out.display()
            );
        }
        if a.shard.is_none() {
            say!(
                "statistics and plots: {} report {}",
                command_name(),
                shell_word(&a.out.display().to_string())
            );
        }
    }
}

/// A finished campaign with failed runs exits non-zero (5), so a gate on the exit status
/// cannot pass on a campaign of failures; the rows and their reasons are all written.
pub(crate) fn failed_runs_status(
    manifest: &canopy_campaign::Manifest,
    out: &std::path::Path,
) -> Result<(), Failure> {
    let failed = manifest.counts.failed;
    if failed == 0 {
        return Ok(());
    }
    Err(crate::failure::runs_failed(anyhow!(
        "{failed} of {} runs failed (each row has its reason in `error`; `{} report {}` lists them, `replay --run K` reruns one)",
        manifest.counts.ok + failed,
        command_name(),
        shell_word(&out.display().to_string())
    )))
}
