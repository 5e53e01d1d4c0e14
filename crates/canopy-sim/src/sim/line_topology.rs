//! Which bodies a line hangs on, read from the scenario and the discrete state: what the
//! recontact observers need to know about the line topology (a line tied to a body for good,
//! joined to it now, deployed, or joining two bodies).

use super::state::DiscreteState;
use crate::line::MAX_NODE_LINES;
use crate::scenario::{Endpoint, Scenario};

/// Whether line `line` hangs on body `body` from the moment the body exists to the end: one of
/// its ends (or, through a node, one of its neighbours' far ends) is on a part that stays on it.
pub(super) fn tied_for_good(scenario: &Scenario, line: usize, body: usize) -> bool {
    // a part stays on a body for good if the body is its only carrier, or if the body was
    // made by a detach and no other detached body takes the part from it
    let stays = |e: &Endpoint| match e {
        Endpoint::Part { part, .. } => {
            let carriers: Vec<usize> = (0..scenario.bodies.len())
                .filter(|&i| scenario.bodies[i].parts.contains(part))
                .collect();
            carriers.contains(&body)
                && (carriers.len() == 1
                    || (scenario.bodies[body].initial.is_none()
                        && carriers
                            .iter()
                            .all(|&i| i == body || scenario.bodies[i].initial.is_some())))
        }
        Endpoint::Node(_) => false,
    };
    let l = &scenario.lines[line];
    [&l.a, &l.b].into_iter().any(|e| match e {
        Endpoint::Part { .. } => stays(e),
        Endpoint::Node(n) => scenario.lines.iter().enumerate().any(|(i, other)| {
            i != line
                && (matches!(other.a, Endpoint::Node(m) if m == *n) && stays(&other.b)
                    || matches!(other.b, Endpoint::Node(m) if m == *n) && stays(&other.a))
        }),
    })
}

/// Whether line `line` hangs on body `body` now: one of its ends is on a part the body
/// carries, or on a node that another line joins to the body.
pub(super) fn line_attached_to(
    scenario: &Scenario,
    discrete: &DiscreteState,
    line: usize,
    body: usize,
) -> bool {
    let on_body = |e: &Endpoint| match e {
        Endpoint::Part { part, .. } => discrete.owner[part.0].is_some_and(|b| b.0 == body),
        Endpoint::Node(_) => false,
    };
    let l = &scenario.lines[line];
    if on_body(&l.a) || on_body(&l.b) {
        return true;
    }
    [&l.a, &l.b].into_iter().any(|e| match e {
        Endpoint::Node(n) => discrete.node_lines[n.0].iter().any(|nl| {
            let other = &scenario.lines[nl.line];
            nl.line != line && (on_body(&other.a) || on_body(&other.b))
        }),
        Endpoint::Part { .. } => false,
    })
}

/// The bodies one line end hangs on (at most a node's lines' worth), kept without allocating:
/// the recontact observers ask for them at every accepted step.
#[derive(Clone, Copy, Debug)]
struct EndBodies {
    bodies: [usize; MAX_NODE_LINES],
    len: usize,
}

impl EndBodies {
    fn push(&mut self, b: usize) {
        self.bodies[self.len] = b;
        self.len += 1;
    }

    fn as_slice(&self) -> &[usize] {
        &self.bodies[..self.len]
    }

    fn contains(&self, b: &usize) -> bool {
        self.as_slice().contains(b)
    }

    fn iter(&self) -> std::slice::Iter<'_, usize> {
        self.as_slice().iter()
    }
}

/// Bodies a line's end hangs on: its part's body, or for a node every body its other lines
/// reach directly.
fn end_bodies(
    scenario: &Scenario,
    discrete: &DiscreteState,
    line: usize,
    end: &Endpoint,
) -> EndBodies {
    let part_body = |e: &Endpoint| match e {
        Endpoint::Part { part, .. } => discrete.owner[part.0].map(|b| b.0),
        Endpoint::Node(_) => None,
    };
    let mut out = EndBodies {
        bodies: [0; MAX_NODE_LINES],
        len: 0,
    };
    match end {
        Endpoint::Part { .. } => {
            if let Some(b) = part_body(end) {
                out.push(b);
            }
        }
        Endpoint::Node(n) => {
            for nl in discrete.node_lines[n.0].iter().filter(|nl| nl.line != line) {
                let other = &scenario.lines[nl.line];
                if let Some(b) = part_body(if nl.node_is_end_a { &other.b } else { &other.a }) {
                    out.push(b);
                }
            }
        }
    }
    out
}

/// Whether a connected line joins bodies `a` and `b` (directly or through a node).
pub(super) fn joined_by_line(
    scenario: &Scenario,
    discrete: &DiscreteState,
    a: usize,
    b: usize,
) -> bool {
    (0..scenario.lines.len()).any(|l| {
        if !discrete.line_connected[l] {
            return false;
        }
        let line = &scenario.lines[l];
        let ends_a = end_bodies(scenario, discrete, l, &line.a);
        let ends_b = end_bodies(scenario, discrete, l, &line.b);
        (ends_a.contains(&a) && ends_b.contains(&b)) || (ends_a.contains(&b) && ends_b.contains(&a))
    })
}

/// A line is deployed (has geometry of its own) once its two ends hang on different bodies;
/// before that it is stowed inside the one body that carries both.
pub(super) fn line_deployed(scenario: &Scenario, discrete: &DiscreteState, line: usize) -> bool {
    let l = &scenario.lines[line];
    let a = end_bodies(scenario, discrete, line, &l.a);
    let b = end_bodies(scenario, discrete, line, &l.b);
    a.iter().any(|x| b.iter().any(|y| x != y))
}
