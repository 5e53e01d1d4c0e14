//! Recontact probabilities, line loads against their limits, deployment conditions against the
//! qualification box.

use super::*;

pub(super) fn recontact(t: &Table) -> Vec<PairReport> {
    let mut out = Vec::new();
    for name in t
        .names()
        .filter(|n| n.starts_with("recontact.") && n.ends_with(".min_clearance_m"))
    {
        let mid = &name["recontact.".len()..name.len() - ".min_clearance_m".len()];
        let Some((a, b)) = mid.split_once('.') else {
            continue;
        };
        let v = t.values(name);
        let time = t.finite(&format!("recontact.{mid}.time_s"));
        let n = v.len() as u64;
        let k = v.iter().filter(|x| x.1 < 0.0).count() as u64;
        let (ci95, upper95) = if n > 0 {
            (
                st::clopper_pearson(k, n, 0.95).into(),
                st::binomial_upper_bound(k, n, 0.95),
            )
        } else {
            ([f64::NAN; 2], f64::NAN)
        };
        let statement = if n == 0 {
            "no run observed this pair".to_string()
        } else if k == 0 {
            format!(
                "0 of {n} runs recontact: probability below {} at 95 % confidence",
                pct(upper95)
            )
        } else {
            format!(
                "{k} of {n} runs recontact ({}): probability in [{}, {}] at 95 % confidence",
                pct(k as f64 / n as f64),
                pct(ci95[0]),
                pct(ci95[1])
            )
        };
        let values: Vec<f64> = v.iter().map(|x| x.1).collect();
        let speed = t.finite(&format!("recontact.{mid}.relative_speed_mps"));
        // speeds of the runs that did recontact: how hard the contacts were
        let contact_speed: Vec<f64> = t
            .pairs(name, &format!("recontact.{mid}.relative_speed_mps"))
            .into_iter()
            .filter(|(_, c, _)| *c < 0.0)
            .map(|(_, _, s)| s)
            .collect();
        out.push(PairReport {
            a: a.into(),
            b: b.into(),
            // `canopy report` does not read the kind text (memory); every body has touchdown
            // columns and no line does, which tells the kind as well
            kind: if t.has(&canopy_summary::columns::touchdown(b, "speed_mps")) {
                "body-body"
            } else {
                "body-line"
            }
            .into(),
            column: name.into(),
            n,
            recontacts: k,
            fraction: if n > 0 { k as f64 / n as f64 } else { f64::NAN },
            ci95,
            upper95,
            statement,
            clearance_m: stats(&values),
            time_s: stats(&time),
            relative_speed_mps: stats(&speed),
            contact_speed_mps: stats(&contact_speed),
            worst: t.extremes(&v, false, WORST),
            after_event: (k > 0).then(|| after_event(t, mid)).flatten(),
            constant_clearance: st::is_noise_spread(&values),
        });
    }
    out
}

/// The event a pair's recontacts follow most often: in each recontacting run, the last event
/// at or before its closest approach.
fn after_event(t: &Table, pair: &str) -> Option<AfterEvent> {
    let contact = t.pairs(
        &format!("recontact.{pair}.min_clearance_m"),
        &format!("recontact.{pair}.time_s"),
    );
    let rows: std::collections::HashMap<u64, f64> = contact
        .iter()
        .filter(|(_, c, _)| *c < 0.0)
        .map(|(id, _, time)| (*id, *time))
        .collect();
    let events = names_between(t, "event.", ".time_s");
    // per recontacting run: (event, delay) of the latest event not after the approach
    let mut last: std::collections::HashMap<u64, (usize, f64)> = std::collections::HashMap::new();
    for (e, name) in events.iter().enumerate() {
        for (id, time) in t.values(&canopy_summary::columns::event_time(name)) {
            let Some(approach) = rows.get(&id) else {
                continue;
            };
            let delay = approach - time;
            if delay >= 0.0 && last.get(&id).is_none_or(|(_, d)| delay < *d) {
                last.insert(id, (e, delay));
            }
        }
    }
    let mut counts = vec![0u64; events.len()];
    for (e, _) in last.values() {
        counts[*e] += 1;
    }
    let (best, runs) = counts
        .iter()
        .enumerate()
        .max_by_key(|(i, c)| (**c, std::cmp::Reverse(*i)))?;
    if *runs == 0 {
        return None;
    }
    let mut delays: Vec<f64> = last
        .values()
        .filter(|(e, _)| *e == best)
        .map(|(_, d)| *d)
        .collect();
    delays.sort_by(f64::total_cmp);
    Some(AfterEvent {
        event: events[best].clone(),
        runs: *runs,
        median_delay_s: st::percentile(&delays, 50.0),
    })
}

/// The sides of a deployment box that runs crossed, and by how much.
fn envelope_sides(pts: &[(u64, f64, f64)], e: &canopy_summary::DeployEnvelope) -> Vec<EnvelopeSide> {
    let sides = [
        ("Mach above", e.mach[1], 1.0, true),
        ("Mach below", e.mach[0], -1.0, true),
        ("q above", e.dynamic_pressure_pa[1], 1.0, false),
        ("q below", e.dynamic_pressure_pa[0], -1.0, false),
    ];
    sides
        .iter()
        .filter_map(|(side, bound, sign, mach)| {
            let mut excess: Vec<f64> = pts
                .iter()
                .map(|p| sign * (if *mach { p.1 } else { p.2 } - bound))
                .filter(|x| *x > 0.0)
                .collect();
            if excess.is_empty() {
                return None;
            }
            excess.sort_by(f64::total_cmp);
            Some(EnvelopeSide {
                side: side.to_string(),
                bound: *bound,
                runs: excess.len() as u64,
                max_excess: excess[excess.len() - 1],
                median_excess: st::percentile(&excess, 50.0),
            })
        })
        .collect()
}

/// A probability as a percentage with enough digits to be read.
pub(crate) fn pct(p: f64) -> String {
    let x = 100.0 * p;
    if !x.is_finite() {
        "n/a".into()
    } else if x == 0.0 {
        "0 %".into()
    } else if x < 0.01 {
        format!("{x:.2e} %")
    } else if x < 1.0 {
        format!("{x:.3} %")
    } else {
        format!("{x:.2} %")
    }
}

pub(super) fn loads(t: &Table, reqs: &[RequirementResult]) -> Vec<LineReport> {
    names_between(t, "line.", ".peak_n")
        .into_iter()
        .map(|line| {
            let c = |s: &str| format!("line.{line}.{s}");
            let peak = t.values(&c("peak_n"));
            let prefix = format!("line.{line}.");
            LineReport {
                snatch_n: stats(&t.finite(&c("snatch_peak_n"))),
                opening_n: stats(&t.finite(&c("opening_peak_n"))),
                peak_n: stats(&peak.iter().map(|x| x.1).collect::<Vec<_>>()),
                // load requirements only (a line's times have requirements in seconds)
                margins: reqs
                    .iter()
                    .filter(|r| r.column.starts_with(&prefix) && r.unit == "N")
                    .cloned()
                    .collect(),
                worst: t.extremes(&peak, true, WORST),
                line,
            }
        })
        .collect()
}

pub(super) fn deploys(input: &Input, t: &Table) -> Vec<DeployReport> {
    names_between(t, "deploy.", ".mach")
        .into_iter()
        .map(|body| {
            let c = |s: &str| format!("deploy.{body}.{s}");
            let envelope = input
                .settings
                .deploy_envelopes
                .iter()
                .find(|e| e.body == body)
                .map(|e| {
                    let pts = t.pairs(&c("mach"), &c("dynamic_pressure_pa"));
                    let inside = |m: f64, q: f64| {
                        m >= e.mach[0]
                            && m <= e.mach[1]
                            && q >= e.dynamic_pressure_pa[0]
                            && q <= e.dynamic_pressure_pa[1]
                    };
                    let outside: Vec<(u64, f64)> = pts
                        .iter()
                        .filter(|p| !inside(p.1, p.2))
                        .map(|p| (p.0, p.1))
                        .collect();
                    let n = pts.len() as u64;
                    EnvelopeReport {
                        sides: envelope_sides(&pts, e),
                        label: e.label.clone(),
                        mach: e.mach,
                        dynamic_pressure_pa: e.dynamic_pressure_pa,
                        inside: n - outside.len() as u64,
                        outside_upper95: if n > 0 {
                            st::binomial_upper_bound(outside.len() as u64, n, 0.95)
                        } else {
                            f64::NAN
                        },
                        outside: Runs {
                            runs: outside,
                            replay_prefix: t.replay_prefix(),
                        },
                    }
                });
            DeployReport {
                mach: stats(&t.finite(&c("mach"))),
                dynamic_pressure_pa: stats(&t.finite(&c("dynamic_pressure_pa"))),
                altitude_m: stats(&t.finite(&c("altitude_m"))),
                time_s: stats(&t.finite(&c("time_s"))),
                envelope,
                body,
            }
        })
        .collect()
}
