//! Report cost on synthetic campaign tables shaped like the Mars Smart Lander summary (70
//! inputs, 8 lines, 4 pairs, 2 deployments, 7 bodies): the statistics alone for 10^4 and 10^5
//! runs, and the whole report (statistics, 60-odd figures as PNG and SVG, HTML, Markdown,
//! JSON) for 10^4 runs. `cargo bench --bench report`

use canopy_parquet::{TypedColumn, Values};
use canopy_report::Input;
use criterion::{Criterion, criterion_group, criterion_main};

/// A uniform number in [0, 1) from (column, row), splitmix64.
fn u(col: u64, row: u64) -> f64 {
    let mut z = (col << 40 ^ row).wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
}

fn table(n: u64) -> Vec<TypedColumn> {
    let f = |name: String, unit: &str, col: u64, scale: f64, offset: f64| TypedColumn {
        name,
        unit: unit.into(),
        values: Values::F64(
            (0..n)
                .map(|r| offset + scale * (u(col, r) + u(0, r)))
                .collect(),
        ),
    };
    let mut t = vec![
        TypedColumn {
            name: "run_id".into(),
            unit: "1".into(),
            values: Values::U64((0..n).collect()),
        },
        TypedColumn {
            name: "status".into(),
            unit: "".into(),
            values: Values::Text(vec![Some("ok".into()); n as usize]),
        },
        TypedColumn {
            name: "error".into(),
            unit: "".into(),
            values: Values::Text(vec![None; n as usize]),
        },
    ];
    let mut col = 1;
    let mut next = || {
        col += 1;
        col
    };
    for i in 0..70 {
        t.push(f(format!("in.p{i}"), "", next(), 1.0, 0.0));
    }
    for l in ["sr", "sb1", "sb2", "sb3", "ur", "ub1", "ub2", "ub3"] {
        for (s, unit, scale) in [
            ("snatch_peak_n", "N", 3e4),
            ("snatch_time_s", "s", 1.0),
            ("opening_peak_n", "N", 1e5),
            ("opening_time_s", "s", 1.0),
            ("peak_n", "N", 1e5),
        ] {
            t.push(f(format!("line.{l}.{s}"), unit, next(), scale, 1e3));
        }
    }
    for (a, b) in [
        ("lander", "backshell"),
        ("lander", "heatshield"),
        ("lander", "sub"),
        ("backshell", "heatshield"),
    ] {
        t.push(f(
            format!("recontact.{a}.{b}.min_clearance_m"),
            "m",
            next(),
            500.0,
            -1.0,
        ));
        t.push(f(
            format!("recontact.{a}.{b}.time_s"),
            "s",
            next(),
            100.0,
            450.0,
        ));
    }
    for d in ["sup", "sub"] {
        for (s, unit, scale) in [
            ("time_s", "s", 20.0),
            ("mach", "1", 0.1),
            ("dynamic_pressure_pa", "Pa", 100.0),
            ("altitude_m", "m", 1e3),
        ] {
            t.push(f(format!("deploy.{d}.{s}"), unit, next(), scale, 1.0));
        }
    }
    for b in [
        "lander",
        "backshell",
        "heatshield",
        "sup",
        "sub",
        "balance",
        "extra",
    ] {
        for (s, unit, scale) in [
            ("latitude_deg", "deg", 0.1),
            ("longitude_deg", "deg", 1.0),
            ("downrange_m", "m", 1e5),
            ("crossrange_m", "m", 1e4),
            ("speed_mps", "m/s", 10.0),
            ("time_s", "s", 50.0),
        ] {
            t.push(f(format!("touchdown.{b}.{s}"), unit, next(), scale, 0.0));
        }
    }
    t
}

fn input<'a>(t: &'a [TypedColumn], meta: &'a [(String, String)]) -> Input<'a> {
    Input {
        table: t.into(),
        metadata: meta,
        parts: 1,
        campaign_dir: "out/bench".into(),
        command: "canopy".into(),
        requirements: Vec::new(),
        settings: Default::default(),
        notes: Vec::new(),
        finished_utc: None,
        generated_utc: "2026-12-13T00:00:00Z".into(),
        report_version: "bench".into(),
        subset: None,
    }
}

fn report(c: &mut Criterion) {
    let meta = Vec::new();
    let mut g = c.benchmark_group("report");
    g.sample_size(10);
    for n in [10_000u64, 100_000] {
        let t = table(n);
        g.bench_function(format!("statistics-{n}-runs"), |b| {
            b.iter(|| canopy_report::build(&input(&t, &meta)).unwrap())
        });
    }
    let t = table(10_000);
    let dir = std::env::temp_dir().join(format!("canopy-bench-report-{}", std::process::id()));
    g.bench_function("whole-report-10000-runs", |b| {
        b.iter(|| {
            let _ = std::fs::remove_dir_all(&dir);
            canopy_report::write(&input(&t, &meta), &dir).unwrap()
        })
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, report);
criterion_main!(benches);
