//! The report's figures, each written as PNG and SVG under `figures/`.

use crate::analyse::{Limits, Table, ellipse_levels, primary_body};
use crate::model::{Figure, Report};
use crate::{Input, ReportError};
use canopy_plot::{Chart, Label, Series, Style, write_chart};
use canopy_stats as st;
use std::path::Path;

/// Bars shown in a sensitivity chart.
const TOP_INPUTS: usize = 10;
/// Points drawn in one scatter at most: beyond it every k-th run is drawn (statistics and
/// ellipses always use every run), so a 10^6-run figure stays a few hundred kilobytes.
const MAX_POINTS: usize = 20_000;

/// Every k-th element, k chosen so at most `max` remain.
fn thin<T: Copy>(v: &[T], max: usize) -> (Vec<T>, usize) {
    let k = v.len().div_ceil(max).max(1);
    (v.iter().step_by(k).copied().collect(), k)
}

/// A scatter of runs labelled with how many there are and how many are drawn.
fn scatter(label: &str, x: &[f64], y: &[f64]) -> Series {
    let pts: Vec<(f64, f64)> = x.iter().copied().zip(y.iter().copied()).collect();
    let (drawn, k) = thin(&pts, MAX_POINTS);
    let label = if k > 1 {
        format!("{label} ({} runs, 1 in {k} drawn)", pts.len())
    } else {
        format!("{label} ({} runs)", pts.len())
    };
    let (x, y) = drawn.into_iter().unzip();
    Series::points(&label, x, y)
}

struct Writer<'a> {
    dir: &'a Path,
    figures: Vec<Figure>,
}

impl Writer<'_> {
    fn put(
        &mut self,
        chart: &Chart,
        stem: &str,
        section: &str,
        caption: String,
    ) -> Result<(), ReportError> {
        let base = stem
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                    c
                } else {
                    '-'
                }
            })
            .collect::<String>();
        // names that differ only in characters a file name cannot keep (or in where their
        // dashes fall) must not overwrite each other's figures
        let mut stem = base.clone();
        let mut k = 1;
        while self.figures.iter().any(|f| f.stem == stem) {
            k += 1;
            stem = format!("{base}-{k}");
        }
        write_chart(chart, self.dir, &stem)?;
        self.figures.push(Figure {
            stem,
            section: section.into(),
            caption,
        });
        Ok(())
    }
}

fn histogram_series(label: &str, values: &[f64], scale: f64) -> Series {
    let h = st::histogram(values);
    let w = (h.edges[1] - h.edges[0]) * scale;
    let x = h.edges[..h.counts.len()]
        .iter()
        .map(|e| e * scale)
        .collect();
    Series::styled(
        label,
        x,
        h.counts.iter().map(|c| *c as f64).collect(),
        Style::Bars { width: w },
    )
}

fn vertical(label: &str, x: f64, y0: f64, y1: f64) -> Series {
    Series::line(label, vec![x, x], vec![y0, y1])
}

fn max_count(values: &[f64]) -> f64 {
    st::histogram(values)
        .counts
        .iter()
        .copied()
        .max()
        .unwrap_or(1) as f64
}

/// A recontact pair gets figures when some run brought it closer than this, m.
pub(crate) const FIGURE_CLEARANCE_M: f64 = 50.0;

/// Draws every figure into `dir` and lists them in `report.figures`, from the rows `keep`
/// selects (all if None). The columns are fetched again, one figure's at a time: the
/// statistics kept none of them.
pub(crate) fn draw(
    report: &mut Report,
    input: &Input,
    keep: Option<Vec<bool>>,
    dir: &Path,
) -> Result<(), ReportError> {
    let t = Table::new(input, keep, Limits::default());
    let mut w = Writer {
        dir,
        figures: Vec::new(),
    };
    let n_ok = report.header.counts.ok;

    for p in &report.recontact {
        let v = t.finite(&p.column);
        // figures for the pairs that recontacted or came within FIGURE_CLEARANCE_M in some run;
        // the table lists every pair, and dozens of pairs kilometres apart would bury these
        if v.is_empty() || !(p.clearance_m.min < FIGURE_CLEARANCE_M) {
            continue;
        }
        let stem = format!("recontact-{}-{}", p.a, p.b);
        let top = max_count(&v);
        let chart = Chart {
            title: format!("Minimum clearance, {} / {} ({} runs)", p.a, p.b, v.len()),
            x_label: "minimum clearance (m)".into(),
            y_label: "runs per bin".into(),
            series: vec![
                histogram_series("runs", &v, 1.0),
                vertical("contact (0 m)", 0.0, 0.0, top),
            ],
            ..Default::default()
        };
        w.put(
            &chart,
            &format!("{stem}-hist"),
            "recontact",
            format!(
                "Histogram of the minimum clearance between {} and {}; {}.",
                p.a, p.b, p.statement
            ),
        )?;
        let (x, f) = st::ecdf(&v);
        // the staircase has two points a run; a few thousand steps draw it exactly enough
        let (x, _) = thin(&x, 2 * MAX_POINTS / 5);
        let (f, _) = thin(&f, 2 * MAX_POINTS / 5);
        let chart = Chart {
            title: format!("Minimum clearance, {} / {}: empirical CDF", p.a, p.b),
            x_label: "minimum clearance (m)".into(),
            y_label: "fraction of runs at or below".into(),
            series: vec![
                Series::line("empirical CDF", x, f),
                vertical("contact (0 m)", 0.0, 0.0, 1.0),
            ],
            y_range: Some((0.0, 1.02)),
            ..Default::default()
        };
        w.put(
            &chart,
            &format!("{stem}-cdf"),
            "recontact",
            format!(
                "Empirical CDF of the minimum clearance between {} and {}.",
                p.a, p.b
            ),
        )?;
        let time_col = format!("recontact.{}.{}.time_s", p.a, p.b);
        let pts = t.pairs(&time_col, &p.column);
        let chart = Chart {
            title: format!("Closest approach, {} / {}", p.a, p.b),
            x_label: "time of closest approach (s)".into(),
            y_label: "minimum clearance (m)".into(),
            series: vec![scatter(
                "runs",
                &pts.iter().map(|p| p.1).collect::<Vec<_>>(),
                &pts.iter().map(|p| p.2).collect::<Vec<_>>(),
            )],
            ..Default::default()
        };
        w.put(
            &chart,
            &format!("{stem}-time"),
            "recontact",
            format!(
                "Minimum clearance against the time it occurred, {} / {}.",
                p.a, p.b
            ),
        )?;
    }

    for l in &report.loads {
        let sn = t.finite(&format!("line.{}.snatch_peak_n", l.line));
        let op = t.finite(&format!("line.{}.opening_peak_n", l.line));
        if sn.is_empty() && op.is_empty() {
            continue;
        }
        let top = max_count(&sn).max(max_count(&op));
        let mut series = vec![
            histogram_series("snatch peak", &sn, 1e-3),
            histogram_series("opening peak", &op, 1e-3),
        ];
        // the x axis spans the data and every limit, with a margin, so a limit beyond the data
        // is drawn inside the plot rather than on its edge
        let (mut lo, mut hi) = sn
            .iter()
            .chain(&op)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v * 1e-3), b.max(v * 1e-3))
            });
        let mut labels = Vec::new();
        for m in l
            .margins
            .iter()
            .filter(|m| m.op == "<=" && m.column.ends_with("peak_n"))
        {
            let x = m.bound * 1e-3;
            let what = m.column.rsplit('.').next().unwrap_or("");
            series.push(vertical(&format!("limit {x} kN ({what})"), x, 0.0, top).with_color(1));
            // at mid-height: the legend may take a top corner
            labels.push(Label {
                x,
                y: 0.55 * top,
                text: format!("limit {x} kN"),
                left_of: true,
                color: Some(1),
            });
            (lo, hi) = (lo.min(x), hi.max(x));
        }
        // (each histogram spans its data exactly, so the data's extremes bound the bars)
        let pad = 0.06 * (hi - lo).max(1e-9);
        let x_range = (lo.is_finite() && hi.is_finite()).then_some((lo - pad, hi + pad));
        let chart = Chart {
            title: format!(
                "{}: snatch and opening peak loads ({} runs)",
                l.line, l.peak_n.n
            ),
            x_label: "peak tension (kN)".into(),
            y_label: "runs per bin".into(),
            series,
            x_range,
            labels,
            ..Default::default()
        };
        w.put(
            &chart,
            &format!("loads-{}", l.line),
            "loads",
            format!(
                "Distribution of the snatch and opening peak tension in {}.",
                l.line
            ),
        )?;
        // the overall peak's empirical CDF against every upper limit on it
        let peak = t.finite(&format!("line.{}.peak_n", l.line));
        if !peak.is_empty() {
            let kn: Vec<f64> = peak.iter().map(|v| v * 1e-3).collect();
            let (x, f) = st::ecdf(&kn);
            let (x, _) = thin(&x, 2 * MAX_POINTS / 5);
            let (f, _) = thin(&f, 2 * MAX_POINTS / 5);
            let mut series = vec![Series::line("empirical CDF of the peak", x, f)];
            let (mut lo, mut hi) = kn
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(*v), b.max(*v))
                });
            for m in l
                .margins
                .iter()
                .filter(|m| m.op == "<=" && m.column.ends_with(".peak_n"))
            {
                let x = m.bound * 1e-3;
                series.push(
                    vertical(&format!("limit {x} kN ({})", m.statistic), x, 0.0, 1.0).with_color(1),
                );
                (lo, hi) = (lo.min(x), hi.max(x));
            }
            let pad = 0.06 * (hi - lo).max(1e-9);
            let chart = Chart {
                title: format!("{}: peak load, empirical CDF ({} runs)", l.line, kn.len()),
                x_label: "peak tension (kN)".into(),
                y_label: "fraction of runs at or below".into(),
                series,
                x_range: (lo.is_finite() && hi.is_finite()).then_some((lo - pad, hi + pad)),
                y_range: Some((0.0, 1.02)),
                ..Default::default()
            };
            w.put(
                &chart,
                &format!("loads-{}-cdf", l.line),
                "loads",
                format!(
                    "Empirical CDF of the peak tension in {} against its limits.",
                    l.line
                ),
            )?;
        }
    }

    if !report.deploys.is_empty() {
        let mut chart = Chart {
            title: "Deployment conditions: Mach against dynamic pressure".into(),
            x_label: "Mach at deployment".into(),
            y_label: "dynamic pressure at deployment (Pa)".into(),
            ..Default::default()
        };
        for d in &report.deploys {
            let pts = t.pairs(
                &format!("deploy.{}.mach", d.body),
                &format!("deploy.{}.dynamic_pressure_pa", d.body),
            );
            chart.series.push(scatter(
                &d.body,
                &pts.iter().map(|p| p.1).collect::<Vec<_>>(),
                &pts.iter().map(|p| p.2).collect::<Vec<_>>(),
            ));
        }
        for d in &report.deploys {
            if let Some(e) = &d.envelope {
                let (m, q) = (e.mach, e.dynamic_pressure_pa);
                chart.series.push(Series::line(
                    &e.label,
                    vec![m[0], m[1], m[1], m[0], m[0]],
                    vec![q[0], q[0], q[1], q[1], q[0]],
                ));
            }
        }
        w.put(
            &chart,
            "deploy-box",
            "deploy",
            "Mach and dynamic pressure at each deployment, with the qualification box where the scenario states one.".into(),
        )?;
    }

    let primary = primary_body(&t);
    for td in &report.touchdown {
        let c = |s: &str| format!("touchdown.{}.{s}", td.body);
        for (frame, xc, yc, scale, unit, xl, yl) in [
            (
                "local",
                c("downrange_m"),
                c("crossrange_m"),
                1e-3,
                "km",
                "downrange",
                "crossrange",
            ),
            (
                "latlon",
                c("longitude_deg"),
                c("latitude_deg"),
                1.0,
                "deg",
                "longitude",
                "latitude",
            ),
        ] {
            let pts = t.pairs(&xc, &yc);
            if pts.len() < 3 {
                continue;
            }
            let (x, y): (Vec<f64>, Vec<f64>) =
                pts.iter().map(|p| (p.1 * scale, p.2 * scale)).unzip();
            let (m, cov) = st::mean_cov2(&x, &y);
            let mut series = vec![scatter("touchdown", &x, &y)];
            if st::is_nondegenerate(cov) {
                for (label, k) in ellipse_levels() {
                    let (ex, ey) = st::Ellipse::new(m, cov, k).outline(120);
                    series.push(Series::line(&format!("{label} ellipse"), ex, ey));
                }
            }
            series.push(Series::styled(
                "mean",
                vec![m[0]],
                vec![m[1]],
                Style::Marker,
            ));
            if let (Some(tg), true) = (
                &input.settings.target,
                primary.as_deref() == Some(td.body.as_str()),
            ) {
                let (tx, ty) = if frame == "local" {
                    (tg.downrange_m * scale, tg.crossrange_m * scale)
                } else {
                    (tg.longitude_deg, tg.latitude_deg)
                };
                if tx.is_finite() && ty.is_finite() {
                    series.push(Series::styled("target", vec![tx], vec![ty], Style::Marker));
                }
            }
            // a map: equal distances drawn equal on both axes, so an ellipse shows its shape
            // (a degree of longitude is cos(latitude) of a degree of latitude)
            let aspect = if frame == "local" {
                1.0
            } else {
                1.0 / m[1].to_radians().cos().abs().max(0.05)
            };
            let chart = Chart {
                title: format!("{} touchdown points ({xl}/{yl})", td.body),
                x_label: format!("{xl} ({unit})"),
                y_label: format!("{yl} ({unit}), equal scales"),
                series,
                aspect: Some(aspect),
                ..Default::default()
            };
            let what = if frame == "local" {
                "downrange and crossrange from the touchdown reference"
            } else {
                "longitude and latitude"
            };
            w.put(
                &chart,
                &format!("touchdown-{}-{frame}", td.body),
                "touchdown",
                format!("{} touchdown points in {what}, with the 1-, 2-, 3-sigma and 99 % ellipses of the sample covariance.", td.body),
            )?;
        }
    }

    for s in &report.sensitivity {
        let top: Vec<&(String, f64)> = s.ranking.iter().take(TOP_INPUTS).collect();
        // largest at the top: category 0 is drawn lowest
        let cats: Vec<String> = top
            .iter()
            .rev()
            .map(|(n, _)| n.trim_start_matches("in.").to_string())
            .collect();
        let x: Vec<f64> = top.iter().rev().map(|(_, r)| *r).collect();
        let y: Vec<f64> = (0..x.len()).map(|i| i as f64).collect();
        let ny = x.len() as f64;
        let chart = Chart {
            title: format!("What drives {}", s.output),
            x_label: format!(
                "Spearman rank correlation (grey lines: |rho| = {:.3}, significant at 95 %)",
                s.threshold
            ),
            y_label: String::new(),
            series: vec![
                Series::styled("", x, y, Style::HBars),
                Series::line("", vec![s.threshold, s.threshold], vec![-0.5, ny - 0.5])
                    .with_color(7),
                Series::line("", vec![-s.threshold, -s.threshold], vec![-0.5, ny - 0.5])
                    .with_color(7),
            ],
            x_range: Some((-1.15, 1.15)),
            y_categories: Some(cats),
            size: Some((1000, 140 + 36 * top.len() as u32)),
            ..Default::default()
        };
        w.put(
            &chart,
            &format!("sensitivity-{}", s.output.replace('.', "-")),
            "sensitivity",
            format!(
                "The {} inputs with the largest rank correlation with {} ({} runs).",
                top.len(),
                s.output,
                s.n
            ),
        )?;
    }

    // convergence: each percentile relative to its value over all runs; recontact bounds apart
    let (mut rel, mut prob) = (Vec::new(), Vec::new());
    // pairs with the same bound at every N (all those with no recontact, typically) share one
    // curve, so tens of watched pairs stay readable
    let mut bounds: Vec<(Vec<String>, Vec<f64>, Vec<f64>)> = Vec::new();
    for c in &report.convergence {
        let n: Vec<f64> = c.n.iter().map(|v| *v as f64).collect();
        if c.unit == "1" && c.quantity.ends_with("recontact probability") {
            let pair = c
                .quantity
                .trim_end_matches(" recontact probability")
                .to_string();
            let same = |b: &&mut (Vec<String>, Vec<f64>, Vec<f64>)| {
                b.1 == n
                    && b.2.len() == c.upper.len()
                    && b.2
                        .iter()
                        .zip(&c.upper)
                        .all(|(x, y)| x.to_bits() == y.to_bits())
            };
            match bounds.iter_mut().find(|b| same(b)) {
                Some(b) => b.0.push(pair),
                None => bounds.push((vec![pair], n, c.upper.clone())),
            }
        } else if let Some(last) = c
            .value
            .last()
            .filter(|v| **v != 0.0 && v.is_finite() && c.quantity.ends_with("p99"))
        {
            rel.push(Series::line(
                &c.quantity,
                n,
                c.value.iter().map(|v| v / last).collect(),
            ));
        }
    }
    for (pairs, n, upper) in bounds {
        let label = if pairs.len() == 1 {
            format!("{} (upper end of the 95 % interval)", pairs[0])
        } else {
            format!(
                "{} pairs, e.g. {} (upper end of the 95 % interval, the same for each)",
                pairs.len(),
                pairs[0]
            )
        };
        prob.push(Series::line(&label, n, upper));
    }
    if !rel.is_empty() {
        let chart = Chart {
            title: format!("Convergence of the headline percentiles ({n_ok} ok runs)"),
            x_label: "runs".into(),
            y_label: "estimate / estimate over all runs".into(),
            series: rel,
            size: Some((1000, 720)),
            ..Default::default()
        };
        w.put(
            &chart,
            "convergence-percentiles",
            "convergence",
            "Each headline percentile from the first N runs, relative to its value over all runs."
                .into(),
        )?;
    }
    if !prob.is_empty() {
        let chart = Chart {
            title: "Convergence of the recontact bounds".into(),
            x_label: "runs".into(),
            y_label: "recontact probability, upper end of the 95 % interval".into(),
            series: prob,
            ..Default::default()
        };
        w.put(
            &chart,
            "convergence-recontact",
            "convergence",
            "The upper end of the two-sided 95 % Clopper-Pearson interval on each pair's recontact probability from the first N runs.".into(),
        )?;
    }
    report.figures = w.figures;
    t.finish()
}
