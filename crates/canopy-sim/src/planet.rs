//! Planet models: a rotating oblate (J2) ellipsoid, and a flat planet with uniform gravity.
//!
//! Frames. The inertial frame is planet-centred with `z` along the spin axis; the planet-fixed
//! frame coincides with it at `t = 0` and turns about `z` at the rotation rate. Geodetic latitude
//! and altitude are over the reference ellipsoid; local north-east-down (NED) axes follow.
//! Sources: J2 gravity as in Vallado, *Fundamentals of Astrodynamics*, eq. 8-29; Mars constants
//! from the IAU/MOLA values in `docs/physics-reference.md#mars-constants`; geodetic conversion by
//! Bowring's iteration (Survey Review 23(181), 1976), checked against Heikkinen's closed form
//! (Zhu 1994, IEEE TAES 30(3)).
//!
//! The flat planet is east-north-up: `x` east, `y` north, `z` up, altitude `= z`, no rotation.

use crate::math::{Mat3, Vec3};

/// A rotating oblate planet with J2 gravity.
#[derive(Clone, Debug, PartialEq)]
pub struct Ellipsoid {
    /// Gravitational parameter, m^3/s^2.
    pub gm_m3ps2: f64,
    /// Equatorial radius, m.
    pub equatorial_radius_m: f64,
    /// Polar radius, m.
    pub polar_radius_m: f64,
    /// Second zonal harmonic (unnormalised).
    pub j2: f64,
    /// Spin rate about +z, rad/s.
    pub rotation_rate_radps: f64,
}

impl Ellipsoid {
    /// Mars: GM, radii, J2 and spin rate from the reference notes (IAU / MOLA conventions).
    pub fn mars() -> Self {
        Ellipsoid {
            gm_m3ps2: 4.282837e13,
            equatorial_radius_m: 3396.19e3,
            polar_radius_m: 3376.20e3,
            j2: 1.96045e-3,
            rotation_rate_radps: 7.088218e-5,
        }
    }

    fn e2(&self) -> f64 {
        let (a, b) = (self.equatorial_radius_m, self.polar_radius_m);
        1.0 - (b * b) / (a * a)
    }
}

/// A flat planet: uniform gravity along -z, no rotation.
#[derive(Clone, Debug, PartialEq)]
pub struct FlatPlanet {
    /// Magnitude of gravity, m/s^2 (zero allowed).
    pub gravity_mps2: f64,
    /// Radius used only to express flat-plane positions as latitude/longitude, m.
    pub latlon_radius_m: f64,
}

/// The planet a simulation flies over.
#[derive(Clone, Debug, PartialEq)]
pub enum PlanetShape {
    /// Rotating oblate planet.
    Ellipsoid(Ellipsoid),
    /// Flat, non-rotating ground plane.
    Flat(FlatPlanet),
}

/// A planet with its ground level.
#[derive(Clone, Debug, PartialEq)]
pub struct Planet {
    /// Shape, gravity and rotation.
    pub shape: PlanetShape,
    /// Ground height above the reference surface (ellipsoid, or the flat plane z = 0), m.
    pub ground_altitude_m: f64,
}

/// Geodetic coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geodetic {
    /// Geodetic latitude, rad.
    pub latitude_rad: f64,
    /// Longitude (planet-fixed, east positive), rad.
    pub longitude_rad: f64,
    /// Height above the reference surface, m.
    pub altitude_m: f64,
}

impl Planet {
    /// Mars with the ground at `ground_altitude_m` above the ellipsoid.
    pub fn mars(ground_altitude_m: f64) -> Self {
        Planet {
            shape: PlanetShape::Ellipsoid(Ellipsoid::mars()),
            ground_altitude_m,
        }
    }

    /// A flat planet with uniform gravity and ground at z = 0.
    pub fn flat(gravity_mps2: f64) -> Self {
        Planet {
            shape: PlanetShape::Flat(FlatPlanet {
                gravity_mps2,
                latlon_radius_m: 3396.19e3,
            }),
            ground_altitude_m: 0.0,
        }
    }

    /// Rotation rate vector in the inertial frame, rad/s.
    pub fn omega(&self) -> Vec3 {
        match &self.shape {
            PlanetShape::Ellipsoid(e) => Vec3::new(0.0, 0.0, e.rotation_rate_radps),
            PlanetShape::Flat(_) => Vec3::zeros(),
        }
    }

    /// Gravitational acceleration at inertial position `r`, m/s^2.
    pub fn gravity(&self, r: &Vec3) -> Vec3 {
        match &self.shape {
            PlanetShape::Flat(f) => Vec3::new(0.0, 0.0, -f.gravity_mps2),
            PlanetShape::Ellipsoid(e) => {
                let r2 = r.norm_squared();
                let rn = r2.sqrt();
                let mu_r3 = e.gm_m3ps2 / (r2 * rn);
                let k = 1.5 * e.j2 * (e.equatorial_radius_m * e.equatorial_radius_m) / r2;
                let z2 = r.z * r.z / r2;
                let fxy = 1.0 + k * (1.0 - 5.0 * z2);
                let fz = 1.0 + k * (3.0 - 5.0 * z2);
                Vec3::new(-mu_r3 * r.x * fxy, -mu_r3 * r.y * fxy, -mu_r3 * r.z * fz)
            }
        }
    }

    /// Rotation from the planet-fixed frame to the inertial frame at time `t_s`.
    pub fn fixed_to_inertial(&self, t_s: f64) -> Mat3 {
        match &self.shape {
            PlanetShape::Flat(_) => Mat3::identity(),
            PlanetShape::Ellipsoid(e) => {
                let (s, c) = (e.rotation_rate_radps * t_s).sin_cos();
                Mat3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
            }
        }
    }

    /// Geodetic coordinates of inertial position `r` at time `t_s`.
    pub fn geodetic(&self, t_s: f64, r: &Vec3) -> Geodetic {
        match &self.shape {
            PlanetShape::Flat(f) => Geodetic {
                latitude_rad: r.y / f.latlon_radius_m,
                longitude_rad: r.x / f.latlon_radius_m,
                altitude_m: r.z,
            },
            PlanetShape::Ellipsoid(e) => {
                let p = self.fixed_to_inertial(t_s).transpose() * r;
                ecef_to_geodetic(e, &p)
            }
        }
    }

    /// Altitude above the reference surface only (cheaper than the full geodetic set on the
    /// flat planet, identical on the ellipsoid).
    pub fn altitude(&self, t_s: f64, r: &Vec3) -> f64 {
        match &self.shape {
            PlanetShape::Flat(_) => r.z,
            PlanetShape::Ellipsoid(_) => self.geodetic(t_s, r).altitude_m,
        }
    }

    /// Inertial position of a geodetic point at time `t_s`.
    pub fn inertial_position(&self, t_s: f64, g: &Geodetic) -> Vec3 {
        match &self.shape {
            PlanetShape::Flat(f) => Vec3::new(
                g.longitude_rad * f.latlon_radius_m,
                g.latitude_rad * f.latlon_radius_m,
                g.altitude_m,
            ),
            PlanetShape::Ellipsoid(e) => {
                let a = e.equatorial_radius_m;
                let e2 = e.e2();
                let (sl, cl) = g.latitude_rad.sin_cos();
                let (so, co) = g.longitude_rad.sin_cos();
                let n = a / (1.0 - e2 * sl * sl).sqrt();
                let p = Vec3::new(
                    (n + g.altitude_m) * cl * co,
                    (n + g.altitude_m) * cl * so,
                    (n * (1.0 - e2) + g.altitude_m) * sl,
                );
                self.fixed_to_inertial(t_s) * p
            }
        }
    }

    /// Local north-east-down axes at `g`, as the columns of a matrix in the inertial frame.
    pub fn ned_axes(&self, t_s: f64, g: &Geodetic) -> Mat3 {
        match &self.shape {
            PlanetShape::Flat(_) => FLAT_NED,
            PlanetShape::Ellipsoid(_) => {
                let (sl, cl) = g.latitude_rad.sin_cos();
                let (so, co) = g.longitude_rad.sin_cos();
                self.fixed_to_inertial(t_s) * ned_in_fixed((sl, cl, so, co))
            }
        }
    }

    /// The altitude of inertial position `r` and the local north-east-down axes there (as
    /// [`Planet::geodetic`] and [`Planet::ned_axes`] give them), without the latitude and
    /// longitude themselves: one frame rotation and no trigonometric calls, for the equations
    /// of motion, which need these two for every body at every evaluation.
    pub fn altitude_and_ned(&self, t_s: f64, r: &Vec3) -> (f64, Mat3) {
        self.altitude_and_ned_turned(&self.fixed_to_inertial(t_s), r)
    }

    /// [`Planet::altitude_and_ned`] with the planet's rotation at that time given
    /// ([`Planet::fixed_to_inertial`]), for evaluating many bodies at one time.
    pub fn altitude_and_ned_turned(&self, fixed_to_inertial: &Mat3, r: &Vec3) -> (f64, Mat3) {
        match &self.shape {
            PlanetShape::Flat(_) => (r.z, FLAT_NED),
            PlanetShape::Ellipsoid(e) => {
                let f2i = fixed_to_inertial;
                let (altitude_m, trig) = ecef_altitude_and_trig(e, &(f2i.transpose() * r));
                (altitude_m, f2i * ned_in_fixed(trig))
            }
        }
    }

    /// Velocity of the atmosphere at rest with the planet at inertial position `r` (ω × r).
    pub fn corotation_velocity(&self, r: &Vec3) -> Vec3 {
        self.omega().cross(r)
    }

    /// A nominal radius for great-circle distances (mean of the ellipsoid's radii).
    pub fn mean_radius_m(&self) -> f64 {
        match &self.shape {
            PlanetShape::Flat(f) => f.latlon_radius_m,
            PlanetShape::Ellipsoid(e) => (2.0 * e.equatorial_radius_m + e.polar_radius_m) / 3.0,
        }
    }

    /// Downrange and crossrange (m) of `g` from `reference` along the azimuth `azimuth_rad`
    /// (clockwise from north). Flat planet: plane projection. Ellipsoid: spherical
    /// trigonometry on the mean radius (along-track and cross-track distances).
    pub fn downrange_crossrange(
        &self,
        reference: &Geodetic,
        azimuth_rad: f64,
        g: &Geodetic,
    ) -> (f64, f64) {
        match &self.shape {
            PlanetShape::Flat(f) => {
                let de = (g.longitude_rad - reference.longitude_rad) * f.latlon_radius_m;
                let dn = (g.latitude_rad - reference.latitude_rad) * f.latlon_radius_m;
                let (s, c) = azimuth_rad.sin_cos();
                (dn * c + de * s, -dn * s + de * c)
            }
            PlanetShape::Ellipsoid(_) => {
                let r = self.mean_radius_m();
                let (p1, l1) = (reference.latitude_rad, reference.longitude_rad);
                let (p2, l2) = (g.latitude_rad, g.longitude_rad);
                let dl = l2 - l1;
                // central angle (haversine) and initial bearing from reference to point
                let h = ((p2 - p1) / 2.0).sin().powi(2)
                    + p1.cos() * p2.cos() * (dl / 2.0).sin().powi(2);
                let d13 = 2.0 * h.sqrt().min(1.0).asin();
                let th13 = (dl.sin() * p2.cos())
                    .atan2(p1.cos() * p2.sin() - p1.sin() * p2.cos() * dl.cos());
                let dxt = (d13.sin() * (th13 - azimuth_rad).sin()).asin();
                let cos_ratio = (d13.cos() / dxt.cos()).clamp(-1.0, 1.0);
                let dat = cos_ratio.acos() * (th13 - azimuth_rad).cos().signum();
                (dat * r, dxt * r)
            }
        }
    }
}

/// North-east-down axes of the flat planet (x east, y north, z up).
const FLAT_NED: Mat3 = Mat3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0);

/// North-east-down axes in the planet-fixed frame, from the sines and cosines of latitude and
/// longitude.
fn ned_in_fixed((sl, cl, so, co): LatLonTrig) -> Mat3 {
    let n = Vec3::new(-sl * co, -sl * so, cl);
    let e = Vec3::new(-so, co, 0.0);
    let d = Vec3::new(-cl * co, -cl * so, -sl);
    Mat3::from_columns(&[n, e, d])
}

fn ecef_to_geodetic(e: &Ellipsoid, p: &Vec3) -> Geodetic {
    let lon = p.y.atan2(p.x);
    match bowring(e, p) {
        OnAxis(altitude_m) => Geodetic {
            latitude_rad: if p.z >= 0.0 {
                std::f64::consts::FRAC_PI_2
            } else {
                -std::f64::consts::FRAC_PI_2
            },
            longitude_rad: lon,
            altitude_m,
        },
        OffAxis {
            altitude_m,
            sin_lat,
            cos_lat,
            ..
        } => Geodetic {
            latitude_rad: sin_lat.atan2(cos_lat),
            longitude_rad: lon,
            altitude_m,
        },
    }
}

/// Sines and cosines of a point's latitude and longitude: `(sin φ, cos φ, sin λ, cos λ)`.
type LatLonTrig = (f64, f64, f64, f64);

/// The altitude of planet-fixed `p` and the sines and cosines of its latitude and longitude,
/// taken from the quantities the angles come from: no trigonometric calls.
fn ecef_altitude_and_trig(e: &Ellipsoid, p: &Vec3) -> (f64, LatLonTrig) {
    match bowring(e, p) {
        OnAxis(altitude_m) => {
            let (so, co) = p.y.atan2(p.x).sin_cos();
            let sl = if p.z >= 0.0 { 1.0 } else { -1.0 };
            (altitude_m, (sl, 0.0, so, co))
        }
        OffAxis {
            altitude_m,
            sin_lat,
            cos_lat,
            rho,
        } => (altitude_m, (sin_lat, cos_lat, p.y / rho, p.x / rho)),
    }
}

/// What the geodetic conversion gives: the altitude, and off the spin axis the latitude's sine
/// and cosine and the distance from the axis.
enum Conversion {
    /// Within a millimetre of the spin axis (no longitude to speak of).
    OnAxis(f64),
    OffAxis {
        altitude_m: f64,
        sin_lat: f64,
        cos_lat: f64,
        /// Distance from the spin axis, m.
        rho: f64,
    },
}
use Conversion::{OffAxis, OnAxis};

/// `(y, x) / |(y, x)|`: the sine and cosine of the angle `atan2(y, x)`, without calling it.
fn unit(y: f64, x: f64) -> (f64, f64) {
    let inv = 1.0 / (y * y + x * x).sqrt();
    (y * inv, x * inv)
}

/// Geodetic latitude and altitude of planet-fixed `p` by Bowring's iteration (Bowring, Survey
/// Review 23(181), 1976), two passes from his starting point, with square roots only (the
/// equations of motion call this for every body at every evaluation; Heikkinen's closed form
/// needs a cube root besides). For a Mars-sized ellipsoid two passes agree with that closed
/// form to 1e-15 rad in latitude from -10 to 1000 km altitude, where one pass leaves 4e-10 rad
/// at 125 km (the test below checks it). The altitude, `ρ cos φ + z sin φ - a √(1 - e² sin² φ)`,
/// is stationary in φ, so its error is second order in the latitude's.
fn bowring(e: &Ellipsoid, p: &Vec3) -> Conversion {
    let a = e.equatorial_radius_m;
    let b = e.polar_radius_m;
    let e2 = e.e2();
    let ep2 = (a * a) / (b * b) - 1.0;
    let rho = (p.x * p.x + p.y * p.y).sqrt();
    if rho < 1e-3 {
        return OnAxis(p.z.abs() - b);
    }
    let z = p.z;
    // latitude from the parametric (reduced) latitude β, tan φ = (z + e'² b sin³β) /
    // (ρ - e² a cos³β); β starts at tan β = a z / (b ρ) and then follows tan β = (b / a) tan φ
    let latitude =
        |(sb, cb): (f64, f64)| unit(z + ep2 * b * sb * sb * sb, rho - e2 * a * cb * cb * cb);
    let (s1, c1) = latitude(unit(a * z, b * rho));
    let (sin_lat, cos_lat) = latitude(unit(b * s1, a * c1));
    OffAxis {
        altitude_m: rho * cos_lat + z * sin_lat - a * (1.0 - e2 * sin_lat * sin_lat).sqrt(),
        sin_lat,
        cos_lat,
        rho,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (latitude rad, longitude rad, altitude m) of the conversion tests: high and low, on the
    /// equator and near the pole, and the MSL deploy region.
    const POINTS: [(f64, f64, f64); 5] = [
        (0.3, 1.2, 125e3),
        (-1.2, -2.0, 2500.0),
        (0.0, 0.0, 0.0),
        (1.5, 3.0, 1e5),
        (-0.0106, 0.3856, 9000.0),
    ];

    fn points() -> impl Iterator<Item = Geodetic> {
        POINTS.iter().map(|&(lat, lon, alt)| Geodetic {
            latitude_rad: lat,
            longitude_rad: lon,
            altitude_m: alt,
        })
    }

    /// Heikkinen's exact closed-form conversion from planet-fixed position to geodetic latitude
    /// and altitude (as given by Zhu, IEEE Trans. Aerosp. Electron. Syst. 30(3), 1994), off the
    /// spin axis: the independent reference for [`bowring`].
    fn heikkinen(e: &Ellipsoid, p: &Vec3) -> (f64, f64) {
        let a = e.equatorial_radius_m;
        let b = e.polar_radius_m;
        let e2 = e.e2();
        let ep2 = (a * a) / (b * b) - 1.0;
        let rho = (p.x * p.x + p.y * p.y).sqrt();
        let z = p.z;
        let f = 54.0 * b * b * z * z;
        let g = rho * rho + (1.0 - e2) * z * z - e2 * (a * a - b * b);
        let c = e2 * e2 * f * rho * rho / (g * g * g);
        let s = (1.0 + c + (c * c + 2.0 * c).sqrt()).cbrt();
        let k = s + 1.0 + 1.0 / s;
        let pp = f / (3.0 * k * k * g * g);
        let q = (1.0 + 2.0 * e2 * e2 * pp).sqrt();
        let r0 = -pp * e2 * rho / (1.0 + q)
            + (0.5 * a * a * (1.0 + 1.0 / q)
                - pp * (1.0 - e2) * z * z / (q * (1.0 + q))
                - 0.5 * pp * rho * rho)
                .max(0.0)
                .sqrt();
        let t = rho - e2 * r0;
        let u = (t * t + z * z).sqrt();
        let v = (t * t + (1.0 - e2) * z * z).sqrt();
        let z0 = b * b * z / (a * v);
        ((z + ep2 * z0).atan2(rho), u * (1.0 - b * b / (a * v)))
    }

    #[test]
    fn bowring_two_passes_match_heikkinens_closed_form() {
        let e = Ellipsoid::mars();
        let planet = Planet::mars(0.0);
        let mut worst = (0.0f64, 0.0f64);
        for altitude_m in [-10e3, 0.0, 10e3, 50e3, 125e3, 200e3, 1000e3] {
            for i in 0..=180 {
                let latitude_rad = (i as f64 - 90.0).to_radians() * 0.9995;
                let g = Geodetic {
                    latitude_rad,
                    longitude_rad: 0.7,
                    altitude_m,
                };
                let p =
                    planet.fixed_to_inertial(0.0).transpose() * planet.inertial_position(0.0, &g);
                let (lat, alt) = heikkinen(&e, &p);
                let OffAxis {
                    altitude_m: h,
                    sin_lat,
                    cos_lat,
                    ..
                } = bowring(&e, &p)
                else {
                    panic!("off the axis")
                };
                worst.0 = worst.0.max((sin_lat.atan2(cos_lat) - lat).abs());
                worst.1 = worst.1.max((h - alt).abs());
            }
        }
        // latitudes to a few ulps of 1.6 rad; altitudes to the rounding of a 3.4e6 m radius
        assert!(worst.0 < 1e-15 && worst.1 < 1e-8, "{worst:?}");
    }

    #[test]
    fn geodetic_round_trip() {
        let p = Planet::mars(0.0);
        for g in points() {
            let (lat, lon, alt) = (g.latitude_rad, g.longitude_rad, g.altitude_m);
            let r = p.inertial_position(100.0, &g);
            let g2 = p.geodetic(100.0, &r);
            assert!((g2.latitude_rad - lat).abs() < 1e-11, "{g2:?}");
            assert!((g2.longitude_rad - lon).abs() < 1e-11);
            assert!(
                (g2.altitude_m - alt).abs() < 1e-5,
                "{} vs {alt}",
                g2.altitude_m
            );
        }
    }

    #[test]
    fn altitude_and_ned_together_match_the_geodetic_coordinates_and_axes() {
        let p = Planet::mars(0.0);
        for g in points() {
            let r = p.inertial_position(450.0, &g);
            let (altitude_m, ned) = p.altitude_and_ned(450.0, &r);
            let g2 = p.geodetic(450.0, &r);
            assert_eq!(altitude_m, g2.altitude_m);
            let apart = p.ned_axes(450.0, &g2);
            assert!((ned - apart).abs().max() < 1e-14, "{ned} vs {apart}");
        }
    }

    #[test]
    fn gravity_at_equator_has_j2_term() {
        let p = Planet::mars(0.0);
        let e = Ellipsoid::mars();
        let r = Vec3::new(e.equatorial_radius_m, 0.0, 0.0);
        let g = p.gravity(&r).norm();
        let expect = e.gm_m3ps2 / r.x.powi(2) * (1.0 + 1.5 * e.j2);
        assert!((g - expect).abs() < 1e-12 * expect);
    }

    #[test]
    fn downrange_along_meridian() {
        let p = Planet::mars(0.0);
        let r0 = Geodetic {
            latitude_rad: 0.0,
            longitude_rad: 0.0,
            altitude_m: 0.0,
        };
        let g = Geodetic {
            latitude_rad: 0.01,
            longitude_rad: 0.0,
            altitude_m: 0.0,
        };
        let (dr, cr) = p.downrange_crossrange(&r0, 0.0, &g);
        assert!((dr - 0.01 * p.mean_radius_m()).abs() < 1e-6 && cr.abs() < 1e-6);
        let (dr, cr) = p.downrange_crossrange(&r0, std::f64::consts::FRAC_PI_2, &g);
        assert!(
            dr.abs() < 1e-3 && (cr + 0.01 * p.mean_radius_m()).abs() < 1e-3,
            "{dr} {cr}"
        );
    }
}
