//! Statistics that know their limits: an output spread by round-off is constant and never
//! correlated, an empty table says why, the primary body always has a touchdown headline,
//! lengths are in metres under a kilometre, a flat planet has no latitude and longitude, and
//! counts take their plural. On synthetic tables and on a user's flat-planet vertical drop.

use super::cli::{canopy, scratch};
use canopy_parquet::{TypedColumn, Values};
use canopy_report::{Input, build};

fn f64col(name: &str, unit: &str, v: Vec<f64>) -> TypedColumn {
    TypedColumn {
        name: name.into(),
        unit: unit.into(),
        values: Values::F64(v),
    }
}

/// `n` ok runs: an input `in.x` = i, the lander's touchdown with a round-off crossrange that
/// follows the input exactly (the trap: its ranks correlate perfectly with it), and one
/// watched pair that stays clear.
fn drop_table(n: usize) -> Vec<TypedColumn> {
    let x: Vec<f64> = (0..n).map(|i| i as f64).collect();
    vec![
        TypedColumn {
            name: "run_id".into(),
            unit: "1".into(),
            values: Values::U64((0..n as u64).collect()),
        },
        TypedColumn {
            name: "status".into(),
            unit: "".into(),
            values: Values::Text(vec![Some("ok".into()); n]),
        },
        TypedColumn {
            name: "error".into(),
            unit: "".into(),
            values: Values::Text(vec![None; n]),
        },
        f64col(
            "in.parts.lander.mass_kg",
            "kg",
            x.iter().map(|i| 900.0 + i).collect(),
        ),
        f64col(
            "touchdown.lander.downrange_m",
            "m",
            x.iter().map(|i| 170.0 + 0.5 * i).collect(),
        ),
        f64col(
            "touchdown.lander.crossrange_m",
            "m",
            x.iter().map(|i| 1e-15 * i).collect(),
        ),
        f64col(
            "touchdown.lander.speed_mps",
            "m/s",
            x.iter().map(|i| 8.0 + 0.01 * i).collect(),
        ),
        f64col("touchdown.lander.latitude_deg", "deg", vec![0.0; n]),
        f64col(
            "touchdown.lander.longitude_deg",
            "deg",
            x.iter().map(|i| 1e-5 * i).collect(),
        ),
        f64col("touchdown.lander.time_s", "s", vec![300.0; n]),
        f64col(
            "recontact.lander.chute.min_clearance_m",
            "m",
            x.iter().map(|i| 13.0 + 0.01 * i).collect(),
        ),
        f64col("recontact.lander.chute.time_s", "s", vec![2.0; n]),
        f64col(
            "recontact.lander.chute.relative_speed_mps",
            "m/s",
            vec![1.0; n],
        ),
    ]
}

fn input<'a>(t: &'a [TypedColumn], meta: &'a [(String, String)], flat: bool) -> Input<'a> {
    Input {
        table: t.into(),
        metadata: meta,
        parts: 1,
        campaign_dir: "out/drop".into(),
        command: "canopy".into(),
        requirements: Vec::new(),
        settings: canopy_summary::ReportSettings {
            flat_planet: flat,
            ..Default::default()
        },
        notes: Vec::new(),
        finished_utc: None,
        generated_utc: "2026-12-13T00:00:00Z".into(),
        report_version: "test".into(),
        subset: None,
    }
}

#[test]
fn a_round_off_output_is_constant_and_never_correlated() {
    let t = drop_table(40);
    let meta = vec![("canopy.scenario".to_string(), "drop".to_string())];
    let r = build(&input(&t, &meta, true)).unwrap();
    let cross = "touchdown.lander.crossrange_m";
    assert!(
        r.sensitivity.iter().all(|s| s.output != cross),
        "round-off ranked: {:?}",
        r.sensitivity.iter().map(|s| &s.output).collect::<Vec<_>>()
    );
    assert!(r.constant_outputs.iter().any(|c| c.column == cross));
    // the varying outputs are still ranked, against the varying input
    let down = r
        .sensitivity
        .iter()
        .find(|s| s.output == "touchdown.lander.downrange_m")
        .expect("downrange varies");
    assert!((down.ranking[0].1 - 1.0).abs() < 1e-12);
    // a real spread of the same size is not round-off: it is ranked
    let mut t2 = drop_table(40);
    if let Some(TypedColumn {
        values: Values::F64(v),
        ..
    }) = t2.iter_mut().find(|c| c.name == cross)
    {
        v.iter_mut()
            .enumerate()
            .for_each(|(i, x)| *x = 0.1 * i as f64);
    }
    let r2 = build(&input(&t2, &meta, true)).unwrap();
    assert!(r2.sensitivity.iter().any(|s| s.output == cross));
    assert!(r2.constant_outputs.is_empty());
}

#[test]
fn an_empty_ellipse_table_says_why_and_lengths_are_metres_under_a_kilometre() {
    let t = drop_table(40);
    let meta = vec![("canopy.scenario".to_string(), "drop".to_string())];
    let r = build(&input(&t, &meta, true)).unwrap();
    let td = &r.touchdown[0];
    assert!(td.ellipses_m.is_empty());
    let why = td.no_ellipse.as_deref().expect("a reason");
    assert!(why.contains("crossrange is the same in every run"), "{why}");
    let (_tmp, dir) = scratch("limits");
    canopy_report::write(&input(&t, &meta, true), &dir).unwrap();
    let md = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    // the headline for the primary body, with no ellipse to quote, in metres
    let headline = md
        .lines()
        .find(|l| l.starts_with("- lander touchdown:"))
        .unwrap_or_else(|| panic!("no touchdown headline:\n{md}"));
    assert!(headline.contains("downrange mean 179.8 m"), "{headline}");
    assert!(!headline.contains("km"), "{headline}");
    assert!(
        md.contains("No covariance ellipse for lander: crossrange is the same"),
        "{md}"
    );
    assert!(
        md.contains("Constant, so not ranked: `touchdown.lander.crossrange_m`"),
        "{md}"
    );
    // one clear pair: "the one watched pair", not "all 1 watched pairs"
    assert!(
        md.contains("Recontact, the one watched pair: none in 40 runs"),
        "{md}"
    );
    assert!(!md.contains("all 1 "), "{md}");
    // a flat planet has no latitude/longitude map
    assert!(!dir.join("figures/touchdown-lander-latlon.png").exists());
    assert!(dir.join("figures/touchdown-lander-local.png").exists());
    assert!(
        md.contains(
            "A flat planet: touchdown points are downrange and crossrange in the ground plane"
        ),
        "{md}"
    );
    // the page opens on the verdict card, and provenance is its last section
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    let body = &html[html.find("<body>").unwrap()..];
    let after_title = &body[body.find("</h1>").unwrap() + 5..];
    assert!(
        after_title.trim_start().starts_with(
            "<section id=\"verdict\" class=\"verdict\"><h2 id=\"verdict-title\">Verdict</h2>"
        ),
        "{}",
        &after_title[..200.min(after_title.len())]
    );
    let last_h2 = body.rfind("<h2 ").unwrap();
    assert!(
        body[last_h2..].starts_with("<h2 id=\"provenance\">"),
        "{}",
        &body[last_h2..last_h2 + 40]
    );
    // and a round planet keeps it
    let (_tmp2, round) = scratch("round");
    canopy_report::write(&input(&t, &meta, false), &round).unwrap();
    assert!(round.join("figures/touchdown-lander-latlon.png").exists());
}

#[test]
fn a_users_flat_planet_vertical_drop_reports_no_false_correlation() {
    let (_tmp, dir) = scratch("flat-drop");
    let r = canopy()
        .args([
            "run",
            "--dispersions",
            "tests/data/flat-drop/dispersions.yaml",
            "-n",
            "30",
            "--threads",
            "2",
            "--quiet",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let rep = canopy().arg("report").arg(&dir).output().unwrap();
    let out = String::from_utf8_lossy(&rep.stdout);
    assert!(
        rep.status.success(),
        "{}",
        String::from_utf8_lossy(&rep.stderr)
    );
    assert!(
        out.lines().count() <= 12,
        "console summary of {} lines:\n{out}",
        out.lines().count()
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report/report.json")).unwrap())
            .unwrap();
    let cross = "touchdown.article.crossrange_m";
    let ranked: Vec<&str> = json["sensitivity"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["output"].as_str().unwrap())
        .collect();
    assert!(!ranked.contains(&cross), "{ranked:?}");
    assert!(
        ranked.contains(&"touchdown.article.downrange_m"),
        "{ranked:?}"
    );
    assert!(
        json["constant_outputs"]
            .as_array()
            .unwrap()
            .iter()
            .any(|c| c["column"] == cross),
        "{}",
        json["constant_outputs"]
    );
    assert_eq!(json["header"]["flat_planet"], true);
    let md = std::fs::read_to_string(dir.join("report/summary.md")).unwrap();
    assert!(md.contains("- article touchdown:"), "{md}");
    assert!(
        !dir.join("report/figures/touchdown-article-latlon.png")
            .exists()
    );
}
