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
            r.requirements.iter().map(requirement_row).collect(),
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
            format!("; {} more", count(others as u64, "pair recontacts", "pairs recontact"))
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
    if let Some((l, m)) = limited.min_by(|a, b| {
        (a.1.margin / a.1.bound.abs()).total_cmp(&(b.1.margin / b.1.bound.abs()))
    }) {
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
    let scatter = match (t.ellipses_m.iter().find(|e| e.label == "99 %"), &t.no_ellipse) {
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
