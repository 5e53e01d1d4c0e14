//! What a run reports: observer figures, the event log and an optional time history.

/// Peak loads of one line. Times are NaN and loads 0 where a window never opened.
#[derive(Clone, Debug, PartialEq)]
pub struct LineLoads {
    /// Line name.
    pub line: String,
    /// Largest tension over the run, N.
    pub peak_n: f64,
    /// Its time, s.
    pub peak_time_s: f64,
    /// Snatch peak: the largest tension after line stretch until it falls below half of it
    /// (within the observer's window), N.
    pub snatch_peak_n: f64,
    /// Its time, s.
    pub snatch_time_s: f64,
    /// Opening peak: the largest tension after the snatch (during and after inflation), N.
    pub opening_peak_n: f64,
    /// Its time, s.
    pub opening_time_s: f64,
}

/// Conditions of the parent body when a parachute was deployed (detached).
#[derive(Clone, Debug, PartialEq)]
pub struct DeployConditions {
    /// Parachute name.
    pub chute: String,
    /// Time, s.
    pub time_s: f64,
    /// Mach number.
    pub mach: f64,
    /// Dynamic pressure, Pa.
    pub dynamic_pressure_pa: f64,
    /// Altitude above the reference surface, m.
    pub altitude_m: f64,
}

/// What a recontact pair is made of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClearanceKind {
    /// Two bodies' shapes.
    BodyBody,
    /// A body's shape and a line (a segment between its attach points).
    BodyLine,
}

impl ClearanceKind {
    /// The name used in summaries: `body-body` or `body-line`.
    pub fn as_str(&self) -> &'static str {
        match self {
            ClearanceKind::BodyBody => "body-body",
            ClearanceKind::BodyLine => "body-line",
        }
    }
}

/// Closest approach of a watched pair (see the rule in `sim::recontact` and
/// `docs/recontact.md`): shape clearance, negative when the shapes overlap.
#[derive(Clone, Debug, PartialEq)]
pub struct Clearance {
    /// The body.
    pub a: String,
    /// The other body, or the line.
    pub b: String,
    /// Body-body or body-line.
    pub kind: ClearanceKind,
    /// Closest approach once the pair is armed, located in continuous time, m (negative:
    /// recontact); for a pair that came clear and never closed again, its clearance at the
    /// end; NaN if the two never existed together.
    pub min_clearance_m: f64,
    /// Its time, s.
    pub time_s: f64,
    /// Speed of the two closest points relative to each other then (a line's point moves with
    /// its ends' velocities interpolated along it), m/s.
    pub relative_speed_mps: f64,
}

/// Where and how a body reached the ground.
#[derive(Clone, Debug, PartialEq)]
pub struct Touchdown {
    /// Body name.
    pub body: String,
    /// Time, s.
    pub time_s: f64,
    /// Geodetic latitude, rad.
    pub latitude_rad: f64,
    /// Longitude, rad.
    pub longitude_rad: f64,
    /// Along-track distance from the reference, m.
    pub downrange_m: f64,
    /// Cross-track distance from the reference (positive right of track), m.
    pub crossrange_m: f64,
    /// Ground-relative speed, m/s.
    pub speed_mps: f64,
}

/// A fired event.
#[derive(Clone, Debug, PartialEq)]
pub struct EventRecord {
    /// Event name.
    pub name: String,
    /// Time, s.
    pub time_s: f64,
    /// Fired by the event's backup trigger rather than its own.
    pub by_backup: bool,
}

/// Why a run ended normally.
#[derive(Clone, Debug, PartialEq)]
pub enum EndReason {
    /// An event with an `EndRun` action fired.
    EndEvent(String),
    /// Every body flying has reached the ground.
    AllLanded,
    /// The final time was reached.
    FinalTime,
}

/// Time history of one body (NaN where the body was not flying).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BodyHistory {
    /// Body name.
    pub name: String,
    /// Inertial position of the centre of mass, m.
    pub position_m: Vec<[f64; 3]>,
    /// Inertial velocity of the centre of mass, m/s.
    pub velocity_mps: Vec<[f64; 3]>,
    /// Attitude quaternion `[w, x, y, z]`, structural to inertial.
    pub attitude: Vec<[f64; 4]>,
    /// Geodetic latitude, rad.
    pub latitude_rad: Vec<f64>,
    /// Longitude, rad.
    pub longitude_rad: Vec<f64>,
    /// Altitude above the reference surface, m.
    pub altitude_m: Vec<f64>,
    /// Air-relative speed, m/s.
    pub airspeed_mps: Vec<f64>,
    /// Mach number.
    pub mach: Vec<f64>,
    /// Dynamic pressure, Pa.
    pub dynamic_pressure_pa: Vec<f64>,
    /// Signed pitch-plane angle of attack, rad.
    pub alpha_rad: Vec<f64>,
    /// Total angle of attack, rad.
    pub alpha_total_rad: Vec<f64>,
    /// Magnitude of the aerodynamic force, N.
    pub aero_force_n: Vec<f64>,
}

/// Time history of one line (tension 0 and strain NaN while not connected).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LineHistory {
    /// Line name.
    pub name: String,
    /// Tension, N.
    pub tension_n: Vec<f64>,
    /// Strain (d - L0) / L0.
    pub strain: Vec<f64>,
}

/// A time history sampled at a fixed rate from the integrator's interpolant.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct History {
    /// Sample times, s.
    pub time_s: Vec<f64>,
    /// Per body.
    pub bodies: Vec<BodyHistory>,
    /// Per line.
    pub lines: Vec<LineHistory>,
}

/// Everything a finished run reports.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOutput {
    /// Why it ended.
    pub end: EndReason,
    /// Final time, s.
    pub end_time_s: f64,
    /// Fired events in order.
    pub events: Vec<EventRecord>,
    /// Per line, in scenario order.
    pub lines: Vec<LineLoads>,
    /// Per observed parachute, in observer order (None if never deployed).
    pub deploys: Vec<(String, Option<DeployConditions>)>,
    /// Per observed pair.
    pub clearances: Vec<Clearance>,
    /// Per body that reached the ground, in order of contact.
    pub touchdowns: Vec<Touchdown>,
    /// Accepted steps.
    pub steps: usize,
    /// Right-hand-side evaluations.
    pub rhs_evals: usize,
    /// The time history, if one was requested.
    pub history: Option<History>,
    /// What the closed-loop entry guidance did, if it flew.
    pub guidance: Option<GuidanceSummary>,
    /// The separation altitude the guidance chose and what it chose it from, if it did.
    pub separation: Option<crate::control::SeparationChoice>,
}

/// What the guidance did over a run.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct GuidanceSummary {
    /// Bank reversals commanded.
    pub reversals: u32,
    /// Last bank command, rad.
    pub last_bank_rad: f64,
    /// Phase changes (`guidance.range_control`, `guidance.heading_alignment`) and reversals
    /// (`guidance.reversal`), in order; kept apart from the scenario's own events.
    pub events: Vec<EventRecord>,
}
