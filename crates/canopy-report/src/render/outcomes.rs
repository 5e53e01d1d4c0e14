//! Recontact, line loads and deployment conditions.

use super::*;

/// A table of listed runs folded away under its count.
fn fold_table<const N: usize>(
    d: &mut Vec<Block>,
    what: &str,
    head: [&str; N],
    rows: Vec<Vec<String>>,
) {
    d.push(Block::Fold(
        format!("{}: {what}", count(rows.len() as u64, "row", "rows")),
        vec![Block::Table(head.map(String::from).to_vec(), rows)],
    ));
}

/// The recontact section.
pub(super) fn recontact(r: &Report, d: &mut Vec<Block>) {
    d.push(Block::Heading(2, "Recontact".into(), "recontact".into()));
    d.push(Block::Para("Closest approach of every watched pair in each run: every two bodies and every body with every deployed line not attached to it, from separation on, located in continuous time between integrator steps (docs/recontact.md gives the shapes and the arming rule). Clearance is the distance between the two shapes; below zero means recontact. Probabilities carry exact binomial (Clopper-Pearson) 95 % bounds, so a campaign with no recontact reads as an upper bound, not as zero.".into()));
    if r.recontact.is_empty() {
        d.push(Block::Para("The scenario observes no body pair.".into()));
    } else {
        let rows = r
            .recontact
            .iter()
            .map(|p| {
                vec![
                    format!("{} / {}", p.a, p.b),
                    p.kind.clone(),
                    p.n.to_string(),
                    p.recontacts.to_string(),
                    pct(p.fraction),
                    format!("[{}, {}]", pct(p.ci95[0]), pct(p.ci95[1])),
                    pct(p.upper95),
                    num(p.clearance_m.min),
                    num(p.clearance_m.p1),
                    num(p.clearance_m.p50),
                    format!(
                        "{} [{}, {}]",
                        num(p.time_s.p50),
                        num(p.time_s.min),
                        num(p.time_s.max)
                    ),
                    format!(
                        "{} [{}]",
                        num(p.relative_speed_mps.p50),
                        num(p.relative_speed_mps.max)
                    ),
                    if p.recontacts > 0 {
                        format!(
                            "{} [{}, {}]",
                            num(p.contact_speed_mps.p50),
                            num(p.contact_speed_mps.min),
                            num(p.contact_speed_mps.max)
                        )
                    } else {
                        "-".into()
                    },
                ]
            })
            .collect();
        d.push(Block::Table(
            [
                "pair",
                "kind",
                "runs",
                "recontacts",
                "fraction",
                "95 % interval",
                "95 % upper bound",
                "min clearance (m)",
                "p1 (m)",
                "median (m)",
                "closest approach: median [min, max] (s)",
                "relative speed there: median [max] (m/s)",
                "speed of the recontacts: median [min, max] (m/s)",
            ]
            .map(String::from)
            .to_vec(),
            rows,
        ));
        d.push(Block::Fold(
            "Each pair in words".into(),
            vec![Block::List(
                r.recontact
                    .iter()
                    .map(|p| format!("{} / {}: {}.", p.a, p.b, p.statement))
                    .collect(),
            )],
        ));
        d.push(Block::Heading(
            3,
            "Closest runs".into(),
            "recontact-worst".into(),
        ));
        let rows = r
            .recontact
            .iter()
            .flat_map(|p| run_rows(&p.worst, &format!("{} / {}", p.a, p.b), &num))
            .collect();
        fold_table(
            d,
            "the closest runs of each pair, with their replay commands",
            ["pair", "run", "min clearance (m)", "replay"],
            rows,
        );
        d.push(Block::Para(format!("Figures follow for the pairs that some run brought within {} m (the others are in the table above).", crate::figures::FIGURE_CLEARANCE_M)));
        d.extend(figures_of(r, "recontact"));
    }
}

/// The loads section.
pub(super) fn loads(r: &Report, d: &mut Vec<Block>) {
    d.push(Block::Heading(2, "Loads".into(), "loads".into()));
    if r.loads.is_empty() {
        d.push(Block::Para("The scenario observes no line.".into()));
    } else {
        d.push(Block::Para("Peak tension per line over the ok runs, kN: the snatch peak (inertial, at line stretch, inside the snatch window) and the opening peak (drag, after it).".into()));
        for (label, pick) in [
            ("Snatch peak (kN)", 0u8),
            ("Opening peak (kN)", 1),
            ("Overall peak (kN)", 2),
        ] {
            d.push(Block::Heading(3, label.into(), format!("loads-{pick}")));
            let rows = r
                .loads
                .iter()
                .map(|l| {
                    let s = [&l.snatch_n, &l.opening_n, &l.peak_n][pick as usize];
                    stat_row(&l.line, s, &format_kilonewtons)
                })
                .collect();
            d.push(Block::Table(stat_head("line"), rows));
        }
        let margins: Vec<Vec<String>> = r
            .loads
            .iter()
            .flat_map(|l| l.margins.iter())
            .map(|m| {
                let rel = if m.bound != 0.0 {
                    format!(" ({})", pct(m.margin / m.bound.abs()))
                } else {
                    String::new()
                };
                vec![
                    code(&m.column),
                    m.statistic.clone(),
                    format_kilonewtons(m.value),
                    format!("{} {}", m.op, format_kilonewtons(m.bound)),
                    format!("{}{rel}", format_kilonewtons(m.margin)),
                    if m.pass { "pass".into() } else { "FAIL".into() },
                ]
            })
            .collect();
        d.push(Block::Heading(
            3,
            "Margin against the requirement".into(),
            "loads-margin".into(),
        ));
        if margins.is_empty() {
            d.push(Block::Para("No requirement names a line column.".into()));
        } else {
            d.push(Block::Table(
                [
                    "column",
                    "statistic",
                    "value (kN)",
                    "bound (kN)",
                    "margin (kN)",
                    "verdict",
                ]
                .map(String::from)
                .to_vec(),
                margins,
            ));
        }
        d.push(Block::Heading(
            3,
            "Highest loads".into(),
            "loads-worst".into(),
        ));
        let rows = r
            .loads
            .iter()
            .flat_map(|l| run_rows(&l.worst, &l.line, &format_kilonewtons))
            .collect();
        fold_table(
            d,
            "the highest runs of each line, with their replay commands",
            ["line", "run", "peak (kN)", "replay"],
            rows,
        );
        d.extend(figures_of(r, "loads"));
    }
}

/// The deployment section.
pub(super) fn deployment(r: &Report, d: &mut Vec<Block>) {
    d.push(Block::Heading(2, "Deployment".into(), "deployment".into()));
    if r.deploys.is_empty() {
        d.push(Block::Para("The scenario observes no deployment.".into()));
    } else {
        let mut rows = Vec::new();
        for x in &r.deploys {
            rows.push(stat_row(&format!("{} Mach", x.body), &x.mach, &num));
            rows.push(stat_row(
                &format!("{} dynamic pressure (Pa)", x.body),
                &x.dynamic_pressure_pa,
                &num,
            ));
            rows.push(stat_row(
                &format!("{} altitude", x.body),
                &x.altitude_m,
                &length,
            ));
            rows.push(stat_row(&format!("{} time (s)", x.body), &x.time_s, &num));
        }
        d.push(Block::Table(stat_head("quantity"), rows));
        let env: Vec<Vec<String>> = r
            .deploys
            .iter()
            .filter_map(|x| x.envelope.as_ref().map(|e| (x, e)))
            .map(|(x, e)| {
                vec![
                    x.body.clone(),
                    e.label.clone(),
                    format!("[{}, {}]", num(e.mach[0]), num(e.mach[1])),
                    format!(
                        "[{}, {}]",
                        num(e.dynamic_pressure_pa[0]),
                        num(e.dynamic_pressure_pa[1])
                    ),
                    e.inside.to_string(),
                    e.outside.len().to_string(),
                    pct(e.outside_upper95),
                ]
            })
            .collect();
        if env.is_empty() {
            d.push(Block::Para(
                "The scenario states no deployment envelope.".into(),
            ));
        } else {
            d.push(Block::Table(
                [
                    "body",
                    "envelope",
                    "Mach",
                    "q (Pa)",
                    "inside",
                    "outside",
                    "P(outside), 95 % upper bound",
                ]
                .map(String::from)
                .to_vec(),
                env,
            ));
            let outside: Vec<Vec<String>> = r
                .deploys
                .iter()
                .filter_map(|x| x.envelope.as_ref().map(|e| (x, e)))
                .flat_map(|(x, e)| {
                    let listed: Vec<RunValue> = e.outside.iter().take(MAX_LISTED).collect();
                    run_rows(&listed, &x.body, &num)
                })
                .collect();
            if !outside.is_empty() {
                fold_table(
                    d,
                    "the runs outside, with their replay commands",
                    ["body", "run", "Mach", "replay"],
                    outside,
                );
            }
        }
        d.extend(figures_of(r, "deploy"));
    }
}
