//! A trade study's files: a figure per requirement and per headline quantity against the
//! first parameter (one line per value of the second), `index.html` and `summary.md` from one
//! document (the report's own renderers), `trade.json` and `trade.csv`.

use super::{Point, Trade, stem};
use crate::ReportError;
use crate::model::Figure;
use crate::render::{Block, html, markdown, num};
use canopy_plot::{Chart, Series, Style, write_chart};
use std::collections::BTreeSet;
use std::path::Path;

/// Writes the trade report into `dir` (created if missing): figures, `index.html`,
/// `summary.md`, `trade.json` and `trade.csv`.
pub fn write(trade: &mut Trade, dir: &Path) -> Result<(), ReportError> {
    let io = |path: &Path, e: std::io::Error| ReportError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let figures = dir.join("figures");
    std::fs::create_dir_all(&figures).map_err(|e| io(&figures, e))?;
    trade.figures = draw(trade, &figures)?;
    let doc = document(trade);
    let page = html(&doc, &figures).map_err(|e| io(&figures, e))?;
    let json =
        serde_json::to_string_pretty(trade).map_err(|e| io(dir, std::io::Error::other(e)))?;
    for (name, text) in [
        ("index.html", page),
        ("summary.md", markdown(&doc)),
        ("trade.json", json + "\n"),
        ("trade.csv", csv(trade)),
    ] {
        let p = dir.join(name);
        std::fs::write(&p, text).map_err(|e| io(&p, e))?;
    }
    Ok(())
}

/// Requirement keys and headline (quantity, label, unit), in first-seen order.
fn keys(t: &Trade) -> (Vec<String>, Vec<(String, String, String)>) {
    let mut reqs: Vec<String> = Vec::new();
    let mut heads: Vec<(String, String, String)> = Vec::new();
    for p in &t.points {
        for r in &p.requirements {
            if !reqs.contains(&r.key) {
                reqs.push(r.key.clone());
            }
        }
        for h in &p.headlines {
            if !heads.iter().any(|(q, _, _)| *q == h.quantity) {
                heads.push((h.quantity.clone(), h.label.clone(), h.unit.clone()));
            }
        }
    }
    (reqs, heads)
}

/// The x of each point (the first parameter's value, or its index when not a number) and the
/// axis label.
fn abscissa(t: &Trade) -> (Vec<f64>, String) {
    let p = &t.parameters[0];
    match p.numeric() {
        Some(v) => (
            t.points.iter().map(|pt| v[pt.index[0]]).collect(),
            p.path.clone(),
        ),
        None => (
            t.points.iter().map(|pt| pt.index[0] as f64).collect(),
            format!("{} (index into {})", p.path, p.values.join(", ")),
        ),
    }
}

/// The points grouped by the second parameter's value (one group when there is one parameter),
/// with the group's legend prefix.
fn groups(t: &Trade) -> Vec<(String, Vec<usize>)> {
    match t.parameters.get(1) {
        None => vec![(String::new(), (0..t.points.len()).collect())],
        Some(p2) => p2
            .values
            .iter()
            .enumerate()
            .map(|(j, v)| {
                let members = (0..t.points.len())
                    .filter(|&i| t.points[i].index[1] == j)
                    .collect();
                (format!("{} = {v}: ", p2.path), members)
            })
            .collect(),
    }
}

fn draw(t: &Trade, dir: &Path) -> Result<Vec<Figure>, ReportError> {
    let (reqs, heads) = keys(t);
    let (x, x_label) = abscissa(t);
    let groups = groups(t);
    let mut figures = Vec::new();
    let pick = |members: &[usize], f: &dyn Fn(&Point) -> f64| -> (Vec<f64>, Vec<f64>) {
        members.iter().map(|&i| (x[i], f(&t.points[i]))).unzip()
    };
    for key in &reqs {
        let mut series = Vec::new();
        for (g, (prefix, members)) in groups.iter().enumerate() {
            let risk = |p: &Point, w: usize| {
                p.requirements
                    .iter()
                    .find(|r| &r.key == key)
                    .map_or(f64::NAN, |r| match w {
                        0 => r.probability,
                        1 => r.ci95[0],
                        _ => r.ci95[1],
                    })
            };
            let (xs, ys) = pick(members, &|p| risk(p, 0));
            series
                .push(Series::line(&format!("{prefix}failure probability"), xs, ys).with_color(g));
            for (w, name) in [(1, "95 % CI lower"), (2, "95 % CI upper")] {
                let (xs, ys) = pick(members, &|p| risk(p, w));
                series.push(
                    Series::styled(&format!("{prefix}{name}"), xs, ys, Style::Points).with_color(g),
                );
            }
        }
        let s = stem("requirement", key);
        let chart = Chart {
            title: format!("P(run violates {key})"),
            x_label: x_label.clone(),
            y_label: "failure probability (Clopper-Pearson 95 %)".into(),
            series,
            ..Default::default()
        };
        write_chart(&chart, dir, &s)?;
        figures.push(Figure {
            stem: s,
            section: "requirements".into(),
            caption: format!("Probability that a run violates `{key}`, with its two-sided 95 % Clopper-Pearson interval, against `{x_label}`."),
        });
    }
    for (quantity, label, unit) in &heads {
        let stats: BTreeSet<String> = t
            .points
            .iter()
            .flat_map(|p| {
                p.headlines
                    .iter()
                    .filter(|h| &h.quantity == quantity)
                    .map(|h| h.statistic.clone())
            })
            .collect();
        let mut series = Vec::new();
        let mut colour = 0;
        for (prefix, members) in &groups {
            for st in &stats {
                let value = |p: &Point| {
                    p.headlines
                        .iter()
                        .find(|h| &h.quantity == quantity && &h.statistic == st)
                        .map_or(f64::NAN, |h| h.value)
                };
                let (xs, ys) = pick(members, &value);
                series.push(Series::line(&format!("{prefix}{st}"), xs, ys).with_color(colour));
                colour += 1;
            }
        }
        let s = stem("headline", quantity);
        let chart = Chart {
            title: label.clone(),
            x_label: x_label.clone(),
            y_label: format!("{label} ({unit})"),
            series,
            ..Default::default()
        };
        write_chart(&chart, dir, &s)?;
        figures.push(Figure {
            stem: s,
            section: "headlines".into(),
            caption: format!("{label} (`{quantity}`, {unit}) against `{x_label}`."),
        });
    }
    Ok(figures)
}

/// A probability with its interval: `0.012 [0.004, 0.03]`.
fn risk_cell(p: &Point, key: &str) -> String {
    match p.requirements.iter().find(|r| r.key == key) {
        None => "n/a".into(),
        Some(r) => format!(
            "{}{} [{}, {}] ({} of {})",
            if r.pass { "" } else { "FAIL " },
            num(r.probability),
            num(r.ci95[0]),
            num(r.ci95[1]),
            r.failures,
            r.n
        ),
    }
}

fn document(t: &Trade) -> Vec<Block> {
    let (reqs, heads) = keys(t);
    let names: Vec<String> = t
        .parameters
        .iter()
        .map(|p| format!("`{}`", p.path))
        .collect();
    let mut doc = vec![
        Block::Heading(1, format!("Trade study: {}", t.scenario), "top".into()),
        Block::Para(format!(
            "{} against {}: {} points of {} runs each, seed {} at every point (common random numbers: run k draws the same dispersions at every point). Scenario `{}`, dispersions `{}`{}.",
            t.scenario,
            names.join(" and "),
            t.points.len(),
            t.runs,
            t.seed,
            t.scenario_file,
            t.dispersions_file.as_deref().unwrap_or("none"),
            if t.common_overrides.is_empty() {
                String::new()
            } else {
                format!(
                    ", at every point {}",
                    t.common_overrides
                        .iter()
                        .map(|o| format!("`--set {o}`"))
                        .collect::<Vec<_>>()
                        .join(" ")
                )
            }
        )),
        Block::Para(format!(
            "Each point is an ordinary campaign in its directory `{}/POINT`: `{} check`, `{} report` and `{} replay {}/POINT --run K` work on it. Written {}.",
            t.sweep_dir, t.command, t.command, t.command, t.sweep_dir, t.generated_utc
        )),
        Block::Heading(2, "Points".into(), "points".into()),
    ];
    let mut head: Vec<String> = vec!["point".into()];
    head.extend(names.iter().cloned());
    head.extend(["runs".into(), "failed".into(), "requirements".into()]);
    let rows = t
        .points
        .iter()
        .map(|p| {
            let mut r = vec![format!("`{}`", p.dir)];
            r.extend(p.values.iter().map(|v| format!("`{v}`")));
            let failing = p.requirements.iter().filter(|r| !r.pass).count();
            r.extend([
                p.runs.to_string(),
                p.failed.to_string(),
                if failing == 0 {
                    format!("all {} pass", p.requirements.len())
                } else {
                    format!("FAIL: {failing} of {}", p.requirements.len())
                },
            ]);
            r
        })
        .collect();
    doc.push(Block::Table(head.clone(), rows));
    doc.push(Block::Heading(
        2,
        "Requirements".into(),
        "requirements".into(),
    ));
    doc.push(Block::Para("The probability that a run lies beyond each requirement's bound, with its two-sided 95 % Clopper-Pearson interval and the count; FAIL where the requirement itself fails at that point (for a percentile requirement, when the probability exceeds 1 - p/100).".into()));
    let mut rh = vec!["requirement".to_string()];
    rh.extend(t.points.iter().map(|p| format!("`{}`", p.dir)));
    let rows = reqs
        .iter()
        .map(|k| {
            let mut r = vec![format!("`{k}`")];
            r.extend(t.points.iter().map(|p| risk_cell(p, k)));
            r
        })
        .collect();
    doc.push(Block::Table(rh.clone(), rows));
    push_figures(&mut doc, t, "requirements");
    doc.push(Block::Heading(
        2,
        "Headline statistics".into(),
        "headlines".into(),
    ));
    let rows = heads
        .iter()
        .flat_map(|(q, _, unit)| {
            let stats: BTreeSet<&str> = t
                .points
                .iter()
                .flat_map(|p| {
                    p.headlines
                        .iter()
                        .filter(|h| &h.quantity == q)
                        .map(|h| h.statistic.as_str())
                })
                .collect();
            stats.into_iter().map(move |st| {
                let mut r = vec![format!("`{q}` {st} ({unit})")];
                r.extend(t.points.iter().map(|p| {
                    p.headlines
                        .iter()
                        .find(|h| &h.quantity == q && h.statistic == st)
                        .map_or("n/a".into(), |h| match h.ci95 {
                            Some(c) => format!("{} [{}, {}]", num(h.value), num(c[0]), num(c[1])),
                            None => num(h.value),
                        })
                }));
                r
            })
        })
        .collect();
    rh[0] = "statistic".into();
    doc.push(Block::Table(rh, rows));
    push_figures(&mut doc, t, "headlines");
    doc
}

fn push_figures(doc: &mut Vec<Block>, t: &Trade, section: &str) {
    for f in t.figures.iter().filter(|f| f.section == section) {
        doc.push(Block::Figure(f.stem.clone(), f.caption.clone()));
    }
}

/// One CSV field, quoted when it must be.
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// One row per point: its directory, parameter values, counts, each requirement's failures,
/// probability and interval, and each headline statistic.
fn csv(t: &Trade) -> String {
    let (reqs, heads) = keys(t);
    let mut head: Vec<String> = vec!["point".into()];
    head.extend(t.parameters.iter().map(|p| p.path.clone()));
    head.extend(["runs".into(), "ok".into(), "failed".into()]);
    for k in &reqs {
        for s in [
            "pass",
            "failures",
            "n",
            "probability",
            "ci95_lower",
            "ci95_upper",
        ] {
            head.push(format!("{k} | {s}"));
        }
    }
    let mut stats: Vec<(String, String)> = Vec::new();
    for (q, _, _) in &heads {
        for p in &t.points {
            for h in p.headlines.iter().filter(|h| &h.quantity == q) {
                if !stats.contains(&(q.clone(), h.statistic.clone())) {
                    stats.push((q.clone(), h.statistic.clone()));
                }
            }
        }
    }
    head.extend(stats.iter().map(|(q, s)| format!("{q} | {s}")));
    let mut out = head.iter().map(|h| field(h)).collect::<Vec<_>>().join(",") + "\n";
    for p in &t.points {
        let mut r: Vec<String> = vec![p.dir.clone()];
        r.extend(p.values.iter().cloned());
        r.extend([p.runs.to_string(), p.ok.to_string(), p.failed.to_string()]);
        for k in &reqs {
            match p.requirements.iter().find(|r| &r.key == k) {
                Some(x) => r.extend([
                    x.pass.to_string(),
                    x.failures.to_string(),
                    x.n.to_string(),
                    x.probability.to_string(),
                    x.ci95[0].to_string(),
                    x.ci95[1].to_string(),
                ]),
                None => r.extend(std::iter::repeat_n(String::new(), 6)),
            }
        }
        for (q, s) in &stats {
            r.push(
                p.headlines
                    .iter()
                    .find(|h| &h.quantity == q && &h.statistic == s)
                    .map_or(String::new(), |h| h.value.to_string()),
            );
        }
        out += &(r.iter().map(|c| field(c)).collect::<Vec<_>>().join(",") + "\n");
    }
    out
}
