//! `canopy pbs` writes PBS Pro scripts: `submit.sh`, run with the stand-in qsub of
//! `tests/data/pbs/qsub` on PATH (it runs every subjob as PBS would, started in another
//! directory with `PBS_ARRAY_INDEX`, `PBS_O_WORKDIR` and `NCPUS` set, and honours
//! `-W depend=afterok:`), runs a 4-shard campaign into a directory whose name a shell would
//! interpret, merges it, and the merged part files equal the single-process campaign's byte
//! for byte; nothing hidden in the name is ever run.

use super::{canopy_cmd, scratch};
use crate::scenario::repo;
use std::path::Path;
use std::process::Command;

const CAMPAIGN: [&str; 9] = [
    "scenarios/single-chute-descent.yaml",
    "--dispersions",
    "tests/data/dispersions-test.yaml",
    "-n",
    "8",
    "--batch-size",
    "1",
    "--seed",
    "5",
];

/// Runs `submit.sh` of `out` from `elsewhere` with the stub qsub on PATH; returns the stub's
/// call log.
fn submit(root: &Path, out: &Path) -> String {
    let (bin, elsewhere, state) = (root.join("bin"), root.join("elsewhere"), root.join("pbs"));
    std::fs::create_dir_all(&bin).unwrap();
    std::fs::create_dir_all(&elsewhere).unwrap();
    std::os::unix::fs::symlink(repo("tests/data/pbs/qsub"), bin.join("qsub")).unwrap();
    let log = root.join("qsub.log");
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let s = Command::new(out.join("submit.sh"))
        .current_dir(&elsewhere)
        .env("PATH", path)
        .env("STUB_QSUB_LOG", &log)
        .env("STUB_QSUB_STATE", &state)
        .output()
        .unwrap();
    assert!(
        s.status.success(),
        "submit.sh failed: {}{}\n{}",
        String::from_utf8_lossy(&s.stdout),
        String::from_utf8_lossy(&s.stderr),
        logs(out)
    );
    assert_eq!(String::from_utf8_lossy(&s.stdout), "101.stub\n");
    assert!(
        std::fs::read_dir(&elsewhere).unwrap().next().is_none(),
        "nothing is written where submit.sh was run from"
    );
    std::fs::read_to_string(&log).unwrap()
}

/// The jobs' logs in `dir`, for a failure message.
fn logs(dir: &Path) -> String {
    let mut text = String::new();
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let n = e.file_name().to_string_lossy().into_owned();
        if n.starts_with("canopy-") {
            text += &format!("--- {n}\n{}", std::fs::read_to_string(e.path()).unwrap_or_default());
        }
    }
    text
}

#[test]
fn pbs_scripts_run_four_shards_that_merge_to_the_single_process_campaign() {
    let (_tmp, root) = scratch("pbs");
    std::fs::create_dir_all(&root).unwrap();
    let name = "pbs $(touch PWNED) `touch PWNED`; it's \"%j\" #";
    let out = root.join(name);
    let w = canopy_cmd()
        .arg("pbs")
        .args(CAMPAIGN)
        .args(["--shards", "4", "--cpus-per-task", "2", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(w.status.success(), "{}", String::from_utf8_lossy(&w.stderr));
    // qsub reads #PBS lines itself, with no shell: no path may be in them
    let shards = std::fs::read_to_string(out.join("shards.pbs")).unwrap();
    assert!(shards.contains("#PBS -J 0-3\n") && shards.contains("ncpus=2"), "{shards}");
    for script in ["shards.pbs", "merge.pbs"] {
        let text = std::fs::read_to_string(out.join(script)).unwrap();
        for line in text.lines().filter(|l| l.starts_with("#PBS")) {
            assert!(!line.contains("PWNED"), "{script}: {line}");
        }
    }
    let calls = submit(&root, &out);
    let cwd = format!("cwd={}", out.display());
    assert_eq!(
        calls,
        format!(
            "call\n{cwd}\narg=shards.pbs\ncall\n{cwd}\narg=-W\narg=depend=afterok:100[].stub\narg=merge.pbs\n"
        )
    );
    let mut pwned = super::slurm_scripts::find_named(&root, "PWNED");
    pwned.extend(Some(repo("PWNED")).filter(|p| p.exists()));
    assert!(pwned.is_empty(), "a command in the name was run: {pwned:?}");
    for i in 0..4 {
        let log = out.join(format!("canopy-shards.o100.{i}"));
        assert!(log.exists(), "no subjob log {}\n{}", log.display(), logs(&out));
    }
    let merge_log = std::fs::read_to_string(out.join("canopy-merge.o101")).unwrap();
    assert!(merge_log.contains("requirements"), "{merge_log}");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap())
            .unwrap();
    assert_eq!(m["complete"], true, "{}", logs(&out));
    assert_eq!(m["counts"]["ok"], 8);

    // the scripts name the inputs by absolute path (the jobs run elsewhere), and the part
    // files record the scenario as named: the single process names them the same way
    let single = root.join("single");
    let abs = |a: &str| match a.ends_with(".yaml") {
        true => repo(a).display().to_string(),
        false => a.to_string(),
    };
    let r = canopy_cmd()
        .arg("run")
        .args(CAMPAIGN.map(abs))
        .args(["--threads", "2", "--quiet", "--out"])
        .arg(&single)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let names = |d: &Path| {
        let mut v: Vec<String> = std::fs::read_dir(d.join("summary"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    assert_eq!(names(&single), names(&out));
    assert_eq!(names(&out).len(), 8);
    for f in names(&single) {
        let a = std::fs::read(single.join("summary").join(&f)).unwrap();
        let b = std::fs::read(out.join("summary").join(&f)).unwrap();
        assert!(a == b, "{f} differs between the PBS shards and the single process");
    }
}

#[test]
fn pbs_holds_the_merge_when_a_subjob_fails() {
    let (_tmp, root) = scratch("pbs-fail");
    std::fs::create_dir_all(&root).unwrap();
    let out = root.join("campaign");
    let w = canopy_cmd()
        .arg("pbs")
        .args(CAMPAIGN)
        .args(["--shards", "2", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(w.status.success(), "{}", String::from_utf8_lossy(&w.stderr));
    // the second shard cannot write its part files: its subjob fails, so the merge must not run
    let shards = std::fs::read_to_string(out.join("shards.pbs")).unwrap();
    let broken = shards.replace(
        "exec ",
        "if [ \"$PBS_ARRAY_INDEX\" = 1 ]; then exit 3; fi\nexec ",
    );
    std::fs::write(out.join("shards.pbs"), broken).unwrap();
    submit(&root, &out);
    assert!(
        !out.join("canopy-merge.o101").exists(),
        "the merge ran after a failed subjob"
    );
    assert!(!out.join("manifest.json").exists() || {
        let m: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap())
                .unwrap();
        m["complete"] != true
    });
}

#[test]
fn pbs_refuses_a_single_shard() {
    let r = canopy_cmd()
        .args(["pbs", "--dispersions", "tests/data/dispersions-test.yaml", "--shards", "1"])
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("at least two subjobs"));
}
