//! `canopy slurm` writes scripts, and scripts are code: a campaign directory whose name a shell
//! would split or interpret (spaces, `$(...)`, backquotes, `;`, quotes) is one word in every
//! script, and `submit.sh`, run from anywhere with a stand-in `sbatch` on PATH that runs the
//! jobs as Slurm would, really runs the sharded campaign into that directory and merges it,
//! with no command hidden in the name ever run. A name no quoting carries (a line break) is
//! refused with exit 2 before anything is written.

use super::{canopy_cmd, scratch};
use std::path::{Path, PathBuf};
use std::process::Command;

/// A stand-in for sbatch. It logs its working directory and arguments, then runs the script
/// the way Slurm does: from a copy, in the directory sbatch was run from, with the output
/// file of the script's `#SBATCH --output` pattern (relative to that directory); an array once
/// per task index with `SLURM_ARRAY_TASK_ID` and `SLURM_CPUS_PER_TASK` set. It prints the job
/// id as `sbatch --parsable` does on a named cluster (`id;cluster`).
const STUB_SBATCH: &str = r#"#!/bin/bash
set -euo pipefail
printf 'call\ncwd=%s\n' "$PWD" >> "$STUB_SBATCH_LOG"
printf 'arg=%s\n' "$@" >> "$STUB_SBATCH_LOG"
script=${!#}
jobid=$((100 + $(grep -c '^call$' "$STUB_SBATCH_LOG")))
directive() { sed -n "s/^#SBATCH --$1=//p" "$script"; }
pattern=$(directive output)
last=$(directive array | sed 's/^0-//')
cpus=$(directive cpus-per-task)
spool=$(mktemp)
trap 'rm -f "$spool"' EXIT
cp "$script" "$spool"
if [ -n "$last" ]; then
  for i in $(seq 0 "$last"); do
    log=$(printf '%s' "$pattern" | sed -e "s/%A/$jobid/g" -e "s/%a/$i/g")
    SLURM_JOB_ID=$jobid SLURM_ARRAY_TASK_ID=$i SLURM_CPUS_PER_TASK=${cpus:-1} \
      bash "$spool" > "$log" 2>&1
  done
else
  log=$(printf '%s' "$pattern" | sed -e "s/%j/$jobid/g")
  SLURM_JOB_ID=$jobid bash "$spool" > "$log" 2>&1
fi
echo "$jobid;stub"
"#;

/// Every path under `dir` (itself included) whose file name is exactly `name`.
pub(super) fn find_named(dir: &Path, name: &str) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let p = e.path();
        if e.file_name() == name {
            found.push(p.clone());
        }
        if e.file_type().is_ok_and(|t| t.is_dir()) {
            found.extend(find_named(&p, name));
        }
    }
    found
}

/// The logs the jobs left in `dir`, for a failure message.
fn job_logs(dir: &Path) -> String {
    let mut text = String::new();
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let n = e.file_name().to_string_lossy().into_owned();
        if n.starts_with("slurm-") {
            text += &format!(
                "--- {n}\n{}",
                std::fs::read_to_string(e.path()).unwrap_or_default()
            );
        }
    }
    text
}

/// `canopy slurm` for a 4-run campaign in 2 shards into `root/<name>`, then `submit.sh` run
/// from another directory with the stub sbatch on PATH; checks the campaign ran and merged
/// there and that nothing named `PWNED` appeared.
fn submit_into(root: &Path, name: &str) {
    let out = root.join(name);
    let (bin, elsewhere) = (root.join("bin"), root.join("elsewhere"));
    std::fs::create_dir_all(&bin).unwrap();
    std::fs::create_dir_all(&elsewhere).unwrap();
    let stub = bin.join("sbatch");
    std::fs::write(&stub, STUB_SBATCH).unwrap();
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&stub, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    let w = canopy_cmd()
        .args([
            "slurm",
            "scenarios/single-chute-descent.yaml",
            "--dispersions",
            "tests/data/dispersions-test.yaml",
            "-n",
            "4",
            "--batch-size",
            "1",
            "--shards",
            "2",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(w.status.success(), "{}", String::from_utf8_lossy(&w.stderr));
    // sbatch reads #SBATCH lines itself, with no shell: no path may be in them
    for script in ["shards.sbatch", "merge.sbatch"] {
        let text = std::fs::read_to_string(out.join(script)).unwrap();
        for line in text.lines().filter(|l| l.starts_with("#SBATCH")) {
            assert!(!line.contains(name), "{script}: {line}");
        }
    }

    let log = root.join("sbatch.log");
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let s = Command::new(out.join("submit.sh"))
        .current_dir(&elsewhere)
        .env("PATH", path)
        .env("STUB_SBATCH_LOG", &log)
        .output()
        .unwrap();
    // the jobs run in the campaign directory, submit.sh in `elsewhere`, `canopy slurm` in
    // the repository: a command in the name would have run in one of them
    let mut pwned = find_named(root, "PWNED");
    pwned.extend(Some(super::repo("PWNED")).filter(|p| p.exists()));
    assert!(
        pwned.is_empty(),
        "a command in the directory's name was run: {pwned:?}"
    );
    assert!(
        s.status.success(),
        "submit.sh failed: {}{}\n{}",
        String::from_utf8_lossy(&s.stdout),
        String::from_utf8_lossy(&s.stderr),
        job_logs(&out)
    );
    // the array, then the merge depending on it, both submitted from the campaign directory
    let calls = std::fs::read_to_string(&log).unwrap();
    let cwd = format!("cwd={}", out.display());
    assert_eq!(
        calls,
        format!(
            "call\n{cwd}\narg=--parsable\narg=shards.sbatch\ncall\n{cwd}\narg=--parsable\narg=--dependency=afterok:101\narg=merge.sbatch\n"
        )
    );
    assert_eq!(String::from_utf8_lossy(&s.stdout), "102;stub\n");

    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap())
            .unwrap_or_else(|e| panic!("{e}\n{}", job_logs(&out)));
    assert_eq!(m["complete"], true, "{}", job_logs(&out));
    assert_eq!(m["counts"]["ok"], 4);
    let parts = std::fs::read_dir(out.join("summary")).unwrap().count();
    assert_eq!(parts, 4, "one part file per run with --batch-size 1");
    for f in ["slurm-101_0.out", "slurm-101_1.out", "slurm-merge-102.out"] {
        assert!(out.join(f).exists(), "no {f} in the campaign directory");
    }
    assert!(
        std::fs::read_dir(&elsewhere).unwrap().next().is_none(),
        "nothing is written where submit.sh was run from"
    );
}

#[test]
fn slurm_scripts_run_a_campaign_into_a_directory_with_spaces() {
    let (_tmp, root) = scratch("slurm-spaces");
    std::fs::create_dir_all(&root).unwrap();
    submit_into(&root, "my campaign  dir");
}

#[test]
fn slurm_scripts_never_run_a_command_hidden_in_the_directory_name() {
    let (_tmp, root) = scratch("slurm-hostile");
    std::fs::create_dir_all(&root).unwrap();
    submit_into(
        &root,
        "x$(touch PWNED) `touch PWNED`; touch PWNED & it's \"%j\" \\ #",
    );
}

#[test]
fn slurm_refuses_an_out_path_with_a_line_break_and_writes_nothing() {
    let (_tmp, root) = scratch("slurm-newline");
    std::fs::create_dir_all(&root).unwrap();
    let out = root.join("a\n#SBATCH --wrap=touch PWNED\nb");
    let r = canopy_cmd()
        .args([
            "slurm",
            "--dispersions",
            "tests/data/dispersions-test.yaml",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("--out") && stderr.contains("line break"),
        "{stderr}"
    );
    assert!(
        std::fs::read_dir(&root).unwrap().next().is_none(),
        "nothing is written"
    );
}
