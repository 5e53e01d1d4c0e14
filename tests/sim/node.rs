//! Massless confluence point. Reference: a massless swivel sits where the spring forces of its
//! taut lines balance, Σ k_i (d_i - L_i)⁺ û_i = 0, found here by an independent Newton solve on
//! the force (not the simulator's energy minimisation). The two must agree to 1e-6 m after 2 s
//! of motion, with all bridles taut and with one bridle slack. A swivel stowed in one body
//! (its lines slack, all ending on it) must ride at its far ends' centroid to 1e-9 m through a
//! change of the body's centre of mass.

use super::common::*;
use canopy_sim::line::TensionLaw;
use canopy_sim::*;

struct Spring {
    anchor: Vec3,
    l0: f64,
    k: f64,
}

/// Newton's method on the tension-only spring balance of a point.
fn static_balance(springs: &[Spring], mut p: Vec3) -> Vec3 {
    for _ in 0..100 {
        let mut f = Vec3::zeros();
        let mut j = Mat3::zeros();
        for s in springs {
            let d_vec = s.anchor - p;
            let d = d_vec.norm();
            let u = d_vec / d;
            if d > s.l0 {
                f += s.k * (d - s.l0) * u;
                // d(force)/dp for a spring pulling toward the anchor
                j -= s.k
                    * ((1.0 - s.l0 / d) * (Mat3::identity() - u * u.transpose())
                        + u * u.transpose());
            }
        }
        let dp = j.lu().solve(&(-f)).unwrap();
        p += dp;
        if dp.norm() < 1e-13 {
            break;
        }
    }
    p
}

fn swivel_case(bridle_l0: [f64; 3]) -> (Vec3, Vec3) {
    let mut sc = flat_vacuum(0.0);
    let heavy = [1e12, 1e12, 1e12];
    let pl = sc.add_part(part("lander", 1e12, Vec3::zeros(), heavy));
    let pc = sc.add_part(part("chute", 1e12, Vec3::zeros(), heavy));
    sc.add_body(body(
        "lander",
        vec![pl],
        Dof::Six,
        Some(state([0.0; 3], [0.0; 3], [0.0; 3])),
    ));
    sc.add_body(body(
        "chute",
        vec![pc],
        Dof::Six,
        Some(state([0.3, 0.0, 31.0], [1e-5, 0.0, 0.0], [0.0; 3])),
    ));
    let swivel = sc.add_node(NodeSpec {
        name: "swivel".into(),
        initial_part: pl,
        initial_point_m: Vec3::new(0.1, -0.05, 1.9),
    });
    let attach = [
        Vec3::new(1.5, 0.0, 0.0),
        Vec3::new(-0.75, 1.3, 0.0),
        Vec3::new(-0.75, -1.3, 0.0),
    ];
    let mut springs = Vec::new();
    for i in 0..3 {
        sc.add_line(LineSpec {
            name: format!("bridle_{i}"),
            a: Endpoint::Part {
                part: pl,
                point_m: attach[i],
            },
            b: Endpoint::Node(swivel),
            unstretched_length_m: bridle_l0[i],
            law: TensionLaw::Linear {
                stiffness_n_per_m: 47000.0,
                damping_n_s_per_m: 470.0,
            },
            connected: true,
        });
        springs.push(Spring {
            anchor: attach[i],
            l0: bridle_l0[i],
            k: 47000.0,
        });
    }
    sc.add_line(LineSpec {
        name: "riser".into(),
        a: Endpoint::Node(swivel),
        b: Endpoint::Part {
            part: pc,
            point_m: Vec3::zeros(),
        },
        unstretched_length_m: 28.5,
        law: TensionLaw::Linear {
            stiffness_n_per_m: 60000.0,
            damping_n_s_per_m: 600.0,
        },
        connected: true,
    });
    sc.method = dopri(1e-10, 1e-12, 0.01);
    sc.limits.final_time_s = 2.0;
    let mut sim = Simulation::new(sc).unwrap();
    run_until(&mut sim, f64::INFINITY);
    let chute_pos = sim.body_state(BodyId(1)).0;
    springs.push(Spring {
        anchor: chute_pos,
        l0: 28.5,
        k: 60000.0,
    });
    let node = sim.node_position(swivel);
    (node, static_balance(&springs, node))
}

#[test]
fn swivel_sits_at_the_static_force_balance() {
    let (node, balance) = swivel_case([2.0, 2.0, 2.0]);
    assert!(
        (node - balance).norm() < 1e-6,
        "node {node:?} vs balance {balance:?}"
    );
}

#[test]
fn swivel_balance_respects_a_slack_bridle() {
    // one long bridle stays slack: the balance is between the riser and the two short ones
    let (node, balance) = swivel_case([2.0, 2.0, 3.5]);
    assert!(
        (node - balance).norm() < 1e-6,
        "node {node:?} vs balance {balance:?}"
    );
    let slack = (node - Vec3::new(-0.75, -1.3, 0.0)).norm();
    assert!(slack < 3.5, "bridle 2 should be slack, distance {slack}");
}

/// A swivel whose three slack lines all end on one spinning body rides at their far ends'
/// centroid, fixed in that body; when the body sheds a part its centre of mass moves, and the
/// swivel must stay at the same structural point (the placement is found once per discrete
/// change, so a stale one would sit 0.9 m off: the shift of the centre of mass).
#[test]
fn a_stowed_swivel_rides_at_its_ends_centroid_through_a_change_of_centre_of_mass() {
    let mut sc = flat_vacuum(0.0);
    let base = sc.add_part(part("base", 100.0, Vec3::zeros(), [50.0, 50.0, 50.0]));
    let ballast = sc.add_part(part(
        "ballast",
        80.0,
        Vec3::new(0.0, 0.0, -2.0),
        [5.0, 5.0, 5.0],
    ));
    let vehicle = sc.add_body(body(
        "vehicle",
        vec![base, ballast],
        Dof::Six,
        Some(state([0.0; 3], [3.0, 0.0, 0.0], [0.1, 0.2, 0.3])),
    ));
    let dropped = sc.add_body(body("ballast", vec![ballast], Dof::Six, None));
    let swivel = sc.add_node(NodeSpec {
        name: "swivel".into(),
        initial_part: base,
        initial_point_m: Vec3::new(0.0, 0.0, 1.0),
    });
    let attach = [
        Vec3::new(1.5, 0.0, 0.5),
        Vec3::new(-0.75, 1.3, 0.5),
        Vec3::new(-0.75, -1.3, 0.5),
    ];
    for (i, a) in attach.iter().enumerate() {
        sc.add_line(LineSpec {
            name: format!("bridle_{i}"),
            a: Endpoint::Part {
                part: base,
                point_m: *a,
            },
            b: Endpoint::Node(swivel),
            unstretched_length_m: 5.0, // slack at the centroid, 1.5 m from each end
            law: TensionLaw::Linear {
                stiffness_n_per_m: 47000.0,
                damping_n_s_per_m: 470.0,
            },
            connected: true,
        });
    }
    sc.add_event(EventSpec {
        name: "shed".into(),
        trigger: Trigger {
            quantity: Quantity::Time,
            direction: Direction::Rising,
            threshold: 0.5,
        },
        backup: None,
        armed_by: None,
        actions: vec![Action::Detach {
            from: vehicle,
            body: dropped,
            push: None,
        }],
    });
    sc.method = dopri(1e-10, 1e-12, 0.05);
    sc.limits.final_time_s = 1.0;
    let centroid = attach.iter().sum::<Vec3>() / 3.0;
    let check = |sim: &Simulation, when: &str| {
        let (position, _, q, _) = sim.body_state(vehicle);
        let (_, cm, _) = sim.body_mass_properties(vehicle);
        let expected = position + q.normalized().to_matrix() * (centroid - cm);
        let off = (sim.node_position(swivel) - expected).norm();
        assert!(off < 1e-9, "{when}: swivel {off} m from the centroid");
        cm
    };
    let mut sim = Simulation::new(sc).unwrap();
    let cm_before = check(&sim, "at the start");
    run_until(&mut sim, 0.5);
    let cm_after = check(&sim, "at the shedding");
    assert!(
        (cm_before - cm_after).norm() > 0.8,
        "the centre of mass moved {} m",
        (cm_before - cm_after).norm()
    );
    run_until(&mut sim, f64::INFINITY);
    check(&sim, "at the end");
}
