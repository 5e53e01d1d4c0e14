//! The scenario file as written: serde structs that mirror the YAML one to one. Unknown fields
//! are errors. Degrees appear only here (`_deg` fields); conversion turns them into radians.

use serde::Deserialize;
use serde::de::{self, Deserializer, MapAccess, Visitor};
use std::fmt;
use std::marker::PhantomData;

/// A YAML mapping read in file order, refusing duplicate keys.
#[derive(Debug, Clone)]
pub struct Named<T>(pub Vec<(String, T)>);

impl<T> Default for Named<T> {
    fn default() -> Self {
        Named(Vec::new())
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Named<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = Named<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a mapping of names to entries")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<Self::Value, A::Error> {
                let mut out: Vec<(String, T)> = Vec::new();
                while let Some(k) = m.next_key::<String>()? {
                    if out.iter().any(|(n, _)| *n == k) {
                        return Err(de::Error::custom(format!("duplicate name `{k}`")));
                    }
                    let v = m.next_value::<T>()?;
                    out.push((k, v));
                }
                Ok(Named(out))
            }
        }
        d.deserialize_map(V(PhantomData))
    }
}

/// Top level of a scenario file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawScenario {
    pub name: String,
    #[serde(default)]
    pub description: Option<String>,
    pub planet: RawPlanet,
    pub atmosphere: RawAtmosphere,
    #[serde(default)]
    pub aero: Named<RawAero>,
    pub parts: Named<RawPart>,
    pub bodies: Named<RawBody>,
    #[serde(default)]
    pub nodes: Named<RawNode>,
    #[serde(default)]
    pub lines: Named<RawLine>,
    #[serde(default)]
    pub events: Named<RawEvent>,
    #[serde(default)]
    pub observers: RawObservers,
    #[serde(default)]
    pub integrator: Option<RawIntegrator>,
    #[serde(default)]
    pub limits: Option<RawLimits>,
    /// Named requirements, kept for the campaign checker.
    #[serde(default)]
    pub requirements: Option<serde_yaml::Value>,
    /// What the campaign report draws besides the data (deploy envelopes, target point).
    #[serde(default)]
    pub report: Option<RawReport>,
    /// Entry guidance (docs/entry-guidance-design.md).
    #[serde(default)]
    pub guidance: Option<RawGuidance>,
}

/// `guidance:` block: the Apollo-derived entry terminal point controller.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawGuidance {
    pub body: String,
    /// `guided` (default) or `open_loop` (fly the controller's bank schedule).
    #[serde(default)]
    pub mode: Option<String>,
    /// The event that ends the reference trajectory (the deploy trigger).
    pub reference_end: String,
    pub lod_onboard: f64,
    pub overcontrol_gain: f64,
    pub drag_start_mps2: f64,
    pub heading_alignment_mps: f64,
    pub prebank_deg: f64,
    #[serde(default)]
    pub peak_margin_mps: Option<f64>,
    pub deadband_m: [f64; 2],
    pub circular_speed_mps: f64,
    pub full_lift_margin_deg: f64,
    pub heading_gain: f64,
    pub heading_max_bank_deg: f64,
    pub rate_hz: f64,
    #[serde(default)]
    pub reversals: Option<bool>,
    #[serde(default)]
    pub range_trigger_window_mps: Option<[f64; 2]>,
    #[serde(default)]
    pub navigation: Option<RawNavigation>,
    #[serde(default)]
    pub separation: Option<RawSeparation>,
}

/// `guidance.separation:` the lander-separation altitude rule.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSeparation {
    /// The event whose `altitude_agl_m` threshold the rule sets.
    pub event: String,
    /// Band the chosen height is clamped to, m above ground.
    pub altitude_agl_m: [f64; 2],
}

/// `guidance.navigation:` errors (inertial axes; absent: zero).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawNavigation {
    #[serde(default)]
    pub position_error_m: Option<[f64; 3]>,
    #[serde(default)]
    pub velocity_error_mps: Option<[f64; 3]>,
    #[serde(default)]
    pub accel_bias_mps2: Option<[f64; 3]>,
}

/// `report:` block.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawReport {
    #[serde(default)]
    pub deploy_envelopes: Vec<RawDeployEnvelope>,
    #[serde(default)]
    pub target: Option<RawTarget>,
}

/// A parachute's qualified deployment box.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawDeployEnvelope {
    pub body: String,
    pub mach: [f64; 2],
    pub dynamic_pressure_pa: [f64; 2],
    #[serde(default)]
    pub label: Option<String>,
}

/// The landing target.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTarget {
    pub latitude_deg: f64,
    pub longitude_deg: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, tag = "model", rename_all = "snake_case")]
pub enum RawPlanet {
    Mars {
        #[serde(default)]
        ground_altitude_m: f64,
        #[serde(default)]
        j2: Option<f64>,
        #[serde(default)]
        rotation_rate_radps: Option<f64>,
    },
    Flat {
        gravity_mps2: f64,
        #[serde(default)]
        ground_altitude_m: f64,
    },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSeries {
    /// Breakpoints (altitude, Mach, strain, ... as the field name says).
    #[serde(
        alias = "altitude_m",
        alias = "mach",
        alias = "alpha_deg",
        alias = "strain",
        alias = "strain_rate_per_s",
        alias = "time_s"
    )]
    pub x: Vec<f64>,
    #[serde(
        alias = "factor",
        alias = "cd",
        alias = "cn",
        alias = "cm",
        alias = "stiffness_n_per_m",
        alias = "damping_n_s_per_m",
        alias = "bank_deg"
    )]
    pub y: Vec<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawWind {
    pub altitude_m: Vec<f64>,
    pub east_mps: Vec<f64>,
    pub north_mps: Vec<f64>,
    #[serde(default)]
    pub up_mps: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAtmosphere {
    pub model: String,
    /// CSV file beside the scenario (table model).
    #[serde(default)]
    pub csv: Option<String>,
    #[serde(default)]
    pub gas_constant_jpkgk: Option<f64>,
    #[serde(default)]
    pub surface_density_kgpm3: Option<f64>,
    #[serde(default)]
    pub scale_height_m: Option<f64>,
    #[serde(default)]
    pub density_kgpm3: Option<f64>,
    #[serde(default)]
    pub speed_of_sound_mps: Option<f64>,
    #[serde(default = "one")]
    pub density_scale: f64,
    #[serde(default)]
    pub density_perturbation: Option<RawSeries>,
    #[serde(default)]
    pub wind: Option<RawWind>,
}

fn one() -> f64 {
    1.0
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, tag = "type", rename_all = "snake_case")]
pub enum RawAero {
    Rigid {
        reference_area_m2: f64,
        reference_length_m: f64,
        #[serde(default)]
        moment_reference_m: Option<[f64; 3]>,
        /// CSV beside the scenario: mach, alpha_deg, ca, cn, cm, cmq (one row per grid point).
        #[serde(default)]
        csv: Option<String>,
        #[serde(default)]
        mach: Option<Vec<f64>>,
        #[serde(default)]
        alpha_deg: Option<Vec<f64>>,
        #[serde(default)]
        ca: Option<Vec<Vec<f64>>>,
        #[serde(default)]
        cn: Option<Vec<Vec<f64>>>,
        #[serde(default)]
        cm: Option<Vec<Vec<f64>>>,
        #[serde(default)]
        cmq: Option<Vec<f64>>,
        #[serde(default = "one")]
        axial_scale: f64,
        #[serde(default = "one")]
        normal_scale: f64,
        #[serde(default = "one")]
        moment_scale: f64,
    },
    Parachute {
        reference_area_m2: f64,
        diameter_m: f64,
        cd: RawSeries,
        #[serde(default)]
        cn: Option<RawSeries>,
        #[serde(default)]
        cm: Option<RawSeries>,
        #[serde(default)]
        cmq: f64,
        #[serde(default)]
        pressure_center_m: Option<[f64; 3]>,
        #[serde(default)]
        added_mass: Option<RawAddedMass>,
        inflation: RawInflation,
        #[serde(default = "one")]
        drag_scale: f64,
    },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAddedMass {
    pub projected_radius_m: f64,
    pub axial: f64,
    pub lateral: f64,
    pub pitch: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawInflation {
    #[serde(default)]
    pub fill_time_s: Option<f64>,
    #[serde(default)]
    pub fill_constant: Option<f64>,
    pub exponent: f64,
    #[serde(default)]
    pub overshoot: Option<serde_yaml::Value>,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub enum RawInertia {
    Diagonal([f64; 3]),
    Full([[f64; 3]; 3]),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPart {
    pub mass_kg: f64,
    #[serde(default)]
    pub cm_m: Option<[f64; 3]>,
    pub inertia_kg_m2: RawInertia,
    #[serde(default)]
    pub deployed_inertia_kg_m2: Option<RawInertia>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBody {
    pub parts: Vec<String>,
    #[serde(default = "six")]
    pub dof: u8,
    #[serde(default)]
    pub aero: Option<String>,
    #[serde(default)]
    pub bounding_radius_m: f64,
    #[serde(default)]
    pub shape: Option<RawShape>,
    #[serde(default)]
    pub touchdown_height_m: f64,
    #[serde(default)]
    pub initial: Option<RawInitial>,
    #[serde(default)]
    pub controller: Option<RawController>,
    #[serde(default)]
    pub propulsion: Option<RawPropulsion>,
}

fn six() -> u8 {
    6
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawInitial {
    /// Spherical entry state: radius and geocentric latitude/longitude.
    #[serde(default)]
    pub entry: Option<RawEntry>,
    /// Geodetic position and local flight-path velocity.
    #[serde(default)]
    pub geodetic: Option<RawGeodetic>,
    /// Inertial Cartesian state of the structural origin.
    #[serde(default)]
    pub cartesian: Option<RawCartesian>,
    #[serde(default)]
    pub attitude: Option<RawAttitude>,
    #[serde(default)]
    pub rate_dps: Option<[f64; 3]>,
}

#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum RawVelocityFrame {
    Inertial,
    PlanetRelative,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawEntry {
    pub radius_m: f64,
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    pub speed_mps: f64,
    pub flight_path_deg: f64,
    pub heading_deg: f64,
    pub velocity_frame: RawVelocityFrame,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawGeodetic {
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    pub altitude_m: f64,
    pub speed_mps: f64,
    pub flight_path_deg: f64,
    pub heading_deg: f64,
    pub velocity_frame: RawVelocityFrame,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCartesian {
    pub position_m: [f64; 3],
    pub velocity_mps: [f64; 3],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAttitude {
    #[serde(default)]
    pub alpha_deg: Option<f64>,
    #[serde(default)]
    pub sideslip_deg: Option<f64>,
    #[serde(default)]
    pub bank_deg: Option<f64>,
    /// `[w, x, y, z]`, structural to inertial (instead of the angles).
    #[serde(default)]
    pub quaternion: Option<[f64; 4]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawController {
    pub deadband_deg: [f64; 3],
    pub rate_limit_dps: [f64; 3],
    pub rate_deadband_dps: [f64; 3],
    pub torque_nm: [f64; 3],
    #[serde(default)]
    pub alpha_deg: f64,
    #[serde(default)]
    pub sideslip_deg: f64,
    /// Constant bank, or a schedule against time.
    #[serde(default)]
    pub bank_deg: Option<f64>,
    #[serde(default)]
    pub bank_schedule: Option<RawSeries>,
    #[serde(default = "yes")]
    pub enabled: bool,
}

fn yes() -> bool {
    true
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPropulsion {
    pub max_thrust_n: f64,
    pub touchdown_speed_mps: f64,
    pub braking_accel_mps2: f64,
    pub velocity_gain_per_s: f64,
    #[serde(default)]
    pub enabled: bool,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawNode {
    pub part: String,
    pub point_m: [f64; 3],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawEnd {
    #[serde(default)]
    pub part: Option<String>,
    #[serde(default)]
    pub point_m: Option<[f64; 3]>,
    #[serde(default)]
    pub node: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLine {
    pub a: RawEnd,
    pub b: RawEnd,
    pub unstretched_length_m: f64,
    #[serde(default)]
    pub stiffness_n_per_m: Option<f64>,
    #[serde(default)]
    pub damping_n_s_per_m: Option<f64>,
    /// Nonlinear law: stiffness against strain.
    #[serde(default)]
    pub stiffness_table: Option<RawSeries>,
    /// Nonlinear law: damping against strain rate.
    #[serde(default)]
    pub damping_table: Option<RawSeries>,
    #[serde(default = "yes")]
    pub connected: bool,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTrigger {
    /// time, time_since, mach, dynamic_pressure_pa, altitude_agl_m, altitude_m, airspeed_mps,
    /// radius_m, line_extension_m
    pub quantity: String,
    #[serde(default)]
    pub body: Option<String>,
    #[serde(default)]
    pub line: Option<String>,
    #[serde(default)]
    pub event: Option<String>,
    #[serde(default)]
    pub below: Option<f64>,
    #[serde(default)]
    pub above: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPush {
    #[serde(default)]
    pub point_m: Option<[f64; 3]>,
    pub axis: [f64; 3],
    pub speed_mps: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum RawAction {
    Detach {
        from: String,
        body: String,
        #[serde(default)]
        push: Option<RawPush>,
    },
    Separate {
        a: String,
        b: String,
        push: RawPush,
    },
    StartInflation(String),
    AlignToLine {
        body: String,
        line: String,
    },
    DeployInertia(String),
    ConnectLine(String),
    CutLine(String),
    SetAero {
        body: String,
        aero: Option<String>,
    },
    Controller {
        body: String,
        enabled: bool,
    },
    Propulsion {
        body: String,
        enabled: bool,
    },
    SetIntegrator(RawIntegrator),
    EndRun,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawEvent {
    pub trigger: RawTrigger,
    /// A second trigger: the event fires on whichever comes first.
    #[serde(default)]
    pub backup_trigger: Option<RawTrigger>,
    #[serde(default)]
    pub after: Option<String>,
    /// Actions as single-key maps (`- detach: {...}`), or bare names for unit actions.
    #[serde(default, with = "serde_yaml::with::singleton_map_recursive")]
    pub actions: Vec<RawAction>,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RawObservers {
    #[serde(default)]
    pub lines: Vec<RawLineObserver>,
    #[serde(default)]
    pub deploys: Vec<String>,
    #[serde(default)]
    pub pairs: Vec<[String; 2]>,
    #[serde(default)]
    pub recontact: Option<RawRecontact>,
    #[serde(default)]
    pub touchdown_reference: Option<RawReference>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLineObserver {
    pub line: String,
    pub chute: String,
    pub snatch_window_s: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawReference {
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    pub azimuth_deg: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, tag = "method", rename_all = "snake_case")]
pub enum RawIntegrator {
    Dopri5(RawAdaptive),
    Ros34pw2(RawAdaptive),
    Rk43(RawAdaptive),
    Rk4 { step_s: f64 },
}

/// The settings of an adaptive method (`dopri5`, `rk43`, `ros34pw2`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAdaptive {
    pub rtol: f64,
    pub atol: f64,
    #[serde(default)]
    pub initial_step_s: Option<f64>,
    #[serde(default)]
    pub min_step_s: Option<f64>,
    #[serde(default)]
    pub max_step_s: Option<f64>,
    /// Absolute tolerances by kind (each defaults to `atol`).
    #[serde(default)]
    pub atol_position_m: Option<f64>,
    #[serde(default)]
    pub atol_velocity_mps: Option<f64>,
    #[serde(default)]
    pub atol_attitude: Option<f64>,
    #[serde(default)]
    pub atol_rate_radps: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLimits {
    #[serde(default)]
    pub final_time_s: Option<f64>,
    #[serde(default)]
    pub max_steps: Option<usize>,
    #[serde(default)]
    pub event_time_tolerance_s: Option<f64>,
    #[serde(default)]
    pub start_time_s: Option<f64>,
    #[serde(default)]
    pub max_time_s: Option<f64>,
    #[serde(default)]
    pub max_wall_s: Option<f64>,
}

/// A body's recontact shape: `kind` (`sphere`, `capsule`, `disk`, `parachute`) and the sizes
/// that kind takes (checked in conversion).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawShape {
    pub kind: String,
    #[serde(default)]
    pub center_m: Option<[f64; 3]>,
    #[serde(default)]
    pub radius_m: Option<f64>,
    #[serde(default)]
    pub half_length_m: Option<f64>,
    #[serde(default)]
    pub edge_radius_m: Option<f64>,
    #[serde(default)]
    pub packed_radius_m: Option<f64>,
    #[serde(default)]
    pub canopy_radius_m: Option<f64>,
}

/// Which pairs recontact watches, and its arming rule.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRecontact {
    #[serde(default)]
    pub all_pairs: Option<bool>,
    #[serde(default)]
    pub ignore: Vec<[String; 2]>,
    #[serde(default)]
    pub arming_distance_m: Option<f64>,
    #[serde(default)]
    pub arming_time_s: Option<f64>,
}
