//! The on-demand table against the table in memory: the same report from part files read a
//! column at a time, and a bounded number of columns alive at once however the analyses run.

use super::*;
use crate::Source;
use canopy_parquet::{TypedColumn, Values, write_table};
use canopy_summary::Requirement;
use canopy_summary::column_store::CampaignColumns;
use canopy_summary::columns as col;
use canopy_summary::provenance::key;
use std::path::PathBuf;

/// Runs in the synthetic campaign, and the part files it is written in.
const RUNS: usize = 600;
const PARTS: usize = 3;
const INPUTS: usize = 20;
const PAIRS: usize = 6;

/// A deterministic stream of uniform numbers in [0, 1) (a 64-bit LCG's top bits).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn f64col(name: String, unit: &str, values: Vec<f64>) -> TypedColumn {
    TypedColumn {
        name,
        unit: unit.into(),
        values: Values::F64(values),
    }
}

/// A campaign with every section's columns: inputs that drive the outputs, a few failed runs,
/// missing values (so some correlations take the recompute path), two bodies, a subset-free
/// plain table.
fn campaign() -> Vec<TypedColumn> {
    let mut r = Lcg(7);
    let failed = |i: usize| i % 97 == 5;
    let inputs: Vec<Vec<f64>> = (0..INPUTS)
        .map(|_| (0..RUNS).map(|_| r.next() - 0.5).collect())
        .collect();
    let mut t = vec![
        TypedColumn {
            name: "run_id".into(),
            unit: "1".into(),
            values: Values::U64((0..RUNS as u64).collect()),
        },
        TypedColumn {
            name: "status".into(),
            unit: String::new(),
            values: Values::Text(
                (0..RUNS)
                    .map(|i| Some(if failed(i) { "failed" } else { "ok" }.to_string()))
                    .collect(),
            ),
        },
        TypedColumn {
            name: "error".into(),
            unit: String::new(),
            values: Values::Text(
                (0..RUNS)
                    .map(|i| failed(i).then(|| format!("synthetic failure {i}")))
                    .collect(),
            ),
        },
    ];
    for (k, v) in inputs.iter().enumerate() {
        t.push(f64col(format!("in.x{k}"), "1", v.clone()));
    }
    // output j is driven by input j (and a little by the next), with noise
    let out = |j: usize, scale: f64, offset: f64, r: &mut Lcg| -> Vec<f64> {
        (0..RUNS)
            .map(|i| {
                let x = inputs[j % INPUTS][i] + 0.3 * inputs[(j + 1) % INPUTS][i];
                offset + scale * (x + 0.2 * (r.next() - 0.5))
            })
            .collect()
    };
    for (l, line) in ["riser", "bridle"].iter().enumerate() {
        let sn = out(2 * l, 2e4, 8e4, &mut r);
        let op = out(2 * l + 1, 2e4, 9e4, &mut r);
        let peak: Vec<f64> = sn.iter().zip(&op).map(|(a, b)| a.max(*b)).collect();
        t.push(f64col(format!("line.{line}.snatch_peak_n"), "N", sn));
        t.push(f64col(format!("line.{line}.opening_peak_n"), "N", op));
        t.push(f64col(format!("line.{line}.peak_n"), "N", peak));
    }
    for p in 0..PAIRS {
        let mut c = out(4 + p, 30.0, 5.0, &mut r);
        if p == 0 {
            // a pair some runs never resolve: its ranks cover fewer runs than the inputs'
            for (i, v) in c.iter_mut().enumerate() {
                if i % 11 == 3 {
                    *v = f64::NAN;
                }
            }
        }
        let time = out(5 + p, 2.0, 30.0, &mut r);
        let speed = out(6 + p, 3.0, 10.0, &mut r);
        let b = if p % 2 == 0 { "backshell" } else { "line_a" };
        t.push(f64col(
            format!("recontact.lander.{b}{p}.min_clearance_m"),
            "m",
            c,
        ));
        t.push(f64col(format!("recontact.lander.{b}{p}.time_s"), "s", time));
        t.push(f64col(
            format!("recontact.lander.{b}{p}.relative_speed_mps"),
            "m/s",
            speed,
        ));
    }
    for (s, unit, scale, offset) in [
        ("mach", "1", 0.2, 1.8),
        ("dynamic_pressure_pa", "Pa", 100.0, 600.0),
        ("altitude_m", "m", 800.0, 1e4),
        ("time_s", "s", 5.0, 250.0),
    ] {
        let v = out(12, scale, offset, &mut r);
        t.push(f64col(format!("deploy.chute.{s}"), unit, v));
    }
    for body in ["lander", "backshell0"] {
        for (s, unit, scale, offset) in [
            ("latitude_deg", "deg", 0.01, -4.5),
            ("longitude_deg", "deg", 0.05, 137.4),
            ("downrange_m", "m", 4e3, 0.0),
            ("crossrange_m", "m", 1e3, 0.0),
            ("speed_mps", "m/s", 1.0, 2.5),
            ("time_s", "s", 10.0, 400.0),
        ] {
            let v = out(14, scale, offset, &mut r);
            t.push(f64col(format!("touchdown.{body}.{s}"), unit, v));
        }
    }
    t
}

/// Writes `table` as a campaign directory of [`PARTS`] part files, in run order.
fn write_parts(table: &[TypedColumn], name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("canopy-report-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("summary")).unwrap();
    let per = RUNS.div_ceil(PARTS);
    for p in 0..PARTS {
        let (a, b) = (p * per, ((p + 1) * per).min(RUNS));
        let rows = |v: &Values| match v {
            Values::F64(x) => Values::F64(x[a..b].to_vec()),
            Values::U64(x) => Values::U64(x[a..b].to_vec()),
            Values::Text(x) => Values::Text(x[a..b].to_vec()),
        };
        let cols: Vec<TypedColumn> = table
            .iter()
            .map(|c| TypedColumn {
                values: rows(&c.values),
                ..c.clone()
            })
            .collect();
        let meta = vec![
            (key::FIRST_RUN.to_string(), a.to_string()),
            (key::LAST_RUN.to_string(), (b - 1).to_string()),
        ];
        write_table(
            &dir.join(format!("summary/part-{p:06}.parquet")),
            &cols,
            &meta,
        )
        .unwrap();
    }
    dir
}

/// The campaign's columns in a scratch directory inside it.
fn open(dir: &std::path::Path) -> CampaignColumns {
    let scratch = dir.join("scratch");
    std::fs::create_dir(&scratch).unwrap();
    CampaignColumns::open(dir, &|_| true, &scratch).unwrap()
}

fn input<'a>(table: Source<'a>, meta: &'a [(String, String)]) -> Input<'a> {
    Input {
        table,
        metadata: meta,
        parts: PARTS,
        campaign_dir: "out/synthetic".into(),
        command: "canopy".into(),
        requirements: vec![
            Requirement {
                column: "line.*.peak_n".into(),
                max: Some(1.1e5),
                min: None,
                percentile: Some(99.0),
                probability: None,
            },
            Requirement {
                column: "recontact.*.*.min_clearance_m".into(),
                max: None,
                min: Some(0.0),
                percentile: None,
                probability: None,
            },
        ],
        settings: Default::default(),
        notes: Vec::new(),
        finished_utc: None,
        generated_utc: "2026-12-17T00:00:00Z".into(),
        report_version: "test".into(),
        subset: None,
    }
}

fn json(r: &Report) -> String {
    serde_json::to_string_pretty(r).unwrap()
}

#[test]
fn part_files_read_a_column_at_a_time_give_the_in_memory_report() {
    let table = campaign();
    let dir = write_parts(&table, "on-demand");
    let parts = open(&dir);
    assert_eq!((parts.rows(), parts.parts()), (RUNS, PARTS));
    let meta = Vec::new();
    let memory = crate::build(&input(Source::Memory(&table), &meta)).unwrap();
    let on_demand = crate::build(&input(Source::Parts(&parts), &meta)).unwrap();
    assert!(!memory.sensitivity.is_empty() && memory.requirements.len() > 4);
    assert_eq!(memory.failed_runs.len(), RUNS.div_ceil(97));
    assert_eq!(
        memory.failed_runs[0].reason, "synthetic failure 5",
        "the failed runs keep their reasons"
    );
    assert_eq!(json(&memory), json(&on_demand));
    // the whole report, figures included, from the part files
    let out = dir.join("report");
    let written = crate::write(&input(Source::Parts(&parts), &meta), &out).unwrap();
    assert_eq!(
        json(&Report {
            figures: Vec::new(),
            ..written.clone()
        }),
        json(&memory)
    );
    assert!(written.figures.len() > 10);
    drop(parts);
    assert!(
        !dir.join("scratch").exists(),
        "the scratch copy goes with the store"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn analyses_hold_a_bounded_number_of_columns_and_blocks_change_no_number() {
    let table = campaign();
    let dir = write_parts(&table, "bounded");
    let parts = open(&dir);
    let meta = Vec::new();
    let input = input(Source::Parts(&parts), &meta);
    let whole = crate::build(&input).unwrap();
    let outputs = whole.sensitivity.len();
    assert!(outputs >= 12, "{outputs} outputs ranked");
    // two ranked outputs at a time: the inputs' ranks are saved after the first block and read
    // back for the others
    let ok = RUNS - RUNS.div_ceil(97);
    let limits = Limits {
        cached_columns: 3,
        ranked_bytes: 2 * ok * super::sensitivity::RANKED_BYTES_PER_RUN,
    };
    let t = Table::new(&input, None, limits);
    let blocked = statistics(&input, &t).unwrap();
    assert_eq!(json(&blocked), json(&whole));
    // the cache, the block of ranked outputs, one input and its ranks, and one column an
    // analysis still holds after the cache let it go
    let bound = limits.cached_columns + 2 + 3;
    let float_columns = table
        .iter()
        .filter(|c| matches!(c.values, Values::F64(_)))
        .count();
    assert!(
        t.peak_resident() <= bound,
        "{} row-length buffers alive at once (bound {bound}, of {float_columns} columns)",
        t.peak_resident()
    );
    assert!(float_columns > 4 * bound);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The onboard-decisions section counts over the ok runs only: reversals per run, the chosen
/// separation heights, and how often a backup trigger fired its event (a run where the event
/// never fired is not counted as fired).
#[test]
fn onboard_decisions_are_counted_over_the_ok_runs() {
    let n = 10;
    // run 9 failed: its values must not count
    let status = (0..n).map(|i| Some(if i == 9 { "failed" } else { "ok" }.to_string()));
    let table = vec![
        TypedColumn {
            name: "run_id".into(),
            unit: "1".into(),
            values: Values::U64((0..n as u64).collect()),
        },
        TypedColumn {
            name: "status".into(),
            unit: String::new(),
            values: Values::Text(status.collect()),
        },
        f64col(
            "guidance.reversals".into(),
            "1",
            vec![0.0, 1.0, 1.0, 2.0, 0.0, 1.0, 1.0, 0.0, 1.0, 5.0],
        ),
        f64col(
            "guidance.separation.altitude_agl_m".into(),
            "m",
            (0..n).map(|i| 500.0 + 30.0 * i as f64).collect(),
        ),
        f64col(
            col::event_by_backup("subsonic_deploy"),
            "1",
            vec![0.0, 1.0, 0.0, f64::NAN, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0],
        ),
    ];
    let meta = Vec::new();
    let r = crate::build(&input(Source::Memory(&table), &meta)).unwrap();
    let o = r.onboard.expect("the section is there");
    let counts: Vec<(u32, usize)> = o.reversals.iter().map(|c| (c.reversals, c.runs)).collect();
    assert_eq!(counts, vec![(0, 3), (1, 5), (2, 1)]);
    assert!((o.mean_reversals.unwrap() - 7.0 / 9.0).abs() < 1e-12);
    let s = o.separation_altitude_m.unwrap();
    assert_eq!((s.n, s.min, s.max), (9, 500.0, 740.0));
    assert_eq!(o.backups.len(), 1);
    let b = &o.backups[0];
    assert_eq!(
        (b.event.as_str(), b.fired, b.fired_by_backup),
        ("subsonic_deploy", 8, 2)
    );
    // a campaign without those columns has no such section
    let bare = crate::build(&input(Source::Memory(&table[..2]), &meta)).unwrap();
    assert!(bare.onboard.is_none());
}
