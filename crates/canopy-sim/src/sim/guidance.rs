//! Entry guidance inside a run: the navigated state the guidance sees, its discrete calls
//! (sample and hold), the navigated trigger quantities, and the recording of the reference
//! trajectory the guidance table is built from.
//!
//! Execution (docs/entry-guidance-design.md §5.3): the guidance runs at t_k = t_0 + k T. Each
//! t_k ends an integrator step exactly; there the navigated sample is formed from the accepted
//! state, the law is called and its bank is held in the discrete state until t_(k+1). The
//! right-hand side is smooth within each step, so the run stays deterministic.

use super::Simulation;
use super::dynamics::Evaluation;
use crate::control::{
    self, EtpcTable, GuidanceState, NavSample, Phase, ReferenceSample, target_geometry,
};
use crate::math::Vec3;
use crate::output::{EventRecord, GuidanceSummary};
use crate::scenario::{BodyId, GuidanceSpec, Scenario};
use crate::sim::state::BankHold;
use crate::sim::{SimError, StopReason};

/// The guidance's memory in a run.
#[derive(Clone, Debug)]
pub(crate) struct GuidanceRun {
    pub state: GuidanceState,
    /// Time of the next call, s.
    pub next_tick_s: f64,
    /// Phase changes and reversals so far.
    pub log: Vec<EventRecord>,
    /// The guidance has nothing left to steer (its body landed, or its controller was switched
    /// off after range control began): no more calls, no more forced step ends.
    pub done: bool,
}

/// Truth and navigated kinematics of a body at one evaluation, planet-fixed.
fn nav_sample(
    sc: &Scenario,
    g: &GuidanceSpec,
    t: f64,
    eval: &Evaluation,
    mass_kg: f64,
) -> NavSample {
    let b = &eval.bodies[g.body.0];
    let planet = &sc.planet;
    let sensed = b.force_i / mass_kg - planet.gravity(&b.position);
    let tau = t - sc.start_time_s;
    let n = &g.navigation;
    let r =
        b.position + n.position_m + n.velocity_mps * tau + n.accel_bias_mps2 * (0.5 * tau * tau);
    let v = b.velocity + n.velocity_mps + n.accel_bias_mps2 * tau;
    let c = planet.fixed_to_inertial(t).transpose();
    NavSample {
        time_s: t,
        position_m: c * r,
        velocity_mps: c * (v - planet.corotation_velocity(&r)),
        sensed_mps2: (sensed + n.accel_bias_mps2).norm(),
    }
}

impl Simulation {
    /// The navigated sample of the guided body from an evaluation (None without guidance).
    pub(super) fn navigated(&self, t: f64, eval: &Evaluation) -> Option<NavSample> {
        let g = self.scenario.guidance.as_ref()?;
        let m = self.discrete.bodies[g.body.0].mass_kg;
        Some(nav_sample(&self.scenario, g, t, eval, m))
    }

    /// Value of a navigated trigger quantity of `body` (None if it cannot be formed).
    pub(super) fn navigated_quantity(&self, range: bool, t: f64, eval: &Evaluation) -> Option<f64> {
        let nav = self.navigated(t, eval)?;
        let v = nav.velocity_mps.norm();
        if !range {
            return Some(v);
        }
        let g = self.scenario.guidance.as_ref()?;
        let tab = g.table.as_ref()?;
        let rtg = target_geometry(
            &nav.position_m,
            &nav.velocity_mps,
            &tab.target_fixed,
            tab.radius_m,
        )
        .range_to_go_m;
        // <= 0 exactly when (range <= 0 and v <= high) or v <= low; continuous in the state
        let [lo, hi] = g.range_trigger_window_mps;
        Some(rtg.max(v - hi).min(v - lo))
    }

    /// End of the next step: the next guidance call if it comes before `t_final`.
    pub(super) fn step_limit(&self, t_final: f64) -> f64 {
        match &self.guidance {
            Some(run) if !run.done => run.next_tick_s.min(t_final),
            _ => t_final,
        }
    }

    /// Calls the guidance if its time has come: forms the navigated sample, runs the law,
    /// holds the bank and logs phase changes and reversals.
    pub(super) fn guidance_tick(&mut self) {
        let Some(run) = &mut self.guidance else {
            return;
        };
        if run.done || self.t < run.next_tick_s - 1e-9 {
            return;
        }
        let Some(g) = self.scenario.guidance.as_ref() else {
            return;
        };
        let Some(tab) = g.table.clone() else {
            return;
        };
        let body = g.body.0;
        let status = &self.discrete.bodies[body];
        if !status.flying() || (!status.controller_on && run.state.phase != Phase::PreBank) {
            run.done = true;
            return;
        }
        let m = self.discrete.bodies[body].mass_kg;
        let nav = nav_sample(&self.scenario, g, self.t, &self.eval, m);
        let out = control::step(&g.params, &tab, &nav, &mut run.state);
        run.next_tick_s += g.params.period_s;
        while run.next_tick_s <= self.t {
            run.next_tick_s += g.params.period_s;
        }
        if let Some(p) = out.entered {
            run.log.push(EventRecord {
                name: p.name().to_string(),
                time_s: self.t,
                by_backup: false,
            });
        }
        if out.reversed {
            run.log.push(EventRecord {
                name: "guidance.reversal".to_string(),
                time_s: self.t,
                by_backup: false,
            });
        }
        let hold = match out.reference_correction {
            Some(du) => BankHold::Reference {
                du,
                sign: run.state.sign,
            },
            None => BankHold::Fixed(out.bank_rad),
        };
        let held = &mut self.discrete.bodies[body].bank_hold;
        if *held != Some(hold) {
            *held = Some(hold);
            self.refresh_derivative();
        }
    }

    /// After event `fired`: if it arms the event the separation rule sets, chooses that event's
    /// altitude from what the navigation reports now (speed and sensed acceleration).
    pub(super) fn choose_separation_altitude(&mut self, fired: usize) {
        let Some(g) = self.scenario.guidance.as_ref() else {
            return;
        };
        let Some(rule) = g.separation else {
            return;
        };
        if self.scenario.events[rule.event.0].armed_by.map(|a| a.0) != Some(fired)
            || !self.discrete.bodies[g.body.0].flying()
        {
            return;
        }
        // validation guarantees the guided body has engines
        let Some(descent) = self.scenario.bodies[g.body.0].propulsion.as_ref() else {
            return;
        };
        let m = self.discrete.bodies[g.body.0].mass_kg;
        let nav = nav_sample(&self.scenario, g, self.t, &self.eval, m);
        let gravity = self
            .scenario
            .planet
            .gravity(&self.eval.bodies[g.body.0].position)
            .norm();
        let choice = control::separation_altitude(
            rule.altitude_agl_m,
            descent,
            nav.velocity_mps.norm(),
            nav.sensed_mps2,
            gravity,
        );
        self.discrete.event_threshold[rule.event.0] = choice.altitude_agl_m;
        self.separation = Some(choice);
    }

    /// What the guidance's navigation reports now (None without guidance).
    pub fn navigated_sample(&self) -> Option<NavSample> {
        self.navigated(self.t, &self.eval)
    }

    /// The guidance's summary so far (None without closed-loop guidance).
    pub fn guidance_summary(&self) -> Option<GuidanceSummary> {
        let run = self.guidance.as_ref()?;
        Some(GuidanceSummary {
            reversals: run.state.reversals,
            last_bank_rad: run.state.bank_rad,
            events: run.log.clone(),
        })
    }
}

/// A run of the guided body's truth, as recorded for the reference.
struct Raw {
    t: f64,
    p_f: Vec3,
    v_f: Vec3,
    sensed_i: Vec3,
    v_air_i: Vec3,
    up_i: Vec3,
    altitude_m: f64,
    u_ref: f64,
}

/// Flies `scenario` open loop (its controller's bank schedule, navigation errors off) until its
/// guidance's `reference_end` event fires, recording the guided body at every accepted step;
/// returns the reference samples (ranges to the terminal point) and the target (planet-fixed
/// unit vector at the terminal point). `u_ref` is the commanded bank's vertical L/D in onboard
/// units while the run is in what would be range control (drag above the start threshold, speed
/// above heading alignment), NaN elsewhere.
pub fn record_reference(scenario: &Scenario) -> Result<(Vec<ReferenceSample>, Vec3), SimError> {
    let mut sc = scenario.clone();
    let Some(g) = sc.guidance.as_mut() else {
        return Err(SimError::Scenario(crate::scenario::ScenarioError {
            path: "guidance".into(),
            message: "no guidance to record a reference for".into(),
        }));
    };
    g.closed_loop = false;
    g.navigation = Default::default();
    let g = g.clone();
    let body: BodyId = g.body;
    let ctrl = sc.bodies[body.0].controller.clone();
    let end_name = sc.events[g.reference_end.0].name.clone();
    let mut sim = Simulation::new(sc)?;
    let mut raw: Vec<Raw> = Vec::new();
    let mut range_control = false;
    let mut peak = 0.0f64;
    loop {
        let planet = &sim.scenario.planet;
        let b = &sim.eval.bodies[body.0];
        let m = sim.discrete.bodies[body.0].mass_kg;
        let nav = nav_sample(&sim.scenario, &g, sim.t, &sim.eval, m);
        let v = nav.velocity_mps.norm();
        peak = peak.max(v);
        if nav.sensed_mps2 >= g.params.drag_start_mps2 && v <= peak - g.params.peak_margin_mps {
            range_control = true;
        }
        let flying_ref = range_control && v >= g.params.heading_alignment_mps;
        let u_ref = match (
            &ctrl,
            flying_ref && sim.discrete.bodies[body.0].controller_on,
        ) {
            (Some(c), true) => g.params.lod_onboard * c.bank_command_rad.eval(sim.t).cos(),
            _ => f64::NAN,
        };
        if raw.last().is_none_or(|r| sim.t > r.t + 1e-9) {
            raw.push(Raw {
                t: sim.t,
                p_f: nav.position_m,
                v_f: nav.velocity_mps,
                sensed_i: b.force_i / m - planet.gravity(&b.position),
                v_air_i: b.v_air_i,
                up_i: -b.down_i,
                altitude_m: b.altitude_m,
                u_ref,
            });
        }
        if sim.events.iter().any(|e| e.name == end_name) {
            break;
        }
        if let StopReason::End(_) = sim.advance()? {
            return Err(SimError::Scenario(crate::scenario::ScenarioError {
                path: "guidance.reference_end".into(),
                message: format!("the nominal run ended before event '{end_name}' fired"),
            }));
        }
    }
    let last = raw.last().expect("at least the start is recorded");
    let target = last.p_f.normalize();
    let rp = sim.scenario.planet.mean_radius_m();
    let gm = |r: &Vec3| {
        sim.scenario
            .planet
            .gravity(&(sim.scenario.planet.fixed_to_inertial(0.0) * r))
            .norm()
    };
    let atm = &scenario.atmosphere;
    let samples = raw
        .iter()
        .map(|r| {
            let geo = target_geometry(&r.p_f, &r.v_f, &target, rp);
            let v = r.v_f.norm();
            let radius = r.p_f.norm();
            let vh = if r.v_air_i.norm() > 0.0 {
                r.v_air_i.normalize()
            } else {
                Vec3::zeros()
            };
            let drag = -r.sensed_i.dot(&vh);
            let lift = r.sensed_i + vh * drag;
            let e = r.up_i - vh * r.up_i.dot(&vh);
            let e = if e.norm() > 0.0 { e.normalize() } else { e };
            let u = if drag > 1e-9 {
                lift.dot(&e) / drag
            } else {
                0.0
            };
            let dh = 50.0;
            let (hi, lo) = (atm.air(r.altitude_m + dh), atm.air(r.altitude_m - dh));
            let dln = hi.density_kgpm3.ln() - lo.density_kgpm3.ln();
            let h_s = if dln < 0.0 { -2.0 * dh / dln } else { 1e4 };
            ReferenceSample {
                time_s: r.t,
                speed_mps: v,
                flight_path_rad: (geo.hdot_mps / v.max(1e-9)).clamp(-1.0, 1.0).asin(),
                radius_m: radius,
                drag_mps2: drag.max(0.0),
                sensed_mps2: r.sensed_i.norm(),
                u,
                u_ref: r.u_ref,
                scale_height_m: h_s,
                gravity_mps2: gm(&r.p_f),
                range_to_go_m: geo.range_to_go_m,
                crossrange_m: geo.crossrange_m,
            }
        })
        .collect();
    Ok((samples, target))
}

/// Records the reference of `scenario` and builds its guidance table (one node per recorded step; F3
/// floored at its value at the heading-alignment speed).
pub fn build_reference(scenario: &Scenario) -> Result<EtpcTable, SimError> {
    let (samples, target) = record_reference(scenario)?;
    let g = scenario
        .guidance
        .as_ref()
        .expect("checked by record_reference");
    let rp = scenario.planet.mean_radius_m();
    control::build_table(&samples, rp, target, g.params.heading_alignment_mps).map_err(|e| {
        SimError::Scenario(crate::scenario::ScenarioError {
            path: "guidance".into(),
            message: format!("reference table: {e}"),
        })
    })
}
