//! Dispersed campaigns: thread-count independence, replay, failed runs, the CLI.

mod advice;
mod failures;
mod first_use;
mod output_faults;
mod pbs_scripts;
mod progress;
mod provenance;
#[cfg(feature = "root-tests")]
mod root_only;
mod slurm_scripts;
mod subset;
mod subset_shards;
mod travels;

use crate::scenario::repo;
use canopy_campaign::{Campaign, Settings};
use canopy_parquet::{TypedColumn, Values};
use std::path::{Path, PathBuf};
use tempfile::TempDir;

/// A path `<tmp>/canopy-campaign-XXXXXX/<name>`, not yet created, and the temporary directory
/// holding it: bound for the test's duration, it removes everything in it when it drops, also
/// when the test fails.
fn scratch(name: &str) -> (TempDir, PathBuf) {
    let tmp = tempfile::Builder::new()
        .prefix("canopy-campaign-")
        .tempdir()
        .unwrap();
    let path = tmp.path().join(name);
    (tmp, path)
}

fn load(
    disp: &str,
) -> (
    canopy_config::ScenarioSource,
    canopy_dispersion::DispersionFile,
) {
    let d = canopy_dispersion::load_dispersions(&repo(disp)).unwrap_or_else(|e| panic!("{e}"));
    let s = canopy_config::load_source(&d.scenario).unwrap_or_else(|e| panic!("{e}"));
    (s, d)
}

/// Bit-level view of a table (NaN-safe equality).
fn bits(t: &[TypedColumn]) -> Vec<(String, Vec<String>)> {
    t.iter()
        .map(|c| {
            let v = match &c.values {
                Values::F64(v) => v.iter().map(|x| format!("{:016x}", x.to_bits())).collect(),
                Values::U64(v) => v.iter().map(|x| x.to_string()).collect(),
                Values::Text(v) => v.iter().map(|x| format!("{x:?}")).collect(),
            };
            (c.name.clone(), v)
        })
        .collect()
}

/// The build identity the binary records (the root package's build script sets it for the
/// tests as for the binary).
pub(crate) fn this_build() -> canopy_campaign::Build {
    canopy_campaign::this_build!()
}

fn run_into(campaign: &Campaign, out: &Path, threads: usize, runs: u64) {
    let s = Settings {
        seed: 42,
        runs,
        batch_size: 7,
        threads: Some(threads),
        shard: None,
    };
    campaign.run(&s, out, &mut |_| {}).unwrap();
}

#[test]
fn one_and_two_threads_give_identical_parquet_files() {
    let (source, disp) = load("tests/data/dispersions-test.yaml");
    let c = Campaign::new(&source, Some(&disp), this_build());
    let ((_ta, a), (_tb, b)) = (scratch("t1"), scratch("t2"));
    run_into(&c, &a, 1, 20);
    run_into(&c, &b, 2, 20);
    let parts = |d: &Path| {
        let mut v: Vec<PathBuf> = std::fs::read_dir(d.join("summary"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        v.sort();
        v
    };
    let (pa, pb) = (parts(&a), parts(&b));
    assert_eq!(pa.len(), 3, "20 runs in batches of 7");
    for (x, y) in pa.iter().zip(&pb) {
        assert_eq!(
            std::fs::read(x).unwrap(),
            std::fs::read(y).unwrap(),
            "{} differs between 1 and 2 threads",
            x.display()
        );
    }
    let t = canopy_summary::read_summary(&a).unwrap();
    let Values::U64(ids) = &t[0].values else {
        panic!()
    };
    assert_eq!(ids, &(0..20).collect::<Vec<u64>>());
    // the dispersions really vary the runs
    let col = |n: &str| {
        t.iter()
            .find(|c| c.name == n)
            .unwrap_or_else(|| panic!("no column {n}"))
    };
    let Values::F64(k) = &col("in.lines.riser.stiffness_n_per_m").values else {
        panic!()
    };
    assert!(k.iter().all(|x| (0.7..=1.3).contains(x)) && k.iter().any(|x| (x - 1.0).abs() > 0.02));
    let Values::F64(p) = &col("line.riser.peak_n").values else {
        panic!()
    };
    assert!(p.iter().all(|x| x.is_finite() && *x > 1e4));
}

#[test]
fn replay_of_a_run_reproduces_its_summary_row() {
    let (source, disp) = load("tests/data/dispersions-test.yaml");
    let c = Campaign::new(&source, Some(&disp), this_build());
    let (_tmp, dir) = scratch("replay");
    run_into(&c, &dir, 2, 12);
    let all = canopy_summary::read_summary(&dir).unwrap();
    for k in [0u64, 5, 11] {
        // alone, with a time history being recorded
        let rec = c.run_one(42, k, Some(50.0));
        assert!(rec.result.as_ref().unwrap().history.is_some());
        let row = c.table(&[rec]);
        let campaign_row: Vec<(String, Vec<String>)> = bits(&all)
            .into_iter()
            .map(|(n, v)| (n, vec![v[k as usize].clone()]))
            .collect();
        assert_eq!(bits(&row), campaign_row, "run {k}");
    }
}

#[test]
fn failed_runs_are_recorded_with_their_reason_and_the_campaign_goes_on() {
    let (source, disp) = load("tests/data/dispersions-failing.yaml");
    let mut c = Campaign::new(&source, Some(&disp), this_build());
    c.inject_panic_at(3);
    let (_tmp, dir) = scratch("failing");
    let m = c
        .run(
            &Settings {
                seed: 9,
                runs: 30,
                batch_size: 10,
                threads: Some(2),
                shard: None,
            },
            &dir,
            &mut |_| {},
        )
        .unwrap();
    let t = canopy_summary::read_summary(&dir).unwrap();
    let col = |n: &str| t.iter().find(|c| c.name == n).unwrap().values.clone();
    let (Values::Text(status), Values::Text(error), Values::F64(k)) = (
        col("status"),
        col("error"),
        col("in.lines.riser.stiffness_n_per_m"),
    ) else {
        panic!()
    };
    assert_eq!(status.len(), 30, "every run has a row");
    assert_eq!(status[3].as_deref(), Some("failed"));
    assert!(
        error[3]
            .as_deref()
            .unwrap()
            .starts_with("panic: injected fault in run 3"),
        "{:?}",
        error[3]
    );
    let mut invalid = 0;
    for i in (0..30).filter(|i| *i != 3) {
        if k[i] <= 0.0 {
            invalid += 1;
            assert_eq!(status[i].as_deref(), Some("failed"));
            let e = error[i].as_deref().unwrap();
            assert!(
                e.contains("lines.riser.stiffness_n_per_m: must be > 0"),
                "run {i}: {e}"
            );
        } else {
            assert_eq!(status[i].as_deref(), Some("ok"), "run {i}: {:?}", error[i]);
            assert!(error[i].is_none());
        }
    }
    assert!(invalid > 0, "the draw range puts some stiffness below zero");
    assert_eq!(m.counts.failed, invalid + 1);
}

#[test]
fn cli_run_check_and_replay() {
    let (_tmp, dir) = scratch("cli");
    let canopy = || {
        let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_canopy"));
        c.current_dir(repo(""));
        c
    };
    let r = canopy()
        .args([
            "run",
            "--dispersions",
            "tests/data/dispersions-test.yaml",
            "-n",
            "10",
            "--threads",
            "2",
            "--quiet",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(m["runs"], 10);
    assert_eq!(m["counts"]["ok"], 10);
    assert_eq!(m["scenario_sha256"].as_str().unwrap().len(), 64);
    // the same finished campaign again is a no-op; a different one in the same place is refused
    let again = canopy()
        .args([
            "run",
            "--dispersions",
            "tests/data/dispersions-test.yaml",
            "-n",
            "10",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(again.status.success());
    let said = String::from_utf8_lossy(&again.stdout);
    assert!(
        said.contains("already complete: all 10 runs (10 ok, 0 failed) were in")
            && said.contains("nothing was run (--force to start over)"),
        "{said}"
    );
    // no rate for runs that were not run
    assert!(
        !String::from_utf8_lossy(&again.stderr).contains("runs/s"),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    let other = canopy()
        .args([
            "run",
            "--dispersions",
            "tests/data/dispersions-test.yaml",
            "-n",
            "11",
            "--quiet",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(other.status.code(), Some(2));
    let rp = canopy()
        .args(["replay"])
        .arg(&dir)
        .args(["--run", "4", "--quiet"])
        .output()
        .unwrap();
    assert!(
        rp.status.success(),
        "{}",
        String::from_utf8_lossy(&rp.stderr)
    );
    assert!(
        dir.join("replay-4/history.parquet").exists()
            && dir.join("replay-4/figures/line-tensions.png").exists()
    );
    let bad = canopy()
        .args(["replay"])
        .arg(&dir)
        .args(["--run", "10"])
        .output()
        .unwrap();
    assert_eq!(
        bad.status.code(),
        Some(2),
        "run 10 is outside a 10-run campaign"
    );
}

fn part_bytes(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir.join("summary"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with("part-")
        })
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

fn canopy_cmd() -> std::process::Command {
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_canopy"));
    c.current_dir(repo(""));
    c
}

const SMOKE: [&str; 8] = [
    "run",
    "--dispersions",
    "dispersions/smoke.yaml",
    "-n",
    "24",
    "--batch-size",
    "3",
    "--quiet",
];

/// The killed campaign: 24 batches of 2 Mars Smart Lander runs, so that when its first part
/// file appears most of its work is still ahead, on any machine.
const KILLED: [&str; 8] = [
    "run",
    "--dispersions",
    "dispersions/smoke.yaml",
    "-n",
    "48",
    "--batch-size",
    "2",
    "--quiet",
];

/// Finished part files in `dir` (none when its summary folder is not there yet).
fn parts_in(dir: &Path) -> usize {
    std::fs::read_dir(dir.join("summary"))
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| {
            let n = e.file_name().to_string_lossy().into_owned();
            n.starts_with("part-") && n.ends_with(".parquet")
        })
        .count()
}

/// Runs `KILLED` into `dir` and SIGKILLs it as soon as it has written a part file more than
/// the `before` already there; returns how many there are after the kill. Panics if the
/// campaign exits by itself first, or writes nothing for two minutes.
fn kill_after_next_part(dir: &Path, before: usize) -> usize {
    use std::os::unix::process::ExitStatusExt;
    let mut child = canopy_cmd()
        .args(KILLED)
        .args(["--threads", "1", "--out"])
        .arg(dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(120);
    while parts_in(dir) <= before {
        if let Some(s) = child.try_wait().unwrap() {
            panic!("the campaign exited ({s}) before writing a part file past {before}");
        }
        assert!(
            std::time::Instant::now() < deadline,
            "no part file past {before} in two minutes"
        );
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().unwrap(); // SIGKILL
    let status = child.wait().unwrap();
    assert_eq!(
        status.signal(),
        Some(9),
        "the campaign was still running when killed ({status})"
    );
    let after = parts_in(dir);
    assert!(after < 24, "all 24 batches were written before the kill");
    after
}

#[test]
fn a_campaign_killed_with_sigkill_resumes_to_the_same_files() {
    let ((_tr, reference), (_tk, killed)) = (scratch("kill-ref"), scratch("kill"));
    let r = canopy_cmd()
        .args(KILLED)
        .args(["--threads", "2", "--out"])
        .arg(&reference)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(parts_in(&reference), 24);
    // killed once its first part file is there, resumed and killed again once it has added one
    let first = kill_after_next_part(&killed, 0);
    let second = kill_after_next_part(&killed, first);
    eprintln!("SIGKILLed with {first}, then {second}, of 24 part files written");
    let done = canopy_cmd()
        .args(KILLED)
        .args(["--threads", "2", "--out"])
        .arg(&killed)
        .output()
        .unwrap();
    assert!(
        done.status.success(),
        "{}",
        String::from_utf8_lossy(&done.stderr)
    );
    assert_eq!(
        part_bytes(&killed),
        part_bytes(&reference),
        "resumed campaign differs from the uninterrupted one"
    );
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(killed.join("manifest.json")).unwrap())
            .unwrap();
    assert_eq!(m["complete"], true);
    assert_eq!(m["counts"]["ok"], 48);
    assert_eq!(
        m["resumed_batches"].as_u64(),
        Some(second as u64),
        "the part files the kills left are kept, not run again"
    );
}

#[test]
fn shards_merged_equal_one_uninterrupted_campaign() {
    let ((_tw, whole), (_ts, sharded)) = (scratch("whole"), scratch("sharded"));
    let r = canopy_cmd()
        .args(SMOKE)
        .args(["--out"])
        .arg(&whole)
        .output()
        .unwrap();
    assert!(r.status.success());
    for i in 0..3 {
        let s = canopy_cmd()
            .args(SMOKE)
            .args(["--threads", "1", "--shard", &format!("{i}/3"), "--out"])
            .arg(&sharded)
            .output()
            .unwrap();
        assert!(s.status.success(), "{}", String::from_utf8_lossy(&s.stderr));
        if i == 1 {
            // two shards of three: merge names the runs still missing and fails
            let m = canopy_cmd().arg("merge").arg(&sharded).output().unwrap();
            assert_eq!(m.status.code(), Some(2));
            let text = String::from_utf8_lossy(&m.stdout);
            assert!(text.contains("missing runs: 6-8, 15-17"), "{text}");
        }
    }
    let m = canopy_cmd().arg("merge").arg(&sharded).output().unwrap();
    assert!(
        m.status.success(),
        "{}{}",
        String::from_utf8_lossy(&m.stdout),
        String::from_utf8_lossy(&m.stderr)
    );
    assert_eq!(part_bytes(&sharded), part_bytes(&whole));
    // the merged directory reads, checks and replays like a single-process one
    let c = canopy_cmd().arg("check").arg(&sharded).output().unwrap();
    assert!(c.status.success(), "{}", String::from_utf8_lossy(&c.stdout));
    let rp = canopy_cmd()
        .arg("replay")
        .arg(&sharded)
        .args(["--run", "7", "--quiet"])
        .output()
        .unwrap();
    assert!(
        rp.status.success(),
        "{}",
        String::from_utf8_lossy(&rp.stderr)
    );
}
