//! The report's opening: provenance, headlines, requirements and failed runs.

use super::subset::is_key;
use super::*;

/// Title, the verdict card, notes, contents and headlines.
pub(super) fn header(r: &Report, d: &mut Vec<Block>) {
    let h = &r.header;
    let title = if h.scenario.is_empty() {
        "canopy campaign report".to_string()
    } else {
        format!("canopy campaign report: {}", h.scenario)
    };
    d.push(Block::Heading(1, title, "top".into()));
    super::verdict::card(r, d);
    if !h.notes.is_empty() {
        d.push(Block::List(
            h.notes.iter().map(|n| format!("Note: {n}")).collect(),
        ));
    }
    let mut contents = Vec::new();
    if r.figures.iter().any(is_key) {
        contents.push("[Figures](#figures)".to_string());
    }
    if r.subset.is_some() {
        contents.push("[Rare event: subset simulation](#subset)".to_string());
    }
    contents.extend([
        "[Requirements](#requirements)".to_string(),
        format!("[Failed runs](#failed-runs) ({})", r.failed_runs.len()),
        "[Recontact](#recontact)".into(),
        "[Loads](#loads)".into(),
        "[Deployment](#deployment)".into(),
        "[Touchdown](#touchdown)".into(),
        "[Sensitivity](#sensitivity)".into(),
        "[Convergence](#convergence)".into(),
        "[Method](#method)".into(),
        "[Provenance](#provenance)".into(),
    ]);
    d.push(Block::List(contents));
    d.push(Block::Heading(2, "Headlines".into(), "headlines".into()));
    d.push(Block::List(headlines(r)));
}

/// Where the campaign came from: its inputs and their hashes, seed, builds and dates (at the
/// end of the page: a reviewer checks it, a reader starts from the verdict).
pub(super) fn provenance(r: &Report, d: &mut Vec<Block>) {
    let h = &r.header;
    d.push(Block::Heading(2, "Provenance".into(), "provenance".into()));
    let covered = match h.campaign_runs {
        Some(total) if h.partial => format!("{} of {total} (partial campaign)", h.runs_covered),
        Some(total) => format!("{} of {total}", h.runs_covered),
        None => h.runs_covered.to_string(),
    };
    let opt = |o: &Option<String>| o.clone().unwrap_or_else(|| "none".into());
    let rows = vec![
        vec![
            "scenario".into(),
            format!("{} ({})", h.scenario, code(&h.scenario_file)),
        ],
        vec!["scenario SHA-256".into(), code(&h.scenario_sha256)],
        vec![
            "scenario inputs SHA-256 (the file and its tables)".into(),
            h.scenario_inputs.as_deref().map_or("n/a".into(), |l| {
                l.lines().map(code).collect::<Vec<_>>().join("; ")
            }),
        ],
        vec![
            "dispersions".into(),
            h.dispersions_file
                .as_deref()
                .map_or("none (nominal runs)".into(), code),
        ],
        vec![
            "dispersions SHA-256".into(),
            h.dispersions_sha256.as_deref().map_or("none".into(), code),
        ],
        vec![
            "seed".into(),
            h.seed.map_or("n/a".into(), |s| s.to_string()),
        ],
        vec!["runs covered".into(), covered],
        vec!["part files".into(), h.parts.to_string()],
        vec![
            "status".into(),
            format!("{} ok, {} failed", h.counts.ok, h.counts.failed),
        ],
        vec![
            "canopy build (campaign / report)".into(),
            format!(
                "{} / {}",
                opt(&h
                    .campaign_build
                    .clone()
                    .or(h.campaign_canopy_version.clone())),
                h.report_canopy_version
            ),
        ],
        vec!["campaign finished".into(), opt(&h.campaign_finished_utc)],
        vec!["report written".into(), h.generated_utc.clone()],
        vec!["campaign directory".into(), code(&h.campaign_dir)],
    ];
    d.push(Block::Para("The campaign directory holds its own copy of these inputs (`inputs/`), which `check`, `replay` and `report` read.".into()));
    d.push(Block::Table(vec!["".into(), "".into()], rows));
}

/// The requirements section.
pub(super) fn requirements(r: &Report, d: &mut Vec<Block>) {
    d.push(Block::Heading(
        2,
        "Requirements".into(),
        "requirements".into(),
    ));
    if r.requirements.is_empty() {
        d.push(Block::Para(
            "The scenario states no requirements (or its file was not available).".into(),
        ));
    } else {
        let failed = r.requirements.iter().filter(|x| !x.pass).count();
        d.push(Block::Para(format!(
            "{} of {} requirement checks pass over the ok runs; a failed run counts against none of them and is listed below.",
            r.requirements.len() - failed,
            r.requirements.len()
        )));
        let rows = r
            .requirements
            .iter()
            .map(|q| {
                // a count of failed runs reads "0 runs"; a dimensionless quantity has no unit
                let unit = if q.statistic == "failed runs" {
                    " runs".to_string()
                } else if matches!(q.unit.as_str(), "1" | "") {
                    String::new()
                } else {
                    format!(" {}", q.unit)
                };
                vec![
                    code(&q.column),
                    q.statistic.clone(),
                    format!("{}{unit}", num(q.value)),
                    format!("{} {}{unit}", q.op, num(q.bound)),
                    format!("{}{unit}", num(q.margin)),
                    if q.pass { "pass".into() } else { "FAIL".into() },
                    q.worst_run.map_or("".into(), |w| w.to_string()),
                ]
            })
            .collect();
        d.push(Block::Table(
            [
                "column",
                "statistic",
                "value",
                "bound",
                "margin",
                "verdict",
                "worst run",
            ]
            .map(String::from)
            .to_vec(),
            rows,
        ));
    }
}

/// The failed runs section.
pub(super) fn failed_runs(r: &Report, d: &mut Vec<Block>) {
    let h = &r.header;
    d.push(Block::Heading(
        2,
        "Failed runs".into(),
        "failed-runs".into(),
    ));
    if r.failed_runs.is_empty() {
        d.push(Block::Para(format!(
            "No run failed ({} runs covered).",
            h.runs_covered
        )));
    } else {
        let mut p = format!(
            "{} runs failed; each is replayed alone by its command.",
            r.failed_runs.len()
        );
        if r.failed_runs.len() > MAX_LISTED {
            let _ = write!(
                p,
                " The first {MAX_LISTED} are listed; report.json has them all."
            );
        }
        d.push(Block::Para(p));
        let rows = r
            .failed_runs
            .iter()
            .take(MAX_LISTED)
            .map(|f| vec![f.run_id.to_string(), f.reason.clone(), code(&f.replay)])
            .collect();
        d.push(Block::Table(
            ["run", "reason", "replay"].map(String::from).to_vec(),
            rows,
        ));
    }
}
