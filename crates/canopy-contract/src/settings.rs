//! A scenario's `report:` block, validated by canopy-config: qualification boxes drawn on the
//! deployment columns and the landing target drawn on the touchdown columns.

/// The scenario's `report:` block, validated: qualification boxes and the landing target.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReportSettings {
    /// Deployment envelopes, one per deployed body that has one.
    pub deploy_envelopes: Vec<DeployEnvelope>,
    /// Landing target, if the scenario names one.
    pub target: Option<Target>,
    /// Whether the scenario's planet is flat (touchdown is then x/y in the plane; its
    /// latitude and longitude are only a projection of them).
    pub flat_planet: bool,
}

/// A parachute's qualified deployment box in Mach and dynamic pressure.
#[derive(Debug, Clone, PartialEq)]
pub struct DeployEnvelope {
    /// Deployed body (one of `observers.deploys`).
    pub body: String,
    /// Legend label.
    pub label: String,
    /// Mach range, [min, max].
    pub mach: [f64; 2],
    /// Dynamic pressure range, Pa, [min, max].
    pub dynamic_pressure_pa: [f64; 2],
}

/// The landing target point.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// Latitude, deg.
    pub latitude_deg: f64,
    /// Longitude, deg.
    pub longitude_deg: f64,
    /// Downrange from the touchdown reference, m (NaN without one).
    pub downrange_m: f64,
    /// Crossrange from the touchdown reference, m (NaN without one).
    pub crossrange_m: f64,
}
