//! Recontact: the closest approach of every separated pair, body-body and body-line, located
//! in continuous time.
//!
//! Which pairs: every two bodies, and every body with every deployed line (its two ends on
//! different bodies) not attached to it (directly, or through a node whose other lines are),
//! unless the scenario silences the pair (`observers.recontact`). A pair starts when both
//! members exist (the separation instant) and ends when both have landed, or one has and a line
//! joins them (a canopy settling over the body it lowered), or one has and neither is the
//! vehicle, the first body (hardware falling on discarded hardware on the ground).
//!
//! The rule, with no free pass. While the shapes are closer than the arming distance the pair
//! is separating; it separates cleanly only while the distance between the shapes' cores grows
//! at every accepted point, and for at most the arming time:
//! - reaching the arming distance arms the pair as clean; from the first local maximum of its
//!   clearance on, every closest approach counts. The maximum is behind it once the clearance
//!   has fallen 1 mm below the largest since the last discrete change, or once a step that
//!   began closing holds a dip of over 1 mm (the cubic through its ends' values and rates);
//! - cores that stop moving apart (a body flying through another, a line across a body), or
//!   the arming time running out, arm the pair at once, and the clearance counts from that
//!   moment, negative if the shapes still overlap.
//!
//! Cost: an armed pair whose clearance is above its closest approach so far sleeps until its
//! members have travelled far enough, together, to have closed that gap less one step's travel
//! ([`travel`]); so far-apart bodies cost almost nothing. The travel is exact at accepted
//! points, however hard the members accelerate; inside a step the margin of one more step's
//! travel covers motion that strays from its chords by less than that. A woken pair's last
//! step is searched from the step's start, and every discrete change wakes every pair.
//!
//! Located: between two accepted points the clearance is a function of the interpolated state
//! (the integrator's dense output; node positions linear between their placements), searched
//! when a bound on how fast it can change says the step could hold a closer approach: eight
//! samples, then golden-section around the smallest. A node moves at its chord's velocity here,
//! so that closing rates are those of the geometry searched: its damped-balance velocity is not
//! the rate of its placement (see `node`), and it jumps when one of its lines goes slack or
//! taut, which made rates of 52 and 2 m/s alternate on a clearance growing at 2 m/s.

mod sample;
mod travel;

pub(crate) use sample::{LineEnds, PlacedBody};
pub(crate) use travel::Travel;

use super::Simulation;
use super::line_topology::{joined_by_line, line_attached_to, line_deployed, tied_for_good};
use super::state::DiscreteState;
use crate::math::hermite_dip;
use crate::output::{Clearance, ClearanceKind};
use crate::scenario::{Endpoint, Scenario};
use sample::Sample;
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
    /// Came clear by the arming distance; waiting for the clearance to stop growing. The
    /// largest clearance so far, m.
    Opening { peak_m: f64 },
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
    /// An armed pair far from its closest approach so far, and what it fell asleep on.
    asleep: Option<Asleep>,
    /// What the line topology says of the pair, which changes only with the discrete state
    /// ([`Simulation::refresh_pair_topology`]).
    topology: PairTopology,
}

/// What a sleeping pair wakes on.
#[derive(Clone, Copy, Debug)]
struct Asleep {
    /// Its clearance when it fell asleep, m.
    clearance_m: f64,
    /// Its members' summed planet-fixed travel then, m ([`travel::Travel`]).
    travel_m: f64,
}

/// The line-topology facts a pair is sampled by, kept between discrete changes: asking the
/// topology at every accepted step would cost 4 % of an MSL run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct PairTopology {
    /// Both landed, or one landed with a line joining them ([`pair_over`]).
    over: bool,
    /// Whether there is a pair to sample: both bodies created, or the body created and a line
    /// with geometry (connected, deployed and not attached to the body). The others are
    /// skipped before any work: before the separations they are three in four of an MSL
    /// nominal's pair samples.
    sampled: bool,
}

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
        asleep: None,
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
/// canopy settling over the body it lowered is not a recontact), or one landed and neither is
/// the vehicle, the first body (discarded hardware coming down on discarded hardware lying on
/// the ground is not a recontact of the flight; anything coming down on the landed vehicle is).
fn pair_over(scenario: &Scenario, discrete: &DiscreteState, pair: &PairWatch) -> bool {
    let landed = |b: usize| discrete.bodies[b].landed.is_some();
    match pair.other {
        Other::Body(o) => {
            let one_landed = landed(pair.body) || landed(o);
            (landed(pair.body) && landed(o))
                || (one_landed && joined_by_line(scenario, discrete, pair.body, o))
                || (one_landed && pair.body != 0 && o != 0)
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
    /// Whether a pair's other member is a line with an end on a node.
    fn on_a_node(&self, other: Other) -> bool {
        match other {
            Other::Body(_) => false,
            Other::Line(l) => {
                let line = &self.scenario.lines[l];
                matches!(line.a, Endpoint::Node(_)) || matches!(line.b, Endpoint::Node(_))
            }
        }
    }

    /// A pair's members' summed travel, and its last increment, m.
    fn pair_travel(&self, body: usize, other: Other) -> (f64, f64) {
        let tr = &self.travel;
        let (other, other_step) = match other {
            Other::Body(o) => (tr.body_m(o), tr.body_step_m(o)),
            Other::Line(l) => (tr.line_m(l), tr.line_step_m(l)),
        };
        (tr.body_m(body) + other, tr.body_step_m(body) + other_step)
    }

    /// Recomputes every pair's [`PairTopology`] (after a discrete change: an event's actions,
    /// a touchdown).
    pub(in crate::sim) fn refresh_pair_topology(&mut self) {
        let (scenario, discrete) = (&self.scenario, &self.discrete);
        for pair in &mut self.recontact {
            // woken: its last sample is from before it slept, and the step it would search
            // from there was taken on the discrete state before this change
            if pair.asleep.take().is_some() {
                pair.last = None;
            }
            // a discrete change moves shapes (a body's centre of mass when it sheds parts): a
            // clearance that falls with it has not turned, so an opening pair's largest so far
            // starts again from the next sample
            if let Phase::Opening { .. } = pair.phase {
                pair.phase = Phase::Opening {
                    peak_m: f64::NEG_INFINITY,
                };
            }
            let created = |b: usize| discrete.bodies[b].active;
            pair.topology = PairTopology {
                over: pair_over(scenario, discrete, pair),
                sampled: created(pair.body)
                    && match pair.other {
                        Other::Body(o) => created(o),
                        Other::Line(l) => {
                            discrete.line_connected[l]
                                && line_deployed(scenario, discrete, l)
                                && !line_attached_to(scenario, discrete, l, pair.body)
                        }
                    },
            };
        }
    }

    /// Updates every watched pair at the current point (after a step, or after an event's
    /// actions at the same instant).
    pub(in crate::sim) fn observe_recontact(&mut self) {
        let t = self.t;
        let arming = &self.scenario.observers.recontact;
        let (arming_distance_m, arming_time_s) = (arming.arming_distance_m, arming.arming_time_s);
        // the members' travel, measured at this point when a pair sleeps or falls asleep (so
        // at every point from any pair's sleep on; in between, the first measurement after a
        // gap adds the chord over it, which a later sleep's start already includes)
        let mut advanced: Option<bool> = None;
        let mut pairs = std::mem::take(&mut self.recontact);
        // each body placed at most once at this point, in a buffer kept between points
        let mut placed = std::mem::take(&mut self.placed_bodies);
        placed.clear();
        placed.resize(self.scenario.bodies.len(), None);
        let placed = RefCell::new(placed);
        let mut placed_lines = std::mem::take(&mut self.placed_line_ends);
        placed_lines.clear();
        placed_lines.resize(self.scenario.lines.len(), None);
        let placed_lines = RefCell::new(placed_lines);
        for pair in pairs.iter_mut() {
            // nothing to sample (a member not created yet, a line cut or stowed): the pair
            // keeps what it had, as a sample that found no member would leave it
            if pair.topology.over || !pair.topology.sampled {
                continue;
            }
            if let Some(sleep) = pair.asleep {
                // asleep while it cannot have closed to its best, nor close to it in a step
                // like the last one. (A second check on the members' motion relative to each
                // other, for bodies descending together, costs more than the samples it saves:
                // about 0.7 % more instructions per MSL run.)
                if advanced.is_none() {
                    advanced = Some(self.update_travel());
                }
                let (now_m, step_m) = self.pair_travel(pair.body, pair.other);
                let best = pair.closest.map_or(f64::NEG_INFINITY, |c| c.clearance_m);
                if sleep.clearance_m - (now_m - sleep.travel_m) - step_m > best {
                    continue;
                }
                pair.asleep = None;
                // woken: the step just taken may hold the closest approach; search it from its
                // start, on the dense output
                let t0 = self.solver.dense().start_s();
                if advanced == Some(true) && t0 < t {
                    pair.last = self.interpolated_sample(pair, t0, t0, t).map(|s| (t0, s));
                }
            }
            // a member gone (a line cut): the pair keeps what it had
            let Some(now) = self.current_sample(pair, &placed, &placed_lines) else {
                continue;
            };
            // a step that starts at an event starts, for a line hung on a node, on a sample
            // taken at one instant, whose node velocity is the damped balance's: its start is
            // sampled again on the step's interpolant, where the node moves at its chord's
            if let Some((t_prev, _)) = pair.last
                && t_prev == self.last_event_s
                && t > t_prev
                && self.solver.dense().start_s() == t_prev
                && self.on_a_node(pair.other)
                && let Some(start) = self.interpolated_sample(pair, t_prev, t_prev, t)
            {
                pair.last = Some((t_prev, start));
            }
            update_opening(pair, t, &now);
            self.search_step(pair, t, &now);
            update_separating(pair, t, &now, arming_distance_m, arming_time_s);
            if pair.phase == Phase::Armed {
                offer(pair, t, &now);
                // asleep only if that skips a step or more: waking costs a sample at the step's
                // start
                let gap_m =
                    now.clearance_m - pair.closest.map_or(now.clearance_m, |c| c.clearance_m);
                if gap_m > 0.0 {
                    if advanced.is_none() {
                        advanced = Some(self.update_travel());
                    }
                    let (travel_m, step_m) = self.pair_travel(pair.body, pair.other);
                    if gap_m > 2.0 * step_m {
                        pair.asleep = Some(Asleep {
                            clearance_m: now.clearance_m,
                            travel_m,
                        });
                    }
                }
            }
            pair.last = Some((t, now));
        }
        self.recontact = pairs;
        self.placed_bodies = placed.into_inner();
        self.placed_line_ends = placed_lines.into_inner();
        self.previous_node_position
            .clone_from(&self.eval.node_position);
        self.previous_node_time_s = t;
    }

    /// An armed pair's closer approach inside the step just taken, located and offered when a
    /// bound on the clearance's rates says the step can hold one.
    fn search_step(&self, pair: &mut PairWatch, t: f64, now: &Sample) {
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
            // parabola with those end slopes dips r0^2 h / 2 (r1 - r0) below the start, the
            // cubic through the end values too may dip further (end values the parabola
            // does not fit: the motion turned hard inside the step), and a dip under 1 mm
            // or 0.1 % of the clearance is not worth locating
            let (r0, r1) = (
                prev.separation_rate_mps.min(0.0),
                now.separation_rate_mps.max(0.0),
            );
            let turns = prev.separation_rate_mps <= 0.0 && now.separation_rate_mps >= 0.0;
            let worth = || {
                let dip = (r0 * r0 * (t - t_prev) / (2.0 * (r1 - r0)).max(1e-12)).max(hermite_dip(
                    prev.clearance_m,
                    prev.separation_rate_mps,
                    now.clearance_m,
                    now.separation_rate_mps,
                    t - t_prev,
                ));
                2.0 * dip > 1e-3_f64.max(1e-3 * best.abs().min(now.clearance_m.abs()))
            };
            if turns
                && prev.clearance_m.min(now.clearance_m) - reach < best
                && worth()
                && let Some((tc, s)) = self.locate_closest(pair, t_prev, t)
            {
                offer(pair, tc, &s);
            }
        }
    }

    /// The watched pairs' figures: the located closest approach once armed; a pair that came
    /// clear and never closed again reports its clearance at the end.
    pub(in crate::sim) fn recontact_summary(&self) -> Vec<Clearance> {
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
                        (None, Phase::Opening { .. }, Some((t, last))) => {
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

/// An opening pair's clearance, at the sample `now` at `t`: armed once its first local maximum
/// is behind it, else its largest so far raised.
fn update_opening(pair: &mut PairWatch, t: f64, now: &Sample) {
    // clear and opening: its first local maximum is behind it once it has fallen over
    // 1 mm below its largest clearance since the last discrete change, or when it was
    // closing at the step's start and the cubic through the ends' values and rates
    // dips over 1 mm inside the step (a pass inside one step). Not on a rate's sign
    // alone, nor on the smallest fall: rates and micrometres jitter where a node's
    // placement jumps (a line going taut), and either would arm pairs clearing at
    // 30-50 m/s at 14-50 m instead of at their closest approach a thousand metres on.
    // (A maximum inside one step is caught once the clearance has fallen 1 mm below
    // the samples before it.)
    if let Phase::Opening { peak_m } = pair.phase {
        const FALL_M: f64 = 1e-3;
        let turned = pair.last.is_some_and(|(t_prev, prev)| {
            t > t_prev
                && (now.clearance_m < peak_m - FALL_M
                    || prev.separation_rate_mps < 0.0
                        && hermite_dip(
                            prev.clearance_m,
                            prev.separation_rate_mps,
                            now.clearance_m,
                            now.separation_rate_mps,
                            t - t_prev,
                        ) > FALL_M)
        });
        if turned {
            pair.phase = Phase::Armed;
            offer(pair, t, now);
        } else {
            pair.phase = Phase::Opening {
                peak_m: peak_m.max(now.clearance_m),
            };
        }
    }
}

/// A pair that has just come to be starts separating; a separating one comes clear at the
/// arming distance, or is armed when its cores close or the arming time runs out.
fn update_separating(
    pair: &mut PairWatch,
    t: f64,
    now: &Sample,
    arming_distance_m: f64,
    arming_time_s: f64,
) {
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
                pair.phase = Phase::Opening {
                    peak_m: now.clearance_m,
                };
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
        Phase::Opening { .. } => {}
        Phase::Armed => {}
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
