//! Recontact: the closest approach of every separated pair, body-body and body-line, located
//! in continuous time.
//!
//! Which pairs: every two bodies, and every body with every deployed line (its two ends on
//! different bodies) not attached to it (directly, or through a node whose other lines are),
//! unless the scenario silences the pair (`observers.recontact`). A pair starts when both
//! members exist (the separation instant) and ends when both have landed, or one has and a line
//! joins them (a canopy settling over the body it lowered).
//!
//! The rule, with no free pass. While the shapes are closer than the arming distance the pair
//! is separating; it separates cleanly only while the distance between the shapes' cores grows
//! at every accepted point, and for at most the arming time:
//! - reaching the arming distance arms the pair as clean; from the first local maximum of its
//!   clearance on, every closest approach counts;
//! - cores that stop moving apart (a body flying through another, a line across a body), or
//!   the arming time running out, arm the pair at once, and the clearance counts from that
//!   moment, negative if the shapes still overlap.
//!
//! Cost: an armed pair whose clearance is well above its closest approach so far sleeps for
//! half the time it would need, at twice its bound on the clearance rate (plus 1 m/s), to come
//! back down to it (at most 5 s), so far-apart bodies cost almost nothing.
//!
//! Located: between two accepted points the clearance is a function of the interpolated state
//! (the integrator's dense output; node positions linear between their placements), searched
//! when a bound on how fast it can change says the step could hold a closer approach: eight
//! samples, then golden-section around the smallest.

use super::Simulation;
use super::line_topology::{joined_by_line, line_attached_to, line_deployed, tied_for_good};
use super::state::{DiscreteState, body_offset};
use crate::geometry::{Placed, Shape, clearance};
use crate::math::{Quat, Vec3};
use crate::output::{Clearance, ClearanceKind};
use crate::scenario::{Endpoint, Scenario};
use std::cell::RefCell;

/// How far the cores of a separating pair may come back together before it counts as closing
/// (a body flying through another), m: above the centimetres a node or a rotation moves a core.
const CLOSING_SLACK_M: f64 = 0.1;

/// The second member of a pair.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Other {
    Body(usize),
    Line(usize),
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    /// Not both present yet.
    Absent,
    /// Present, closer than the arming distance, cores moving apart; the farthest the cores
    /// have been so far, m.
    Separating { since_s: f64, farthest_m: f64 },
    /// Came clear by the arming distance; waiting for the clearance to stop growing.
    Opening,
    /// Every clearance counts.
    Armed,
}

/// The closest approach found so far.
#[derive(Clone, Copy, Debug)]
struct Closest {
    clearance_m: f64,
    time_s: f64,
    relative_speed_mps: f64,
}

/// One watched pair.
#[derive(Clone, Debug)]
pub(crate) struct PairWatch {
    body: usize,
    other: Other,
    phase: Phase,
    closest: Option<Closest>,
    /// The last sample and its time.
    last: Option<(f64, Sample)>,
    /// An armed pair far from its closest approach so far is not sampled before this, s.
    wake_s: f64,
    /// What the line topology says of the pair, which changes only with the discrete state
    /// ([`Simulation::refresh_pair_topology`]).
    topology: PairTopology,
}

/// The line-topology facts a pair is sampled by, kept between discrete changes: asking the
/// topology at every accepted step cost 4 % of an MSL run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct PairTopology {
    /// Both landed, or one landed with a line joining them ([`pair_over`]).
    over: bool,
    /// A body-line pair whose line has geometry to sample: connected, deployed and not
    /// attached to the body (always true for a body-body pair).
    line_sampled: bool,
}

/// A pair's geometry at one instant.
#[derive(Clone, Copy, Debug)]
struct Sample {
    clearance_m: f64,
    core_distance_m: f64,
    relative_speed_mps: f64,
    /// Rate at which the closest points move apart (negative: closing), from those points'
    /// velocities, m/s.
    separation_rate_mps: f64,
    /// Bound on how fast the clearance can change, m/s (sets how long a far pair sleeps).
    rate_bound_mps: f64,
    /// The part of that bound from the shapes' rotation, m/s.
    spin_mps: f64,
}

/// The bodies' and nodes' kinematics the geometry needs, at one instant.
struct Kinematics<'a> {
    t: f64,
    /// Centre-of-mass position and velocity, attitude, body rates.
    position: &'a dyn Fn(usize) -> (Vec3, Vec3, Quat, Vec3),
    /// Node position and velocity.
    node: &'a dyn Fn(usize) -> (Vec3, Vec3),
    /// Bodies already placed at this instant, by index (at an accepted point, where every
    /// pair is sampled: a body is in many pairs, and placing it once per pair cost 4 % of an
    /// MSL run).
    placed: Option<&'a RefCell<Vec<Option<PlacedBody>>>>,
}

/// A body's placed shape, centre of mass, centre-of-mass velocity, inertial rate and how fast
/// its farthest point can move relative to its centre of mass.
type PlacedBody = (Placed, Vec3, Vec3, Vec3, f64);

/// The pairs a scenario watches, in a fixed order: body pairs, then body-line pairs.
pub(crate) fn watched_pairs(scenario: &Scenario) -> Vec<PairWatch> {
    let spec = &scenario.observers.recontact;
    let silenced = |a: &str, b: &str| {
        spec.ignore
            .iter()
            .any(|(x, y)| (x == a && y == b) || (x == b && y == a))
    };
    let listed = |a: usize, b: usize| {
        scenario
            .observers
            .pairs
            .iter()
            .any(|(x, y)| (x.0 == a && y.0 == b) || (x.0 == b && y.0 == a))
    };
    let new = |body, other| PairWatch {
        body,
        other,
        phase: Phase::Absent,
        closest: None,
        last: None,
        wake_s: f64::NEG_INFINITY,
        topology: PairTopology::default(),
    };
    let mut pairs = Vec::new();
    for a in 0..scenario.bodies.len() {
        for b in a + 1..scenario.bodies.len() {
            let (na, nb) = (&scenario.bodies[a].name, &scenario.bodies[b].name);
            if listed(a, b) || (spec.all_pairs && !silenced(na, nb)) {
                pairs.push(new(a, Other::Body(b)));
            }
        }
    }
    if spec.all_pairs {
        for a in 0..scenario.bodies.len() {
            for (l, line) in scenario.lines.iter().enumerate() {
                if !silenced(&scenario.bodies[a].name, &line.name) && !tied_for_good(scenario, l, a)
                {
                    pairs.push(new(a, Other::Line(l)));
                }
            }
        }
    }
    pairs
}

/// Whether a pair is over: both members landed, or one landed with a line joining them (a
/// canopy settling over the body it lowered is not a recontact).
fn pair_over(scenario: &Scenario, discrete: &DiscreteState, pair: &PairWatch) -> bool {
    let landed = |b: usize| discrete.bodies[b].landed.is_some();
    match pair.other {
        Other::Body(o) => {
            (landed(pair.body) && landed(o))
                || ((landed(pair.body) || landed(o))
                    && joined_by_line(scenario, discrete, pair.body, o))
        }
        Other::Line(_) => false,
    }
}

/// The pairs a run of `scenario` reports, in the order of `RunOutput::clearances`: body,
/// other body or line, kind.
pub fn recontact_pairs(scenario: &Scenario) -> Vec<(String, String, ClearanceKind)> {
    watched_pairs(scenario)
        .iter()
        .map(|p| match p.other {
            Other::Body(o) => (
                scenario.bodies[p.body].name.clone(),
                scenario.bodies[o].name.clone(),
                ClearanceKind::BodyBody,
            ),
            Other::Line(l) => (
                scenario.bodies[p.body].name.clone(),
                scenario.lines[l].name.clone(),
                ClearanceKind::BodyLine,
            ),
        })
        .collect()
}

impl Simulation {
    /// The shape of body `b` placed at a state.
    /// Its placed shape, centre of mass, centre-of-mass velocity, inertial rate and how fast
    /// its farthest point can move relative to its centre of mass.
    fn placed_body(&self, b: usize, kin: &Kinematics) -> PlacedBody {
        let Some(memo) = kin.placed else {
            return self.place_body(b, kin);
        };
        if let Some(p) = memo.borrow()[b] {
            return p;
        }
        let p = self.place_body(b, kin);
        memo.borrow_mut()[b] = Some(p);
        p
    }

    /// [`Simulation::placed_body`] computed.
    fn place_body(&self, b: usize, kin: &Kinematics) -> PlacedBody {
        let spec = &self.scenario.bodies[b];
        let status = &self.discrete.bodies[b];
        let (cm_i, velocity, q, omega_b) = (kin.position)(b);
        let rotation = q.normalized().to_matrix();
        let shape = spec.shape.clone().unwrap_or(Shape::Sphere {
            center_m: None,
            radius_m: spec.bounding_radius_m,
        });
        let fraction = status.inflation.and_then(|start| {
            match status.aero.map(|a| &self.scenario.aero_models[a.0].1) {
                Some(crate::aero::AeroModel::Parachute(p)) => Some(
                    p.inflation
                        .fraction(kin.t - start.line_stretch_time_s, start.fill_time_s)
                        .max(1e-9),
                ),
                _ => None,
            }
        });
        let placed = shape.place(&cm_i, &status.cm_m, &rotation, fraction);
        let spin = omega_b.norm() * shape.reach_m(&status.cm_m);
        (placed, cm_i, velocity, rotation * omega_b, spin)
    }

    /// Position and velocity of a line end.
    fn line_end(&self, e: &Endpoint, kin: &Kinematics) -> Option<(Vec3, Vec3)> {
        match e {
            Endpoint::Node(n) => Some((kin.node)(n.0)),
            Endpoint::Part { part, point_m } => {
                let b = self.discrete.owner[part.0]?.0;
                if !self.discrete.bodies[b].active {
                    return None;
                }
                let (cm_i, v, q, omega_b) = (kin.position)(b);
                let rot = q.normalized().to_matrix();
                let arm = rot * (point_m - self.discrete.bodies[b].cm_m);
                Some((cm_i + arm, v + (rot * omega_b).cross(&arm)))
            }
        }
    }

    /// The pair's geometry, or none if a member is absent.
    fn pair_sample(&self, pair: &PairWatch, kin: &Kinematics) -> Option<Sample> {
        if !self.discrete.bodies[pair.body].active {
            return None;
        }
        let (a, cm_a, v_cm_a, omega_a, spin_a) = self.placed_body(pair.body, kin);
        // the other member: its shape, and the velocity of any of its points given the point
        enum Motion {
            Rigid(Vec3, Vec3, Vec3),
            Segment(Vec3, Vec3, Vec3, Vec3),
        }
        let (b, motion, spin_b) = match pair.other {
            Other::Body(o) => {
                if !self.discrete.bodies[o].active {
                    return None;
                }
                let (placed, cm, v, omega, spin) = self.placed_body(o, kin);
                (placed, Motion::Rigid(cm, v, omega), spin)
            }
            Other::Line(l) => {
                if !pair.topology.line_sampled {
                    return None;
                }
                let line = &self.scenario.lines[l];
                let (pa, v_a) = self.line_end(&line.a, kin)?;
                let (pb, v_b) = self.line_end(&line.b, kin)?;
                let placed = Placed {
                    core: crate::geometry::Core::Segment(pa, pb),
                    radius_m: 0.0,
                };
                // a point of the segment moves within |v_a - v_b| / 2 of the ends' mean
                (
                    placed,
                    Motion::Segment(pa, pb, v_a, v_b),
                    0.5 * (v_a - v_b).norm(),
                )
            }
        };
        let (c, pa, pb) = clearance(&a, &b);
        let va = v_cm_a + omega_a.cross(&(pa - cm_a));
        let vb = match motion {
            Motion::Rigid(cm, v, omega) => v + omega.cross(&(pb - cm)),
            Motion::Segment(s, e, v_s, v_e) => {
                let l2 = (e - s).norm_squared();
                let u = if l2 > 0.0 {
                    ((pb - s).dot(&(e - s)) / l2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                v_s * (1.0 - u) + v_e * u
            }
        };
        let relative = (va - vb).norm();
        let gap = pa - pb;
        let core_distance_m = gap.norm();
        // rate of the closest points' distance from their own velocities: exact to first order
        let separation_rate_mps = if core_distance_m > 0.0 {
            gap.dot(&(va - vb)) / core_distance_m
        } else {
            0.0
        };
        Some(Sample {
            clearance_m: c,
            core_distance_m,
            relative_speed_mps: relative,
            separation_rate_mps,
            rate_bound_mps: relative + spin_a + spin_b,
            spin_mps: spin_a + spin_b,
        })
    }

    /// Kinematics from the current evaluation and state; `placed` holds the bodies placed at
    /// this point so far (one slot per body).
    fn current_sample(
        &self,
        pair: &PairWatch,
        placed: &RefCell<Vec<Option<PlacedBody>>>,
    ) -> Option<Sample> {
        let position = |b: usize| {
            let body = &self.eval.bodies[b];
            let o = body_offset(b);
            let q = if self.discrete.bodies[b].landed.is_some() {
                Quat::from_matrix(&body.rotation)
            } else {
                Quat::from_slice(&self.y[o + 6..o + 10])
            };
            (body.position, body.velocity, q, body.omega_b)
        };
        let node = |n: usize| (self.eval.node_position[n], self.eval.node_velocity[n]);
        self.pair_sample(
            pair,
            &Kinematics {
                t: self.t,
                position: &position,
                node: &node,
                placed: Some(placed),
            },
        )
    }

    /// Kinematics at time `t` inside the last step, from its dense output.
    fn interpolated_sample(&self, pair: &PairWatch, t: f64, t0: f64, t1: f64) -> Option<Sample> {
        let dense = self.solver.dense();
        let planet = &self.scenario.planet;
        let position = |b: usize| {
            if let Some(l) = &self.discrete.bodies[b].landed {
                let f2i = planet.fixed_to_inertial(t);
                let r = f2i * l.position_fixed;
                return (
                    r,
                    planet.omega().cross(&r),
                    Quat::from_matrix(&(f2i * l.attitude_fixed)),
                    Vec3::zeros(),
                );
            }
            let o = body_offset(b);
            let at = |i: usize| {
                Vec3::new(
                    dense.component(o + i, t),
                    dense.component(o + i + 1, t),
                    dense.component(o + i + 2, t),
                )
            };
            let q = Quat {
                w: dense.component(o + 6, t),
                x: dense.component(o + 7, t),
                y: dense.component(o + 8, t),
                z: dense.component(o + 9, t),
            };
            (at(0), at(3), q, at(10))
        };
        let s = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
        let node = |n: usize| {
            let p = self.previous_node_position[n] * (1.0 - s) + self.eval.node_position[n] * s;
            (p, self.eval.node_velocity[n])
        };
        self.pair_sample(
            pair,
            &Kinematics {
                t,
                position: &position,
                node: &node,
                placed: None,
            },
        )
    }

    /// Closest approach of a pair inside the step `[t0, t1]`, searched on the dense output.
    fn locate_closest(&self, pair: &PairWatch, t0: f64, t1: f64) -> Option<(f64, Sample)> {
        const SAMPLES: usize = 8;
        let mut best: Option<(f64, Sample)> = None;
        let mut at = [0.0; SAMPLES + 1];
        let mut values = [f64::INFINITY; SAMPLES + 1];
        for (j, t) in at.iter_mut().enumerate() {
            *t = t0 + (t1 - t0) * j as f64 / SAMPLES as f64;
            if let Some(s) = self.interpolated_sample(pair, *t, t0, t1) {
                values[j] = s.clearance_m;
                if best.is_none_or(|(_, b)| s.clearance_m < b.clearance_m) {
                    best = Some((*t, s));
                }
            }
        }
        let (t_best, _) = best?;
        let j = at.iter().position(|t| *t == t_best).unwrap_or(0);
        let (mut lo, mut hi) = (at[j.saturating_sub(1)], at[(j + 1).min(SAMPLES)]);
        const INV_PHI: f64 = 0.618_033_988_749_894_8;
        let mut x1 = hi - INV_PHI * (hi - lo);
        let mut x2 = lo + INV_PHI * (hi - lo);
        let f = |sim: &Self, t: f64, best: &mut Option<(f64, Sample)>| {
            let s = sim.interpolated_sample(pair, t, t0, t1);
            if let Some(s) = s
                && best.is_none_or(|(_, b)| s.clearance_m < b.clearance_m)
            {
                *best = Some((t, s));
            }
            s.map_or(f64::INFINITY, |s| s.clearance_m)
        };
        let (mut f1, mut f2) = (f(self, x1, &mut best), f(self, x2, &mut best));
        // to 1e-7 of the step: at 200 m/s across a 2 s step, 40 µm in position, and far less
        // in clearance at its minimum
        // (and at most 80 iterations: a bracket below the resolution of t never shrinks)
        for _ in 0..80 {
            if hi - lo <= 1e-7 * (t1 - t0) {
                break;
            }
            if f1 <= f2 {
                hi = x2;
                x2 = x1;
                f2 = f1;
                x1 = hi - INV_PHI * (hi - lo);
                f1 = f(self, x1, &mut best);
            } else {
                lo = x1;
                x1 = x2;
                f1 = f2;
                x2 = lo + INV_PHI * (hi - lo);
                f2 = f(self, x2, &mut best);
            }
        }
        best
    }

    /// Updates every watched pair at the current point (after a step, or after an event's
    /// actions at the same instant).
    /// Recomputes every pair's [`PairTopology`] (after a discrete change: an event's actions,
    /// a touchdown).
    pub(super) fn refresh_pair_topology(&mut self) {
        let (scenario, discrete) = (&self.scenario, &self.discrete);
        for pair in &mut self.recontact {
            pair.topology = PairTopology {
                over: pair_over(scenario, discrete, pair),
                line_sampled: match pair.other {
                    Other::Body(_) => true,
                    Other::Line(l) => {
                        discrete.line_connected[l]
                            && line_deployed(scenario, discrete, l)
                            && !line_attached_to(scenario, discrete, l, pair.body)
                    }
                },
            };
        }
    }

    pub(super) fn observe_recontact(&mut self) {
        let t = self.t;
        let arming = &self.scenario.observers.recontact;
        let (arming_distance_m, arming_time_s) = (arming.arming_distance_m, arming.arming_time_s);
        let mut pairs = std::mem::take(&mut self.recontact);
        let placed = RefCell::new(vec![None; self.scenario.bodies.len()]);
        for pair in pairs.iter_mut() {
            if pair.topology.over || (pair.phase == Phase::Armed && t < pair.wake_s) {
                continue;
            }
            // a member gone (a line cut): the pair keeps what it had
            let Some(now) = self.current_sample(pair, &placed) else {
                continue;
            };
            // clear and opening: closing at either end of the step (or a smaller clearance) means
            // its first local maximum is behind it, at the latest at the step's start
            if pair.phase == Phase::Opening
                && let Some((t_prev, prev)) = pair.last
                && t > t_prev
                && (prev.separation_rate_mps < 0.0
                    || now.separation_rate_mps < 0.0
                    || now.clearance_m < prev.clearance_m)
            {
                pair.phase = Phase::Armed;
                offer(pair, t_prev, &prev);
            }
            // a closer approach inside the step just taken, if one can be
            if pair.phase == Phase::Armed
                && let Some((t_prev, prev)) = pair.last
                && t > t_prev
                && self.solver.dense().start_s() == t_prev
            {
                // how far below its lower end the clearance can dip: a rate of |r0| at the start
                // and |r1| at the end cannot take it deeper than (|r0| + |r1|) h / 2 unless the
                // motion turns hard inside the step; rotation can add its own rate
                let spin = now.spin_mps.max(prev.spin_mps);
                let reach =
                    (prev.separation_rate_mps.abs() + now.separation_rate_mps.abs() + 2.0 * spin)
                        * (t - t_prev);
                let best = pair.closest.map_or(f64::INFINITY, |c| c.clearance_m);
                // an interior minimum needs the closest points closing at the start and opening
                // at the end (their rates come from the points' own velocities); the
                // parabola with those end slopes dips r0^2 h / 2 (r1 - r0) below the start, and
                // a dip under 1 mm or 0.1 % of the clearance is not worth locating
                let (r0, r1) = (
                    prev.separation_rate_mps.min(0.0),
                    now.separation_rate_mps.max(0.0),
                );
                let dip = r0 * r0 * (t - t_prev) / (2.0 * (r1 - r0)).max(1e-12);
                let worth = 2.0 * dip > 1e-3_f64.max(1e-3 * best.abs().min(now.clearance_m.abs()));
                let turns = prev.separation_rate_mps <= 0.0 && now.separation_rate_mps >= 0.0;
                if turns
                    && worth
                    && prev.clearance_m.min(now.clearance_m) - reach < best
                    && let Some((tc, s)) = self.locate_closest(pair, t_prev, t)
                {
                    offer(pair, tc, &s);
                }
            }
            if pair.phase == Phase::Absent {
                pair.phase = Phase::Separating {
                    since_s: t,
                    farthest_m: now.core_distance_m,
                };
            }
            match pair.phase {
                Phase::Absent => {}
                Phase::Separating {
                    since_s,
                    farthest_m,
                } => {
                    if now.clearance_m >= arming_distance_m {
                        pair.phase = Phase::Opening;
                    } else if now.core_distance_m < farthest_m - CLOSING_SLACK_M
                        || t - since_s > arming_time_s
                    {
                        pair.phase = Phase::Armed;
                    } else {
                        pair.phase = Phase::Separating {
                            since_s,
                            farthest_m: farthest_m.max(now.core_distance_m),
                        };
                    }
                }
                Phase::Opening => {}
                Phase::Armed => {}
            }
            if pair.phase == Phase::Armed {
                offer(pair, t, &now);
                // asleep while it cannot close on its best: half the time its clearance would
                // take to fall that far at twice its rate bound (plus 1 m/s), at most 5 s
                let gap = now.clearance_m - pair.closest.map_or(now.clearance_m, |c| c.clearance_m);
                if gap > 0.0 {
                    pair.wake_s = t + (0.5 * gap / (2.0 * now.rate_bound_mps + 1.0)).min(5.0);
                }
            }
            pair.last = Some((t, now));
        }
        self.recontact = pairs;
        self.previous_node_position
            .clone_from(&self.eval.node_position);
    }

    /// The watched pairs' figures: the located closest approach once armed; a pair that came
    /// clear and never closed again reports its clearance at the end.
    pub(super) fn recontact_summary(&self) -> Vec<Clearance> {
        let name = |b: usize| self.scenario.bodies[b].name.clone();
        self.recontact
            .iter()
            .map(|p| {
                let (b, kind) = match p.other {
                    Other::Body(o) => (name(o), ClearanceKind::BodyBody),
                    Other::Line(l) => {
                        (self.scenario.lines[l].name.clone(), ClearanceKind::BodyLine)
                    }
                };
                let nan = f64::NAN;
                let (min_clearance_m, time_s, relative_speed_mps) =
                    match (p.closest, p.phase, p.last) {
                        (Some(c), _, _) => (c.clearance_m, c.time_s, c.relative_speed_mps),
                        (None, Phase::Opening, Some((t, last))) => {
                            (last.clearance_m, t, last.relative_speed_mps)
                        }
                        _ => (nan, nan, nan),
                    };
                Clearance {
                    a: name(p.body),
                    b,
                    kind,
                    min_clearance_m,
                    time_s,
                    relative_speed_mps,
                }
            })
            .collect()
    }
}

fn offer(pair: &mut PairWatch, t: f64, s: &Sample) {
    if pair.closest.is_none_or(|c| s.clearance_m < c.clearance_m) {
        pair.closest = Some(Closest {
            clearance_m: s.clearance_m,
            time_s: t,
            relative_speed_mps: s.relative_speed_mps,
        });
    }
}
