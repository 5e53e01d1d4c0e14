//! Fault injection: each numerical failure kind, crafted in `tests/data/failures/`, run as a
//! campaign through the CLI. Every run becomes a `failed` row whose reason names the kind, the
//! simulated time, the last event and the body and quantity at fault; the campaign goes on to
//! its end and then exits 5 (it finished with failed runs); and `canopy replay` of a failed run fails again with the same reason (bit for bit,
//! except the wall-clock kind, which depends on the machine and is rerun under the same limit).

use super::{canopy_cmd, scratch};
use canopy_parquet::Values;

/// (scenario stem, extra `canopy run` arguments, text every reason holds, bit-reproducible)
const KINDS: &[(&str, &[&str], &[&str], bool)] = &[
    (
        "non-finite",
        &[],
        &[
            "non-finite state at t = ",
            "of body '",
            "(after event 'open' at t = 0.000000 s)",
        ],
        true,
    ),
    (
        "step-floor",
        &[],
        &[
            "below the floor of 1e-2 s at t = ",
            "largest error in ",
            "of body '",
            "(after event 'open'",
        ],
        true,
    ),
    (
        "step-limit",
        &[],
        &[
            "step limit of 200 steps reached at t = ",
            "(after event 'open'",
        ],
        true,
    ),
    (
        "time-limit",
        &[],
        &[
            "simulated-time limit of 5 s reached, still flying: body 'payload' at ",
            "body 'canopy' at ",
            "(after event 'open'",
        ],
        true,
    ),
    (
        "wall-clock",
        &["--max-run-wall-s", "0.2"],
        &[
            "wall-clock limit of 0.2 s reached at simulated t = ",
            " steps (after event 'open'",
        ],
        false,
    ),
];

const RUNS: usize = 4;

#[test]
fn every_failure_kind_becomes_a_failed_row_that_replay_reproduces() {
    for (stem, extra, want, exact) in KINDS {
        let (_tmp, dir) = scratch(&format!("fail-{stem}"));
        let scenario = format!("tests/data/failures/{stem}.yaml");
        let r = canopy_cmd()
            .args([
                "run",
                &scenario,
                "--dispersions",
                "tests/data/failures/dispersions.yaml",
                "-n",
                &RUNS.to_string(),
                "--batch-size",
                "2",
            ])
            .args(["--threads", "2", "--quiet"])
            .args(*extra)
            .arg("--out")
            .arg(&dir)
            .output()
            .unwrap();
        assert_eq!(
            r.status.code(),
            Some(5),
            "{stem}: a campaign of failing runs finishes, then exits 5: {}",
            String::from_utf8_lossy(&r.stderr)
        );
        let m: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap())
                .unwrap();
        assert_eq!(m["counts"]["failed"], RUNS, "{stem}");
        let t = canopy_summary::read_summary(&dir).unwrap();
        let col = |n: &str| t.iter().find(|c| c.name == n).unwrap().values.clone();
        let (Values::Text(status), Values::Text(error)) = (col("status"), col("error")) else {
            panic!()
        };
        assert_eq!(status.len(), RUNS, "{stem}: every run has a row");
        for (i, (s, e)) in status.iter().zip(&error).enumerate() {
            assert_eq!(s.as_deref(), Some("failed"), "{stem} run {i}");
            let e = e.as_deref().unwrap_or_default();
            for w in *want {
                assert!(e.contains(w), "{stem} run {i}: reason lacks `{w}`: {e}");
            }
        }
        if *stem == "wall-clock" {
            assert_eq!(
                m["max_run_wall_s"], 0.2,
                "the limit is recorded in the manifest"
            );
            // the limit is part of the campaign's identity: resuming under another is refused
            let other = canopy_cmd()
                .args([
                    "run",
                    &scenario,
                    "--dispersions",
                    "tests/data/failures/dispersions.yaml",
                    "-n",
                    &RUNS.to_string(),
                    "--batch-size",
                    "2",
                ])
                .args(["--quiet", "--max-run-wall-s", "0.5", "--out"])
                .arg(&dir)
                .output()
                .unwrap();
            assert_eq!(other.status.code(), Some(2));
            assert!(
                String::from_utf8_lossy(&other.stderr)
                    .contains("max_run_wall_s changed (was 0.2, now 0.5)"),
                "{}",
                String::from_utf8_lossy(&other.stderr)
            );
        }
        // replay of run 1 fails the same way (exit 1), under the campaign's limits
        let rp = canopy_cmd()
            .arg("replay")
            .arg(&dir)
            .args(["--run", "1", "--quiet"])
            .output()
            .unwrap();
        assert_eq!(
            rp.status.code(),
            Some(1),
            "{stem}: replay exit code: {}",
            String::from_utf8_lossy(&rp.stderr)
        );
        let stderr = String::from_utf8_lossy(&rp.stderr);
        let row = error[1].as_deref().unwrap();
        if *exact {
            assert_eq!(
                stderr.trim_end(),
                format!("error: run 1 failed: {row}"),
                "{stem}: replay differs from the row"
            );
        } else {
            for w in *want {
                assert!(
                    stderr.contains(w),
                    "{stem}: replay reason lacks `{w}`: {stderr}"
                );
            }
        }
        assert!(
            !dir.join("replay-1").exists(),
            "{stem}: a failed replay wrote output"
        );
    }
}
