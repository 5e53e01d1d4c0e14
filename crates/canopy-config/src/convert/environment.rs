//! Planet and atmosphere (tabulated from CSV, exponential or constant; wind; perturbations).

use super::*;

pub(super) fn planet(ctx: &Ctx, p: &RawPlanet) -> ConfigResult<Planet> {
    Ok(match p {
        RawPlanet::Mars {
            ground_altitude_m,
            j2,
            rotation_rate_radps,
        } => {
            let mut e = Ellipsoid::mars();
            if let Some(j) = j2 {
                e.j2 = ctx.finite("planet.j2", *j)?;
            }
            if let Some(w) = rotation_rate_radps {
                e.rotation_rate_radps = ctx.finite("planet.rotation_rate_radps", *w)?;
            }
            Planet {
                shape: PlanetShape::Ellipsoid(e),
                ground_altitude_m: ctx.finite("planet.ground_altitude_m", *ground_altitude_m)?,
            }
        }
        RawPlanet::Flat {
            gravity_mps2,
            ground_altitude_m,
        } => {
            let g = ctx.finite("planet.gravity_mps2", *gravity_mps2)?;
            if g < 0.0 {
                return Err(ctx.err("planet.gravity_mps2", format!("must be >= 0, got {g}")));
            }
            let mut p = Planet::flat(g);
            p.ground_altitude_m = ctx.finite("planet.ground_altitude_m", *ground_altitude_m)?;
            p
        }
    })
}

pub(super) fn atmosphere(ctx: &Ctx, a: &RawAtmosphere) -> ConfigResult<Atmosphere> {
    let need = |name: &str, v: Option<f64>| -> ConfigResult<f64> {
        let path = format!("atmosphere.{name}");
        let v =
            v.ok_or_else(|| ctx.err("atmosphere", format!("model `{}` needs `{name}`", a.model)))?;
        ctx.pos(&path, v)
    };
    let model = match a.model.as_str() {
        "mars_default" => AtmosphereModel::Table(AtmosphereTable::mars_default()),
        "table" => {
            let name = a
                .csv
                .as_ref()
                .ok_or_else(|| ctx.err("atmosphere", "model `table` needs `csv`"))?;
            let (path, t) = ctx.read_csv("atmosphere.csv", name)?;
            let cols = [
                "altitude_m",
                "density_kgpm3",
                "temperature_k",
                "speed_of_sound_mps",
            ]
            .map(|c| t.column(c, &path));
            let [ca, cd, ct, cs] = [
                cols[0].clone()?,
                cols[1].clone()?,
                cols[2].clone()?,
                cols[3].clone()?,
            ];
            let col = |c: usize| t.rows.iter().map(|(_, r)| r[c]).collect::<Vec<_>>();
            AtmosphereModel::Table(
                AtmosphereTable::new(
                    col(ca),
                    col(cd),
                    col(ct),
                    col(cs),
                    a.gas_constant_jpkgk.unwrap_or(192.1),
                )
                .map_err(|e| ConfigError {
                    file: path.clone(),
                    line: 1,
                    column: 1,
                    path: String::new(),
                    message: format!("{e} (densities must be > 0, altitudes increasing)"),
                })?,
            )
        }
        "exponential" => AtmosphereModel::Exponential {
            surface_density_kgpm3: need("surface_density_kgpm3", a.surface_density_kgpm3)?,
            scale_height_m: need("scale_height_m", a.scale_height_m)?,
            speed_of_sound_mps: need("speed_of_sound_mps", a.speed_of_sound_mps)?,
        },
        "constant" => AtmosphereModel::Constant {
            density_kgpm3: need("density_kgpm3", a.density_kgpm3)?,
            speed_of_sound_mps: need("speed_of_sound_mps", a.speed_of_sound_mps)?,
        },
        other => {
            return Err(ctx.err(
                "atmosphere.model",
                format!(
                    "unknown model `{other}`; expected mars_default, table, exponential or constant"
                ),
            ));
        }
    };
    let mut atm = Atmosphere::from_model(model);
    atm.density_scale = ctx.pos("atmosphere.density_scale", a.density_scale)?;
    if let Some(p) = &a.density_perturbation {
        let t = ctx.table1("atmosphere.density_perturbation", p, 1.0, 1.0)?;
        if let Some(i) = t.y().iter().position(|f| !(*f > 0.0)) {
            return Err(ctx.err(
                &format!("atmosphere.density_perturbation.factor[{i}]"),
                "density factors must be > 0",
            ));
        }
        atm.density_perturbation = Some(t);
    }
    if let Some(w) = &a.wind {
        let p = "atmosphere.wind";
        let mk = |name: &str, y: &[f64]| {
            Table1::new(w.altitude_m.clone(), y.to_vec())
                .map_err(|e| ctx.err(&format!("{p}.{name}"), e.to_string()))
        };
        let up = w
            .up_mps
            .clone()
            .unwrap_or_else(|| vec![0.0; w.altitude_m.len()]);
        // one altitude axis for the three components: a lookup searches it once
        let east_mps = mk("east_mps", &w.east_mps)?;
        atm.wind = Some(WindProfile {
            north_mps: mk("north_mps", &w.north_mps)?.sharing_axis_of(&east_mps),
            up_mps: mk("up_mps", &up)?.sharing_axis_of(&east_mps),
            east_mps,
        });
    }
    Ok(atm)
}
