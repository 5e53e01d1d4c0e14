//! The time history: samples at a fixed rate taken from the step's continuous extension, so
//! recording never changes the solution.

use super::Simulation;
use super::dynamics::{Stowed, evaluate};
use super::state::{body_offset, copy_node_slots};
use crate::math::Quat;
use crate::output::History;

/// A history being recorded.
#[derive(Clone, Debug)]
pub(crate) struct HistoryRecorder {
    /// Sample interval, s.
    pub interval_s: f64,
    pub next_index: u64,
    /// Time of sample 0, s.
    pub start_s: f64,
    pub data: History,
}

impl Simulation {
    /// Records every sample time in `[t0, t1]` (the step just taken, cut at an event if one
    /// fired) from the step's continuous extension; at the start of the run (`t0 == t1`) from
    /// the current state.
    pub(super) fn sample_history(&mut self, t0: f64, t1: f64) {
        let Some(h) = self.history.as_mut() else {
            return;
        };
        let mut y = vec![0.0; self.y.len()];
        let mut dy = vec![0.0; self.y.len()];
        loop {
            let ts = h.start_s + h.next_index as f64 * h.interval_s;
            if ts > t1 || (ts < t0 && h.next_index > 0) {
                break;
            }
            if t1 > t0 {
                self.solver.dense().state(ts, &mut y);
                copy_node_slots(&self.y, &mut y, self.scenario.bodies.len());
            } else {
                y.copy_from_slice(&self.y);
            }
            evaluate(
                &self.scenario,
                &self.discrete,
                ts,
                &y,
                &mut dy,
                &mut self.side_eval,
                Stowed::Place,
            );
            let d = &mut h.data;
            d.time_s.push(ts);
            for (bi, record) in d.bodies.iter_mut().enumerate() {
                let status = &self.discrete.bodies[bi];
                let body = &self.side_eval.bodies[bi];
                let o = body_offset(bi);
                if status.active {
                    let q = if status.landed.is_some() {
                        Quat::from_matrix(&body.rotation)
                    } else {
                        Quat::from_slice(&y[o + 6..o + 10]).normalized()
                    };
                    let (r, v) = (body.position, body.velocity);
                    record.position_m.push([r.x, r.y, r.z]);
                    record.velocity_mps.push([v.x, v.y, v.z]);
                    record.attitude.push([q.w, q.x, q.y, q.z]);
                    let geo = self.scenario.planet.geodetic(ts, &r);
                    record.latitude_rad.push(geo.latitude_rad);
                    record.longitude_rad.push(geo.longitude_rad);
                    record.altitude_m.push(geo.altitude_m);
                    record.airspeed_mps.push(body.airspeed_mps);
                    record.mach.push(body.mach);
                    record.dynamic_pressure_pa.push(body.dynamic_pressure_pa);
                    record
                        .alpha_rad
                        .push(body.pitch_plane_alpha_rad(self.scenario.bodies[bi].dof));
                    record.alpha_total_rad.push(body.alpha_total_rad);
                    record.aero_force_n.push(body.aero_force_n);
                } else {
                    let nan = f64::NAN;
                    record.position_m.push([nan; 3]);
                    record.velocity_mps.push([nan; 3]);
                    record.attitude.push([nan; 4]);
                    for v in [
                        &mut record.latitude_rad,
                        &mut record.longitude_rad,
                        &mut record.altitude_m,
                        &mut record.airspeed_mps,
                        &mut record.mach,
                        &mut record.dynamic_pressure_pa,
                        &mut record.alpha_rad,
                        &mut record.alpha_total_rad,
                        &mut record.aero_force_n,
                    ] {
                        v.push(nan);
                    }
                }
            }
            for (li, record) in d.lines.iter_mut().enumerate() {
                let line = &self.side_eval.lines[li];
                record.tension_n.push(line.tension_n);
                let connected = self.discrete.line_connected[li] && line.present;
                record.strain.push(if connected {
                    line.extension_m / self.scenario.lines[li].unstretched_length_m
                } else {
                    f64::NAN
                });
            }
            h.next_index += 1;
        }
    }
}
