//! Case 1: vacuum two-body orbit. Reference: Kepler's equation (Vallado, Fundamentals of
//! Astrodynamics, alg. 2) for an ellipse with periapsis 3600 km and apoapsis 5000 km about a
//! point mass with Mars' GM (J2 off). Tolerances: energy and angular momentum to 1e-9 relative,
//! position to 2 m (5e-7 of the radius) after 0.37 and 1.0 periods.

use super::common::*;
use canopy_sim::planet::{Ellipsoid, Planet, PlanetShape};
use canopy_sim::*;

const MU: f64 = 4.282837e13;
const RP: f64 = 3.6e6;
const RA: f64 = 5.0e6;

fn kepler_position(t: f64) -> Vec3 {
    let a = 0.5 * (RP + RA);
    let e = (RA - RP) / (RA + RP);
    let n = (MU / a.powi(3)).sqrt();
    let m = n * t;
    let mut ea = m;
    for _ in 0..50 {
        ea -= (ea - e * ea.sin() - m) / (1.0 - e * ea.cos());
    }
    Vec3::new(a * (ea.cos() - e), a * (1.0 - e * e).sqrt() * ea.sin(), 0.0)
}

fn orbit_scenario(method: Method) -> (Scenario, f64) {
    let shape = PlanetShape::Ellipsoid(Ellipsoid {
        j2: 0.0,
        rotation_rate_radps: 0.0,
        ..Ellipsoid::mars()
    });
    let mut sc = Scenario::new(
        "orbit",
        Planet {
            shape,
            ground_altitude_m: 0.0,
        },
        vacuum(),
    );
    let a = 0.5 * (RP + RA);
    let vp = (MU * (2.0 / RP - 1.0 / a)).sqrt();
    let p = sc.add_part(part("sat", 1000.0, Vec3::zeros(), [1.0, 1.0, 1.0]));
    sc.add_body(body(
        "sat",
        vec![p],
        Dof::Three,
        Some(state([RP, 0.0, 0.0], [0.0, vp, 0.0], [0.0; 3])),
    ));
    sc.method = method;
    let period = 2.0 * std::f64::consts::PI * (a.powi(3) / MU).sqrt();
    sc.limits.final_time_s = 2.0 * period;
    (sc, period)
}

/// Global position error after `frac` periods.
pub fn orbit_error(method: Method, frac: f64) -> f64 {
    let (mut sc, period) = orbit_scenario(method);
    // land exactly on the sample time with a Time event so the comparison is not interpolated
    sc.add_event(EventSpec {
        name: "stop".into(),
        trigger: Trigger {
            quantity: Quantity::Time,
            direction: Direction::Rising,
            threshold: frac * period,
        },
        backup: None,
        armed_by: None,
        actions: vec![Action::EndRun],
    });
    let mut sim = Simulation::new(sc).unwrap();
    run_until(&mut sim, f64::INFINITY);
    let (r, _, _, _) = sim.body_state(BodyId(0));
    (r - kepler_position(sim.time_s())).norm()
}

#[test]
fn energy_and_angular_momentum_are_conserved_and_position_matches_kepler() {
    let (sc, period) = orbit_scenario(dopri(1e-11, 1e-6, 60.0));
    let mut sim = Simulation::new(sc).unwrap();
    let energy = |sim: &Simulation| {
        let (r, v, _, _) = sim.body_state(BodyId(0));
        0.5 * v.norm_squared() - MU / r.norm()
    };
    let e0 = energy(&sim);
    let h0 = sim.angular_momentum();
    while sim.time_s() < period {
        sim.advance().unwrap();
        assert!(
            rel(energy(&sim), e0) < 1e-9,
            "energy drift at t={}",
            sim.time_s()
        );
        assert!((sim.angular_momentum() - h0).norm() / h0.norm() < 1e-9);
    }
    for frac in [0.37, 1.0] {
        let err = orbit_error(dopri(1e-11, 1e-6, 60.0), frac);
        assert!(err < 2.0, "position error {err} m after {frac} periods");
    }
}
