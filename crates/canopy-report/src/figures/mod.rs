//! The report's figures, each written as PNG and SVG under `figures/`.

use crate::analyse::{Limits, Table, primary_body};
use crate::model::{Figure, Report};
use crate::{Input, ReportError};
use canopy_plot::{Chart, Series, Style, write_chart};
use canopy_stats as st;
use std::path::Path;

mod loads;
mod recontact;
mod spread;
mod trends;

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
/// statistics kept none of them. The families are drawn in the order the report lists them.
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
    for p in &report.recontact {
        recontact::pair(&mut w, &t, p)?;
    }
    for l in &report.loads {
        loads::line(&mut w, &t, l)?;
    }
    spread::deploy_box(&mut w, &t, &report.deploys)?;
    let primary = primary_body(&t);
    for td in &report.touchdown {
        let target = input
            .settings
            .target
            .as_ref()
            .filter(|_| primary.as_deref() == Some(td.body.as_str()));
        spread::touchdown(&mut w, &t, td, target, report.header.flat_planet)?;
    }
    for s in &report.sensitivity {
        trends::sensitivity(&mut w, s)?;
    }
    trends::convergence(&mut w, &report.convergence, report.header.counts.ok)?;
    report.figures = w.figures;
    t.finish()
}
