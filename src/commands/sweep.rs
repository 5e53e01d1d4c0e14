//! `canopy sweep`: a trade study. One ordinary campaign per value of one swept parameter (or
//! per point of two parameters' grid), each in its own directory under the sweep's, all with
//! the same seed and size, then the trade report of [`canopy_report::trade`] in `DIR/trade`.
//!
//! A point is `canopy run` with the swept values added as `--set` overrides, so it resumes,
//! replays, checks and reports like any campaign. `DIR/sweep.json` defines the sweep; the
//! same command again resumes it (a finished point runs nothing), another sweep in the same
//! directory is refused with what changed, and `--force` starts over.

use crate::failure::{Failure, input, output, requirement_failure};
use crate::inputs::{RunArgs, load_inputs, load_overridden, recorded_overrides};
use crate::outputs::{replace_dir, temp_sibling};
use crate::progress::Reporter;
use crate::shell::{command_name, shell_word};
use anyhow::{Context, anyhow};
use canopy_dispersion::Override;
use serde::{Deserialize, Serialize};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// The layout of `sweep.json` this build writes and reads.
const SWEEP_VERSION: u32 = 1;

/// One `--param PATH=v1,v2,... | PATH=lo:hi:count`.
#[derive(Clone, Debug)]
pub struct SweepParam {
    path: String,
    /// Each value as an override (canonical value text from it).
    values: Vec<Override>,
}

/// `canopy sweep` options besides the campaign's.
#[derive(clap::Args)]
pub(crate) struct SweepOptions {
    /// Swept parameter, PATH=v1,v2,... (YAML scalars) or PATH=lo:hi:count (count numbers from
    /// lo to hi); PATH as for --set. Once: a list; twice: the grid of both.
    #[arg(long = "param", required = true, value_name = "PATH=VALUES", value_parser = parse_param)]
    pub(crate) params: Vec<SweepParam>,
    /// Worker threads per campaign (default: one per core).
    #[arg(long)]
    threads: Option<usize>,
    /// Sweep directory: sweep.json, one campaign directory per point, trade/.
    #[arg(long, default_value = "out/sweep")]
    out: PathBuf,
    /// Start over: delete the sweep directory first (only one that holds a sweep).
    #[arg(long)]
    pub(crate) force: bool,
    /// No progress output.
    #[arg(long)]
    quiet: bool,
    /// Wall-clock limit per run, s (as for `canopy run`).
    #[arg(long)]
    max_run_wall_s: Option<f64>,
}

impl SweepOptions {
    /// The campaign arguments every point shares (its directory and swept values added later).
    pub(crate) fn base(&self, mut a: RunArgs) -> RunArgs {
        a.threads = self.threads;
        a.out = self.out.clone();
        a.quiet = self.quiet;
        a.max_run_wall_s = self.max_run_wall_s;
        a
    }
}

/// Parses one `--param`.
fn parse_param(s: &str) -> Result<SweepParam, String> {
    let (path, list) = s
        .split_once('=')
        .ok_or_else(|| format!("`{s}`: expected PATH=v1,v2,... or PATH=lo:hi:count"))?;
    let path = path.trim().to_string();
    let texts: Vec<String> = match range(list)? {
        Some(v) => v,
        None => list.split(',').map(|v| v.trim().to_string()).collect(),
    };
    if texts.iter().any(String::is_empty) {
        return Err(format!("`{s}`: an empty value in the list"));
    }
    let values = texts
        .iter()
        .map(|v| Override::parse(&format!("{path}={v}")))
        .collect::<Result<Vec<_>, _>>()?;
    let mut seen = Vec::new();
    for o in &values {
        let t = o.value_text();
        if seen.contains(&t) {
            return Err(format!("`{s}`: the value {t} is given twice"));
        }
        seen.push(t);
    }
    Ok(SweepParam { path, values })
}

/// `lo:hi:count` as `count` evenly spaced numbers (12 significant digits, so that 0.1 steps
/// read as written), or None when `text` is not of that form.
fn range(text: &str) -> Result<Option<Vec<String>>, String> {
    let parts: Vec<&str> = text.split(':').map(str::trim).collect();
    let [lo, hi, n] = parts.as_slice() else {
        return Ok(None);
    };
    let (Ok(lo), Ok(hi)) = (lo.parse::<f64>(), hi.parse::<f64>()) else {
        return Ok(None);
    };
    let n: usize = n
        .parse()
        .map_err(|_| format!("`{text}`: the count of lo:hi:count must be a whole number"))?;
    if n < 2 || !lo.is_finite() || !hi.is_finite() || lo == hi {
        return Err(format!(
            "`{text}`: lo:hi:count needs finite lo != hi and a count of at least 2"
        ));
    }
    let round = |x: f64| format!("{x:.11e}").parse::<f64>().unwrap_or(x);
    Ok(Some(
        (0..n)
            .map(|i| round(lo + (hi - lo) * i as f64 / (n - 1) as f64).to_string())
            .collect(),
    ))
}

/// `sweep.json`: what defines a sweep, and its points.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct SweepFile {
    sweep_version: u32,
    scenario: Option<String>,
    dispersions: Option<String>,
    runs: u64,
    seed: u64,
    batch_size: u64,
    max_run_wall_s: Option<f64>,
    /// `--set` overrides applied at every point.
    overrides: Vec<String>,
    parameters: Vec<canopy_report::trade::Parameter>,
    points: Vec<PointRecord>,
}

/// One point of `sweep.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct PointRecord {
    dir: String,
    index: Vec<usize>,
    values: Vec<String>,
}

/// The sweep's definition and each point's campaign arguments.
fn plan(base: &RunArgs, params: &[SweepParam]) -> Result<(SweepFile, Vec<RunArgs>), Failure> {
    if params.len() > 2 {
        return Err(input(anyhow!(
            "--param given {} times: a sweep has one parameter (a list) or two (their grid)",
            params.len()
        )));
    }
    if params.len() == 2 && params[0].path == params[1].path {
        return Err(input(anyhow!("--param {} is given twice", params[0].path)));
    }
    if let Some(o) = base
        .overrides
        .iter()
        .find(|o| params.iter().any(|p| p.path == o.path))
    {
        return Err(input(anyhow!(
            "{} is both swept (--param) and set (--set)",
            o.path
        )));
    }
    let counts: Vec<usize> = params.iter().map(|p| p.values.len()).collect();
    let grid: Vec<Vec<usize>> = match counts.as_slice() {
        [n] => (0..*n).map(|i| vec![i]).collect(),
        [n, m] => (0..*n)
            .flat_map(|i| (0..*m).map(move |j| vec![i, j]))
            .collect(),
        _ => Vec::new(),
    };
    let mut points = Vec::new();
    let mut args = Vec::new();
    for index in grid {
        let dir = canopy_report::trade::point_dir(&index, &counts);
        let swept: Vec<Override> = index
            .iter()
            .zip(params)
            .map(|(i, p)| p.values[*i].clone())
            .collect();
        let mut a = base.clone();
        a.out = base.out.join(&dir);
        a.overrides.extend(swept.iter().cloned());
        a.quiet = true;
        a.check = false;
        a.force = false;
        points.push(PointRecord {
            dir,
            index,
            values: swept.iter().map(Override::value_text).collect(),
        });
        args.push(a);
    }
    let file = SweepFile {
        sweep_version: SWEEP_VERSION,
        scenario: base.scenario.as_ref().map(|p| p.display().to_string()),
        dispersions: base.dispersions.as_ref().map(|p| p.display().to_string()),
        runs: base.runs,
        seed: base.seed,
        batch_size: base.batch_size,
        max_run_wall_s: base.max_run_wall_s,
        overrides: canopy_dispersion::overrides::records(&base.overrides),
        parameters: params
            .iter()
            .map(|p| canopy_report::trade::Parameter {
                path: p.path.clone(),
                values: p.values.iter().map(Override::value_text).collect(),
            })
            .collect(),
        points,
    };
    Ok((file, args))
}

/// `canopy sweep`.
pub(crate) fn sweep(base: RunArgs, params: &[SweepParam]) -> Result<(), Failure> {
    if base.runs == 0 || base.batch_size == 0 || base.threads == Some(0) {
        return Err(input(anyhow!(
            "--runs, --batch-size and --threads must be > 0"
        )));
    }
    let (file, args) = plan(&base, params)?;
    // every point's inputs loaded and overridden before anything runs: a bad value anywhere
    // in the sweep is refused with nothing written
    let mut loaded = Vec::new();
    for a in &args {
        let (disp, source) = load_inputs(a)?;
        loaded.push((disp, source));
    }
    let dir = &base.out;
    prepare(dir, &file, base.force)?;
    for (n, (a, (disp, source))) in args.iter().zip(&loaded).enumerate() {
        let p = &file.points[n];
        let mut rep = Reporter::new(base.quiet, std::io::stderr().is_terminal());
        let m = super::run::execute(a, disp, source, &mut |pr| rep.report(pr))?;
        if !base.quiet {
            let what: Vec<String> = file
                .parameters
                .iter()
                .zip(&p.values)
                .map(|(q, v)| format!("{}={v}", q.path))
                .collect();
            say!(
                "point {} of {} ({}): {} ok, {} failed{} -> {}",
                n + 1,
                args.len(),
                what.join(", "),
                m.counts.ok,
                m.counts.failed,
                if m.resumed_batches == m.parts.len() as u64 {
                    " (complete from before)"
                } else {
                    ""
                },
                a.out.display()
            );
        }
    }
    let out = dir.join("trade");
    report_into(dir, &file, &out, base.quiet)
}

/// Readies the sweep directory: removed first with `force` (only when it holds a sweep or
/// nothing), refused when it holds another sweep, and given `sweep.json`.
fn prepare(dir: &Path, file: &SweepFile, force: bool) -> Result<(), Failure> {
    let def = dir.join("sweep.json");
    let empty = std::fs::read_dir(dir).map_or(true, |mut r| r.next().is_none());
    if dir.exists() && !empty && !def.exists() {
        return Err(input(anyhow!(
            "{} exists and holds no sweep (no sweep.json); choose another --out",
            dir.display()
        )));
    }
    if force && dir.exists() {
        std::fs::remove_dir_all(dir)
            .with_context(|| format!("removing {}", dir.display()))
            .map_err(output)?;
    }
    if def.exists() {
        let old = read_sweep(dir)?;
        if old != *file {
            return Err(input(anyhow!(
                "{} holds another sweep: {}; choose another --out, or --force to start over",
                dir.display(),
                differences(&old, file)
            )));
        }
        return Ok(());
    }
    std::fs::create_dir_all(dir)
        .with_context(|| format!("creating {}", dir.display()))
        .map_err(output)?;
    let tmp = dir.join(".sweep.json.tmp");
    let text = serde_json::to_string_pretty(file).map_err(|e| output(anyhow!(e)))? + "\n";
    std::fs::write(&tmp, text)
        .and_then(|()| std::fs::rename(&tmp, &def))
        .with_context(|| format!("writing {}", def.display()))
        .map_err(output)
}

/// What differs between two sweep definitions, named by field.
fn differences(old: &SweepFile, new: &SweepFile) -> String {
    let (a, b) = (
        serde_json::to_value(old).unwrap_or_default(),
        serde_json::to_value(new).unwrap_or_default(),
    );
    let mut out = Vec::new();
    if let (Some(a), Some(b)) = (a.as_object(), b.as_object()) {
        for (k, v) in a {
            if b.get(k) != Some(v) && k != "points" {
                out.push(format!(
                    "{k} changed (was {v}, now {})",
                    b.get(k).cloned().unwrap_or_default()
                ));
            }
        }
    }
    if out.is_empty() {
        "its points differ".into()
    } else {
        out.join(", ")
    }
}

fn read_sweep(dir: &Path) -> Result<SweepFile, Failure> {
    let def = dir.join("sweep.json");
    let text =
        std::fs::read_to_string(&def).map_err(|e| input(anyhow!("{}: {e}", def.display())))?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| input(anyhow!("{}: not JSON: {e}", def.display())))?;
    if v.get("sweep_version").and_then(serde_json::Value::as_u64) != Some(u64::from(SWEEP_VERSION))
    {
        return Err(input(anyhow!(
            "{}: sweep version {}, but this build reads version {SWEEP_VERSION}",
            def.display(),
            v.get("sweep_version").cloned().unwrap_or_default()
        )));
    }
    serde_json::from_value(v).map_err(|e| input(anyhow!("{}: invalid sweep: {e}", def.display())))
}

/// Whether `dir` is a sweep directory (it holds `sweep.json`).
pub(crate) fn is_sweep(dir: &Path) -> bool {
    dir.join("sweep.json").is_file()
}

/// `canopy check SWEEP_DIR`: `canopy check` on every point, exit 4 if one fails.
pub(crate) fn check(dir: &Path) -> Result<(), Failure> {
    let file = read_sweep(dir)?;
    let mut failing = Vec::new();
    for p in &file.points {
        let what: Vec<String> = file
            .parameters
            .iter()
            .zip(&p.values)
            .map(|(q, v)| format!("{}={v}", q.path))
            .collect();
        say!("{} ({}):", p.dir, what.join(", "));
        match super::check::check(&dir.join(&p.dir)) {
            Ok(()) => {}
            Err(f) if f.code == crate::failure::ExitStatus::RequirementFailed => {
                eprintln!("error: {:#}", f.error);
                failing.push(p.dir.as_str());
            }
            Err(f) => return Err(f),
        }
    }
    if failing.is_empty() {
        say!("every point of {} passes every requirement", dir.display());
        Ok(())
    } else {
        Err(requirement_failure(anyhow!(
            "{} of {} points fail a requirement: {}",
            failing.len(),
            file.points.len(),
            failing.join(", ")
        )))
    }
}

/// `canopy report SWEEP_DIR [--out DIR]`: the trade report again from the points' campaigns.
pub(crate) fn report(dir: &Path, out: Option<PathBuf>, quiet: bool) -> Result<(), Failure> {
    let file = read_sweep(dir)?;
    report_into(dir, &file, &out.unwrap_or_else(|| dir.join("trade")), quiet)
}

/// Reduces every point's campaign and writes the trade report into `out`; the exit status is
/// `canopy run --check`'s for the sweep as a whole (4 when a point fails a requirement).
fn report_into(dir: &Path, file: &SweepFile, out: &Path, quiet: bool) -> Result<(), Failure> {
    let mut trade = trade(dir, file)?;
    if out.exists() && !out.join("trade.json").exists() {
        return Err(input(anyhow!(
            "{} exists and is not a trade report (no trade.json); refusing to replace it",
            out.display()
        )));
    }
    let tmp = temp_sibling(out);
    if let Err(e) = canopy_report::trade::write(&mut trade, &tmp) {
        let _ = std::fs::remove_dir_all(&tmp);
        return Err(output(anyhow!(e)));
    }
    replace_dir(&tmp, out).map_err(output)?;
    let failing: Vec<&str> = trade
        .points
        .iter()
        .filter(|p| !p.pass())
        .map(|p| p.dir.as_str())
        .collect();
    if !quiet {
        say!(
            "trade report of {} points -> {} (trade.json, trade.csv, figures/)",
            trade.points.len(),
            out.join("index.html").display()
        );
    }
    if failing.is_empty() {
        if !quiet {
            say!("every point passes every requirement");
        }
        Ok(())
    } else {
        Err(requirement_failure(anyhow!(
            "{} of {} points fail a requirement: {} (`{} check {}/<point>` for the verdicts)",
            failing.len(),
            trade.points.len(),
            failing.join(", "),
            command_name(),
            shell_word(&dir.display().to_string())
        )))
    }
}

/// Every point's campaign reduced, each judged by its own (overridden) scenario.
fn trade(dir: &Path, file: &SweepFile) -> Result<canopy_report::trade::Trade, Failure> {
    let mut points = Vec::new();
    let mut scenario = (String::new(), String::new(), None);
    for p in &file.points {
        let pd = dir.join(&p.dir);
        let m = canopy_campaign::Manifest::read(&pd.join("manifest.json")).map_err(|e| {
            input(anyhow!(
                "point {}: {e} (run the same `canopy sweep` command to finish the sweep)",
                p.dir
            ))
        })?;
        if !m.complete {
            return Err(input(anyhow!(
                "point {} is not finished (run the same `canopy sweep` command to finish the sweep)",
                p.dir
            )));
        }
        let overrides = recorded_overrides(&m.overrides)?;
        let loaded = load_overridden(Path::new(&m.scenario_file), &overrides).map_err(input)?;
        let requirements = match &loaded.requirements {
            Some(v) => canopy_summary::check::parse(v)
                .map_err(|e| input(anyhow!("{}: {e}", m.scenario_file)))?,
            None => Vec::new(),
        };
        let table = canopy_summary::read_summary(&pd).map_err(|e| input(anyhow!(e)))?;
        let metadata = m.provenance_pairs();
        let report_input = canopy_report::Input {
            table: (&table).into(),
            metadata: &metadata,
            parts: m.parts.len(),
            campaign_dir: pd.display().to_string(),
            command: command_name(),
            requirements,
            settings: loaded.report.clone(),
            notes: Vec::new(),
            finished_utc: m.finished_utc.clone(),
            generated_utc: canopy_campaign::time::now_rfc3339(),
            report_version: crate::build_identity::build().id,
            subset: None,
        };
        let point =
            canopy_report::trade::point(&report_input, &p.dir, p.index.clone(), p.values.clone())
                .map_err(|e| input(anyhow!(e)))?;
        points.push(point);
        scenario = (
            loaded.scenario.name.clone(),
            m.scenario_file.clone(),
            m.dispersions_file.clone(),
        );
    }
    Ok(canopy_report::trade::Trade {
        scenario: scenario.0,
        scenario_file: scenario.1,
        dispersions_file: scenario.2,
        seed: file.seed,
        runs: file.runs,
        common_overrides: file.overrides.clone(),
        parameters: file.parameters.clone(),
        points,
        sweep_dir: dir.display().to_string(),
        command: command_name(),
        generated_utc: canopy_campaign::time::now_rfc3339(),
        figures: Vec::new(),
    })
}
