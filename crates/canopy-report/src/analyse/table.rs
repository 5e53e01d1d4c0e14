//! Column access over a campaign's runs, fetching each column from its source when an analysis
//! asks for it and keeping only the last few: memory is a few columns of N values, not the
//! whole table (a 10^6-run MSL campaign holds 357 columns, ~3 GB of floats alone).

use crate::model::RunValue;
use crate::source::pick;
use crate::{Input, ReportError};
use canopy_parquet::{ColumnInfo, Kind, Values};
use std::cell::{Cell, RefCell};
use std::rc::Rc;

/// How much of a campaign an analysis may hold at once.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Limits {
    /// Float columns the cache keeps (most recently used): enough for the pairs (x, y) an
    /// analysis walks together and the column it revisits next.
    pub cached_columns: usize,
    /// Bytes of ranked outputs the sensitivity analysis holds at once; beyond it the outputs
    /// are ranked in blocks, each input's ranks read back (or ranked again) for each block.
    pub ranked_bytes: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            cached_columns: 3,
            // 6 held outputs of 10^6 runs (12 passes over MSL's 70 outputs), all 70 at once up
            // to ~9 x 10^4 runs
            ranked_bytes: 32 << 20,
        }
    }
}

/// Counts the row-length buffers (columns, ranked columns) alive at once, and the most ever
/// alive: the bound the tests hold the analyses to.
#[derive(Debug, Default)]
pub(crate) struct Gauge {
    live: Cell<usize>,
    peak: Cell<usize>,
}

/// One counted buffer: alive while this is.
#[derive(Debug)]
pub(crate) struct Held(Rc<Gauge>);

impl Held {
    fn new(g: &Rc<Gauge>) -> Held {
        g.live.set(g.live.get() + 1);
        g.peak.set(g.peak.get().max(g.live.get()));
        Held(g.clone())
    }
}

impl Drop for Held {
    fn drop(&mut self) {
        self.0.live.set(self.0.live.get() - 1);
    }
}

#[derive(Debug)]
struct Buffer {
    values: Vec<f64>,
    _held: Held,
}

/// A float column, shared with the cache (cheap to clone; freed when the last holder drops it).
#[derive(Clone, Debug)]
pub(crate) struct Column(Rc<Buffer>);

impl std::ops::Deref for Column {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        &self.0.values
    }
}

impl AsRef<[f64]> for Column {
    fn as_ref(&self) -> &[f64] {
        &self.0.values
    }
}

/// Column access over the runs (every row, or a subset campaign's level 0).
pub(crate) struct Table<'a> {
    input: &'a Input<'a>,
    /// Rows kept from the source (None: all).
    keep: Option<Vec<bool>>,
    columns: Vec<ColumnInfo>,
    /// Run ids, all rows kept.
    pub ids: Vec<u64>,
    /// Whether the table has a run id column (requirements judge the ids it holds).
    pub has_ids: bool,
    /// Whether each row is an ok run.
    pub ok: Vec<bool>,
    pub limits: Limits,
    gauge: Rc<Gauge>,
    cache: RefCell<Vec<(String, Column)>>,
    /// The first column that could not be read: an analysis sees it as absent, and the report
    /// fails with this error instead of going out without it.
    error: RefCell<Option<ReportError>>,
}

impl<'a> Table<'a> {
    /// The rows of `input` that `keep` selects (all if None).
    pub fn new(input: &'a Input<'a>, keep: Option<Vec<bool>>, limits: Limits) -> Self {
        let mut t = Table {
            input,
            columns: input.table.columns(),
            ids: Vec::new(),
            has_ids: false,
            ok: Vec::new(),
            limits,
            gauge: Rc::default(),
            cache: RefCell::new(Vec::new()),
            error: RefCell::new(None),
            keep,
        };
        let n = match &t.keep {
            Some(k) => k.iter().filter(|k| **k).count(),
            None => input.table.rows(),
        };
        t.ids = match t.read(canopy_summary::columns::RUN_ID) {
            Some(Values::U64(v)) => {
                t.has_ids = true;
                v
            }
            _ => (0..n as u64).collect(),
        };
        // the status text is read, reduced to one flag a run and dropped
        t.ok = match t.read(canopy_summary::columns::STATUS) {
            Some(Values::Text(v)) => v
                .iter()
                .map(|s| s.as_deref() == Some(canopy_summary::columns::STATUS_OK))
                .collect(),
            _ => vec![true; n],
        };
        t
    }

    /// A column's values from the source (rows kept), uncached; a read failure is kept for
    /// [`Table::finish`].
    pub fn read(&self, name: &str) -> Option<Values> {
        match self.input.table.read(name) {
            Ok(v) => v.map(|v| match &self.keep {
                Some(k) => pick(v, k),
                None => v,
            }),
            Err(e) => {
                self.error.borrow_mut().get_or_insert(e);
                None
            }
        }
    }

    /// Keeps an analysis's failure (the first one) for [`Table::finish`].
    pub fn fail(&self, e: ReportError) {
        self.error.borrow_mut().get_or_insert(e);
    }

    /// A directory analyses may keep files in while the report is built (part files only).
    pub fn scratch(&self) -> Option<&std::path::Path> {
        self.input.table.scratch()
    }

    /// The error of the first column that could not be read, if any.
    pub fn finish(&self) -> Result<(), ReportError> {
        match self.error.borrow_mut().take() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// The most row-length buffers (columns, ranked columns) alive at once so far.
    #[cfg(test)]
    pub fn peak_resident(&self) -> usize {
        self.gauge.peak.get()
    }

    /// Counts one more row-length buffer while the returned token lives.
    pub fn hold(&self) -> Held {
        Held::new(&self.gauge)
    }

    /// Whether there is a float column of this name.
    pub fn has(&self, name: &str) -> bool {
        self.columns
            .iter()
            .any(|c| c.name == name && c.kind == Kind::F64)
    }

    /// Float column by name, from the cache or read (and cached).
    pub fn col(&self, name: &str) -> Option<Column> {
        if !self.has(name) {
            return None;
        }
        let mut cache = self.cache.borrow_mut();
        if let Some(i) = cache.iter().position(|(n, _)| n == name) {
            let hit = cache.remove(i);
            let c = hit.1.clone();
            cache.push(hit);
            return Some(c);
        }
        // make room first, so the cache never holds more than its limit
        while !cache.is_empty() && cache.len() >= self.limits.cached_columns {
            cache.remove(0);
        }
        drop(cache);
        let Some(Values::F64(values)) = self.read(name) else {
            return None;
        };
        let c = Column(Rc::new(Buffer {
            values,
            _held: self.hold(),
        }));
        let mut cache = self.cache.borrow_mut();
        if self.limits.cached_columns > 0 {
            cache.push((name.to_string(), c.clone()));
        }
        Some(c)
    }

    /// Unit of a column.
    pub fn unit(&self, name: &str) -> String {
        self.columns
            .iter()
            .find(|c| c.name == name)
            .map(|c| c.unit.clone())
            .unwrap_or_default()
    }

    /// Column names.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.columns.iter().map(|c| c.name.as_str())
    }

    /// (run id, value) over ok runs with a finite value.
    pub fn values(&self, name: &str) -> Vec<(u64, f64)> {
        let Some(v) = self.col(name) else {
            return Vec::new();
        };
        v.iter()
            .enumerate()
            .filter(|(i, x)| self.ok[*i] && x.is_finite())
            .map(|(i, x)| (self.ids[i], *x))
            .collect()
    }

    /// Finite values over ok runs.
    pub fn finite(&self, name: &str) -> Vec<f64> {
        self.values(name).into_iter().map(|(_, v)| v).collect()
    }

    /// Row-aligned pairs of two columns over ok runs where both are finite.
    pub fn pairs(&self, a: &str, b: &str) -> Vec<(u64, f64, f64)> {
        let (Some(x), Some(y)) = (self.col(a), self.col(b)) else {
            return Vec::new();
        };
        (0..x.len())
            .filter(|&i| self.ok[i] && x[i].is_finite() && y[i].is_finite())
            .map(|i| (self.ids[i], x[i], y[i]))
            .collect()
    }

    /// The failed runs with their recorded reasons: the error text is read, and only the failed
    /// runs' kept (few, against N).
    pub fn failures(&self) -> Vec<(u64, Option<String>)> {
        if self.ok.iter().all(|o| *o) {
            return Vec::new();
        }
        let errors = match self.read(canopy_summary::columns::ERROR) {
            Some(Values::Text(v)) => v,
            _ => Vec::new(),
        };
        let mut errors = errors.into_iter();
        // walked in row order, taking each row's reason as it passes
        (0..self.ids.len())
            .map(|i| (i, errors.next().flatten()))
            .filter(|(i, _)| !self.ok[*i])
            .map(|(i, e)| (self.ids[i], e))
            .collect()
    }

    /// Replay command for a run.
    pub fn replay(&self, run: u64) -> String {
        format!("{}{run}", self.replay_prefix())
    }

    /// The replay command up to the run id.
    pub fn replay_prefix(&self) -> String {
        format!(
            "{} replay {} --run ",
            self.input.command,
            shell_word(&self.input.campaign_dir)
        )
    }

    /// The `k` runs with the largest (or smallest) values, ties by run id.
    pub fn extremes(&self, v: &[(u64, f64)], largest: bool, k: usize) -> Vec<RunValue> {
        let order = |a: &(u64, f64), b: &(u64, f64)| {
            if largest {
                b.1.total_cmp(&a.1)
            } else {
                a.1.total_cmp(&b.1)
            }
            .then(a.0.cmp(&b.0))
        };
        // the order is total, so the first k are the same whether all N are sorted or only the
        // best k kept while walking them (which copies k runs, not N)
        let mut s: Vec<(u64, f64)> = Vec::with_capacity(k.min(v.len()) + 1);
        if k >= v.len() {
            s.extend_from_slice(v);
            s.sort_by(order);
        } else {
            for x in v {
                if s.len() == k && s.last().is_some_and(|w| order(x, w).is_ge()) {
                    continue;
                }
                let at = s.partition_point(|w| order(w, x).is_le());
                s.insert(at, *x);
                s.truncate(k);
            }
        }
        s.into_iter()
            .take(k)
            .map(|(run_id, value)| RunValue {
                run_id,
                value,
                replay: self.replay(run_id),
            })
            .collect()
    }
}

/// Quotes a path for a shell command line when it needs it.
fn shell_word(s: &str) -> String {
    if !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "/._-+=:,".contains(c))
    {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}
