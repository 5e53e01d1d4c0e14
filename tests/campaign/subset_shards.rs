//! Subset simulation on a cluster: each level's chains split across array tasks (`--shard
//! I/N`), the level barrier (`--merge-shards N`) merging them and choosing the next level.
//! Through the scripts of `canopy pbs --method subset`, with the stand-in qsub, into a
//! directory whose name a shell would interpret, the estimate and every part file equal the
//! single process's bit for bit; a lost shard is named by the barrier and is the only thing
//! run again; a lost level is gathered again from its shard files without a run.

use super::{canopy_cmd, scratch};
use crate::scenario::repo;
use std::path::Path;
use std::process::{Command, Output};

const SUBSET: [&str; 10] = [
    "scenarios/single-chute-descent.yaml",
    "--method",
    "subset",
    "--failure",
    "line.riser.peak_n > 90000",
    "--samples-per-level",
    "40",
    "--seed",
    "3",
    "--quiet",
];

fn canopy(args: &[&str], extra: &[&str], out: &Path) -> Output {
    canopy_cmd()
        .args(args)
        .args(SUBSET)
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn estimate(dir: &Path) -> serde_json::Value {
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap())
            .unwrap();
    assert_eq!(m["complete"], true);
    m["subset"]["estimate"].clone()
}

/// Every part file of `a` equals `b`'s byte for byte, and there are as many.
fn same_parts(a: &Path, b: &Path) {
    let names = |d: &Path| {
        let mut v: Vec<String> = std::fs::read_dir(d.join("summary"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    assert_eq!(names(a), names(b));
    for f in names(a) {
        let (x, y) = (
            std::fs::read(a.join("summary").join(&f)).unwrap(),
            std::fs::read(b.join("summary").join(&f)).unwrap(),
        );
        assert!(x == y, "{f} differs");
    }
}

#[test]
fn pbs_subset_scripts_give_the_single_process_estimate_bit_for_bit() {
    let (_tmp, root) = scratch("subset-pbs");
    // the scripts name the scenario by absolute path (the jobs run elsewhere), and the part
    // files record it as named: the single process names it the same way
    let single = root.join("single");
    let scenario = repo(SUBSET[0]);
    let o = canopy_cmd()
        .arg("run")
        .arg(&scenario)
        .args(&SUBSET[1..])
        .args(["--threads", "2", "--out"])
        .arg(&single)
        .output()
        .unwrap();
    ok(&o);
    let want = estimate(&single);
    assert!(want["levels"].as_array().unwrap().len() >= 3, "{want}");

    let out = root.join("subset $(touch PWNED) it's");
    let w = canopy_cmd()
        .arg("pbs")
        .args(&SUBSET[..SUBSET.len() - 1])
        .args(["--shards", "3", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    ok(&w);
    let level = std::fs::read_to_string(out.join("level.pbs")).unwrap();
    assert!(level.contains("#PBS -J 0-2\n") && level.contains("--shard \"${PBS_ARRAY_INDEX}/3\""));
    let (bin, state) = (root.join("bin"), root.join("pbs"));
    std::fs::create_dir_all(&bin).unwrap();
    std::os::unix::fs::symlink(repo("tests/data/pbs/qsub"), bin.join("qsub")).unwrap();
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap_or_default());
    let log = root.join("qsub.log");
    let s = Command::new(out.join("submit.sh"))
        .current_dir(&root)
        .env("PATH", path)
        .env("STUB_QSUB_STATE", &state)
        .env("STUB_QSUB_LOG", &log)
        .output()
        .unwrap();
    ok(&s);
    assert!(!root.join("PWNED").exists() && !out.join("PWNED").exists());
    assert!(!state.join("home").join("PWNED").exists());
    // one array and one barrier per level, each barrier held on its level's array
    let calls = std::fs::read_to_string(&log).unwrap();
    let levels = want["levels"].as_array().unwrap().len();
    assert_eq!(calls.matches("arg=level.pbs").count(), levels, "{calls}");
    assert_eq!(calls.matches("arg=barrier.pbs").count(), levels, "{calls}");
    assert!(calls.contains("arg=depend=afterok:100[].stub\narg=barrier.pbs"), "{calls}");
    assert_eq!(estimate(&out), want, "the sharded estimate differs");
    same_parts(&single, &out);
    assert!(!out.join("shards/next-level").exists());
}

#[test]
fn a_lost_shard_is_named_and_alone_run_again_and_a_lost_level_is_gathered_again() {
    let (_tmp, root) = scratch("subset-resume");
    let (single, out) = (root.join("single"), root.join("sharded"));
    ok(&canopy(&["run"], &["--threads", "2"], &single));
    // level 0: tasks 0 and 2 ran, task 1 was lost; the barrier names it and merges nothing
    for i in ["0/3", "2/3"] {
        ok(&canopy(&["run"], &["--shard", i], &out));
    }
    let b = canopy(&["run"], &["--merge-shards", "3"], &out);
    let stderr = String::from_utf8_lossy(&b.stderr);
    assert_eq!(b.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("level 0") && stderr.contains("tasks 1 of 0..3"), "{stderr}");
    assert!(!out.join("summary/part-000000.parquet").exists());
    // the whole array again: tasks 0 and 2 keep their files, task 1 runs
    let mut kept = 0;
    for i in ["0/3", "1/3", "2/3"] {
        let said = canopy_cmd()
            .args(["run"])
            .args(&SUBSET[..SUBSET.len() - 1])
            .args(["--shard", i, "--out"])
            .arg(&out)
            .output()
            .unwrap();
        kept += usize::from(ok(&said).contains("kept"));
    }
    assert_eq!(kept, 2);
    // then the levels to the end, tasks and barrier in turn
    loop {
        ok(&canopy(&["run"], &["--merge-shards", "3"], &out));
        if !out.join("shards/next-level").exists() {
            break;
        }
        for i in ["0/3", "1/3", "2/3"] {
            ok(&canopy(&["run"], &["--shard", i], &out));
        }
    }
    assert_eq!(estimate(&out), estimate(&single));
    same_parts(&single, &out);
    // a level's part file lost: the barrier gathers it again from the shard files, no run
    let level1 = out.join("summary/part-000001.parquet");
    let before = std::fs::read(&level1).unwrap();
    std::fs::remove_file(&level1).unwrap();
    std::fs::remove_file(out.join("manifest.json")).unwrap();
    let o = canopy_cmd()
        .args(["run"])
        .args(&SUBSET[..SUBSET.len() - 1])
        .args(["--merge-shards", "3", "--threads", "1", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let said = ok(&o);
    assert!(String::from_utf8_lossy(&o.stderr).contains("kept from before"));
    assert!(said.contains("P(line.riser.peak_n > 90000)"), "{said}");
    assert_eq!(std::fs::read(&level1).unwrap(), before);
    assert_eq!(estimate(&out), estimate(&single));
}
