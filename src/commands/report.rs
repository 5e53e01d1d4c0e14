//! `canopy report`: a campaign directory's part files into the review report.

use crate::failure::{Failure, input, output};
use crate::outputs::{replace_dir, temp_sibling};
use anyhow::anyhow;
use canopy_summary::check as req;
use std::path::{Path, PathBuf};

/// `canopy report DIR [--out OUT] [--scenario FILE]`.
pub fn report(
    dir: &Path,
    out: Option<PathBuf>,
    scenario: Option<PathBuf>,
    quiet: bool,
) -> Result<(), Failure> {
    if super::sweep::is_sweep(dir) {
        return super::sweep::report(dir, out, quiet);
    }
    let out = out.unwrap_or_else(|| dir.join("report"));
    guard_output(dir, &out)?;
    // each kept column is copied once into a scratch file beside the output and the analyses
    // read the columns they need when they need them, so a 10^6-run campaign is never held
    // whole; the report uses every number but not the per-pair `kind` text, the `end` reason
    // or a subset row's coordinates. The scratch directory goes when `table` is dropped.
    let mut scratch = temp_sibling(&out).into_os_string();
    scratch.push("-columns");
    let scratch = PathBuf::from(scratch);
    // made here, so that an output that cannot be written fails as one (exit 3)
    std::fs::create_dir_all(&scratch).map_err(|e| output(anyhow!("{}: {e}", scratch.display())))?;
    let table = canopy_summary::column_store::CampaignColumns::open(
        dir,
        &|name| {
            !((name.starts_with("recontact.")
                && name.ends_with(&format!(".{}", canopy_summary::columns::RECONTACT_KIND)))
                || name == canopy_summary::columns::END
                || name.starts_with(canopy_summary::columns::NORMAL_PREFIX))
        },
        &scratch,
    )
    .map_err(|e| input(anyhow!(e)))?;
    // the manifest is absent in a directory of shards not yet merged; only its date is used
    let manifest_path = dir.join("manifest.json");
    let manifest = match manifest_path.exists() {
        true => Some(canopy_campaign::Manifest::read(&manifest_path).map_err(|e| input(anyhow!(e)))?),
        false => None,
    };
    let subset = match (table.meta("canopy.method"), &manifest) {
        (Some("subset"), Some(m)) => Some(super::subset::estimate_of(m).ok_or_else(|| {
            input(anyhow!(
                "{}: a subset-simulation campaign whose manifest has no finished estimate (run the same `canopy run --method subset` again to finish it)",
                dir.display()
            ))
        })?),
        _ => None,
    };
    let finished_utc = manifest.as_ref().and_then(|m| {
        m.finished_utc
            .clone()
            .or_else(|| m.merge.as_ref().map(|r| r.merged_utc.clone()))
    });
    let mut notes = Vec::new();
    if !dir.join("manifest.json").exists() {
        notes.push(format!("{} has no manifest.json (shards not merged yet?): the replay commands work after `{} merge {}`", dir.display(), crate::shell::command_name(), dir.display()));
    }
    // requirements, envelopes and target of the scenario as the campaign's overrides left it
    let overrides =
        crate::inputs::overrides_of_metadata(table.meta(canopy_summary::provenance::key::OVERRIDES))?;
    let (requirements, settings) = scenario_for_report(
        dir,
        manifest.as_ref(),
        scenario.as_deref(),
        &overrides,
        &mut notes,
    )?;
    let input_data = canopy_report::Input {
        table: (&table).into(),
        metadata: table.metadata(),
        parts: table.parts(),
        campaign_dir: dir.display().to_string(),
        command: crate::shell::command_name(),
        requirements,
        settings,
        notes,
        finished_utc,
        generated_utc: canopy_campaign::time::now_rfc3339(),
        report_version: crate::build_identity::build().id,
        subset,
    };
    let tmp = temp_sibling(&out);
    let result = canopy_report::write(&input_data, &tmp);
    let report = match result {
        Ok(r) => r,
        Err(e) => {
            let _ = std::fs::remove_dir_all(&tmp);
            return Err(output(anyhow!(e)));
        }
    };
    replace_dir(&tmp, &out).map_err(output)?;
    if !quiet {
        say_block!(console_summary(&report, &out));
    }
    Ok(())
}

/// "1 run", "2 runs".
fn plural(n: u64, one: &str, many: &str) -> String {
    if n == 1 {
        format!("1 {one}")
    } else {
        format!("{n} {many}")
    }
}

/// The few lines `report` prints (a dozen at most): the counts, the verdict, what failed, the
/// recontacts in one line; the full lists are in the files it names.
fn console_summary(report: &canopy_report::Report, out: &Path) -> String {
    use std::fmt::Write;
    const MAX_NOTES: usize = 3;
    const MAX_FAILING: usize = 3;
    let h = &report.header;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "report of {} ({} ok, {} failed, {}) -> {}",
        plural(h.runs_covered, "run", "runs"),
        h.counts.ok,
        h.counts.failed,
        plural(h.parts as u64, "part file", "part files"),
        out.join("index.html").display()
    );
    for n in h.notes.iter().take(MAX_NOTES) {
        let _ = writeln!(s, "note: {n}");
    }
    if h.notes.len() > MAX_NOTES {
        let _ = writeln!(s, "note: {} more in the report", h.notes.len() - MAX_NOTES);
    }
    if let Some(sub) = &report.subset {
        let _ = writeln!(s, "subset simulation: {}", sub.statement);
    }
    let failing: Vec<_> = report.requirements.iter().filter(|r| !r.pass).collect();
    let _ = writeln!(
        s,
        "requirements: {} of {} checks pass",
        report.requirements.len() - failing.len(),
        report.requirements.len()
    );
    for f in failing.iter().take(MAX_FAILING) {
        let _ = writeln!(s, "  FAIL {}", f.what);
    }
    if failing.len() > MAX_FAILING {
        let _ = writeln!(s, "  ... {} more failing (summary.md)", failing.len() - MAX_FAILING);
    }
    let hit: Vec<_> = report.recontact.iter().filter(|p| p.recontacts > 0).collect();
    if let Some(worst) = hit.iter().max_by(|a, b| a.fraction.total_cmp(&b.fraction)) {
        let _ = writeln!(
            s,
            "recontact: {} of {} watched pairs recontact in some run; most often {} / {}: {}",
            hit.len(),
            report.recontact.len(),
            worst.a,
            worst.b,
            worst.statement
        );
    } else if !report.recontact.is_empty() {
        let _ = writeln!(
            s,
            "recontact: {}",
            match report.recontact.len() {
                1 => "the one watched pair recontacts in no run".to_string(),
                n => format!("none of the {n} watched pairs recontacts in any run"),
            }
        );
    }
    let _ = writeln!(
        s,
        "every pair, load, deployment and touchdown: {} (and report.json)",
        out.join("summary.md").display()
    );
    s
}

/// The output directory is replaced whole, so it must be neither the campaign, nor inside its
/// part files, nor above it, nor some other directory that happens to exist: only a previous
/// report (it holds `report.json`) is replaced.
fn guard_output(dir: &Path, out: &Path) -> Result<(), Failure> {
    let abs = |p: &Path| -> PathBuf {
        // the deepest existing ancestor resolved, the rest appended (the output may not exist)
        let mut head = p.to_path_buf();
        let mut tail = Vec::new();
        while !head.as_os_str().is_empty() && head.canonicalize().is_err() {
            tail.push(
                head.file_name()
                    .map(|n| n.to_os_string())
                    .unwrap_or_default(),
            );
            head.pop();
        }
        let mut r = if head.as_os_str().is_empty() {
            std::env::current_dir().unwrap_or_default()
        } else {
            head.canonicalize().unwrap_or(head)
        };
        r.extend(tail.iter().rev());
        r
    };
    let (d, o) = (abs(dir), abs(out));
    if d.starts_with(&o) || o.starts_with(d.join("summary")) {
        return Err(input(anyhow!(
            "--out {} would replace the campaign {} (or its part files); choose another directory",
            out.display(),
            dir.display()
        )));
    }
    let nonempty = std::fs::read_dir(out)
        .map(|mut r| r.next().is_some())
        .unwrap_or(false);
    if nonempty && !out.join("report.json").exists() {
        return Err(input(anyhow!(
            "{} exists and is not a canopy report (no report.json); refusing to replace it",
            out.display()
        )));
    }
    Ok(())
}

/// The requirements and report settings: from the campaign's own copy of its scenario, or from
/// `--scenario FILE`, which is compared with the campaign's recorded input hashes and, when it
/// differs, named in the report as a different model than the one the campaign ran.
fn scenario_for_report(
    dir: &Path,
    manifest: Option<&canopy_campaign::Manifest>,
    scenario: Option<&Path>,
    overrides: &[canopy_dispersion::Override],
    notes: &mut Vec<String>,
) -> Result<(Vec<req::Requirement>, canopy_config::ReportSettings), Failure> {
    // the manifest, or (shards not merged yet) a shard's, records the stored copy
    let shard_manifest = || {
        let mut names: Vec<PathBuf> = std::fs::read_dir(dir)
            .ok()?
            .flatten()
            .map(|e| e.path())
            .filter(|p| {
                p.file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with("manifest-shard-"))
            })
            .collect();
        names.sort();
        names
            .first()
            .and_then(|p| canopy_campaign::Manifest::read(p).ok())
    };
    let recorded = manifest.cloned().or_else(shard_manifest);
    if let Some(file) = scenario {
        let loaded = crate::inputs::load_overridden(file, overrides).map_err(input)?;
        if recorded
            .as_ref()
            .is_none_or(|m| m.scenario_inputs_sha256 != loaded.inputs_sha256())
        {
            notes.push(format!(
                "a different model: requirements, envelopes and target from {}, whose inputs (SHA-256 {}) are not the ones the campaign ran{}",
                file.display(),
                loaded.inputs_sha256(),
                recorded.as_ref().map_or(String::new(), |m| format!(" ({})", m.scenario_inputs_sha256))
            ));
        }
        return scenario_context(file, &loaded);
    }
    let Some(m) = recorded else {
        notes.push("no manifest records the campaign's inputs, so requirements, envelopes and target are not shown".into());
        return Ok(Default::default());
    };
    let inputs = super::check::stored(dir, &m)?;
    scenario_context(&inputs.scenario_file, inputs.source.base())
}

fn scenario_context(
    file: &Path,
    loaded: &canopy_config::LoadedScenario,
) -> Result<(Vec<req::Requirement>, canopy_config::ReportSettings), Failure> {
    let reqs = match &loaded.requirements {
        Some(v) => req::parse(v).map_err(|e| input(anyhow!("{}: {e}", file.display())))?,
        None => Vec::new(),
    };
    Ok((reqs, loaded.report.clone()))
}
