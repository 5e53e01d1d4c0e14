//! The summary row of a run: the column names and units of [`canopy_summary::columns`], filled
//! from the run's output.

use crate::RunRecord;
use canopy_parquet::{TypedColumn, Values};
use canopy_sim::{EndReason, RunOutput, Scenario};
use canopy_summary::columns::{self as col, DEPLOY_FIELDS, LINE_FIELDS, TOUCHDOWN_FIELDS};

/// What a column holds.
#[derive(Clone, Debug, PartialEq)]
pub enum ColumnKind {
    /// `run_id`.
    RunId,
    /// `status`: `ok` or `failed`.
    Status,
    /// `error`: the failure reason.
    Error,
    /// `end`: why a run ended.
    End,
    /// `in.<name>`: the i-th applied dispersion.
    Input(usize),
    /// An observer figure, extracted from the run output.
    Output(Extract),
    /// A recontact pair's kind (`body-body`, `body-line`), for every run that finished.
    PairKind(&'static str),
}

/// Which observer figure.
#[derive(Clone, Debug, PartialEq)]
pub enum Extract {
    /// Final time.
    EndTime,
    /// Line `i`: 0 snatch peak, 1 snatch time, 2 opening peak, 3 opening time, 4 overall peak.
    Line(usize, u8),
    /// Deploy record `i`: 0 time, 1 Mach, 2 dynamic pressure, 3 altitude.
    Deploy(usize, u8),
    /// Pair `i`: 0 minimum clearance, 1 time.
    Pair(usize, u8),
    /// Body name: 0 latitude, 1 longitude, 2 downrange, 3 crossrange, 4 speed, 5 time.
    Touchdown(String, u8),
    /// Distance of the body's touchdown from the target, in the downrange / crossrange plane
    /// (the target's downrange and crossrange, m).
    Miss(String, f64, f64),
    /// Event time by name.
    Event(String),
    /// 1 if the named event was fired by its backup trigger, 0 by its own, NaN if it did not
    /// fire.
    EventByBackup(String),
    /// Bank reversals the entry guidance commanded (NaN without closed-loop guidance).
    GuidanceReversals,
    /// The separation altitude the guidance chose: 0 height above ground, 1 predicted descent
    /// speed (NaN if it chose none).
    Separation(u8),
}

/// A summary column.
#[derive(Clone, Debug, PartialEq)]
pub struct ColumnSpec {
    /// Name.
    pub name: String,
    /// Unit (`1` dimensionless, empty for text).
    pub unit: &'static str,
    /// Content.
    pub kind: ColumnKind,
}

fn out(name: String, unit: &'static str, e: Extract) -> ColumnSpec {
    ColumnSpec {
        name,
        unit,
        kind: ColumnKind::Output(e),
    }
}

/// The unit of the input drawn for scenario `path` with `apply` (`absolute`, `delta` or
/// `scale`) in `doc`: a scale factor is dimensionless (`1`); a value or offset carries the unit
/// of the path's last segment ([`col::unit_of_name`]), except an event trigger's threshold
/// (`events.E.trigger.above`/`below`), whose unit is that of the trigger's `quantity` (`mach`:
/// `1`, `time`/`time_since`: `s`). A path with no unit suffix is dimensionless.
pub fn input_unit(doc: &serde_yaml::Value, path: &str, apply: &str) -> &'static str {
    if apply == "scale" {
        return "1";
    }
    let segs: Vec<&str> = path.split('.').collect();
    if let ["events", event, "trigger", "above" | "below"] = segs.as_slice() {
        let q = doc
            .get("events")
            .and_then(|e| e.get(*event))
            .and_then(|e| e.get("trigger"))
            .and_then(|t| t.get("quantity"))
            .and_then(|q| q.as_str())
            .unwrap_or("");
        return match q {
            "time" | "time_since" => "s",
            other => col::unit_of_name(other).unwrap_or("1"),
        };
    }
    col::unit_of_name(path).unwrap_or("1")
}

/// Columns for a scenario and its dispersion inputs (name without `in.`, unit).
/// `target`: the report target's downrange and crossrange (m), when the scenario has one placed
/// by a touchdown reference: the first body, the vehicle that lands, then has a miss column.
pub fn columns(
    sc: &Scenario,
    inputs: &[(String, &'static str)],
    target: Option<(f64, f64)>,
) -> Vec<ColumnSpec> {
    let mut c = vec![
        ColumnSpec {
            name: col::RUN_ID.into(),
            unit: "1",
            kind: ColumnKind::RunId,
        },
        ColumnSpec {
            name: col::STATUS.into(),
            unit: "",
            kind: ColumnKind::Status,
        },
        ColumnSpec {
            name: col::ERROR.into(),
            unit: "",
            kind: ColumnKind::Error,
        },
        ColumnSpec {
            name: col::END.into(),
            unit: "",
            kind: ColumnKind::End,
        },
    ];
    for (i, (n, unit)) in inputs.iter().enumerate() {
        c.push(ColumnSpec {
            name: col::input(n),
            unit,
            kind: ColumnKind::Input(i),
        });
    }
    c.push(out(col::END_TIME.into(), "s", Extract::EndTime));
    for (i, l) in sc.lines.iter().enumerate() {
        for (k, (field, unit)) in (0u8..).zip(LINE_FIELDS) {
            c.push(out(col::line(&l.name, field), unit, Extract::Line(i, k)));
        }
    }
    for (i, b) in sc.observers.deploys.iter().enumerate() {
        let n = &sc.bodies[b.0].name;
        for (k, (field, unit)) in (0u8..).zip(DEPLOY_FIELDS) {
            c.push(out(col::deploy(n, field), unit, Extract::Deploy(i, k)));
        }
    }
    for (i, (a, b, kind)) in canopy_sim::recontact_pairs(sc).into_iter().enumerate() {
        for (k, (field, unit)) in (0u8..).zip(col::RECONTACT_FIELDS) {
            c.push(out(
                col::recontact(&a, &b, field),
                unit,
                Extract::Pair(i, k),
            ));
        }
        c.push(ColumnSpec {
            name: col::recontact(&a, &b, col::RECONTACT_KIND),
            unit: "",
            kind: ColumnKind::PairKind(kind.as_str()),
        });
    }
    for b in &sc.bodies {
        let n = &b.name;
        for (k, (field, unit)) in (0u8..).zip(TOUCHDOWN_FIELDS) {
            c.push(out(
                col::touchdown(n, field),
                unit,
                Extract::Touchdown(n.clone(), k),
            ));
        }
    }
    if let (Some((dr, cr)), Some(b)) = (target, sc.bodies.first()) {
        c.push(out(
            col::touchdown(&b.name, col::TOUCHDOWN_MISS),
            "m",
            Extract::Miss(b.name.clone(), dr, cr),
        ));
    }
    for e in &sc.events {
        c.push(out(
            col::event_time(&e.name),
            "s",
            Extract::Event(e.name.clone()),
        ));
        if e.backup.is_some() {
            c.push(out(
                col::event_by_backup(&e.name),
                "1",
                Extract::EventByBackup(e.name.clone()),
            ));
        }
    }
    if sc.guidance.as_ref().is_some_and(|g| g.closed_loop) {
        c.push(out(
            "guidance.reversals".into(),
            "1",
            Extract::GuidanceReversals,
        ));
    }
    if sc.guidance.as_ref().is_some_and(|g| g.separation.is_some()) {
        c.push(out(
            "guidance.separation.altitude_agl_m".into(),
            "m",
            Extract::Separation(0),
        ));
        c.push(out(
            "guidance.separation.predicted_speed_mps".into(),
            "m/s",
            Extract::Separation(1),
        ));
    }
    c
}

fn extract(o: &RunOutput, e: &Extract) -> f64 {
    let nan = f64::NAN;
    match e {
        Extract::EndTime => o.end_time_s,
        Extract::Line(i, k) => {
            let l = &o.lines[*i];
            [
                l.snatch_peak_n,
                l.snatch_time_s,
                l.opening_peak_n,
                l.opening_time_s,
                l.peak_n,
            ][*k as usize]
        }
        Extract::Deploy(i, k) => match &o.deploys[*i].1 {
            Some(d) => [d.time_s, d.mach, d.dynamic_pressure_pa, d.altitude_m][*k as usize],
            None => nan,
        },
        Extract::Pair(i, k) => {
            let c = &o.clearances[*i];
            [c.min_clearance_m, c.time_s, c.relative_speed_mps][*k as usize]
        }
        Extract::Touchdown(name, k) => match o.touchdowns.iter().find(|t| &t.body == name) {
            Some(t) => [
                t.latitude_rad.to_degrees(),
                t.longitude_rad.to_degrees(),
                t.downrange_m,
                t.crossrange_m,
                t.speed_mps,
                t.time_s,
            ][*k as usize],
            None => nan,
        },
        Extract::Miss(name, dr, cr) => match o.touchdowns.iter().find(|t| &t.body == name) {
            Some(t) => (t.downrange_m - dr).hypot(t.crossrange_m - cr),
            None => nan,
        },
        Extract::GuidanceReversals => o.guidance.as_ref().map_or(nan, |g| g.reversals as f64),
        Extract::Separation(k) => o.separation.map_or(nan, |c| {
            [c.altitude_agl_m, c.predicted_speed_mps][*k as usize]
        }),
        Extract::EventByBackup(name) => o
            .events
            .iter()
            .find(|x| &x.name == name)
            .map_or(nan, |x| if x.by_backup { 1.0 } else { 0.0 }),
        Extract::Event(name) => o
            .events
            .iter()
            .find(|x| &x.name == name)
            .map_or(nan, |x| x.time_s),
    }
}

fn end_text(o: &RunOutput) -> String {
    match &o.end {
        EndReason::EndEvent(n) => format!("event:{n}"),
        EndReason::AllLanded => "all_landed".into(),
        EndReason::FinalTime => "final_time".into(),
    }
}

/// The records as typed columns.
pub fn table(columns: &[ColumnSpec], n_inputs: usize, records: &[RunRecord]) -> Vec<TypedColumn> {
    columns
        .iter()
        .map(|c| {
            let values = match &c.kind {
                ColumnKind::RunId => Values::U64(records.iter().map(|r| r.run_id).collect()),
                ColumnKind::Status => Values::Text(
                    records
                        .iter()
                        .map(|r| {
                            Some(
                                if r.result.is_ok() {
                                    col::STATUS_OK
                                } else {
                                    col::STATUS_FAILED
                                }
                                .to_string(),
                            )
                        })
                        .collect(),
                ),
                ColumnKind::Error => Values::Text(
                    records
                        .iter()
                        .map(|r| r.result.as_ref().err().cloned())
                        .collect(),
                ),
                ColumnKind::End => Values::Text(
                    records
                        .iter()
                        .map(|r| r.result.as_ref().ok().map(end_text))
                        .collect(),
                ),
                ColumnKind::Input(i) => Values::F64(
                    records
                        .iter()
                        .map(|r| {
                            if *i < n_inputs {
                                r.inputs.get(*i).copied().unwrap_or(f64::NAN)
                            } else {
                                f64::NAN
                            }
                        })
                        .collect(),
                ),
                ColumnKind::PairKind(kind) => Values::Text(
                    records
                        .iter()
                        .map(|r| r.result.as_ref().ok().map(|_| kind.to_string()))
                        .collect(),
                ),
                ColumnKind::Output(e) => Values::F64(
                    records
                        .iter()
                        .map(|r| r.result.as_ref().map_or(f64::NAN, |o| extract(o, e)))
                        .collect(),
                ),
            };
            TypedColumn {
                name: c.name.clone(),
                unit: c.unit.to_string(),
                values,
            }
        })
        .collect()
}
