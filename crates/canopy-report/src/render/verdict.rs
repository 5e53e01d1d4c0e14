//! The verdict card the report opens on: every requirement with its value, bound and margin,
//! then the few headline risks, each with one line generated from the data saying why.

use super::*;

/// Risks the card lists at most.
const MAX_RISKS: usize = 5;

/// The card.
pub(super) fn card(r: &Report, d: &mut Vec<Block>) {
    let h = &r.header;
    let mut inner = vec![Block::Heading(2, "Verdict".into(), "verdict-title".into())];
    let failing = r.requirements.iter().filter(|q| !q.pass).count();
    let runs = format!(
        "{} ({} ok, {} failed)",
        count(h.runs_covered, "run", "runs"),
        h.counts.ok,
        h.counts.failed
    );
    inner.push(Block::Para(if r.requirements.is_empty() {
        format!(
            "No requirements to judge (the scenario states none) over {runs}; the risks below are the campaign's own."
        )
    } else if failing == 0 {
        format!(
            "PASS: all {} met over {runs}.",
            count(r.requirements.len() as u64, "requirement", "requirements")
        )
    } else {
        format!(
            "FAIL: {failing} of {} not met over {runs}.",
            count(r.requirements.len() as u64, "requirement", "requirements")
        )
    }));
    if !r.requirements.is_empty() {
        inner.push(Block::Table(
            ["requirement", "verdict", "value", "bound", "margin"]
                .map(String::from)
                .to_vec(),
            requirement_rows(&r.requirements),
        ));
    }
    let risks = risks(r);
    if !risks.is_empty() {
        inner.push(Block::Heading(3, "Headline risks".into(), "risks".into()));
        inner.push(Block::List(risks));
    }
    d.push(Block::Card("verdict".into(), inner));
}

/// A fraction as a percentage with its sign.
fn signed_pct(x: f64) -> String {
    if x < 0.0 {
        format!("-{}", pct(-x))
    } else {
        pct(x)
    }
}

/// A value with its unit, scaled for reading (kN for loads, m or km for lengths).
pub(super) fn with_unit(v: f64, unit: &str) -> String {
    match unit {
        "N" => format!("{} kN", format_kilonewtons(v)),
        "m" => length(v),
        "" | "1" => num(v),
        u => format!("{} {u}", num(v)),
    }
}

/// Failing members of one family of requirements listed by name on the card (the others are
/// counted; the Requirements section lists them all).
const MAX_FAILING_LISTED: usize = 3;

/// `recontact.lander.chute.min_clearance_m` -> `recontact.*.min_clearance_m`: the family a
/// requirement on a pattern of columns gives one verdict per column of.
fn family(column: &str) -> String {
    match (column.split_once('.'), column.rsplit_once('.')) {
        (Some((head, _)), Some((_, tail))) if column.matches('.').count() >= 2 => {
            format!("{head}.*.{tail}")
        }
        _ => column.to_string(),
    }
}

/// The pattern a family's columns share: their common start and end, each cut back to a `.` or
/// `_`, with `*` between (`line.*_riser.peak_n` for the two risers).
fn pattern(members: &[&RequirementResult]) -> String {
    let names: Vec<&str> = members.iter().map(|q| q.column.as_str()).collect();
    let first = names[0];
    let boundary = |c: char| c == '.' || c == '_';
    let mut pre = first.len();
    let mut suf = first.len();
    for n in &names[1..] {
        pre = pre.min(
            first
                .bytes()
                .zip(n.bytes())
                .take_while(|(a, b)| a == b)
                .count(),
        );
        suf = suf.min(
            first
                .bytes()
                .rev()
                .zip(n.bytes().rev())
                .take_while(|(a, b)| a == b)
                .count(),
        );
    }
    // cut the shared start back to just after a boundary, the shared end to just before one
    let head = first[..pre].rfind(boundary).map_or("", |i| &first[..=i]);
    let tail_start = first.len() - suf;
    let tail = first[tail_start..]
        .find(boundary)
        .map_or("", |i| &first[tail_start + i..]);
    if head.len() + tail.len() >= first.len() {
        return family(first);
    }
    format!("{head}*{tail}")
}

/// The card's rows: one per requirement, except that the columns of one family judged by the
/// same statistic and bound share a row (the tightest of them shown), with the failing ones
/// named below it, so a requirement on every watched pair is one line, not fifty.
fn requirement_rows(reqs: &[RequirementResult]) -> Vec<Vec<String>> {
    let mut groups: Vec<(String, Vec<&RequirementResult>)> = Vec::new();
    for q in reqs {
        let key = format!(
            "{}|{}|{}|{}|{}",
            family(&q.column),
            q.statistic,
            q.op,
            q.bound,
            q.unit
        );
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, v)) => v.push(q),
            None => groups.push((key, vec![q])),
        }
    }
    let mut rows = Vec::new();
    for (_, members) in groups {
        let tightest = members
            .iter()
            .min_by(|a, b| a.margin.total_cmp(&b.margin))
            .expect("a group has a member");
        if members.len() == 1 {
            rows.push(requirement_row(tightest));
            continue;
        }
        let failing: Vec<&&RequirementResult> = members.iter().filter(|q| !q.pass).collect();
        let mut row = requirement_row(tightest);
        row[0] = format!("{} ({} columns)", code(&pattern(&members)), members.len());
        row[1] = if failing.is_empty() {
            "pass".into()
        } else {
            format!("FAIL ({} of {})", failing.len(), members.len())
        };
        row[2] = format!("{}, tightest {}", row[2], code(&tightest.column));
        rows.push(row);
        let others: Vec<&&&RequirementResult> = failing
            .iter()
            .filter(|q| q.column != tightest.column)
            .collect();
        for q in others.iter().take(MAX_FAILING_LISTED) {
            rows.push(requirement_row(q));
        }
        let unlisted = others.len().saturating_sub(MAX_FAILING_LISTED);
        if unlisted > 0 {
            rows.push(vec![
                format!(
                    "... {} more failing: [Requirements](#requirements)",
                    unlisted
                ),
                String::new(),
                String::new(),
                String::new(),
                String::new(),
            ]);
        }
    }
    rows
}

fn requirement_row(q: &RequirementResult) -> Vec<String> {
    let (value, bound, margin) = if q.statistic == "failed runs" {
        (
            count(q.value as u64, "run", "runs"),
            format!("{} {}", q.op, q.bound),
            String::new(),
        )
    } else {
        let rel = if q.bound != 0.0 && q.bound.is_finite() {
            format!(" ({})", signed_pct(q.margin / q.bound.abs()))
        } else {
            String::new()
        };
        (
            format!("{} {}", q.statistic, with_unit(q.value, &q.unit)),
            format!("{} {}", q.op, with_unit(q.bound, &q.unit)),
            format!("{}{rel}", with_unit(q.margin, &q.unit)),
        )
    };
    vec![
        if q.statistic == "failed runs" {
            "failed runs".into()
        } else {
            code(&q.column)
        },
        if q.pass { "pass".into() } else { "FAIL".into() },
        value,
        bound,
        margin,
    ]
}

/// The headline risks: recontact per pair class, the worst load against its limit, the
/// primary body's touchdown, then each deployment box some run left (at most
/// [`MAX_RISKS`]).
fn risks(r: &Report) -> Vec<String> {
    let mut out = Vec::new();
    for kind in ["body-body", "body-line"] {
        if let Some(s) = recontact_risk(r, kind) {
            out.push(s);
        }
    }
    if let Some(s) = load_risk(r) {
        out.push(s);
    }
    if let Some(s) = touchdown_risk(r) {
        out.push(s);
    }
    out.extend(r.deploys.iter().filter_map(box_risk));
    out.truncate(MAX_RISKS);
    out
}

/// Recontact of one class of pairs: the most frequent recontact explained (which pair, after
/// which event, how deep, how fast), or the closest clear pair.
fn recontact_risk(r: &Report, kind: &str) -> Option<String> {
    let pairs: Vec<&PairReport> = r
        .recontact
        .iter()
        .filter(|p| p.kind == kind && p.n > 0)
        .collect();
    let class = if kind == "body-body" {
        "Recontact between bodies"
    } else {
        "Recontact of a body with a line"
    };
    let hit: Vec<&&PairReport> = pairs.iter().filter(|p| p.recontacts > 0).collect();
    let Some(p) = hit.iter().max_by(|a, b| {
        a.fraction
            .total_cmp(&b.fraction)
            .then(b.clearance_m.min.total_cmp(&a.clearance_m.min))
    }) else {
        let closest = pairs
            .iter()
            .filter(|p| p.clearance_m.min.is_finite())
            .min_by(|a, b| a.clearance_m.min.total_cmp(&b.clearance_m.min))?;
        let bound = pairs.iter().map(|p| p.upper95).fold(f64::NAN, f64::max);
        return Some(format!(
            "{class}: none in {} for the {} (each below {} at 95 % confidence); the closest, {} / {}, keeps {} clear.",
            count(pairs.iter().map(|p| p.n).max().unwrap_or(0), "run", "runs"),
            count(pairs.len() as u64, "watched pair", "watched pairs"),
            pct(bound),
            closest.a,
            closest.b,
            length(closest.clearance_m.min)
        ));
    };
    let depth = -p.clearance_m.min;
    let how_deep = if p.constant_clearance {
        format!(
            "{} inside in every run alike (the depth does not vary with the dispersions: it is the two shapes' own overlap, one passing through the other)",
            length(depth)
        )
    } else {
        format!(
            "up to {} inside (median clearance {})",
            length(depth),
            length(p.clearance_m.p50)
        )
    };
    let when = p.after_event.as_ref().map_or(String::new(), |e| {
        format!(
            ", {} s after `{}`{}",
            num(e.median_delay_s),
            e.event,
            if e.runs < p.recontacts {
                format!(" (in {} of them)", e.runs)
            } else {
                String::new()
            }
        )
    });
    let others = hit.len() - 1;
    Some(format!(
        "{class}: {} / {} in {} of {} ({}, 95 % interval [{}, {}]){when}, {how_deep}, at {} m/s median relative speed{}; docs/recontact.md explains the arming rule.",
        p.a,
        p.b,
        p.recontacts,
        count(p.n, "run", "runs"),
        pct(p.fraction),
        pct(p.ci95[0]),
        pct(p.ci95[1]),
        num(p.contact_speed_mps.p50),
        if others > 0 {
            format!(
                "; {} more",
                count(others as u64, "pair recontacts", "pairs recontact")
            )
        } else {
            String::new()
        }
    ))
}

/// The line whose peak comes closest to its limit (or the highest peak, when no limit is set).
fn load_risk(r: &Report) -> Option<String> {
    let limited = r.loads.iter().flat_map(|l| {
        l.margins
            .iter()
            .filter(|m| m.op == "<=" && m.bound.is_finite() && m.bound != 0.0)
            .map(move |m| (l, m))
    });
    if let Some((l, m)) = limited
        .min_by(|a, b| (a.1.margin / a.1.bound.abs()).total_cmp(&(b.1.margin / b.1.bound.abs())))
    {
        let side = if m.margin >= 0.0 { "below" } else { "OVER" };
        return Some(format!(
            "Worst load against its limit: {} {} {} kN (run {}), {} kN ({}) {side} the {} kN limit; p99 of its peak {} kN.",
            l.line,
            m.statistic,
            format_kilonewtons(m.value),
            m.worst_run.map_or("-".into(), |w| w.to_string()),
            format_kilonewtons(m.margin.abs()),
            pct((m.margin / m.bound).abs()),
            format_kilonewtons(m.bound),
            format_kilonewtons(l.peak_n.p99)
        ));
    }
    let l = r
        .loads
        .iter()
        .filter(|l| l.peak_n.max.is_finite())
        .max_by(|a, b| a.peak_n.max.total_cmp(&b.peak_n.max))?;
    Some(format!(
        "Highest line load: {} at {} kN (run {}; p99 {} kN); no requirement bounds it.",
        l.line,
        format_kilonewtons(l.peak_n.max),
        l.worst.first().map_or(0, |w| w.run_id),
        format_kilonewtons(l.peak_n.p99)
    ))
}

/// A deployment box that some run left: which side, by how much, in how many runs.
fn box_risk(x: &DeployReport) -> Option<String> {
    let e = x.envelope.as_ref()?;
    if e.outside.is_empty() {
        return None;
    }
    let n = e.inside + e.outside.len() as u64;
    let sides = e
        .sides
        .iter()
        .map(|s| {
            let f = |v: f64| {
                if s.side.starts_with('q') {
                    format!("{} Pa", num(v))
                } else {
                    num(v)
                }
            };
            format!(
                "{} {} in {} by up to {} (median {})",
                s.side,
                f(s.bound),
                count(s.runs, "run", "runs"),
                f(s.max_excess),
                f(s.median_excess)
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    Some(format!(
        "{} deploys outside \"{}\" in {} of {} ({}): {sides}.",
        x.body,
        e.label,
        e.outside.len(),
        count(n, "run", "runs"),
        pct(e.outside.len() as f64 / n as f64)
    ))
}

/// The primary body's touchdown: its ellipse against the target, or its scatter and speed.
fn touchdown_risk(r: &Report) -> Option<String> {
    let t = primary(r)?;
    let speed = format!("impact speed p99 {} m/s", num(t.speed_mps.p99));
    let scatter = match (
        t.ellipses_m.iter().find(|e| e.label == "99 %"),
        &t.no_ellipse,
    ) {
        (Some(e), _) => format!(
            "99 % ellipse {} x {} (semi-axes)",
            length(e.semi_major),
            length(e.semi_minor)
        ),
        (None, Some(why)) => format!(
            "downrange {} +- {} (1 sigma), {why}",
            length(t.downrange_m.mean),
            length(t.downrange_m.std)
        ),
        (None, None) => "no ellipse".into(),
    };
    let target = t.target.as_ref().map_or(String::new(), |g| {
        format!(
            "; mean {} from the target, which lies {} the 99 % ellipse",
            length(g.mean_miss_m),
            match g.inside_99 {
                Some(true) => "inside",
                Some(false) => "OUTSIDE",
                None => "not comparable with",
            }
        )
    });
    Some(format!(
        "Touchdown of {} ({}): {scatter}; {speed}{target}.",
        t.body,
        count(t.n as u64, "run", "runs")
    ))
}

/// The primary body's touchdown (the one the target applies to, else the first).
pub(super) fn primary(r: &Report) -> Option<&TouchdownReport> {
    r.touchdown
        .iter()
        .find(|t| t.target.is_some())
        .or(r.touchdown.first())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn verdict(column: &str, bound: f64, value: f64) -> RequirementResult {
        RequirementResult {
            what: column.into(),
            pass: value <= bound,
            column: column.into(),
            unit: "N".into(),
            statistic: "max".into(),
            value,
            op: "<=".into(),
            bound,
            margin: bound - value,
            n: 10,
            worst_run: Some(1),
        }
    }

    #[test]
    fn a_family_of_columns_shares_one_row_and_its_failures_are_named() {
        let mut reqs = vec![
            verdict("line.supersonic_riser.peak_n", 170e3, 140e3),
            verdict("line.subsonic_riser.peak_n", 170e3, 90e3),
        ];
        reqs.extend(
            (1..=6).map(|i| verdict(&format!("line.b_{i}.peak_n"), 85e3, 80e3 + 2e3 * i as f64)),
        );
        let rows = requirement_rows(&reqs);
        assert_eq!(rows[0][0], "`line.*_riser.peak_n` (2 columns)");
        assert_eq!(rows[0][1], "pass");
        assert!(
            rows[0][2].contains("tightest `line.supersonic_riser.peak_n`"),
            "{:?}",
            rows[0]
        );
        // bridles 3-6 fail: the row names the tightest (6), then 3 of the others, then a count
        assert_eq!(rows[1][0], "`line.b_*.peak_n` (6 columns)");
        assert_eq!(rows[1][1], "FAIL (4 of 6)");
        assert!(rows[1][2].contains("`line.b_6.peak_n`"), "{:?}", rows[1]);
        assert_eq!(
            rows[2..5].iter().map(|r| r[0].as_str()).collect::<Vec<_>>(),
            [
                "`line.b_3.peak_n`",
                "`line.b_4.peak_n`",
                "`line.b_5.peak_n`"
            ]
        );
        assert_eq!(rows.len(), 5, "{rows:?}");
        // one more failing than listed is counted
        reqs.push(verdict("line.b_7.peak_n", 85e3, 99e3));
        let rows = requirement_rows(&reqs);
        assert_eq!(
            rows.last().unwrap()[0],
            "... 1 more failing: [Requirements](#requirements)"
        );
    }
}
