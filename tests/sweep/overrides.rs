//! `--set PATH=VALUE`: applied before the dispersions, recorded, replayed, refused when bad.

use super::{canopy, column, scratch, table};
use crate::scenario::repo;
use canopy_dispersion::{Override, apply_overrides};

const DISP: &str = "tests/data/dispersions-test.yaml";

fn overridden(
    sets: &[&str],
) -> (
    canopy_config::ScenarioSource,
    canopy_dispersion::DispersionFile,
) {
    let d = canopy_dispersion::load_dispersions(&repo(DISP)).unwrap();
    let s = canopy_config::load_source(&d.scenario).unwrap();
    let list: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    let (s, d) = apply_overrides(s, Some(d), &list).unwrap_or_else(|e| panic!("{e}"));
    (s, d.unwrap())
}

#[test]
fn a_dispersed_delta_applies_on_top_of_the_overridden_nominal() {
    let (source, disp) = overridden(&[
        "atmosphere.wind.east_mps=[1.0, 2.0, 3.0, 4.0]",
        "lines.riser.stiffness_n_per_m=25000",
    ]);
    // the nominal is the overridden one
    let nominal = &source.document["lines"]["riser"]["stiffness_n_per_m"];
    assert_eq!(nominal.as_f64(), Some(25000.0));
    let mut doc = source.document.clone();
    let applied = disp.apply(1, 7, &mut doc).unwrap();
    let drawn = |name: &str| applied.iter().find(|(n, _)| n == name).unwrap().1;
    let scale = drawn("lines.riser.stiffness_n_per_m");
    assert_eq!(
        doc["lines"]["riser"]["stiffness_n_per_m"].as_f64(),
        Some(25000.0 * scale)
    );
    let delta = drawn("atmosphere.wind.east_mps");
    let wind: Vec<f64> = doc["atmosphere"]["wind"]["east_mps"]
        .as_sequence()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(wind, [1.0 + delta, 2.0 + delta, 3.0 + delta, 4.0 + delta]);
}

#[test]
fn an_override_of_the_dispersion_file_changes_its_draws() {
    let (_, disp) = overridden(&["dispersions.parameters[0].distribution.sigma=0.01"]);
    let (_, plain) = overridden(&[]);
    let mut a = overridden(&[]).0.document.clone();
    let mut b = a.clone();
    let narrow = disp.apply(1, 3, &mut a).unwrap();
    let wide = plain.apply(1, 3, &mut b).unwrap();
    // the same standard-normal draw, scaled by sigma about the mean 1 (0.1 in the file)
    let (n, w) = (narrow[0].1 - 1.0, wide[0].1 - 1.0);
    assert!(w.abs() > 1e-6, "the draw is not the mean");
    assert!(
        (n * 10.0 - w).abs() < 1e-12,
        "sigma 0.01 draws {n}, sigma 0.1 draws {w}"
    );
    // the other parameters' draws are untouched
    assert_eq!(narrow[1..], wide[1..]);
}

#[test]
fn an_override_is_recorded_and_its_runs_replay_bit_for_bit() {
    let (_t, out) = scratch("set");
    let dir = out.to_str().unwrap();
    let set = "lines.riser.stiffness_n_per_m=25000";
    let args = [
        "run",
        "--dispersions",
        DISP,
        "-n",
        "6",
        "--batch-size",
        "3",
        "--quiet",
        "--out",
        dir,
    ];
    let r = canopy().args(args).args(["--set", set]).output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let m = canopy_campaign::Manifest::read(&out.join("manifest.json")).unwrap();
    assert_eq!(m.overrides, [set]);
    let part = canopy_parquet::read_table(&out.join("summary/part-000000.parquet")).unwrap();
    assert_eq!(
        canopy_summary::meta_value(&part.metadata, "canopy.overrides"),
        Some(r#"["lines.riser.stiffness_n_per_m=25000"]"#)
    );
    // the override changes what was flown, and nothing of what was drawn
    let (_t2, plain) = scratch("plain");
    let r = canopy()
        .args(&args[..args.len() - 1])
        .arg(plain.to_str().unwrap())
        .output()
        .unwrap();
    assert!(r.status.success());
    let (a, b) = (table(&out), table(&plain));
    assert_eq!(
        column(&a, "in.lines.riser.stiffness_n_per_m"),
        column(&b, "in.lines.riser.stiffness_n_per_m")
    );
    let (pa, pb) = (
        column(&a, "line.riser.peak_n"),
        column(&b, "line.riser.peak_n"),
    );
    assert!(pa.iter().zip(&pb).all(|(x, y)| x != y), "{pa:?} {pb:?}");
    // replay applies the recorded override: the row is the campaign's
    let r = canopy()
        .args(["replay", dir, "--run", "4", "--history-rate", "5"])
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&r.stdout);
    assert!(
        r.status.success() && said.contains("identical, bit for bit"),
        "{said}\n{}",
        String::from_utf8_lossy(&r.stderr)
    );
    // the same directory without the override is another campaign
    let r = canopy().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2));
    assert!(err.contains("overrides changed"), "{err}");
    // check reads it
    let r = canopy().args(["check", dir]).output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stdout));
}

#[test]
fn a_bad_override_is_refused_before_any_run_with_its_place() {
    let cases: [(&str, &[&str]); 6] = [
        (
            "atmosphere.density_scale=1.1",
            &[
                "atmosphere.density_scale",
                "dispersed with `apply: absolute`",
            ],
        ),
        (
            "lines.riser.stifness_n_per_m=1",
            &[
                "scenarios/single-chute-descent.yaml:",
                "lines.riser.stifness_n_per_m",
                "unknown field `stifness_n_per_m`",
            ],
        ),
        (
            "lines.riser.stiffness_n_per_m=-5",
            &[
                "scenarios/single-chute-descent.yaml:106:",
                "must be > 0, got -5",
                "--set lines.riser.stiffness_n_per_m=-5",
            ],
        ),
        (
            "lines.ryser.stiffness_n_per_m=1",
            &[
                "lines.ryser.stiffness_n_per_m",
                "no key `ryser` under `lines`",
            ],
        ),
        (
            "events.mortar_fire.trigger.above=soon",
            &[
                "events.mortar_fire.trigger.above",
                "holds a number",
                "text cannot replace it",
            ],
        ),
        (
            "dispersions.parameters[0].distribution.sigma=-1",
            &[
                "tests/data/dispersions-test.yaml:7:",
                "parameters[0].distribution.sigma: must be > 0, got -1",
            ],
        ),
    ];
    for (set, expected) in cases {
        let (_t, out) = scratch("bad");
        let r = canopy()
            .args([
                "run",
                "--dispersions",
                DISP,
                "-n",
                "2",
                "--quiet",
                "--set",
                set,
                "--out",
            ])
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{set}: {err}");
        for e in expected {
            assert!(err.contains(e), "{set}: `{e}` not in: {err}");
        }
        assert!(!out.exists(), "{set}: nothing is written");
    }
}

#[test]
fn slurm_shards_carry_the_overrides() {
    let (_t, out) = scratch("slurm");
    let r = canopy()
        .args([
            "slurm",
            "--dispersions",
            DISP,
            "--shards",
            "2",
            "--set",
            "events.mortar_fire.trigger.above=1.5",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let script = std::fs::read_to_string(out.join("shards.sbatch")).unwrap();
    assert!(
        script.contains(" --set events.mortar_fire.trigger.above=1.5 "),
        "{script}"
    );
    let (_t, bad) = scratch("slurm-bad");
    let r = canopy()
        .args([
            "slurm",
            "--dispersions",
            DISP,
            "--set",
            "events.mortar_fire.trigger.abov=1.5",
            "--out",
        ])
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(2));
    assert!(!bad.exists());
}

#[test]
fn shards_merge_check_and_report_under_the_overrides() {
    let (_t, out) = scratch("shards");
    let dir = out.to_str().unwrap();
    // the example's riser limit lowered below every run's peak: check and report must judge
    // by the overridden requirement, not the file's
    let set = "requirements[0].max=3000";
    for shard in ["0/2", "1/2"] {
        let r = canopy()
            .args(["run", "--dispersions", "examples/your-vehicle/dispersions.yaml", "-n", "6", "--batch-size", "3"])
            .args(["--quiet", "--set", set, "--shard", shard, "--out", dir])
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    }
    let r = canopy().args(["merge", dir]).output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let m = canopy_campaign::Manifest::read(&out.join("manifest.json")).unwrap();
    assert_eq!(m.overrides, [set]);
    let r = canopy().args(["check", dir]).output().unwrap();
    let said = String::from_utf8_lossy(&r.stdout);
    assert_eq!(r.status.code(), Some(4), "{said}");
    assert!(said.contains("FAIL line.riser.peak_n max") && said.contains("<= 3000"), "{said}");
    let r = canopy().args(["report", dir, "--quiet"]).output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("report/report.json")).unwrap()).unwrap();
    let riser = report["requirements"]
        .as_array()
        .unwrap()
        .iter()
        .find(|v| v["column"] == "line.riser.peak_n")
        .unwrap();
    assert_eq!((riser["bound"].as_f64(), riser["pass"].as_bool()), (Some(3000.0), Some(false)));
}
