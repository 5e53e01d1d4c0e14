//! Case 2: torque-free rigid body. References: Euler's equations conserve the inertial angular
//! momentum and the rotational energy exactly (asymmetric body, tolerance 1e-9 relative over
//! 60 s); for a symmetric top (I1 = I2) the transverse rate turns in the body frame at
//! Ω = (I3 - I1)/I1 ω3 and the symmetry axis cones about the angular momentum at |H|/I1
//! (Goldstein, Classical Mechanics, §5.6); tolerance 1e-8 rad after 30 s.

use super::common::*;
use canopy_sim::*;

#[test]
fn asymmetric_body_conserves_momentum_and_energy() {
    let mut sc = flat_vacuum(0.0);
    let p = sc.add_part(part("box", 500.0, Vec3::zeros(), [100.0, 250.0, 300.0]));
    // near the unstable intermediate axis so the motion tumbles
    sc.add_body(body(
        "box",
        vec![p],
        Dof::Six,
        Some(state([0.0; 3], [0.0; 3], [0.05, 1.0, 0.08])),
    ));
    sc.method = dopri(1e-11, 1e-12, 0.1);
    sc.limits.final_time_s = 60.0;
    let mut sim = Simulation::new(sc).unwrap();
    let h0 = sim.angular_momentum();
    let e0 = sim.kinetic_energy();
    let mut min_wy = f64::INFINITY;
    while !matches!(sim.advance().unwrap(), StopReason::End(_)) {
        assert!(
            (sim.angular_momentum() - h0).norm() / h0.norm() < 1e-9,
            "H drift at {}",
            sim.time_s()
        );
        assert!(
            rel(sim.kinetic_energy(), e0) < 1e-9,
            "energy drift at {}",
            sim.time_s()
        );
        min_wy = min_wy.min(sim.body_state(BodyId(0)).3.y);
    }
    assert!(
        min_wy < 0.0,
        "the intermediate-axis spin should flip (tumble), min ω_y = {min_wy}"
    );
}

#[test]
fn symmetric_top_precesses_at_the_theoretical_rates() {
    let (i1, i3) = (200.0, 350.0);
    let (w_perp, w3) = (0.3, 2.0);
    let mut sc = flat_vacuum(0.0);
    let p = sc.add_part(part("top", 100.0, Vec3::zeros(), [i1, i1, i3]));
    sc.add_body(body(
        "top",
        vec![p],
        Dof::Six,
        Some(state([0.0; 3], [0.0; 3], [w_perp, 0.0, w3])),
    ));
    sc.method = dopri(1e-12, 1e-13, 0.05);
    let t_end = 30.0;
    sc.add_event(EventSpec {
        name: "stop".into(),
        trigger: Trigger {
            quantity: Quantity::Time,
            direction: Direction::Rising,
            threshold: t_end,
        },
        backup: None,
        armed_by: None,
        actions: vec![Action::EndRun],
    });
    let mut sim = Simulation::new(sc).unwrap();
    run_until(&mut sim, f64::INFINITY);
    let t = sim.time_s();
    let (_, _, q, w) = sim.body_state(BodyId(0));
    // body-frame precession of the transverse rate
    let omega_body = (i3 - i1) / i1 * w3;
    let phase = w.y.atan2(w.x);
    let expect = (omega_body * t).rem_euclid(2.0 * std::f64::consts::PI);
    let d = (phase.rem_euclid(2.0 * std::f64::consts::PI) - expect).abs();
    let d = d.min(2.0 * std::f64::consts::PI - d);
    assert!(d < 1e-8, "body-frame precession phase off by {d} rad");
    assert!((w.z - w3).abs() < 1e-10);
    // space-frame coning of the symmetry axis about H at |H|/I1
    let h = Vec3::new(i1 * w_perp, 0.0, i3 * w3);
    let h_hat = h.normalize();
    let axis0 = Vec3::z();
    let axis = q.to_matrix() * Vec3::z();
    let project = |a: &Vec3| (a - h_hat * a.dot(&h_hat)).normalize();
    let (p0, p1) = (project(&axis0), project(&axis));
    let angle = p0.cross(&p1).dot(&h_hat).atan2(p0.dot(&p1));
    let expect = (h.norm() / i1 * t + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
        - std::f64::consts::PI;
    let d = (angle - expect).abs();
    let d = d.min(2.0 * std::f64::consts::PI - d);
    assert!(d < 1e-8, "space-frame coning phase off by {d} rad");
    assert!(
        (axis.dot(&h_hat) - axis0.dot(&h_hat)).abs() < 1e-10,
        "nutation angle must stay constant"
    );
}
