//! The scenario's `report:` block: deployment boxes checked against the observed chutes, the
//! landing target placed in the touchdown frame.

use super::*;

pub(super) fn report_settings(
    ctx: &Ctx,
    raw: &RawScenario,
    sc: &Scenario,
) -> ConfigResult<ReportSettings> {
    let flat_planet = matches!(sc.planet.shape, PlanetShape::Flat(_));
    let Some(r) = &raw.report else {
        return Ok(ReportSettings {
            flat_planet,
            ..Default::default()
        });
    };
    let mut out = ReportSettings {
        flat_planet,
        ..Default::default()
    };
    for (i, e) in r.deploy_envelopes.iter().enumerate() {
        let p = format!("report.deploy_envelopes[{i}]");
        if out
            .deploy_envelopes
            .iter()
            .any(|d: &DeployEnvelope| d.body == e.body)
        {
            return Err(ctx.err(
                &format!("{p}.body"),
                format!(
                    "'{}' already has an envelope; give one box per deployed body",
                    e.body
                ),
            ));
        }
        let deployed = sc
            .observers
            .deploys
            .iter()
            .any(|b| sc.bodies[b.0].name == e.body);
        if !deployed {
            return Err(ctx.err(
                &format!("{p}.body"),
                format!("'{}' is not one of observers.deploys", e.body),
            ));
        }
        for (field, [lo, hi]) in [
            ("mach", e.mach),
            ("dynamic_pressure_pa", e.dynamic_pressure_pa),
        ] {
            let f = format!("{p}.{field}");
            if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && lo < hi) {
                return Err(ctx.err(
                    &f,
                    format!("must be [min, max] with 0 <= min < max, got [{lo}, {hi}]"),
                ));
            }
        }
        out.deploy_envelopes.push(DeployEnvelope {
            body: e.body.clone(),
            label: e
                .label
                .clone()
                .unwrap_or_else(|| format!("{} qualification", e.body)),
            mach: e.mach,
            dynamic_pressure_pa: e.dynamic_pressure_pa,
        });
    }
    if let Some(t) = &r.target {
        let lat = ctx.finite("report.target.latitude_deg", t.latitude_deg)?;
        let lon = ctx.finite("report.target.longitude_deg", t.longitude_deg)?;
        if lat.abs() > 90.0 {
            return Err(ctx.err(
                "report.target.latitude_deg",
                format!("must be within [-90, 90], got {lat}"),
            ));
        }
        let g = Geodetic {
            latitude_rad: lat.to_radians(),
            longitude_rad: lon.to_radians(),
            altitude_m: 0.0,
        };
        let (downrange_m, crossrange_m) = match &sc.observers.touchdown_reference {
            Some(r) => sc.planet.downrange_crossrange(
                &Geodetic {
                    latitude_rad: r.latitude_rad,
                    longitude_rad: r.longitude_rad,
                    altitude_m: 0.0,
                },
                r.azimuth_rad,
                &g,
            ),
            None => (f64::NAN, f64::NAN),
        };
        out.target = Some(Target {
            latitude_deg: lat,
            longitude_deg: lon,
            downrange_m,
            crossrange_m,
        });
    }
    Ok(out)
}
