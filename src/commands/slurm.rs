//! `canopy slurm`: batch scripts for a sharded campaign on a Slurm cluster (and what `canopy
//! pbs` shares with it: the campaign's command line as script words).
//!
//! The scripts are code: every path in them is one shell word (single-quoted where it needs
//! it), and a path that no quoting carries (a line break, NUL) is refused before anything is
//! written. `#SBATCH` lines are read by sbatch with rules of its own, not by a shell, and
//! `--output` is a filename pattern with `%` and `\` of its own, so no path goes there: the
//! logs are named relative to the job's working directory, which `submit.sh` makes the
//! campaign directory.

use crate::failure::{Failure, input, output};
use crate::inputs::resolve_dispersions;
use crate::shell::{script_word, shell_word};
use anyhow::{Context, anyhow};
use std::path::{Path, PathBuf};

/// Options of `canopy slurm` and `canopy pbs` besides the campaign's.
#[derive(clap::Args)]
pub struct ClusterOpts {
    /// Number of shards (array tasks).
    #[arg(long, default_value_t = 4)]
    pub shards: u64,
    /// CPUs per array task (threads per shard).
    #[arg(long, default_value_t = 1)]
    pub cpus_per_task: usize,
    /// Campaign directory on the shared file system (scripts are written there too).
    #[arg(long, default_value = "out/campaign")]
    pub out: PathBuf,
    /// Wall-clock limit per run, s, passed to every shard.
    #[arg(long)]
    pub max_run_wall_s: Option<f64>,
}

/// A campaign to run on a cluster: what identifies it, and the cluster options.
pub struct ClusterArgs {
    pub scenario: Option<PathBuf>,
    pub dispersions: Option<PathBuf>,
    pub runs: u64,
    pub seed: u64,
    pub batch_size: u64,
    pub opts: ClusterOpts,
    /// The subset-simulation options as script words (None: plain Monte Carlo).
    pub subset: Option<String>,
    /// `--set PATH=VALUE` overrides, passed to every job.
    pub overrides: Vec<canopy_dispersion::Override>,
}

/// The words a job script is made of, each one shell word.
pub struct JobWords {
    /// The canopy binary.
    pub exe: String,
    /// The campaign directory (absolute).
    pub out: String,
    /// `run` and its arguments, less `--threads` and `--shard`.
    pub run: String,
}

/// The campaign's command line as script words (paths made absolute: the jobs run elsewhere),
/// with the campaign directory created.
pub fn job_words(a: &ClusterArgs) -> Result<JobWords, Failure> {
    if a.opts.shards == 0 {
        return Err(input(anyhow!("--shards must be > 0")));
    }
    let (disp, note) = resolve_dispersions(a.scenario.as_deref(), a.dispersions.as_deref())?;
    if let Some(note) = note {
        eprintln!("{note}");
    }
    // refused here, as `run` would refuse it on every shard
    let scenario_file = a.scenario.clone().unwrap_or_else(|| disp.scenario.clone());
    let source = canopy_config::load_source(&scenario_file).map_err(input)?;
    let (source, checked) =
        canopy_dispersion::apply_overrides(source, Some(disp.clone()), &a.overrides).map_err(input)?;
    if let Some(d) = &checked {
        d.check_against(&source.document).map_err(input)?;
    }
    let set: String = a
        .overrides
        .iter()
        .map(|o| shell_word(&o.to_string()))
        .map(|w| format!(" --set {w}"))
        .collect();
    let exe = std::env::current_exe().map_err(|e| input(anyhow!(e)))?;
    let cwd = std::env::current_dir().map_err(|e| input(anyhow!(e)))?;
    let abs = |p: &Path| {
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            cwd.join(p)
        }
    };
    let word = |what: &str, p: &Path| script_word(what, p).map_err(|e| input(anyhow!(e)));
    let (exe, disp, out) = (
        word("the canopy binary's path", &exe)?,
        word("--dispersions", &abs(&disp.file))?,
        word("--out", &abs(&a.opts.out))?,
    );
    let scenario = match &a.scenario {
        Some(s) => format!(" {}", word("the scenario", &abs(s))?),
        None => String::new(),
    };
    let wall = a
        .opts
        .max_run_wall_s
        .map(|w| format!(" --max-run-wall-s {w}"))
        .unwrap_or_default();
    std::fs::create_dir_all(&a.opts.out)
        .with_context(|| format!("creating {}", a.opts.out.display()))
        .map_err(output)?;
    let run = format!(
        "run{scenario} --dispersions {disp} -n {} --seed {} --batch-size {} --out {out}{wall}{set}{}",
        a.runs,
        a.seed,
        a.batch_size,
        a.subset.as_deref().unwrap_or_default()
    );
    Ok(JobWords { exe, out, run })
}

/// Writes the scripts `(name, text)` into `dir`, executable, and says how to submit them.
pub fn write_scripts(dir: &Path, scripts: &[(&str, String)]) -> Result<(), Failure> {
    for (name, text) in scripts {
        let p = dir.join(name);
        std::fs::write(&p, text)
            .with_context(|| format!("writing {}", p.display()))
            .map_err(output)?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let _ = std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o755));
        }
    }
    let names: Vec<String> = scripts
        .iter()
        .map(|(n, _)| format!("{}/{n}", dir.display()))
        .collect();
    say!(
        "wrote {}; run {} on the cluster",
        names.join(", "),
        shell_word(&dir.join("submit.sh").display().to_string())
    );
    Ok(())
}

/// The merge job's body: merge (exit 5 when the merged campaign has failed runs: the check
/// judges it all the same), then check; the job's status is the first failure's.
pub fn merge_and_check(exe: &str, out: &str) -> String {
    format!(
        "# merge exits 5 when the merged campaign has failed runs: check judges it all the same\n{exe} merge {out}; merged=$?\nif [ \"$merged\" -ne 0 ] && [ \"$merged\" -ne 5 ]; then exit \"$merged\"; fi\n{exe} check {out} || exit $?\nexit \"$merged\"\n"
    )
}

/// `canopy slurm`: an sbatch job array that runs the shards, and a dependent merge-and-check job.
pub fn slurm(a: &ClusterArgs) -> Result<(), Failure> {
    let JobWords { exe, out, run } = job_words(a)?;
    if a.subset.is_some() {
        return subset_slurm(a, &exe, &out, &run);
    }
    let array = format!(
        "#!/bin/bash\n# canopy campaign shards: one array task per shard (written by `canopy slurm`)\n# submit.sh submits it from the campaign directory, where the logs then go\n#SBATCH --job-name=canopy-shards\n#SBATCH --array=0-{last}\n#SBATCH --cpus-per-task={cpus}\n#SBATCH --output=slurm-%A_%a.out\nset -euo pipefail\nexec {exe} {run} --threads \"${{SLURM_CPUS_PER_TASK:-1}}\" --shard \"${{SLURM_ARRAY_TASK_ID}}/{shards}\" --quiet\n",
        last = a.opts.shards - 1,
        cpus = a.opts.cpus_per_task,
        shards = a.opts.shards,
    );
    let merge = format!(
        "#!/bin/bash\n# merge the shards and check the requirements (written by `canopy slurm`)\n#SBATCH --job-name=canopy-merge\n#SBATCH --output=slurm-merge-%j.out\nset -uo pipefail\n{}",
        merge_and_check(&exe, &out)
    );
    let submit = format!(
        "#!/bin/bash\n# submit the shard array, then the merge once every shard succeeded; both jobs run in\n# the campaign directory (their working directory is where sbatch is run), so their logs go there\nset -euo pipefail\ncd {out}\narray=$(sbatch --parsable shards.sbatch)\nsbatch --parsable \"--dependency=afterok:${{array%%;*}}\" merge.sbatch\n"
    );
    write_scripts(
        &a.opts.out,
        &[
            ("shards.sbatch", array),
            ("merge.sbatch", merge),
            ("submit.sh", submit),
        ],
    )
}

/// `canopy slurm --method subset`: a level's chains as a job array, and the level barrier
/// after it, which merges the level and, while another is due, submits that level's array and
/// a barrier after it again.
fn subset_slurm(a: &ClusterArgs, exe: &str, out: &str, run: &str) -> Result<(), Failure> {
    let level = format!(
        "#!/bin/bash\n# canopy subset simulation: one level's chains, one array task per shard (written by\n# `canopy slurm --method subset`); the barrier submits it again for each level\n#SBATCH --job-name=canopy-level\n#SBATCH --array=0-{last}\n#SBATCH --cpus-per-task={cpus}\n#SBATCH --output=slurm-level-%A_%a.out\nset -euo pipefail\nexec {exe} {run} --threads \"${{SLURM_CPUS_PER_TASK:-1}}\" --shard \"${{SLURM_ARRAY_TASK_ID}}/{shards}\" --quiet\n",
        last = a.opts.shards - 1,
        cpus = a.opts.cpus_per_task,
        shards = a.opts.shards,
    );
    let barrier = format!(
        "#!/bin/bash\n# canopy subset simulation: the level barrier (written by `canopy slurm --method subset`):\n# merges the level just run, computes the next threshold and seeds, and submits the next\n# level's array and this barrier after it, until the estimate is done\n#SBATCH --job-name=canopy-barrier\n#SBATCH --output=slurm-barrier-%j.out\nset -euo pipefail\ncd {out}\n{exe} {run} --threads 1 --merge-shards {shards}\nif [ -e shards/next-level ]; then\n  array=$(sbatch --parsable level.sbatch)\n  sbatch --parsable \"--dependency=afterok:${{array%%;*}}\" barrier.sbatch\nfi\n",
        shards = a.opts.shards,
    );
    let submit = format!(
        "#!/bin/bash\n# submit the first level's array and the barrier after it (which submits the levels after);\n# from the campaign directory, where the jobs' logs go. Run again to resume.\nset -euo pipefail\ncd {out}\narray=$(sbatch --parsable level.sbatch)\nsbatch --parsable \"--dependency=afterok:${{array%%;*}}\" barrier.sbatch\n"
    );
    write_scripts(
        &a.opts.out,
        &[
            ("level.sbatch", level),
            ("barrier.sbatch", barrier),
            ("submit.sh", submit),
        ],
    )
}
