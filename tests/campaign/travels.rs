//! A campaign directory is self-contained: run in one directory, the campaign moved elsewhere
//! and the original scenario edited, `check`, `replay --run K` and `report` from another working
//! directory give the same answers, bit for bit, from the campaign's own copy of its inputs.

use super::scratch;
use crate::scenario::repo;
use std::path::Path;
use std::process::{Command, Output};

fn canopy(cwd: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_canopy"));
    c.current_dir(cwd);
    c
}

fn ok(o: &Output, what: &str) -> String {
    assert!(
        o.status.success(),
        "{what}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// `check`'s verdict lines with the campaign directory (which the replay hints name) removed.
fn verdicts(stdout: &str, dir: &str) -> String {
    stdout.replace(dir, "DIR")
}

#[test]
fn a_moved_campaign_with_its_scenario_edited_checks_replays_and_reports_the_same() {
    let (_tmp, root) = scratch("travel");
    let (home, away) = (root.join("home"), root.join("away"));
    std::fs::create_dir_all(&home).unwrap();
    std::fs::create_dir_all(&away).unwrap();
    for f in ["scenario.yaml", "dispersions.yaml"] {
        std::fs::copy(repo("examples/your-vehicle").join(f), home.join(f)).unwrap();
    }
    // run from `home` with relative paths, as a user does
    ok(
        &canopy(&home)
            .args(["run", "--dispersions", "dispersions.yaml", "-n", "12"])
            .args([
                "--batch-size",
                "4",
                "--threads",
                "2",
                "--quiet",
                "--out",
                "camp",
            ])
            .output()
            .unwrap(),
        "run",
    );
    let before = verdicts(
        &ok(
            &canopy(&home).args(["check", "camp"]).output().unwrap(),
            "check",
        ),
        "camp",
    );
    ok(
        &canopy(&home)
            .args([
                "replay",
                "camp",
                "--run",
                "5",
                "--quiet",
                "--out",
                "replay-before",
            ])
            .output()
            .unwrap(),
        "replay",
    );
    ok(
        &canopy(&home)
            .args(["report", "camp", "--out", "report-before"])
            .output()
            .unwrap(),
        "report",
    );
    // move the campaign to another directory and edit the original scenario: a stiffer riser
    // and a requirement that every run would now fail
    std::fs::rename(home.join("camp"), away.join("moved")).unwrap();
    let scenario = home.join("scenario.yaml");
    let text = std::fs::read_to_string(&scenario).unwrap();
    let edited = text.replace("stiffness_n_per_m: 20000.0", "stiffness_n_per_m: 90000.0");
    assert_ne!(edited, text);
    std::fs::write(&scenario, edited).unwrap();
    // from a third directory, naming the moved campaign by its absolute path
    let moved = away.join("moved");
    let moved_s = moved.display().to_string();
    let after = verdicts(
        &ok(
            &canopy(&root).arg("check").arg(&moved).output().unwrap(),
            "check moved",
        ),
        &moved_s,
    );
    assert_eq!(before, after, "check differs after the move and the edit");
    assert!(after.contains("all 3 requirements passed"), "{after}");
    let rp = ok(
        &canopy(&root)
            .arg("replay")
            .arg(&moved)
            .args(["--run", "5", "--out"])
            .arg(root.join("replay-after"))
            .output()
            .unwrap(),
        "replay moved",
    );
    assert!(
        rp.contains("summary row: identical, bit for bit, to run 5's row in the campaign"),
        "{rp}"
    );
    // the time history, every value bit for bit (its metadata names where its inputs were)
    let history = |d: &Path| {
        super::bits(
            &canopy_parquet::read_table(&d.join("history.parquet"))
                .unwrap()
                .columns,
        )
    };
    let (h0, h1) = (
        history(&home.join("replay-before")),
        history(&root.join("replay-after")),
    );
    assert!(
        h0.len() > 10 && h0[0].1.len() > 100,
        "a history of {} columns",
        h0.len()
    );
    assert!(h0 == h1, "the replayed history differs");
    ok(
        &canopy(&root)
            .arg("report")
            .arg(&moved)
            .arg("--out")
            .arg(root.join("report-after"))
            .output()
            .unwrap(),
        "report moved",
    );
    let json = |d: &Path| -> serde_json::Value {
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("report.json")).unwrap()).unwrap();
        // what differs by design: when and from where the report was written
        let h = v["header"].as_object_mut().unwrap();
        for k in ["generated_utc", "campaign_dir"] {
            h.remove(k);
        }
        let text = serde_json::to_string(&v)
            .unwrap()
            .replace(&moved_s, "DIR")
            .replace("camp", "DIR");
        serde_json::from_str(&text).unwrap()
    };
    let (a, b) = (
        json(&home.join("report-before")),
        json(&root.join("report-after")),
    );
    assert_eq!(a["requirements"], b["requirements"]);
    assert_eq!(a["requirements"].as_array().unwrap().len(), 3);
    assert_eq!(a, b, "the report's statistics differ");
    // the campaign's copy is what it read: the originals are not needed at all
    std::fs::remove_dir_all(&home).unwrap();
    ok(
        &canopy(&root).arg("check").arg(&moved).output().unwrap(),
        "check without the originals",
    );
}

#[test]
fn a_report_against_another_scenario_names_it_a_different_model() {
    let (_tmp, root) = scratch("other-model");
    std::fs::create_dir_all(&root).unwrap();
    for f in ["scenario.yaml", "dispersions.yaml"] {
        std::fs::copy(repo("examples/your-vehicle").join(f), root.join(f)).unwrap();
    }
    ok(
        &canopy(&root)
            .args([
                "run",
                "--dispersions",
                "dispersions.yaml",
                "-n",
                "4",
                "--quiet",
            ])
            .args(["--threads", "2", "--out", "camp"])
            .output()
            .unwrap(),
        "run",
    );
    // the same file: no note
    let same = ok(
        &canopy(&root)
            .args(["report", "camp", "--scenario", "scenario.yaml"])
            .output()
            .unwrap(),
        "report --scenario same",
    );
    assert!(!same.contains("different model"), "{same}");
    let text = std::fs::read_to_string(root.join("scenario.yaml")).unwrap();
    std::fs::write(
        root.join("edited.yaml"),
        text.replace("stiffness_n_per_m: 20000.0", "stiffness_n_per_m: 90000.0"),
    )
    .unwrap();
    let other = ok(
        &canopy(&root)
            .args(["report", "camp", "--scenario", "edited.yaml"])
            .output()
            .unwrap(),
        "report --scenario edited",
    );
    assert!(
        other.contains(
            "note: a different model: requirements, envelopes and target from edited.yaml"
        ),
        "{other}"
    );
    let md = std::fs::read_to_string(root.join("camp/report/summary.md")).unwrap();
    assert!(md.contains("a different model"), "{md}");
}

#[test]
fn a_campaign_whose_copy_of_its_inputs_was_altered_is_refused_by_name() {
    let (_tmp, root) = scratch("altered");
    std::fs::create_dir_all(&root).unwrap();
    for f in ["scenario.yaml", "dispersions.yaml"] {
        std::fs::copy(repo("examples/your-vehicle").join(f), root.join(f)).unwrap();
    }
    ok(
        &canopy(&root)
            .args([
                "run",
                "--dispersions",
                "dispersions.yaml",
                "-n",
                "2",
                "--quiet",
            ])
            .args(["--threads", "2", "--out", "camp"])
            .output()
            .unwrap(),
        "run",
    );
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("camp/manifest.json")).unwrap())
            .unwrap();
    assert_eq!(m["manifest_version"], 3);
    let stored = m["scenario_inputs"][0]["stored"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(stored.starts_with("inputs/"), "{stored}");
    let path = root.join("camp").join(&stored);
    let mut text = std::fs::read_to_string(&path).unwrap();
    text.push_str("\n# edited\n");
    std::fs::write(&path, text).unwrap();
    for cmd in [
        &["check", "camp"][..],
        &["replay", "camp", "--run", "0"][..],
    ] {
        let o = canopy(&root).args(cmd).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{cmd:?}: {err}");
        assert!(
            err.contains(&stored) && err.contains("missing or altered"),
            "{cmd:?}: {err}"
        );
    }
}
