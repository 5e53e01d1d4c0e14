//! The report's statistics on synthetic summary tables whose answers are known.

use canopy_parquet::{TypedColumn, Values};
use canopy_report::{Input, build};
use canopy_summary::Requirement;

fn f64col(name: &str, unit: &str, v: Vec<f64>) -> TypedColumn {
    TypedColumn {
        name: name.into(),
        unit: unit.into(),
        values: Values::F64(v),
    }
}

/// A table of `n` runs: run ids, statuses (runs in `failed` fail), and the given columns.
fn table(n: usize, failed: &[usize], cols: Vec<TypedColumn>) -> Vec<TypedColumn> {
    let mut t = vec![
        TypedColumn {
            name: "run_id".into(),
            unit: "1".into(),
            values: Values::U64((0..n as u64).collect()),
        },
        TypedColumn {
            name: "status".into(),
            unit: "".into(),
            values: Values::Text(
                (0..n)
                    .map(|i| Some(if failed.contains(&i) { "failed" } else { "ok" }.to_string()))
                    .collect(),
            ),
        },
        TypedColumn {
            name: "error".into(),
            unit: "".into(),
            values: Values::Text(
                (0..n)
                    .map(|i| {
                        failed
                            .contains(&i)
                            .then(|| format!("synthetic failure {i}"))
                    })
                    .collect(),
            ),
        },
    ];
    t.extend(cols);
    t
}

fn input<'a>(
    t: &'a [TypedColumn],
    meta: &'a [(String, String)],
    reqs: Vec<Requirement>,
) -> Input<'a> {
    Input {
        table: t.into(),
        metadata: meta,
        parts: 1,
        campaign_dir: "out/my campaign".into(),
        command: "canopy".into(),
        requirements: reqs,
        settings: Default::default(),
        notes: Vec::new(),
        finished_utc: None,
        generated_utc: "2026-12-13T00:00:00Z".into(),
        report_version: "test".into(),
        subset: None,
    }
}

#[test]
fn loads_percentiles_margins_and_worst_runs() {
    // 1000 runs with peaks 1..=1000 kN in a shuffled order; run 7 failed and is excluded
    let n = 1000;
    let peak: Vec<f64> = (0..n).map(|i| (((i * 389) % n) + 1) as f64 * 1e3).collect();
    let t = table(
        n,
        &[7],
        vec![
            f64col(
                "line.riser.snatch_peak_n",
                "N",
                peak.iter().map(|p| p / 2.0).collect(),
            ),
            f64col("line.riser.opening_peak_n", "N", peak.clone()),
            f64col("line.riser.peak_n", "N", peak.clone()),
        ],
    );
    let meta = vec![("canopy.runs".to_string(), "2000".to_string())];
    let req = Requirement {
        column: "line.*.peak_n".into(),
        max: Some(990e3),
        min: None,
        percentile: None,
        probability: None,
    };
    let missing = Requirement {
        column: "line.*.stretch_n".into(),
        max: Some(1.0),
        min: None,
        percentile: None,
        probability: None,
    };
    let r = build(&input(&t, &meta, vec![req, missing])).unwrap();
    // judged as `canopy check` judges: the failed run fails the first check, a pattern that
    // matches no column fails too
    assert_eq!(
        (
            r.requirements[0].statistic.as_str(),
            r.requirements[0].value,
            r.requirements[0].pass
        ),
        ("failed runs", 1.0, false)
    );
    assert!(
        r.requirements
            .iter()
            .any(|v| v.column == "line.*.stretch_n" && !v.pass)
    );
    let failed_value = peak[7];
    let mut ok: Vec<f64> = peak
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != 7)
        .map(|(_, v)| *v)
        .collect();
    ok.sort_by(f64::total_cmp);
    let l = &r.loads[0];
    assert_eq!(l.line, "riser");
    assert_eq!(l.peak_n.n, 999);
    // nearest rank over the 999 ok values
    // rank 990 of 999: the smallest r with r / 999 >= 0.99 (989.01 rounds up)
    assert_eq!(l.peak_n.p99, ok[989]);
    assert_eq!(l.peak_n.p50, ok[499]);
    assert_eq!(l.peak_n.max, if failed_value == 1e6 { 999e3 } else { 1e6 });
    assert_eq!(l.snatch_n.max * 2.0, l.peak_n.max);
    // margin: bound - max, negative because the worst run exceeds 990 kN
    let m = l
        .margins
        .iter()
        .find(|m| m.column == "line.riser.peak_n")
        .unwrap();
    assert_eq!((m.statistic.as_str(), m.pass), ("max", false));
    assert!((m.margin - (990e3 - l.peak_n.max)).abs() < 1e-9);
    // worst runs, largest first, with replay commands quoting the directory
    assert_eq!(l.worst.len(), 5);
    assert!(l.worst.windows(2).all(|w| w[0].value >= w[1].value));
    assert_eq!(
        l.worst[0].replay,
        format!(
            "canopy replay 'out/my campaign' --run {}",
            l.worst[0].run_id
        )
    );
    // the failed run is listed with its reason; the partial coverage is noted
    assert_eq!(r.failed_runs.len(), 1);
    assert_eq!(
        (r.failed_runs[0].run_id, r.failed_runs[0].reason.as_str()),
        (7, "synthetic failure 7")
    );
    assert!(r.header.partial && r.header.notes.iter().any(|n| n.contains("1000 of 2000")));
}

#[test]
fn recontact_probability_carries_the_exact_binomial_interval() {
    // 20 runs, 3 with negative clearance: 95 % interval [0.03207, 0.37893] (binom.test(3, 20))
    let clearance: Vec<f64> = (0..20)
        .map(|i| if i % 7 == 3 { -0.5 } else { 1.0 + i as f64 })
        .collect();
    let t = table(
        20,
        &[],
        vec![
            f64col(
                "recontact.lander.heatshield.min_clearance_m",
                "m",
                clearance,
            ),
            f64col(
                "recontact.lander.heatshield.time_s",
                "s",
                (0..20).map(|i| 400.0 + i as f64).collect(),
            ),
        ],
    );
    let r = build(&input(&t, &[], Vec::new())).unwrap();
    let p = &r.recontact[0];
    assert_eq!(
        (p.a.as_str(), p.b.as_str(), p.n, p.recontacts),
        ("lander", "heatshield", 20, 3)
    );
    assert!(
        (p.ci95[0] - 0.03207094).abs() < 1e-7 && (p.ci95[1] - 0.3789268).abs() < 1e-7,
        "{:?}",
        p.ci95
    );
    assert!(p.worst.iter().take(3).all(|w| w.value == -0.5));
    assert!(
        p.statement.starts_with("3 of 20 runs recontact"),
        "{}",
        p.statement
    );
    // no recontact in 2000 runs reads as a bound, not as zero
    let t = table(
        2000,
        &[],
        vec![f64col(
            "recontact.a.b.min_clearance_m",
            "m",
            vec![2.0; 2000],
        )],
    );
    let r = build(&input(&t, &[], Vec::new())).unwrap();
    assert!(
        r.recontact[0]
            .statement
            .contains("below 0.150 % at 95 % confidence"),
        "{}",
        r.recontact[0].statement
    );
}

#[test]
fn touchdown_ellipses_of_a_known_covariance() {
    // points (+-a, 0) and (0, +-b) rotated by 40 deg: the sample covariance (n - 1 = 3) has
    // principal standard deviations a sqrt(2/3) and b sqrt(2/3)
    let (a, b, th) = (3000.0, 1000.0, 40f64.to_radians());
    let base = [(a, 0.0), (-a, 0.0), (0.0, b), (0.0, -b)];
    let (c, s) = (th.cos(), th.sin());
    let pts: Vec<(f64, f64)> = base
        .iter()
        .map(|(x, y)| (1e6 + c * x - s * y, 5e3 + s * x + c * y))
        .collect();
    let t = table(
        4,
        &[],
        vec![
            f64col(
                "touchdown.lander.downrange_m",
                "m",
                pts.iter().map(|p| p.0).collect(),
            ),
            f64col(
                "touchdown.lander.crossrange_m",
                "m",
                pts.iter().map(|p| p.1).collect(),
            ),
            f64col(
                "touchdown.lander.speed_mps",
                "m/s",
                vec![1.0, 2.0, 3.0, 4.0],
            ),
        ],
    );
    let r = build(&input(&t, &[], Vec::new())).unwrap();
    let td = &r.touchdown[0];
    let e3 = td.ellipses_m.iter().find(|e| e.label == "3-sigma").unwrap();
    let k = (2.0f64 / 3.0).sqrt();
    assert!(
        (e3.semi_major - 3.0 * a * k).abs() < 1e-6 && (e3.semi_minor - 3.0 * b * k).abs() < 1e-6,
        "{e3:?}"
    );
    assert!((e3.angle_deg - 40.0).abs() < 1e-9);
    let e99 = td.ellipses_m.iter().find(|e| e.label == "99 %").unwrap();
    assert!((e99.probability - 0.99).abs() < 1e-12 && (e99.k - 3.0349).abs() < 1e-4);
    // every point sits at Mahalanobis radius sqrt(3/2) = 1.22: outside 1 sigma, inside 2
    assert_eq!(td.ellipses_m[0].contained, 0.0);
    assert_eq!(td.ellipses_m[1].contained, 1.0);
}

#[test]
fn sensitivity_ranks_the_driving_input_first() {
    // output = 3 * stiffness + small noise from density; the fill constant is unrelated
    let n = 400;
    // splitmix64 of (salt, i): independent uniform streams per input
    let h = |i: usize, salt: u64| {
        let mut z = (salt << 32 | i as u64).wrapping_add(0x9e37_79b9_7f4a_7c15);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    let stiffness: Vec<f64> = (0..n).map(|i| h(i, 1)).collect();
    let density: Vec<f64> = (0..n).map(|i| h(i, 77)).collect();
    let fill: Vec<f64> = (0..n).map(|i| h(i, 1234)).collect();
    let out: Vec<f64> = (0..n)
        .map(|i| 3.0 * stiffness[i] + 0.3 * density[i])
        .collect();
    let t = table(
        n,
        &[],
        vec![
            f64col("in.lines.riser.stiffness_n_per_m", "", stiffness),
            f64col("in.atmosphere.density_scale", "", density),
            f64col("in.aero.fill", "", fill),
            f64col("line.riser.snatch_peak_n", "N", out.clone()),
            f64col("line.riser.opening_peak_n", "N", out.clone()),
            f64col("line.riser.peak_n", "N", out),
        ],
    );
    let r = build(&input(&t, &[], Vec::new())).unwrap();
    let s = r
        .sensitivity
        .iter()
        .find(|s| s.output == "line.riser.snatch_peak_n")
        .unwrap();
    assert_eq!(s.ranking[0].0, "in.lines.riser.stiffness_n_per_m");
    assert!(s.ranking[0].1 > 0.95, "{:?}", s.ranking);
    assert_eq!(s.ranking[1].0, "in.atmosphere.density_scale");
    assert!(
        s.ranking[2].1.abs() < s.threshold,
        "an unrelated input stays below the significance line: {:?}",
        s.ranking
    );
}

#[test]
fn convergence_shows_when_a_percentile_cannot_yet_be_bounded() {
    let t = table(
        2000,
        &[],
        vec![f64col(
            "line.riser.peak_n",
            "N",
            (0..2000).map(|i| i as f64).collect(),
        )],
    );
    let r = build(&input(&t, &[], Vec::new())).unwrap();
    let p99 = r
        .convergence
        .iter()
        .find(|c| c.quantity == "riser peak load, p99")
        .unwrap();
    assert_eq!(p99.n, vec![10, 20, 50, 100, 200, 500, 1000, 2000]);
    assert_eq!(p99.runs_to_bound, None);
    assert!(
        p99.lower.last().unwrap() <= p99.value.last().unwrap()
            && p99.value.last().unwrap() <= p99.upper.last().unwrap()
    );
    let p9987 = r
        .convergence
        .iter()
        .find(|c| c.quantity == "riser peak load, p99.87")
        .unwrap();
    assert_eq!(p9987.runs_to_bound, Some(2836));
}

#[test]
fn degenerate_and_tiny_tables_give_a_report_without_panics() {
    // one run, two runs, a constant touchdown point, an all-NaN column, no inputs
    for n in [1usize, 2, 5] {
        let t = table(
            n,
            &[],
            vec![
                f64col("line.riser.snatch_peak_n", "N", vec![f64::NAN; n]),
                f64col(
                    "line.riser.opening_peak_n",
                    "N",
                    (0..n).map(|i| i as f64).collect(),
                ),
                f64col("line.riser.peak_n", "N", vec![5.0; n]),
                f64col("recontact.a.b.min_clearance_m", "m", vec![1.0; n]),
                f64col("touchdown.lander.downrange_m", "m", vec![100.0; n]),
                f64col(
                    "touchdown.lander.crossrange_m",
                    "m",
                    (0..n).map(|i| i as f64).collect(),
                ),
                f64col("touchdown.lander.speed_mps", "m/s", vec![1.0; n]),
            ],
        );
        let tmp = tempfile::Builder::new()
            .prefix("canopy-report-tiny-")
            .tempdir()
            .unwrap();
        let dir = tmp.path().join("report");
        let r = canopy_report::write(&input(&t, &[], Vec::new()), &dir).unwrap();
        assert_eq!(r.loads[0].snatch_n.n, 0);
        // a constant coordinate has no ellipse to count points in
        assert!(
            r.touchdown[0].ellipses_m.is_empty(),
            "{:?}",
            r.touchdown[0].ellipses_m
        );
        assert!(dir.join("index.html").exists() && dir.join("summary.md").exists());
    }
}

#[test]
fn names_from_the_scenario_are_escaped_in_html_and_markdown() {
    // a line name with markup, a table separator and a half link that once panicked the
    // inline-markup pass
    let name = "r<b>&\"|x[a) b](#c";
    let t = table(
        4,
        &[1],
        vec![
            f64col(
                &format!("line.{name}.snatch_peak_n"),
                "N",
                vec![1.0, 2.0, 3.0, 4.0],
            ),
            f64col(
                &format!("line.{name}.opening_peak_n"),
                "N",
                vec![1.0, 2.0, 3.0, 4.0],
            ),
            f64col(
                &format!("line.{name}.peak_n"),
                "N",
                vec![1.0, 2.0, 3.0, 4.0],
            ),
        ],
    );
    let tmp = tempfile::Builder::new()
        .prefix("canopy-report-names-")
        .tempdir()
        .unwrap();
    let dir = tmp.path().join("report");
    canopy_report::write(&input(&t, &[], Vec::new()), &dir).unwrap();
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(
        !html.contains("<b>"),
        "raw markup from a name reached the page"
    );
    assert!(
        html.contains("r&lt;b&gt;&amp;&quot;|x"),
        "the name is shown escaped"
    );
    let md = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    assert!(
        md.contains("r&lt;b>&\"\\|x"),
        "raw HTML and the table separator in a name are escaped in Markdown cells"
    );
    assert!(
        !md.contains("<b>"),
        "raw markup from a name reached summary.md"
    );
}

#[test]
fn a_pair_whose_second_member_never_lands_is_a_body_line_pair() {
    // `canopy report` does not read the kind text: bodies have touchdown columns, lines do not
    let t = table(
        4,
        &[],
        vec![
            f64col(
                "recontact.lander.heatshield.min_clearance_m",
                "m",
                vec![5.0; 4],
            ),
            f64col("recontact.lander.riser.min_clearance_m", "m", vec![-1.0; 4]),
            f64col("touchdown.heatshield.speed_mps", "m/s", vec![30.0; 4]),
            f64col("touchdown.lander.speed_mps", "m/s", vec![1.0; 4]),
        ],
    );
    let r = build(&input(&t, &[], Vec::new())).unwrap();
    let kind = |b: &str| {
        r.recontact
            .iter()
            .find(|p| p.b == b)
            .map(|p| p.kind.clone())
            .unwrap()
    };
    assert_eq!(kind("heatshield"), "body-body");
    assert_eq!(kind("riser"), "body-line");
    let riser = r.recontact.iter().find(|p| p.b == "riser").unwrap();
    assert_eq!(riser.recontacts, 4);
}

#[test]
fn script_tags_and_ampersands_in_scenario_body_and_line_names_are_escaped_in_html() {
    let scenario = "<script>alert(\"s\")</script> & co";
    let body = "<script>b</script>&lander";
    let line = "<script>l</script>&riser";
    let n = 4;
    let t = table(
        n,
        &[],
        vec![
            f64col(
                &format!("line.{line}.snatch_peak_n"),
                "N",
                vec![1.0, 2.0, 3.0, 4.0],
            ),
            f64col(
                &format!("line.{line}.opening_peak_n"),
                "N",
                vec![1.0, 2.0, 3.0, 4.0],
            ),
            f64col(
                &format!("line.{line}.peak_n"),
                "N",
                vec![1.0, 2.0, 3.0, 4.0],
            ),
            f64col(
                &format!("recontact.{body}.{line}.min_clearance_m"),
                "m",
                vec![1.0, -1.0, 2.0, 3.0],
            ),
            f64col(
                &format!("touchdown.{body}.downrange_m"),
                "m",
                vec![10.0, 12.0, 9.0, 11.5],
            ),
            f64col(
                &format!("touchdown.{body}.crossrange_m"),
                "m",
                vec![1.0, -2.0, 0.5, 3.0],
            ),
            f64col(&format!("touchdown.{body}.speed_mps"), "m/s", vec![1.0; n]),
        ],
    );
    let meta = vec![("canopy.scenario".to_string(), scenario.to_string())];
    let tmp = tempfile::Builder::new()
        .prefix("canopy-report-script-")
        .tempdir()
        .unwrap();
    let dir = tmp.path().join("report");
    let r = canopy_report::write(&input(&t, &meta, Vec::new()), &dir).unwrap();
    // the names reached the report's sections
    assert_eq!(r.header.scenario, scenario);
    assert_eq!(r.loads[0].line, line);
    assert_eq!(r.touchdown[0].body, body);
    assert_eq!(
        (r.recontact[0].a.as_str(), r.recontact[0].b.as_str()),
        (body, line)
    );
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(
        !html.to_lowercase().contains("<script"),
        "a script element from a name reached the page"
    );
    let esc = |s: &str| {
        s.replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
            .replace('"', "&quot;")
    };
    assert!(
        html.contains(&format!(
            "<title>canopy campaign report: {}</title>",
            esc(scenario)
        )),
        "the scenario name is shown escaped in the title"
    );
    for name in [scenario, body, line] {
        assert!(
            html.matches(&esc(name)).count() >= 2,
            "{name} is not shown escaped in the page"
        );
    }
    // every ampersand in the page starts an entity: none from a name is left bare
    for (i, _) in html.match_indices('&') {
        let rest = &html[i..];
        assert!(
            ["&amp;", "&lt;", "&gt;", "&quot;"]
                .iter()
                .any(|e| rest.starts_with(e)),
            "bare ampersand at {i}: {}",
            &rest[..rest.len().min(40)]
        );
    }
}
