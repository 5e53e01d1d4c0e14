//! Validation of a scenario: every reference resolves, every number is in range, every name is
//! unique, and the event structure can run. Errors name the offending field by path.

use super::*;
use crate::math::is_positive_definite;

fn err(path: impl Into<String>, message: impl Into<String>) -> ScenarioError {
    ScenarioError {
        path: path.into(),
        message: message.into(),
    }
}

fn positive(path: String, v: f64) -> Result<(), ScenarioError> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(err(path, format!("must be > 0, got {v}")))
    }
}

/// An integration method's settings, under `prefix` (`integrator`, or an action's).
fn check_method(
    prefix: &str,
    method: &Method,
    atol_by_kind: Option<&crate::integrator::AbsoluteTolerances>,
) -> Result<(), ScenarioError> {
    let field = |f: &str| format!("{prefix}.{f}");
    match *method {
        Method::DormandPrince(a) | Method::RosenbrockW(a) | Method::Rk43(a) => {
            positive(field("rtol"), a.rtol)?;
            positive(field("atol"), a.atol)?;
            if let Some(k) = atol_by_kind {
                positive(field("atol_position_m"), k.position_m)?;
                positive(field("atol_velocity_mps"), k.velocity_mps)?;
                positive(field("atol_attitude"), k.attitude)?;
                positive(field("atol_rate_radps"), k.rate_radps)?;
            }
            positive(field("initial_step_s"), a.initial_step_s)?;
            positive(field("min_step_s"), a.min_step_s)?;
            positive(field("max_step_s"), a.max_step_s)?;
            if a.min_step_s > a.max_step_s {
                return Err(err(field("min_step_s"), "must not exceed max_step_s"));
            }
        }
        Method::Rk4 { step_s } => positive(field("step_s"), step_s)?,
    }
    Ok(())
}

fn non_negative(path: String, v: f64) -> Result<(), ScenarioError> {
    if v >= 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(err(path, format!("must be >= 0, got {v}")))
    }
}

fn finite_vec(path: String, v: &Vec3) -> Result<(), ScenarioError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(err(path, "must be finite"))
    }
}

impl Scenario {
    /// Whether body `b` ever flies with a parachute model: its own `aero`, or one a `set_aero`
    /// action of any event gives it. Only called once `b` and the models are known to exist.
    fn can_be_parachute(&self, b: BodyId) -> bool {
        let is_chute = |m: Option<AeroId>| {
            m.and_then(|m| self.aero_models.get(m.0))
                .is_some_and(|(_, model)| matches!(model, AeroModel::Parachute(_)))
        };
        is_chute(self.bodies[b.0].aero)
            || self
                .events
                .iter()
                .flat_map(|e| &e.actions)
                .any(|a| match a {
                    Action::SetAero(body, m) => *body == b && is_chute(*m),
                    _ => false,
                })
    }

    /// Checks every physical and referential constraint; a scenario that passes cannot make
    /// the simulator index out of range.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let np = self.parts.len();
        let nb = self.bodies.len();
        let nl = self.lines.len();
        let nn = self.nodes.len();
        let ne = self.events.len();
        let na = self.aero_models.len();
        unique(self.parts.iter().map(|p| p.name.as_str()), "parts")?;
        unique(self.bodies.iter().map(|p| p.name.as_str()), "bodies")?;
        unique(self.lines.iter().map(|p| p.name.as_str()), "lines")?;
        unique(self.nodes.iter().map(|p| p.name.as_str()), "nodes")?;
        unique(self.events.iter().map(|p| p.name.as_str()), "events")?;
        if let Some(g) = &self.guidance {
            let gerr = |f: &str, m: &str| ScenarioError {
                path: format!("guidance.{f}"),
                message: m.to_string(),
            };
            if g.body.0 >= nb || self.bodies[g.body.0].controller.is_none() {
                return Err(gerr("body", "must name a body with an attitude controller"));
            }
            if g.reference_end.0 >= ne {
                return Err(gerr("reference_end", "must name an event"));
            }
            let p = &g.params;
            let positive = [
                ("lod_onboard", p.lod_onboard),
                ("rate_hz", 1.0 / p.period_s),
                ("circular_speed_mps", p.circular_speed_mps),
                ("heading_alignment_mps", p.heading_alignment_mps),
            ];
            for (f, v) in positive {
                if !(v > 0.0 && v.is_finite()) {
                    return Err(gerr(f, "must be > 0"));
                }
            }
            let [lo, hi] = g.range_trigger_window_mps;
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(gerr(
                    "range_trigger_window_mps",
                    "must be [low, high] with low < high",
                ));
            }
            if let Some(rule) = &g.separation {
                check_separation_rule(self, g, rule)?;
            }
        }
        for p in &self.parts {
            let base = format!("parts.{}", p.name);
            positive(format!("{base}.mass_kg"), p.mass_kg)?;
            finite_vec(format!("{base}.cm_m"), &p.cm_m)?;
            if !p.inertia_kg_m2.iter().all(|x| x.is_finite())
                || !is_positive_definite(&p.inertia_kg_m2)
            {
                return Err(err(
                    format!("{base}.inertia_kg_m2"),
                    "must be symmetric positive definite",
                ));
            }
        }
        let mut owner_at_start: Vec<Option<usize>> = vec![None; np];
        for (bi, b) in self.bodies.iter().enumerate() {
            let base = format!("bodies.{}", b.name);
            if b.parts.is_empty() {
                return Err(err(
                    format!("{base}.parts"),
                    "a body needs at least one part",
                ));
            }
            for p in &b.parts {
                if p.0 >= np {
                    return Err(err(
                        format!("{base}.parts"),
                        format!("unknown part index {}", p.0),
                    ));
                }
                if b.initial.is_some() {
                    if let Some(o) = owner_at_start[p.0] {
                        return Err(err(
                            format!("{base}.parts"),
                            format!(
                                "part '{}' is already carried by '{}' at the start",
                                self.parts[p.0].name, self.bodies[o].name
                            ),
                        ));
                    }
                    owner_at_start[p.0] = Some(bi);
                }
            }
            non_negative(format!("{base}.bounding_radius_m"), b.bounding_radius_m)?;
            if let Some(shape) = &b.shape {
                shape
                    .check()
                    .map_err(|(field, message)| err(format!("{base}.shape.{field}"), message))?;
            }
            non_negative(format!("{base}.touchdown_height_m"), b.touchdown_height_m)?;
            if let Some(a) = b.aero
                && a.0 >= na
            {
                return Err(err(format!("{base}.aero"), "unknown aerodynamic model"));
            }
            if let Some(s) = &b.initial {
                finite_vec(format!("{base}.initial.position_m"), &s.position_m)?;
                finite_vec(format!("{base}.initial.velocity_mps"), &s.velocity_mps)?;
                finite_vec(format!("{base}.initial.rate_radps"), &s.rate_radps)?;
                let n = s.attitude.norm();
                if !(n.is_finite() && (n - 1.0).abs() < 1e-6) {
                    return Err(err(
                        format!("{base}.initial.attitude"),
                        format!("must be a unit quaternion, norm {n}"),
                    ));
                }
            }
            if let Some(c) = &b.controller {
                for (name, v) in [
                    ("deadband_rad", c.deadband_rad),
                    ("rate_limit_radps", c.rate_limit_radps),
                    ("torque_nm", c.torque_nm),
                ] {
                    if !v.iter().all(|x| *x >= 0.0 && x.is_finite()) {
                        return Err(err(
                            format!("{base}.controller.{name}"),
                            "must be >= 0 on every axis",
                        ));
                    }
                }
                if !c
                    .rate_deadband_radps
                    .iter()
                    .all(|x| *x > 0.0 && x.is_finite())
                {
                    return Err(err(
                        format!("{base}.controller.rate_deadband_radps"),
                        "must be > 0 on every axis",
                    ));
                }
                if b.dof == Dof::Three {
                    return Err(err(
                        format!("{base}.controller"),
                        "a 3DOF body has no attitude to control",
                    ));
                }
            }
            if let Some(p) = &b.propulsion {
                positive(format!("{base}.propulsion.max_thrust_n"), p.max_thrust_n)?;
                positive(
                    format!("{base}.propulsion.touchdown_speed_mps"),
                    p.touchdown_speed_mps,
                )?;
                positive(
                    format!("{base}.propulsion.braking_accel_mps2"),
                    p.braking_accel_mps2,
                )?;
                positive(
                    format!("{base}.propulsion.velocity_gain_per_s"),
                    p.velocity_gain_per_s,
                )?;
            }
        }
        if !self.bodies.iter().any(|b| b.initial.is_some()) {
            return Err(err(
                "bodies",
                "at least one body must have an initial state",
            ));
        }
        for (i, (name, m)) in self.aero_models.iter().enumerate() {
            let base = format!("aero.{name}");
            let _ = i;
            match m {
                AeroModel::Rigid(r) => {
                    positive(format!("{base}.reference_area_m2"), r.reference_area_m2)?;
                    positive(format!("{base}.reference_length_m"), r.reference_length_m)?;
                    finite_vec(format!("{base}.moment_reference_m"), &r.moment_reference_m)?;
                }
                AeroModel::Parachute(p) => {
                    positive(format!("{base}.reference_area_m2"), p.reference_area_m2)?;
                    positive(format!("{base}.diameter_m"), p.diameter_m)?;
                    positive(format!("{base}.inflation.exponent"), p.inflation.exponent)?;
                    match p.inflation.fill {
                        crate::aero::FillTime::Fixed(t) => {
                            positive(format!("{base}.inflation.fill_time_s"), t)?
                        }
                        crate::aero::FillTime::FillConstant(n) => {
                            positive(format!("{base}.inflation.fill_constant"), n)?
                        }
                    }
                    if let Some(o) = &p.inflation.overshoot {
                        positive(
                            format!("{base}.inflation.overshoot.peak_ratio"),
                            o.peak_ratio,
                        )?;
                        positive(
                            format!("{base}.inflation.overshoot.decay_fill_times"),
                            o.decay_fill_times,
                        )?;
                    }
                    finite_vec(format!("{base}.pressure_center_m"), &p.pressure_center_m)?;
                }
            }
        }
        for n in &self.nodes {
            if n.initial_part.0 >= np {
                return Err(err(
                    format!("nodes.{}.initial_part", n.name),
                    "unknown part",
                ));
            }
        }
        for l in &self.lines {
            let base = format!("lines.{}", l.name);
            positive(
                format!("{base}.unstretched_length_m"),
                l.unstretched_length_m,
            )?;
            match &l.law {
                TensionLaw::Linear {
                    stiffness_n_per_m,
                    damping_n_s_per_m,
                } => {
                    positive(format!("{base}.stiffness_n_per_m"), *stiffness_n_per_m)?;
                    non_negative(format!("{base}.damping_n_s_per_m"), *damping_n_s_per_m)?;
                }
                TensionLaw::Tabulated {
                    stiffness_n_per_m,
                    damping_n_s_per_m,
                } => {
                    if stiffness_n_per_m.y().iter().any(|k| !(*k > 0.0)) {
                        return Err(err(
                            format!("{base}.stiffness_n_per_m"),
                            "every tabulated stiffness must be > 0",
                        ));
                    }
                    if damping_n_s_per_m.y().iter().any(|c| !(*c >= 0.0)) {
                        return Err(err(
                            format!("{base}.damping_n_s_per_m"),
                            "every tabulated damping must be >= 0",
                        ));
                    }
                }
            }
            let mut node_ends = 0;
            for (end, e) in [("a", l.a), ("b", l.b)] {
                match e {
                    Endpoint::Part { part, point_m } => {
                        if part.0 >= np {
                            return Err(err(
                                format!("{base}.{end}"),
                                "attached to a part that does not exist",
                            ));
                        }
                        finite_vec(format!("{base}.{end}.point_m"), &point_m)?;
                    }
                    Endpoint::Node(n) => {
                        if n.0 >= nn {
                            return Err(err(
                                format!("{base}.{end}"),
                                "attached to a node that does not exist",
                            ));
                        }
                        node_ends += 1;
                    }
                }
            }
            if node_ends == 2 {
                return Err(err(
                    base,
                    "a line may not join two nodes; put a body between them",
                ));
            }
            if let (Endpoint::Part { part: pa, .. }, Endpoint::Part { part: pb, .. }) = (l.a, l.b)
                && pa == pb
            {
                return Err(err(base, "both ends on the same part"));
            }
        }
        for (ni, n) in self.nodes.iter().enumerate() {
            let count = self
                .lines
                .iter()
                .filter(|l| l.a == Endpoint::Node(NodeId(ni)) || l.b == Endpoint::Node(NodeId(ni)))
                .count();
            if count == 0 {
                return Err(err(
                    format!("nodes.{}", n.name),
                    "no line is attached to this node",
                ));
            }
            if count > crate::line::MAX_NODE_LINES {
                return Err(err(
                    format!("nodes.{}", n.name),
                    format!(
                        "at most {} lines may join one node",
                        crate::line::MAX_NODE_LINES
                    ),
                ));
            }
        }
        let body_ok = |b: BodyId, path: String| -> Result<(), ScenarioError> {
            if b.0 < nb {
                Ok(())
            } else {
                Err(err(path, "names a body that does not exist"))
            }
        };
        let check_trigger =
            |ei: usize, trigger: &Trigger, tp: String| -> Result<(), ScenarioError> {
                if !trigger.threshold.is_finite() {
                    return Err(err(format!("{tp}.threshold"), "must be finite"));
                }
                match trigger.quantity {
                    Quantity::Time => {}
                    Quantity::TimeSince(x) => {
                        if x.0 >= ne {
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
                    | Quantity::Radius(b) => body_ok(b, tp.clone())?,
                    Quantity::NavigatedSpeed(b) | Quantity::RangeToGo(b) => {
                        if self.guidance.as_ref().is_none_or(|g| g.body != b) {
                            return Err(err(
                                tp.clone(),
                                "a navigated quantity needs the body to be the guidance's body",
                            ));
                        }
                    }
                    Quantity::LineExtension(l) => {
                        if l.0 >= nl {
                            return Err(err(tp.clone(), "names a line that does not exist"));
                        }
                    }
                }
                Ok(())
            };
        for (ei, e) in self.events.iter().enumerate() {
            let base = format!("events.{}", e.name);
            check_trigger(ei, &e.trigger, format!("{base}.trigger"))?;
            if let Some(b) = &e.backup {
                check_trigger(ei, b, format!("{base}.backup_trigger"))?;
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
                let path = format!("{base}.actions[{ai}]");
                match a {
                    Action::Detach { from, body, push } => {
                        body_ok(*from, path.clone())?;
                        body_ok(*body, path.clone())?;
                        if self.bodies[body.0].initial.is_some() {
                            return Err(err(
                                path,
                                format!(
                                    "'{}' flies from the start and cannot be detached",
                                    self.bodies[body.0].name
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
                        body_ok(*a, path.clone())?;
                        body_ok(*b, path.clone())?;
                        check_push(push, &path)?;
                    }
                    Action::StartInflation(b) => {
                        body_ok(*b, path.clone())?;
                        if !self.can_be_parachute(*b) {
                            return Err(err(
                                path,
                                format!(
                                    "'{}' has no parachute aerodynamics to inflate (neither its \
                                     `aero` nor any `set_aero` action gives it a parachute model)",
                                    self.bodies[b.0].name
                                ),
                            ));
                        }
                    }
                    Action::ConnectLine(l) | Action::CutLine(l) => {
                        if l.0 >= nl {
                            return Err(err(path, "names a line that does not exist"));
                        }
                    }
                    Action::SetAero(b, m) => {
                        body_ok(*b, path.clone())?;
                        if let Some(m) = m
                            && m.0 >= na
                        {
                            return Err(err(
                                path,
                                "names an aerodynamic model that does not exist",
                            ));
                        }
                    }
                    Action::SetController(b, _) => {
                        body_ok(*b, path.clone())?;
                        if self.bodies[b.0].controller.is_none() {
                            return Err(err(
                                path,
                                format!("'{}' has no controller", self.bodies[b.0].name),
                            ));
                        }
                    }
                    Action::SetPropulsion(b, _) => {
                        body_ok(*b, path.clone())?;
                        if self.bodies[b.0].propulsion.is_none() {
                            return Err(err(
                                path,
                                format!("'{}' has no propulsion", self.bodies[b.0].name),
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
            }
        }
        // armed_by must not form a cycle, or none of the cycle can fire
        for ei in 0..ne {
            let mut seen = vec![false; ne];
            let mut cur = Some(EventId(ei));
            while let Some(c) = cur {
                if seen[c.0] {
                    return Err(err(
                        format!("events.{}.after", self.events[ei].name),
                        "events wait on each other in a cycle and can never fire",
                    ));
                }
                seen[c.0] = true;
                cur = self.events[c.0].armed_by;
            }
        }
        for (i, o) in self.observers.lines.iter().enumerate() {
            if o.line.0 >= nl {
                return Err(err(
                    format!("observers.lines[{i}]"),
                    "names a line that does not exist",
                ));
            }
            body_ok(o.chute, format!("observers.lines[{i}].chute"))?;
            non_negative(
                format!("observers.lines[{i}].snatch_window_s"),
                o.snatch_window_s,
            )?;
        }
        for (i, b) in self.observers.deploys.iter().enumerate() {
            body_ok(*b, format!("observers.deploys[{i}]"))?;
        }
        for (i, (a, b)) in self.observers.pairs.iter().enumerate() {
            body_ok(*a, format!("observers.pairs[{i}]"))?;
            body_ok(*b, format!("observers.pairs[{i}]"))?;
            if a == b {
                return Err(err(
                    format!("observers.pairs[{i}]"),
                    "a pair needs two different bodies",
                ));
            }
        }
        let recontact = &self.observers.recontact;
        non_negative(
            "observers.recontact.arming_distance_m".into(),
            recontact.arming_distance_m,
        )?;
        positive(
            "observers.recontact.arming_time_s".into(),
            recontact.arming_time_s,
        )?;
        for (i, (a, b)) in recontact.ignore.iter().enumerate() {
            let known = |n: &str| self.body_id(n).is_some() || self.line_id(n).is_some();
            for name in [a, b] {
                if !known(name) {
                    return Err(err(
                        format!("observers.recontact.ignore[{i}]"),
                        format!("'{name}' is neither a body nor a line"),
                    ));
                }
            }
        }
        check_method("integrator", &self.method, self.atol_by_kind.as_ref())?;
        positive(
            "limits.event_time_tolerance_s".into(),
            self.limits.event_time_tolerance_s,
        )?;
        if !(self.limits.final_time_s > self.start_time_s) {
            return Err(err("limits.final_time_s", "must be after the start time"));
        }
        if self.limits.max_steps == 0 {
            return Err(err("limits.max_steps", "must be > 0"));
        }
        if let Some(t) = self.limits.max_time_s
            && !(t > self.start_time_s && t.is_finite())
        {
            return Err(err(
                "limits.max_time_s",
                format!("must be a finite time after the start time, got {t}"),
            ));
        }
        if let Some(w) = self.limits.max_wall_s {
            positive("limits.max_wall_s".into(), w)?;
        }
        Ok(())
    }
}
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

fn unique<'a>(names: impl Iterator<Item = &'a str>, what: &str) -> Result<(), ScenarioError> {
    let mut v: Vec<&str> = names.collect();
    v.sort_unstable();
    for w in v.windows(2) {
        if w[0] == w[1] {
            return Err(err(format!("{what}.{}", w[0]), "name used twice"));
        }
    }
    if let Some(e) = v.iter().find(|n| n.is_empty()) {
        return Err(err(format!("{what}.{e}"), "empty name"));
    }
    Ok(())
}

/// The separation rule sets an event's altitude threshold when that event is armed, and the
/// height it picks is the guided body's powered-descent profile: so the event must exist, wait
/// for another event, watch the guided body's height above ground falling, and the body must
/// have engines.
fn check_separation_rule(
    sc: &Scenario,
    g: &GuidanceSpec,
    rule: &SeparationRule,
) -> Result<(), ScenarioError> {
    let path = "guidance.separation";
    let Some(e) = sc.events.get(rule.event.0) else {
        return Err(err(format!("{path}.event"), "must name an event"));
    };
    if e.armed_by.is_none() {
        return Err(err(
            format!("{path}.event"),
            format!(
                "event `{}` needs `after:`: the rule chooses its altitude from the state when that event fires",
                e.name
            ),
        ));
    }
    if e.trigger.quantity != Quantity::AltitudeAgl(g.body)
        || e.trigger.direction != Direction::Falling
    {
        return Err(err(
            format!("{path}.event"),
            format!(
                "event `{}` must trigger on `altitude_agl_m` of the guidance's body, `below`",
                e.name
            ),
        ));
    }
    if sc.bodies[g.body.0].propulsion.is_none() {
        return Err(err(
            format!("{path}.event"),
            "the guidance's body needs `propulsion` (the rule uses its descent profile)",
        ));
    }
    let [lo, hi] = rule.altitude_agl_m;
    if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && lo < hi) {
        return Err(err(
            format!("{path}.altitude_agl_m"),
            format!("must be [low, high] with 0 <= low < high, got [{lo}, {hi}]"),
        ));
    }
    Ok(())
}
