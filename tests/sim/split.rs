//! Case 8: composite split. An entry vehicle of three parts (lander, heatshield, backshell),
//! tumbling in zero gravity, loses its backshell with a push-off and later its heatshield with
//! none. References: mass and total linear and angular momentum are unchanged by the split and
//! by the internal push (tolerance 1e-12 relative); the pushed material points separate at the
//! commanded speed along the axis (1e-12 m/s); without a push every material point keeps its
//! velocity (1e-12 m/s).

use super::common::*;
use canopy_sim::*;

fn point_velocity(sim: &Simulation, b: BodyId, pt: &Vec3) -> Vec3 {
    let (_, v, q, w) = sim.body_state(b);
    let (_, cm, _) = sim.body_mass_properties(b);
    v + q.to_matrix() * w.cross(&(pt - cm))
}

fn scenario(split_heatshield: bool) -> (Scenario, [BodyId; 3], Vec3, Vec3) {
    let mut sc = flat_vacuum(0.0);
    let pl = sc.add_part(part(
        "lander",
        1500.0,
        Vec3::new(0.1, 0.0, 0.2),
        [1400.0, 1500.0, 1300.0],
    ));
    let ph = sc.add_part(part(
        "heatshield",
        385.0,
        Vec3::new(1.0, 0.05, 0.0),
        [900.0, 460.0, 460.0],
    ));
    let pb = sc.add_part(part(
        "backshell",
        350.0,
        Vec3::new(-0.8, 0.0, -0.1),
        [800.0, 500.0, 520.0],
    ));
    let ev = sc.add_body(body(
        "vehicle",
        vec![pl, ph, pb],
        Dof::Six,
        Some(state(
            [10.0, -4.0, 3.0],
            [120.0, 5.0, -30.0],
            [0.2, -0.4, 0.7],
        )),
    ));
    let hs = sc.add_body(body("heatshield", vec![ph], Dof::Six, None));
    let bs = sc.add_body(body("backshell", vec![pb], Dof::Six, None));
    let push_point = Vec3::new(-0.5, 0.3, 0.1);
    let axis = Vec3::new(-1.0, 0.2, 0.1).normalize();
    sc.add_event(EventSpec {
        name: "backshell_sep".into(),
        trigger: Trigger {
            quantity: Quantity::Time,
            direction: Direction::Rising,
            threshold: 1.0,
        },
        backup: None,
        armed_by: None,
        actions: vec![Action::Detach {
            from: ev,
            body: bs,
            push: Some(Push {
                point_m: Some(push_point),
                axis,
                speed_mps: 5.0,
            }),
        }],
    });
    sc.add_event(EventSpec {
        name: "heatshield_sep".into(),
        trigger: Trigger {
            quantity: Quantity::Time,
            direction: Direction::Rising,
            threshold: 2.0,
        },
        backup: None,
        armed_by: None,
        actions: if split_heatshield {
            vec![Action::Detach {
                from: ev,
                body: hs,
                push: None,
            }]
        } else {
            vec![Action::EndRun]
        },
    });
    sc.method = dopri(1e-12, 1e-12, 0.05);
    sc.limits.final_time_s = 3.0;
    (sc, [ev, hs, bs], push_point, axis)
}

#[test]
fn split_conserves_mass_and_momentum_and_push_gives_its_speed() {
    let (sc, [ev, hs, bs], push_point, axis) = scenario(true);
    let mut sim = Simulation::new(sc).unwrap();
    let m0 = sim.body_mass_properties(ev).0;
    let p0 = sim.linear_momentum();
    let h0 = sim.angular_momentum();
    let probe = Vec3::new(0.7, -0.2, 0.4);
    // the unsplit vehicle's material velocity at the probe point at t = 2 s
    let mut whole = Simulation::new(scenario(false).0).unwrap();
    run_until(&mut whole, f64::INFINITY);
    let whole_probe = point_velocity(&whole, ev, &probe);
    let mut seen = 0;
    loop {
        let stop = sim.advance().unwrap();
        if let StopReason::EventFound(name) = &stop {
            seen += 1;
            let mass: f64 = [ev, hs, bs]
                .iter()
                .filter(|b| sim.is_flying(**b))
                .map(|b| sim.body_mass_properties(*b).0)
                .sum();
            assert!(rel(mass, m0) < 1e-14, "mass {mass} vs {m0}");
            assert!(
                (sim.linear_momentum() - p0).norm() < 1e-12 * p0.norm(),
                "{name}: linear momentum changed"
            );
            assert!(
                (sim.angular_momentum() - h0).norm() < 1e-12 * h0.norm(),
                "{name}: angular momentum changed"
            );
            if name == "backshell_sep" {
                let rel_v =
                    point_velocity(&sim, bs, &push_point) - point_velocity(&sim, ev, &push_point);
                let (_, _, q, _) = sim.body_state(ev);
                let axis_i = q.to_matrix() * axis;
                assert!(
                    (rel_v - axis_i * 5.0).norm() < 1e-12,
                    "relative velocity {rel_v:?}"
                );
            } else {
                // no push: the heatshield and the lander carry on with the rigid motion
                let after = point_velocity(&sim, hs, &probe);
                let stay = point_velocity(&sim, ev, &probe);
                assert!(
                    (after - stay).norm() < 1e-12,
                    "pieces disagree on the rigid motion"
                );
                assert!(
                    (stay - whole_probe).norm() < 1e-9,
                    "split changed the motion: {stay:?} vs {whole_probe:?}"
                );
            }
        }
        if let StopReason::End(_) = stop {
            break;
        }
    }
    assert_eq!(seen, 2);
    assert!((sim.linear_momentum() - p0).norm() < 1e-12 * p0.norm());
    assert!((sim.angular_momentum() - h0).norm() < 1e-9 * h0.norm());
}
