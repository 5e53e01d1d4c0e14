//! `canopy report` on real campaigns: files, self-containment, failed runs, partial campaigns,
//! bad input and unwritable output.

use crate::scenario::repo;
use std::path::{Path, PathBuf};
use std::process::Command;
use tempfile::TempDir;

/// A path `<tmp>/canopy-report-XXXXXX/<name>`, not yet created, and the temporary directory
/// holding it, which removes everything in it when it drops (also when the test fails).
pub(super) fn scratch(name: &str) -> (TempDir, PathBuf) {
    let tmp = tempfile::Builder::new()
        .prefix("canopy-report-")
        .tempdir()
        .unwrap();
    let path = tmp.path().join(name);
    (tmp, path)
}

/// How canopy names itself in hints when run by the tests: its path, relative to the working
/// directory (the repository) when inside it.
fn invoked() -> String {
    let exe = Path::new(env!("CARGO_BIN_EXE_canopy"));
    match exe.strip_prefix(repo("")) {
        Ok(rel) => Path::new(".").join(rel).display().to_string(),
        Err(_) => exe.display().to_string(),
    }
}

pub(super) fn canopy() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_canopy"));
    c.current_dir(repo(""));
    c
}

fn campaign(dir: &Path, dispersions: &str, runs: &str) {
    let r = canopy()
        .args([
            "run",
            "--dispersions",
            dispersions,
            "-n",
            runs,
            "--batch-size",
            "10",
            "--threads",
            "2",
            "--quiet",
            "--out",
        ])
        .arg(dir)
        .output()
        .unwrap();
    // a campaign with failed runs finishes with every row written and exits 5
    assert!(
        matches!(r.status.code(), Some(0 | 5)),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
}

#[test]
fn report_of_a_campaign_with_failed_runs_is_complete_and_self_contained() {
    let (_tmp, dir) = scratch("failing");
    campaign(&dir, "tests/data/dispersions-failing.yaml", "30");
    let r = canopy().arg("report").arg(&dir).output().unwrap();
    let stdout = String::from_utf8_lossy(&r.stdout);
    assert!(
        r.status.success(),
        "{}{}",
        stdout,
        String::from_utf8_lossy(&r.stderr)
    );
    let out = dir.join("report");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    // counts agree with the Parquet rows
    let table = canopy_summary::read_summary(&dir).unwrap();
    let status = table.iter().find(|c| c.name == "status").unwrap();
    let canopy_parquet::Values::Text(status) = &status.values else {
        panic!("status is text")
    };
    let failed = status.iter().filter(|s| s.as_deref() != Some("ok")).count() as u64;
    assert!(failed > 0, "the failing dispersions make some runs fail");
    assert_eq!(json["header"]["counts"]["failed"].as_u64(), Some(failed));
    assert_eq!(json["header"]["runs_covered"].as_u64(), Some(30));
    assert_eq!(json["header"]["partial"].as_bool(), Some(false));
    assert_eq!(json["failed_runs"].as_array().unwrap().len() as u64, failed);
    let first = &json["failed_runs"][0];
    assert!(
        first["reason"].as_str().unwrap().contains("stiffness"),
        "{first}"
    );
    assert_eq!(
        first["replay"].as_str().unwrap(),
        // the binary as it was invoked (a path here: it is not on PATH)
        format!(
            "{} replay {} --run {}",
            invoked(),
            dir.display(),
            first["run_id"]
        )
    );
    // every figure exists as PNG and SVG and is embedded once in the page
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    let figures = json["figures"].as_array().unwrap();
    assert!(figures.len() >= 8, "{} figures", figures.len());
    for f in figures {
        let stem = f["stem"].as_str().unwrap();
        for ext in ["png", "svg"] {
            let p = out.join("figures").join(format!("{stem}.{ext}"));
            assert!(
                std::fs::metadata(&p)
                    .map(|m| m.len() > 1000)
                    .unwrap_or(false),
                "{}",
                p.display()
            );
        }
        assert!(
            html.contains(&format!("id=\"fig-{stem}\"")),
            "{stem} not in the page"
        );
    }
    assert_eq!(
        html.matches("<img src=\"data:image/png;base64,").count(),
        figures.len()
    );
    // nothing fetched from the network, no scripts
    assert!(
        !html.contains("http://") && !html.contains("https://") && !html.contains("<script"),
        "the page must be offline and script-free"
    );
    // the Markdown carries the same tables
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    for (md_heading, html_heading) in [
        ("## Recontact", "<h2 id=\"recontact\">Recontact</h2>"),
        ("## Loads", "<h2 id=\"loads\">Loads</h2>"),
        ("## Deployment", "<h2 id=\"deployment\">Deployment</h2>"),
        ("## Touchdown", "<h2 id=\"touchdown\">Touchdown</h2>"),
        ("## Sensitivity", "<h2 id=\"sensitivity\">Sensitivity</h2>"),
        ("## Convergence", "<h2 id=\"convergence\">Convergence</h2>"),
        (
            "| run | reason | replay |",
            "<th>run</th><th>reason</th><th>replay</th>",
        ),
    ] {
        assert!(md.contains(md_heading), "{md_heading} not in summary.md");
        assert!(
            html.contains(html_heading),
            "{html_heading} not in index.html"
        );
    }
    // the console says the recontact verdict in one line; the pairs are in the files
    assert!(
        stdout.contains("recontact: the one watched pair recontacts in no run"),
        "{stdout}"
    );
    assert!(stdout.lines().count() <= 12, "{stdout}");
    assert!(md.contains("payload / chute"), "{md}");
}

#[test]
fn report_of_a_partial_campaign_says_how_many_runs_it_covers() {
    let (_tmp, dir) = scratch("partial");
    campaign(&dir, "tests/data/dispersions-test.yaml", "30");
    std::fs::remove_file(dir.join("summary/part-000001.parquet")).unwrap();
    let out = dir.join("partial-report");
    let r = canopy()
        .arg("report")
        .arg(&dir)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(json["header"]["runs_covered"].as_u64(), Some(20));
    assert_eq!(json["header"]["partial"].as_bool(), Some(true));
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(md.contains("20 of 30 (partial campaign)"), "{md}");
}

#[test]
fn report_errors_leave_nothing_behind() {
    // no part files: bad input, exit 2, no report directory
    let (_te, empty) = scratch("empty");
    std::fs::create_dir_all(empty.join("summary")).unwrap();
    let r = canopy().arg("report").arg(&empty).output().unwrap();
    assert_eq!(r.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&r.stderr).contains("no part files"),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    assert!(!empty.join("report").exists());
    // output under a regular file: cannot be written, exit 3, and no temporary left over
    let (_tu, dir) = scratch("unwritable");
    campaign(&dir, "tests/data/dispersions-test.yaml", "10");
    std::fs::write(dir.join("blocker"), "a file, not a directory").unwrap();
    let r = canopy()
        .arg("report")
        .arg(&dir)
        .arg("--out")
        .arg(dir.join("blocker/report"))
        .output()
        .unwrap();
    assert_eq!(
        r.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn report_never_replaces_the_campaign_or_a_directory_that_is_not_a_report() {
    // the campaign sits one level down, so the "parent" case can only ever touch scratch space
    let (_tmp, root) = scratch("guard");
    let dir = root.join("campaign");
    campaign(&dir, "tests/data/dispersions-test.yaml", "10");
    let parts = || std::fs::read_dir(dir.join("summary")).unwrap().count();
    let before = parts();
    for out in [
        dir.clone(),
        dir.join("summary"),
        dir.join("summary/report"),
        root.to_path_buf(),
    ] {
        let r = canopy()
            .arg("report")
            .arg(&dir)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(
            r.status.code(),
            Some(2),
            "--out {}: {}",
            out.display(),
            String::from_utf8_lossy(&r.stderr)
        );
        assert!(
            String::from_utf8_lossy(&r.stderr).contains("would replace the campaign"),
            "{}",
            String::from_utf8_lossy(&r.stderr)
        );
        assert_eq!(parts(), before);
    }
    // an unrelated directory with files in it is left alone
    let other = dir.join("notes");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::write(other.join("keep.txt"), "mine").unwrap();
    let r = canopy()
        .arg("report")
        .arg(&dir)
        .arg("--out")
        .arg(&other)
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("is not a canopy report"));
    assert_eq!(
        std::fs::read_to_string(other.join("keep.txt")).unwrap(),
        "mine"
    );
    // a report already in the output directory is replaced
    for _ in 0..2 {
        let r = canopy()
            .arg("report")
            .arg(&dir)
            .arg("--quiet")
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    }
}
