//! The report as a document of headings, paragraphs, tables and figures, rendered once to
//! HTML (self-contained: styles inline, figures embedded as PNG data) and once to Markdown, so
//! the two always carry the same tables.

use crate::analyse::pct;
use crate::model::*;
use std::fmt::Write;

mod html;
mod markdown;
mod outcomes;
mod overview;
mod spread;
mod subset;
mod verdict;

pub(crate) use html::html;
pub(crate) use markdown::markdown;

/// Rows of failed runs and of singled-out runs shown in the documents (all are in the JSON).
const MAX_LISTED: usize = 100;

/// A block of the document.
pub(crate) enum Block {
    /// Heading level, text, anchor.
    Heading(u8, String, String),
    /// A paragraph.
    Para(String),
    /// A bulleted list.
    List(Vec<String>),
    /// A table: header cells and rows.
    Table(Vec<String>, Vec<Vec<String>>),
    /// A figure by stem, with caption.
    Figure(String, String),
    /// The verdict card: a section (its id) that a reader sees first, whole, on one screen.
    Card(String, Vec<Block>),
    /// Blocks folded away under a one-line summary (closed, and so not printed, in the HTML
    /// page; under a bold line in the Markdown).
    Fold(String, Vec<Block>),
}

impl Block {
    /// This block and every block inside it, depth first.
    pub(crate) fn walk<'a>(&'a self, out: &mut Vec<&'a Block>) {
        out.push(self);
        if let Block::Card(_, inner) | Block::Fold(_, inner) = self {
            for b in inner {
                b.walk(out);
            }
        }
    }
}

/// "1 run", "2 runs": a count with its noun, singular or plural (`plural` for irregular ones).
pub(crate) fn count(n: impl Into<u64>, singular: &str, plural: &str) -> String {
    let n = n.into();
    if n == 1 {
        format!("1 {singular}")
    } else {
        format!("{n} {plural}")
    }
}

/// A length in m (under a kilometre) or km, with the unit: `12.3 m`, `4.56 km`.
pub(crate) fn length(v_m: f64) -> String {
    if !v_m.is_finite() {
        "n/a".into()
    } else if v_m.abs() < 1000.0 {
        format!("{} m", num(v_m))
    } else {
        format!("{} km", num(v_m / 1e3))
    }
}

/// Significant-figure formatting without exponent noise for the usual magnitudes.
pub(crate) fn num(v: f64) -> String {
    if !v.is_finite() {
        return "n/a".into();
    }
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e7).contains(&a) {
        return format!("{v:.3e}");
    }
    let decimals = if a == 0.0 {
        0
    } else {
        (3 - a.log10().floor() as i32).clamp(0, 6) as usize
    };
    format!("{v:.decimals$}")
}

/// Newtons as kilonewtons with one decimal (`n/a` when not finite).
fn format_kilonewtons(v: f64) -> String {
    if v.is_finite() {
        format!("{:.1}", v / 1e3)
    } else {
        "n/a".into()
    }
}

fn code(s: &str) -> String {
    format!("`{s}`")
}

fn stat_row(label: &str, s: &Stats, f: &dyn Fn(f64) -> String) -> Vec<String> {
    vec![
        label.to_string(),
        s.n.to_string(),
        f(s.mean),
        f(s.std),
        f(s.min),
        f(s.p1),
        f(s.p50),
        f(s.p99),
        f(s.p99_87),
        f(s.max),
    ]
}

fn stat_head(first: &str) -> Vec<String> {
    [
        first, "n", "mean", "std", "min", "p1", "p50", "p99", "p99.87", "max",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn run_rows(runs: &[RunValue], label: &str, f: &dyn Fn(f64) -> String) -> Vec<Vec<String>> {
    runs.iter()
        .take(MAX_LISTED)
        .map(|r| {
            vec![
                label.to_string(),
                r.run_id.to_string(),
                f(r.value),
                code(&r.replay),
            ]
        })
        .collect()
}

fn figures_of<'a>(report: &'a Report, section: &'a str) -> impl Iterator<Item = Block> + 'a {
    report
        .figures
        .iter()
        .filter(move |f| f.section == section && !subset::is_key(f))
        .map(|f| Block::Figure(f.stem.clone(), f.caption.clone()))
}

/// The few sentences a review starts from.
fn headlines(r: &Report) -> Vec<String> {
    let h = &r.header;
    let mut out = Vec::new();
    if let Some(s) = &r.subset {
        out.push(format!("Subset simulation: {}.", s.statement));
    }
    out.push(format!(
        "{} runs covered: {} ok, {} failed.",
        h.runs_covered, h.counts.ok, h.counts.failed
    ));
    if !r.requirements.is_empty() {
        let fails: Vec<&RequirementResult> = r.requirements.iter().filter(|q| !q.pass).collect();
        let mut s = format!(
            "Requirements: {} of {} checks pass",
            r.requirements.len() - fails.len(),
            r.requirements.len()
        );
        if let Some(f) = fails.first() {
            let _ = write!(
                s,
                "; failing: `{}` {} = {} {} against {} {}",
                f.column,
                f.statistic,
                num(f.value),
                f.unit,
                f.op,
                num(f.bound)
            );
        }
        out.push(s + ".");
    }
    // every pair that recontacted in some run gets its own line; the clear ones share one, so
    // that tens of watched pairs do not bury the headlines
    let (hit, clear): (Vec<_>, Vec<_>) = r.recontact.iter().partition(|p| p.recontacts > 0);
    for p in &hit {
        out.push(format!("Recontact {} / {}: {}.", p.a, p.b, p.statement));
    }
    let observed: Vec<_> = clear.iter().filter(|p| p.n > 0).collect();
    if !observed.is_empty() {
        let n_max = observed.iter().map(|p| p.n).max().unwrap_or(0);
        let n_min = observed.iter().map(|p| p.n).min().unwrap_or(0);
        let bound = observed.iter().map(|p| p.upper95).fold(f64::NAN, f64::max);
        let closest = observed
            .iter()
            .filter(|p| p.clearance_m.min.is_finite())
            .min_by(|a, b| a.clearance_m.min.total_cmp(&b.clearance_m.min));
        let runs = if n_min == n_max {
            count(n_max, "run", "runs")
        } else {
            format!("{n_min}-{n_max} runs")
        };
        let pairs = match (observed.len(), hit.is_empty()) {
            (1, true) => "the one watched pair".to_string(),
            (1, false) => "the one other watched pair".to_string(),
            (n, true) => format!("all {n} watched pairs"),
            (n, false) => format!("the other {n} watched pairs"),
        };
        out.push(format!(
            "Recontact, {pairs}: none in {runs}, each below {} at 95 % confidence{}.",
            pct(bound),
            closest.map_or(String::new(), |p| format!(
                "; closest of them {} / {} at {} m",
                p.a,
                p.b,
                num(p.clearance_m.min)
            ))
        ));
    }
    if let Some(l) = r
        .loads
        .iter()
        .filter(|l| l.peak_n.max.is_finite())
        .max_by(|a, b| a.peak_n.max.total_cmp(&b.peak_n.max))
    {
        // the tightest upper bound on the overall peak
        let tightest = l
            .margins
            .iter()
            .filter(|m| m.op == "<=" && m.column.ends_with(".peak_n"))
            .min_by(|a, b| a.margin.total_cmp(&b.margin));
        let margin = tightest.map_or(String::new(), |m| {
            let side = if m.margin >= 0.0 { "below" } else { "over" };
            format!(
                ", {} kN {side} the {} kN limit on its {}",
                format_kilonewtons(m.margin.abs()),
                format_kilonewtons(m.bound),
                m.statistic
            )
        });
        out.push(format!(
            "Highest line load: {} at {} kN (run {}; p99 {} kN){margin}.",
            l.line,
            format_kilonewtons(l.peak_n.max),
            l.worst.first().map_or(0, |w| w.run_id),
            format_kilonewtons(l.peak_n.p99)
        ));
    }
    for d in &r.deploys {
        let mut s = format!(
            "{} deployment: Mach {} (p1-p99 {}-{}), q {} Pa (p1-p99 {}-{})",
            d.body,
            num(d.mach.p50),
            num(d.mach.p1),
            num(d.mach.p99),
            num(d.dynamic_pressure_pa.p50),
            num(d.dynamic_pressure_pa.p1),
            num(d.dynamic_pressure_pa.p99)
        );
        if let Some(e) = &d.envelope {
            let n = e.inside + e.outside.len() as u64;
            let _ = write!(
                s,
                "; {} of {n} runs outside \"{}\"",
                e.outside.len(),
                e.label
            );
        }
        out.push(s + ".");
    }
    if let Some(t) = verdict::primary(r) {
        let scatter = match (t.ellipses_m.iter().find(|e| e.label == "99 %"), &t.no_ellipse) {
            (Some(e), _) => format!(
                "99 % ellipse {} x {} (semi-axes)",
                length(e.semi_major),
                length(e.semi_minor)
            ),
            (None, why) => format!(
                "downrange mean {}, std {}{}",
                length(t.downrange_m.mean),
                length(t.downrange_m.std),
                why.as_ref().map_or(String::new(), |w| format!("; {w}"))
            ),
        };
        out.push(format!(
            "{} touchdown: {scatter}; impact speed p99 {} m/s{}.",
            t.body,
            num(t.speed_mps.p99),
            t.target.as_ref().map_or(String::new(), |g| format!(
                "; mean {} from the target",
                length(g.mean_miss_m)
            ))
        ));
    } else {
        out.push("Touchdown: no body touched down in any ok run.".into());
    }
    out
}

/// The document's blocks, section by section.
pub(crate) fn document(r: &Report) -> Vec<Block> {
    let mut d = Vec::new();
    overview::header(r, &mut d);
    // the figures an analyst opens the page for, then the rare-event estimate, then the tables
    subset::key_figures(r, &mut d);
    subset::subset(r, &mut d);
    overview::requirements(r, &mut d);
    overview::failed_runs(r, &mut d);
    outcomes::recontact(r, &mut d);
    outcomes::loads(r, &mut d);
    outcomes::deployment(r, &mut d);
    spread::touchdown(r, &mut d);
    spread::onboard(r, &mut d);
    spread::sensitivity(r, &mut d);
    spread::convergence(r, &mut d);
    overview::provenance(r, &mut d);
    d
}
