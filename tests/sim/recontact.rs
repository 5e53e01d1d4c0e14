//! Case 12: recontact. References are hand-computed geometry in zero gravity and vacuum, where
//! bodies move on straight lines:
//! - fly-by: two points crossing at 200 m/s relative with a 2 m miss, halfway through a 2 s
//!   step; the located closest approach is 2 m to 1 mm for every step size, at t = 1 s;
//! - body-line: a sphere of 0.2 m crossing a line 1 m off it: 0.8 m;
//! - fly-through: a body that separates into its parent's centre counts (negative clearance);
//! - clean push-off: the same separation pushed the other way does not (positive clearance);
//! - a point drifting away from another at 5 m/s and snatched back past it at 65 m/s by a line
//!   to a heavy body: its pass 1 m off is caught (a sleep timed from the 5 m/s it was opening
//!   at would miss it);
//! - every body pair and every deployed body-line pair is watched without being listed;
//! - a sphere dropped from 30 m onto another that landed 1 s earlier: once the first has
//!   landed the pair is over if neither is the vehicle (the first body), and counts (minus
//!   the two radii, cores touching) if the one below is the vehicle.

use super::common::*;
use canopy_sim::*;

fn point_sphere(radius_m: f64) -> Option<Shape> {
    Some(Shape::Sphere {
        center_m: None,
        radius_m,
    })
}

/// Two 3-DOF points, crossing at 200 m/s relative with `miss_m` at t = 1 s.
fn fly_by(method: Method, miss_m: f64) -> RunOutput {
    let mut sc = flat_vacuum(0.0);
    sc.method = method;
    sc.limits.final_time_s = 4.0;
    for (name, x, y, vx) in [("a", -100.0, 0.0, 100.0), ("b", 100.0, miss_m, -100.0)] {
        let p = sc.add_part(part(name, 10.0, Vec3::zeros(), [1.0, 1.0, 1.0]));
        let mut b = body(
            name,
            vec![p],
            Dof::Three,
            Some(state([x, y, 0.0], [vx, 0.0, 0.0], [0.0; 3])),
        );
        b.shape = point_sphere(0.0);
        sc.add_body(b);
    }
    Simulation::new(sc).unwrap().run().unwrap()
}

#[test]
fn a_fly_by_between_two_steps_is_located_to_a_millimetre_for_every_step_size() {
    for method in [
        Method::Rk4 { step_s: 2.0 },
        Method::Rk4 { step_s: 0.7 },
        Method::Rk4 { step_s: 0.13 },
        dopri(1e-8, 1e-6, 2.0),
    ] {
        let out = fly_by(method, 2.0);
        assert_eq!(out.clearances.len(), 1);
        let c = &out.clearances[0];
        assert_eq!(
            (c.a.as_str(), c.b.as_str(), c.kind),
            ("a", "b", ClearanceKind::BodyBody)
        );
        assert!(
            (c.min_clearance_m - 2.0).abs() < 1e-3,
            "{method:?}: {} m",
            c.min_clearance_m
        );
        assert!(
            (c.time_s - 1.0).abs() < 1e-5,
            "{method:?}: at {} s",
            c.time_s
        );
        assert!((c.relative_speed_mps - 200.0).abs() < 1e-6, "{method:?}");
    }
}

#[test]
fn a_sphere_crossing_a_line_is_a_body_line_recontact_pair() {
    let mut sc = flat_vacuum(0.0);
    sc.method = Method::Rk4 { step_s: 2.0 };
    sc.limits.final_time_s = 2.0;
    let mut ids = Vec::new();
    for (name, r, v) in [
        ("anchor", [0.0, 0.0, 0.0], [0.0; 3]),
        ("float", [10.0, 0.0, 0.0], [0.0; 3]),
        ("dart", [5.0, 1.0, -50.0], [0.0, 0.0, 100.0]),
    ] {
        let p = sc.add_part(part(name, 10.0, Vec3::zeros(), [1.0, 1.0, 1.0]));
        let mut b = body(name, vec![p], Dof::Three, Some(state(r, v, [0.0; 3])));
        b.shape = point_sphere(if name == "dart" { 0.2 } else { 0.0 });
        sc.add_body(b);
        ids.push(p);
    }
    sc.add_line(LineSpec {
        name: "tether".into(),
        a: Endpoint::Part {
            part: ids[0],
            point_m: Vec3::zeros(),
        },
        b: Endpoint::Part {
            part: ids[1],
            point_m: Vec3::zeros(),
        },
        unstretched_length_m: 12.0, // slack: no force, a straight segment between its ends
        law: canopy_sim::line::TensionLaw::Linear {
            stiffness_n_per_m: 1e3,
            damping_n_s_per_m: 0.0,
        },
        connected: true,
    });
    let out = Simulation::new(sc).unwrap().run().unwrap();
    let names: Vec<(&str, &str)> = out
        .clearances
        .iter()
        .map(|c| (c.a.as_str(), c.b.as_str()))
        .collect();
    // every body pair, and the line against the one body it is not tied to
    assert_eq!(
        names,
        [
            ("anchor", "float"),
            ("anchor", "dart"),
            ("float", "dart"),
            ("dart", "tether")
        ]
    );
    let line = &out.clearances[3];
    assert_eq!(line.kind, ClearanceKind::BodyLine);
    assert!(
        (line.min_clearance_m - 0.8).abs() < 1e-3,
        "{} m",
        line.min_clearance_m
    );
    assert!((line.time_s - 0.5).abs() < 1e-5, "{} s", line.time_s);
    let ends = &out.clearances[1];
    assert!(
        (ends.min_clearance_m - (26f64.sqrt() - 0.2)).abs() < 1e-3,
        "{}",
        ends.min_clearance_m
    );
}

/// A 2 m sphere that releases a 0.5 m sphere from 1.5 m off its centre at 5 m/s, toward the
/// centre (`inward`) or away from it.
fn separation(inward: bool) -> Clearance {
    let mut sc = flat_vacuum(0.0);
    sc.limits.final_time_s = 3.0;
    let big = sc.add_part(part("big", 100.0, Vec3::zeros(), [10.0, 10.0, 10.0]));
    let small = sc.add_part(part(
        "small",
        10.0,
        Vec3::new(1.5, 0.0, 0.0),
        [1.0, 1.0, 1.0],
    ));
    let mut parent = body(
        "parent",
        vec![big, small],
        Dof::Six,
        Some(state([0.0; 3], [0.0; 3], [0.0; 3])),
    );
    parent.shape = Some(Shape::Sphere {
        center_m: Some(Vec3::zeros()),
        radius_m: 2.0,
    });
    let parent = sc.add_body(parent);
    let mut child = body("child", vec![small], Dof::Six, None);
    child.shape = point_sphere(0.5);
    let child = sc.add_body(child);
    sc.add_event(EventSpec {
        name: "release".into(),
        trigger: Trigger {
            quantity: Quantity::Time,
            direction: Direction::Rising,
            threshold: 0.1,
        },
        backup: None,
        armed_by: None,
        actions: vec![Action::Detach {
            from: parent,
            body: child,
            push: Some(Push {
                point_m: None,
                axis: Vec3::new(if inward { -1.0 } else { 1.0 }, 0.0, 0.0),
                speed_mps: 5.0,
            }),
        }],
    });
    let out = Simulation::new(sc).unwrap().run().unwrap();
    assert_eq!(out.clearances.len(), 1);
    out.clearances[0].clone()
}

#[test]
fn a_body_flying_through_its_parent_after_separation_counts_as_recontact() {
    let c = separation(true);
    // the centres pass within a few centimetres: clearance about -(2 + 0.5)
    assert!(
        c.min_clearance_m < -2.4 && c.min_clearance_m > -2.5 - 1e-6,
        "{} m",
        c.min_clearance_m
    );
}

#[test]
fn a_clean_push_off_from_an_overlapped_start_is_not_a_recontact() {
    let c = separation(false);
    // it starts 1 m inside (1.5 - 2.5) and opens at about 5.5 m/s (push shared by the masses):
    // never closes again, so it reports its clearance at the end, well clear
    assert!(c.min_clearance_m > 5.0, "{} m", c.min_clearance_m);
}

/// A point `b` 3.16 m from a point `t` drifts away from it at 5 m/s (armed at once: arming time
/// 1 µs, arming distance 100 m); a 150 m line to a heavy body moving the other way at 30 m/s goes
/// taut at 3.9 s and snatches `b` back at 65 m/s, past `t` at 1 m (every motion is along x at
/// y = 1 m, so the pass is exactly 1 m off).
#[test]
fn a_pass_after_a_snatch_is_not_slept_through() {
    let mut sc = flat_vacuum(0.0);
    sc.method = dopri(1e-7, 1e-6, 2.0);
    sc.limits.final_time_s = 4.6;
    sc.observers.recontact.arming_distance_m = 100.0;
    sc.observers.recontact.arming_time_s = 1e-6;
    let mut ids = Vec::new();
    for (name, mass_kg, r, v) in [
        ("t", 10.0, [0.0, 0.0, 0.0], [0.0; 3]),
        ("b", 10.0, [3.0, 1.0, 0.0], [5.0, 0.0, 0.0]),
        ("tug", 1e6, [-10.0, 1.0, 0.0], [-30.0, 0.0, 0.0]),
    ] {
        let p = sc.add_part(part(name, mass_kg, Vec3::zeros(), [1.0, 1.0, 1.0]));
        let mut body = body(name, vec![p], Dof::Three, Some(state(r, v, [0.0; 3])));
        body.shape = point_sphere(0.0);
        sc.add_body(body);
        ids.push(p);
    }
    sc.add_line(LineSpec {
        name: "tow".into(),
        a: Endpoint::Part {
            part: ids[2],
            point_m: Vec3::zeros(),
        },
        b: Endpoint::Part {
            part: ids[1],
            point_m: Vec3::zeros(),
        },
        unstretched_length_m: 150.0,
        law: canopy_sim::line::TensionLaw::Linear {
            stiffness_n_per_m: 1e4,
            damping_n_s_per_m: 0.0,
        },
        connected: true,
    });
    let out = Simulation::new(sc).unwrap().run().unwrap();
    let c = out
        .clearances
        .iter()
        .find(|c| (c.a.as_str(), c.b.as_str()) == ("t", "b"))
        .unwrap();
    assert!(
        (c.min_clearance_m - 1.0).abs() < 1e-3,
        "{} m at {} s",
        c.min_clearance_m,
        c.time_s
    );
    // back past it after the snatch (taut at 3.91 s, 22.6 m out), at the elastic rebound's
    // 65 m/s
    assert!(c.time_s > 3.9 && c.time_s < 4.6, "{} s", c.time_s);
    assert!(
        (c.relative_speed_mps - 65.0).abs() < 0.5,
        "{} m/s",
        c.relative_speed_mps
    );
}

/// Two spheres of 1 m dropped onto the same spot on a flat planet: `low` from 2 m, `high` from
/// 30 m (falling 0.05 s apart would keep them 28 m apart in the air), with a third far-off
/// body first or not. Returns the low / high pair's clearance.
fn drop_onto(vehicle_first: bool) -> f64 {
    let mut p = canopy_sim::planet::Planet::flat(3.71);
    p.ground_altitude_m = 0.0;
    let mut sc = Scenario::new("drop", p, vacuum());
    sc.limits.final_time_s = 10.0;
    let far = ("far", [5000.0, 0.0, 1000.0]);
    let low = ("low", [0.0, 0.0, 2.0]);
    let high = ("high", [0.0, 0.0, 30.0]);
    let order = if vehicle_first {
        [low, high, far]
    } else {
        [far, low, high]
    };
    for (name, r) in order {
        let pt = sc.add_part(part(name, 10.0, Vec3::zeros(), [1.0, 1.0, 1.0]));
        let mut b = body(name, vec![pt], Dof::Three, Some(state(r, [0.0; 3], [0.0; 3])));
        b.shape = point_sphere(1.0);
        sc.add_body(b);
    }
    let out = Simulation::new(sc).unwrap().run().unwrap();
    out.clearances
        .iter()
        .find(|c| (c.a == "low" && c.b == "high") || (c.a == "high" && c.b == "low"))
        .unwrap()
        .min_clearance_m
}

#[test]
fn hardware_falling_on_landed_hardware_counts_only_on_the_vehicle() {
    // the vehicle (first body) below: the falling sphere comes to rest on its spot, cores
    // together, so the clearance is minus both radii
    let on_vehicle = drop_onto(true);
    assert!((on_vehicle + 2.0).abs() < 1e-6, "{on_vehicle}");
    // two discarded bodies: the pair ends when the lower one lands, 26 m apart or more
    let debris = drop_onto(false);
    assert!(debris.is_nan() || debris > 25.0, "{debris}");
}
