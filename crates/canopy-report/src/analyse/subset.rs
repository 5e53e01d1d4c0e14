//! A subset-simulation campaign: its estimate beside plain Monte Carlo, the failed runs, and
//! the level-0 rows that the ordinary statistics use.

use super::Table;
use crate::model::{SubsetEstimate, SubsetSection};
use crate::{Input, ReportError};
use canopy_parquet::Values;
use canopy_summary::columns as col;

/// Which rows are level 0 of a subset table (see [`canopy_summary::parts::subset_level_zero`]):
/// None for a table without levels, which is used whole.
pub(crate) fn level_zero(input: &Input) -> Result<Option<Vec<bool>>, ReportError> {
    Ok(match input.table.read(col::SUBSET_LEVEL)? {
        Some(Values::U64(levels)) => Some(levels.iter().map(|l| *l == 0).collect()),
        _ => None,
    })
}

/// The subset section, from the whole table (every level) and the manifest's estimate.
pub(crate) fn section(t: &Table, e: &SubsetEstimate) -> SubsetSection {
    let (Some(resp), Some(Values::U64(level))) =
        (t.col(col::SUBSET_RESPONSE), t.read(col::SUBSET_LEVEL))
    else {
        return SubsetSection {
            estimate: e.clone(),
            level0_failures: 0,
            level0_runs: 0,
            level0_interval_95: (0.0, 1.0),
            failed: Vec::new(),
            failed_total: 0,
            statement: "the part files hold no subset columns".into(),
        };
    };
    let mut failed: Vec<(u64, f64)> = (0..resp.len())
        .filter(|&i| resp[i] > 0.0)
        .map(|i| (t.ids[i], resp[i]))
        .collect();
    let failed_total = failed.len() as u64;
    failed.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    let failed = t.extremes(&failed, true, failed.len());
    let n0 = level.iter().filter(|l| **l == 0).count() as u64;
    let k0 = (0..resp.len())
        .filter(|&i| level[i] == 0 && resp[i] > 0.0)
        .count() as u64;
    let interval = canopy_stats::clopper_pearson(k0, n0, 0.95);
    let statement = if e.converged {
        format!(
            "P({}) = {:.3e}, c.o.v. {:.2} (up to {:.2} for fully correlated levels), from {} runs in {} levels; plain Monte Carlo needs about {:.0} runs for that c.o.v., and its first {} runs alone ({} failed) bound it to [{:.2e}, {:.2e}] at 95 %",
            e.failure,
            e.probability,
            e.cov,
            e.cov_upper,
            e.runs,
            e.levels.len(),
            e.plain_runs_same_cov,
            n0,
            k0,
            interval.0,
            interval.1
        )
    } else {
        format!(
            "not converged: after {} levels and {} runs fewer than p0 N runs fail; P({}) is below {:.3e} (the last level's probability)",
            e.levels.len(),
            e.runs,
            e.failure,
            e.bound
        )
    };
    SubsetSection {
        estimate: e.clone(),
        level0_failures: k0,
        level0_runs: n0,
        level0_interval_95: interval,
        failed,
        failed_total,
        statement,
    }
}
