//! Why a run failed, and the words that locate a failure: the last event, the body and the
//! quantity at fault.

use super::Simulation;
use super::state::BODY_SLOTS;
use crate::scenario::ScenarioError;
use thiserror::Error;

/// Why a run failed. Every numerical failure names the simulated time, the last event that
/// fired before it (`after` reads "after event 'mortar' at t = 12.000000 s" or "before any
/// event") and, where there is one, the body and quantity at fault.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SimError {
    /// The scenario did not validate.
    #[error("invalid scenario: {0}")]
    Scenario(#[from] ScenarioError),
    /// A state component became NaN or infinite.
    #[error("non-finite state at t = {time_s:.6} s: {what} ({after})")]
    NonFinite {
        /// Time, s.
        time_s: f64,
        /// Which body and quantity.
        what: String,
        /// The last event before it.
        after: String,
    },
    /// The adaptive step fell below its floor.
    #[error(
        "step size {step_s:e} s below the floor of {floor_s:e} s at t = {time_s:.6} s, largest error in {what} ({after})"
    )]
    StepTooSmall {
        /// Time, s.
        time_s: f64,
        /// Step tried, s.
        step_s: f64,
        /// The floor (`integrator.min_step_s`), s.
        floor_s: f64,
        /// Body and quantity with the largest error estimate.
        what: String,
        /// The last event before it.
        after: String,
    },
    /// A swivel's placement or velocity did not balance its lines' forces (see `node`).
    #[error(
        "node '{node}' not balanced at t = {time_s:.6} s: {residual_n:.3e} N of line force left when its placement (Newton) or its velocity (the damped balance's active set) gave up ({after})"
    )]
    NodeBalance {
        /// The node.
        node: String,
        /// Time, s.
        time_s: f64,
        /// Net force left on it, N: spring force for a placement, spring and damping for a
        /// velocity.
        residual_n: f64,
        /// The last event before it.
        after: String,
    },
    /// The step count limit was reached.
    #[error("step limit of {steps} steps reached at t = {time_s:.6} s ({after})")]
    StepLimit {
        /// Time, s.
        time_s: f64,
        /// Steps taken.
        steps: usize,
        /// The last event before it.
        after: String,
    },
    /// The simulated-time limit (`limits.max_time_s`) was reached with the run still going.
    #[error("simulated-time limit of {limit_s} s reached, still flying: {flying} ({after})")]
    TimeLimit {
        /// The limit, s.
        limit_s: f64,
        /// Bodies still in flight, with their altitude.
        flying: String,
        /// The last event before it.
        after: String,
    },
    /// The wall-clock limit was reached (not bit-reproducible: it depends on the machine).
    #[error(
        "wall-clock limit of {limit_s} s reached at simulated t = {time_s:.6} s after {steps} steps ({after})"
    )]
    WallClock {
        /// The limit, s.
        limit_s: f64,
        /// Simulated time reached, s.
        time_s: f64,
        /// Steps taken.
        steps: usize,
        /// The last event before it.
        after: String,
    },
    /// An event's action could not be applied.
    #[error("event '{event}' at t = {time_s:.6} s: {message}")]
    Action {
        /// Time, s.
        time_s: f64,
        /// Event name.
        event: String,
        /// What went wrong.
        message: String,
    },
}

impl Simulation {
    /// The last event fired, for failure messages.
    pub(super) fn after(&self) -> String {
        match self.events.last() {
            Some(e) => format!("after event '{}' at t = {:.6} s", e.name, e.time_s),
            None => "before any event".into(),
        }
    }

    pub(super) fn describe_non_finite(&self, y: &[f64]) -> String {
        match y.iter().position(|v| !v.is_finite()) {
            Some(i) => self.describe_component(i),
            None => "state".into(),
        }
    }

    /// Body (or node) and quantity of state slot `i`.
    pub(super) fn describe_component(&self, i: usize) -> String {
        let nb = self.scenario.bodies.len();
        if i < nb * BODY_SLOTS {
            let what = match i % BODY_SLOTS {
                0..=2 => "position",
                3..=5 => "velocity",
                6..=9 => "attitude",
                _ => "angular rate",
            };
            format!(
                "{} of body '{}'",
                what,
                self.scenario.bodies[i / BODY_SLOTS].name
            )
        } else {
            format!(
                "position of node '{}'",
                self.scenario.nodes[(i - nb * BODY_SLOTS) / 3].name
            )
        }
    }
}
