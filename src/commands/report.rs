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
        if scenario.is_some() {
            return Err(input(anyhow!(
                "--scenario does not apply to a sweep directory: each point is judged by its own overridden scenario"
            )));
        }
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
    let recorded = table.meta("canopy.scenario_file").map(PathBuf::from);
    // requirements, envelopes and target of the scenario as the campaign's overrides left it
    let overrides =
        crate::inputs::overrides_of_metadata(table.meta(canopy_summary::provenance::key::OVERRIDES))?;
    if !overrides.is_empty() {
        let list: Vec<String> = overrides.iter().map(|o| format!("--set {o}")).collect();
        notes.push(format!("the campaign ran the scenario with {}", list.join(" ")));
    }
    let (requirements, settings) = match (&scenario, &recorded) {
        // a scenario named on the command line must load
        (Some(file), _) => {
            let loaded = crate::inputs::load_overridden(file, &overrides).map_err(input)?;
            if table.meta("canopy.scenario_sha256")
                != Some(canopy_summary::sha256_hex(&loaded.text).as_str())
            {
                notes.push(format!("requirements, envelopes and target from {}, which differs from the scenario the campaign ran", file.display()));
            }
            scenario_context(file, &loaded)?
        }
        (None, Some(file)) => match crate::inputs::load_overridden(file, &overrides) {
            Ok(loaded)
                if table.meta("canopy.scenario_sha256")
                    == Some(canopy_summary::sha256_hex(&loaded.text).as_str()) =>
            {
                scenario_context(file, &loaded)?
            }
            Ok(_) => {
                notes.push(format!("{} has changed since the campaign ran, so its requirements, envelopes and target are not shown (name a scenario with --scenario to use one)", file.display()));
                Default::default()
            }
            Err(e) => {
                notes.push(format!("scenario file not readable here ({e}); requirements, envelopes and target are not shown"));
                Default::default()
            }
        },
        (None, None) => Default::default(),
    };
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
        let h = &report.header;
        say!(
            "report of {} runs ({} ok, {} failed, {} part files) -> {}",
            h.runs_covered,
            h.counts.ok,
            h.counts.failed,
            h.parts,
            out.join("index.html").display()
        );
        for n in &h.notes {
            say!("note: {n}");
        }
        if let Some(s) = &report.subset {
            say!("subset simulation: {}", s.statement);
        }
        for p in &report.recontact {
            say!("recontact {} / {}: {}", p.a, p.b, p.statement);
        }
        let failing = report.requirements.iter().filter(|r| !r.pass).count();
        say!(
            "requirements: {} of {} checks pass",
            report.requirements.len() - failing,
            report.requirements.len()
        );
    }
    Ok(())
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
