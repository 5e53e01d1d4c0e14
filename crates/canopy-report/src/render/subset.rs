//! The subset-simulation section, and the figures an analyst opens first.

use super::*;

/// Whether a figure is one of the page's first: the touchdown maps (ellipses against the
/// target), the load CDFs against their limits, the clearance CDFs.
pub(super) fn is_key(f: &Figure) -> bool {
    (f.section == "touchdown" && f.stem.starts_with("touchdown-"))
        || (f.section == "loads" && f.stem.ends_with("-cdf"))
        || (f.section == "recontact" && f.stem.ends_with("-cdf"))
}

/// The key figures, in the order an analyst looks: the primary body's touchdown and the
/// highest line load open; the other bodies' touchdowns, the other lines' loads and the
/// clearances folded away below them.
pub(super) fn key_figures(r: &Report, d: &mut Vec<Block>) {
    let key: Vec<&Figure> = r.figures.iter().filter(|f| is_key(f)).collect();
    if key.is_empty() {
        return;
    }
    d.push(Block::Heading(2, "Figures".into(), "figures".into()));
    d.push(Block::Para(
        "The primary body's touchdown against the target and the highest line load against its limit; the others fold away below; the tables follow.".into(),
    ));
    let primary = super::verdict::primary(r).map(|t| format!("touchdown-{}-", t.body));
    let worst = r
        .loads
        .iter()
        .filter(|l| l.peak_n.max.is_finite())
        .max_by(|a, b| a.peak_n.max.total_cmp(&b.peak_n.max))
        .map(|l| format!("loads-{}-cdf", l.line));
    let open = |f: &Figure| {
        primary.as_ref().is_some_and(|p| f.stem.starts_with(p)) || worst.as_deref() == Some(&f.stem)
    };
    for section in ["touchdown", "loads"] {
        for f in key.iter().filter(|f| f.section == section && open(f)) {
            d.push(Block::Figure(f.stem.clone(), f.caption.clone()));
        }
    }
    for (section, what) in [
        ("touchdown", "the other bodies' touchdowns"),
        ("loads", "the other lines' loads"),
        ("recontact", "clearances"),
    ] {
        let rest: Vec<Block> = key
            .iter()
            .filter(|f| f.section == section && !open(f))
            .map(|f| Block::Figure(f.stem.clone(), f.caption.clone()))
            .collect();
        if !rest.is_empty() {
            d.push(Block::Fold(
                format!("{}: {what}", count(rest.len() as u64, "figure", "figures")),
                rest,
            ));
        }
    }
}

/// The rare-event section of a subset campaign.
pub(super) fn subset(r: &Report, d: &mut Vec<Block>) {
    let Some(s) = &r.subset else { return };
    let e = &s.estimate;
    d.push(Block::Heading(
        2,
        "Rare event: subset simulation".into(),
        "subset".into(),
    ));
    d.push(Block::Para(format!("{}.", s.statement)));
    let (lo, hi) = s.level0_interval_95;
    d.push(Block::Table(
        vec![
            "".into(),
            "subset simulation".into(),
            "plain Monte Carlo".into(),
        ],
        vec![
            vec![
                "failure condition".into(),
                code(&e.failure),
                code(&e.failure),
            ],
            vec![
                "probability".into(),
                num(e.probability),
                format!(
                    "{} of {} runs fail (level 0 alone)",
                    s.level0_failures, s.level0_runs
                ),
            ],
            vec![
                "uncertainty".into(),
                format!(
                    "c.o.v. {:.2} (fully correlated levels: {:.2})",
                    e.cov, e.cov_upper
                ),
                format!("95 % Clopper-Pearson [{}, {}]", num(lo), num(hi)),
            ],
            vec![
                "runs".into(),
                e.runs.to_string(),
                format!("{:.0} for the same c.o.v.", e.plain_runs_same_cov),
            ],
            vec![
                "settings".into(),
                format!(
                    "p0 {}, {} runs per level, {}",
                    e.p0, e.samples_per_level, e.sampler
                ),
                "".into(),
            ],
        ],
    ));
    d.push(Block::Heading(
        3,
        "Conditional levels".into(),
        "subset-levels".into(),
    ));
    d.push(Block::Para("Level i draws its runs conditional on the response (the failure condition's signed exceedance) being above the threshold it was given, and chooses the next threshold so that a fraction p0 of its runs lie above it; the last level's threshold is 0, the failure itself.".into()));
    let rows = e
        .levels
        .iter()
        .map(|l| {
            vec![
                l.level.to_string(),
                if l.threshold_in.is_finite() {
                    num(l.threshold_in)
                } else {
                    "none (direct Monte Carlo)".into()
                },
                num(l.threshold_next),
                num(l.conditional_probability),
                num(l.gamma),
                num(l.cov),
                l.runs.to_string(),
                num(l.acceptance),
                l.failures.to_string(),
            ]
        })
        .collect();
    d.push(Block::Table(
        [
            "level",
            "conditioned on response >",
            "next threshold",
            "P(next | this)",
            "gamma",
            "c.o.v.",
            "runs",
            "acceptance",
            "failed states",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect(),
        rows,
    ));
    d.push(Block::Heading(
        3,
        "Failed runs".into(),
        "subset-failed".into(),
    ));
    d.push(Block::Para(format!(
        "{} runs meet the failure condition (every level), largest exceedance first{}:",
        s.failed_total,
        if s.failed.len() > MAX_LISTED {
            format!("; the first {MAX_LISTED} shown, all in report.json")
        } else {
            String::new()
        }
    )));
    d.push(Block::Table(
        vec!["run".into(), "exceedance".into(), "replay".into()],
        s.failed
            .iter()
            .take(MAX_LISTED)
            .map(|f| vec![f.run_id.to_string(), num(f.value), code(&f.replay)])
            .collect(),
    ));
}
