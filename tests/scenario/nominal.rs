//! The Mars Smart Lander nominal case against the paper (Queen & Raiszadeh, AIAA 2002-4617).
//! Each band is the paper's statement with a stated tolerance; where the model does not meet
//! the paper, the test pins what it does and `reports/nominal/README.md` says by how much and
//! why.

use super::repo;
use canopy_sim::{RunOutput, Simulation};
use std::sync::OnceLock;

fn nominal() -> &'static (canopy_sim::Scenario, RunOutput) {
    static RUN: OnceLock<(canopy_sim::Scenario, RunOutput)> = OnceLock::new();
    RUN.get_or_init(|| {
        let sc = canopy_config::load_scenario(&repo("scenarios/mars-smart-lander.yaml"))
            .unwrap()
            .scenario;
        let out = Simulation::new(sc.clone()).unwrap().run().unwrap();
        (sc, out)
    })
}

fn event(out: &RunOutput, name: &str) -> f64 {
    out.events
        .iter()
        .find(|e| e.name == name)
        .unwrap_or_else(|| panic!("{name} never fired"))
        .time_s
}

fn line<'a>(out: &'a RunOutput, name: &str) -> &'a canopy_sim::LineLoads {
    out.lines.iter().find(|l| l.line == name).unwrap()
}

#[test]
fn deploys_near_the_papers_mach_and_times() {
    let (_, out) = nominal();
    let entry = event(out, "entry_interface");
    assert!(
        (entry - 60.0).abs() < 0.5,
        "entry interface 60 s after the start (paper), got {entry}"
    );
    let d = |name: &str| {
        out.deploys
            .iter()
            .find(|(n, _)| n == name)
            .unwrap()
            .1
            .clone()
            .unwrap()
    };
    let sup = d("supersonic_chute");
    let sub = d("subsonic_chute");
    // the triggers are navigated speeds, written by calibrate_nominal to 0.1 m/s as the speeds
    // at which the nominal flies Mach 2.2 and 0.8 (0.1 m/s is 4e-4 in Mach; the fit's nominal
    // ends its reference on a Mach trigger, a step apart from the shipped one): within 5e-3
    assert!(
        (sup.mach - 2.2).abs() < 5e-3,
        "supersonic deploy Mach {}",
        sup.mach
    );
    // the subsonic mortar fires 1 s after the backshell release at the Mach 0.8 speed, the
    // lander still slowing (by ~0.01 in Mach): within 0.03
    assert!(
        (sub.mach - 0.8).abs() < 0.03,
        "subsonic deploy Mach {}",
        sub.mach
    );
    // paper: about 388 s and 409 s after entry; band +-10 s
    assert!(
        (sup.time_s - entry - 388.0).abs() < 10.0,
        "supersonic deploy {} s after entry",
        sup.time_s - entry
    );
    // the paper opens the subsonic chute as it releases the backshell; here the release is
    // the subsonic_deploy event, the mortar 1 s later
    let release = event(out, "subsonic_deploy");
    assert!(
        (release - entry - 409.0).abs() < 10.0,
        "subsonic deploy (backshell release) {} s after entry",
        release - entry
    );
}

#[test]
fn line_loads_follow_the_papers_pattern() {
    let (_, out) = nominal();
    for chute in ["supersonic", "subsonic"] {
        let riser = line(out, &format!("{chute}_riser"));
        // snatch (inertial) peak first, opening (drag) peak second and larger (paper, fig. 5)
        assert!(
            riser.snatch_time_s < riser.opening_time_s,
            "{chute}: snatch after opening"
        );
        assert!(
            riser.snatch_peak_n < riser.opening_peak_n,
            "{chute}: snatch above opening"
        );
        for i in 1..=3 {
            let b = line(out, &format!("{chute}_bridle_{i}"));
            let ratio = b.peak_n / riser.peak_n;
            // paper: bridle loads about 1/3 of their riser's (three in parallel); band 0.25-0.45
            assert!(
                (0.25..0.45).contains(&ratio),
                "{chute} bridle {i}: {ratio:.3} of the riser"
            );
            assert!(b.peak_n < 120e3, "{chute} bridle {i}: {} N", b.peak_n);
        }
    }
    // paper: every line below 120 kN. With the inflation calibrated on Mars 2020, the refit
    // of the canopy size (examples/calibrate_nominal.rs, reports/nominal/README.md) meets it on
    // every line but the supersonic riser, 127 kN: its best compromise with the other facts.
    // Pinned: that riser within 10 % of 120 kN, and its peak / (q S0 at mortar fire) within
    // 15 % of Mars 2020's flight ratio, 0.81 (docs/physics-reference.md#peak-load-ratios).
    let sup = line(out, "supersonic_riser");
    assert!(
        (100e3..132e3).contains(&sup.peak_n),
        "supersonic riser {} N",
        sup.peak_n
    );
    let q = out.deploys[0].1.as_ref().unwrap().dynamic_pressure_pa;
    let src = canopy_config::load_source(&repo("scenarios/mars-smart-lander.yaml")).unwrap();
    let s0 = src.document["aero"]["supersonic_dgb"]["reference_area_m2"]
        .as_f64()
        .unwrap();
    let ratio = sup.opening_peak_n / (q * s0);
    assert!(
        (ratio - 0.81).abs() < 0.15 * 0.81,
        "supersonic peak / (q S0) {ratio:.3}, Mars 2020 flew 0.81"
    );
    assert!(line(out, "subsonic_riser").peak_n < 120e3);
}

#[test]
fn no_recontact_and_every_body_lands() {
    let (sc, out) = nominal();
    for c in &out.clearances {
        if c.a == "lander" {
            assert!(
                c.min_clearance_m > 0.0,
                "{} / {}: {} m",
                c.a,
                c.b,
                c.min_clearance_m
            );
        }
    }
    assert_eq!(
        out.touchdowns.len(),
        sc.bodies.len(),
        "every body reaches the ground"
    );
    let td = |name: &str| out.touchdowns.iter().find(|t| t.body == name).unwrap();
    // paper: the backshell hits the ground at about 40 m/s; band +-10 %
    let bs = td("backshell").speed_mps;
    assert!((36.0..44.0).contains(&bs), "backshell impact {bs} m/s");
    // the powered descent lands the lander under 3 m/s (the scenario's requirement)
    assert!(
        td("lander").speed_mps < 3.0,
        "lander touchdown {} m/s",
        td("lander").speed_mps
    );
}

#[test]
fn peak_loads_hold_at_a_tolerance_100_times_tighter() {
    // the accuracy condition for the campaign tolerance: every peak line load within
    // 0.5 % of the same run integrated with rtol and atol 100 times smaller. The snatch peak,
    // a spike of ~0.1 s sampled at accepted steps, is held to 1 %.
    let (sc, out) = nominal();
    // every method the run uses: the base integrator and those its events switch to
    let tight = sc.clone().tightened(100.0);
    let reference = Simulation::new(tight).unwrap().run().unwrap();
    for (a, b) in out.lines.iter().zip(&reference.lines) {
        for (name, x, y, tol) in [
            ("peak", a.peak_n, b.peak_n, 0.005),
            ("opening", a.opening_peak_n, b.opening_peak_n, 0.005),
            ("snatch", a.snatch_peak_n, b.snatch_peak_n, 0.01),
        ] {
            assert!(
                (x - y).abs() <= tol * y,
                "{} {name}: {x} N vs {y} N at 1/100 the tolerance",
                a.line
            );
        }
    }
}

#[test]
fn a_landed_body_sits_in_the_air_of_its_planet_fixed_point() {
    // A landed body's air data are taken once, when it lands (`sim::dynamics::landed_air`);
    // they must be those of a point fixed to the rotating planet in this wind: the airspeed
    // is the wind's at the body's altitude, Mach and dynamic pressure follow from the air
    // there, and the altitude does not move. Checked against the atmosphere's own look-ups at
    // the history's altitudes, for every body that lands before the run ends.
    let sc = canopy_config::load_scenario(&repo("scenarios/mars-smart-lander.yaml"))
        .unwrap()
        .scenario;
    let mut sim = Simulation::new(sc.clone()).unwrap();
    sim.record_history(10.0);
    let out = sim.run().unwrap();
    let history = out.history.as_ref().unwrap();
    let mut checked = 0;
    for td in &out.touchdowns[..out.touchdowns.len() - 1] {
        let b = history.bodies.iter().find(|b| b.name == td.body).unwrap();
        let landed: Vec<usize> = (0..history.time_s.len())
            .filter(|&i| history.time_s[i] > td.time_s)
            .collect();
        assert!(landed.len() > 10, "{}: samples on the ground", td.body);
        let altitude_m = b.altitude_m[landed[0]];
        for &i in &landed {
            // a planet-fixed point: its altitude to the rounding of a 3.4e6 m radius
            assert!(
                (b.altitude_m[i] - altitude_m).abs() < 1e-6,
                "{} altitude {} then {}",
                td.body,
                altitude_m,
                b.altitude_m[i]
            );
            let [we, wn, wu] = sc.atmosphere.wind_enu(b.altitude_m[i]);
            let wind_mps = (we * we + wn * wn + wu * wu).sqrt();
            let air = sc.atmosphere.air(b.altitude_m[i]);
            let close = |got: f64, want: f64| (got - want).abs() <= 1e-9 * want.abs().max(1e-9);
            assert!(
                wind_mps > 0.1 && close(b.airspeed_mps[i], wind_mps),
                "{} airspeed {} against the wind's {wind_mps} m/s at {} s",
                td.body,
                b.airspeed_mps[i],
                history.time_s[i]
            );
            assert!(close(b.mach[i], wind_mps / air.speed_of_sound_mps));
            assert!(close(
                b.dynamic_pressure_pa[i],
                0.5 * air.density_kgpm3 * wind_mps * wind_mps
            ));
        }
        checked += 1;
    }
    assert!(checked >= 3, "bodies landed before the end: {checked}");
}
