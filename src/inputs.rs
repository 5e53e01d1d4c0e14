//! What a campaign command reads before it runs: its arguments, and the dispersion file and
//! scenario they name (or the defaults they imply).

use crate::failure::{Failure, default_unreadable, input};
use crate::DEFAULT_DISPERSIONS;
use anyhow::anyhow;
use std::path::{Path, PathBuf};

/// Arguments of `canopy run`.
#[derive(Clone)]
pub struct RunArgs {
    pub scenario: Option<PathBuf>,
    pub dispersions: Option<PathBuf>,
    pub runs: u64,
    pub seed: u64,
    pub threads: Option<usize>,
    pub out: PathBuf,
    pub batch_size: u64,
    pub force: bool,
    pub check: bool,
    pub quiet: bool,
    pub shard: Option<(u64, u64)>,
    pub max_run_wall_s: Option<f64>,
    /// `--set PATH=VALUE`, in the order given.
    pub overrides: Vec<canopy_dispersion::Override>,
}

/// Parses `I/N`.
pub fn parse_shard(s: &str) -> Result<(u64, u64), String> {
    let (i, n) = s.split_once('/').ok_or("expected I/N, e.g. 0/4")?;
    let (i, n) = (
        i.trim().parse::<u64>().map_err(|e| e.to_string())?,
        n.trim().parse::<u64>().map_err(|e| e.to_string())?,
    );
    if n == 0 || i >= n {
        return Err(format!("shard {i}/{n}: need 0 <= I < N"));
    }
    Ok((i, n))
}

/// The dispersion file a campaign uses, loaded, and a note saying how it was chosen when the
/// command did not name it: with a scenario alone, the file in `dispersions/` (beside the
/// scenario's folder, or in the working directory) whose `scenario:` names that scenario (one
/// with the scenario's own file name first, when several do; refused when none does or the
/// choice is ambiguous), never another scenario's file; with neither, the default
/// `dispersions/mars-smart-lander.yaml` relative to the working directory.
pub fn resolve_dispersions(
    scenario: Option<&Path>,
    dispersions: Option<&Path>,
) -> Result<(canopy_dispersion::DispersionFile, Option<String>), Failure> {
    if let Some(d) = dispersions {
        return Ok((canopy_dispersion::load_dispersions(d).map_err(input)?, None));
    }
    let Some(scenario) = scenario else {
        let d =
            canopy_dispersion::load_dispersions(Path::new(DEFAULT_DISPERSIONS)).map_err(|e| {
                if e.line == 0 && e.file == Path::new(DEFAULT_DISPERSIONS) {
                    default_unreadable(
                        "dispersion file",
                        DEFAULT_DISPERSIONS,
                        "pass --dispersions FILE (and a SCENARIO, if the file names none you have)",
                        e,
                    )
                } else {
                    input(e)
                }
            })?;
        let note = format!(
            "dispersions: {DEFAULT_DISPERSIONS} (the default, relative to the working directory; --dispersions FILE for another)"
        );
        return Ok((d, Some(note)));
    };
    // the scenario must exist before its dispersion file is looked for
    canopy_config::read_text(scenario).map_err(input)?;
    let chosen = match canopy_dispersion::find_for_scenario(scenario) {
        Ok(chosen) => chosen,
        Err((dirs, found)) => {
            let looked = dirs
                .iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", ");
            let why = if found.is_empty() {
                format!(
                    "no dispersion file names it (looked for `scenario:` naming it in the *.yaml files of {looked})"
                )
            } else {
                format!(
                    "{} dispersion files name it ({}), and none is the one",
                    found.len(),
                    found
                        .iter()
                        .map(|f| f.display().to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            };
            return Err(input(anyhow!(
                "{}: no --dispersions given, and {why}; pass --dispersions FILE (a dispersion file names its scenario with `scenario:`; see dispersions/single-chute-descent.yaml for one)",
                scenario.display()
            )));
        }
    };
    let d = canopy_dispersion::load_dispersions(&chosen).map_err(input)?;
    let note = format!(
        "dispersions: {} (the file that names {}; --dispersions FILE for another)",
        chosen.display(),
        scenario.display()
    );
    Ok((d, Some(note)))
}

/// The dispersions a campaign draws from (saying which, unless quiet, when they were found by
/// the scenario's name) and the scenario source they apply to, checked against each other.
pub fn load_inputs(
    a: &RunArgs,
) -> Result<
    (
        canopy_dispersion::DispersionFile,
        canopy_config::ScenarioSource,
    ),
    Failure,
> {
    let (disp, note) = resolve_dispersions(a.scenario.as_deref(), a.dispersions.as_deref())?;
    if let (Some(note), false) = (&note, a.quiet) {
        eprintln!("{note}");
    }
    let scenario_path = a.scenario.clone().unwrap_or_else(|| disp.scenario.clone());
    let source = canopy_config::load_source(&scenario_path).map_err(input)?;
    let (source, disp) =
        canopy_dispersion::apply_overrides(source, Some(disp), &a.overrides).map_err(input)?;
    let disp = disp.expect("given a dispersion file, overriding keeps one");
    disp.check_against(&source.document).map_err(input)?;
    Ok((disp, source))
}

/// Parses `--set PATH=VALUE` (clap's value parser).
pub fn parse_override(s: &str) -> Result<canopy_dispersion::Override, String> {
    canopy_dispersion::Override::parse(s)
}

/// Overrides as a campaign recorded them (`PATH=VALUE` texts), parsed again.
pub fn recorded_overrides(records: &[String]) -> Result<Vec<canopy_dispersion::Override>, Failure> {
    records
        .iter()
        .map(|r| canopy_dispersion::Override::parse(r))
        .collect::<Result<_, _>>()
        .map_err(|e| input(anyhow!("a recorded override: {e}")))
}

/// The overrides a part file's provenance records (`canopy.overrides`, a JSON list), parsed.
pub fn overrides_of_metadata(value: Option<&str>) -> Result<Vec<canopy_dispersion::Override>, Failure> {
    let Some(v) = value else {
        return Ok(Vec::new());
    };
    let list: Vec<String> = serde_json::from_str(v)
        .map_err(|e| input(anyhow!("the recorded overrides `{v}` are not a JSON list: {e}")))?;
    recorded_overrides(&list)
}

/// A scenario file with overrides applied: what a campaign with these overrides flew.
pub fn load_overridden(
    file: &Path,
    overrides: &[canopy_dispersion::Override],
) -> Result<canopy_config::LoadedScenario, canopy_config::ConfigError> {
    let source = canopy_config::load_source(file)?;
    let on_scenario: Vec<_> = overrides
        .iter()
        .filter(|o| !o.targets_dispersions())
        .cloned()
        .collect();
    let (source, _) = canopy_dispersion::apply_overrides(source, None, &on_scenario)?;
    Ok(source.base().clone())
}
