//! `canopy run --method subset`: subset simulation of a failure condition, and what replay
//! needs to rerun one of its rows.

use crate::inputs::{RunArgs, load_inputs};
use crate::failure::{Failure, input, output};
use crate::shell::{command_name, shell_word};
use anyhow::{Context, anyhow};
use canopy_campaign::{Campaign, Manifest, SubsetRun};
use canopy_parquet::Values;
use canopy_summary::columns as col;
use std::path::Path;

/// How the runs are drawn.
#[derive(Clone, Copy, Debug, PartialEq, clap::ValueEnum)]
pub enum Method {
    /// Plain Monte Carlo: runs 0..N from the per-parameter streams of (seed, run).
    MonteCarlo,
    /// Subset simulation of --failure (Au & Beck 2001) in the inputs' standard-normal space.
    Subset,
}

/// The chains' move in subset simulation.
#[derive(Clone, Copy, Debug, PartialEq, clap::ValueEnum)]
pub enum SamplerKind {
    /// Conditional sampling in standard-normal space (Papaioannou et al. 2015), --rho.
    Conditional,
    /// Modified Metropolis (Au & Beck 2001), Gaussian proposal of --spread per input.
    ModifiedMetropolis,
}

/// `canopy run` options of the method.
#[derive(clap::Args, Debug)]
pub struct MethodArgs {
    /// How runs are drawn: monte-carlo (-n runs) or subset (subset simulation of --failure;
    /// -n, --batch-size and --shard do not apply).
    #[arg(long, value_enum, default_value = "monte-carlo")]
    method: Method,
    /// Failure condition for --method subset, written like a violated requirement:
    /// `recontact.*.*.min_clearance_m < 0`, `line.*.peak_n > 222000`,
    /// `touchdown.lander.speed_mps > 3`; terms joined by ` or `.
    #[arg(long)]
    failure: Option<String>,
    /// Subset simulation: conditional probability of each level.
    #[arg(long, default_value_t = 0.1)]
    p0: f64,
    /// Subset simulation: runs per level (p0 x this must be a whole number).
    #[arg(long, default_value_t = 1000)]
    samples_per_level: usize,
    /// Subset simulation: levels after which it stops unconverged.
    #[arg(long, default_value_t = 12)]
    max_levels: usize,
    /// Subset simulation: how chains move.
    #[arg(long, value_enum, default_value = "conditional")]
    sampler: SamplerKind,
    /// Conditional sampling: correlation of a candidate with its chain's state.
    #[arg(long, default_value_t = 0.8)]
    rho: f64,
    /// Modified Metropolis: proposal standard deviation per standard-normal input.
    #[arg(long, default_value_t = 1.0)]
    spread: f64,
}

/// Runs the campaign by the chosen method.
pub fn dispatch(m: MethodArgs, a: RunArgs) -> Result<(), Failure> {
    match (m.method, &m.failure) {
        (Method::MonteCarlo, None) => super::run::run(a),
        (Method::MonteCarlo, Some(_)) => Err(input(anyhow!(
            "--failure is for --method subset (a plain campaign is judged by `{} check` against the scenario's requirements)",
            command_name()
        ))),
        (Method::Subset, None) => Err(input(anyhow!(
            "--method subset needs --failure, e.g. --failure 'recontact.*.*.min_clearance_m < 0'"
        ))),
        (Method::Subset, Some(f)) => run(&m, f, a),
    }
}

fn run(m: &MethodArgs, failure: &str, a: RunArgs) -> Result<(), Failure> {
    if a.shard.is_some() {
        return Err(input(anyhow!(
            "--shard does not apply to --method subset: each level's chains start from the level before"
        )));
    }
    if a.threads == Some(0) {
        return Err(input(anyhow!("--threads must be > 0")));
    }
    let condition =
        canopy_summary::condition::parse(failure).map_err(|e| input(anyhow!("--failure: {e}")))?;
    let (disp, source) = load_inputs(&a)?;
    let mut campaign = Campaign::new(&source, Some(&disp), crate::build_identity::build());
    campaign.set_overrides(&a.overrides);
    campaign
        .set_max_run_wall_s(a.max_run_wall_s)
        .map_err(|e| input(anyhow!(e)))?;
    let names: Vec<(String, bool)> = campaign
        .columns()
        .iter()
        .map(|c| {
            let float = matches!(
                c.kind,
                canopy_campaign::ColumnKind::Input(_) | canopy_campaign::ColumnKind::Output(_)
            );
            (c.name.clone(), float)
        })
        .collect();
    condition
        .check_columns(&names)
        .map_err(|e| input(anyhow!("--failure: {e}")))?;
    let settings = SubsetRun {
        subset: canopy_subset::Settings {
            p0: m.p0,
            samples_per_level: m.samples_per_level,
            max_levels: m.max_levels,
            seed: a.seed,
            sampler: match m.sampler {
                SamplerKind::Conditional => canopy_subset::Sampler::Conditional { rho: m.rho },
                SamplerKind::ModifiedMetropolis => {
                    canopy_subset::Sampler::ModifiedMetropolis { spread: m.spread }
                }
            },
        },
        condition,
        threads: a.threads,
    };
    settings
        .subset
        .validate(disp.normal_dim())
        .map_err(|e| input(anyhow!("--{}", e.to_string().replacen('_', "-", 2))))?;
    if a.force && a.out.exists() {
        std::fs::remove_dir_all(&a.out)
            .with_context(|| format!("removing {}", a.out.display()))
            .map_err(output)?;
    }
    let quiet = a.quiet;
    let mut level = 0;
    let manifest = campaign
        .run_subset(&settings, &a.out, &mut |p| {
            if !quiet {
                eprintln!(
                    "level {level}: {} runs so far ({} kept from before, {} failed), {:.1} s",
                    p.done, p.kept, p.failed, p.elapsed_s
                );
            }
            level += 1;
        })
        .map_err(|e| match e {
            canopy_campaign::CampaignError::Settings(m) => input(anyhow!(m)),
            other => output(anyhow!(
                "subset simulation stopped, output not writable: {other}; the levels already in {} are complete, and the same command resumes from them",
                a.out.display()
            )),
        })?;
    if !quiet {
        let record = manifest.subset.as_ref();
        let e = record.and_then(|r| r.estimate.as_ref()).ok_or_else(|| {
            output(anyhow!("{}: the manifest has no estimate", a.out.display()))
        })?;
        let levels = e.levels.len();
        say!(
            "P({}) = {:.3e}, c.o.v. {:.2} (fully correlated levels: {:.2}), {} levels, {} runs{} -> {}",
            settings.condition.text,
            e.probability,
            e.cov,
            e.cov_upper,
            levels,
            e.runs,
            if e.converged {
                String::new()
            } else {
                format!(
                    " (NOT converged after {levels} levels: the probability is below {:.3e})",
                    e.bound
                )
            },
            a.out.display()
        );
        if let Some(n) = record.and_then(|r| r.plain_monte_carlo_runs_same_cov) {
            say!("plain Monte Carlo would need about {n:.0} runs for the same c.o.v.");
        }
        say!(
            "statistics, levels and the failed runs: {} report {}",
            command_name(),
            shell_word(&a.out.display().to_string())
        );
    }
    super::run::failed_runs_status(&manifest, &a.out)
}

/// The standard-normal coordinates of row `run` of a subset campaign in `dir`, in input order
/// (`u.<input>` columns), read from the part file that holds it.
pub fn recorded_normal(
    dir: &Path,
    manifest: &Manifest,
    run: u64,
    inputs: &[String],
) -> Result<Vec<f64>, Failure> {
    let part = manifest
        .part_holding(run)
        .map(|p| &p.file)
        .ok_or_else(|| input(anyhow!("no part file of {} holds run {run}", dir.display())))?;
    let path = dir.join(part);
    let t = canopy_parquet::read_table(&path).map_err(|e| input(anyhow!(e)))?;
    let row = t
        .columns
        .iter()
        .find(|c| c.name == col::RUN_ID)
        .and_then(|c| match &c.values {
            Values::U64(v) => v.iter().position(|r| *r == run),
            _ => None,
        })
        .ok_or_else(|| input(anyhow!("{} has no row for run {run}", path.display())))?;
    inputs
        .iter()
        .map(|name| {
            let want = format!("{}{name}", col::NORMAL_PREFIX);
            match t.columns.iter().find(|c| c.name == want).map(|c| &c.values) {
                Some(Values::F64(v)) => Ok(v[row]),
                _ => Err(input(anyhow!(
                    "{}: no column {want}; replay of a subset run needs its standard-normal coordinates",
                    path.display()
                ))),
            }
        })
        .collect()
}

/// The finished estimate in a subset campaign's manifest, as the report takes it.
pub fn estimate_of(m: &Manifest) -> Option<canopy_report::model::SubsetEstimate> {
    let s = m.subset.as_ref()?;
    let e = s.estimate.as_ref()?;
    let sampler = match e.settings.sampler {
        canopy_subset::Sampler::Conditional { rho } => format!("conditional sampling, rho {rho}"),
        canopy_subset::Sampler::ModifiedMetropolis { spread } => {
            format!("modified Metropolis, spread {spread}")
        }
    };
    let levels = e
        .levels
        .iter()
        .map(|l| canopy_report::model::SubsetLevel {
            level: u64::from(l.level),
            threshold_in: l.threshold_in,
            threshold_next: l.threshold_next,
            conditional_probability: l.conditional_probability,
            gamma: l.gamma,
            cov: l.cov,
            runs: l.runs,
            acceptance: l.acceptance,
            failures: l.failures,
        })
        .collect();
    Some(canopy_report::model::SubsetEstimate {
        failure: s.failure.clone(),
        p0: s.p0,
        samples_per_level: s.samples_per_level as u64,
        sampler,
        probability: e.probability,
        cov: e.cov,
        cov_upper: e.cov_upper,
        runs: e.runs,
        converged: e.converged,
        bound: e.bound,
        plain_runs_same_cov: s.plain_monte_carlo_runs_same_cov.unwrap_or(f64::NAN),
        levels,
    })
}
