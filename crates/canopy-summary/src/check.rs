//! Requirements on a campaign's summary: every matching column's worst value (or a percentile
//! of it) against a bound, or the probability of crossing the bound judged by its confidence
//! bound, plus "no run failed".
//!
//! ```yaml
//! requirements:
//!   - {column: "line.*.peak_n", max: 120000.0}                 # every run
//!   - {column: "recontact.lander.*.min_clearance_m", min: 0.0}
//!   - {column: "touchdown.lander.speed_mps", percentile: 99, max: 3.0}
//!   # P(clearance < 0) below 0.3 % at 95 % confidence (one-sided Clopper-Pearson)
//!   - {column: "recontact.*.min_clearance_m", min: 0.0, probability: 0.003, confidence: 0.95}
//! ```

use crate::columns;
use canopy_parquet::{TypedColumn, Values};
use canopy_stats::percentile;

/// One requirement.
#[derive(Clone, Debug, PartialEq)]
pub struct Requirement {
    /// Column name pattern (`*` matches any run of characters).
    pub column: String,
    /// Upper bound.
    pub max: Option<f64>,
    /// Lower bound.
    pub min: Option<f64>,
    /// Percentile (0-100) the bound applies to; None means every run.
    pub percentile: Option<f64>,
    /// A probability requirement: the probability of a run crossing the bound, bounded above
    /// at `confidence`, must not exceed this.
    pub probability: Option<Probability>,
}

/// The probability form of a requirement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Probability {
    /// Largest allowed probability of crossing the bound, 0-1.
    pub max: f64,
    /// Confidence of the one-sided Clopper-Pearson upper bound it is judged by, 0-1.
    pub confidence: f64,
}

/// The verdict on one column (or on the failed runs, or on a pattern that matched nothing).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Verdict {
    /// What was checked, in words.
    pub what: String,
    /// Whether it passed.
    pub pass: bool,
    /// Column checked (`status` for the failed-runs check, the pattern if nothing matched).
    pub column: String,
    /// Unit of the column.
    pub unit: String,
    /// The statistic compared: `max`, `min`, `pNN` or `failed runs`.
    pub statistic: String,
    /// Its value.
    pub value: f64,
    /// `<=` or `>=`.
    pub op: String,
    /// The bound.
    pub bound: f64,
    /// Distance from the bound on the safe side (negative: violated).
    pub margin: f64,
    /// Values compared.
    pub n: usize,
    /// The run with the worst value (None if no run had one).
    pub worst_run: Option<u64>,
}

/// A percentile as written in labels: `p99`, `p99.87`, `p0.13` (no float noise).
pub fn percentile_label(p: f64) -> String {
    let s = format!("{:.4}", p);
    format!("p{}", s.trim_end_matches('0').trim_end_matches('.'))
}

/// Reads requirements from a scenario's or dispersion file's `requirements` block.
pub fn parse(v: &serde_yaml::Value) -> Result<Vec<Requirement>, String> {
    let seq = v.as_sequence().ok_or("requirements: expected a list")?;
    let mut out = Vec::new();
    for (i, r) in seq.iter().enumerate() {
        let m = r
            .as_mapping()
            .ok_or(format!("requirements[{i}]: expected a mapping"))?;
        let mut req = Requirement {
            column: String::new(),
            max: None,
            min: None,
            percentile: None,
            probability: None,
        };
        let mut probability = None;
        let mut confidence = None;
        for (k, v) in m {
            let key = k.as_str().unwrap_or("");
            let num = || {
                v.as_f64()
                    .filter(|x| x.is_finite())
                    .ok_or(format!("requirements[{i}].{key}: expected a finite number"))
            };
            match key {
                "column" => {
                    req.column = v
                        .as_str()
                        .ok_or(format!("requirements[{i}].column: expected text"))?
                        .to_string()
                }
                "max" => req.max = Some(num()?),
                "min" => req.min = Some(num()?),
                "percentile" => {
                    let p = num()?;
                    if !(0.0..=100.0).contains(&p) {
                        return Err(format!(
                            "requirements[{i}].percentile: must be within 0-100, got {p}"
                        ));
                    }
                    req.percentile = Some(p);
                }
                "probability" | "confidence" => {
                    let x = num()?;
                    if !(x > 0.0 && x < 1.0) {
                        return Err(format!(
                            "requirements[{i}].{key}: must be between 0 and 1 (exclusive), got {x}"
                        ));
                    }
                    if key == "probability" {
                        probability = Some(x);
                    } else {
                        confidence = Some(x);
                    }
                }
                other => return Err(format!("requirements[{i}]: unknown field `{other}`")),
            }
        }
        if req.column.is_empty() || (req.max.is_none() && req.min.is_none()) {
            return Err(format!(
                "requirements[{i}]: needs `column` and `max` or `min`"
            ));
        }
        match (probability, confidence) {
            (Some(max), c) => {
                if req.percentile.is_some() {
                    return Err(format!(
                        "requirements[{i}]: `probability` and `percentile` are two ways to judge the same bound; give one"
                    ));
                }
                req.probability = Some(Probability {
                    max,
                    confidence: c.unwrap_or(0.95),
                });
            }
            (None, Some(_)) => {
                return Err(format!(
                    "requirements[{i}].confidence: needs `probability`"
                ));
            }
            (None, None) => {}
        }
        out.push(req);
    }
    Ok(out)
}

/// Glob match with `*` only.
pub fn matches(pattern: &str, name: &str) -> bool {
    let parts: Vec<&str> = pattern.split('*').collect();
    if parts.len() == 1 {
        return pattern == name;
    }
    let mut rest = name;
    for (i, p) in parts.iter().enumerate() {
        if i == 0 {
            match rest.strip_prefix(p) {
                Some(r) => rest = r,
                None => return false,
            }
        } else if i == parts.len() - 1 {
            return rest.ends_with(p);
        } else {
            match rest.find(p) {
                Some(j) => rest = &rest[j + p.len()..],
                None => return false,
            }
        }
    }
    true
}

/// Checks every requirement against a summary table: first that no run failed, then each
/// requirement on every column its pattern matches (a pattern matching none fails).
pub fn evaluate(reqs: &[Requirement], table: &[TypedColumn]) -> Vec<Verdict> {
    let ids: Vec<u64> = match table
        .iter()
        .find(|c| c.name == columns::RUN_ID)
        .map(|c| &c.values)
    {
        Some(Values::U64(v)) => v.clone(),
        _ => Vec::new(),
    };
    let failed: Vec<u64> = match table
        .iter()
        .find(|c| c.name == columns::STATUS)
        .map(|c| &c.values)
    {
        Some(Values::Text(v)) => v
            .iter()
            .zip(&ids)
            .filter(|(s, _)| s.as_deref() != Some(columns::STATUS_OK))
            .map(|(_, id)| *id)
            .collect(),
        _ => Vec::new(),
    };
    let names: Vec<&str> = table.iter().map(|c| c.name.as_str()).collect();
    evaluate_columns(reqs, &names, &ids, &failed, |name| {
        let c = table.iter().find(|c| c.name == name)?;
        match &c.values {
            Values::F64(v) => Some((c.unit.clone(), v.as_slice())),
            _ => None,
        }
    })
}

/// [`evaluate`] for a reader that fetches columns one at a time: `names` are every column
/// (of any type), `ids` the run ids in row order (empty if the table has none), `failed` the
/// failed runs' ids, and `column` gives a float column's unit and values by name (None for a
/// column of another type, which matches a pattern but is not judged). Only one matched
/// column is held at a time, so a 10^6-run table is judged without being held whole.
pub fn evaluate_columns<C: AsRef<[f64]>>(
    reqs: &[Requirement],
    names: &[&str],
    ids: &[u64],
    failed: &[u64],
    mut column: impl FnMut(&str) -> Option<(String, C)>,
) -> Vec<Verdict> {
    let verdict = |what: String,
                   column: &str,
                   unit: &str,
                   statistic: String,
                   value: f64,
                   is_max: bool,
                   bound: f64,
                   n: usize,
                   worst_run: Option<u64>| {
        let margin = if is_max { bound - value } else { value - bound };
        Verdict {
            what,
            pass: margin >= 0.0,
            column: column.to_string(),
            unit: unit.to_string(),
            statistic,
            value,
            op: if is_max { "<=" } else { ">=" }.into(),
            bound,
            margin,
            n,
            worst_run,
        }
    };
    let nf = failed.len() as f64;
    let mut out = vec![verdict(
        format!("runs failed: {} of {}", failed.len(), ids.len()),
        "status",
        "1",
        "failed runs".into(),
        nf,
        true,
        0.0,
        ids.len(),
        failed.first().copied(),
    )];
    for r in reqs {
        let cols: Vec<&str> = names
            .iter()
            .copied()
            .filter(|n| matches(&r.column, n))
            .collect();
        if cols.is_empty() {
            let bound = r.max.or(r.min).unwrap_or(f64::NAN);
            out.push(verdict(
                format!("{}: no such column", r.column),
                &r.column,
                "",
                "none".into(),
                f64::NAN,
                r.max.is_some(),
                bound,
                0,
                None,
            ));
            continue;
        }
        for name in cols {
            let Some((unit, v)) = column(name) else {
                continue;
            };
            let present: Vec<(f64, u64)> = v
                .as_ref()
                .iter()
                .zip(ids)
                .filter(|(x, _)| x.is_finite())
                .map(|(x, id)| (*x, *id))
                .collect();
            for (bound, is_max) in [(r.max, true), (r.min, false)] {
                let Some(b) = bound else { continue };
                if present.is_empty() {
                    out.push(verdict(
                        format!("{}: no values", name),
                        name,
                        &unit,
                        "none".into(),
                        f64::NAN,
                        is_max,
                        b,
                        0,
                        None,
                    ));
                    continue;
                }
                let worst = if is_max {
                    present
                        .iter()
                        .cloned()
                        .fold((f64::NEG_INFINITY, 0), |a, x| if x.0 > a.0 { x } else { a })
                } else {
                    present
                        .iter()
                        .cloned()
                        .fold((f64::INFINITY, 0), |a, x| if x.0 < a.0 { x } else { a })
                };
                if let Some(pr) = r.probability {
                    out.push(probability_verdict(name, &unit, &present, is_max, b, pr));
                    continue;
                }
                let (stat, label, words) = match r.percentile {
                    Some(p) => {
                        let mut s: Vec<f64> = present.iter().map(|x| x.0).collect();
                        s.sort_by(|a, b| a.total_cmp(b));
                        let q = if is_max { p } else { 100.0 - p };
                        let l = percentile_label(q);
                        (
                            percentile(&s, q),
                            l.clone(),
                            format!("{}th percentile", &l[1..]),
                        )
                    }
                    None if is_max => (worst.0, "max".to_string(), "max".to_string()),
                    None => (worst.0, "min".to_string(), "min".to_string()),
                };
                let op = if is_max { "<=" } else { ">=" };
                out.push(verdict(
                    format!(
                        "{} {words} {stat:.6} {} {op} {b} over {} runs",
                        name,
                        unit,
                        present.len()
                    ),
                    name,
                    &unit,
                    label,
                    stat,
                    is_max,
                    b,
                    present.len(),
                    Some(worst.1),
                ));
            }
        }
    }
    out
}

/// The verdict of a probability requirement on one column: the runs whose value crosses `bound`,
/// and the one-sided Clopper-Pearson upper bound on their probability against the allowed one.
fn probability_verdict(
    name: &str,
    unit: &str,
    present: &[(f64, u64)],
    is_max: bool,
    bound: f64,
    pr: Probability,
) -> Verdict {
    let crosses = |x: f64| if is_max { x > bound } else { x < bound };
    let k = present.iter().filter(|(x, _)| crosses(*x)).count();
    let n = present.len();
    let upper = canopy_stats::binomial_upper_bound(k as u64, n as u64, pr.confidence);
    let worst = present
        .iter()
        .copied()
        .reduce(|a, x| {
            let worse = if is_max { x.0 > a.0 } else { x.0 < a.0 };
            if worse { x } else { a }
        })
        .map(|x| x.1);
    let side = if is_max { "above" } else { "below" };
    let conf = pr.confidence * 100.0;
    let margin = pr.max - upper;
    Verdict {
        what: format!(
            "{name} {side} {bound} {unit} in {k} of {n} runs: P <= {upper:.2e} at {conf}% confidence, allowed {}",
            pr.max
        ),
        pass: margin >= 0.0,
        column: name.to_string(),
        unit: "1".to_string(),
        statistic: format!("P({} {bound})", if is_max { ">" } else { "<" }),
        value: upper,
        op: "<=".into(),
        bound: pr.max,
        margin,
        n,
        worst_run: worst,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glob() {
        assert!(matches("line.*.peak_n", "line.riser.peak_n"));
        assert!(!matches("line.*.peak_n", "line.riser.snatch_peak_n.x"));
        assert!(matches(
            "recontact.lander.*.min_clearance_m",
            "recontact.lander.backshell.min_clearance_m"
        ));
        assert!(!matches("a", "ab"));
    }

    #[test]
    fn max_and_percentile_verdicts() {
        let t = vec![
            TypedColumn {
                name: "run_id".into(),
                unit: "1".into(),
                values: Values::U64((0..100).collect()),
            },
            TypedColumn {
                name: "status".into(),
                unit: "".into(),
                values: Values::Text(vec![Some("ok".into()); 100]),
            },
            TypedColumn {
                name: "x_n".into(),
                unit: "N".into(),
                values: Values::F64((0..100).map(|i| i as f64).collect()),
            },
        ];
        let r = |max, p| Requirement {
            column: "x_n".into(),
            max: Some(max),
            min: None,
            percentile: p,
            probability: None,
        };
        let v = evaluate(
            &[
                r(99.0, None),
                r(98.0, None),
                r(90.0, Some(90.0)),
                r(88.5, Some(90.0)),
            ],
            &t,
        );
        assert!(v[0].pass, "no failed runs");
        assert!(v[1].pass && v[1].worst_run == Some(99));
        assert!(!v[2].pass);
        assert!(
            v[3].pass && (v[3].value - 89.0).abs() < 1e-12,
            "90th percentile of 0..99 by nearest rank is 89"
        );
        assert!(!v[4].pass);
    }

    #[test]
    fn probability_verdicts_bound_the_crossing_probability() {
        let n = 1000u64;
        let t = |bad: u64| {
            vec![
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
                TypedColumn {
                    name: "gap_m".into(),
                    unit: "m".into(),
                    values: Values::F64((0..n).map(|i| if i < bad { -1.0 } else { 1.0 }).collect()),
                },
            ]
        };
        let req = parse(&serde_yaml::from_str(
            "[{column: gap_m, min: 0.0, probability: 0.003, confidence: 0.95}]",
        ).unwrap())
        .unwrap();
        // 0 of 1000: the bound is 1 - 0.05^(1/1000) = 2.99e-3, inside 0.003
        let v = evaluate(&req, &t(0));
        assert!(v[1].pass, "{:?}", v[1]);
        assert!((v[1].value - (1.0 - 0.05f64.powf(1e-3))).abs() < 1e-9);
        // 1 of 1000 crosses: the bound rises to 4.7e-3 and fails, naming the worst run
        let v = evaluate(&req, &t(1));
        assert!(!v[1].pass && v[1].value > 4.6e-3 && v[1].value < 4.8e-3, "{:?}", v[1]);
        assert_eq!(v[1].worst_run, Some(0));
        assert!(v[1].what.contains("1 of 1000 runs"), "{}", v[1].what);
    }

    #[test]
    fn probability_needs_a_bound_and_excludes_percentile() {
        let bad = |y: &str| parse(&serde_yaml::from_str(y).unwrap()).unwrap_err();
        assert!(bad("[{column: a, min: 0, probability: 0.01, percentile: 99}]").contains("give one"));
        assert!(bad("[{column: a, min: 0, confidence: 0.9}]").contains("needs `probability`"));
        assert!(bad("[{column: a, min: 0, probability: 1.5}]").contains("between 0 and 1"));
    }
}
