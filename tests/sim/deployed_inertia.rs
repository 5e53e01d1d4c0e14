//! Case 8: a part taking its deployed inertia (a packed canopy laid out on its lines at line
//! stretch). Reference: with no external moment (vacuum, zero gravity) the body's angular
//! momentum is constant, so across the change `I_packed w_before = I_deployed w_after`, and the
//! rate about each principal axis drops by the ratio of the inertias. Tolerance 1e-12 relative
//! (a few roundings of one 3x3 product and its inverse).

use super::common::*;
use canopy_sim::*;

fn spinning_canopy(deployed: [f64; 3]) -> Scenario {
    let mut sc = flat_vacuum(0.0);
    let mut p = part("canopy", 45.0, Vec3::zeros(), [0.8, 1.5, 1.5]);
    p.deployed_inertia_kg_m2 = Some(Mat3::from_diagonal(&Vec3::from(deployed)));
    let pc = sc.add_part(p);
    sc.add_body(body(
        "canopy",
        vec![pc],
        Dof::Six,
        Some(state([0.0; 3], [0.0; 3], [0.0, 0.3, 0.0])),
    ));
    sc.add_event(EventSpec {
        name: "line_stretch".into(),
        trigger: Trigger {
            quantity: Quantity::Time,
            direction: Direction::Rising,
            threshold: 1.0,
        },
        backup: None,
        armed_by: None,
        actions: vec![Action::DeployInertia(pc)],
    });
    sc.method = dopri(1e-10, 1e-12, 0.1);
    sc.limits.final_time_s = 2.0;
    sc
}

#[test]
fn deployed_inertia_keeps_angular_momentum_and_slows_the_turn() {
    let deployed = [1920.0, 1200.0, 1200.0];
    let mut sim = Simulation::new(spinning_canopy(deployed)).unwrap();
    run_until(&mut sim, 0.5);
    let h0 = sim.angular_momentum();
    let (_, _, _, w0) = sim.body_state(BodyId(0));
    run_until(&mut sim, 1.5);
    let h1 = sim.angular_momentum();
    let (_, _, _, w1) = sim.body_state(BodyId(0));
    assert!((h1 - h0).norm() <= 1e-12 * h0.norm(), "H {h0:?} -> {h1:?}");
    assert!(rel(w1.y, w0.y * 1.5 / 1200.0) < 1e-12, "pitch rate {} -> {}", w0.y, w1.y);
    let (_, _, inertia) = sim.body_mass_properties(BodyId(0));
    assert_eq!(inertia[(1, 1)], 1200.0, "the body carries the deployed inertia");
}
