//! The discrete changes events make: splitting a body, impulsive separations, inflation starts,
//! line connections, switches, and landing.

use super::Simulation;
use super::dynamics::landed_air;
use super::state::{Landed, body_offset};
use crate::aero::AeroModel;
use crate::math::{Mat3, Quat, Vec3, set_vec3, skew, vec3_at};
use crate::output::{DeployConditions, EndReason, Touchdown};
use crate::planet::Geodetic;
use crate::scenario::{Action, BodyId, Dof, Endpoint, Push};
use crate::sim::state::InflationStart;

impl Simulation {
    /// Holds body `b` fixed to the planet where it is, and records its touchdown.
    pub(super) fn land(&mut self, b: usize) {
        let body = &self.eval.bodies[b];
        let planet = &self.scenario.planet;
        let f2i = planet.fixed_to_inertial(self.t);
        let v_ground = body.velocity - planet.corotation_velocity(&body.position);
        let geo = planet.geodetic(self.t, &body.position);
        let (downrange_m, crossrange_m) = match &self.reference {
            Some(r) => planet.downrange_crossrange(
                &Geodetic {
                    latitude_rad: r.latitude_rad,
                    longitude_rad: r.longitude_rad,
                    altitude_m: 0.0,
                },
                r.azimuth_rad,
                &geo,
            ),
            None => (f64::NAN, f64::NAN),
        };
        self.touchdowns.push(Touchdown {
            body: self.scenario.bodies[b].name.clone(),
            time_s: self.t,
            latitude_rad: geo.latitude_rad,
            longitude_rad: geo.longitude_rad,
            downrange_m,
            crossrange_m,
            speed_mps: v_ground.norm(),
        });
        let position_fixed = f2i.transpose() * body.position;
        let air = landed_air(&self.scenario, self.t, &position_fixed);
        self.discrete.bodies[b].landed = Some(Landed {
            position_fixed,
            attitude_fixed: f2i.transpose() * body.rotation,
            air,
        });
    }

    /// Applies one action; the error says why it could not be.
    pub(super) fn apply(&mut self, action: &Action) -> Result<(), String> {
        match action {
            Action::Detach { from, body, push } => self.detach(*from, *body, push.as_ref()),
            Action::Separate { a, b, push } => {
                if !self.discrete.bodies[a.0].flying() || !self.discrete.bodies[b.0].flying() {
                    return Err("both bodies must be flying to separate".into());
                }
                self.push_apart(a.0, b.0, push);
                Ok(())
            }
            Action::StartInflation(b) => {
                let status = &self.discrete.bodies[b.0];
                if !status.active {
                    return Err(format!(
                        "'{}' is not flying",
                        self.scenario.bodies[b.0].name
                    ));
                }
                let Some(AeroModel::Parachute(chute)) =
                    status.aero.map(|a| &self.scenario.aero_models[a.0].1)
                else {
                    return Err(format!(
                        "'{}' has no parachute aerodynamics to inflate",
                        self.scenario.bodies[b.0].name
                    ));
                };
                let fill_time_s = chute
                    .inflation
                    .fill_time_s(chute.diameter_m, self.eval.bodies[b.0].airspeed_mps);
                self.discrete.bodies[b.0].inflation = Some(InflationStart {
                    line_stretch_time_s: self.t,
                    fill_time_s,
                });
                Ok(())
            }
            Action::AlignToLine { body, line } => self.align_to_line(body.0, line.0),
            Action::DeployInertia(part) => self.deploy_inertia(part.0),
            Action::ConnectLine(l) => {
                self.discrete.line_connected[l.0] = true;
                Ok(())
            }
            Action::CutLine(l) => {
                self.discrete.line_connected[l.0] = false;
                Ok(())
            }
            Action::SetAero(b, m) => {
                self.discrete.bodies[b.0].aero = *m;
                Ok(())
            }
            Action::SetController(b, on) => {
                self.discrete.bodies[b.0].controller_on = *on;
                Ok(())
            }
            Action::SetPropulsion(b, on) => {
                self.discrete.bodies[b.0].propulsion_on = *on;
                Ok(())
            }
            Action::SetIntegrator {
                method,
                atol_by_kind,
            } => {
                // the live set and the step are reset after every event's actions
                self.solver.set_method(*method);
                super::state::set_tolerances(
                    &mut self.solver,
                    self.scenario.bodies.len(),
                    *atol_by_kind,
                );
                Ok(())
            }
            Action::EndRun => {
                self.end = Some(EndReason::EndEvent(
                    self.events
                        .last()
                        .map(|e| e.name.clone())
                        .unwrap_or_default(),
                ));
                Ok(())
            }
        }
    }

    /// Splits `child`'s parts off `parent`: each piece keeps the rigid motion of the whole,
    /// then the optional push separates them. Records deploy conditions for observed chutes.
    fn detach(&mut self, parent: BodyId, child: BodyId, push: Option<&Push>) -> Result<(), String> {
        let (p, c) = (parent.0, child.0);
        let names = |i: usize| &self.scenario.bodies[i].name;
        if !self.discrete.bodies[p].flying() {
            return Err(format!("'{}' is not flying", names(p)));
        }
        if self.discrete.bodies[c].active {
            return Err(format!("'{}' is already flying", names(c)));
        }
        let take = self.scenario.bodies[c].parts.clone();
        for part in &take {
            if self.discrete.owner[part.0] != Some(parent) {
                return Err(format!(
                    "part '{}' is not on '{}'",
                    self.scenario.parts[part.0].name,
                    names(p)
                ));
            }
        }
        if take.len() == self.discrete.bodies[p].parts.len() {
            return Err(format!(
                "detaching every part of '{}' would leave nothing behind",
                names(p)
            ));
        }
        if let Some(i) = self
            .scenario
            .observers
            .deploys
            .iter()
            .position(|d| *d == child)
        {
            let from = &self.eval.bodies[p];
            self.deploys[i] = Some(DeployConditions {
                chute: self.scenario.bodies[c].name.clone(),
                time_s: self.t,
                mach: from.mach,
                dynamic_pressure_pa: from.dynamic_pressure_pa,
                altitude_m: from.altitude_m,
            });
        }
        let po = body_offset(p);
        let r = vec3_at(&self.y, po);
        let v = vec3_at(&self.y, po + 3);
        let q = Quat::from_slice(&self.y[po + 6..po + 10]);
        let w_b = vec3_at(&self.y, po + 10);
        let rot = q.normalized().to_matrix();
        let cm_old = self.discrete.bodies[p].cm_m;
        self.discrete.bodies[p].parts.retain(|x| !take.contains(x));
        self.discrete.bodies[c].parts = take.clone();
        for part in &take {
            self.discrete.owner[part.0] = Some(child);
        }
        let deployed = &self.discrete.part_deployed;
        self.discrete.bodies[p].set_mass_properties(&self.scenario.parts, deployed);
        self.discrete.bodies[c].set_mass_properties(&self.scenario.parts, deployed);
        self.discrete.bodies[c].active = true;
        self.discrete.bodies[c].landed = None;
        for bi in [p, c] {
            let slot = body_offset(bi);
            let arm = rot * (self.discrete.bodies[bi].cm_m - cm_old);
            set_vec3(&mut self.y, slot, &(r + arm));
            set_vec3(&mut self.y, slot + 3, &(v + (rot * w_b).cross(&arm)));
            q.write(&mut self.y[slot + 6..slot + 10]);
            set_vec3(&mut self.y, slot + 10, &w_b);
        }
        if let Some(push) = push {
            self.push_apart(p, c, push);
        }
        Ok(())
    }

    /// Part `p` takes its deployed inertia: the body carrying it gets the new inertia and keeps
    /// its angular momentum (an internal redistribution of mass, like lines paying out of a
    /// bag); a 3DOF body only records it.
    fn deploy_inertia(&mut self, p: usize) -> Result<(), String> {
        let part = &self.scenario.parts[p];
        if part.deployed_inertia_kg_m2.is_none() {
            return Err(format!("part '{}' has no deployed_inertia_kg_m2", part.name));
        }
        let Some(owner) = self.discrete.owner[p] else {
            return Err(format!("part '{}' is on no flying body", part.name));
        };
        let b = owner.0;
        self.discrete.part_deployed[p] = true;
        let o = body_offset(b);
        let w_b = vec3_at(&self.y, o + 10);
        let h_b = self.discrete.bodies[b].inertia * w_b;
        let deployed = &self.discrete.part_deployed;
        self.discrete.bodies[b].set_mass_properties(&self.scenario.parts, deployed);
        if self.scenario.bodies[b].dof == Dof::Six {
            let w_new = self.discrete.bodies[b].inertia_inv * h_b;
            set_vec3(&mut self.y, o + 10, &w_new);
        }
        Ok(())
    }

    /// Turns body `b` so that its +x points along line `l` toward the line's far end (see
    /// [`Action::AlignToLine`]).
    fn align_to_line(&mut self, b: usize, l: usize) -> Result<(), String> {
        let name = &self.scenario.bodies[b].name;
        if !self.discrete.bodies[b].flying() || self.scenario.bodies[b].dof != Dof::Six {
            return Err(format!("'{name}' must be a flying 6DOF body to align"));
        }
        let spec = &self.scenario.lines[l];
        let on_body = |end: &Endpoint| match end {
            Endpoint::Part { part, .. } => self.discrete.owner[part.0].map(|o| o.0) == Some(b),
            Endpoint::Node(_) => false,
        };
        let far = match (on_body(&spec.a), on_body(&spec.b)) {
            (true, false) => &spec.b,
            (false, true) => &spec.a,
            _ => {
                return Err(format!(
                    "line '{}' must have exactly one end on '{name}' to align it",
                    spec.name
                ));
            }
        };
        // the far end's position, and its velocity as a point of the body it is on; a node (a
        // swivel among its bridles) moves with the body it is rigged on: the velocity of a
        // massless node among slack lines is not defined, its place is
        let far_part = match far {
            Endpoint::Node(n) => self.scenario.nodes[n.0].initial_part,
            Endpoint::Part { part, .. } => *part,
        };
        let Some(owner) = self.discrete.owner[far_part.0] else {
            return Err(format!("line '{}' has no far end flying", spec.name));
        };
        let fo = body_offset(owner.0);
        let far_cg = vec3_at(&self.y, fo);
        let far_rot = Quat::from_slice(&self.y[fo + 6..fo + 10])
            .normalized()
            .to_matrix();
        let far_r = match far {
            Endpoint::Node(n) => self.eval.node_position[n.0],
            Endpoint::Part { point_m, .. } => {
                far_cg + far_rot * (point_m - self.discrete.bodies[owner.0].cm_m)
            }
        };
        let far_w = far_rot * vec3_at(&self.y, fo + 10);
        let far_v = vec3_at(&self.y, fo + 3) + far_w.cross(&(far_r - far_cg));
        let o = body_offset(b);
        let (r, v) = (vec3_at(&self.y, o), vec3_at(&self.y, o + 3));
        let rot = Quat::from_slice(&self.y[o + 6..o + 10])
            .normalized()
            .to_matrix();
        let arm = far_r - r;
        let dist = arm.norm();
        if !(dist > 0.0) {
            return Err(format!("line '{}' has no length to align along", spec.name));
        }
        let d = arm / dist;
        let x_i = rot * Vec3::x();
        let axis = x_i.cross(&d);
        let turn = if axis.norm() > 1e-15 {
            Quat::from_axis_angle(&(axis / axis.norm()), axis.norm().atan2(x_i.dot(&d))).to_matrix()
        } else if x_i.dot(&d) < 0.0 {
            // pointing away: half a turn about any axis across it
            let across = if x_i.x.abs() < 0.9 { Vec3::x() } else { Vec3::y() };
            let c = x_i.cross(&across);
            Quat::from_axis_angle(&(c / c.norm()), std::f64::consts::PI).to_matrix()
        } else {
            Mat3::identity()
        };
        let new_rot = turn * rot;
        let roll_rate = vec3_at(&self.y, o + 10).x;
        let w_i = d.cross(&(far_v - v)) / dist + d * roll_rate;
        Quat::from_matrix(&new_rot)
            .normalized()
            .write(&mut self.y[o + 6..o + 10]);
        set_vec3(&mut self.y, o + 10, &(new_rot.transpose() * w_i));
        Ok(())
    }

    /// Equal and opposite impulses at one point on bodies `a` and `b`, sized so that the two
    /// material points there separate at the push speed along the axis (the collision matrix of
    /// Mirtich & Canny; both impulses act at the same point, so angular momentum is conserved).
    fn push_apart(&mut self, a: usize, b: usize, push: &Push) {
        let (oa, ob) = (body_offset(a), body_offset(b));
        let rot_a = Quat::from_slice(&self.y[oa + 6..oa + 10])
            .normalized()
            .to_matrix();
        let rot_b = Quat::from_slice(&self.y[ob + 6..ob + 10])
            .normalized()
            .to_matrix();
        let ra = vec3_at(&self.y, oa);
        let rb = vec3_at(&self.y, ob);
        let point_i = match push.point_m {
            Some(pt) => ra + rot_a * (pt - self.discrete.bodies[a].cm_m),
            None => rb,
        };
        let axis_i = rot_a * push.axis;
        let mut k = Mat3::identity()
            * (1.0 / self.discrete.bodies[a].mass_kg + 1.0 / self.discrete.bodies[b].mass_kg);
        let mut arms = [Vec3::zeros(); 2];
        for (j, (bi, r, rot)) in [(a, ra, rot_a), (b, rb, rot_b)].into_iter().enumerate() {
            if self.scenario.bodies[bi].dof == Dof::Six {
                let arm = point_i - r;
                let i_inv = rot * self.discrete.bodies[bi].inertia_inv * rot.transpose();
                k -= skew(&arm) * i_inv * skew(&arm);
                arms[j] = arm;
            }
        }
        // relative velocity of the two material points must change by speed * axis
        let j = k
            .lu()
            .solve(&(axis_i * push.speed_mps))
            .unwrap_or(Vec3::zeros());
        for (bi, o, rot, arm, sign) in [(a, oa, rot_a, arms[0], -1.0), (b, ob, rot_b, arms[1], 1.0)]
        {
            let impulse = j * sign;
            let m = self.discrete.bodies[bi].mass_kg;
            let v = vec3_at(&self.y, o + 3) + impulse / m;
            set_vec3(&mut self.y, o + 3, &v);
            if self.scenario.bodies[bi].dof == Dof::Six {
                let dw =
                    self.discrete.bodies[bi].inertia_inv * (rot.transpose() * arm.cross(&impulse));
                let w = vec3_at(&self.y, o + 10) + dw;
                set_vec3(&mut self.y, o + 10, &w);
            }
        }
    }
}
