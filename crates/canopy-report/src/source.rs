//! Where a report's columns come from: a table already in memory, or a campaign's part files
//! read one column at a time.

use crate::ReportError;
use canopy_parquet::{ColumnInfo, Kind, TypedColumn, Values};
use canopy_summary::column_store::CampaignColumns;

/// The summary table a report is made from.
#[derive(Clone, Copy, Debug)]
pub enum Source<'a> {
    /// Every column already in memory (tests, benchmarks, small tables).
    Memory(&'a [TypedColumn]),
    /// A campaign's part files, each column read when an analysis asks for it: a 10^6-run
    /// campaign is never held whole, only the few columns being worked on.
    Parts(&'a CampaignColumns),
}

impl<'a> From<&'a [TypedColumn]> for Source<'a> {
    fn from(t: &'a [TypedColumn]) -> Self {
        Source::Memory(t)
    }
}

impl<'a> From<&'a Vec<TypedColumn>> for Source<'a> {
    fn from(t: &'a Vec<TypedColumn>) -> Self {
        Source::Memory(t)
    }
}

impl<'a> From<&'a CampaignColumns> for Source<'a> {
    fn from(c: &'a CampaignColumns) -> Self {
        Source::Parts(c)
    }
}

fn kind(v: &Values) -> Kind {
    match v {
        Values::F64(_) => Kind::F64,
        Values::U64(_) => Kind::U64,
        Values::Text(_) => Kind::Text,
    }
}

fn len(v: &Values) -> usize {
    match v {
        Values::F64(x) => x.len(),
        Values::U64(x) => x.len(),
        Values::Text(x) => x.len(),
    }
}

impl<'a> Source<'a> {
    /// Every column's name, unit and type, in table order.
    pub(crate) fn columns(&self) -> Vec<ColumnInfo> {
        match self {
            Source::Memory(t) => t
                .iter()
                .map(|c| ColumnInfo {
                    name: c.name.clone(),
                    unit: c.unit.clone(),
                    kind: kind(&c.values),
                })
                .collect(),
            Source::Parts(p) => p.columns().to_vec(),
        }
    }

    /// Rows (the first column's length for a table in memory, as its readers have always
    /// taken it).
    pub(crate) fn rows(&self) -> usize {
        match self {
            Source::Memory(t) => t.first().map_or(0, |c| len(&c.values)),
            Source::Parts(p) => p.rows(),
        }
    }

    /// A directory an analysis may keep files in while the source lives (part files only).
    pub(crate) fn scratch(&self) -> Option<&'a std::path::Path> {
        match self {
            Source::Memory(_) => None,
            Source::Parts(p) => Some(p.scratch_dir()),
        }
    }

    /// One column's values (a copy for a table in memory); None if there is no such column.
    pub(crate) fn read(&self, name: &str) -> Result<Option<Values>, ReportError> {
        match self {
            Source::Memory(t) => Ok(t.iter().find(|c| c.name == name).map(|c| c.values.clone())),
            Source::Parts(p) => Ok(p.read(name)?),
        }
    }
}

/// The rows `keep` selects, in order (a subset campaign's level 0).
pub(crate) fn pick(values: Values, keep: &[bool]) -> Values {
    fn sel<T>(v: Vec<T>, keep: &[bool]) -> Vec<T> {
        v.into_iter()
            .zip(keep)
            .filter(|(_, k)| **k)
            .map(|(x, _)| x)
            .collect()
    }
    match values {
        Values::F64(v) => Values::F64(sel(v, keep)),
        Values::U64(v) => Values::U64(sel(v, keep)),
        Values::Text(v) => Values::Text(sel(v, keep)),
    }
}
