//! The frame of the paper's entry state, fitted. Queen & Raiszadeh (AIAA 2002-4617) start 60 s
//! before entry at 5.65 km/s and -15.73 deg, enter at a radius of 3522.2 km, and quote -12.13 deg
//! at entry; they give no frame, heading, latitude or initial radius. Read as inertial, that state
//! enters at -12.40 deg whatever the heading (docs/edl-design-data.md 4), so this fit reads it as
//! planet-relative, as the entry angle of a lifting entry is usually quoted, and finds the two
//! unknowns that make it the paper's: the initial radius (entry 60 s after the start) and the
//! heading (a planet-relative flight-path angle of -12.13 deg at entry), on the equator. It prints
//! every iterate's residuals; with `--write` it writes both into the scenario.
//!
//! ```sh
//! cargo run --release --example fit_entry_state            # print the fit
//! cargo run --release --example fit_entry_state -- --write # and write radius and heading
//! ```

#[path = "common/yaml_edit.rs"]
mod yaml_edit;

use canopy_sim::{BodyId, Simulation, StopReason};
use serde_yaml::Value;

const ENTRY_TIME_S: f64 = 60.0; // paper: the case begins 60 s before entry
const ENTRY_FPA_DEG: f64 = -12.13; // paper

/// Time of the entry interface and the planet-relative flight-path angle there, for an initial
/// radius and heading.
fn entry(src: &canopy_config::ScenarioSource, radius_m: f64, heading_deg: f64) -> (f64, f64) {
    let mut doc = src.document.clone();
    let e = &mut doc["bodies"]["lander"]["initial"]["entry"];
    e["radius_m"] = Value::from(radius_m);
    e["heading_deg"] = Value::from(heading_deg);
    e["velocity_frame"] = Value::from("planet_relative");
    let sc = src.build(&doc).unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::new(sc.scenario).unwrap_or_else(|e| panic!("{e}"));
    loop {
        let stop = sim.advance().unwrap_or_else(|e| panic!("{e}"));
        if let Some(ev) = sim.fired_events().iter().find(|e| e.name == "entry_interface") {
            let t = ev.time_s;
            let (r, v, _, _) = sim.body_state(BodyId(0));
            let v_rel = v - sim.scenario().planet.corotation_velocity(&r);
            let fpa = (r.normalize().dot(&v_rel) / v_rel.norm()).asin().to_degrees();
            return (t, fpa);
        }
        if matches!(stop, StopReason::End(_)) {
            panic!("no entry interface");
        }
    }
}

/// The radius whose entry comes `ENTRY_TIME_S` after the start, at this heading (bisection:
/// a higher start enters later).
fn radius_for_entry_time(src: &canopy_config::ScenarioSource, heading_deg: f64) -> f64 {
    let (mut lo, mut hi) = (3.56e6, 3.66e6);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if entry(src, mid, heading_deg).0 > ENTRY_TIME_S {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

fn main() {
    let write = match std::env::args().nth(1).as_deref() {
        None => false,
        Some("--write") => true,
        Some(other) => {
            eprintln!("fit_entry_state: unknown argument {other:?}; the only option is --write");
            std::process::exit(2)
        }
    };
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let file = root.join("scenarios/mars-smart-lander.yaml");
    let src = canopy_config::load_source(&file).unwrap_or_else(|e| panic!("{e}"));
    // heading east flies with the planet's rotation (shallower relative angle); north, across it
    let (mut lo, mut hi) = (0.0_f64, 90.0_f64);
    let mut best = (0.0, 0.0, 0.0, 0.0);
    println!("{:>12} {:>12} {:>10} {:>12} | residuals: entry time s, entry angle deg", "heading deg", "radius m", "entry s", "entry deg");
    for _ in 0..30 {
        let heading = 0.5 * (lo + hi);
        let radius = radius_for_entry_time(&src, heading);
        let (t, fpa) = entry(&src, radius, heading);
        println!(
            "{heading:>12.6} {radius:>12.1} {t:>10.4} {fpa:>12.5} | {:+.1e} {:+.1e}",
            t - ENTRY_TIME_S,
            fpa - ENTRY_FPA_DEG
        );
        best = (heading, radius, t, fpa);
        // the relative angle steepens as the heading turns from east toward north
        if fpa < ENTRY_FPA_DEG {
            lo = heading;
        } else {
            hi = heading;
        }
    }
    let (heading, radius, t, fpa) = best;
    println!(
        "fit: heading {heading:.2} deg, initial radius {radius:.0} m: entry {:.3} s after the start at {fpa:.4} deg planet-relative",
        t
    );
    if write {
        let text = std::fs::read_to_string(&file).unwrap();
        let entry_path = ["bodies", "lander", "initial", "entry"];
        let mut t = yaml_edit::edit(
            &text,
            &[&entry_path[..], &["radius_m"]].concat(),
            &format!("{radius:.0}"),
        );
        t = yaml_edit::edit(
            &t,
            &[&entry_path[..], &["heading_deg"]].concat(),
            &format!("{heading:.2}"),
        );
        t = yaml_edit::edit(
            &t,
            &[&entry_path[..], &["velocity_frame"]].concat(),
            "planet_relative",
        );
        std::fs::write(&file, &t).unwrap();
        canopy_config::load_scenario(&file).unwrap_or_else(|e| panic!("{e}"));
        println!("wrote {}", file.display());
    }
}
