//! Atmosphere models: tabulated profile (with a default Mars profile), exponential and
//! constant-density models for validation, an east/north/up wind profile, and the sampler's
//! hooks (a global density scale and an altitude-dependent multiplicative perturbation).

use crate::table::{Table1, TableError};

/// Thermodynamic state of the air at a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AirState {
    /// Density, kg/m^3 (after scale and perturbation).
    pub density_kgpm3: f64,
    /// Static pressure, Pa.
    pub pressure_pa: f64,
    /// Temperature, K.
    pub temperature_k: f64,
    /// Speed of sound, m/s.
    pub speed_of_sound_mps: f64,
}

/// A profile tabulated against altitude. Density is interpolated in its logarithm (exact for
/// an exponential atmosphere between breakpoints) and extrapolated log-linearly beyond the ends;
/// temperature and speed of sound are interpolated linearly and held beyond the ends.
#[derive(Clone, Debug, PartialEq)]
pub struct AtmosphereTable {
    altitude_m: Vec<f64>,
    ln_density: Table1,
    temperature_k: Table1,
    speed_of_sound_mps: Table1,
    gas_constant_jpkgk: f64,
}

impl AtmosphereTable {
    /// Builds a table from columns; densities must be positive.
    pub fn new(
        altitude_m: Vec<f64>,
        density_kgpm3: Vec<f64>,
        temperature_k: Vec<f64>,
        speed_of_sound_mps: Vec<f64>,
        gas_constant_jpkgk: f64,
    ) -> Result<Self, TableError> {
        if let Some(i) = density_kgpm3.iter().position(|d| !(*d > 0.0)) {
            return Err(TableError::NotFinite { index: i });
        }
        let ln: Vec<f64> = density_kgpm3.iter().map(|d| d.ln()).collect();
        Ok(AtmosphereTable {
            ln_density: Table1::new(altitude_m.clone(), ln)?,
            temperature_k: Table1::new(altitude_m.clone(), temperature_k)?,
            speed_of_sound_mps: Table1::new(altitude_m.clone(), speed_of_sound_mps)?,
            altitude_m,
            gas_constant_jpkgk,
        })
    }

    /// Log-density, temperature and speed of sound at `h`: one search of the shared
    /// altitude axis for all three.
    fn sample(&self, h: f64) -> (f64, f64, f64) {
        let x = &self.altitude_m;
        let (i, f) = self.ln_density.segment(h);
        let y = self.ln_density.y();
        let n = x.len();
        let ln_rho = if n >= 2 && h < x[0] {
            y[0] + (h - x[0]) * (y[1] - y[0]) / (x[1] - x[0])
        } else if n >= 2 && h > x[n - 1] {
            y[n - 1] + (h - x[n - 1]) * (y[n - 1] - y[n - 2]) / (x[n - 1] - x[n - 2])
        } else {
            self.ln_density.at_segment(i, f)
        };
        (
            ln_rho,
            self.temperature_k.at_segment(i, f),
            self.speed_of_sound_mps.at_segment(i, f),
        )
    }

    /// Default Mars profile, 0 to 200 km above the reference ellipsoid, built from a published
    /// model:
    /// - below 50 km: NASA Glenn Research Center's simple Mars model (fit to Mars Global
    ///   Surveyor data, April 1996): T[°C] = -31 - 0.000998 h (h < 7000 m),
    ///   -23.4 - 0.00222 h above; p[kPa] = 0.699 exp(-0.00009 h); ρ = p / (0.1921 (T + 273.1));
    /// - above 50 km, where that fit turns unphysically cold, an isothermal continuation at the
    ///   model's 50 km temperature (138.6 K) in hydrostatic balance with gravity 3.71 m/s^2
    ///   (assumption: Mars-GRAM mean temperatures between 50 and 120 km lie near 130-150 K).
    ///
    /// Speed of sound is sqrt(γ R T) with γ = 1.29 for CO2 (assumption: low-temperature CO2).
    pub fn mars_default() -> Self {
        const R: f64 = 192.1; // J/(kg K), Glenn model's 0.1921 kJ/(kg K)
        const GAMMA: f64 = 1.29;
        const G: f64 = 3.71;
        const H_ISO: f64 = 50_000.0;
        let glenn = |h: f64| -> (f64, f64) {
            let t_c = if h < 7000.0 {
                -31.0 - 0.000998 * h
            } else {
                -23.4 - 0.00222 * h
            };
            let p = 699.0 * (-0.00009 * h).exp();
            (p, t_c + 273.1)
        };
        let (p_iso, t_iso) = glenn(H_ISO);
        let mut alt = Vec::new();
        let mut rho = Vec::new();
        let mut temp = Vec::new();
        let mut sos = Vec::new();
        let mut h = 0.0;
        while h <= 200_000.0 {
            let (p, t) = if h <= H_ISO {
                glenn(h)
            } else {
                (p_iso * (-(h - H_ISO) * G / (R * t_iso)).exp(), t_iso)
            };
            alt.push(h);
            rho.push(p / (R * t));
            temp.push(t);
            sos.push((GAMMA * R * t).sqrt());
            h += if h < H_ISO { 1000.0 } else { 5000.0 };
        }
        AtmosphereTable::new(alt, rho, temp, sos, R).expect("default Mars table is well formed")
    }
}

/// The density/temperature model.
#[derive(Clone, Debug, PartialEq)]
pub enum AtmosphereModel {
    /// Tabulated against altitude.
    Table(AtmosphereTable),
    /// ρ = ρ0 exp(-h / H), isothermal.
    Exponential {
        /// Density at h = 0, kg/m^3.
        surface_density_kgpm3: f64,
        /// Scale height, m.
        scale_height_m: f64,
        /// Speed of sound, m/s (constant).
        speed_of_sound_mps: f64,
    },
    /// Uniform density and speed of sound.
    Constant {
        /// Density, kg/m^3.
        density_kgpm3: f64,
        /// Speed of sound, m/s.
        speed_of_sound_mps: f64,
    },
}

/// Wind against altitude, in local east/north/up components (m/s).
#[derive(Clone, Debug, PartialEq)]
pub struct WindProfile {
    /// Eastward wind, m/s, against altitude.
    pub east_mps: Table1,
    /// Northward wind, m/s, against altitude.
    pub north_mps: Table1,
    /// Upward wind, m/s, against altitude.
    pub up_mps: Table1,
}

/// An atmosphere: model, sampler hooks and wind.
#[derive(Clone, Debug, PartialEq)]
pub struct Atmosphere {
    /// Density/temperature model.
    pub model: AtmosphereModel,
    /// Global multiplicative density factor (1 = nominal).
    pub density_scale: f64,
    /// Altitude-dependent multiplicative density factor (1 = nominal), if any.
    pub density_perturbation: Option<Table1>,
    /// Wind profile, if any (none means air at rest with the planet).
    pub wind: Option<WindProfile>,
}

impl Atmosphere {
    /// The default Mars profile, no wind, nominal density.
    pub fn mars_default() -> Self {
        Self::from_model(AtmosphereModel::Table(AtmosphereTable::mars_default()))
    }

    /// A model with nominal density and no wind.
    pub fn from_model(model: AtmosphereModel) -> Self {
        Atmosphere {
            model,
            density_scale: 1.0,
            density_perturbation: None,
            wind: None,
        }
    }

    /// Air state at altitude `h_m` above the reference surface.
    pub fn air(&self, h_m: f64) -> AirState {
        let factor = self.density_scale
            * self
                .density_perturbation
                .as_ref()
                .map_or(1.0, |t| t.eval(h_m));
        match &self.model {
            AtmosphereModel::Table(t) => {
                let (ln_rho, temp, sound) = t.sample(h_m);
                let rho = ln_rho.exp();
                AirState {
                    density_kgpm3: rho * factor,
                    pressure_pa: rho * t.gas_constant_jpkgk * temp,
                    temperature_k: temp,
                    speed_of_sound_mps: sound,
                }
            }
            AtmosphereModel::Exponential {
                surface_density_kgpm3,
                scale_height_m,
                speed_of_sound_mps,
            } => AirState {
                density_kgpm3: surface_density_kgpm3 * (-h_m / scale_height_m).exp() * factor,
                pressure_pa: f64::NAN,
                temperature_k: f64::NAN,
                speed_of_sound_mps: *speed_of_sound_mps,
            },
            AtmosphereModel::Constant {
                density_kgpm3,
                speed_of_sound_mps,
            } => AirState {
                density_kgpm3: density_kgpm3 * factor,
                pressure_pa: f64::NAN,
                temperature_k: f64::NAN,
                speed_of_sound_mps: *speed_of_sound_mps,
            },
        }
    }

    /// Wind (east, north, up), m/s, at altitude `h_m`.
    pub fn wind_enu(&self, h_m: f64) -> [f64; 3] {
        match &self.wind {
            None => [0.0; 3],
            Some(w) => {
                // one altitude search for the components that share the east one's breakpoints
                let (i, f) = w.east_mps.segment(h_m);
                let on_axis = |tab: &Table1| {
                    if tab.shares_axis(&w.east_mps) {
                        tab.at_segment(i, f)
                    } else {
                        tab.eval(h_m)
                    }
                };
                [
                    w.east_mps.at_segment(i, f),
                    on_axis(&w.north_mps),
                    on_axis(&w.up_mps),
                ]
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mars_default_matches_glenn_formula_low_and_decays_high() {
        let a = Atmosphere::mars_default();
        // Glenn model at 2000 m: T = -31 - 1.996 C, p = 0.699 exp(-0.18) kPa
        let t = -31.0 - 0.000998 * 2000.0 + 273.1;
        let rho = 699.0 * (-0.18f64).exp() / (192.1 * t);
        let s = a.air(2000.0);
        assert!((s.density_kgpm3 / rho - 1.0).abs() < 1e-9);
        assert!(a.air(126e3).density_kgpm3 < 1e-6 * a.air(0.0).density_kgpm3);
        assert!(a.air(126e3).density_kgpm3 > 0.0);
    }

    #[test]
    fn perturbation_and_scale_multiply() {
        let mut a = Atmosphere::from_model(AtmosphereModel::Constant {
            density_kgpm3: 1.0,
            speed_of_sound_mps: 300.0,
        });
        a.density_scale = 1.1;
        a.density_perturbation = Some(Table1::new(vec![0.0, 10.0], vec![1.0, 1.2]).unwrap());
        assert!((a.air(5.0).density_kgpm3 - 1.1 * 1.1).abs() < 1e-15);
    }
}
