//! Events: their triggers, what they wait for, their actions, and that waiting never forms a
//! cycle.

use super::*;

/// Every event's triggers, `after` and actions in order, then the `after` chains.
pub(super) fn check(sc: &Scenario) -> Result<(), ScenarioError> {
    let ne = sc.events.len();
    for (ei, e) in sc.events.iter().enumerate() {
        let base = format!("events.{}", e.name);
        check_trigger(sc, ei, &e.trigger, format!("{base}.trigger"))?;
        if let Some(b) = &e.backup {
            check_trigger(sc, ei, b, format!("{base}.backup_trigger"))?;
        }
        if let Some(a) = e.armed_by
            && (a.0 >= ne || a.0 == ei)
        {
            return Err(err(
                format!("{base}.after"),
                "must name another existing event",
            ));
        }
        for (ai, a) in e.actions.iter().enumerate() {
            check_action(sc, format!("{base}.actions[{ai}]"), a)?;
        }
    }
    // armed_by must not form a cycle, or none of the cycle can fire
    for ei in 0..ne {
        let mut seen = vec![false; ne];
        let mut cur = Some(EventId(ei));
        while let Some(c) = cur {
            if seen[c.0] {
                return Err(err(
                    format!("events.{}.after", sc.events[ei].name),
                    "events wait on each other in a cycle and can never fire",
                ));
            }
            seen[c.0] = true;
            cur = sc.events[c.0].armed_by;
        }
    }
    Ok(())
}

/// A trigger of event `ei`: a finite threshold on a quantity whose body, line or event exists
/// (and is not the event itself).
fn check_trigger(
    sc: &Scenario,
    ei: usize,
    trigger: &Trigger,
    tp: String,
) -> Result<(), ScenarioError> {
    if !trigger.threshold.is_finite() {
        return Err(err(format!("{tp}.threshold"), "must be finite"));
    }
    match trigger.quantity {
        Quantity::Time => {}
        Quantity::TimeSince(x) => {
            if x.0 >= sc.events.len() {
                return Err(err(tp.clone(), "waits for an event that does not exist"));
            }
            if x.0 == ei {
                return Err(err(tp.clone(), "waits for itself and can never fire"));
            }
        }
        Quantity::Mach(b)
        | Quantity::DynamicPressure(b)
        | Quantity::AltitudeAgl(b)
        | Quantity::Altitude(b)
        | Quantity::Airspeed(b)
        | Quantity::Radius(b) => body_ok(sc, b, tp.clone())?,
        Quantity::NavigatedSpeed(b) | Quantity::RangeToGo(b) => {
            if sc.guidance.as_ref().is_none_or(|g| g.body != b) {
                return Err(err(
                    tp.clone(),
                    "a navigated quantity needs the body to be the guidance's body",
                ));
            }
        }
        Quantity::LineExtension(l) => {
            if l.0 >= sc.lines.len() {
                return Err(err(tp.clone(), "names a line that does not exist"));
            }
        }
    }
    Ok(())
}

/// One action, at `path`: what it names exists and can take the action.
fn check_action(sc: &Scenario, path: String, a: &Action) -> Result<(), ScenarioError> {
    match a {
        Action::Detach { from, body, push } => {
            body_ok(sc, *from, path.clone())?;
            body_ok(sc, *body, path.clone())?;
            if sc.bodies[body.0].initial.is_some() {
                return Err(err(
                    path,
                    format!(
                        "'{}' flies from the start and cannot be detached",
                        sc.bodies[body.0].name
                    ),
                ));
            }
            if from == body {
                return Err(err(path, "a body cannot detach from itself"));
            }
            if let Some(p) = push {
                check_push(p, &path)?;
            }
        }
        Action::Separate { a, b, push } => {
            body_ok(sc, *a, path.clone())?;
            body_ok(sc, *b, path.clone())?;
            check_push(push, &path)?;
        }
        Action::AlignToLine { body, line } => {
            body_ok(sc, *body, path.clone())?;
            if sc.bodies[body.0].dof != Dof::Six {
                return Err(err(
                    path,
                    format!("'{}' must be a 6DOF body to align", sc.bodies[body.0].name),
                ));
            }
            if line.0 >= sc.lines.len() {
                return Err(err(path, "no such line".to_string()));
            }
        }
        Action::DeployInertia(part) => {
            let Some(p) = sc.parts.get(part.0) else {
                return Err(err(path, "names a part that does not exist"));
            };
            if p.deployed_inertia_kg_m2.is_none() {
                return Err(err(
                    path,
                    format!("part '{}' has no deployed_inertia_kg_m2", p.name),
                ));
            }
        }
        Action::StartInflation(b) => {
            body_ok(sc, *b, path.clone())?;
            if !can_be_parachute(sc, *b) {
                return Err(err(
                    path,
                    format!(
                        "'{}' has no parachute aerodynamics to inflate (neither its \
                         `aero` nor any `set_aero` action gives it a parachute model)",
                        sc.bodies[b.0].name
                    ),
                ));
            }
        }
        Action::ConnectLine(l) | Action::CutLine(l) => {
            if l.0 >= sc.lines.len() {
                return Err(err(path, "names a line that does not exist"));
            }
        }
        Action::SetAero(b, m) => {
            body_ok(sc, *b, path.clone())?;
            if let Some(m) = m
                && m.0 >= sc.aero_models.len()
            {
                return Err(err(path, "names an aerodynamic model that does not exist"));
            }
        }
        Action::SetController(b, _) => {
            body_ok(sc, *b, path.clone())?;
            if sc.bodies[b.0].controller.is_none() {
                return Err(err(
                    path,
                    format!("'{}' has no controller", sc.bodies[b.0].name),
                ));
            }
        }
        Action::SetPropulsion(b, _) => {
            body_ok(sc, *b, path.clone())?;
            if sc.bodies[b.0].propulsion.is_none() {
                return Err(err(
                    path,
                    format!("'{}' has no propulsion", sc.bodies[b.0].name),
                ));
            }
        }
        Action::SetIntegrator {
            method,
            atol_by_kind,
        } => check_method(
            &format!("{path}.set_integrator"),
            method,
            atol_by_kind.as_ref(),
        )?,
        Action::EndRun => {}
    }
    Ok(())
}

/// Whether body `b` ever flies with a parachute model: its own `aero`, or one a `set_aero`
/// action of any event gives it. Only called once `b` and the models are known to exist.
fn can_be_parachute(sc: &Scenario, b: BodyId) -> bool {
    let is_chute = |m: Option<AeroId>| {
        m.and_then(|m| sc.aero_models.get(m.0))
            .is_some_and(|(_, model)| matches!(model, AeroModel::Parachute(_)))
    };
    is_chute(sc.bodies[b.0].aero)
        || sc.events.iter().flat_map(|e| &e.actions).any(|a| match a {
            Action::SetAero(body, m) => *body == b && is_chute(*m),
            _ => false,
        })
}

/// A separation push: a unit axis, a finite point, a non-negative speed.
fn check_push(p: &Push, path: &str) -> Result<(), ScenarioError> {
    let n = p.axis.norm();
    if !(n.is_finite() && (n - 1.0).abs() < 1e-6) {
        return Err(err(
            format!("{path}.axis"),
            format!("must be a unit vector, norm {n}"),
        ));
    }
    if let Some(pt) = p.point_m {
        finite_vec(format!("{path}.point_m"), &pt)?;
    }
    non_negative(format!("{path}.speed_mps"), p.speed_mps)
}
