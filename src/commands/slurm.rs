//! `canopy slurm`: batch scripts for a sharded campaign on a Slurm cluster.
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

/// `canopy slurm`: an sbatch job array that runs the shards, and a dependent merge-and-check job.
pub fn slurm(a: &SlurmArgs) -> Result<(), Failure> {
    if a.shards == 0 {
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
        word("--out", &abs(&a.out))?,
    );
    let scenario = match &a.scenario {
        Some(s) => format!(" {}", word("the scenario", &abs(s))?),
        None => String::new(),
    };
    let wall = a
        .max_run_wall_s
        .map(|w| format!(" --max-run-wall-s {w}"))
        .unwrap_or_default();
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("creating {}", a.out.display()))
        .map_err(output)?;
    let array = format!(
        "#!/bin/bash\n# canopy campaign shards: one array task per shard (written by `canopy slurm`)\n# submit.sh submits it from the campaign directory, where the logs then go\n#SBATCH --job-name=canopy-shards\n#SBATCH --array=0-{last}\n#SBATCH --cpus-per-task={cpus}\n#SBATCH --output=slurm-%A_%a.out\nset -euo pipefail\nexec {exe} run{scenario} --dispersions {disp} -n {runs} --seed {seed} --batch-size {batch} --out {out} --threads \"${{SLURM_CPUS_PER_TASK:-1}}\" --shard \"${{SLURM_ARRAY_TASK_ID}}/{shards}\"{wall}{set} --quiet\n",
        last = a.shards - 1,
        cpus = a.cpus_per_task,
        runs = a.runs,
        seed = a.seed,
        batch = a.batch_size,
        shards = a.shards,
    );
    let merge = format!(
        "#!/bin/bash\n# merge the shards and check the requirements (written by `canopy slurm`)\n#SBATCH --job-name=canopy-merge\n#SBATCH --output=slurm-merge-%j.out\nset -uo pipefail\n# merge exits 5 when the merged campaign has failed runs: check judges it all the same\n{exe} merge {out}; merged=$?\nif [ \"$merged\" -ne 0 ] && [ \"$merged\" -ne 5 ]; then exit \"$merged\"; fi\n{exe} check {out} || exit $?\nexit \"$merged\"\n"
    );
    let submit = format!(
        "#!/bin/bash\n# submit the shard array, then the merge once every shard succeeded; both jobs run in\n# the campaign directory (their working directory is where sbatch is run), so their logs go there\nset -euo pipefail\ncd {out}\narray=$(sbatch --parsable shards.sbatch)\nsbatch --parsable \"--dependency=afterok:${{array%%;*}}\" merge.sbatch\n"
    );
    for (name, text) in [
        ("shards.sbatch", array),
        ("merge.sbatch", merge),
        ("submit.sh", submit),
    ] {
        let p = a.out.join(name);
        std::fs::write(&p, text)
            .with_context(|| format!("writing {}", p.display()))
            .map_err(output)?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let _ = std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o755));
        }
    }
    say!(
        "wrote {0}/shards.sbatch, {0}/merge.sbatch and {0}/submit.sh; run {1} on the cluster",
        a.out.display(),
        shell_word(&a.out.join("submit.sh").display().to_string())
    );
    Ok(())
}

/// Arguments of `canopy slurm`.
pub struct SlurmArgs {
    pub scenario: Option<PathBuf>,
    pub dispersions: Option<PathBuf>,
    pub runs: u64,
    pub seed: u64,
    pub batch_size: u64,
    pub shards: u64,
    pub cpus_per_task: usize,
    pub out: PathBuf,
    pub max_run_wall_s: Option<f64>,
    pub overrides: Vec<canopy_dispersion::Override>,
}
