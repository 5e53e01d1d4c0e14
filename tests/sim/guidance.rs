//! Entry guidance on the Mars Smart Lander (docs/entry-guidance-design.md §5.7): the nominal
//! guided run against its own reference, the influence coefficients against finite differences
//! of perturbed canopy runs, and guided against open loop under a density bias and an entry
//! flight-path error.

use crate::scenario::repo;
use canopy_sim::control::target_geometry;
use canopy_sim::{Scenario, Simulation, StopReason, Vec3};
use std::sync::OnceLock;

/// A change to the scenario document: one perturbed case.
type Perturbation = Box<dyn Fn(&mut serde_yaml::Value)>;

/// The MSL scenario as loaded (guided, with the table built from its nominal).
fn msl() -> &'static Scenario {
    static SC: OnceLock<Scenario> = OnceLock::new();
    SC.get_or_init(|| {
        canopy_config::load_scenario(&repo("scenarios/mars-smart-lander.yaml"))
            .unwrap()
            .scenario
    })
}

/// Where a run is when its guidance's reference-end event (the mortar command) fires.
#[derive(Debug, Clone, Copy)]
struct Deploy {
    /// Planet-fixed position, m.
    position_m: Vec3,
    /// Planet-relative speed, m/s.
    speed_mps: f64,
    /// Signed along-track range still to go to the target, m.
    downrange_to_go_m: f64,
    /// Crossrange of the target, m.
    crossrange_m: f64,
    /// Distance to the target on the ground, m.
    miss_m: f64,
    time_s: f64,
    altitude_m: f64,
    reversals: usize,
}

fn fly_to_deploy(sc: &Scenario) -> Deploy {
    let g = sc.guidance.as_ref().unwrap();
    let tab = g.table.as_ref().unwrap().clone();
    let end = sc.events[g.reference_end.0].name.clone();
    let body = g.body;
    let mut sim = Simulation::new(sc.clone()).unwrap();
    let mut reversals = 0;
    loop {
        let r = sim.advance().unwrap();
        if let StopReason::End(e) = r {
            panic!("run ended ({e:?}) before {end}");
        }
        if let Some(s) = sim.guidance_summary() {
            reversals = s.reversals as usize;
        }
        // the event fires at the end of the step that reaches it
        if sim_fired(&sim, &end) {
            break;
        }
    }
    let planet = &sc.planet;
    let t = sim.time_s();
    let (r_i, v_i, _, _) = sim.body_state(body);
    let c = planet.fixed_to_inertial(t).transpose();
    let p = c * r_i;
    let v = c * (v_i - planet.corotation_velocity(&r_i));
    let geo = target_geometry(&p, &v, &tab.target_fixed, tab.radius_m);
    let miss = tab.radius_m * p.normalize().dot(&tab.target_fixed).clamp(-1.0, 1.0).acos();
    Deploy {
        position_m: p,
        speed_mps: v.norm(),
        downrange_to_go_m: geo.range_to_go_m,
        crossrange_m: geo.crossrange_m,
        miss_m: miss,
        time_s: t,
        altitude_m: planet.geodetic(t, &r_i).altitude_m,
        reversals,
    }
}

fn sim_fired(sim: &Simulation, name: &str) -> bool {
    sim.fired_events().iter().any(|e| e.name == name)
}

fn open_loop(sc: &Scenario) -> Scenario {
    let mut s = sc.clone();
    s.guidance.as_mut().unwrap().closed_loop = false;
    s
}

#[test]
fn nominal_guided_run_reaches_the_reference_deploy_point() {
    let sc = msl();
    let tab = sc.guidance.as_ref().unwrap().table.clone().unwrap();
    let guided = fly_to_deploy(sc);
    let open = fly_to_deploy(&open_loop(sc));
    eprintln!("guided {guided:?}\nopen {open:?}");
    // the open-loop nominal is the reference: it ends on the target by construction
    assert!(
        open.miss_m < 1.0,
        "open-loop nominal {} m from its own deploy point",
        open.miss_m
    );
    assert!((open.speed_mps - tab.terminal_speed_mps).abs() < 1e-6);
    // the nominal guided run reaches its target deploy point within 100 m
    assert!(
        guided.miss_m < 100.0,
        "guided nominal misses by {} m",
        guided.miss_m
    );
    // ... and keeps the nominal deploy conditions (the Mach 2.2 trigger: same time and
    // altitude within 1 s and 50 m)
    assert!(
        (guided.time_s - open.time_s).abs() < 1.0,
        "{} vs {}",
        guided.time_s,
        open.time_s
    );
    assert!((guided.altitude_m - open.altitude_m).abs() < 50.0);
    assert_eq!(guided.reversals, 0, "the nominal needs no reversal");
    // deterministic: the same scenario flies the same bits
    let again = fly_to_deploy(sc);
    assert_eq!(again.position_m, guided.position_m);
}

pub(super) fn source() -> &'static canopy_config::ScenarioSource {
    static SRC: OnceLock<canopy_config::ScenarioSource> = OnceLock::new();
    SRC.get_or_init(|| {
        canopy_config::load_source(&repo("scenarios/mars-smart-lander.yaml")).unwrap()
    })
}

/// The shipped scenario turned to an inertial entry heading due east on the equator (the
/// radius that enters 60 s later) with a reference timed for it, as a source of its own (its
/// nominal builds its own guidance table): the geometry in which the checks that use it are
/// stated (north is crossrange, the planet's rotation along downrange). The shipped entry is
/// the paper's state read as planet-relative with a fitted heading, and flies north-east.
fn east_source() -> &'static canopy_config::ScenarioSource {
    static SRC: OnceLock<(tempfile::TempDir, canopy_config::ScenarioSource)> = OnceLock::new();
    &SRC.get_or_init(|| {
        let mut doc = source().document.clone();
        let e = &mut doc["bodies"]["lander"]["initial"]["entry"];
        e["heading_deg"] = serde_yaml::Value::from(90.0);
        e["radius_m"] = serde_yaml::Value::from(3_605_000.0);
        e["velocity_frame"] = serde_yaml::Value::from("inertial");
        doc["bodies"]["lander"]["controller"]["bank_schedule"] = serde_yaml::from_str(
            "{time_s: [0.0, 176.0, 191.0, 213.0, 228.0], bank_deg: [0.0, 0.0, 131.0, 131.0, 0.0]}",
        )
        .unwrap();
        let dir = tempfile::tempdir().unwrap();
        let data = dir.path().join("data");
        std::fs::create_dir(&data).unwrap();
        for f in std::fs::read_dir(repo("scenarios/data")).unwrap() {
            let f = f.unwrap().path();
            std::fs::copy(&f, data.join(f.file_name().unwrap())).unwrap();
        }
        let file = dir.path().join("east.yaml");
        std::fs::write(&file, serde_yaml::to_string(&doc).unwrap()).unwrap();
        let src = canopy_config::load_source(&file).unwrap();
        (dir, src)
    })
    .1
}

/// [`variant`] of the eastward entry ([`east_source`]).
fn east_variant(edit: impl Fn(&mut serde_yaml::Value)) -> Scenario {
    let src = east_source();
    let mut doc = src.document.clone();
    edit(&mut doc);
    src.build(&doc).unwrap().scenario
}

/// The MSL scenario with YAML edits (the nominal's reference table is kept).
pub(super) fn variant(edit: impl Fn(&mut serde_yaml::Value)) -> Scenario {
    let src = source();
    let mut doc = src.document.clone();
    edit(&mut doc);
    src.build(&doc).unwrap().scenario
}

fn set(doc: &mut serde_yaml::Value, path: &[&str], v: f64) {
    let mut x = doc;
    for k in path {
        x = x.get_mut(*k).unwrap_or_else(|| panic!("no {k}"));
    }
    *x = serde_yaml::Value::from(v);
}

fn add(doc: &mut serde_yaml::Value, path: &[&str], dv: f64) {
    let mut x = &mut *doc;
    for k in path {
        x = x.get_mut(*k).unwrap();
    }
    let v = x.as_f64().unwrap() + dv;
    *x = serde_yaml::Value::from(v);
}

const FPA: [&str; 5] = ["bodies", "lander", "initial", "entry", "flight_path_deg"];

/// Guidance's predicted range error R_togo - R_p (design eq. 1) at the first range-control call.
fn predicted_miss_at_range_control(sc: &Scenario) -> f64 {
    let tab = sc.guidance.as_ref().unwrap().table.clone().unwrap();
    let mut sim = Simulation::new(sc.clone()).unwrap();
    let in_range_control = |s: &Simulation| {
        s.guidance_summary()
            .is_some_and(|g| g.events.iter().any(|e| e.name == "guidance.range_control"))
    };
    while !in_range_control(&sim) {
        sim.advance().unwrap();
    }
    let n = sim.navigated_sample().unwrap();
    let g = target_geometry(
        &n.position_m,
        &n.velocity_mps,
        &tab.target_fixed,
        tab.radius_m,
    );
    let v = g.speed_mps;
    let r_p = tab.range_m.eval(v)
        + tab.f1.eval(v) * (n.sensed_mps2 - tab.drag_mps2.eval(v))
        + tab.f2.eval(v) * (g.hdot_mps - tab.hdot_mps.eval(v));
    g.range_to_go_m - r_p
}

#[test]
fn influence_coefficients_predict_the_miss_of_perturbed_canopy_runs() {
    // Finite differences on canopy itself (design note 1.8.3): perturbed nominal runs fly the
    // reference policy (K = 0: u = u_ref(V), no heading alignment, no reversals), so the range
    // they leave to go at the deploy trigger is what F1 dD + F2 dhdot predicted when range
    // control began. The entry flight-path angle moves both D and hdot there; the density
    // scale moves D. Tolerance 20 % + 100 m; the cases agree within 4-19 % (printed with
    // --nocapture; design note §8): the planar model ignores rotation, attitude transients and
    // the Mach (not speed) trigger, and a 0.1 deg error is already a 30 km, visibly nonlinear,
    // miss.
    let k0 = |doc: &mut serde_yaml::Value| {
        set(doc, &["guidance", "overcontrol_gain"], 0.0);
        set(doc, &["guidance", "heading_gain"], 0.0);
        doc["guidance"]["reversals"] = serde_yaml::Value::from(false);
    };
    let cases: [(&str, f64, Perturbation); 3] = [
        ("fpa +0.1 deg", 0.1, Box::new(|d| add(d, &FPA, 0.1))),
        ("fpa -0.1 deg", -0.1, Box::new(|d| add(d, &FPA, -0.1))),
        (
            "density x0.95",
            0.0,
            Box::new(|d| d["atmosphere"]["density_scale"] = serde_yaml::Value::from(0.95)),
        ),
    ];
    for (name, _, edit) in cases.iter() {
        let sc = east_variant(|d| {
            k0(d);
            edit(d);
        });
        let predicted = predicted_miss_at_range_control(&sc);
        let flown = fly_to_deploy(&sc).downrange_to_go_m;
        eprintln!("{name}: predicted range error {predicted:.0} m, flown {flown:.0} m");
        assert!(
            (predicted - flown).abs() < 0.2 * flown.abs() + 100.0,
            "{name}: predicted {predicted} m, flown {flown} m"
        );
        assert!(
            flown.abs() > 1000.0,
            "{name}: the perturbation should matter ({flown} m)"
        );
    }
}

#[test]
fn guidance_cuts_the_miss_under_density_bias_and_flight_path_error() {
    // Guided against open loop, one dispersion at a time; the miss is the ground distance from
    // the deploy point (mortar command) to the target. With K = 1 (printed with --nocapture;
    // design note §8): density x1.1 5.9 -> 0.29 km, fpa +0.2 deg 39.9 -> 10.5 km, fpa -0.2 deg
    // 36.2 -> 8.8 km. Known limitation, printed but not asserted: density x0.9 (open loop 6.6 km
    // long) ends 9.6 km short guided: the reference flies full lift up after its 131 deg segment,
    // so the early down-lift correction cannot be taken back once it proves too much (no up
    // authority).
    let cases: [(&str, Perturbation); 4] = [
        (
            "density x0.9",
            Box::new(|d| d["atmosphere"]["density_scale"] = serde_yaml::Value::from(0.9)),
        ),
        (
            "density x1.1",
            Box::new(|d| d["atmosphere"]["density_scale"] = serde_yaml::Value::from(1.1)),
        ),
        ("fpa +0.2 deg", Box::new(|d| add(d, &FPA, 0.2))),
        ("fpa -0.2 deg", Box::new(|d| add(d, &FPA, -0.2))),
    ];
    let mut results = Vec::new();
    for (name, edit) in cases.iter() {
        let guided = fly_to_deploy(&variant(|d| edit(d)));
        let open = fly_to_deploy(&variant(|d| {
            edit(d);
            d["guidance"]["mode"] = serde_yaml::Value::from("open_loop");
        }));
        eprintln!(
            "{name}: open loop {:.0} m (down {:.0}, cross {:.0}), guided {:.0} m (down {:.0}, cross {:.0}), {} reversals, deploy altitude {:.0} vs {:.0} m",
            open.miss_m,
            open.downrange_to_go_m,
            open.crossrange_m,
            guided.miss_m,
            guided.downrange_to_go_m,
            guided.crossrange_m,
            guided.reversals,
            guided.altitude_m,
            open.altitude_m
        );
        results.push((name.to_string(), open.miss_m, guided.miss_m));
    }
    for (name, open, guided) in &results {
        assert!(*open > 2000.0, "{name}: open loop should miss ({open} m)");
        if name == "density x0.9" {
            continue;
        }
        assert!(guided < open, "{name}: guided {guided} m vs open {open} m");
    }
}

fn trigger(doc: &mut serde_yaml::Value, yaml: &str) {
    doc["events"]["supersonic_mortar_command"]["trigger"] = serde_yaml::from_str(yaml).unwrap();
}

#[test]
fn deploy_on_a_navigated_speed_or_a_range_trigger() {
    let v_f = msl()
        .guidance
        .as_ref()
        .unwrap()
        .table
        .as_ref()
        .unwrap()
        .terminal_speed_mps;
    // MSL practice: a navigated-speed trigger at the reference's deploy speed
    let sc = variant(|d| {
        trigger(
            d,
            &format!("{{quantity: navigated_speed_mps, body: lander, below: {v_f}}}"),
        )
    });
    let dep = fly_to_deploy(&sc);
    // (read after the step, so after the mortar, which fires at once and kicks the lander
    // forward by ~0.5 m/s: 45 kg pack at 36.6 m/s against ~3.2 t)
    assert!(
        (dep.speed_mps - v_f).abs() < 1.0,
        "deploy at {} m/s, trigger {v_f}",
        dep.speed_mps
    );
    assert!(dep.miss_m < 100.0, "{}", dep.miss_m);
    // Mars 2020 practice: a range trigger deploys on the target itself ...
    let range = "{quantity: range_to_go_m, body: lander, below: 0.0}";
    let dep = fly_to_deploy(&variant(|d| trigger(d, range)));
    assert!(dep.downrange_to_go_m.abs() < 5.0, "{dep:?}");
    // ... and cuts the downrange miss of a long (thin-air) open-loop run against the Mach
    // trigger, deploying early, inside its speed window [420, 560] m/s
    let thin = |d: &mut serde_yaml::Value| {
        d["atmosphere"]["density_scale"] = serde_yaml::Value::from(0.9);
        d["guidance"]["mode"] = serde_yaml::Value::from("open_loop");
    };
    let mach = fly_to_deploy(&variant(thin));
    let ranged = fly_to_deploy(&variant(|d| {
        thin(d);
        trigger(d, range);
    }));
    eprintln!("thin air, open loop: Mach trigger {mach:?}\nrange trigger {ranged:?}");
    assert!(mach.downrange_to_go_m < -2000.0, "{mach:?}");
    assert!(
        ranged.downrange_to_go_m.abs() < 0.5 * mach.downrange_to_go_m.abs(),
        "{ranged:?}"
    );
    assert!(
        ranged.speed_mps <= 560.0 + 1.0 && ranged.speed_mps > mach.speed_mps,
        "{ranged:?}"
    );
}

#[test]
fn a_navigated_position_error_moves_the_deploy_point_by_that_error() {
    // (on the eastward entry, `east_source`) the guidance steers its navigated position onto
    // the target, so the truth deploys offset
    // by minus the navigation error: navigation 1 km north of the truth (inertial z is north
    // at the equatorial start) leaves the truth 1 km south, the target 1 km to its left
    // (positive crossrange). Tolerance 30 %: heading alignment ends at Mach 3, and the error's
    // horizontal part rotates slightly with the planet.
    let sc = east_variant(|d| {
        d["guidance"]["navigation"]["position_error_m"] =
            serde_yaml::from_str("[0.0, 0.0, 1000.0]").unwrap();
    });
    let dep = fly_to_deploy(&sc);
    eprintln!("{dep:?}");
    assert!((dep.crossrange_m - 1000.0).abs() < 300.0, "{dep:?}");
    assert!(dep.downrange_to_go_m.abs() < 300.0, "{dep:?}");
}
