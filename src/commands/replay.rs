//! `canopy replay`: one run of a campaign again, alone, with its time history.

use crate::failure::{ExitStatus, Failure, input, output};
use crate::outputs::{replace_dir, temp_sibling, write_outputs};
use anyhow::anyhow;
use canopy_campaign::Campaign;
use canopy_campaign::manifest::{Manifest, Method};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// `canopy replay`.
pub fn replay(
    dir: &Path,
    run: u64,
    out: Option<PathBuf>,
    history_rate: f64,
    quiet: bool,
) -> Result<(), Failure> {
    if !(history_rate > 0.0 && history_rate.is_finite()) {
        return Err(input(anyhow!(
            "--history-rate must be > 0, got {history_rate}"
        )));
    }
    let m = super::check::manifest(dir)?;
    let runs = m.runs;
    if run >= runs {
        return Err(input(anyhow!(
            "run {run} is not in this campaign of {runs} runs"
        )));
    }
    let seed = m.seed;
    // the campaign's own copy of its inputs, every hash checked against the manifest, and the
    // overrides it ran under
    let inputs = super::check::stored(dir, &m)?;
    let overrides = crate::inputs::recorded_overrides(&m.overrides)?;
    let (source, disp) = (&inputs.source, inputs.dispersions);
    let mut campaign = Campaign::new(source, disp.as_ref(), crate::build_identity::build());
    campaign.set_overrides(&overrides);
    // the campaign's wall-clock limit, if any, so that a run that hit it fails again here
    campaign
        .set_max_run_wall_s(m.max_run_wall_s)
        .map_err(|e| input(anyhow!(e)))?;
    // a subset-simulation row is rerun from its recorded standard-normal coordinates
    let normal = match (m.method, &disp) {
        (Method::Subset, Some(d)) => Some(super::subset::recorded_normal(
            dir,
            &m,
            run,
            &d.input_names(),
        )?),
        _ => None,
    };
    let start = Instant::now();
    let record = match &normal {
        Some(u) => campaign.run_normal(u, run, Some(history_rate)),
        None => campaign.run_one(seed, run, Some(history_rate)),
    };
    let wall = start.elapsed().as_secs_f64();
    let row = campaign.table(std::slice::from_ref(&record));
    match compare_row(dir, &m, run, &row) {
        RowMatch::Same(n) => {
            if !quiet {
                say!(
                    "summary row: identical, bit for bit, to run {run}'s row in the campaign ({n} columns)"
                );
            }
        }
        RowMatch::Differs(n, diffs) => eprintln!(
            "warning: summary row: DIFFERS from run {run}'s row in the campaign in {} of {n} columns: {}{}",
            diffs.len(),
            diffs.iter().take(5).cloned().collect::<Vec<_>>().join("; "),
            if diffs.len() > 5 { "; ..." } else { "" }
        ),
        RowMatch::Unknown(why) => {
            eprintln!("warning: summary row: not compared with the campaign's ({why})")
        }
    }
    let result = record.result.map_err(|e| Failure {
        code: ExitStatus::SimulationFailed,
        error: anyhow!("run {run} failed: {e}"),
    })?;
    let (_, scenario) = match &normal {
        Some(u) => campaign.scenario_at_normal(u),
        None => campaign.scenario_for(seed, run),
    };
    let mut loaded = source.base().clone();
    loaded.scenario = scenario.map_err(|e| input(anyhow!(e)))?;
    let out = out.unwrap_or_else(|| dir.join(format!("replay-{run}")));
    let tmp = temp_sibling(&out);
    let mut extra = vec![
        ("campaign_seed".to_string(), seed.to_string()),
        ("campaign_run".to_string(), run.to_string()),
    ];
    if !m.overrides.is_empty() {
        extra.push((
            "campaign_overrides".to_string(),
            serde_json::to_string(&m.overrides).unwrap_or_default(),
        ));
    }
    write_outputs(&tmp, &loaded, &result, wall, &extra).map_err(output)?;
    replace_dir(&tmp, &out).map_err(output)?;
    if !quiet {
        say_block!(crate::summary::human(&loaded.scenario, &result, wall));
        say!("wrote {}", out.display());
    }
    Ok(())
}

/// How a replayed run's summary row compares with the campaign's row for the same run.
enum RowMatch {
    /// Every column equal, bit for bit (NaN payloads included); the count of columns.
    Same(usize),
    /// Columns compared, and `name (campaign X, replay Y)` for each that differs.
    Differs(usize, Vec<String>),
    /// The campaign's row could not be read: why.
    Unknown(String),
}

/// Compares `row` (one row, the replay's) with run `run`'s row in the campaign's part file.
fn compare_row(
    dir: &Path,
    manifest: &Manifest,
    run: u64,
    row: &[canopy_parquet::TypedColumn],
) -> RowMatch {
    use canopy_parquet::Values;
    // the manifest's list, else (an unfinished campaign) the part file whose run range holds it
    let file = match manifest.part_holding(run).map(|p| &p.file) {
        Some(f) => dir.join(f),
        None => {
            let found = canopy_summary::parts::part_files(&dir.join("summary"))
                .unwrap_or_default()
                .into_iter()
                .find(|f| {
                    canopy_parquet::read_table(f).is_ok_and(|t| {
                        canopy_summary::provenance::run_range(&t.metadata)
                            .is_some_and(|(a, b)| a <= run && run <= b)
                    })
                });
            match found {
                Some(f) => f,
                None => {
                    return RowMatch::Unknown(format!(
                        "no part file in {} holds run {run}",
                        dir.join("summary").display()
                    ));
                }
            }
        }
    };
    let table = match canopy_parquet::read_table(&file) {
        Ok(t) => t.columns,
        Err(e) => return RowMatch::Unknown(e.to_string()),
    };
    let file = file.display();
    let index = table
        .iter()
        .find(|c| c.name == "run_id")
        .and_then(|c| match &c.values {
            Values::U64(v) => v.iter().position(|r| *r == run),
            _ => None,
        });
    let Some(i) = index else {
        return RowMatch::Unknown(format!("{file} has no row for run {run}"));
    };
    let text = |v: &Values, i: usize| match v {
        Values::F64(v) => v
            .get(i)
            .map(|x| (x.to_bits().to_string(), format!("{x:e}"))),
        Values::U64(v) => v.get(i).map(|x| (x.to_string(), x.to_string())),
        Values::Text(v) => v.get(i).map(|x| (format!("{x:?}"), format!("{x:?}"))),
    };
    let mut diffs = Vec::new();
    let names: Vec<&str> = table
        .iter()
        .map(|c| c.name.as_str())
        .chain(row.iter().map(|c| c.name.as_str()))
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect();
    // a subset row's own columns (level, chain, coordinates) are what replay read, not rerun
    let names: Vec<&str> = names
        .into_iter()
        .filter(|n| {
            !n.starts_with("subset.") && !n.starts_with(canopy_summary::columns::NORMAL_PREFIX)
        })
        .collect();
    for name in &names {
        let old = table
            .iter()
            .find(|c| c.name == *name)
            .and_then(|c| text(&c.values, i));
        let new = row
            .iter()
            .find(|c| c.name == *name)
            .and_then(|c| text(&c.values, 0));
        if old.as_ref().map(|o| &o.0) != new.as_ref().map(|n| &n.0) {
            let show = |v: Option<(String, String)>| v.map_or("absent".to_string(), |v| v.1);
            diffs.push(format!(
                "{name} (campaign {}, replay {})",
                show(old),
                show(new)
            ));
        }
    }
    if diffs.is_empty() {
        RowMatch::Same(names.len())
    } else {
        RowMatch::Differs(names.len(), diffs)
    }
}
