//! The command line: every subcommand and its options (clap), and `main`'s dispatch to them.

use crate::commands;
use crate::failure::{ExitStatus, Failure, input};
use crate::inputs::RunArgs;
use crate::shell::{command_name, shell_word};
use clap::{Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "canopy",
    version,
    about = "Monte Carlo dispersion analysis engine for multibody parachute flight",
    after_help = ExitStatus::HELP
)]
pub(crate) struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// What identifies a campaign: scenario, dispersions, N, seed and batch size.
#[derive(clap::Args)]
pub(crate) struct CampaignArgs {
    /// Scenario file (default: the one the dispersion file names).
    scenario: Option<PathBuf>,
    /// Dispersion file (YAML). Default: with SCENARIO, the file in dispersions/ (beside the
    /// scenario's folder, or in the working directory) whose `scenario:` names it; with neither,
    /// dispersions/mars-smart-lander.yaml relative to the working directory.
    #[arg(long)]
    dispersions: Option<PathBuf>,
    /// Number of runs.
    #[arg(short = 'n', long = "runs", default_value_t = 500)]
    runs: u64,
    /// Campaign seed: run i draws from streams derived from (seed, i).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Runs per part file: the unit of resume (a kill loses at most the batches in flight).
    #[arg(long, default_value_t = 100)]
    batch_size: u64,
    /// Override a scenario value before the dispersions, PATH=VALUE (repeatable): PATH as a
    /// dispersion path (`events.mortar_fire.trigger.above`, `...bank_deg[2]`), or
    /// `dispersions.PATH` into the dispersion file; VALUE a YAML scalar or flow value.
    #[arg(long = "set", value_name = "PATH=VALUE", value_parser = crate::inputs::parse_override)]
    overrides: Vec<canopy_dispersion::Override>,
}

#[derive(Subcommand)]
pub(crate) enum Command {
    /// Run one deterministic simulation; write summary.json, history.parquet and figures.
    Sim {
        /// Scenario file (YAML) [default: scenarios/mars-smart-lander.yaml, relative to the
        /// working directory].
        scenario: Option<PathBuf>,
        /// Output directory (replaced if it exists; written to a temporary name and renamed).
        #[arg(long, default_value = "out/sim")]
        out: PathBuf,
        /// Time-history sample rate, Hz (0: no history.parquet and no figures).
        #[arg(long, default_value_t = 50.0)]
        history_rate: f64,
        /// Print nothing but errors.
        #[arg(long)]
        quiet: bool,
    },
    /// Check a scenario file without running it.
    Validate {
        /// Scenario file (YAML).
        scenario: PathBuf,
    },
    /// Run a dispersed Monte Carlo campaign in parallel; one Parquet summary row per run.
    Run {
        #[command(flatten)]
        campaign: CampaignArgs,
        /// Worker threads (default: one per core).
        #[arg(long)]
        threads: Option<usize>,
        /// Output directory (summary/part-*.parquet, manifest.json).
        #[arg(long, default_value = "out/campaign")]
        out: PathBuf,
        /// Run only shard I of N (I/N): the batches b with b % N == I; shards share one --out.
        #[arg(long, value_parser = crate::inputs::parse_shard)]
        shard: Option<(u64, u64)>,
        /// Start over: delete the output directory first (otherwise the same campaign resumes).
        #[arg(long)]
        force: bool,
        /// Check the scenario's requirements afterwards (exit 4 if one fails).
        #[arg(long)]
        check: bool,
        /// No progress output.
        #[arg(long)]
        quiet: bool,
        /// Wall-clock limit per run, s: a run over it becomes a failed row (recorded in the
        /// manifest; replay reruns under it).
        #[arg(long)]
        max_run_wall_s: Option<f64>,
        #[command(flatten)]
        method: crate::commands::subset::MethodArgs,
    },
    /// A trade study: one campaign per value of --param (or per point of two --params' grid),
    /// all with the same seed, then the trade report in OUT/trade (exit 4 if a point fails a
    /// requirement).
    Sweep {
        #[command(flatten)]
        campaign: CampaignArgs,
        #[command(flatten)]
        sweep: crate::commands::sweep::SweepOptions,
    },
    /// Check that the part files of a (sharded) campaign cover every run exactly once, and write
    /// its manifest.
    Merge {
        /// Campaign directory.
        dir: PathBuf,
    },
    /// Write Slurm batch scripts: a job array running the shards, then a dependent merge and check.
    Slurm {
        #[command(flatten)]
        campaign: CampaignArgs,
        /// Number of shards (array tasks).
        #[arg(long, default_value_t = 4)]
        shards: u64,
        /// CPUs per array task (threads per shard).
        #[arg(long, default_value_t = 1)]
        cpus_per_task: usize,
        /// Campaign directory on the shared file system (scripts are written there too).
        #[arg(long, default_value = "out/campaign")]
        out: PathBuf,
        /// Wall-clock limit per run, s, passed to every shard.
        #[arg(long)]
        max_run_wall_s: Option<f64>,
    },
    /// Check a campaign directory (or every point of a sweep) against its scenario's requirements.
    Check {
        /// Campaign directory.
        dir: PathBuf,
    },
    /// Statistical report of a campaign (any set of its part files): HTML, Markdown, JSON, figures.
    Report {
        /// Campaign directory.
        dir: PathBuf,
        /// Output directory (default DIR/report).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Scenario whose requirements, deployment envelopes and target to show (default: the
        /// one the campaign ran, if it is unchanged).
        #[arg(long)]
        scenario: Option<PathBuf>,
        /// Print nothing but errors.
        #[arg(long)]
        quiet: bool,
    },
    /// Re-run one run of a campaign alone, with its time history and figures.
    Replay {
        /// Campaign directory.
        dir: PathBuf,
        /// Run index.
        #[arg(long)]
        run: Option<u64>,
        /// (A run index given without `--run` is refused with the right command.)
        #[arg(hide = true)]
        stray: Option<String>,
        /// Output directory (default DIR/replay-RUN).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Time-history sample rate, Hz.
        #[arg(long, default_value_t = 50.0)]
        history_rate: f64,
        /// Print nothing but errors.
        #[arg(long)]
        quiet: bool,
    },
}

/// Runs the parsed command.
pub(crate) fn execute(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Sim {
            scenario,
            out,
            history_rate,
            quiet,
        } => commands::sim::run_sim(scenario.as_deref(), &out, history_rate, quiet),
        Command::Validate { scenario } => commands::sim::validate(&scenario),
        Command::Run {
            campaign: c,
            threads,
            out,
            shard,
            force,
            check,
            quiet,
            max_run_wall_s,
            method,
        } => commands::subset::dispatch(
            method,
            RunArgs {
                scenario: c.scenario,
                dispersions: c.dispersions,
                runs: c.runs,
                seed: c.seed,
                threads,
                out,
                batch_size: c.batch_size,
                force,
                check,
                quiet,
                shard,
                max_run_wall_s,
                overrides: c.overrides,
            },
        ),
        Command::Sweep { campaign: c, sweep } => {
            let base = sweep.base(RunArgs {
                scenario: c.scenario,
                dispersions: c.dispersions,
                runs: c.runs,
                seed: c.seed,
                threads: None,
                out: PathBuf::new(),
                batch_size: c.batch_size,
                force: sweep.force,
                check: false,
                quiet: false,
                shard: None,
                max_run_wall_s: None,
                overrides: c.overrides,
            });
            commands::sweep::sweep(base, &sweep.params)
        }
        Command::Merge { dir } => commands::merge::merge(&dir),
        Command::Slurm {
            campaign: c,
            shards,
            cpus_per_task,
            out,
            max_run_wall_s,
        } => commands::slurm::slurm(&commands::slurm::SlurmArgs {
            scenario: c.scenario,
            dispersions: c.dispersions,
            runs: c.runs,
            seed: c.seed,
            batch_size: c.batch_size,
            shards,
            cpus_per_task,
            out,
            max_run_wall_s,
            overrides: c.overrides,
        }),
        Command::Check { dir } => commands::check::check(&dir),
        Command::Report {
            dir,
            out,
            scenario,
            quiet,
        } => commands::report::report(&dir, out, scenario, quiet),
        Command::Replay {
            dir,
            run,
            stray,
            out,
            history_rate,
            quiet,
        } => match (run, stray) {
            (Some(run), None) => commands::replay::replay(&dir, run, out, history_rate, quiet),
            (_, Some(s)) => Err(input(anyhow::anyhow!(
                "unexpected argument `{s}`: the run is given with --run, as in `{} replay {} --run {s}`",
                command_name(),
                shell_word(&dir.display().to_string())
            ))),
            (None, None) => Err(input(anyhow::anyhow!(
                "which run? `{} replay {} --run K` (K from 0 to the campaign's runs - 1)",
                command_name(),
                shell_word(&dir.display().to_string())
            ))),
        },
    }
}
