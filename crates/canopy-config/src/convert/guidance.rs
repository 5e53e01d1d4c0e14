//! The `guidance:` block into a [`GuidanceSpec`]: degrees to radians, rate to period, the
//! navigation errors; the reference table is built later, from the nominal scenario
//! ([`super::ScenarioSource::new`]).

use super::{ConfigResult, Ctx};
use crate::raw::RawGuidance;
use canopy_sim::*;

pub(super) fn guidance(
    ctx: &Ctx,
    g: &RawGuidance,
    body: BodyId,
    reference_end: EventId,
    separation_event: Option<EventId>,
) -> ConfigResult<GuidanceSpec> {
    let b = "guidance";
    let closed_loop = match g.mode.as_deref() {
        None | Some("guided") => true,
        Some("open_loop") => false,
        Some(other) => {
            return Err(ctx.err(
                &format!("{b}.mode"),
                format!("unknown mode `{other}`; expected `guided` or `open_loop`"),
            ));
        }
    };
    let nonneg = |f: &str, v: f64| -> ConfigResult<f64> {
        let path = format!("{b}.{f}");
        let v = ctx.finite(&path, v)?;
        if v < 0.0 {
            return Err(ctx.err(&path, format!("must be >= 0, got {v}")));
        }
        Ok(v)
    };
    let rate_hz = ctx.pos(&format!("{b}.rate_hz"), g.rate_hz)?;
    let params = EtpcParams {
        lod_onboard: ctx.pos(&format!("{b}.lod_onboard"), g.lod_onboard)?,
        overcontrol_gain: nonneg("overcontrol_gain", g.overcontrol_gain)?,
        drag_start_mps2: nonneg("drag_start_mps2", g.drag_start_mps2)?,
        heading_alignment_mps: ctx.pos(
            &format!("{b}.heading_alignment_mps"),
            g.heading_alignment_mps,
        )?,
        prebank_rad: nonneg("prebank_deg", g.prebank_deg)?.to_radians(),
        peak_margin_mps: nonneg("peak_margin_mps", g.peak_margin_mps.unwrap_or(0.0))?,
        deadband_m: [
            nonneg("deadband_m[0]", g.deadband_m[0])?,
            nonneg("deadband_m[1]", g.deadband_m[1])?,
        ],
        circular_speed_mps: ctx.pos(&format!("{b}.circular_speed_mps"), g.circular_speed_mps)?,
        full_lift_margin_rad: nonneg("full_lift_margin_deg", g.full_lift_margin_deg)?.to_radians(),
        heading_gain: nonneg("heading_gain", g.heading_gain)?,
        heading_max_bank_rad: nonneg("heading_max_bank_deg", g.heading_max_bank_deg)?.to_radians(),
        period_s: 1.0 / rate_hz,
        reversals: g.reversals.unwrap_or(true),
    };
    let nav = g.navigation.as_ref();
    let v3 = |f: &str, v: Option<[f64; 3]>| {
        ctx.vec(&format!("{b}.navigation.{f}"), v.unwrap_or([0.0; 3]))
    };
    let navigation = NavErrors {
        position_m: v3("position_error_m", nav.and_then(|n| n.position_error_m))?,
        velocity_mps: v3("velocity_error_mps", nav.and_then(|n| n.velocity_error_mps))?,
        accel_bias_mps2: v3("accel_bias_mps2", nav.and_then(|n| n.accel_bias_mps2))?,
    };
    let window = g.range_trigger_window_mps.unwrap_or([0.0, f64::MAX]);
    for (i, w) in window.iter().enumerate() {
        ctx.finite(&format!("{b}.range_trigger_window_mps[{i}]"), *w)?;
    }
    if window[0] >= window[1] {
        return Err(ctx.err(
            &format!("{b}.range_trigger_window_mps"),
            "must be [low, high] with low < high",
        ));
    }
    let separation = match (&g.separation, separation_event) {
        (Some(r), Some(event)) => {
            let p = format!("{b}.separation.altitude_agl_m");
            let lo = nonneg("separation.altitude_agl_m[0]", r.altitude_agl_m[0])?;
            let hi = ctx.finite(&format!("{p}[1]"), r.altitude_agl_m[1])?;
            if lo >= hi {
                return Err(ctx.err(&p, "must be [low, high] with low < high"));
            }
            Some(SeparationRule {
                event,
                altitude_agl_m: [lo, hi],
            })
        }
        _ => None,
    };
    Ok(GuidanceSpec {
        body,
        params,
        table: None,
        closed_loop,
        reference_end,
        navigation,
        range_trigger_window_mps: window,
        separation,
    })
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    fn msl() -> canopy_sim::Scenario {
        let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenarios/mars-smart-lander.yaml");
        crate::load_scenario(&p).unwrap().scenario
    }

    #[test]
    fn the_msl_reference_table_is_built_at_load_with_the_expected_signs() {
        let sc = msl();
        let (samples, _) = canopy_sim::record_reference(&sc).unwrap();
        let g = sc.guidance.as_ref().unwrap();
        let tab = g.table.as_ref().expect("built at load");
        let n = samples.len();
        for s in &samples[n.saturating_sub(8)..] {
            eprintln!("{s:?}");
        }
        let v = tab.f1.x();
        eprintln!(
            "table {} .. {} m/s, terminal {}",
            v[0],
            v[v.len() - 1],
            tab.terminal_speed_mps
        );
        for k in (0..v.len()).step_by(10) {
            let x = v[k];
            eprintln!(
                "V {x:7.1} R {:9.0} D {:6.2} hdot {:7.1} u {:6.3} F1 {:9.1} F2 {:8.1} F3 {:10.0} y {:7.0}",
                tab.range_m.eval(x),
                tab.drag_mps2.eval(x),
                tab.hdot_mps.eval(x),
                tab.u_ref.eval(x),
                tab.f1.eval(x),
                tab.f2.eval(x),
                tab.f3.eval(x),
                tab.crossrange_m.eval(x)
            );
        }
        // the reference ends at the mortar command, on the target
        assert!(tab.range_m.eval(tab.terminal_speed_mps).abs() < 1.0);
        // design note 1.7: over range control (drag above 0.2 g, speed above heading
        // alignment) F1 < 0, F2 > 0, F3 > 0
        let mut seen = 0;
        for &x in v {
            if x > g.params.heading_alignment_mps
                && tab.drag_mps2.eval(x) > g.params.drag_start_mps2
            {
                assert!(
                    tab.f1.eval(x) < 0.0 && tab.f2.eval(x) > 0.0 && tab.f3.eval(x) > 0.0,
                    "V {x}"
                );
                seen += 1;
            }
        }
        assert!(seen > 50, "{seen} nodes in range control");
    }
}
