//! From a campaign table to a [`Report`]: only ok runs with finite values enter a statistic.

use crate::model::*;
use crate::{Input, ReportError};
use canopy_stats as st;
use canopy_summary::check::evaluate_columns;

mod onboard;
mod outcomes;
mod sensitivity;
mod subset;
mod table;
#[cfg(test)]
mod tests;
mod touchdown;

pub(crate) use subset::level_zero;
pub(crate) use table::{Limits, Table};

pub(crate) use outcomes::pct;
use outcomes::{deploys, loads, recontact};
use sensitivity::{convergence, sensitivity};
use touchdown::touchdown;
pub(crate) use touchdown::{ellipse_levels, primary_body};

/// Worst runs listed per quantity.
const WORST: usize = 5;

/// Names between a prefix and a suffix of the columns: `line.` + NAME + `.peak_n`.
pub(crate) fn names_between(t: &Table, prefix: &str, suffix: &str) -> Vec<String> {
    t.names()
        .filter_map(|n| {
            n.strip_prefix(prefix)?
                .strip_suffix(suffix)
                .map(str::to_string)
        })
        .collect()
}

fn stats(v: &[f64]) -> Stats {
    st::Summary::of(v)
}

pub(crate) fn build(input: &Input, limits: Limits) -> Result<Report, ReportError> {
    // a subset campaign: the ordinary statistics over level 0 alone, the section over all rows
    if let Some(e) = &input.subset {
        let all = Table::new(input, None, limits);
        let section = subset::section(&all, e);
        all.finish()?;
        drop(all);
        let level0 = level_zero(input)?;
        let mut report = build_plain(
            &Input {
                subset: None,
                ..input.clone()
            },
            level0,
            limits,
        )?;
        report.header.notes.push(format!(
            "subset simulation: the statistics, figures and requirement checks below are over level 0 ({} runs drawn from the input distribution); the other {} runs are conditional samples, used for the estimate only",
            section.level0_runs,
            section.estimate.runs.saturating_sub(section.level0_runs)
        ));
        report.subset = Some(section);
        return Ok(report);
    }
    build_plain(input, None, limits)
}

/// The statistics over the rows `keep` selects (all if None). Each analysis asks the table for
/// its columns one or two at a time, so the table never holds more than a few.
fn build_plain(
    input: &Input,
    keep: Option<Vec<bool>>,
    limits: Limits,
) -> Result<Report, ReportError> {
    statistics(input, &Table::new(input, keep, limits))
}

/// Every statistic of the report over `t`'s rows.
fn statistics(input: &Input, t: &Table) -> Result<Report, ReportError> {
    let header = header(input, t);
    let failed_runs = failed_runs(t);
    let requirements = requirements(input, t);
    let recontact = recontact(t);
    let loads = loads(t, &requirements);
    let deploys = deploys(input, t);
    let touchdown = touchdown(input, t);
    let onboard = onboard::onboard(t);
    let (sensitivity, constant_outputs) = sensitivity(t);
    let convergence = convergence(t);
    t.finish()?;
    Ok(Report {
        header,
        failed_runs,
        requirements,
        recontact,
        loads,
        deploys,
        touchdown,
        sensitivity,
        convergence,
        figures: Vec::new(),
        subset: None,
        onboard,
        constant_outputs,
    })
}

fn header(input: &Input, t: &Table) -> Header {
    let meta = |k: &str| canopy_summary::meta_value(input.metadata, k).map(str::to_string);
    let covered = t.ids.len() as u64;
    // a subset campaign records its run budget there, not a size the table must reach
    let campaign_runs = meta("canopy.runs")
        .and_then(|v| v.parse().ok())
        .filter(|_| meta("canopy.method").is_none());
    let failed = t.ok.iter().filter(|o| !**o).count() as u64;
    let partial = campaign_runs.is_some_and(|r| covered < r);
    let mut notes = input.notes.clone();
    if partial {
        notes.push(format!(
            "partial campaign: this report covers {covered} of {} runs",
            campaign_runs.unwrap_or(0)
        ));
    }
    Header {
        scenario: meta("canopy.scenario").unwrap_or_default(),
        scenario_file: meta("canopy.scenario_file").unwrap_or_default(),
        scenario_sha256: meta("canopy.scenario_sha256").unwrap_or_default(),
        scenario_inputs_sha256: meta("canopy.scenario_inputs_sha256"),
        scenario_inputs: meta("canopy.scenario_inputs"),
        dispersions_file: meta("canopy.dispersions_file"),
        dispersions_sha256: meta("canopy.dispersions_sha256"),
        seed: meta("canopy.seed").and_then(|v| v.parse().ok()),
        campaign_runs,
        runs_covered: covered,
        partial,
        parts: input.parts,
        campaign_canopy_version: meta("canopy.version"),
        campaign_build: meta("canopy.build"),
        report_canopy_version: input.report_version.clone(),
        campaign_finished_utc: input.finished_utc.clone(),
        generated_utc: input.generated_utc.clone(),
        counts: Counts {
            ok: covered - failed,
            failed,
        },
        campaign_dir: input.campaign_dir.clone(),
        notes,
        flat_planet: input.settings.flat_planet,
    }
}

fn failed_runs(t: &Table) -> Vec<FailedRun> {
    t.failures()
        .into_iter()
        .map(|(run_id, reason)| FailedRun {
            run_id,
            reason: reason.unwrap_or_else(|| "(no reason recorded)".into()),
            replay: t.replay(run_id),
        })
        .collect()
}

/// The scenario's requirements, judged exactly as `canopy check` judges them (the failed-runs
/// check first, a pattern matching no column failing); none when the scenario states none.
/// Each matched column is fetched when its turn comes, not the whole table at once.
pub(crate) fn requirements(input: &Input, t: &Table) -> Vec<RequirementResult> {
    if input.requirements.is_empty() {
        return Vec::new();
    }
    // as `canopy check` reads them: the ids the table records (none if it has no run ids),
    // the failed runs among them
    let ids: &[u64] = if t.has_ids { &t.ids } else { &[] };
    let failed: Vec<u64> = ids
        .iter()
        .zip(&t.ok)
        .filter(|(_, ok)| !**ok)
        .map(|(id, _)| *id)
        .collect();
    let names: Vec<&str> = t.names().collect();
    evaluate_columns(&input.requirements, &names, ids, &failed, |name| {
        t.col(name).map(|c| (t.unit(name), c))
    })
}
