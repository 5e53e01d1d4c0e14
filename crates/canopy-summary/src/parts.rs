//! A campaign directory's part files (`summary/part-NNNNNN.parquet`), read and checked to be
//! one campaign.

use crate::SummaryError;
use crate::columns;
use crate::provenance::{IDENTITY_KEYS, identity_changes, key, meta_value, run_range};
use canopy_parquet::{OpenFile, ReadTable, TypedColumn, Values};
use std::path::{Path, PathBuf};

/// A complete part file, read.
pub struct Part {
    /// The file.
    pub path: PathBuf,
    /// Its columns and provenance.
    pub table: ReadTable,
    /// First and last run it covers.
    pub range: (u64, u64),
}

/// (failed, ok) runs in a table's `status` column.
pub fn status_counts(table: &[TypedColumn]) -> Option<(u64, u64)> {
    let Values::Text(v) = &table.iter().find(|c| c.name == columns::STATUS)?.values else {
        return None;
    };
    let failed = v
        .iter()
        .filter(|s| s.as_deref() != Some(columns::STATUS_OK))
        .count() as u64;
    Some((failed, v.len() as u64 - failed))
}

/// The part files of the campaign in `dir` (its `summary/`), refusing a campaign with none.
pub fn campaign_part_files(dir: &Path) -> Result<Vec<PathBuf>, SummaryError> {
    let summary = dir.join("summary");
    let files = part_files(&summary)?;
    if files.is_empty() {
        return Err(SummaryError::Invalid(format!(
            "{}: no part files",
            summary.display()
        )));
    }
    Ok(files)
}

/// The complete part files (`part-*.parquet`, not temporary names) in a summary folder, sorted.
pub fn part_files(summary: &Path) -> Result<Vec<PathBuf>, SummaryError> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(summary)
        .map_err(|e| SummaryError::Io {
            path: summary.to_path_buf(),
            message: e.to_string(),
        })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name().is_some_and(|n| {
                n.to_string_lossy().starts_with("part-")
                    && n.to_string_lossy().ends_with(".parquet")
            })
        })
        .collect();
    files.sort();
    Ok(files)
}

/// Reads every complete part file of `dir/summary` in name order, checking that there is at
/// least one, that each carries its run range, and that all belong to one campaign (naming
/// what differs: a table, the scenario file, the dispersions, the build, ...).
pub fn read_parts(dir: &Path) -> Result<Vec<Part>, SummaryError> {
    read_parts_with(dir, &|_| true)
}

/// [`read_parts`] holding only the columns `keep` accepts (the rest are never decoded). Each
/// file's footer is dropped once its columns are read (a wide footer is ~0.7 MB parsed, and a
/// campaign may have 10^4 part files).
pub fn read_parts_with(dir: &Path, keep: &dyn Fn(&str) -> bool) -> Result<Vec<Part>, SummaryError> {
    let files = campaign_part_files(dir)?;
    let mut parts: Vec<Part> = Vec::with_capacity(files.len());
    for path in files {
        let table = OpenFile::open(&path)?.read_columns(keep)?;
        let range = check_range(&path, &table.metadata)?;
        if let Some(first) = parts.first() {
            check_same_campaign(&first.path, &first.table.metadata, &path, &table.metadata)?;
        }
        parts.push(Part { path, table, range });
    }
    Ok(parts)
}

/// A part file's run range, which every complete part file carries.
pub(crate) fn check_range(
    path: &Path,
    meta: &[(String, String)],
) -> Result<(u64, u64), SummaryError> {
    run_range(meta).ok_or_else(|| {
        SummaryError::Invalid(format!("{}: no run range in its metadata", path.display()))
    })
}

/// Refuses a part file of another campaign than the first one's, naming what differs.
pub(crate) fn check_same_campaign(
    first: &Path,
    first_meta: &[(String, String)],
    path: &Path,
    meta: &[(String, String)],
) -> Result<(), SummaryError> {
    if IDENTITY_KEYS
        .iter()
        .any(|k| meta_value(first_meta, k) != meta_value(meta, k))
    {
        return Err(SummaryError::Invalid(format!(
            "{}: belongs to another campaign than {} ({})",
            path.display(),
            first.display(),
            identity_changes(first_meta, meta).join(", ")
        )));
    }
    Ok(())
}

/// Refuses part files that cover a run twice.
fn check_no_overlap<'p>(
    ranges: impl Iterator<Item = ((u64, u64), &'p Path)>,
) -> Result<(), SummaryError> {
    let mut seen: Vec<(u64, u64, &Path)> = Vec::new();
    for ((a, b), path) in ranges {
        if let Some((_, _, other)) = seen.iter().find(|(x, y, _)| a <= *y && *x <= b) {
            return Err(SummaryError::Invalid(format!(
                "{}: covers runs {a}..={b}, which {} also covers",
                path.display(),
                other.display()
            )));
        }
        seen.push((a, b, path));
    }
    Ok(())
}

/// The campaign's provenance: the first part file's, without its run range.
pub(crate) fn campaign_metadata(first: &[(String, String)]) -> Vec<(String, String)> {
    first
        .iter()
        .filter(|(k, _)| k != key::FIRST_RUN && k != key::LAST_RUN)
        .cloned()
        .collect()
}

/// The part files of one campaign directory read as one table.
#[derive(Clone, Debug)]
pub struct CampaignTable {
    /// Columns, rows in run order.
    pub columns: Vec<TypedColumn>,
    /// The campaign's provenance (the first part file's, without its run range).
    pub metadata: Vec<(String, String)>,
    /// Part files read.
    pub parts: usize,
}

impl CampaignTable {
    /// A provenance value by key.
    pub fn meta(&self, key: &str) -> Option<&str> {
        meta_value(&self.metadata, key)
    }
}

/// Reads every part file of a campaign directory, in run order, as one table.
pub fn read_summary(dir: &Path) -> Result<Vec<TypedColumn>, SummaryError> {
    Ok(read_campaign(dir)?.columns)
}

/// Reads every complete part file of a campaign directory (any subset: a partial, resumed or
/// merged campaign), checking that they belong to one campaign and cover no run twice.
pub fn read_campaign(dir: &Path) -> Result<CampaignTable, SummaryError> {
    read_campaign_with(dir, &|_| true)
}

/// [`read_campaign`] holding only the columns `keep` accepts: a reader that needs some columns
/// of a wide table (the report leaves out the per-pair `kind` text) never decodes the others.
pub fn read_campaign_with(
    dir: &Path,
    keep: &dyn Fn(&str) -> bool,
) -> Result<CampaignTable, SummaryError> {
    let parts = read_parts_with(dir, keep)?;
    let n = parts.len();
    let metadata = campaign_metadata(&parts[0].table.metadata);
    check_no_overlap(parts.iter().map(|p| (p.range, p.path.as_path())))?;
    let mut out: Vec<TypedColumn> = Vec::new();
    for p in parts {
        if out.is_empty() {
            out = p.table.columns;
            continue;
        }
        let names = |c: &[TypedColumn]| c.iter().map(|c| c.name.clone()).collect::<Vec<_>>();
        if names(&out) != names(&p.table.columns) {
            return Err(SummaryError::Invalid(format!(
                "{}: its columns differ from the first part file's",
                p.path.display()
            )));
        }
        for (a, b) in out.iter_mut().zip(p.table.columns) {
            match (&mut a.values, b.values) {
                (Values::F64(x), Values::F64(y)) => x.extend(y),
                (Values::U64(x), Values::U64(y)) => x.extend(y),
                (Values::Text(x), Values::Text(y)) => x.extend(y),
                _ => {
                    return Err(SummaryError::Invalid(format!(
                        "{}: column {} changes type between part files",
                        p.path.display(),
                        a.name
                    )));
                }
            }
        }
    }
    Ok(CampaignTable {
        columns: out,
        metadata,
        parts: n,
    })
}

/// The rows of level 0 (direct Monte Carlo from the input distribution) of a subset table:
/// the only rows that are a sample of the inputs' distribution, so the only ones percentiles,
/// ellipses and CDFs may be taken over. A table without levels is returned whole.
pub fn subset_level_zero(table: &[TypedColumn]) -> Option<Vec<TypedColumn>> {
    let Some(Values::U64(levels)) = table
        .iter()
        .find(|c| c.name == crate::columns::SUBSET_LEVEL)
        .map(|c| &c.values)
    else {
        return None;
    };
    let keep: Vec<bool> = levels.iter().map(|l| *l == 0).collect();
    let pick = |v: &Values| match v {
        Values::F64(x) => Values::F64(x.iter().zip(&keep).filter(|k| *k.1).map(|k| *k.0).collect()),
        Values::U64(x) => Values::U64(x.iter().zip(&keep).filter(|k| *k.1).map(|k| *k.0).collect()),
        Values::Text(x) => Values::Text(
            x.iter()
                .zip(&keep)
                .filter(|k| *k.1)
                .map(|k| k.0.clone())
                .collect(),
        ),
    };
    Some(
        table
            .iter()
            .map(|c| TypedColumn {
                name: c.name.clone(),
                unit: c.unit.clone(),
                values: pick(&c.values),
            })
            .collect(),
    )
}
