//! A campaign's columns, each readable alone and cheaply, in bounded memory: the part files are
//! read once, one at a time, and every kept column is appended to a scratch file of its own,
//! so a reader of a 10^6-run campaign holds the few columns it works on, not the table.
//!
//! Why a scratch copy rather than a Parquet projection of every part file per column: a
//! campaign written in batches of 100 runs has 10^4 part files at 10^6 runs, and each file's
//! footer (the description of its ~360 columns) takes ~0.7 MB parsed. Keeping the footers costs
//! more memory than the whole table did; re-parsing them costs 10^4 footers per column read.
//! The scratch files cost disk (8 bytes a run a float column, 2.5 GB for MSL at 10^6 runs, in
//! the directory the caller names) and are removed when the store is dropped.

use crate::SummaryError;
use crate::parts::{campaign_part_files, check_range, check_same_campaign};
use crate::provenance::meta_value;
use canopy_parquet::{ColumnInfo, Kind, OpenFile, Values};
use std::io::{BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

/// Columns decoded from a part file at once while copying it.
const COLUMNS_PER_READ: usize = 32;

/// A campaign's kept columns in scratch files, one a column (see the module documentation).
/// The checks are [`crate::parts::read_campaign_with`]'s: one campaign, no run twice, the same
/// columns in every part file; rows are in its order (part files in name order).
#[derive(Debug)]
pub struct CampaignColumns {
    columns: Vec<ColumnInfo>,
    rows: usize,
    metadata: Vec<(String, String)>,
    parts: usize,
    scratch: Scratch,
}

/// The first part file: the campaign the others must belong to, and its columns.
struct First {
    path: PathBuf,
    metadata: Vec<(String, String)>,
    columns: Vec<ColumnInfo>,
}

/// A scratch directory, removed with everything in it when dropped (on success and error).
#[derive(Debug)]
struct Scratch(PathBuf);

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn io(path: &Path, e: std::io::Error) -> SummaryError {
    SummaryError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

impl CampaignColumns {
    /// Copies the columns `keep` accepts of every part file of `dir/summary` into scratch files
    /// in `scratch`, an empty directory the caller made (so that the caller tells an output
    /// failure from a bad campaign) and that the store removes, with everything in it, when
    /// dropped or when opening fails. One part file is in memory at a time.
    pub fn open(
        dir: &Path,
        keep: &dyn Fn(&str) -> bool,
        scratch: &Path,
    ) -> Result<Self, SummaryError> {
        let scratch = Scratch(scratch.to_path_buf());
        let files = campaign_part_files(dir)?;
        let mut first: Option<First> = None;
        let mut ranges: Vec<((u64, u64), PathBuf)> = Vec::new();
        let mut writers: Vec<(PathBuf, BufWriter<std::fs::File>)> = Vec::new();
        let mut rows = 0;
        for path in &files {
            let file = OpenFile::open(path)?;
            let metadata = file.metadata();
            let range = check_range(path, &metadata)?;
            if let Some(f) = &first {
                check_same_campaign(&f.path, &f.metadata, path, &metadata)?;
            }
            if let Some((_, other)) = ranges
                .iter()
                .find(|((x, y), _)| range.0 <= *y && *x <= range.1)
            {
                return Err(SummaryError::Invalid(format!(
                    "{}: covers runs {}..={}, which {} also covers",
                    path.display(),
                    range.0,
                    range.1,
                    other.display()
                )));
            }
            ranges.push((range, path.clone()));
            let these: Vec<ColumnInfo> = file
                .columns()
                .into_iter()
                .filter(|c| keep(&c.name))
                .collect();
            match &first {
                None => {
                    for i in 0..these.len() {
                        let p = scratch.0.join(format!("{i:05}.col"));
                        let f = std::fs::File::create(&p).map_err(|e| io(&p, e))?;
                        writers.push((p, BufWriter::with_capacity(1 << 16, f)));
                    }
                }
                Some(f) => check_same_columns(path, &f.columns, &these)?,
            }
            // this part's kept columns, a group at a time (a 10^4-run part of 300 columns is
            // ~50 MB decoded), appended to their scratch files and dropped
            for (g, group) in these.chunks(COLUMNS_PER_READ).enumerate() {
                let table = file.read_columns(&|n| group.iter().any(|c| c.name == n))?;
                let writers = &mut writers[g * COLUMNS_PER_READ..];
                for (c, (p, w)) in table.columns.iter().zip(writers) {
                    encode(&c.values, w).map_err(|e| io(p, e))?;
                }
            }
            rows += file.rows();
            if first.is_none() {
                first = Some(First {
                    path: path.clone(),
                    metadata,
                    columns: these,
                });
            }
        }
        for (p, w) in &mut writers {
            w.flush().map_err(|e| io(p, e))?;
        }
        let Some(first) = first else {
            unreachable!("at least one part file was read");
        };
        Ok(CampaignColumns {
            metadata: crate::parts::campaign_metadata(&first.metadata),
            columns: first.columns,
            rows,
            parts: files.len(),
            scratch,
        })
    }

    /// The columns (name, unit, type) in file order.
    pub fn columns(&self) -> &[ColumnInfo] {
        &self.columns
    }

    /// Rows over every part file.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The campaign's provenance (the first part file's, without its run range).
    pub fn metadata(&self) -> &[(String, String)] {
        &self.metadata
    }

    /// A provenance value by key.
    pub fn meta(&self, key: &str) -> Option<&str> {
        meta_value(&self.metadata, key)
    }

    /// Part files read.
    pub fn parts(&self) -> usize {
        self.parts
    }

    /// The scratch directory, where a reader may keep files of its own until the store is
    /// dropped (they go with it).
    pub fn scratch_dir(&self) -> &Path {
        &self.scratch.0
    }

    /// One column's values over every run; None when there is no such column (or `keep` hid
    /// it).
    pub fn read(&self, name: &str) -> Result<Option<Values>, SummaryError> {
        let Some(i) = self.columns.iter().position(|c| c.name == name) else {
            return Ok(None);
        };
        let p = self.scratch.0.join(format!("{i:05}.col"));
        let f = std::fs::File::open(&p).map_err(|e| io(&p, e))?;
        decode(
            self.columns[i].kind,
            self.rows,
            BufReader::with_capacity(1 << 16, f),
        )
        .map(Some)
        .map_err(|e| io(&p, e))
    }
}

fn check_same_columns(
    path: &Path,
    first: &[ColumnInfo],
    these: &[ColumnInfo],
) -> Result<(), SummaryError> {
    let names = |c: &[ColumnInfo]| c.iter().map(|c| c.name.clone()).collect::<Vec<_>>();
    if names(these) != names(first) {
        return Err(SummaryError::Invalid(format!(
            "{}: its columns differ from the first part file's",
            path.display()
        )));
    }
    if let Some((c, _)) = these.iter().zip(first).find(|(a, b)| a.kind != b.kind) {
        return Err(SummaryError::Invalid(format!(
            "{}: column {} changes type between part files",
            path.display(),
            c.name
        )));
    }
    Ok(())
}

/// Scratch encoding: floats and integers as 8 little-endian bytes (bit for bit); text as a
/// presence byte, then a u32 length and the UTF-8 bytes.
fn encode(v: &Values, w: &mut impl Write) -> std::io::Result<()> {
    match v {
        Values::F64(x) => x.iter().try_for_each(|v| w.write_all(&v.to_le_bytes())),
        Values::U64(x) => x.iter().try_for_each(|v| w.write_all(&v.to_le_bytes())),
        Values::Text(x) => x.iter().try_for_each(|s| match s {
            None => w.write_all(&[0]),
            Some(s) => {
                let n = u32::try_from(s.len()).map_err(std::io::Error::other)?;
                w.write_all(&[1])?;
                w.write_all(&n.to_le_bytes())?;
                w.write_all(s.as_bytes())
            }
        }),
    }
}

fn decode(kind: Kind, rows: usize, mut r: impl Read) -> std::io::Result<Values> {
    let mut b8 = [0u8; 8];
    Ok(match kind {
        Kind::F64 => {
            let mut v = Vec::with_capacity(rows);
            for _ in 0..rows {
                r.read_exact(&mut b8)?;
                v.push(f64::from_le_bytes(b8));
            }
            Values::F64(v)
        }
        Kind::U64 => {
            let mut v = Vec::with_capacity(rows);
            for _ in 0..rows {
                r.read_exact(&mut b8)?;
                v.push(u64::from_le_bytes(b8));
            }
            Values::U64(v)
        }
        Kind::Text => {
            let mut v = Vec::with_capacity(rows);
            let (mut tag, mut n) = ([0u8; 1], [0u8; 4]);
            for _ in 0..rows {
                r.read_exact(&mut tag)?;
                if tag[0] == 0 {
                    v.push(None);
                    continue;
                }
                r.read_exact(&mut n)?;
                let mut s = vec![0u8; u32::from_le_bytes(n) as usize];
                r.read_exact(&mut s)?;
                v.push(Some(String::from_utf8(s).map_err(std::io::Error::other)?));
            }
            Values::Text(v)
        }
    })
}
