//! Touchdown dispersion, sensitivity and convergence, and the method notes.

use super::*;

/// The touchdown section: the primary body first (its table row, ellipses, target and
/// figures), the other bodies folded away below it.
pub(super) fn touchdown(r: &Report, d: &mut Vec<Block>) {
    d.push(Block::Heading(2, "Touchdown".into(), "touchdown".into()));
    let Some(primary) = super::verdict::primary(r) else {
        d.push(Block::Para("No body touched down in any ok run.".into()));
        return;
    };
    if r.header.flat_planet {
        d.push(Block::Para("A flat planet: touchdown points are downrange and crossrange in the ground plane (no latitude or longitude).".into()));
    }
    let others: Vec<&TouchdownReport> = r
        .touchdown
        .iter()
        .filter(|t| t.body != primary.body)
        .collect();
    touchdown_body(r, primary, d);
    if !others.is_empty() {
        let mut folded = Vec::new();
        for t in &others {
            folded.push(Block::Heading(3, t.body.clone(), format!("touchdown-{}", t.body)));
            touchdown_body(r, t, &mut folded);
        }
        d.push(Block::Fold(
            format!(
                "The other {}: {}",
                count(others.len() as u64, "body", "bodies"),
                others.iter().map(|t| t.body.as_str()).collect::<Vec<_>>().join(", ")
            ),
            folded,
        ));
    }
}

/// One body's touchdown: speed and scatter, ellipses (or why none), target, its figures.
fn touchdown_body(r: &Report, t: &TouchdownReport, d: &mut Vec<Block>) {
    d.push(Block::Table(
        ["body", "runs", "speed mean", "speed p99", "speed max", "downrange mean", "downrange std", "crossrange mean", "crossrange std"]
            .map(String::from)
            .to_vec(),
        vec![vec![
            t.body.clone(),
            t.n.to_string(),
            format!("{} m/s", num(t.speed_mps.mean)),
            format!("{} m/s", num(t.speed_mps.p99)),
            format!("{} m/s", num(t.speed_mps.max)),
            length(t.downrange_m.mean),
            length(t.downrange_m.std),
            length(t.crossrange_m.mean),
            length(t.crossrange_m.std),
        ]],
    ));
    if let Some(why) = &t.no_ellipse {
        d.push(Block::Para(format!("No covariance ellipse for {}: {why}.", t.body)));
    } else {
        d.push(Block::Para("Ellipses of the sample covariance about the mean in the downrange/crossrange plane: k-sigma means Mahalanobis radius k (a bivariate normal puts 39.3 %, 86.5 % and 98.9 % inside 1, 2 and 3 sigma); the 99 % ellipse has k = 3.035. \"Contained\" is the fraction of runs actually inside, a check on normality.".into()));
        let rows = t
            .ellipses_m
            .iter()
            .map(|e| {
                vec![
                    e.label.clone(),
                    pct(e.probability),
                    length(e.semi_major),
                    length(e.semi_minor),
                    format!("{:.1}", e.angle_deg),
                    pct(e.contained),
                ]
            })
            .collect();
        d.push(Block::Table(
            ["ellipse", "normal probability", "semi-major", "semi-minor", "major axis from downrange (deg)", "contained"]
                .map(String::from)
                .to_vec(),
            rows,
        ));
    }
    if let Some(g) = &t.target {
        let within = g
            .within
            .iter()
            .map(|w| format!("{} of {} within {}", w.runs, w.of, length(w.radius_m)))
            .collect::<Vec<_>>()
            .join(", ");
        let place = if r.header.flat_planet {
            format!("at downrange {}, crossrange {}", length(g.downrange_m), length(g.crossrange_m))
        } else {
            format!("lat {:.5} deg, lon {:.5} deg", g.latitude_deg, g.longitude_deg)
        };
        d.push(Block::Para(format!(
            "{} against the target ({place}): the mean touchdown is {} from it; the median miss is {}, the 90th-percentile miss {} and the 99th-percentile miss {} ({within}); the target lies {} the 99 % ellipse.",
            t.body,
            length(g.mean_miss_m),
            length(g.median_miss_m),
            length(g.p90_miss_m),
            length(g.p99_miss_m),
            match g.inside_99 {
                Some(true) => "inside",
                Some(false) => "outside",
                None => "not comparable with (the points have no ellipse)",
            }
        )));
    }
    let stem = format!("touchdown-{}-", t.body);
    d.extend(
        r.figures
            .iter()
            .filter(|f| f.section == "touchdown" && f.stem.starts_with(&stem) && !subset::is_key(f))
            .map(|f| Block::Figure(f.stem.clone(), f.caption.clone())),
    );
}

/// The onboard-decisions section: guidance reversals, the chosen separation altitude, backup
/// triggers (absent when the campaign records none of them).
pub(super) fn onboard(r: &Report, d: &mut Vec<Block>) {
    let Some(o) = &r.onboard else {
        return;
    };
    d.push(Block::Heading(
        2,
        "Guidance and staging".into(),
        "onboard".into(),
    ));
    d.push(Block::Para("What the vehicle decided on board in each ok run: the bank reversals its entry guidance commanded, the separation height it chose (docs/entry-guidance-design.md section 9), and which events a backup trigger fired instead of their own.".into()));
    if let Some(mean) = o.mean_reversals {
        let counts = o
            .reversals
            .iter()
            .map(|c| format!("{}: {} runs", c.reversals, c.runs))
            .collect::<Vec<_>>()
            .join(", ");
        d.push(Block::Para(format!(
            "Bank reversals per run: {counts} (mean {mean:.2})."
        )));
    }
    if let Some(s) = &o.separation_altitude_m {
        d.push(Block::Para(format!(
            "Separation height chosen, above ground: min {} m, p1 {} m, median {} m, p99 {} m, max {} m ({} runs).",
            num(s.min),
            num(s.p1),
            num(s.p50),
            num(s.p99),
            num(s.max),
            s.n
        )));
    }
    if !o.backups.is_empty() {
        let rows = o
            .backups
            .iter()
            .map(|b| {
                vec![
                    b.event.clone(),
                    b.fired.to_string(),
                    b.fired_by_backup.to_string(),
                    pct(b.fired_by_backup as f64 / b.fired.max(1) as f64),
                ]
            })
            .collect();
        d.push(Block::Table(
            ["event", "fired (runs)", "by its backup trigger", "fraction"]
                .map(String::from)
                .to_vec(),
            rows,
        ));
    }
}

/// The sensitivity section.
pub(super) fn sensitivity(r: &Report, d: &mut Vec<Block>) {
    d.push(Block::Heading(
        2,
        "Sensitivity".into(),
        "sensitivity".into(),
    ));
    if r.sensitivity.is_empty() && !r.constant_outputs.is_empty() {
        d.push(Block::Para(
            "No output varies beyond numerical noise, so there is nothing to rank.".into(),
        ));
    } else if r.sensitivity.is_empty() {
        d.push(Block::Para(
            "No dispersed input varies (a nominal campaign), so there is nothing to rank.".into(),
        ));
    } else {
        d.push(Block::Para(format!(
            "Spearman rank correlation of each output with each dispersed input over the ok runs; |rho| above 1.96 / sqrt(n - 1) differs from zero at about 95 % ({:.3} for the {} runs of the first output; each chart draws its own). With {} inputs, a few correlations just above it are expected by chance. The five strongest per output:",
            r.sensitivity[0].threshold,
            r.sensitivity[0].n,
            r.sensitivity.iter().map(|s| s.ranking.len()).max().unwrap_or(0)
        )));
        let rows = r
            .sensitivity
            .iter()
            .map(|s| {
                let mut row = vec![code(&s.output)];
                row.extend((0..5).map(|i| {
                    s.ranking.get(i).map_or(String::new(), |(n, rho)| {
                        format!("{} ({:+.2})", n.trim_start_matches("in."), rho)
                    })
                }));
                row
            })
            .collect();
        d.push(Block::Table(
            ["output", "1st", "2nd", "3rd", "4th", "5th"]
                .map(String::from)
                .to_vec(),
            rows,
        ));
        fold_figures(r, "sensitivity", d);
    }
    if !r.constant_outputs.is_empty() {
        d.push(Block::Para(format!(
            "Constant, so not ranked: {} (their spread over the ok runs is numerical noise, a millionth of their size or less; a correlation would rank noise).",
            r.constant_outputs
                .iter()
                .map(|c| format!("{} = {}", code(&c.column), super::verdict::with_unit(c.value, &c.unit)))
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
}

/// A section's figures folded away under one line (they are many: one per output).
fn fold_figures(r: &Report, section: &str, d: &mut Vec<Block>) {
    let figures: Vec<Block> = figures_of(r, section).collect();
    if !figures.is_empty() {
        d.push(Block::Fold(
            format!("{} ({})", count(figures.len() as u64, "figure", "figures"), section),
            figures,
        ));
    }
}

/// The convergence section.
pub(super) fn convergence(r: &Report, d: &mut Vec<Block>) {
    d.push(Block::Heading(
        2,
        "Convergence".into(),
        "convergence".into(),
    ));
    d.push(Block::Para("Each headline statistic from the first N runs (by run index) as N grows, with a distribution-free 95 % interval for percentiles (order statistics) and the exact binomial interval for probabilities. An interval that is still wide, or a bound that does not exist yet, means the campaign is too small for that statistic.".into()));
    let rows = r
        .convergence
        .iter()
        .map(|c| {
            let last = c.n.len() - 1;
            let f = |v: f64| {
                if c.unit == "1" && c.quantity.ends_with("probability") {
                    pct(v)
                } else {
                    format!("{} {}", num(v), c.unit)
                }
            };
            let prev = if last > 0 {
                f(c.value[last - 1])
            } else {
                "".into()
            };
            let status = match c.runs_to_bound {
                Some(n) => format!("needs >= {n} runs for an upper bound"),
                None => format!("[{}, {}]", f(c.lower[last]), f(c.upper[last])),
            };
            vec![
                c.quantity.clone(),
                c.n[last].to_string(),
                f(c.value[last]),
                status,
                if last > 0 {
                    format!("{prev} at {}", c.n[last - 1])
                } else {
                    "".into()
                },
            ]
        })
        .collect();
    d.push(Block::Table(
        [
            "statistic",
            "runs",
            "estimate",
            "95 % interval",
            "previous estimate",
        ]
        .map(String::from)
        .to_vec(),
        rows,
    ));
    fold_figures(r, "convergence", d);

    d.push(Block::Heading(2, "Method".into(), "method".into()));
    d.push(Block::List(vec![
        "Only runs with status ok enter a statistic; failed runs are listed with their reason.".into(),
        "Percentiles are nearest-rank (the smallest sample value with at least p % of the sample at or below it), the definition `canopy check` applies to requirements.".into(),
        "Recontact and envelope probabilities: exact binomial (Clopper-Pearson) intervals; the one-sided 95 % upper bound for 0 events in n runs is 1 - 0.05^(1/n).".into(),
        "Percentile intervals: order statistics X(l) <= q <= X(u) with binomial coverage of at least 95 %; the p-th percentile has an upper bound only once n >= ln(0.025) / ln(p / 100).".into(),
        "Ellipses: eigen-decomposition of the sample covariance; k-sigma is Mahalanobis radius k; 99 % uses k = sqrt(-2 ln 0.01).".into(),
        "Sensitivity: Spearman rank correlation with average ranks for ties; threshold 1.96 / sqrt(n - 1).".into(),
        "Statistics are in report.json; these tables are also in summary.md.".into(),
    ]));
}
