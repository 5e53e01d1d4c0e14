//! The state vector's layout and the discrete state beside it.
//!
//! Continuous state. Every declared body owns [`BODY_SLOTS`] slots whether or not it flies yet:
//! centre-of-mass position and velocity (inertial), attitude quaternion (structural to inertial)
//! and body rates (structural axes). Bodies not flying have zero derivatives, so the layout
//! never changes. The integrator's error norm is taken over the flying bodies' components only
//! (`Simulation::refresh_live`, after every event), so the tolerance held does not depend on how
//! many bodies a scenario declares. Each massless node owns 3 slots holding its last placement
//! (not integrated: derivative zero, refreshed after every accepted step as a starting guess;
//! outside the error norm).
//!
//! Discrete state ([`DiscreteState`]): which parts each body carries, which lines are
//! connected, which are held taut, which events fired, inflation starts and switches, nodes
//! stowed in one body. It changes only at events.

use crate::integrator::{AbsoluteTolerances, Adaptive, KinematicBlock, Solver};
use crate::math::{Mat3, Vec3, set_vec3, vec3_at};
use crate::scenario::{AeroId, BodyId, BodyState, Dof, Endpoint, Part, PartId, Scenario};

/// State slots per body: position (3), velocity (3), attitude quaternion (4), rates (3).
pub(crate) const BODY_SLOTS: usize = 13;

/// First slot of body `body`.
pub(crate) fn body_offset(body: usize) -> usize {
    body * BODY_SLOTS
}

/// First slot of node `node` in a scenario of `body_count` bodies.
pub(crate) fn node_offset(body_count: usize, node: usize) -> usize {
    body_count * BODY_SLOTS + 3 * node
}

/// Position of node `node`, read from its slots.
pub(crate) fn node_slot(y: &[f64], body_count: usize, node: usize) -> Vec3 {
    vec3_at(y, node_offset(body_count, node))
}

/// Copies every node's slots from `from` into `to`. A state read off a step's continuous
/// extension holds the slots of the step's start (they are not integrated), while the
/// placement guess extrapolates from the last kept placement (`nodes_placed_at_s`): evaluating
/// such a state after the step was kept needs the kept slots, or the guess is off by the
/// step's whole drift (kilometres in entry).
pub(crate) fn copy_node_slots(from: &[f64], to: &mut [f64], body_count: usize) {
    let o = node_offset(body_count, 0);
    to[o..].copy_from_slice(&from[o..]);
}

/// Stores a node placement in its slots.
pub(crate) fn set_node_slot(y: &mut [f64], body_count: usize, node: usize, p: &Vec3) {
    set_vec3(y, node_offset(body_count, node), p);
}

/// Sets the solver's per-component tolerances from its method's `rtol` and `atol` (or the
/// tolerances by kind): positions absolute only, the other kinds relative too, node slots
/// absolute (they are not integrated).
pub(crate) fn set_tolerances(
    solver: &mut Solver,
    body_count: usize,
    atol_by_kind: Option<AbsoluteTolerances>,
) {
    let Some(&Adaptive { rtol, atol, .. }) = solver.method().adaptive() else {
        return;
    };
    let kinds = atol_by_kind.unwrap_or(AbsoluteTolerances::uniform(atol));
    for bi in 0..body_count {
        let o = body_offset(bi);
        // positions are planet-centred (~3.4e6 m): control them absolutely, or a relative
        // tolerance would allow centimetres of line-stretch error
        for (range, a, r) in [
            (0..3, kinds.position_m, 0.0),
            (3..6, kinds.velocity_mps, rtol),
            (6..10, kinds.attitude, rtol),
            (10..13, kinds.rate_radps, rtol),
        ] {
            for i in range {
                solver.atol[o + i] = a;
                solver.rtol[o + i] = r;
            }
        }
    }
    for i in body_count * BODY_SLOTS..solver.rtol.len() {
        solver.rtol[i] = 0.0;
    }
}

/// Each body's kinematic blocks: its position moves at its velocity and its quaternion turns at
/// its rates, whatever the forces (the Rosenbrock-W solve eliminates them).
pub(crate) fn kinematic_blocks(body_count: usize) -> impl Iterator<Item = KinematicBlock> {
    (0..body_count).flat_map(|bi| {
        let o = body_offset(bi);
        [
            KinematicBlock {
                rows: o..o + 3,
                driver: o + 3..o + 6,
            },
            KinematicBlock {
                rows: o + 6..o + 10,
                driver: o + 10..o + 13,
            },
        ]
    })
}

/// A landed body, held fixed to the rotating planet.
#[derive(Clone, Debug)]
pub(crate) struct Landed {
    pub position_fixed: Vec3,
    pub attitude_fixed: Mat3,
    /// Its air data, which do not change while it sits there (`sim::dynamics::landed_air`).
    pub air: LandedAir,
}

/// What an evaluation reads of a landed body's surroundings, found once when it lands: its
/// altitude, air and gravity are those of a point fixed to the planet. Vectors in planet-fixed
/// axes, turned into inertial ones at each evaluation.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LandedAir {
    pub altitude_m: f64,
    pub airspeed_mps: f64,
    pub mach: f64,
    pub dynamic_pressure_pa: f64,
    /// Local down.
    pub down_fixed: Vec3,
    /// Air-relative velocity: the wind's, reversed.
    pub v_air_fixed: Vec3,
    pub gravity_fixed_mps2: Vec3,
}

/// When a parachute's inflation started and how long it takes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct InflationStart {
    /// Line-stretch time (the `start_inflation` event), s.
    pub line_stretch_time_s: f64,
    /// Fill time from line stretch to full open, s.
    pub fill_time_s: f64,
}

impl InflationStart {
    /// Time the canopy is fully open, s.
    pub fn full_open_time_s(&self) -> f64 {
        self.line_stretch_time_s + self.fill_time_s
    }
}

/// What a body is now: whether it flies, what it carries, its mass properties and switches.
#[derive(Clone, Debug)]
pub(crate) struct BodyStatus {
    pub active: bool,
    pub landed: Option<Landed>,
    pub parts: Vec<PartId>,
    pub mass_kg: f64,
    /// Centre of mass, structural frame, m.
    pub cm_m: Vec3,
    /// Inertia about the centre of mass, structural axes, kg m^2.
    pub inertia: Mat3,
    pub inertia_inv: Mat3,
    pub inertia_diag: Vec3,
    pub aero: Option<AeroId>,
    pub inflation: Option<InflationStart>,
    pub controller_on: bool,
    /// The body's controller's commanded α and β as its axes in the wind frame
    /// ([`crate::control::body_axes_in_wind`]), found once.
    pub controller_axes_in_wind: Option<Mat3>,
    pub propulsion_on: bool,
    /// Bank held by the entry guidance (replaces the controller's bank schedule).
    pub bank_hold: Option<BankHold>,
}

/// What the entry guidance holds between its calls.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum BankHold {
    /// A fixed bank, rad.
    Fixed(f64),
    /// Range control: the reference vertical L/D at the navigated speed plus the held
    /// correction `du`, flown with the held sign (the reference profile is a stored function of
    /// speed, read continuously; only the correction is sampled).
    Reference { du: f64, sign: f64 },
}

impl BodyStatus {
    /// Created and not landed.
    pub fn flying(&self) -> bool {
        self.active && self.landed.is_none()
    }

    /// Recomputes mass, centre of mass and inertia from the parts carried now.
    pub fn set_mass_properties(&mut self, parts: &[Part], deployed: &[bool]) {
        let (mass_kg, cm_m, inertia) = mass_properties(parts, &self.parts, deployed);
        self.mass_kg = mass_kg;
        self.cm_m = cm_m;
        self.inertia = inertia;
        self.inertia_inv = inertia.try_inverse().unwrap_or(Mat3::identity());
        self.inertia_diag = inertia.diagonal();
    }
}

/// A line joined to a node, and which end of it the node is.
#[derive(Clone, Copy, Debug)]
pub(crate) struct NodeLine {
    pub line: usize,
    pub node_is_end_a: bool,
}

/// Everything that is constant during a step (changes only at events).
#[derive(Clone, Debug)]
pub(crate) struct DiscreteState {
    pub bodies: Vec<BodyStatus>,
    /// Which body carries each part now.
    pub owner: Vec<Option<BodyId>>,
    /// Whether each part has taken its deployed inertia.
    pub part_deployed: Vec<bool>,
    pub line_connected: Vec<bool>,
    /// Whether each line between two bodies' parts is held taut (`T = k e + c ė`) or slack
    /// (`T = 0`) until the next located crossing of its pull (`events::Watch::LineTaut`);
    /// `None` for a line with a node end, whose balance applies the clamped law.
    pub line_taut: Vec<Option<bool>>,
    /// Time each event fired, s.
    pub event_fired: Vec<Option<f64>>,
    /// Threshold of each event's trigger: the scenario's, or the one the guidance chose when
    /// the event was armed (the separation rule).
    pub event_threshold: Vec<f64>,
    /// Lines at each node.
    pub node_lines: Vec<Vec<NodeLine>>,
    /// When the node slots were last placed (the last accepted point), s: a placement starts
    /// from the slot moved on by its lines' far ends' mean velocity since then.
    pub nodes_placed_at_s: f64,
    /// Each node stowed in one body, placed once per discrete change ([`stowed_node`]).
    pub stowed_nodes: Vec<Option<StowedNode>>,
}

/// A node whose connected lines all end on one active body, all slack at their far ends'
/// centroid: it rides with that body, and since its far ends are fixed in the body so are the
/// centroid and the lines' extensions.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct StowedNode {
    /// The body.
    pub body: usize,
    /// The centroid's offset from the body's centre of mass, structural axes, m (zero for a
    /// 3-DOF body, whose line ends are at its centre of mass).
    pub arm_m: Vec3,
    /// Each line and its extension there (slack: at most 0), m.
    pub lines: Vec<(usize, f64)>,
}

/// Mass, centre of mass and inertia about it of a set of parts; `deployed[p]` (missing: false)
/// says a part has taken its deployed inertia.
pub(crate) fn mass_properties(
    parts: &[Part],
    ids: &[PartId],
    deployed: &[bool],
) -> (f64, Vec3, Mat3) {
    let m: f64 = ids.iter().map(|p| parts[p.0].mass_kg).sum();
    let cm = ids.iter().fold(Vec3::zeros(), |a, p| {
        a + parts[p.0].cm_m * parts[p.0].mass_kg
    }) / m;
    let mut i = Mat3::zeros();
    for p in ids {
        let pt = &parts[p.0];
        let d = pt.cm_m - cm;
        let own = match pt.deployed_inertia_kg_m2 {
            Some(i) if deployed.get(p.0).copied().unwrap_or(false) => i,
            _ => pt.inertia_kg_m2,
        };
        i += own
            + pt.mass_kg * (Mat3::identity() * d.norm_squared() - d * d.transpose());
    }
    (m, cm, i)
}

/// Centre-of-mass state implied by the structural-origin state and the centre of mass.
pub(crate) fn cm_state(s: &BodyState, cm: &Vec3) -> (Vec3, Vec3) {
    let rot = s.attitude.normalized().to_matrix();
    let arm = rot * cm;
    (
        s.position_m + arm,
        s.velocity_mps + (rot * s.rate_radps).cross(&arm),
    )
}

/// Renormalises every body's attitude quaternion in place.
pub(crate) fn normalize_quaternions(y: &mut [f64], body_count: usize) {
    for bi in 0..body_count {
        let o = body_offset(bi) + 6;
        let n =
            (y[o] * y[o] + y[o + 1] * y[o + 1] + y[o + 2] * y[o + 2] + y[o + 3] * y[o + 3]).sqrt();
        if n > 0.0 {
            for v in &mut y[o..o + 4] {
                *v /= n;
            }
        }
    }
}

/// The connected lines at node `ni`, each with its far end (the one not at the node).
pub(crate) fn far_ends<'a>(
    scenario: &'a Scenario,
    discrete: &'a DiscreteState,
    ni: usize,
) -> impl Iterator<Item = (usize, &'a Endpoint)> + 'a {
    discrete.node_lines[ni]
        .iter()
        .filter(|nl| discrete.line_connected[nl.line])
        .map(|nl| {
            let l = &scenario.lines[nl.line];
            (nl.line, if nl.node_is_end_a { &l.b } else { &l.a })
        })
}

/// Node `ni` as stowed in one body ([`StowedNode`]), if its connected lines with a far end on
/// an active body all end on one body and are all slack at the centroid of those ends.
pub(crate) fn stowed_node(
    scenario: &Scenario,
    discrete: &DiscreteState,
    ni: usize,
) -> Option<StowedNode> {
    let mut body = None;
    // far ends in the body's structural frame, and their lines
    let mut ends: Vec<(usize, Vec3)> = Vec::new();
    for (line, far) in far_ends(scenario, discrete, ni) {
        match far {
            Endpoint::Node(_) => return None,
            Endpoint::Part { part, point_m } => {
                let Some(b) = discrete.owner[part.0].map(|b| b.0) else {
                    continue;
                };
                let status = &discrete.bodies[b];
                if !status.active {
                    continue;
                }
                if body.is_some_and(|other| other != b) {
                    return None;
                }
                body = Some(b);
                let arm = if scenario.bodies[b].dof == Dof::Three {
                    Vec3::zeros()
                } else {
                    point_m - status.cm_m
                };
                ends.push((line, arm));
            }
        }
    }
    let body = body?;
    let (arm_m, lines) = slack_centroid(&scenario.lines, &ends)?;
    Some(StowedNode { body, arm_m, lines })
}

/// The centroid of the far ends `ends` (each a line and its end's position), with each line's
/// extension there, if every line is slack there (no further from its far end than its
/// unstretched length).
fn slack_centroid(
    lines: &[crate::scenario::LineSpec],
    ends: &[(usize, Vec3)],
) -> Option<(Vec3, Vec<(usize, f64)>)> {
    let centroid = ends.iter().map(|(_, p)| p).sum::<Vec3>() / ends.len() as f64;
    let extensions: Vec<(usize, f64)> = ends
        .iter()
        .map(|(line, p)| {
            (
                *line,
                (p - centroid).norm() - lines[*line].unstretched_length_m,
            )
        })
        .collect();
    extensions
        .iter()
        .all(|(_, e)| *e <= 0.0)
        .then_some((centroid, extensions))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::line::TensionLaw;
    use crate::scenario::{LineSpec, NodeId};

    fn line(length_m: f64) -> LineSpec {
        LineSpec {
            name: "l".into(),
            a: Endpoint::Node(NodeId(0)),
            b: Endpoint::Node(NodeId(0)),
            unstretched_length_m: length_m,
            law: TensionLaw::Linear {
                stiffness_n_per_m: 1000.0,
                damping_n_s_per_m: 10.0,
            },
            connected: true,
        }
    }

    fn end(line: usize, x: f64, y: f64) -> (usize, Vec3) {
        (line, Vec3::new(x, y, 0.0))
    }

    #[test]
    fn a_stowed_node_sits_at_its_ends_centroid_only_where_every_line_is_slack_there() {
        let lines = vec![line(2.0), line(2.0), line(1.0)];
        // ends 1.5 m either side of the centroid and one on it: every line slack there, by
        // 0.5, 0.5 and 1 m
        let ends = [end(0, -1.5, 0.0), end(1, 1.5, 0.0), end(2, 0.0, 0.0)];
        assert_eq!(
            slack_centroid(&lines, &ends),
            Some((Vec3::zeros(), vec![(0, -0.5), (1, -0.5), (2, -1.0)]))
        );
        // a 1 m line whose end is 2 m from the centroid would be taut: Newton's job
        let ends = [end(0, -1.0, 0.0), end(1, 1.0, 0.0), end(2, 0.0, 3.0)];
        assert_eq!(slack_centroid(&lines, &ends), None);
    }
}
