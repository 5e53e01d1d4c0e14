//! Errors that lead somewhere good: a misspelt key or dispersion path gets a "did you mean"
//! from the keys that exist there, no hint leads to a campaign where every run fails, a first
//! batch that fails in every run for one input reason stops the campaign (exit 2), and a
//! campaign that finishes with failed runs exits 5, each failure reason naming its location.

use super::scratch;
use crate::scenario::repo;
use std::path::Path;
use std::process::{Command, Output};

fn canopy(cwd: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_canopy"));
    c.current_dir(cwd);
    c
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The walkthrough's files copied into a fresh directory, with `edit` applied to the
/// dispersion file.
fn vehicle(edit: impl Fn(String) -> String) -> (tempfile::TempDir, std::path::PathBuf) {
    let (tmp, dir) = scratch("vehicle");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(
        repo("examples/your-vehicle/scenario.yaml"),
        dir.join("scenario.yaml"),
    )
    .unwrap();
    let d = std::fs::read_to_string(repo("examples/your-vehicle/dispersions.yaml")).unwrap();
    std::fs::write(dir.join("dispersions.yaml"), edit(d)).unwrap();
    (tmp, dir)
}

fn run(dir: &Path, dispersions: &str, runs: &str) -> Output {
    canopy(dir)
        .args(["run", "--dispersions", dispersions, "-n", runs])
        .args([
            "--batch-size",
            "5",
            "--threads",
            "2",
            "--quiet",
            "--out",
            "camp",
        ])
        .output()
        .unwrap()
}

#[test]
fn a_misspelt_dispersion_path_gets_a_suggestion_whatever_its_apply() {
    for apply in ["absolute", "scale"] {
        let (_tmp, dir) = vehicle(|d| {
            d.replace("path: aero.dgb.drag_scale ", "path: aero.dgb.drag_scal ")
                .replacen(
                    "drag_scal    # not in the scenario (default 1): `absolute` creates it\n    apply: absolute",
                    &format!("drag_scal\n    apply: {apply}"),
                    1,
                )
        });
        let text = std::fs::read_to_string(dir.join("dispersions.yaml")).unwrap();
        assert!(
            text.contains(&format!("drag_scal\n    apply: {apply}")),
            "{text}"
        );
        let o = run(&dir, "dispersions.yaml", "10");
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{apply}: {err}");
        assert!(
            err.contains("parameters[1].path: `aero.dgb.drag_scal`")
                && err.contains("did you mean `drag_scale`?"),
            "{apply}: {err}"
        );
        // no advice towards a campaign where every run fails, and nothing was run
        assert!(!err.contains("use `apply: absolute`"), "{apply}: {err}");
        assert!(
            !dir.join("camp/summary").exists(),
            "{apply}: a campaign was started"
        );
    }
    // a misspelt key above the last gets a suggestion from the keys that are there
    let (_tmp, dir) = vehicle(|d| {
        d.replace(
            "path: aero.dgb.inflation.fill_constant",
            "path: aero.dgb.inflaton.fill_constant",
        )
    });
    let err = stderr(&run(&dir, "dispersions.yaml", "10"));
    assert!(
        err.contains("no key `inflaton` under `aero.dgb`; did you mean `inflation`?"),
        "{err}"
    );
    // an optional key of the format that the scenario does not set: scale is refused with
    // the two ways that work
    let (_tmp, dir) = vehicle(|d| {
        d.replacen(
            "drag_scale    # not in the scenario (default 1): `absolute` creates it\n    apply: absolute",
            "drag_scale\n    apply: scale",
            1,
        )
    });
    let err = stderr(&run(&dir, "dispersions.yaml", "10"));
    assert!(
        err.contains("`aero.dgb.drag_scale` is not set in the scenario; `apply: scale` needs a number there to change: set it in the scenario, or draw the value itself with `apply: absolute`"),
        "{err}"
    );
}

#[test]
fn a_misspelt_scenario_key_gets_a_suggestion() {
    let (_tmp, dir) = vehicle(|d| d);
    let s = std::fs::read_to_string(dir.join("scenario.yaml")).unwrap();
    std::fs::write(
        dir.join("scenario.yaml"),
        s.replace("stiffness_n_per_m: 20000.0", "stifness_n_per_m: 20000.0"),
    )
    .unwrap();
    let o = canopy(&dir)
        .args(["validate", "scenario.yaml"])
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("lines.riser.stifness_n_per_m: unknown field `stifness_n_per_m`")
            && err
                .trim_end()
                .ends_with("; did you mean `stiffness_n_per_m`?"),
        "{err}"
    );
}

#[test]
fn a_first_batch_failing_in_every_run_for_one_input_reason_stops_with_exit_2() {
    let (_tmp, dir) = vehicle(|d| d);
    std::fs::write(
        dir.join("negative.yaml"),
        "scenario: scenario.yaml\nparameters:\n  - path: lines.riser.stiffness_n_per_m\n    apply: absolute\n    distribution: {type: uniform, min: -2000.0, max: -1000.0}\n",
    )
    .unwrap();
    let o = run(&dir, "negative.yaml", "200");
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("every run of the first batch (runs ")
            && err.contains("failed for the same reason, so the campaign stopped")
            && err.contains(
                "invalid dispersed scenario: lines.riser.stiffness_n_per_m: must be > 0, got -"
            ),
        "{err}"
    );
    // it stopped early: the failed rows it ran are recorded, far fewer than 200
    let parts = std::fs::read_dir(dir.join("camp/summary")).unwrap().count();
    assert!((1..=4).contains(&parts), "{parts} part files");
    let t = canopy_summary::read_summary(&dir.join("camp")).unwrap();
    let Some(canopy_parquet::Values::Text(errors)) = t
        .iter()
        .find(|c| c.name == "error")
        .map(|c| c.values.clone())
    else {
        panic!("no error column")
    };
    assert!(errors.iter().all(|e| {
        e.as_deref()
            .is_some_and(|e| e.contains("stiffness_n_per_m"))
    }));
}

#[test]
fn a_campaign_that_finishes_with_failed_runs_exits_5() {
    let (_tmp, out) = scratch("some-fail");
    let o = canopy(&repo(""))
        .args([
            "run",
            "--dispersions",
            "tests/data/dispersions-failing.yaml",
            "-n",
            "30",
        ])
        .args(["--batch-size", "10", "--threads", "2", "--quiet", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(5), "{err}");
    assert!(err.contains("of 30 runs failed"), "{err}");
}
