//! The multibody simulation: one run from its initial state to its end.
//!
//! - [`state`]: the state vector's layout and the discrete state beside it; [`initial`]: the
//!   state a run starts from.
//! - [`dynamics`]: the equations of motion (node placement is [`crate::node`]).
//! - [`events`]: what is watched, location inside a step, firing; [`actions`]: what events do.
//! - [`observe`]: peak loads, deploy conditions; [`recontact`]: closest approaches of every
//!   separated pair; [`history`]: the time history.
//! - [`error`]: why a run failed.
//!
//! A step: the integrator takes one accepted step of the continuous state with the discrete
//! state fixed; every armed condition is checked for a crossing; the earliest is located, the
//! state cut there and the event applied; observers and the history read the result.

mod actions;
mod diagnostics;
mod dynamics;
mod error;
mod events;
mod guidance;
mod history;
mod initial;
mod line_topology;
mod observe;
mod recontact;
mod state;

pub use error::SimError;
pub use guidance::{build_reference, record_reference};
pub use recontact::recontact_pairs;

/// Mass (kg), centre of mass (structural frame, m) and inertia about it (kg m^2) of a body as
/// it starts: the composite of the parts it carries, packed (no part deployed).
pub fn initial_mass_properties(scenario: &Scenario, body: BodyId) -> (f64, Vec3, Mat3) {
    state::mass_properties(&scenario.parts, &scenario.bodies[body.0].parts, &[])
}

use crate::integrator::{DenseStep, Method, Solver, SolverStats, StepFailure};
use crate::math::{Mat3, Quat, Vec3};
use crate::output::{BodyHistory, LineHistory};
use crate::output::{DeployConditions, EndReason, EventRecord, History, RunOutput, Touchdown};
use crate::scenario::TouchdownReference;
use crate::scenario::{BodyId, BodySpec, Dof, Endpoint, LineId, LineSpec, NodeId, Scenario};
use dynamics::{Dynamics, Evaluation, Stowed, evaluate};
use events::Watch;
use history::HistoryRecorder;
use observe::LineObserverState;
use recontact::{PairWatch, watched_pairs};
use state::{
    BODY_SLOTS, DiscreteState, body_offset, kinematic_blocks, node_slot, normalize_quaternions,
    set_node_slot,
};

/// What one call to [`Simulation::advance`] did.
#[derive(Clone, Debug, PartialEq)]
pub enum StopReason {
    /// An internal step was taken; no event fired.
    InternalStep,
    /// The step was cut at an event, which was applied (the first fired is named).
    EventFound(String),
    /// The run is over.
    End(EndReason),
}

/// The instant `limit_s` from now, with the limit; none for a limit too large to represent (a
/// deadline centuries away is no deadline, and `Instant + Duration` would panic on it).
fn wall_deadline(limit_s: f64) -> Option<(std::time::Instant, f64)> {
    let d = std::time::Duration::try_from_secs_f64(limit_s).ok()?;
    std::time::Instant::now()
        .checked_add(d)
        .map(|t| (t, limit_s))
}

/// One simulation in progress.
pub struct Simulation {
    scenario: Scenario,
    discrete: DiscreteState,
    t: f64,
    y: Vec<f64>,
    f: Vec<f64>,
    y_new: Vec<f64>,
    f_new: Vec<f64>,
    y_trial: Vec<f64>,
    solver: Solver,
    /// The continuous extension of the step before the last (line peaks search across two).
    previous_dense: DenseStep,
    /// Time of the last discrete change (event fired, body landed), s.
    last_event_s: f64,
    /// The evaluation at the current accepted point.
    eval: Evaluation,
    /// Evaluations off the accepted path (history samples, event location).
    side_eval: Evaluation,
    /// Armed conditions with their value at the last point.
    watches: Vec<(Watch, f64)>,
    /// Work buffers of [`Simulation::rearm_and_fire`]: the next point's watch values and the
    /// armed conditions, kept so that an accepted point allocates nothing.
    watch_buffer: Vec<(Watch, f64)>,
    armed_buffer: Vec<Watch>,
    line_observers: Vec<LineObserverState>,
    /// Every watched recontact pair.
    recontact: Vec<PairWatch>,
    /// The bodies placed for the recontact samples of one point (a buffer kept between
    /// points).
    placed_bodies: Vec<Option<recontact::PlacedBody>>,
    /// The lines' ends placed for them (likewise).
    placed_line_ends: Vec<Option<recontact::LineEnds>>,
    /// Node placements at the previous accepted point (recontact interpolates between them),
    /// and its time, s.
    previous_node_position: Vec<Vec3>,
    previous_node_time_s: f64,
    /// How far every body and line has moved (sleeping recontact pairs wake on it).
    travel: recontact::Travel,
    deploys: Vec<Option<DeployConditions>>,
    touchdowns: Vec<Touchdown>,
    events: Vec<EventRecord>,
    reference: Option<TouchdownReference>,
    history: Option<HistoryRecorder>,
    end: Option<EndReason>,
    steps: usize,
    /// Wall-clock deadline and the limit it came from, s.
    deadline: Option<(std::time::Instant, f64)>,
    /// Closed-loop entry guidance, while it runs.
    guidance: Option<guidance::GuidanceRun>,
    /// The separation altitude the guidance chose, once it has.
    separation: Option<crate::control::SeparationChoice>,
}

impl Simulation {
    /// Validates the scenario and sets up the initial state.
    pub fn new(scenario: Scenario) -> Result<Self, SimError> {
        scenario.validate()?;
        let body_count = scenario.bodies.len();
        let n = body_count * BODY_SLOTS + 3 * scenario.nodes.len();
        let (bodies, owner, mut y) = initial::initial_bodies(&scenario, n);
        let node_lines = initial::node_lines(&scenario);
        let discrete = DiscreteState {
            bodies,
            owner,
            part_deployed: vec![false; scenario.parts.len()],
            line_connected: scenario.lines.iter().map(|l| l.connected).collect(),
            // each held slack until the first evaluation tells (`settle_line_modes`)
            line_taut: scenario
                .lines
                .iter()
                .map(|l| {
                    let node = |e: &Endpoint| matches!(e, Endpoint::Node(_));
                    (!node(&l.a) && !node(&l.b)).then_some(false)
                })
                .collect(),
            event_fired: vec![None; scenario.events.len()],
            event_threshold: scenario
                .events
                .iter()
                .map(|e| e.trigger.threshold)
                .collect(),
            node_lines,
            nodes_placed_at_s: scenario.start_time_s,
            stowed_nodes: vec![None; scenario.nodes.len()],
        };
        initial::place_nodes(&scenario, &discrete, &mut y, body_count)?;
        let mut solver = Solver::new(scenario.method, n);
        state::set_tolerances(&mut solver, body_count, scenario.atol_by_kind);
        solver.set_kinematics(kinematic_blocks(body_count));
        let empty_eval = Evaluation::for_scenario(&scenario);
        let line_observers = scenario
            .lines
            .iter()
            .map(|_| LineObserverState::new())
            .collect();
        let recontact = watched_pairs(&scenario);
        let deploys = vec![None; scenario.observers.deploys.len()];
        let mut sim = Simulation {
            t: scenario.start_time_s,
            f: vec![0.0; n],
            y_new: vec![0.0; n],
            f_new: vec![0.0; n],
            y_trial: vec![0.0; n],
            solver,
            previous_dense: DenseStep::new(n),
            last_event_s: f64::NEG_INFINITY,
            eval: empty_eval.clone(),
            side_eval: empty_eval,
            watches: Vec::new(),
            watch_buffer: Vec::new(),
            armed_buffer: Vec::new(),
            line_observers,
            recontact,
            placed_bodies: Vec::new(),
            placed_line_ends: Vec::new(),
            previous_node_position: vec![Vec3::zeros(); scenario.nodes.len()],
            previous_node_time_s: f64::NAN,
            travel: recontact::Travel::new(
                scenario.bodies.len(),
                scenario.lines.len(),
                scenario.nodes.len(),
            ),
            deploys,
            touchdowns: Vec::new(),
            events: Vec::new(),
            reference: scenario.observers.touchdown_reference,
            history: None,
            end: None,
            steps: 0,
            deadline: scenario.limits.max_wall_s.and_then(wall_deadline),
            guidance: scenario
                .guidance
                .as_ref()
                .filter(|g| g.closed_loop && g.table.is_some())
                .map(|_| guidance::GuidanceRun {
                    state: Default::default(),
                    next_tick_s: scenario.start_time_s,
                    log: Vec::new(),
                    done: false,
                }),
            separation: None,
            y,
            discrete,
            scenario,
        };
        sim.refresh_stowed_nodes();
        sim.refresh_derivative();
        sim.settle_line_modes();
        sim.check_nodes()?;
        sim.refresh_live();
        if sim.reference.is_none() {
            sim.reference = sim.default_reference();
        }
        sim.observe();
        sim.rearm_and_fire()?;
        sim.guidance_tick();
        Ok(sim)
    }

    /// Records a time history at `rate_hz` samples per second from the start (call before
    /// advancing). Samples come from the step interpolant, so recording never changes the
    /// solution.
    pub fn record_history(&mut self, rate_hz: f64) {
        let body_record = |b: &BodySpec| BodyHistory {
            name: b.name.clone(),
            ..Default::default()
        };
        let line_record = |l: &LineSpec| LineHistory {
            name: l.name.clone(),
            ..Default::default()
        };
        self.history = Some(HistoryRecorder {
            interval_s: 1.0 / rate_hz,
            next_index: 0,
            start_s: self.t,
            data: History {
                time_s: Vec::new(),
                bodies: self.scenario.bodies.iter().map(body_record).collect(),
                lines: self.scenario.lines.iter().map(line_record).collect(),
            },
        });
        self.sample_history(self.t, self.t);
    }

    /// The scenario being run.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// Current time, s.
    pub fn time_s(&self) -> f64 {
        self.t
    }

    /// The scenario's events fired so far, in order.
    pub fn fired_events(&self) -> &[EventRecord] {
        &self.events
    }

    /// Whether a body is flying (created and not landed).
    pub fn is_flying(&self, body: BodyId) -> bool {
        self.discrete.bodies[body.0].flying()
    }

    /// Current centre-of-mass state of a body: position, velocity (inertial), attitude, rates.
    pub fn body_state(&self, body: BodyId) -> (Vec3, Vec3, Quat, Vec3) {
        let b = &self.eval.bodies[body.0];
        let o = body_offset(body.0);
        (
            b.position,
            b.velocity,
            Quat::from_slice(&self.y[o + 6..o + 10]),
            b.omega_b,
        )
    }

    /// Mass (kg), centre of mass (structural frame, m) and inertia about it of a body now.
    pub fn body_mass_properties(&self, body: BodyId) -> (f64, Vec3, Mat3) {
        let b = &self.discrete.bodies[body.0];
        (b.mass_kg, b.cm_m, b.inertia)
    }

    /// Current position of a node, m (inertial).
    pub fn node_position(&self, node: NodeId) -> Vec3 {
        node_slot(&self.y, self.scenario.bodies.len(), node.0)
    }

    /// Current tension of a line, N.
    pub fn line_tension(&self, line: LineId) -> f64 {
        self.eval.lines[line.0].tension_n
    }

    /// Total linear momentum of the flying bodies, kg m/s.
    pub fn linear_momentum(&self) -> Vec3 {
        let mut p = Vec3::zeros();
        for (bi, b) in self.discrete.bodies.iter().enumerate() {
            if b.flying() {
                p += self.eval.bodies[bi].velocity * b.mass_kg;
            }
        }
        p
    }

    /// Total angular momentum of the flying bodies about the inertial origin, kg m^2/s.
    pub fn angular_momentum(&self) -> Vec3 {
        let mut h = Vec3::zeros();
        for (bi, b) in self.discrete.bodies.iter().enumerate() {
            if b.flying() {
                let body = &self.eval.bodies[bi];
                h += body.position.cross(&(body.velocity * b.mass_kg));
                if self.scenario.bodies[bi].dof == Dof::Six {
                    h += body.rotation * (b.inertia * body.omega_b);
                }
            }
        }
        h
    }

    /// Kinetic energy (translational plus rotational) of the flying bodies, J.
    pub fn kinetic_energy(&self) -> f64 {
        let mut e = 0.0;
        for (bi, b) in self.discrete.bodies.iter().enumerate() {
            if b.flying() {
                let body = &self.eval.bodies[bi];
                e += 0.5 * b.mass_kg * body.velocity.norm_squared();
                if self.scenario.bodies[bi].dof == Dof::Six {
                    e += 0.5 * body.omega_b.dot(&(b.inertia * body.omega_b));
                }
            }
        }
        e
    }

    /// Re-evaluates the equations of motion at the current state and returns the derivative
    /// (for benchmarks and diagnostics; the run itself never needs it).
    pub fn derivative(&mut self) -> &[f64] {
        self.refresh_derivative();
        &self.f
    }

    /// Integrator work so far.
    pub fn solver_stats(&self) -> SolverStats {
        self.solver.stats
    }

    /// Caps the wall-clock time of this run at `limit_s` from now (the scenario's own
    /// `limits.max_wall_s` still applies if it is shorter). Checked once per step.
    pub fn set_wall_limit(&mut self, limit_s: f64) {
        let limit_s = self
            .scenario
            .limits
            .max_wall_s
            .map_or(limit_s, |w| w.min(limit_s));
        self.deadline = wall_deadline(limit_s);
    }

    /// Downrange is measured from the first flying body's start, along its ground track.
    fn default_reference(&self) -> Option<TouchdownReference> {
        let bi = self.discrete.bodies.iter().position(|b| b.active)?;
        let body = &self.eval.bodies[bi];
        let planet = &self.scenario.planet;
        let geo = planet.geodetic(self.t, &body.position);
        let ned = planet.ned_axes(self.t, &geo);
        let v_rel = ned.transpose() * (body.velocity - planet.corotation_velocity(&body.position));
        Some(TouchdownReference {
            latitude_rad: geo.latitude_rad,
            longitude_rad: geo.longitude_rad,
            azimuth_rad: if v_rel.x == 0.0 && v_rel.y == 0.0 {
                0.0
            } else {
                v_rel.y.atan2(v_rel.x)
            },
        })
    }

    /// Tells the integrator which components to control the error of: those of the bodies
    /// flying now (a body not created yet or landed has no motion of its own; node slots hold
    /// placements, not integrated states); and the recontact pairs their line topology, which
    /// changes at the same moments (every discrete change calls this).
    fn refresh_live(&mut self) {
        let flying: Vec<usize> = (0..self.scenario.bodies.len())
            .filter(|&b| self.discrete.bodies[b].flying())
            .collect();
        self.solver.set_live(
            flying
                .into_iter()
                .flat_map(|b| body_offset(b)..body_offset(b) + BODY_SLOTS),
        );
        self.refresh_pair_topology();
    }

    /// Finds the nodes stowed in one body (after every discrete change, before the next
    /// evaluation).
    fn refresh_stowed_nodes(&mut self) {
        for ni in 0..self.scenario.nodes.len() {
            self.discrete.stowed_nodes[ni] = state::stowed_node(&self.scenario, &self.discrete, ni);
        }
    }

    /// Fails the run if the last evaluation left a node unbalanced (called at accepted points:
    /// a trial stage's placement only feeds the error estimate).
    fn check_nodes(&self) -> Result<(), SimError> {
        match self.eval.node_failure {
            None => Ok(()),
            Some((node, residual_n)) => Err(SimError::NodeBalance {
                node: self.scenario.nodes[node].name.clone(),
                time_s: self.t,
                residual_n,
                after: self.after(),
            }),
        }
    }

    /// Evaluates at the current point: fills `eval` and `f`, and keeps the node placements as
    /// the next starting guesses.
    fn refresh_derivative(&mut self) {
        let mut dy = std::mem::take(&mut self.f);
        evaluate(
            &self.scenario,
            &self.discrete,
            self.t,
            &self.y,
            &mut dy,
            &mut self.eval,
            Stowed::Place,
        );
        self.f = dy;
        self.solver.stats.rhs_evals += 1;
        self.adopt_node_placements();
    }

    /// The last evaluation's node placements become the slots (and the next guesses).
    fn adopt_node_placements(&mut self) {
        let body_count = self.scenario.bodies.len();
        for (ni, p) in self.eval.node_position.iter().enumerate() {
            set_node_slot(&mut self.y, body_count, ni, p);
        }

        self.discrete.nodes_placed_at_s = self.t;
    }

    /// Takes one step, locating and applying any event inside it.
    pub fn advance(&mut self) -> Result<StopReason, SimError> {
        if let Some(e) = &self.end {
            return Ok(StopReason::End(e.clone()));
        }
        let limits = self.scenario.limits;
        if self.steps >= limits.max_steps {
            return Err(SimError::StepLimit {
                time_s: self.t,
                steps: self.steps,
                after: self.after(),
            });
        }
        if let Some((deadline, limit_s)) = self.deadline
            && std::time::Instant::now() >= deadline
        {
            return Err(SimError::WallClock {
                limit_s,
                time_s: self.t,
                steps: self.steps,
                after: self.after(),
            });
        }
        let time_limit = limits.max_time_s.filter(|m| *m <= limits.final_time_s);
        let t_final = time_limit.unwrap_or(limits.final_time_s);
        let t0 = self.t;
        let t_stop = self.step_limit(t_final);
        // the last step's interpolant becomes the previous one; the solver overwrites every
        // coefficient of the buffer it gets back when it accepts the next step
        self.solver.swap_dense(&mut self.previous_dense);
        let step = {
            let mut dynamics = Dynamics {
                scenario: &self.scenario,
                discrete: &self.discrete,
                eval: &mut self.eval,
            };
            self.solver.step(
                &mut dynamics,
                t0,
                &self.y,
                &self.f,
                t_stop,
                &mut self.y_new,
                &mut self.f_new,
            )
        };
        let h = step.map_err(|e| match e {
            StepFailure::StepTooSmall { t_s, h_s, worst } => SimError::StepTooSmall {
                time_s: t_s,
                step_s: h_s,
                floor_s: match self.solver.method() {
                    Method::DormandPrince(a) | Method::RosenbrockW(a) | Method::Rk43(a) => {
                        a.min_step_s
                    }
                    Method::Rk4 { step_s } => step_s,
                },
                what: self.describe_component(worst),
                after: self.after(),
            },
            StepFailure::NonFinite { t_s } => SimError::NonFinite {
                time_s: t_s,
                what: self.describe_non_finite(&self.y_new),
                after: self.after(),
            },
        })?;
        self.steps += 1;
        if self.y_new.iter().any(|v| !v.is_finite()) {
            return Err(SimError::NonFinite {
                time_s: t0 + h,
                what: self.describe_non_finite(&self.y_new),
                after: self.after(),
            });
        }
        let t1 = if t0 + h >= t_stop { t_stop } else { t0 + h };
        // earliest crossing among armed conditions
        let mut earliest: Option<f64> = None;
        let watches = std::mem::take(&mut self.watches);
        for &(w, g0) in &watches {
            let Some(g1) = self.watch_value(w, t1, &self.eval) else {
                continue;
            };
            if self.is_met(w, g0) || !self.is_met(w, g1) {
                continue;
            }
            let t_root = self.locate(w, t0, g0, t1, g1);
            if earliest.is_none_or(|te| t_root < te) {
                earliest = Some(t_root);
            }
        }
        self.watches = watches;
        let mut reason = StopReason::InternalStep;
        let cut = match earliest {
            Some(t_root) if t_root < t1 => {
                self.solver.dense().state(t_root, &mut self.y_new);
                self.t = t_root;
                true
            }
            _ => {
                self.t = t1;
                false
            }
        };
        normalize_quaternions(&mut self.y_new, self.scenario.bodies.len());
        std::mem::swap(&mut self.y, &mut self.y_new);
        if cut {
            self.refresh_derivative();
        } else {
            // the step's last stage was evaluated at (t1, y_new) (first same as last), so its
            // derivative and evaluation are this point's: only the quaternion normalisation
            // (~1e-15) moved the state since, well inside any tolerance. A stage leaves the
            // stowed nodes where they were: place them for this point's readers.
            std::mem::swap(&mut self.f, &mut self.f_new);
            dynamics::place_stowed_nodes(&self.discrete, &mut self.eval);
            self.adopt_node_placements();
        }
        self.check_nodes()?;
        self.sample_history(t0, self.t);
        self.observe();
        if let Some(name) = self.rearm_and_fire()? {
            reason = StopReason::EventFound(name);
        }
        if self.end.is_none() {
            self.guidance_tick();
        }
        if self.end.is_none() && self.t >= t_final {
            if let Some(limit_s) = time_limit {
                let flying: Vec<String> = (0..self.scenario.bodies.len())
                    .filter(|b| self.discrete.bodies[*b].flying())
                    .map(|b| {
                        format!(
                            "body '{}' at {:.1} m above ground",
                            self.scenario.bodies[b].name, self.eval.bodies[b].height_agl_m
                        )
                    })
                    .collect();
                return Err(SimError::TimeLimit {
                    limit_s,
                    flying: flying.join(", "),
                    after: self.after(),
                });
            }
            self.end = Some(EndReason::FinalTime);
        }
        if let Some(e) = &self.end {
            return Ok(StopReason::End(e.clone()));
        }
        Ok(reason)
    }

    /// Runs to the end and reports.
    pub fn run(mut self) -> Result<RunOutput, SimError> {
        loop {
            if let StopReason::End(_) = self.advance()? {
                break;
            }
        }
        Ok(self.finish())
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_wall_limit_too_large_to_represent_is_no_deadline() {
        assert!(super::wall_deadline(1e300).is_none());
        assert!(super::wall_deadline(f64::MAX).is_none());
        assert!(super::wall_deadline(10.0).is_some());
    }
}
