//! The initial state: every body's status and state slots, which body carries each part, the
//! lines hung on each node, and each node's first placement.

use super::SimError;
use super::state::{
    BodyStatus, DiscreteState, NodeLine, body_offset, cm_state, mass_properties, set_node_slot,
};
use crate::math::{Mat3, Quat, set_vec3, vec3_at};
use crate::scenario::{BodyId, Endpoint, Scenario, ScenarioError};

/// Every body's discrete status and initial slots in a state vector of length `n`, and which
/// body carries each part: bodies flying at the start carry theirs; the others are set up
/// empty, at rest, to be created by a detach.
pub(super) fn initial_bodies(
    scenario: &Scenario,
    n: usize,
) -> (Vec<BodyStatus>, Vec<Option<BodyId>>, Vec<f64>) {
    let body_count = scenario.bodies.len();
    let mut owner = vec![None; scenario.parts.len()];
    let mut bodies = Vec::with_capacity(body_count);
    let mut y = vec![0.0; n];
    for (bi, b) in scenario.bodies.iter().enumerate() {
        let (mass_kg, cm_m, inertia) = mass_properties(&scenario.parts, &b.parts, &[]);
        let active = b.initial.is_some();
        if active {
            for p in &b.parts {
                owner[p.0] = Some(BodyId(bi));
            }
        }
        bodies.push(BodyStatus {
            active,
            landed: None,
            parts: if active { b.parts.clone() } else { Vec::new() },
            mass_kg,
            cm_m,
            inertia,
            inertia_inv: inertia.try_inverse().unwrap_or(Mat3::identity()),
            inertia_diag: inertia.diagonal(),
            aero: b.aero,
            inflation: None,
            controller_on: b.controller.as_ref().is_some_and(|c| c.enabled),
            controller_axes_in_wind: b.controller.as_ref().map(|c| c.body_axes_in_wind()),
            propulsion_on: b.propulsion.as_ref().is_some_and(|p| p.enabled),
            bank_hold: None,
        });
        let o = body_offset(bi);
        match &b.initial {
            Some(s0) => {
                let (r, v) = cm_state(s0, &cm_m);
                set_vec3(&mut y, o, &r);
                set_vec3(&mut y, o + 3, &v);
                s0.attitude.normalized().write(&mut y[o + 6..o + 10]);
                set_vec3(&mut y, o + 10, &s0.rate_radps);
            }
            None => Quat::IDENTITY.write(&mut y[o + 6..o + 10]),
        }
    }
    (bodies, owner, y)
}

/// The lines hung on each node, and at which end.
pub(super) fn node_lines(scenario: &Scenario) -> Vec<Vec<NodeLine>> {
    let mut node_lines = vec![Vec::new(); scenario.nodes.len()];
    for (line, l) in scenario.lines.iter().enumerate() {
        if let Endpoint::Node(nd) = l.a {
            node_lines[nd.0].push(NodeLine {
                line,
                node_is_end_a: true,
            });
        }
        if let Endpoint::Node(nd) = l.b {
            node_lines[nd.0].push(NodeLine {
                line,
                node_is_end_a: false,
            });
        }
    }
    node_lines
}

/// Places every node at its point on the body carrying its part at the start; a node whose
/// part no flying body carries has nowhere to be.
pub(super) fn place_nodes(
    scenario: &Scenario,
    discrete: &DiscreteState,
    y: &mut [f64],
    body_count: usize,
) -> Result<(), SimError> {
    for (ni, nd) in scenario.nodes.iter().enumerate() {
        let Some(b) = discrete.owner[nd.initial_part.0] else {
            return Err(ScenarioError {
                path: format!("nodes.{}.initial_part", nd.name),
                message: "its part is not on a body flying at the start".into(),
            }
            .into());
        };
        let o = body_offset(b.0);
        let rot = Quat::from_slice(&y[o + 6..o + 10]).to_matrix();
        let p = vec3_at(y, o) + rot * (nd.initial_point_m - discrete.bodies[b.0].cm_m);
        set_node_slot(y, body_count, ni, &p);
    }
    Ok(())
}
