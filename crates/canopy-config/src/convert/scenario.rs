//! The scenario proper: aero models, parts, bodies, lines, nodes, events, observers and limits,
//! names resolved to ids.

use super::*;

/// Builds the scenario section by section, in the file's order of dependence (a section only
/// names what an earlier one defined), so the first error reported is the same whichever
/// sections are wrong.
pub(super) fn convert(ctx: &Ctx, raw: &RawScenario) -> ConfigResult<Scenario> {
    let planet = planet(ctx, &raw.planet)?;
    let atmosphere = atmosphere(ctx, &raw.atmosphere)?;
    let mut sc = Scenario::new(&raw.name, planet, atmosphere);
    for (name, a) in &raw.aero.0 {
        let m = aero(ctx, &format!("aero.{name}"), a)?;
        sc.add_aero(name, m);
    }
    for (name, p) in &raw.parts.0 {
        sc.add_part(part(ctx, name, p)?);
    }
    let ids = Ids { ctx, raw };
    for (name, b) in &raw.bodies.0 {
        let spec = body(&ids, name, b, &sc.planet)?;
        sc.add_body(spec);
    }
    for (name, n) in &raw.nodes.0 {
        let base = format!("nodes.{name}");
        sc.add_node(NodeSpec {
            name: name.clone(),
            initial_part: ids.part(&format!("{base}.part"), &n.part)?,
            initial_point_m: ctx.vec(&format!("{base}.point_m"), n.point_m)?,
        });
    }
    for (name, l) in &raw.lines.0 {
        sc.add_line(line(&ids, name, l)?);
    }
    for (name, e) in &raw.events.0 {
        sc.add_event(event(&ids, name, e)?);
    }
    observers(&ids, &raw.observers, &mut sc)?;
    if let Some(m) = &raw.integrator {
        (sc.method, sc.atol_by_kind) = method(m);
    }
    if let Some(l) = &raw.limits {
        let d = Limits::default();
        sc.limits = Limits {
            final_time_s: l.final_time_s.unwrap_or(d.final_time_s),
            max_steps: l.max_steps.unwrap_or(d.max_steps),
            event_time_tolerance_s: l.event_time_tolerance_s.unwrap_or(d.event_time_tolerance_s),
            max_time_s: l.max_time_s,
            max_wall_s: l.max_wall_s,
        };
        sc.start_time_s = ctx.finite("limits.start_time_s", l.start_time_s.unwrap_or(0.0))?;
    }
    if let Some(g) = &raw.guidance {
        let body = ids.body("guidance.body", &g.body)?;
        let end = ids.event("guidance.reference_end", &g.reference_end)?;
        let separation_event = g
            .separation
            .as_ref()
            .map(|r| ids.event("guidance.separation.event", &r.event))
            .transpose()?;
        sc.guidance = Some(super::guidance::guidance(
            ctx,
            g,
            body,
            end,
            separation_event,
        )?);
    }
    Ok(sc)
}

/// A part: finite mass and centre of mass, and its inertia as a diagonal or a full matrix.
fn part(ctx: &Ctx, name: &str, p: &RawPart) -> ConfigResult<Part> {
    let base = format!("parts.{name}");
    Ok(Part {
        name: name.to_string(),
        mass_kg: ctx.finite(&format!("{base}.mass_kg"), p.mass_kg)?,
        cm_m: ctx.vec(&format!("{base}.cm_m"), p.cm_m.unwrap_or([0.0; 3]))?,
        inertia_kg_m2: inertia(ctx, &format!("{base}.inertia_kg_m2"), &p.inertia_kg_m2)?,
        deployed_inertia_kg_m2: p
            .deployed_inertia_kg_m2
            .as_ref()
            .map(|i| inertia(ctx, &format!("{base}.deployed_inertia_kg_m2"), i))
            .transpose()?,
    })
}

/// An inertia tensor written as its diagonal or as a full matrix.
fn inertia(ctx: &Ctx, path: &str, raw: &RawInertia) -> ConfigResult<Mat3> {
    Ok(match raw {
        RawInertia::Diagonal(d) => Mat3::from_diagonal(&ctx.vec(path, *d)?),
        RawInertia::Full(m) => {
            let mut out = Mat3::zeros();
            for (i, row) in m.iter().enumerate() {
                for (j, v) in row.iter().enumerate() {
                    out[(i, j)] = ctx.finite(&format!("{path}[{i}][{j}]"), *v)?;
                }
            }
            out
        }
    })
}

/// Resolves the names the file uses to the ids of the things it defines; an unknown name is an
/// error at the field that gives it.
struct Ids<'a> {
    ctx: &'a Ctx<'a>,
    raw: &'a RawScenario,
}

impl Ids<'_> {
    /// The part named `name`, given at `path`.
    fn part(&self, path: &str, name: &str) -> ConfigResult<PartId> {
        lookup(&self.raw.parts.0, name)
            .map(PartId)
            .ok_or_else(|| self.ctx.err(path, format!("no part named `{name}`")))
    }

    /// The body named `name`, given at `path`.
    fn body(&self, path: &str, name: &str) -> ConfigResult<BodyId> {
        lookup(&self.raw.bodies.0, name)
            .map(BodyId)
            .ok_or_else(|| self.ctx.err(path, format!("no body named `{name}`")))
    }

    /// The line named `name`, given at `path`.
    fn line(&self, path: &str, name: &str) -> ConfigResult<LineId> {
        lookup(&self.raw.lines.0, name)
            .map(LineId)
            .ok_or_else(|| self.ctx.err(path, format!("no line named `{name}`")))
    }

    /// The node named `name`, given at `path`.
    fn node(&self, path: &str, name: &str) -> ConfigResult<NodeId> {
        lookup(&self.raw.nodes.0, name)
            .map(NodeId)
            .ok_or_else(|| self.ctx.err(path, format!("no node named `{name}`")))
    }

    /// The event named `name`, given at `path`.
    fn event(&self, path: &str, name: &str) -> ConfigResult<EventId> {
        lookup(&self.raw.events.0, name)
            .map(EventId)
            .ok_or_else(|| self.ctx.err(path, format!("no event named `{name}`")))
    }

    /// The aerodynamic model named `name`, given at `path`.
    fn aero(&self, path: &str, name: &str) -> ConfigResult<AeroId> {
        lookup(&self.raw.aero.0, name)
            .map(AeroId)
            .ok_or_else(|| self.ctx.err(path, format!("no aero model named `{name}`")))
    }
}

/// A body: its parts, degrees of freedom, models, sizes and initial state (inertial, on
/// `planet`).
fn body(ids: &Ids, name: &str, b: &RawBody, planet: &Planet) -> ConfigResult<BodySpec> {
    let ctx = ids.ctx;
    let base = format!("bodies.{name}");
    let parts = b
        .parts
        .iter()
        .enumerate()
        .map(|(i, p)| ids.part(&format!("{base}.parts[{i}]"), p))
        .collect::<ConfigResult<Vec<_>>>()?;
    let dof = match b.dof {
        6 => Dof::Six,
        3 => Dof::Three,
        d => return Err(ctx.err(&format!("{base}.dof"), format!("must be 3 or 6, got {d}"))),
    };
    let aero = b
        .aero
        .as_ref()
        .map(|a| ids.aero(&format!("{base}.aero"), a))
        .transpose()?;
    let controller = b
        .controller
        .as_ref()
        .map(|c| controller(ctx, &format!("{base}.controller"), c))
        .transpose()?;
    let propulsion = b.propulsion.as_ref().map(|p| TerminalDescentSpec {
        max_thrust_n: p.max_thrust_n,
        touchdown_speed_mps: p.touchdown_speed_mps,
        braking_accel_mps2: p.braking_accel_mps2,
        velocity_gain_per_s: p.velocity_gain_per_s,
        enabled: p.enabled,
    });
    let initial = b
        .initial
        .as_ref()
        .map(|i| initial_state(ctx, &base, planet, i))
        .transpose()?;
    Ok(BodySpec {
        name: name.to_string(),
        parts,
        dof,
        aero,
        bounding_radius_m: ctx.finite(&format!("{base}.bounding_radius_m"), b.bounding_radius_m)?,
        shape: b
            .shape
            .as_ref()
            .map(|s| super::recontact::shape(ctx, &format!("{base}.shape"), s))
            .transpose()?,
        touchdown_height_m: ctx
            .finite(&format!("{base}.touchdown_height_m"), b.touchdown_height_m)?,
        initial,
        controller,
        propulsion,
    })
}

/// A line: its tension law (linear or tabulated), then its ends and length.
fn line(ids: &Ids, name: &str, l: &RawLine) -> ConfigResult<LineSpec> {
    let ctx = ids.ctx;
    let base = format!("lines.{name}");
    let end = |which: &str, e: &RawEnd| -> ConfigResult<Endpoint> {
        let p = format!("{base}.{which}");
        match (&e.part, &e.point_m, &e.node) {
            (Some(part), point, None) => Ok(Endpoint::Part {
                part: ids.part(&format!("{p}.part"), part)?,
                point_m: ctx.vec(&format!("{p}.point_m"), point.unwrap_or([0.0; 3]))?,
            }),
            (None, None, Some(node)) => Ok(Endpoint::Node(ids.node(&format!("{p}.node"), node)?)),
            _ => Err(ctx.err(&p, "an end is either `part` (with `point_m`) or `node`")),
        }
    };
    let law = match (
        l.stiffness_n_per_m,
        l.damping_n_s_per_m,
        &l.stiffness_table,
        &l.damping_table,
    ) {
        (Some(k), c, None, None) => TensionLaw::Linear {
            stiffness_n_per_m: ctx.finite(&format!("{base}.stiffness_n_per_m"), k)?,
            damping_n_s_per_m: ctx
                .finite(&format!("{base}.damping_n_s_per_m"), c.unwrap_or(0.0))?,
        },
        (None, None, Some(k), Some(c)) => TensionLaw::Tabulated {
            stiffness_n_per_m: ctx.table1(&format!("{base}.stiffness_table"), k, 1.0, 1.0)?,
            damping_n_s_per_m: ctx.table1(&format!("{base}.damping_table"), c, 1.0, 1.0)?,
        },
        _ => {
            return Err(ctx.err(
                &base,
                "give `stiffness_n_per_m` (and `damping_n_s_per_m`) for a linear line, or `stiffness_table` and `damping_table` for a nonlinear one",
            ));
        }
    };
    Ok(LineSpec {
        name: name.to_string(),
        a: end("a", &l.a)?,
        b: end("b", &l.b)?,
        unstretched_length_m: ctx.finite(
            &format!("{base}.unstretched_length_m"),
            l.unstretched_length_m,
        )?,
        law,
        connected: l.connected,
    })
}

/// An event: its trigger and backup trigger, the event it waits for, then its actions in order.
fn event(ids: &Ids, name: &str, e: &RawEvent) -> ConfigResult<EventSpec> {
    let base = format!("events.{name}");
    let primary = trigger(ids, &e.trigger, format!("{base}.trigger"))?;
    let backup = e
        .backup_trigger
        .as_ref()
        .map(|t| trigger(ids, t, format!("{base}.backup_trigger")))
        .transpose()?;
    let armed_by = e
        .after
        .as_ref()
        .map(|a| ids.event(&format!("{base}.after"), a))
        .transpose()?;
    let mut actions = Vec::new();
    for (i, a) in e.actions.iter().enumerate() {
        actions.push(action(ids, &format!("{base}.actions[{i}]"), a)?);
    }
    Ok(EventSpec {
        name: name.to_string(),
        trigger: primary,
        backup,
        armed_by,
        actions,
    })
}

/// A trigger at `tp`: the quantity it watches (with the body, event or line that quantity
/// needs), then its one threshold, `below` or `above`.
fn trigger(ids: &Ids, t: &RawTrigger, tp: String) -> ConfigResult<Trigger> {
    let ctx = ids.ctx;
    let need_body = || -> ConfigResult<BodyId> {
        let b = t
            .body
            .as_ref()
            .ok_or_else(|| ctx.err(&tp, format!("quantity `{}` needs `body`", t.quantity)))?;
        ids.body(&format!("{tp}.body"), b)
    };
    let quantity = match t.quantity.as_str() {
        "time" => Quantity::Time,
        "time_since" => {
            let ev = t
                .event
                .as_ref()
                .ok_or_else(|| ctx.err(&tp, "quantity `time_since` needs `event`"))?;
            Quantity::TimeSince(ids.event(&format!("{tp}.event"), ev)?)
        }
        "mach" => Quantity::Mach(need_body()?),
        "dynamic_pressure_pa" => Quantity::DynamicPressure(need_body()?),
        "altitude_agl_m" => Quantity::AltitudeAgl(need_body()?),
        "altitude_m" => Quantity::Altitude(need_body()?),
        "airspeed_mps" => Quantity::Airspeed(need_body()?),
        "radius_m" => Quantity::Radius(need_body()?),
        "navigated_speed_mps" => Quantity::NavigatedSpeed(need_body()?),
        "range_to_go_m" => Quantity::RangeToGo(need_body()?),
        "line_extension_m" => {
            let l = t
                .line
                .as_ref()
                .ok_or_else(|| ctx.err(&tp, "quantity `line_extension_m` needs `line`"))?;
            Quantity::LineExtension(ids.line(&format!("{tp}.line"), l)?)
        }
        other => {
            return Err(ctx.err(
                &format!("{tp}.quantity"),
                format!(
                    "unknown quantity `{other}`; expected one of time, time_since, mach, dynamic_pressure_pa, altitude_agl_m, altitude_m, airspeed_mps, radius_m, navigated_speed_mps, range_to_go_m, line_extension_m"
                ),
            ));
        }
    };
    let (direction, threshold) = match (t.below, t.above) {
        (Some(v), None) => (Direction::Falling, ctx.finite(&format!("{tp}.below"), v)?),
        (None, Some(v)) => (Direction::Rising, ctx.finite(&format!("{tp}.above"), v)?),
        _ => return Err(ctx.err(&tp, "give exactly one of `below` or `above`")),
    };
    Ok(Trigger {
        quantity,
        direction,
        threshold,
    })
}

/// One action at `ap`, the names it gives resolved.
fn action(ids: &Ids, ap: &str, a: &RawAction) -> ConfigResult<Action> {
    let ctx = ids.ctx;
    Ok(match a {
        RawAction::Detach {
            from,
            body,
            push: p,
        } => Action::Detach {
            from: ids.body(&format!("{ap}.detach.from"), from)?,
            body: ids.body(&format!("{ap}.detach.body"), body)?,
            push: p
                .as_ref()
                .map(|p| push(ctx, p, &format!("{ap}.detach.push")))
                .transpose()?,
        },
        RawAction::Separate { a, b, push: p } => Action::Separate {
            a: ids.body(&format!("{ap}.separate.a"), a)?,
            b: ids.body(&format!("{ap}.separate.b"), b)?,
            push: push(ctx, p, &format!("{ap}.separate.push"))?,
        },
        RawAction::StartInflation(b) => {
            Action::StartInflation(ids.body(&format!("{ap}.start_inflation"), b)?)
        }
        RawAction::AlignToLine { body, line } => Action::AlignToLine {
            body: ids.body(&format!("{ap}.align_to_line.body"), body)?,
            line: ids.line(&format!("{ap}.align_to_line.line"), line)?,
        },
        RawAction::DeployInertia(p) => {
            Action::DeployInertia(ids.part(&format!("{ap}.deploy_inertia"), p)?)
        }
        RawAction::ConnectLine(l) => {
            Action::ConnectLine(ids.line(&format!("{ap}.connect_line"), l)?)
        }
        RawAction::CutLine(l) => Action::CutLine(ids.line(&format!("{ap}.cut_line"), l)?),
        RawAction::SetAero { body, aero } => Action::SetAero(
            ids.body(&format!("{ap}.set_aero.body"), body)?,
            aero.as_ref()
                .map(|m| ids.aero(&format!("{ap}.set_aero.aero"), m))
                .transpose()?,
        ),
        RawAction::Controller { body, enabled } => {
            Action::SetController(ids.body(&format!("{ap}.controller.body"), body)?, *enabled)
        }
        RawAction::Propulsion { body, enabled } => {
            Action::SetPropulsion(ids.body(&format!("{ap}.propulsion.body"), body)?, *enabled)
        }
        RawAction::SetIntegrator(m) => {
            let (method, atol_by_kind) = method(m);
            Action::SetIntegrator {
                method,
                atol_by_kind,
            }
        }
        RawAction::EndRun => Action::EndRun,
    })
}

/// A separation push at `pp`: its axis made a unit vector (a zero axis refused), an optional
/// point, a speed.
fn push(ctx: &Ctx, p: &RawPush, pp: &str) -> ConfigResult<Push> {
    let axis = ctx.vec(&format!("{pp}.axis"), p.axis)?;
    let n = axis.norm();
    if !(n > 0.0) {
        return Err(ctx.err(&format!("{pp}.axis"), "must not be zero"));
    }
    Ok(Push {
        point_m: p
            .point_m
            .map(|v| ctx.vec(&format!("{pp}.point_m"), v))
            .transpose()?,
        axis: axis / n,
        speed_mps: ctx.finite(&format!("{pp}.speed_mps"), p.speed_mps)?,
    })
}

/// The observers block into `sc.observers`: line observers, deploys, pairs, the recontact
/// settings and the touchdown reference (degrees to radians).
fn observers(ids: &Ids, ob: &RawObservers, sc: &mut Scenario) -> ConfigResult<()> {
    let ctx = ids.ctx;
    for (i, l) in ob.lines.iter().enumerate() {
        let p = format!("observers.lines[{i}]");
        sc.observers.lines.push(LineObserver {
            line: ids.line(&format!("{p}.line"), &l.line)?,
            chute: ids.body(&format!("{p}.chute"), &l.chute)?,
            snatch_window_s: ctx.finite(&format!("{p}.snatch_window_s"), l.snatch_window_s)?,
        });
    }
    for (i, d) in ob.deploys.iter().enumerate() {
        sc.observers
            .deploys
            .push(ids.body(&format!("observers.deploys[{i}]"), d)?);
    }
    for (i, [a, b]) in ob.pairs.iter().enumerate() {
        let p = format!("observers.pairs[{i}]");
        sc.observers.pairs.push((
            ids.body(&format!("{p}[0]"), a)?,
            ids.body(&format!("{p}[1]"), b)?,
        ));
    }
    if let Some(r) = &ob.recontact {
        sc.observers.recontact = super::recontact::spec(ctx, r)?;
    }
    if let Some(r) = &ob.touchdown_reference {
        let p = "observers.touchdown_reference";
        sc.observers.touchdown_reference = Some(TouchdownReference {
            latitude_rad: ctx
                .finite(&format!("{p}.latitude_deg"), r.latitude_deg)?
                .to_radians(),
            longitude_rad: ctx
                .finite(&format!("{p}.longitude_deg"), r.longitude_deg)?
                .to_radians(),
            azimuth_rad: ctx
                .finite(&format!("{p}.azimuth_deg"), r.azimuth_deg)?
                .to_radians(),
        });
    }
    Ok(())
}

/// An integration method and its tolerances by kind (none when no kind is given), from the
/// `integrator` block or a `set_integrator` action (checked by `Scenario::validate`).
fn method(m: &RawIntegrator) -> (Method, Option<canopy_sim::AbsoluteTolerances>) {
    match m {
        RawIntegrator::Dopri5(a) | RawIntegrator::Ros34pw2(a) | RawIntegrator::Rk43(a) => {
            let kinds = [
                a.atol_position_m,
                a.atol_velocity_mps,
                a.atol_attitude,
                a.atol_rate_radps,
            ];
            let or_atol = |k: Option<f64>| k.unwrap_or(a.atol);
            let by_kind =
                kinds
                    .iter()
                    .any(|k| k.is_some())
                    .then(|| canopy_sim::AbsoluteTolerances {
                        position_m: or_atol(a.atol_position_m),
                        velocity_mps: or_atol(a.atol_velocity_mps),
                        attitude: or_atol(a.atol_attitude),
                        rate_radps: or_atol(a.atol_rate_radps),
                    });
            let default = Adaptive::default();
            let settings = Adaptive {
                rtol: a.rtol,
                atol: a.atol,
                initial_step_s: a.initial_step_s.unwrap_or(default.initial_step_s),
                min_step_s: a.min_step_s.unwrap_or(default.min_step_s),
                max_step_s: a.max_step_s.unwrap_or(default.max_step_s),
            };
            let method = match m {
                RawIntegrator::Ros34pw2(_) => Method::RosenbrockW(settings),
                RawIntegrator::Rk43(_) => Method::Rk43(settings),
                _ => Method::DormandPrince(settings),
            };
            (method, by_kind)
        }
        RawIntegrator::Rk4 { step_s } => (Method::Rk4 { step_s: *step_s }, None),
    }
}
