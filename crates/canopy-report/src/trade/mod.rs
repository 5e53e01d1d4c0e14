//! Trade studies: one campaign per value of one or two swept parameters, compared.
//!
//! [`point`] reduces one point's campaign to what a trade compares: for every requirement
//! verdict (as `canopy check` judges it) the probability that a run lies beyond its bound, with
//! its two-sided 95 % Clopper-Pearson interval, and the report's headline statistics (recontact
//! probability and clearance per pair, peak load per line, deployment Mach, dynamic pressure and
//! altitude, touchdown speed and miss), taken from [`crate::build`] so that a trade shows
//! exactly the numbers each point's own report would. [`write`] draws one figure per
//! requirement and per headline quantity against the first parameter (one line per value of
//! the second), and writes `index.html`, `trade.json` and `trade.csv`.

mod render;

use crate::model::Report;
use crate::{Input, ReportError};
use canopy_parquet::Values;
use canopy_stats::{binomial_upper_bound, clopper_pearson};
use serde::Serialize;

pub use render::write;

/// One swept parameter.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Parameter {
    /// The path it sets (`dispersions.` first for the dispersion file).
    pub path: String,
    /// Its values, as canonical text (JSON).
    pub values: Vec<String>,
}

impl Parameter {
    /// The values as numbers, when every one is a number.
    pub fn numeric(&self) -> Option<Vec<f64>> {
        self.values.iter().map(|v| v.parse::<f64>().ok()).collect()
    }
}

/// A whole trade study.
#[derive(Clone, Debug, Serialize)]
pub struct Trade {
    /// Scenario name.
    pub scenario: String,
    /// Scenario file.
    pub scenario_file: String,
    /// Dispersion file.
    pub dispersions_file: Option<String>,
    /// Campaign seed, common to every point.
    pub seed: u64,
    /// Runs per point.
    pub runs: u64,
    /// Overrides applied at every point, besides the swept ones.
    pub common_overrides: Vec<String>,
    /// The swept parameters (one or two).
    pub parameters: Vec<Parameter>,
    /// Every point, the first parameter varying slowest.
    pub points: Vec<Point>,
    /// The sweep directory as named, for the replay commands.
    pub sweep_dir: String,
    /// How to invoke canopy in printed commands.
    pub command: String,
    /// When the trade report was written.
    pub generated_utc: String,
    /// Figures, in the order shown (filled by [`write`]).
    pub figures: Vec<crate::model::Figure>,
}

/// One point of the sweep: its campaign reduced.
#[derive(Clone, Debug, Serialize)]
pub struct Point {
    /// Its campaign directory, relative to the sweep directory.
    pub dir: String,
    /// Index of each parameter's value.
    pub index: Vec<usize>,
    /// Each parameter's value (canonical text).
    pub values: Vec<String>,
    /// Runs in the campaign.
    pub runs: u64,
    /// Runs that finished.
    pub ok: u64,
    /// Runs that failed (each a row with its reason).
    pub failed: u64,
    /// Every requirement verdict, with its failure probability.
    pub requirements: Vec<Risk>,
    /// The headline statistics.
    pub headlines: Vec<Headline>,
}

impl Point {
    /// Whether every requirement passes.
    pub fn pass(&self) -> bool {
        self.requirements.iter().all(|r| r.pass)
    }
}

/// One requirement verdict at one point, and how likely a run is to violate it.
#[derive(Clone, Debug, Serialize)]
pub struct Risk {
    /// What is judged (`line.riser.peak_n max <= 12000`, `runs failed == 0`), the same at
    /// every point for the same requirement.
    pub key: String,
    /// The verdict's column (`status` for the failed runs).
    pub column: String,
    /// The statistic the requirement bounds (`max`, `p99`, `failed runs`).
    pub statistic: String,
    /// `<=` or `>=`.
    pub op: String,
    /// The bound.
    pub bound: f64,
    /// The statistic's value at this point.
    pub value: f64,
    /// Whether the requirement holds at this point.
    pub pass: bool,
    /// Runs beyond the bound (for the failed-runs check: failed runs).
    pub failures: u64,
    /// Runs judged.
    pub n: u64,
    /// failures / n (NaN when no run is judged).
    pub probability: f64,
    /// Two-sided 95 % Clopper-Pearson interval of the probability.
    pub ci95: [f64; 2],
    /// One-sided 95 % upper bound.
    pub upper95: f64,
    /// The worst run, for replay.
    pub worst_run: Option<u64>,
}

/// One headline statistic at one point.
#[derive(Clone, Debug, Serialize)]
pub struct Headline {
    /// The quantity (`line.riser.peak_n`, `recontact.a.b.probability`), one figure each.
    pub quantity: String,
    /// What it is, in words.
    pub label: String,
    /// The statistic (`p50`, `p99`, `max`, `fraction`).
    pub statistic: String,
    /// Unit.
    pub unit: String,
    /// Its value.
    pub value: f64,
    /// A 95 % interval, for probabilities (Clopper-Pearson).
    pub ci95: Option<[f64; 2]>,
}

/// A point's campaign reduced: `input` is the point's report input (its table, the
/// requirements and settings of its overridden scenario), `dir` its directory name, `index` and
/// `values` its place in the grid.
pub fn point(
    input: &Input,
    dir: &str,
    index: Vec<usize>,
    values: Vec<String>,
) -> Result<Point, ReportError> {
    let report = crate::build(input)?;
    let requirements = risks(input, &report)?;
    Ok(Point {
        dir: dir.to_string(),
        index,
        values,
        runs: report.header.runs_covered,
        ok: report.header.counts.ok,
        failed: report.header.counts.failed,
        requirements,
        headlines: headlines(&report),
    })
}

/// Every verdict of `report` with the runs beyond its bound counted in `input`'s table.
fn risks(input: &Input, report: &Report) -> Result<Vec<Risk>, ReportError> {
    let mut out = Vec::new();
    // a scenario without requirements is still judged on its failed runs, as `canopy check` does
    let failed_only;
    let verdicts = if report.requirements.is_empty() {
        let (failed, runs) = (report.header.counts.failed, report.header.runs_covered);
        failed_only = [canopy_summary::Verdict {
            what: format!("runs failed: {failed} of {runs}"),
            pass: failed == 0,
            column: canopy_summary::columns::STATUS.into(),
            unit: "1".into(),
            statistic: "failed runs".into(),
            value: failed as f64,
            op: "<=".into(),
            bound: 0.0,
            margin: -(failed as f64),
            n: runs as usize,
            worst_run: report.failed_runs.first().map(|f| f.run_id),
        }];
        &failed_only[..]
    } else {
        &report.requirements[..]
    };
    for v in verdicts {
        let (failures, n) = if v.column == canopy_summary::columns::STATUS {
            (report.header.counts.failed, report.header.runs_covered)
        } else if v.n == 0 {
            (0, 0)
        } else {
            let values = match input.table.read(&v.column)? {
                Some(Values::F64(x)) => x,
                _ => Vec::new(),
            };
            let (above, bound) = run_bound(v);
            let beyond = |x: &f64| if above { *x > bound } else { *x < bound };
            let finite = values.iter().filter(|x| x.is_finite());
            let n = finite.clone().count() as u64;
            (finite.filter(|x| beyond(x)).count() as u64, n)
        };
        let (lo, hi) = if n > 0 {
            clopper_pearson(failures, n, 0.95)
        } else {
            (f64::NAN, f64::NAN)
        };
        let key = if v.column == canopy_summary::columns::STATUS {
            "runs failed == 0".to_string()
        } else {
            format!("{} {} {} {}", v.column, v.statistic, v.op, v.bound)
        };
        out.push(Risk {
            key,
            column: v.column.clone(),
            statistic: v.statistic.clone(),
            op: v.op.clone(),
            bound: v.bound,
            value: v.value,
            pass: v.pass,
            failures,
            n,
            probability: if n > 0 {
                failures as f64 / n as f64
            } else {
                f64::NAN
            },
            ci95: [lo, hi],
            upper95: if n > 0 {
                binomial_upper_bound(failures, n, 0.95)
            } else {
                f64::NAN
            },
            worst_run: v.worst_run,
        });
    }
    Ok(out)
}

/// The bound a verdict judges each run against, and whether a run beyond it lies above it: a
/// probability requirement's verdict bounds the probability and names the column's bound in its
/// statistic (`P(> 222000)`, `P(< 0)`); the others bound the column itself.
fn run_bound(v: &canopy_summary::Verdict) -> (bool, f64) {
    let named = v
        .statistic
        .strip_prefix("P(")
        .and_then(|r| r.strip_suffix(')'));
    if let Some(r) = named {
        let (above, b) = match (r.strip_prefix("> "), r.strip_prefix("< ")) {
            (Some(b), _) => (true, b),
            (_, Some(b)) => (false, b),
            _ => (true, ""),
        };
        if let Ok(b) = b.parse::<f64>() {
            return (above, b);
        }
    }
    (v.op == "<=", v.bound)
}

/// The report's headline statistics, flattened.
fn headlines(r: &Report) -> Vec<Headline> {
    let mut out = Vec::new();
    let stat = |out: &mut Vec<Headline>,
                quantity: String,
                label: String,
                unit: &str,
                s: &canopy_stats::Summary,
                which: &[&str]| {
        for w in which {
            let value = match *w {
                "min" => s.min,
                "p1" => s.p1,
                "p50" => s.p50,
                "p99" => s.p99,
                _ => s.max,
            };
            out.push(Headline {
                quantity: quantity.clone(),
                label: label.clone(),
                statistic: w.to_string(),
                unit: unit.to_string(),
                value,
                ci95: None,
            });
        }
    };
    for l in &r.loads {
        stat(
            &mut out,
            format!("line.{}.peak_n", l.line),
            format!("{} peak load", l.line),
            "N",
            &l.peak_n,
            &["p50", "p99", "max"],
        );
    }
    for p in &r.recontact {
        let base = format!("recontact.{}.{}", p.a, p.b);
        stat(
            &mut out,
            format!("{base}.min_clearance_m"),
            format!("{} / {} minimum clearance", p.a, p.b),
            "m",
            &p.clearance_m,
            &["min", "p1", "p50"],
        );
    }
    for d in &r.deploys {
        let b = &d.body;
        stat(
            &mut out,
            format!("deploy.{b}.mach"),
            format!("{b} deploy Mach"),
            "1",
            &d.mach,
            &["p1", "p50", "p99"],
        );
        stat(
            &mut out,
            format!("deploy.{b}.dynamic_pressure_pa"),
            format!("{b} deploy dynamic pressure"),
            "Pa",
            &d.dynamic_pressure_pa,
            &["p1", "p50", "p99"],
        );
        stat(
            &mut out,
            format!("deploy.{b}.altitude_m"),
            format!("{b} deploy altitude"),
            "m",
            &d.altitude_m,
            &["p1", "p50", "p99"],
        );
    }
    for t in &r.touchdown {
        stat(
            &mut out,
            format!("touchdown.{}.speed_mps", t.body),
            format!("{} touchdown speed", t.body),
            "m/s",
            &t.speed_mps,
            &["p50", "p99", "max"],
        );
        if let Some(g) = &t.target {
            for (s, v) in [
                ("p50", g.median_miss_m),
                ("p90", g.p90_miss_m),
                ("p99", g.p99_miss_m),
            ] {
                out.push(Headline {
                    quantity: format!("touchdown.{}.miss_m", t.body),
                    label: format!("{} miss distance from the target", t.body),
                    statistic: s.into(),
                    unit: "m".into(),
                    value: v,
                    ci95: None,
                });
            }
        }
    }
    for p in &r.recontact {
        out.push(Headline {
            quantity: format!("recontact.{}.{}.probability", p.a, p.b),
            label: format!("{} / {} recontact probability", p.a, p.b),
            statistic: "fraction".into(),
            unit: "1".into(),
            value: p.fraction,
            ci95: Some(p.ci95),
        });
    }
    out
}

/// The directory name of a point: `p<i>` (one parameter) or `p<i>-<j>` (two), each index
/// zero-padded to the width of its parameter's largest, so that names sort in grid order.
pub fn point_dir(index: &[usize], counts: &[usize]) -> String {
    let parts: Vec<String> = index
        .iter()
        .zip(counts)
        .map(|(i, n)| {
            let w = n.saturating_sub(1).to_string().len();
            format!("{i:0w$}")
        })
        .collect();
    format!("p{}", parts.join("-"))
}

/// A file stem for a quantity or requirement key.
pub(crate) fn stem(prefix: &str, key: &str) -> String {
    let s: String = key
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' || c == '_' {
                c
            } else {
                '-'
            }
        })
        .collect();
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        if !(c == '-' && out.ends_with('-')) {
            out.push(c);
        }
    }
    format!("{prefix}-{}", out.trim_matches('-'))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_probability_requirement_counts_runs_beyond_its_column_bound() {
        use canopy_parquet::TypedColumn;
        let n = 40u64;
        let table = vec![
            TypedColumn {
                name: "run_id".into(),
                unit: "1".into(),
                values: Values::U64((0..n).collect()),
            },
            TypedColumn {
                name: "status".into(),
                unit: "".into(),
                values: Values::Text(vec![Some("ok".into()); n as usize]),
            },
            // three runs below zero
            TypedColumn {
                name: "clear_m".into(),
                unit: "m".into(),
                values: Values::F64((0..n).map(|i| i as f64 - 3.0).collect()),
            },
        ];
        let yaml: serde_yaml::Value = serde_yaml::from_str(
            "- {column: clear_m, min: 0.0, probability: 0.2, confidence: 0.95}\n- {column: clear_m, max: 30.0}",
        )
        .unwrap();
        let input = Input {
            table: (&table).into(),
            metadata: &[],
            parts: 1,
            campaign_dir: "d".into(),
            command: "canopy".into(),
            requirements: canopy_summary::check::parse(&yaml).unwrap(),
            settings: Default::default(),
            notes: Vec::new(),
            finished_utc: None,
            generated_utc: String::new(),
            report_version: String::new(),
            subset: None,
        };
        let p = point(&input, "p0", vec![0], vec!["1".into()]).unwrap();
        let risk = |c: &str, st: &str| {
            p.requirements
                .iter()
                .find(|r| r.column == c && r.statistic.starts_with(st))
                .unwrap()
        };
        let prob = risk("clear_m", "P(");
        assert_eq!((prob.failures, prob.n), (3, n));
        assert_eq!(prob.ci95, {
            let (a, b) = clopper_pearson(3, n, 0.95);
            [a, b]
        });
        assert!(prob.pass, "upper bound {} <= 0.2", prob.upper95);
        let max = risk("clear_m", "max");
        assert_eq!((max.failures, max.pass), (6, false), "34..36 above 30");
        assert_eq!(p.requirements[0].key, "runs failed == 0");
    }

    #[test]
    fn point_directories_sort_in_grid_order() {
        assert_eq!(point_dir(&[3], &[5]), "p3");
        assert_eq!(point_dir(&[3], &[12]), "p03");
        assert_eq!(point_dir(&[0, 7], &[2, 11]), "p0-07");
    }
}
