//! The paper's nominal (Queen & Raiszadeh, AIAA 2002-4617, facts in `reports/nominal/README.md`)
//! against the unsourced values of `scenarios/mars-smart-lander.yaml`: a grid over the
//! supersonic canopy's nominal diameter D0 and the backshell mass, with the plain power-law
//! inflation and with the overshoot calibrated on Mars 2020 (`docs/inflation-model.md`). Prints
//! every run's residual against each fact and the best compromise of each inflation law. With
//! `--write` it writes the overshoot law's best compromise into the scenario (D0, S0, backshell
//! mass, the Mars 2020 overshoot and the report target, which is the fitted run's lander
//! touchdown), editing only those values so every comment stays, and the two deploy triggers'
//! navigated speeds when they are navigated-speed triggers: the speeds at which the nominal flies
//! the paper's Mach 2.2 and Mach 0.8.
//!
//! ```sh
//! cargo run --release --example calibrate_nominal            # print the grid and residuals
//! cargo run --release --example calibrate_nominal -- --write # and write the best into the file
//! ```
//!
//! Facts and the scale each residual is divided by (the bands of `tests/scenario/nominal.rs`):
//! supersonic riser below 120 kN (excess over 120 kN, per 12 kN), backshell impact about 40 m/s
//! (per 4 m/s), supersonic and subsonic deploys about 388 and 409 s after entry (per 10 s),
//! supersonic bridles about 1/3 of their riser (per 0.05), no recontact with the lander
//! (a clearance below zero costs 10). The cost is the sum of squares.

#[path = "common/yaml_edit.rs"]
mod yaml_edit;

use canopy_sim::Simulation;
use yaml_edit::edit;
use serde_yaml::Value;

/// The overshoot law as the scenario holds it: the Mars 2020 calibration with this scenario's
/// rigging (its comment says which), kept as it is by the fit.
fn calibrated(root: &std::path::Path) -> (f64, f64) {
    let file = root.join("scenarios/mars-smart-lander.yaml");
    let src = canopy_config::load_source(&file).unwrap_or_else(|e| panic!("{e}"));
    let o = &src.document["aero"]["supersonic_dgb"]["inflation"]["overshoot"];
    let num = |k: &str| o[k].as_f64().unwrap_or_else(|| panic!("overshoot.{k}"));
    (num("peak_ratio"), num("decay_fill_times"))
}

fn set(doc: &mut Value, path: &[&str], v: Value) {
    let mut cur = doc;
    for k in &path[..path.len() - 1] {
        cur = cur.get_mut(*k).unwrap_or_else(|| panic!("no {k}"));
    }
    let Value::Mapping(m) = cur else {
        panic!("{path:?} is not under a mapping")
    };
    m.insert(Value::from(*path.last().unwrap()), v);
}

/// One grid point's outcome.
struct Fit {
    riser_kn: f64,
    backshell_mps: f64,
    sup_after_entry_s: f64,
    sub_after_entry_s: f64,
    bridle_ratio: f64,
    min_clearance_m: f64,
    lander_latitude_deg: f64,
    lander_longitude_deg: f64,
}

impl Fit {
    fn residuals(&self) -> [f64; 6] {
        [
            (self.riser_kn - 120.0).max(0.0) / 12.0,
            (self.backshell_mps - 40.0) / 4.0,
            (self.sup_after_entry_s - 388.0) / 10.0,
            (self.sub_after_entry_s - 409.0) / 10.0,
            (self.bridle_ratio - 1.0 / 3.0) / 0.05,
            if self.min_clearance_m < 0.0 {
                10.0
            } else {
                0.0
            },
        ]
    }
    fn cost(&self) -> f64 {
        self.residuals().iter().map(|r| r * r).sum()
    }
}

/// The grid: supersonic D0 (m) and backshell mass (kg). D0 spans Viking's 16.2 m (the paper:
/// a parachute "similar to that used for Viking and Pathfinder") to MSL's 21.35 m; the
/// backshell mass is the data sheet's 350 kg assumption give or take its stated 15 %
/// (`docs/msl-scenario-data.md` section 1).
const D0_M: [f64; 15] = [
    15.5, 15.75, 16.0, 16.25, 16.5, 16.75, 17.0, 17.5, 18.0, 18.5, 19.0, 19.5, 20.0, 20.5, 21.35,
];
const BACKSHELL_KG: [f64; 7] = [300.0, 325.0, 350.0, 375.0, 400.0, 425.0, 450.0];

fn run(
    src: &canopy_config::ScenarioSource,
    d0: f64,
    backshell: f64,
    overshoot: Option<(f64, f64)>,
) -> Fit {
    let mut doc = src.document.clone();
    let chute = ["aero", "supersonic_dgb"];
    set(
        &mut doc,
        &[chute[0], chute[1], "diameter_m"],
        Value::from(d0),
    );
    set(
        &mut doc,
        &[chute[0], chute[1], "reference_area_m2"],
        Value::from(area_m2(d0)),
    );
    set(
        &mut doc,
        &["parts", "backshell", "mass_kg"],
        Value::from(backshell),
    );
    set(
        &mut doc,
        &["bodies", "supersonic_chute", "bounding_radius_m"],
        Value::from(canopy_radius_m(d0)),
    );
    set(
        &mut doc,
        &["bodies", "supersonic_chute", "shape", "canopy_radius_m"],
        Value::from(canopy_radius_m(d0)),
    );
    match overshoot {
        Some((p, d)) => {
            let mut m = serde_yaml::Mapping::new();
            m.insert("peak_ratio".into(), p.into());
            m.insert("decay_fill_times".into(), d.into());
            set(
                &mut doc,
                &[chute[0], chute[1], "inflation", "overshoot"],
                Value::Mapping(m),
            );
        }
        None => {
            if let Value::Mapping(m) = &mut doc["aero"]["supersonic_dgb"]["inflation"] {
                m.remove("overshoot");
            }
        }
    }
    let sc = src.build(&doc).unwrap_or_else(|e| panic!("{e}"));
    let out = Simulation::new(sc.scenario)
        .and_then(|s| s.run())
        .unwrap_or_else(|e| panic!("D0 {d0}, backshell {backshell}: {e}"));
    let ev = |n: &str| out.events.iter().find(|e| e.name == n).map(|e| e.time_s);
    let entry = ev("entry_interface").expect("entry");
    let line = |n: &str| out.lines.iter().find(|l| l.line == n).unwrap().peak_n;
    let riser = line("supersonic_riser");
    let bridle = (1..=3)
        .map(|i| line(&format!("supersonic_bridle_{i}")))
        .fold(0.0, f64::max);
    let touchdown = |b: &str| out.touchdowns.iter().find(|t| t.body == b);
    let lander = touchdown("lander").expect("the lander lands");
    Fit {
        riser_kn: riser / 1e3,
        backshell_mps: touchdown("backshell").map_or(f64::NAN, |t| t.speed_mps),
        sup_after_entry_s: ev("supersonic_mortar").unwrap_or(f64::NAN) - entry,
        sub_after_entry_s: ev("subsonic_deploy").unwrap_or(f64::NAN) - entry,
        bridle_ratio: bridle / riser,
        min_clearance_m: out
            .clearances
            .iter()
            .filter(|c| c.a == "lander" || c.b == "lander")
            .map(|c| c.min_clearance_m)
            .fold(f64::INFINITY, f64::min),
        lander_latitude_deg: lander.latitude_rad.to_degrees(),
        lander_longitude_deg: lander.longitude_rad.to_degrees(),
    }
}

/// The navigated speeds (m/s) of the nominal at the paper's deploy Mach numbers, 2.2 and 0.8:
/// the scenario flown with its two deploy triggers on the lander's Mach, stopped at each.
fn mach_equivalent_speeds(src: &canopy_config::ScenarioSource) -> (f64, f64) {
    let mut doc = src.document.clone();
    let mach = |below: f64| {
        let mut m = serde_yaml::Mapping::new();
        m.insert("quantity".into(), "mach".into());
        m.insert("body".into(), "lander".into());
        m.insert("below".into(), below.into());
        Value::Mapping(m)
    };
    doc["events"]["supersonic_mortar_command"]["trigger"] = mach(2.2);
    doc["events"]["subsonic_deploy"]["trigger"] = mach(0.8);
    let sc = src.build(&doc).unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::new(sc.scenario).unwrap_or_else(|e| panic!("{e}"));
    let mut speeds = [f64::NAN; 2];
    for (i, name) in ["supersonic_mortar_command", "subsonic_deploy"].iter().enumerate() {
        while !sim.fired_events().iter().any(|e| e.name == *name) {
            if let canopy_sim::StopReason::End(r) = sim.advance().unwrap_or_else(|e| panic!("{e}")) {
                panic!("{name} never fired ({r:?})");
            }
        }
        let nav = sim.navigated_sample().expect("the scenario has guidance");
        speeds[i] = nav.velocity_mps.norm();
    }
    (speeds[0], speeds[1])
}

/// `text` with the `below:` threshold of event `name`'s one-line trigger set to `value`.
fn set_trigger(text: &str, name: &str, value: f64) -> String {
    let head = format!("  {name}:");
    let at = text.find(&format!("\n{head}")).unwrap_or_else(|| panic!("no event {name}"));
    let rel = text[at..].find("    trigger: {").unwrap_or_else(|| panic!("{name}: no trigger"));
    let start = at + rel;
    let end = start + text[start..].find('\n').unwrap();
    let line = &text[start..end];
    let b = line.find("below: ").expect("a `below:` trigger") + "below: ".len();
    let close = b + line[b..].find('}').unwrap();
    format!("{}{}{:.1}{}", &text[..start], &line[..b], value, &text[start + close..])
}

fn area_m2(d0: f64) -> f64 {
    std::f64::consts::PI * d0 * d0 / 4.0
}

/// The inflated canopy's projected radius: 0.375 D0, as MSL's 21.35 m canopy is "nearly 16 m"
/// across (`docs/msl-scenario-data.md` 4.1).
fn canopy_radius_m(d0: f64) -> f64 {
    (0.375 * d0 * 100.0).round() / 100.0
}

fn main() {
    let write = match std::env::args().nth(1).as_deref() {
        None => false,
        Some("--write") => true,
        Some(other) => {
            eprintln!("calibrate_nominal: unknown argument {other:?}; the only option is --write");
            std::process::exit(2)
        }
    };
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let file = root.join("scenarios/mars-smart-lander.yaml");
    let cal = calibrated(&root);
    println!(
        "overshoot as the scenario holds it: peak_ratio {}, decay_fill_times {}",
        cal.0, cal.1
    );
    let src = canopy_config::load_source(&file).unwrap_or_else(|e| panic!("{e}"));
    println!(
        "{:<10} {:>6} {:>6} | {:>9} {:>10} {:>8} {:>8} {:>7} {:>9} | {:>7}",
        "inflation",
        "D0 m",
        "m_bs",
        "riser kN",
        "backsh m/s",
        "sup s",
        "sub s",
        "bridle",
        "clear m",
        "cost"
    );
    let mut best_overshoot = None;
    for (label, overshoot) in [("power law", None), ("overshoot", Some(cal))] {
        let mut best: Option<(f64, String, f64, f64, Fit)> = None;
        for d0 in D0_M {
            for backshell in BACKSHELL_KG {
                let fit = run(&src, d0, backshell, overshoot);
                let r = fit.residuals();
                let row = format!(
                    "{:<10} {:>6.2} {:>6.0} | {:>9.1} {:>10.1} {:>8.1} {:>8.1} {:>7.3} {:>9.1} | {:>7.2}  residuals [{}]",
                    label,
                    d0,
                    backshell,
                    fit.riser_kn,
                    fit.backshell_mps,
                    fit.sup_after_entry_s,
                    fit.sub_after_entry_s,
                    fit.bridle_ratio,
                    fit.min_clearance_m,
                    fit.cost(),
                    r.map(|x| format!("{x:+.2}")).join(" ")
                );
                println!("{row}");
                if best.as_ref().is_none_or(|b| fit.cost() < b.0) {
                    best = Some((fit.cost(), row, d0, backshell, fit));
                }
            }
        }
        let (_, row, d0, backshell, fit) = best.unwrap();
        println!("best ({label}):\n{row}\n");
        if overshoot.is_some() {
            best_overshoot = Some((d0, backshell, fit));
        }
    }
    if write {
        let (d0, backshell, fit) = best_overshoot.unwrap();
        let text = std::fs::read_to_string(&file).unwrap();
        let fitted = "fitted: cargo run --release --example calibrate_nominal -- --write";
        let mut t = edit(
            &text,
            &["aero", "supersonic_dgb", "diameter_m"],
            &format!("{d0}"),
        );
        t = edit(
            &t,
            &["aero", "supersonic_dgb", "reference_area_m2"],
            &format!("{:.2}", area_m2(d0)),
        );
        let overshoot = ["aero", "supersonic_dgb", "inflation", "overshoot"];
        t = edit(
            &t,
            &[&overshoot[..], &["peak_ratio"]].concat(),
            &format!("{}", cal.0),
        );
        t = edit(
            &t,
            &[&overshoot[..], &["decay_fill_times"]].concat(),
            &format!("{}", cal.1),
        );
        t = edit(
            &t,
            &["parts", "backshell", "mass_kg"],
            &format!("{backshell:.1}"),
        );
        let chute = ["bodies", "supersonic_chute"];
        t = edit(
            &t,
            &[&chute[..], &["bounding_radius_m"]].concat(),
            &format!("{}", canopy_radius_m(d0)),
        );
        t = edit(
            &t,
            &[&chute[..], &["shape", "canopy_radius_m"]].concat(),
            &format!("{}", canopy_radius_m(d0)),
        );
        t = edit(
            &t,
            &["report", "target"],
            &format!(
                "{{latitude_deg: {:.5}, longitude_deg: {:.5}}}",
                fit.lander_latitude_deg, fit.lander_longitude_deg
            ),
        );
        // the subsonic trigger's speed depends on the fitted canopy: measure on the fitted file
        std::fs::write(&file, &t).unwrap();
        let fitted_src = canopy_config::load_source(&file).unwrap_or_else(|e| panic!("{e}"));
        let (v_supersonic, v_subsonic) = mach_equivalent_speeds(&fitted_src);
        // only a navigated-speed trigger takes a speed; a Mach trigger keeps the paper's Mach
        let on_speed = |e: &str| {
            fitted_src.document["events"][e]["trigger"]["quantity"].as_str()
                == Some("navigated_speed_mps")
        };
        if on_speed("supersonic_mortar_command") {
            t = set_trigger(&t, "supersonic_mortar_command", v_supersonic);
        }
        if on_speed("subsonic_deploy") {
            t = set_trigger(&t, "subsonic_deploy", v_subsonic);
        }
        println!(
            "navigated speed at the paper's deploy Mach numbers: Mach 2.2 {v_supersonic:.2} m/s, Mach 0.8 {v_subsonic:.2} m/s"
        );
        // the files are re-read after writing: what was written must load and say what was fitted
        std::fs::write(&file, &t).unwrap();
        let back = canopy_config::load_scenario(&file).unwrap_or_else(|e| panic!("{e}"));
        println!(
            "wrote {} ({fitted}): D0 {d0} m, S0 {:.2} m^2, backshell {backshell} kg, overshoot {:?}, target ({:.5}, {:.5}); {} bodies",
            file.display(),
            area_m2(d0),
            cal,
            fit.lander_latitude_deg,
            fit.lander_longitude_deg,
            back.scenario.bodies.len()
        );
    }
}
