//! Rank-correlation sensitivities of the headline outputs, and convergence with the number of
//! runs.

use super::*;
use std::path::{Path, PathBuf};

/// Outputs whose drivers the report ranks: line peaks, clearances, deployment conditions and
/// the primary body's touchdown.
pub(crate) fn sensitivity_outputs(t: &Table) -> Vec<String> {
    let mut out = Vec::new();
    for line in names_between(t, "line.", ".peak_n") {
        out.push(format!("line.{line}.snatch_peak_n"));
        out.push(format!("line.{line}.opening_peak_n"));
    }
    out.extend(
        t.names()
            .filter(|n| n.starts_with("recontact.") && n.ends_with(".min_clearance_m"))
            .map(str::to_string),
    );
    for b in names_between(t, "deploy.", ".mach") {
        out.push(format!("deploy.{b}.mach"));
        out.push(format!("deploy.{b}.dynamic_pressure_pa"));
    }
    if let Some(b) = primary_body(t) {
        for s in ["downrange_m", "crossrange_m", "speed_mps"] {
            out.push(format!("touchdown.{b}.{s}"));
        }
    }
    out.retain(|c| t.has(c));
    out
}

/// A column's ranks over the ok runs where it is finite, computed once and shared by every
/// correlation it enters (a campaign of 10^6 runs would otherwise sort each column once per
/// input-output pair).
struct Ranked {
    /// Whether each ok run has a finite value.
    present: Vec<bool>,
    /// Ranks of the present values, in row order.
    ranks: Vec<f64>,
    /// Counted in the table's gauge while alive.
    _held: super::table::Held,
}

impl Ranked {
    fn new(v: &[f64], t: &Table) -> Ranked {
        let ok = &t.ok;
        let present: Vec<bool> = v
            .iter()
            .zip(ok)
            .filter(|(_, o)| **o)
            .map(|(x, _)| x.is_finite())
            .collect();
        let finite: Vec<f64> = v
            .iter()
            .zip(ok)
            .filter(|(x, o)| **o && x.is_finite())
            .map(|(x, _)| *x)
            .collect();
        Ranked {
            present,
            ranks: st::ranks(&finite),
            _held: t.hold(),
        }
    }
}

/// Bytes a run of one held output's ranks: its presence flag and its doubled rank.
pub(super) const RANKED_BYTES_PER_RUN: usize =
    std::mem::size_of::<bool>() + std::mem::size_of::<u32>();

/// An output's ranks held through a pass over every input, in half the space: ranks are
/// multiples of 1/2 (ties share their average), so twice a rank is an integer, held exactly
/// in a u32 (to 2^31 runs, far beyond a table that fits in memory) and given back bit for
/// bit as the f64 rank.
struct HeldRanks {
    present: Vec<bool>,
    doubled: Vec<u32>,
    _held: super::table::Held,
}

impl HeldRanks {
    fn new(r: Ranked) -> HeldRanks {
        HeldRanks {
            doubled: r.ranks.iter().map(|x| (2.0 * x) as u32).collect(),
            present: r.present,
            _held: r._held,
        }
    }

    /// The f64 ranks, written into `buf` (reused across pairs).
    fn ranks_into<'b>(&self, buf: &'b mut Vec<f64>) -> &'b [f64] {
        buf.clear();
        buf.extend(self.doubled.iter().map(|m| *m as f64 / 2.0));
        buf
    }
}

/// Inputs' ranks on disk between blocks of outputs: ranking 10^6 values is the cost of a pass,
/// and reading back 5 bytes a run is far cheaper than ranking again. The files go when this
/// is dropped (and with the scratch directory in any case).
struct SavedRanks {
    dir: PathBuf,
}

impl SavedRanks {
    fn new(scratch: &Path, t: &Table) -> Option<SavedRanks> {
        let dir = scratch.join("sensitivity-ranks");
        match std::fs::create_dir_all(&dir) {
            Ok(()) => Some(SavedRanks { dir }),
            Err(e) => {
                t.fail(io_error(&dir, e));
                None
            }
        }
    }

    fn path(&self, i: usize) -> PathBuf {
        self.dir.join(format!("{i:05}.ranks"))
    }

    /// Presence flags, then the doubled ranks (exact, as in [`HeldRanks`]), little-endian.
    fn save(&self, i: usize, r: &Ranked) -> Result<(), ReportError> {
        let mut bytes = Vec::with_capacity(16 + r.present.len() + 4 * r.ranks.len());
        bytes.extend((r.present.len() as u64).to_le_bytes());
        bytes.extend(r.present.iter().map(|p| *p as u8));
        bytes.extend((r.ranks.len() as u64).to_le_bytes());
        for x in &r.ranks {
            bytes.extend(((2.0 * x) as u32).to_le_bytes());
        }
        let p = self.path(i);
        std::fs::write(&p, bytes).map_err(|e| io_error(&p, e))
    }

    fn load(&self, i: usize, t: &Table) -> Result<Ranked, ReportError> {
        let p = self.path(i);
        let bytes = std::fs::read(&p).map_err(|e| io_error(&p, e))?;
        let bad = || io_error(&p, std::io::Error::other("truncated ranks file"));
        let len = |at: usize| -> Result<usize, ReportError> {
            let b: [u8; 8] = bytes
                .get(at..at + 8)
                .ok_or_else(bad)?
                .try_into()
                .map_err(|_| bad())?;
            Ok(u64::from_le_bytes(b) as usize)
        };
        let np = len(0)?;
        let present: Vec<bool> = bytes
            .get(8..8 + np)
            .ok_or_else(bad)?
            .iter()
            .map(|b| *b != 0)
            .collect();
        let nr = len(8 + np)?;
        let at = 16 + np;
        let ranks: Vec<f64> = bytes
            .get(at..at + 4 * nr)
            .ok_or_else(bad)?
            .chunks_exact(4)
            .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]) as f64 / 2.0)
            .collect();
        Ok(Ranked {
            present,
            ranks,
            _held: t.hold(),
        })
    }
}

impl Drop for SavedRanks {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn io_error(path: &Path, e: std::io::Error) -> ReportError {
    ReportError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Spearman's rho of two ranked columns: Pearson on the shared ranks when both are present in
/// the same runs (the usual case), else ranks recomputed over the runs where both are (the raw
/// output fetched only then).
fn rank_correlation(
    x: &Ranked,
    y: &HeldRanks,
    buf: &mut Vec<f64>,
    xname: &str,
    yname: &str,
    t: &Table,
) -> (f64, usize) {
    if x.present == y.present {
        return (st::pearson(&x.ranks, y.ranks_into(buf)), x.ranks.len());
    }
    let (Some(xv), Some(yv)) = (t.col(xname), t.col(yname)) else {
        return (f64::NAN, 0);
    };
    let (a, b): (Vec<f64>, Vec<f64>) = (0..xv.len())
        .filter(|&i| t.ok[i])
        .map(|i| (xv[i], yv[i]))
        .unzip();
    let n = a
        .iter()
        .zip(&b)
        .filter(|(p, q)| p.is_finite() && q.is_finite())
        .count();
    (st::spearman(&a, &b), n)
}

/// Spearman's rho of every dispersed input with each output. The outputs are ranked a block at
/// a time (as many as [`Limits::ranked_bytes`] allows: all 70 of MSL's up to ~9 x 10^4 runs)
/// and held; for each block the inputs (81 in the MSL dispersions) are taken one at a time and
/// dropped: ranked in the first block, their ranks saved to the scratch directory and read
/// back in the others ([`SavedRanks`]; ranked again when the table is in memory). Memory is a
/// block of held ranks and one input's, not (inputs + outputs) ranked columns. Every (input,
/// output) pair is computed exactly as if all were held.
/// Outputs (and inputs) whose spread is numerical noise (round-off, integrator tolerance) are
/// left out, and the outputs returned as constant: ranks of noise, and a strong "correlation" of them means nothing.
pub(super) fn sensitivity(t: &Table) -> (Vec<SensitivityReport>, Vec<ConstantOutput>) {
    let mut constant = Vec::new();
    let outputs: Vec<String> = sensitivity_outputs(t)
        .into_iter()
        .filter(|o| {
            let v = t.finite(o);
            if st::is_noise_spread(&v) {
                constant.push(ConstantOutput {
                    value: v.iter().sum::<f64>() / v.len() as f64,
                    unit: t.unit(o),
                    column: o.clone(),
                });
                return false;
            }
            true
        })
        .collect();
    let inputs: Vec<String> = t
        .names()
        .filter(|n| n.starts_with("in.") && t.has(n))
        .filter(|n| !st::is_noise_spread(&t.finite(n)))
        .map(str::to_string)
        .collect();
    (rank_all(t, outputs, &inputs), constant)
}

/// Spearman's rho of each input with each output, as [`sensitivity`] describes.
fn rank_all(t: &Table, outputs: Vec<String>, inputs: &[String]) -> Vec<SensitivityReport> {
    let ok_rows = t.ok.iter().filter(|o| **o).count();
    let per_output = ok_rows * RANKED_BYTES_PER_RUN;
    let block = (t.limits.ranked_bytes / per_output.max(1)).clamp(1, outputs.len().max(1));
    let mut n = vec![0usize; outputs.len()];
    let mut rankings: Vec<Vec<(String, f64)>> = vec![Vec::new(); outputs.len()];
    let mut buf = Vec::new();
    // with more than one block, each input is ranked once and its ranks kept on disk for the
    // later blocks (when the source has a scratch directory)
    let saved = if outputs.len() > block {
        t.scratch().and_then(|d| SavedRanks::new(d, t))
    } else {
        None
    };
    for (b, names) in outputs.chunks(block).enumerate() {
        let held: Vec<Option<HeldRanks>> = names
            .iter()
            .map(|o| t.col(o).map(|y| HeldRanks::new(Ranked::new(&y, t))))
            .collect();
        for (i, name) in inputs.iter().enumerate() {
            let rx = match &saved {
                Some(s) if b > 0 => match s.load(i, t) {
                    Ok(r) => r,
                    Err(e) => {
                        t.fail(e);
                        continue;
                    }
                },
                _ => {
                    let Some(x) = t.col(name) else { continue };
                    let r = Ranked::new(&x, t);
                    if let Some(s) = &saved
                        && let Err(e) = s.save(i, &r)
                    {
                        t.fail(e);
                    }
                    r
                }
            };
            for (j, ry) in held.iter().enumerate() {
                let Some(ry) = ry else { continue };
                let k = b * block + j;
                let (rho, m) = rank_correlation(&rx, ry, &mut buf, name, &outputs[k], t);
                n[k] = n[k].max(m);
                // an input that did not vary (or three runs) has no correlation to rank
                if rho.is_finite() && m >= 3 {
                    rankings[k].push((name.clone(), rho));
                }
            }
        }
    }
    outputs
        .into_iter()
        .zip(rankings)
        .zip(n)
        .filter_map(|((output, mut ranking), n)| {
            if ranking.is_empty() {
                return None;
            }
            ranking.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()).then(a.0.cmp(&b.0)));
            Some(SensitivityReport {
                threshold: st::spearman_threshold(n),
                output,
                n,
                ranking,
            })
        })
        .collect()
}

/// Run counts at which convergence is shown: 10, 20, 50, 100, 200, 500, ... below the total,
/// then the total.
pub(crate) fn convergence_grid(total: u64) -> Vec<u64> {
    let mut g = Vec::new();
    let mut decade = 10;
    'outer: loop {
        for m in [1, 2, 5] {
            let n = m * decade;
            if n >= total {
                break 'outer;
            }
            g.push(n);
        }
        decade *= 10;
    }
    if total > 0 {
        g.push(total);
    }
    g
}

pub(super) fn convergence(t: &Table) -> Vec<ConvergenceReport> {
    // rows in run-id order, so "the first N runs" is the same set however the parts were split
    let mut order: Vec<usize> = (0..t.ids.len()).collect();
    order.sort_by_key(|&i| t.ids[i]);
    let grid = convergence_grid(order.len() as u64);
    let mut out = Vec::new();
    let percentile_series =
        |quantity: String, column: String, p: f64| -> Option<ConvergenceReport> {
            let v = t.col(&column)?;
            let mut r = ConvergenceReport::new(quantity, t.unit(&column), column);
            for &n in &grid {
                let mut s: Vec<f64> = order[..n as usize]
                    .iter()
                    .filter(|&&i| t.ok[i] && v[i].is_finite())
                    .map(|&i| v[i])
                    .collect();
                if s.is_empty() {
                    continue;
                }
                s.sort_by(f64::total_cmp);
                let (lo, hi) = st::percentile_rank_interval(s.len(), p, 0.95);
                r.n.push(n);
                r.value.push(st::percentile(&s, p));
                r.lower.push(lo.map_or(f64::NAN, |k| s[k - 1]));
                r.upper.push(hi.map_or(f64::NAN, |k| s[k - 1]));
            }
            // fewest samples whose largest value bounds the percentile from above at 95 %
            let needed = ((0.025f64).ln() / (p / 100.0).ln()).ceil() as u64;
            if r.upper.last().is_some_and(|u| u.is_nan()) {
                r.runs_to_bound = Some(needed);
            }
            (!r.n.is_empty()).then_some(r)
        };
    for line in names_between(t, "line.", ".peak_n") {
        out.extend(percentile_series(
            format!("{line} peak load, p99"),
            format!("line.{line}.peak_n"),
            99.0,
        ));
        out.extend(percentile_series(
            format!("{line} peak load, p99.87"),
            format!("line.{line}.peak_n"),
            99.87,
        ));
    }
    if let Some(b) = primary_body(t) {
        out.extend(percentile_series(
            format!("{b} touchdown speed, p99"),
            format!("touchdown.{b}.speed_mps"),
            99.0,
        ));
    }
    for b in names_between(t, "deploy.", ".mach") {
        out.extend(percentile_series(
            format!("{b} deploy Mach, p99"),
            format!("deploy.{b}.mach"),
            99.0,
        ));
        out.extend(percentile_series(
            format!("{b} deploy dynamic pressure, p99"),
            format!("deploy.{b}.dynamic_pressure_pa"),
            99.0,
        ));
    }
    for name in t
        .names()
        .filter(|n| n.starts_with("recontact.") && n.ends_with(".min_clearance_m"))
    {
        let Some(v) = t.col(name) else { continue };
        let pair =
            name["recontact.".len()..name.len() - ".min_clearance_m".len()].replace('.', "/");
        let mut r = ConvergenceReport::new(
            format!("{pair} recontact probability"),
            "1".into(),
            name.to_string(),
        );
        for &n in &grid {
            let s: Vec<f64> = order[..n as usize]
                .iter()
                .filter(|&&i| t.ok[i] && v[i].is_finite())
                .map(|&i| v[i])
                .collect();
            if s.is_empty() {
                continue;
            }
            let (k, m) = (
                s.iter().filter(|x| **x < 0.0).count() as u64,
                s.len() as u64,
            );
            r.n.push(n);
            r.value.push(k as f64 / m as f64);
            // the two-sided interval, like the percentiles' (the recontact section quotes the
            // one-sided bound as well)
            let (lo, hi) = st::clopper_pearson(k, m, 0.95);
            r.lower.push(lo);
            r.upper.push(hi);
        }
        if !r.n.is_empty() {
            out.push(r);
        }
    }
    out
}
