//! `canopy pbs`: batch scripts for a sharded campaign on a PBS Pro cluster (NAS Pleiades and
//! Aitken, for one): a job array whose subjob `$PBS_ARRAY_INDEX` runs one shard, and a merge
//! and check held by `-W depend=afterok:` on the whole array.
//!
//! As for Slurm ([`super::slurm`]) every path is one shell word of the script body, never in a
//! `#PBS` directive (qsub reads those itself); PBS starts a job in the user's home directory,
//! so each script changes to the campaign directory first, and `submit.sh` submits from there,
//! so the jobs' logs (`canopy-shards.oJOB.INDEX`, `canopy-merge.oJOB`) land in it.

use super::slurm::{ClusterArgs, JobWords, job_words, write_scripts};
use crate::failure::{Failure, input};
use anyhow::anyhow;

/// `canopy pbs`.
pub fn pbs(a: &ClusterArgs) -> Result<(), Failure> {
    if a.opts.shards < 2 {
        return Err(input(anyhow!(
            "--shards must be >= 2: a PBS job array has at least two subjobs (one shard is a plain `canopy run` in a job)"
        )));
    }
    let JobWords { exe, out, run } = job_words(a)?;
    if a.subset.is_some() {
        return subset_pbs(a, &exe, &out, &run);
    }
    let array = format!(
        "#!/bin/bash\n# canopy campaign shards: one subjob per shard (written by `canopy pbs`)\n#PBS -N canopy-shards\n#PBS -J 0-{last}\n#PBS -l select=1:ncpus={cpus}\n#PBS -j oe\nset -euo pipefail\ncd {out}\nexec {exe} {run} --threads \"${{NCPUS:-1}}\" --shard \"${{PBS_ARRAY_INDEX}}/{shards}\" --quiet\n",
        last = a.opts.shards - 1,
        cpus = a.opts.cpus_per_task,
        shards = a.opts.shards,
    );
    let merge = format!(
        "#!/bin/bash\n# merge the shards and check the requirements (written by `canopy pbs`)\n#PBS -N canopy-merge\n#PBS -j oe\nset -uo pipefail\ncd {out} || exit\n{}",
        super::slurm::merge_and_check(&exe, &out)
    );
    let submit = format!(
        "#!/bin/bash\n# submit the shard array, then the merge once every subjob succeeded; from the campaign\n# directory, so that the jobs' logs go there\nset -euo pipefail\ncd {out}\narray=$(qsub shards.pbs)\nqsub -W \"depend=afterok:${{array}}\" merge.pbs\n"
    );
    write_scripts(
        &a.opts.out,
        &[
            ("shards.pbs", array),
            ("merge.pbs", merge),
            ("submit.sh", submit),
        ],
    )
}

/// `canopy pbs --method subset`: a level's chains as a job array, and the level barrier after
/// it, which merges the level and, while another is due, submits that level's array and a
/// barrier after it again.
fn subset_pbs(a: &ClusterArgs, exe: &str, out: &str, run: &str) -> Result<(), Failure> {
    let level = format!(
        "#!/bin/bash\n# canopy subset simulation: one level's chains, one subjob per shard (written by\n# `canopy pbs --method subset`); the barrier submits it again for each level\n#PBS -N canopy-level\n#PBS -J 0-{last}\n#PBS -l select=1:ncpus={cpus}\n#PBS -j oe\nset -euo pipefail\ncd {out}\nexec {exe} {run} --threads \"${{NCPUS:-1}}\" --shard \"${{PBS_ARRAY_INDEX}}/{shards}\" --quiet\n",
        last = a.opts.shards - 1,
        cpus = a.opts.cpus_per_task,
        shards = a.opts.shards,
    );
    let barrier = format!(
        "#!/bin/bash\n# canopy subset simulation: the level barrier (written by `canopy pbs --method subset`):\n# merges the level just run, computes the next threshold and seeds, and submits the next\n# level's array and this barrier after it, until the estimate is done\n#PBS -N canopy-barrier\n#PBS -j oe\nset -euo pipefail\ncd {out}\n{exe} {run} --threads 1 --merge-shards {shards}\nif [ -e shards/next-level ]; then\n  array=$(qsub level.pbs)\n  qsub -W \"depend=afterok:${{array}}\" barrier.pbs\nfi\n",
        shards = a.opts.shards,
    );
    let submit = format!(
        "#!/bin/bash\n# submit the first level's array and the barrier after it (which submits the levels after);\n# from the campaign directory, where the jobs' logs go. Run again to resume.\nset -euo pipefail\ncd {out}\narray=$(qsub level.pbs)\nqsub -W \"depend=afterok:${{array}}\" barrier.pbs\n"
    );
    write_scripts(
        &a.opts.out,
        &[
            ("level.pbs", level),
            ("barrier.pbs", barrier),
            ("submit.sh", submit),
        ],
    )
}
